"""The non-learned tactile features of the T-Dex ablations: PCA of the raw vector, per-pad sums.

Both are fitted on play data and then fixed, like an encoder's weights:

- `PcaFeatures`: the first components (100 by default, ~94-95 % of the variance of the paper's
  play set) of the raw 720-vector, centred on the play mean; keeps the explained-variance curve.
- `SumFeatures`: per pad and axis, the sum over the 16 taxels (45-D), z-scored with the play
  set's mean and std.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tdex_data.contract import AXES, NUM_PADS, TACTILE_DIM, TAXELS_PER_PAD

PCA_COMPONENTS = 100  # the paper's PCA ablation
STD_FLOOR = 1e-6  # a constant sum (a pad that never touches anything) keeps a finite z-score


def _check(tactile: np.ndarray) -> np.ndarray:
    tactile = np.asarray(tactile, dtype=np.float64)
    if tactile.ndim != 2 or tactile.shape[1] != TACTILE_DIM:
        raise ValueError(f"expected tactile rows of shape (N, {TACTILE_DIM}), got {tactile.shape}")
    return tactile


@dataclass
class PcaFeatures:
    """Principal components of raw tactile vectors."""

    mean: np.ndarray  # (720,)
    components: np.ndarray  # (k, 720), rows orthonormal, by decreasing variance
    explained_variance_ratio: np.ndarray  # (720,) or fewer: every component's share, decreasing

    @classmethod
    def fit(cls, tactile: np.ndarray, components: int = PCA_COMPONENTS) -> PcaFeatures:
        """Fit on (N, 720) raw tactile rows (N >= 2)."""
        data = _check(tactile)
        if len(data) < 2 or not 1 <= components <= min(data.shape):
            raise ValueError(f"cannot fit {components} components on {len(data)} rows")
        mean = data.mean(axis=0)
        _, singular, vt = np.linalg.svd(data - mean, full_matrices=False)
        variance = singular**2
        return cls(mean=mean, components=vt[:components], explained_variance_ratio=variance / variance.sum())

    @property
    def dim(self) -> int:
        return len(self.components)

    def transform(self, tactile: np.ndarray) -> np.ndarray:
        """(N, 720) -> (N, k) float32 projections."""
        return ((_check(tactile) - self.mean) @ self.components.T).astype(np.float32)

    def explained(self) -> float:
        """Share of the variance the kept components explain."""
        return float(self.explained_variance_ratio[: self.dim].sum())


def pad_axis_sums(tactile: np.ndarray) -> np.ndarray:
    """(N, 720) -> (N, 45): per pad and axis, the sum over its 16 taxels (pad-major)."""
    data = _check(tactile).reshape(-1, NUM_PADS, TAXELS_PER_PAD, len(AXES))
    return data.sum(axis=2).reshape(len(data), NUM_PADS * len(AXES))


@dataclass
class SumFeatures:
    """Z-scored per-pad, per-axis sums."""

    mean: np.ndarray  # (45,)
    std: np.ndarray  # (45,)

    @classmethod
    def fit(cls, tactile: np.ndarray) -> SumFeatures:
        sums = pad_axis_sums(tactile)
        return cls(mean=sums.mean(axis=0), std=np.maximum(sums.std(axis=0), STD_FLOOR))

    @property
    def dim(self) -> int:
        return len(self.mean)

    def transform(self, tactile: np.ndarray) -> np.ndarray:
        return ((pad_axis_sums(tactile) - self.mean) / self.std).astype(np.float32)
