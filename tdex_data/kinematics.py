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


def rpy_matrix(rpy: list[float]) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _cross_matrix(axis: list[float]) -> np.ndarray:
    """K with K @ v = k x v for the unit vector k along ``axis``."""
    k = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    return np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])


def _times(rotations: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """(n, 3, 3) @ (3, 3) or (n, 3, 3) @ (3,) as one BLAS call instead of n small products."""
    n = len(rotations)
    out = np.ascontiguousarray(rotations).reshape(3 * n, 3) @ matrix
    return out.reshape(n, 3, 3) if matrix.ndim == 2 else out.reshape(n, 3)


@dataclass(frozen=True)
class _Joint:
    """A revolute joint: the fixed parent->joint transform, then Rot(axis, q)."""

    index: int  # position in the 16-D joint vector
    rotation: np.ndarray  # (3, 3) from origin_rpy
    translation: np.ndarray  # (3,) origin_xyz, metres
    cross: np.ndarray  # (3, 3) K of the axis; Rot(axis, q) = I + sin(q) K + (1 - cos(q)) K^2 (Rodrigues)
    cross2: np.ndarray  # (3, 3) K^2


@dataclass(frozen=True)
class _Finger:
    name: str
    joints: tuple[_Joint, ...]
    tip: np.ndarray  # (3,) tip frame origin in the last link, metres (the tip joint is fixed, no rotation)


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
        for start in range(0, len(q), FK_BLOCK_ROWS):  # blocks bound the temporaries
            block = q[start : start + FK_BLOCK_ROWS]
            out = points[start : start + len(block)]
            for f, finger in enumerate(self.fingers):
                rotation = np.broadcast_to(np.eye(3), (len(block), 3, 3))
                position = np.zeros((len(block), 3))
                for j, joint in enumerate(finger.joints):
                    position = position + _times(rotation, joint.translation)
                    out[:, f, j] = position
                    fixed = _times(rotation, joint.rotation)
                    sin, cos = np.sin(block[:, joint.index]), np.cos(block[:, joint.index])
                    rotation = (
                        fixed
                        + sin[:, None, None] * _times(fixed, joint.cross)
                        + (1.0 - cos)[:, None, None] * _times(fixed, joint.cross2)
                    )
                out[:, f, 4] = position + _times(rotation, finger.tip)
        return points

    def fingertips(self, q: np.ndarray) -> np.ndarray:
        """Fingertip positions for joint angles ``q`` (16,) or (N, 16), radians.

        Returns float64 (12,) or (N, 12), metres in the palm frame, order index, middle,
        ring, thumb (the tips of `chain_points`).
        """
        single = np.ndim(q) == 1
        tips = self.chain_points(q)[:, :, 4].reshape(-1, 3 * len(self.fingers))
        return tips[0] if single else tips


def _joint(index: int, spec: dict) -> _Joint:
    cross = _cross_matrix(spec["axis"])
    return _Joint(
        index=index,
        rotation=rpy_matrix(spec["origin_rpy"]),
        translation=np.asarray(spec["origin_xyz"], dtype=np.float64),
        cross=cross,
        cross2=cross @ cross,
    )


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
        if any(spec["tip"]["origin_rpy"]):
            raise ValueError(f"{KINEMATICS_FILE}: the {name} tip frame is expected to have no rotation")
        joints = tuple(_joint(i, j) for i, j in zip(spec["joint_indices"], spec["joints"], strict=True))
        fingers.append(_Finger(name=name, joints=joints, tip=np.asarray(spec["tip"]["origin_xyz"], dtype=np.float64)))
    return HandKinematics(fingers=tuple(fingers), lower=lower, upper=upper)


def fingertips(q: np.ndarray) -> np.ndarray:
    """Fingertip positions (m) of the Allegro right hand; see `HandKinematics.fingertips`."""
    return allegro_right_hand().fingertips(q)
