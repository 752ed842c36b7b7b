"""Spatial subsampling of hand-state samples, as in T-Dex (play 1 cm, demonstrations 2 cm).

From the last kept sample r, the next kept sample is the first later i with

- ``combined``: ||FK(q_i) - FK(q_r)|| + ||p_i - p_r|| > threshold
- ``separate``: ||FK(q_i) - FK(q_r)|| > threshold  or  ||p_i - p_r|| > 2 * threshold

where FK is the 12-D fingertip vector and p the arm xyz aligned to the hand sample, both in
metres. The first candidate is always kept. The scan is sequential by definition; it is done
in growing windows so each distance is computed once, vectorised.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

Rule = Literal["combined", "separate", "none"]
RULES: tuple[Rule, ...] = ("combined", "separate", "none")
FIRST_WINDOW = 64  # candidates examined at once after a kept sample; doubles while nothing is kept


def _exceeds(
    fingertips: np.ndarray, arm_xyz: np.ndarray, r: int, window: slice, threshold: float, rule: Rule
) -> np.ndarray:
    hand = np.linalg.norm(fingertips[window] - fingertips[r], axis=1)
    arm = np.linalg.norm(arm_xyz[window] - arm_xyz[r], axis=1)
    if rule == "combined":
        return hand + arm > threshold
    if rule == "separate":
        return (hand > threshold) | (arm > 2.0 * threshold)
    raise ValueError(f"rule {rule!r} is not a spatial rule")


def spatial_keep(
    fingertips: np.ndarray, arm_xyz: np.ndarray, threshold_m: float, rule: Rule = "combined"
) -> np.ndarray:
    """Indices (int64, ascending) of the candidates kept by a spatial rule.

    ``fingertips`` is (N, 12) and ``arm_xyz`` (N, 3), both metres, one row per candidate in
    time order. ``threshold_m`` is the threshold in metres (1 cm = 0.01).
    """
    fingertips = np.asarray(fingertips, dtype=np.float64)
    arm_xyz = np.asarray(arm_xyz, dtype=np.float64)
    n = len(fingertips)
    if len(arm_xyz) != n:
        raise ValueError(f"{n} fingertip rows but {len(arm_xyz)} arm rows")
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    if threshold_m < 0:
        raise ValueError("threshold must be non-negative")
    kept = [0]
    r, start, width = 0, 1, FIRST_WINDOW
    while start < n:
        stop = min(start + width, n)
        hit = _exceeds(fingertips, arm_xyz, r, slice(start, stop), threshold_m, rule)
        if hit.any():
            r = start + int(np.argmax(hit))
            kept.append(r)
            start, width = r + 1, FIRST_WINDOW
        else:
            start, width = stop, width * 2
    return np.asarray(kept, dtype=np.int64)
