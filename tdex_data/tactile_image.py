"""The 16x16x3 whole-hand tactile image of T-Dex, computed from the 720-value tactile vector.

One all-zero pad is put in front of the 15 real pads, giving 16 pads. Column block c (pixels
4c..4c+3) holds padded pads 4c..4c+3 from top to bottom, so block (row b, column c) shows
sensor 4c + b - 1 (REFERENCE.md §2):

```
            cols 0-3   cols 4-7   cols 8-11  cols 12-15
            (thumb)    (index)    (middle)   (ring)
rows 0-3      Z          s3         s7         s11
rows 4-7      s0         s4         s8         s12
rows 8-11     s1         s5         s9         s13
rows 12-15    s2         s6         s10        s14
```

Inside a pad, taxel = row * 4 + col. This is a view of ``observation.tactile``, never a stored
column.
"""

from __future__ import annotations

import numpy as np

from tdex_data.contract import AXES, NUM_PADS, TACTILE_DIM, TAXEL_GRID

IMAGE_PADS = 4  # pad blocks per image side
IMAGE_SIZE = IMAGE_PADS * TAXEL_GRID  # 16 pixels
CLAMP = 1000.0  # original normalisation: clamp to +-1000, then (v + 1000) / 2000


def pad_block(sensor: int) -> tuple[int, int]:
    """``(block_row, block_col)`` of a sensor pad in the tactile image."""
    if not 0 <= sensor < NUM_PADS:
        raise ValueError(f"sensor must be in 0..{NUM_PADS - 1}")
    padded = sensor + 1  # the zero pad comes first
    return padded % IMAGE_PADS, padded // IMAGE_PADS


def block_sensor_table() -> np.ndarray:
    """(4, 4) int table of the sensor shown in each block; -1 marks the zero pad."""
    table = np.full((IMAGE_PADS, IMAGE_PADS), -1, dtype=np.int64)
    for sensor in range(NUM_PADS):
        table[pad_block(sensor)] = sensor
    return table


def tactile_image(tactile: np.ndarray) -> np.ndarray:
    """The tactile image of one sample (720,) or a batch (N, 720): (16, 16, 3) or (N, 16, 16, 3).

    Values keep the dtype and units of the input (no normalisation); the zero pad is 0.
    """
    tactile = np.asarray(tactile)
    single = tactile.ndim == 1
    batch = np.atleast_2d(tactile)
    if batch.shape[1] != TACTILE_DIM:
        raise ValueError(f"expected {TACTILE_DIM} tactile values, got shape {tactile.shape}")
    pads = batch.reshape(len(batch), NUM_PADS, TAXEL_GRID, TAXEL_GRID, len(AXES))
    padded = np.concatenate([np.zeros_like(pads[:, :1]), pads], axis=1)  # (N, 16 pads, 4, 4, 3)
    # pad p sits at block (p % 4, p // 4): index pads as [col_block, row_block] then swap.
    grid = padded.reshape(len(batch), IMAGE_PADS, IMAGE_PADS, TAXEL_GRID, TAXEL_GRID, len(AXES))
    image = grid.transpose(0, 2, 3, 1, 4, 5).reshape(len(batch), IMAGE_SIZE, IMAGE_SIZE, len(AXES))
    return image[0] if single else image


def normalize(image: np.ndarray) -> np.ndarray:
    """The original fixed scaling: clamp to +-1000, map to [0, 1] (0 -> 0.5), float32."""
    return ((np.clip(image, -CLAMP, CLAMP) + CLAMP) / (2 * CLAMP)).astype(np.float32)
