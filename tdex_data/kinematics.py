"""Forward kinematics of the Allegro right hand: joint angles -> fingertip positions.

The numbers are the public URDF's (``assets/allegro_right_hand_kinematics.json``, BSD, see
``assets/LICENSE-allegro-kinematics.txt``). As Open-Teach's ``AllegroKDL`` does, angles are
clipped to the joint limits before FK. A fingertip is the origin of the URDF tip frame
(``link_{3,7,11,15}.0_tip``) in ``base_link`` (the palm), in metres; the 12-D vector is
``[index xyz, middle xyz, ring xyz, thumb xyz]`` (`contract.FINGERTIP_ORDER`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from tdex_data.contract import FINGERTIP_ORDER, NUM_HAND_JOINTS

KINEMATICS_FILE = Path(__file__).parent / "assets" / "allegro_right_hand_kinematics.json"
FK_BLOCK_ROWS = 16384  # joint vectors transformed at once; keeps FK memory flat in recording length


def _rpy_matrix(rpy: list[float]) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _transform(xyz: list[float], rpy: list[float]) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = _rpy_matrix(rpy)
    t[:3, 3] = xyz
    return t


def _axis_rotations(axis: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Batched homogeneous rotations about a unit ``axis`` by angles ``q`` (N,) -> (N, 4, 4)."""
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    s, c = np.sin(q)[:, None, None], np.cos(q)[:, None, None]
    out = np.zeros((len(q), 4, 4))
    out[:, :3, :3] = np.eye(3) + s * kx + (1 - c) * (kx @ kx)  # Rodrigues
    out[:, 3, 3] = 1.0
    return out


@dataclass(frozen=True)
class _Finger:
    name: str
    joint_indices: tuple[int, ...]
    origins: tuple[np.ndarray, ...]  # fixed parent->joint transforms (4, 4)
    axes: tuple[np.ndarray, ...]
    tip: np.ndarray  # fixed last-link->tip transform (4, 4)


@dataclass(frozen=True)
class HandKinematics:
    """The hand's chains and joint limits, read once from the packaged JSON."""

    fingers: tuple[_Finger, ...]
    lower: np.ndarray  # (16,) rad
    upper: np.ndarray  # (16,) rad

    def chain_points(self, q: np.ndarray) -> np.ndarray:
        """Joint origins and tip of every finger for joint angles ``q`` (N, 16), radians.

        Returns float64 (N, 4, 5, 3), metres in the palm frame: fingers in
        `contract.FINGERTIP_ORDER`, points the four joint origins then the tip. Angles outside
        the limits are clipped first, as Open-Teach does.
        """
        q = np.atleast_2d(np.asarray(q, dtype=np.float64))
        if q.shape[1] != NUM_HAND_JOINTS:
            raise ValueError(f"expected joint vectors of {NUM_HAND_JOINTS} values, got shape {q.shape}")
        q = np.clip(q, self.lower, self.upper)
        points = np.empty((len(q), len(self.fingers), 5, 3))
        for start in range(0, len(q), FK_BLOCK_ROWS):  # blocks bound the (n, 4, 4) temporaries
            block = q[start : start + FK_BLOCK_ROWS]
            for f, finger in enumerate(self.fingers):
                pose = np.broadcast_to(np.eye(4), (len(block), 4, 4))
                for j, (origin, axis, joint) in enumerate(
                    zip(finger.origins, finger.axes, finger.joint_indices, strict=True)
                ):
                    pose = pose @ origin
                    points[start : start + len(block), f, j] = pose[:, :3, 3]
                    pose = pose @ _axis_rotations(axis, block[:, joint])
                points[start : start + len(block), f, 4] = (pose @ finger.tip)[:, :3, 3]
        return points

    def fingertips(self, q: np.ndarray) -> np.ndarray:
        """Fingertip positions for joint angles ``q`` (16,) or (N, 16), radians.

        Returns float64 (12,) or (N, 12), metres in the palm frame, order index, middle,
        ring, thumb (the tips of `chain_points`).
        """
        single = np.ndim(q) == 1
        tips = self.chain_points(q)[:, :, 4].reshape(-1, 3 * len(self.fingers))
        return tips[0] if single else tips


@cache
def allegro_right_hand() -> HandKinematics:
    """The Allegro right hand, loaded from ``assets/allegro_right_hand_kinematics.json``."""
    data = json.loads(KINEMATICS_FILE.read_text())
    by_name = {f["name"]: f for f in data["fingers"]}
    lower = np.zeros(NUM_HAND_JOINTS)
    upper = np.zeros(NUM_HAND_JOINTS)
    fingers = []
    for name in FINGERTIP_ORDER:
        spec = by_name[name]
        for index, joint in zip(spec["joint_indices"], spec["joints"], strict=True):
            lower[index], upper[index] = joint["lower"], joint["upper"]
        fingers.append(
            _Finger(
                name=name,
                joint_indices=tuple(spec["joint_indices"]),
                origins=tuple(_transform(j["origin_xyz"], j["origin_rpy"]) for j in spec["joints"]),
                axes=tuple(np.asarray(j["axis"], dtype=np.float64) for j in spec["joints"]),
                tip=_transform(spec["tip"]["origin_xyz"], spec["tip"]["origin_rpy"]),
            )
        )
    return HandKinematics(fingers=tuple(fingers), lower=lower, upper=upper)


def fingertips(q: np.ndarray) -> np.ndarray:
    """Fingertip positions (m) of the Allegro right hand; see `HandKinematics.fingertips`."""
    return allegro_right_hand().fingertips(q)
