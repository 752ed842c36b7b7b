"""Fixed colour scales for tactile readings, from a dataset's stats, so frames are comparable.

Shear axes (x, y) use a diverging blue-white-red scale symmetric around 0, normal force (z) a
white-to-dark-red scale from 0; each axis is scaled by its 99th percentile magnitude over the
whole dataset (``meta/stats.json`` of ``observation.tactile``), not per frame.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tdex_data.contract import AXES, NUM_PADS, TACTILE, TAXELS_PER_PAD
from tdex_data.errors import DatasetError

SCALE_FLOOR = 1e-6  # an axis that never moves keeps a finite scale
BLUE, WHITE, RED = np.array([33, 102, 172]), np.array([247, 247, 247]), np.array([178, 24, 43])


@dataclass(frozen=True)
class TactileColours:
    """Per-axis full-scale values (raw sensor units) of one dataset."""

    scale: np.ndarray  # (3,) for x, y, z

    @classmethod
    def from_stats(cls, root: Path | str) -> TactileColours:
        path = Path(root) / "meta" / "stats.json"
        try:
            stats = json.loads(path.read_text())[TACTILE]
        except (OSError, KeyError, json.JSONDecodeError) as exc:
            raise DatasetError(root, f"meta/stats.json has no usable {TACTILE} stats ({exc})") from exc
        low = np.asarray(stats["q01"], dtype=np.float64).reshape(NUM_PADS * TAXELS_PER_PAD, len(AXES))
        high = np.asarray(stats["q99"], dtype=np.float64).reshape(NUM_PADS * TAXELS_PER_PAD, len(AXES))
        scale = np.maximum(np.abs(low).max(axis=0), np.abs(high).max(axis=0))
        return cls(scale=np.maximum(scale, SCALE_FLOOR))

    def unit(self, values: np.ndarray, axis: int) -> np.ndarray:
        """Values of one axis in units of its full scale, clipped to [-1, 1]."""
        return np.clip(np.asarray(values, dtype=np.float64) / self.scale[axis], -1.0, 1.0)

    def shear(self, values: np.ndarray, axis: int) -> np.ndarray:
        """(...,) values of axis 0 or 1 -> (..., 3) uint8 RGB on the diverging scale."""
        u = self.unit(values, axis)[..., None]
        rgb = np.where(u < 0, WHITE + (BLUE - WHITE) * -u, WHITE + (RED - WHITE) * u)
        return rgb.round().astype(np.uint8)

    def normal(self, values: np.ndarray) -> np.ndarray:
        """(...,) normal-force values -> (..., 3) uint8 RGB, white at 0, dark red at full scale."""
        u = np.clip(self.unit(values, 2), 0.0, 1.0)[..., None]
        return (WHITE + (RED * 0.6 - WHITE) * u).round().astype(np.uint8)

    def axis(self, values: np.ndarray, axis: int) -> np.ndarray:
        return self.normal(values) if axis == 2 else self.shear(values, axis)
