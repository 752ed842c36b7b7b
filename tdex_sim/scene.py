"""The simulated scene: table, hand on its wrist, objects, cameras, and the physics options.

Physics runs at 500 Hz (`TIMESTEP`). Rendering is set up for a software renderer: no
anti-aliasing and no shadows (``<quality offsamples="0" shadowsize="0"/>``), offscreen through
EGL (``MUJOCO_GL=egl``, Mesa on these machines).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tdex_sim.hand import actuators_xml, hand_xml, pads

TIMESTEP = 0.002  # s: 500 Hz physics
MOUNT_POS = (-0.12, 0.0, 0.16)  # wrist origin above the table top (z = 0), m
MOUNT_QUAT = (0.7071067811865476, 0.0, 0.7071067811865476, 0.0)  # palm faces down, fingers along +x
CAMERAS = {  # name -> (position, xyaxes): a front-side view and a top view of the work area
    "cam_0": ((0.32, -0.34, 0.30), (0.73, 0.68, 0.0, -0.33, 0.36, 0.87)),
    "cam_1": ((0.02, 0.0, 0.55), (0.0, -1.0, 0.0, 1.0, 0.0, 0.0)),
}


@dataclass(frozen=True)
class SceneObject:
    """A free object on the table: a box or a cylinder, with its mass and friction."""

    name: str
    shape: str  # box | cylinder
    size: tuple[float, ...]  # MuJoCo geom size (half extents; cylinder: radius, half height), m
    pos: tuple[float, float, float]  # initial centre, m
    rgba: tuple[float, float, float, float] = (0.8, 0.3, 0.2, 1.0)
    mass: float = 0.1  # kg
    friction: float = 0.9


@dataclass(frozen=True)
class Scene:
    """What `build_model` puts on the table."""

    objects: tuple[SceneObject, ...] = field(default_factory=tuple)
    fixtures: str = ""  # MJCF bodies added to the world as they are (a task's articulated objects)


def _object_xml(obj: SceneObject) -> str:
    size = " ".join(f"{v:.6g}" for v in obj.size)
    pos = " ".join(f"{v:.6g}" for v in obj.pos)
    rgba = " ".join(f"{v:.3g}" for v in obj.rgba)
    return (
        f'<body name="{obj.name}" pos="{pos}"><freejoint name="{obj.name}_free"/>'
        f'<geom name="{obj.name}_geom" type="{obj.shape}" size="{size}" rgba="{rgba}" mass="{obj.mass}" '
        f'friction="{obj.friction} 0.01 0.001" class="object"/></body>'
    )


def scene_xml(scene: Scene) -> str:
    """The whole MJCF document of a scene."""
    cameras = "".join(
        f'<camera name="{name}" pos="{" ".join(map(str, pos))}" xyaxes="{" ".join(map(str, axes))}" fovy="55"/>'
        for name, (pos, axes) in CAMERAS.items()
    )
    touch = "".join(f'<touch name="touch{p.sensor:02d}" site="pad{p.sensor:02d}_site"/>' for p in pads())
    objects = "".join(_object_xml(o) for o in scene.objects) + scene.fixtures
    return f"""
<mujoco model="tdex_allegro">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{TIMESTEP}" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual><quality offsamples="0" shadowsize="0"/><global offwidth="640" offheight="480"/></visual>
  <default>
    <joint damping="0.05" armature="0.002"/>
    <!-- hand geoms (contype 2) touch the world and objects (conaffinity 1 | 2) but not each other -->
    <default class="link"><geom rgba="0.15 0.15 0.17 1" density="1100" friction="1.0 0.01 0.001"
      contype="2" conaffinity="1"/></default>
    <default class="pad"><geom rgba="0.9 0.9 0.95 1" density="1100" friction="1.2 0.01 0.001"
      solref="0.004 1" solimp="0.9 0.95 0.001" contype="2" conaffinity="1"/></default>
    <default class="object"><geom condim="4" contype="1" conaffinity="3"/></default>
  </default>
  <worldbody>
    <light pos="0 -0.3 1.2" dir="0 0.2 -1" diffuse="0.9 0.9 0.9"/>
    <geom name="table" type="box" pos="0.05 0 -0.02" size="0.4 0.4 0.02" rgba="0.55 0.45 0.35 1"
      contype="1" conaffinity="3"/>
    {cameras}
    {hand_xml(MOUNT_POS, MOUNT_QUAT)}
    {objects}
  </worldbody>
  <actuator>{actuators_xml()}</actuator>
  <sensor>{touch}</sensor>
</mujoco>"""


def build_model(scene: Scene | None = None):  # -> mujoco.MjModel
    """Compile a scene (default: the hand over an empty table)."""
    import mujoco

    return mujoco.MjModel.from_xml_string(scene_xml(scene or Scene()))


def default_objects(rng: np.random.Generator) -> tuple[SceneObject, ...]:
    """A few boxes and cylinders within the hand's reach, placed by ``rng`` (for play)."""
    objects = []
    shapes = [("box", (0.025, 0.025, 0.025)), ("cylinder", (0.022, 0.04)), ("box", (0.035, 0.02, 0.015))]
    for i, (shape, size) in enumerate(shapes):
        x, y = rng.uniform(0.0, 0.1), (i - 1) * 0.075 + rng.uniform(-0.01, 0.01)  # one lane each: no overlap
        height = size[2] if shape == "box" else size[1]
        colour = (0.3 + 0.6 * rng.random(), 0.3 + 0.6 * rng.random(), 0.3 + 0.6 * rng.random(), 1.0)
        objects.append(SceneObject(f"object{i}", shape, size, (x, y, height + 0.001), colour, mass=0.08))
    return tuple(objects)


def wrist_targets(position: np.ndarray, quat_xyzw: np.ndarray) -> np.ndarray:
    """The 6 wrist joint targets that put the palm (``base_link``) at a world pose.

    The arm part of a dataset action is the palm's position and orientation (x, y, z, w), as
    recorded; the wrist's slides carry the position, and its hinges (about world x, y, z, in
    that order) compose R_palm = Rx(a) Ry(b) Rz(c) R_mount.
    """
    x, y, z, w = np.asarray(quat_xyzw, dtype=np.float64) / np.linalg.norm(quat_xyzw)
    palm = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    mw, mx, my, mz = MOUNT_QUAT
    mount = np.array(
        [
            [1 - 2 * (my * my + mz * mz), 2 * (mx * my - mz * mw), 2 * (mx * mz + my * mw)],
            [2 * (mx * my + mz * mw), 1 - 2 * (mx * mx + mz * mz), 2 * (my * mz - mx * mw)],
            [2 * (mx * mz - my * mw), 2 * (my * mz + mx * mw), 1 - 2 * (mx * mx + my * my)],
        ]
    )
    m = palm @ mount.T
    b = np.arcsin(np.clip(m[0, 2], -1.0, 1.0))
    a = np.arctan2(-m[1, 2], m[2, 2])
    c = np.arctan2(-m[0, 1], m[0, 0])
    return np.concatenate([np.asarray(position, dtype=np.float64) - np.array(MOUNT_POS), [a, b, c]])
