"""The simulated Allegro right hand on a 6-DoF wrist, as MJCF, with its 15 tactile pads.

Built from the same kinematics file the ingestion FK reads (`tdex_data.kinematics.KINEMATICS_FILE`),
so a fingertip site of the simulator sits exactly where `tdex_data.fingertips` puts it. Collision
is capsules (links), boxes (palm, fingertip caps) and thin boxes (the pads), so no mesh file is
needed. Joint limits are the file's; every joint has a position actuator, as on the real hand.

Pads (REFERENCE.md §2): index, middle and ring carry 4 pads each, the thumb 3, fingertip first:
the tip cap, then the distal, middle and proximal phalanx (thumb: tip, distal, middle). Each pad
is a box on the palmar side (+x of its link frame) whose geom frame has z = outward normal,
y = along the finger towards the tip, x = across the finger; taxel = row * 4 + col with row 0 at
the distal end and col 0 at -x (see `tdex_sim.tactile`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from tdex_data.contract import FINGER_PADS, FINGERTIP_ORDER, NUM_HAND_JOINTS
from tdex_data.kinematics import KINEMATICS_FILE, rpy_matrix

LINK_RADIUS = 0.0098  # half the Allegro finger width (19.6 mm), m
PALM_HALF = (0.0204, 0.0565, 0.0475)  # palm collision box half sizes, m (URDF palm box)
PALM_CENTER = (-0.0093, 0.0, -0.0475)  # its centre in base_link, m
TIP_CAP = 0.014  # length of the fingertip cap beyond the tip frame, m
PAD_HALF_THICKNESS = 0.0015  # m; pads stand this proud of the link surface (twice the half thickness)
PAD_HALF_WIDTH = 0.0085  # m, across the finger
PAD_HALF_LENGTH = 0.0085  # m, along the finger (shorter links get shorter pads)
FINGER_KP = 3.0  # position gain of the finger actuators, N m / rad
FINGER_FORCE = 0.7  # torque limit of a finger joint, N m
WRIST_SLIDE_KP = 1500.0  # N / m
WRIST_FORCE = 25.0  # N: a stiff arm, but one that stalls against the table rather than crushing it
WRIST_HINGE_KP = 60.0  # N m / rad
WRIST_AXES = ("x", "y", "z", "rx", "ry", "rz")  # the 6 wrist joints: 3 slides then 3 hinges (world axes)

# Pads per finger, fingertip first: which link of the chain carries each (4 = the tip cap).
PAD_LINKS = {"index": (4, 3, 2, 1), "middle": (4, 3, 2, 1), "ring": (4, 3, 2, 1), "thumb": (4, 3, 2)}


@dataclass(frozen=True)
class Pad:
    """One XELA pad: its sensor number, the body carrying it and its box in that body's frame."""

    sensor: int
    finger: str
    body: str
    center: tuple[float, float, float]  # m, in the body frame
    half_length: float  # m, along the finger


def _mat2quat(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (MuJoCo's order)."""
    import mujoco

    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.asarray(rotation, dtype=np.float64).reshape(9))
    return quat


def _fmt(values: Any) -> str:
    return " ".join(f"{float(v):.10g}" for v in np.ravel(values))


@cache
def _fingers() -> dict[str, dict]:
    data = json.loads(KINEMATICS_FILE.read_text())
    return {f["name"]: f for f in data["fingers"]}


def _link_body(finger: str, link: int) -> str:
    return f"{finger}_link{link}" if link < 4 else f"{finger}_tip"


def pads() -> list[Pad]:
    """The 15 pads in sensor order (0-2 thumb, 3-6 index, 7-10 middle, 11-14 ring)."""
    out: dict[int, Pad] = {}
    for finger, sensors in FINGER_PADS.items():
        joints = _fingers()[finger]["joints"]
        for sensor, link in zip(sensors, PAD_LINKS[finger], strict=True):
            if link == 4:
                length = TIP_CAP
            else:  # the link from joint `link` to the next joint (or to the tip frame)
                nxt = joints[link + 1]["origin_xyz"] if link + 1 < 4 else _fingers()[finger]["tip"]["origin_xyz"]
                length = float(np.linalg.norm(nxt))
            half = min(PAD_HALF_LENGTH, length / 2 - 0.0005)
            center = (LINK_RADIUS + PAD_HALF_THICKNESS, 0.0, length / 2)
            out[sensor] = Pad(sensor, finger, _link_body(finger, link), center, half)
    return [out[s] for s in sorted(out)]


PAD_GEOM_QUAT = _fmt((0.5, 0.5, 0.5, 0.5))  # geom axes in the link frame: x -> link y, y -> link z, z -> link x


def _finger_xml(finger: str) -> str:
    spec = _fingers()[finger]
    body_pads = {p.body: p for p in pads() if p.finger == finger}
    xml, closing = [], []
    for link, joint in enumerate(spec["joints"]):
        name = _link_body(finger, link)
        quat = _fmt(_mat2quat(rpy_matrix(joint["origin_rpy"])))
        nxt = spec["joints"][link + 1]["origin_xyz"] if link + 1 < 4 else spec["tip"]["origin_xyz"]
        xml.append(f'<body name="{name}" pos="{_fmt(joint["origin_xyz"])}" quat="{quat}" gravcomp="1">')
        xml.append(
            f'<joint name="{joint["name"]}" axis="{_fmt(joint["axis"])}" range="{joint["lower"]} {joint["upper"]}"/>'
        )
        xml.append(f'<geom type="capsule" fromto="0 0 0 {_fmt(nxt)}" size="{LINK_RADIUS}" class="link"/>')
        if name in body_pads:
            xml.append(_pad_xml(body_pads[name]))
        closing.append("</body>")
    tip = spec["tip"]
    tip_name = _link_body(finger, 4)
    xml.append(f'<body name="{tip_name}" pos="{_fmt(tip["origin_xyz"])}" gravcomp="1">')
    xml.append(f'<site name="{finger}_tip_site" size="0.002"/>')
    half = _fmt((LINK_RADIUS, LINK_RADIUS, TIP_CAP / 2))
    xml.append(f'<geom type="box" pos="0 0 {TIP_CAP / 2}" size="{half}" class="link"/>')
    if tip_name in body_pads:
        xml.append(_pad_xml(body_pads[tip_name]))
    xml.append("</body>")
    return "\n".join(xml + closing[::-1])


def _pad_xml(pad: Pad) -> str:
    size = _fmt((PAD_HALF_WIDTH, pad.half_length, PAD_HALF_THICKNESS))
    return (
        f'<geom name="pad{pad.sensor:02d}" type="box" pos="{_fmt(pad.center)}" quat="{PAD_GEOM_QUAT}" '
        f'size="{size}" class="pad"/>'
        f'<site name="pad{pad.sensor:02d}_site" type="box" pos="{_fmt(pad.center)}" quat="{PAD_GEOM_QUAT}" '
        f'size="{_fmt((PAD_HALF_WIDTH, pad.half_length, PAD_HALF_THICKNESS * 2))}" rgba="0 0 0 0"/>'
    )


def hand_xml(mount_pos: tuple[float, float, float], mount_quat: tuple[float, float, float, float]) -> str:
    """The wrist (6 joints, world-aligned) with the hand's ``base_link`` (the palm) on it."""
    slides = "".join(
        f'<joint name="wrist_{a}" type="slide" axis="{_fmt(np.eye(3)[i])}" range="-0.4 0.4"/>'
        for i, a in enumerate(WRIST_AXES[:3])
    )
    hinges = "".join(
        f'<joint name="wrist_{a}" type="hinge" axis="{_fmt(np.eye(3)[i])}" range="-1.6 1.6"/>'
        for i, a in enumerate(WRIST_AXES[3:])
    )
    fingers = "\n".join(_finger_xml(f) for f in FINGERTIP_ORDER)
    return f"""
<body name="wrist" pos="{_fmt(mount_pos)}" gravcomp="1">
  {slides}{hinges}
  <inertial pos="0 0 0" mass="0.2" diaginertia="1e-3 1e-3 1e-3"/>
  <body name="base_link" quat="{_fmt(mount_quat)}" gravcomp="1">
    <site name="palm_site" size="0.003"/>
    <geom type="box" pos="{_fmt(PALM_CENTER)}" size="{_fmt(PALM_HALF)}" class="link"/>
    {fingers}
  </body>
</body>"""


def actuators_xml() -> str:
    """Position actuators: the 16 hand joints (in joint-vector order), then the 6 wrist joints."""
    names = hand_joint_names()
    hand = "".join(
        f'<position name="act_{n}" joint="{n}" kp="{FINGER_KP}" forcerange="-{FINGER_FORCE} {FINGER_FORCE}" '
        f'ctrlrange="{_limits(n)}"/>'
        for n in names
    )
    wrist = "".join(
        f'<position name="act_wrist_{a}" joint="wrist_{a}" kp="{WRIST_SLIDE_KP if i < 3 else WRIST_HINGE_KP}" '
        f'ctrlrange="{"-0.4 0.4" if i < 3 else "-1.6 1.6"}"'
        + (f' forcerange="-{WRIST_FORCE} {WRIST_FORCE}"/>' if i < 3 else "/>")
        for i, a in enumerate(WRIST_AXES)
    )
    return hand + wrist


def _limits(joint_name: str) -> str:
    for finger in _fingers().values():
        for joint in finger["joints"]:
            if joint["name"] == joint_name:
                return f"{joint['lower']} {joint['upper']}"
    raise KeyError(joint_name)


def hand_joint_names() -> list[str]:
    """The 16 hand joints in the order of the 16-D joint vector (index 0-3 ... thumb 12-15)."""
    by_index: dict[int, str] = {}
    for finger in _fingers().values():
        for index, joint in zip(finger["joint_indices"], finger["joints"], strict=True):
            by_index[index] = joint["name"]
    return [by_index[i] for i in range(NUM_HAND_JOINTS)]
