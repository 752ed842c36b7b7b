"""The grasp from above that the bottle-cap and cup experts share: thumb against three fingers.

With the palm facing down, half-curled fingers and an opposed thumb straddle an object below the
palm; closing them past its surface squeezes it (the position actuators press with their torque
limit). `GRASP_OFFSET` is where the grasped object's centre sits relative to the palm, which is
also the wrist's rotation centre, so turning the wrist about z with `palm_for` keeps the grasp
on the object's axis.
"""

from __future__ import annotations

import numpy as np

from tdex_sim.scene import MOUNT_POS

GRASP_OFFSET = np.array([0.012, 0.0, -0.094])  # m: the object's centre in the grasp, from the palm
PREGRASP = np.array([0.0, 0.55, 0.5, 0.4] * 3 + [1.3, 0.4, 0.35, 0.3])  # fingers half curled, thumb opposed
GRASP = np.array([0.0, 1.15, 1.0, 0.8] * 3 + [1.35, 0.85, 0.75, 0.65])  # closed past the object: it squeezes


def grasp_wrist(centre: np.ndarray, angle: float = 0.0, lift: float = 0.0) -> np.ndarray:
    """Wrist targets that put the grasp on ``centre`` (m, world), turned by ``angle`` about z, ``lift`` higher."""
    c, s = np.cos(angle), np.sin(angle)
    offset = np.array([c * GRASP_OFFSET[0] - s * GRASP_OFFSET[1], s * GRASP_OFFSET[0] + c * GRASP_OFFSET[1]])
    palm = np.array([centre[0] - offset[0], centre[1] - offset[1], centre[2] - GRASP_OFFSET[2] + lift])
    return np.concatenate([palm - np.array(MOUNT_POS), [0.0, 0.0, angle]])
