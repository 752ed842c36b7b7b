"""Per-channel stats of sampled RGB frames, in the layout of LeRobot's ``stats.json``.

LeRobot samples ``sample_indices(n)`` frames of each episode, strides them to about 150 px and
feeds them to a 5000-bin running histogram. RGB frames are uint8, so a 256-bin histogram per
channel holds the sampled pixels exactly: `RgbHistogram` accumulates one while the frames are
encoded (no frame is kept) and gives min, max, mean, std and the quantiles exactly (the
quantile is the smallest value whose cumulative count reaches q of the pixels), scaled to
[0, 1] as LeRobot stores RGB stats. ``count`` is the number of sampled frames, as LeRobot's.
"""

from __future__ import annotations

import numpy as np

QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)  # LeRobot's DEFAULT_QUANTILES, keys q01 ... q99
LEVELS = 256  # uint8 values
SCALE = 255.0  # LeRobot stores RGB stats in [0, 1]


class RgbHistogram:
    """Exact per-channel histogram of the RGB frames added to it."""

    def __init__(self) -> None:
        self.counts = np.zeros((3, LEVELS), dtype=np.int64)
        self.frames = 0

    def add(self, rgb: np.ndarray) -> None:
        """Add one (h, w, 3) uint8 frame."""
        if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
            raise ValueError(f"expected an (h, w, 3) uint8 frame, got {rgb.shape} {rgb.dtype}")
        for channel in range(3):
            self.counts[channel] += np.bincount(rgb[..., channel].ravel(), minlength=LEVELS)
        self.frames += 1

    def stats(self) -> dict[str, np.ndarray]:
        """``min, max, mean, std, count, q01 ... q99``; values (3, 1, 1) in [0, 1], count (1,)."""
        if self.frames == 0:
            raise ValueError("no frame was added")
        values = np.arange(LEVELS, dtype=np.float64)
        pixels = self.counts.sum(axis=1)
        mean = self.counts @ values / pixels
        variance = self.counts @ values**2 / pixels - mean**2
        seen = self.counts > 0
        cumulative = np.cumsum(self.counts, axis=1)

        def per_channel(x: np.ndarray) -> np.ndarray:
            return (np.asarray(x, dtype=np.float64) / SCALE).reshape(3, 1, 1)

        out = {
            "min": per_channel(seen.argmax(axis=1)),
            "max": per_channel(LEVELS - 1 - seen[:, ::-1].argmax(axis=1)),
            "mean": per_channel(mean),
            "std": per_channel(np.sqrt(np.maximum(variance, 0.0))),
            "count": np.array([self.frames]),
        }
        for q in QUANTILES:
            level = np.array([np.searchsorted(cumulative[c], q * pixels[c]) for c in range(3)])
            out[f"q{round(q * 100):02d}"] = per_channel(level)
        return out
