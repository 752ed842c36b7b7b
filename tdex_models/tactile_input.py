"""The tactile inputs of the encoders, computed from ``observation.tactile`` (N, 720) in torch.

T-Dex feeds its encoders the 16x16x3 whole-hand tactile image (`tdex_data.tactile_image`),
normalised with the original fixed scaling: clamp to +-1000, then map to [0, 1] (0 -> 0.5).
The ablations of the paper use other views of the same 720 values: 45 channels of 4x4
(stacked), one 4x4x3 image per pad (shared), the raw vector, and the image with its pads put
at a fixed, seeded permutation of the block positions (shuffled). Every view here is a pure
function of the batch, so it runs on whatever device the batch is on.

The original code resized the 16x16 image to 224 bilinearly *before* clamping, blending block
borders with unclamped values; `resize` runs after normalisation, the cleaner order, and says
so (REFERENCE.md §2).
"""

from __future__ import annotations

from functools import cache

import numpy as np
import torch
import torch.nn.functional as F

from tdex_data.contract import AXES, NUM_PADS, TACTILE_DIM, TAXEL_GRID
from tdex_data.tactile_image import CLAMP, IMAGE_SIZE, tactile_image

NUM_AXES = len(AXES)


@cache
def _image_index() -> torch.Tensor:
    """(3 * 16 * 16,) index into [0, tactile...] for the (3, 16, 16) image; 0 is the zero pad.

    Derived from `tdex_data.tactile_image` itself (applied to 1..720), so the layout is defined
    in one place.
    """
    positions = tactile_image(np.arange(1, TACTILE_DIM + 1, dtype=np.int64))  # (16, 16, 3), 0 = zero pad
    return torch.from_numpy(np.ascontiguousarray(positions.transpose(2, 0, 1)).reshape(-1))


def normalize(tactile: torch.Tensor) -> torch.Tensor:
    """The original fixed scaling: clamp to +-1000, map to [0, 1]; same shape, float32."""
    return (tactile.float().clamp(-CLAMP, CLAMP) + CLAMP) / (2 * CLAMP)


def pad_permutation(seed: int) -> torch.Tensor:
    """A fixed permutation of the 15 pads for the ``shuffled`` ablation, from ``seed``."""
    generator = torch.Generator().manual_seed(seed)
    return torch.randperm(NUM_PADS, generator=generator)


def permute_pads(tactile: torch.Tensor, permutation: torch.Tensor) -> torch.Tensor:
    """(N, 720) with pad ``permutation[p]`` moved to the position of pad p."""
    pads = tactile.reshape(len(tactile), NUM_PADS, -1)
    return pads[:, permutation.to(tactile.device)].reshape(len(tactile), TACTILE_DIM)


def image(tactile: torch.Tensor) -> torch.Tensor:
    """(N, 720) -> normalised (N, 3, 16, 16) tactile images, channels x, y, z; the zero pad is 0.5."""
    values = normalize(tactile)
    padded = torch.cat([torch.full_like(values[:, :1], 0.5), values], dim=1)  # index 0: zero pad
    index = _image_index().to(values.device)
    return padded[:, index].reshape(len(values), NUM_AXES, IMAGE_SIZE, IMAGE_SIZE)


def resize(images: torch.Tensor, size: int) -> torch.Tensor:
    """Bilinear resize of (N, C, H, W) images to ``size`` x ``size`` (after normalisation)."""
    if images.shape[-1] == size and images.shape[-2] == size:
        return images
    return F.interpolate(images, size=(size, size), mode="bilinear", align_corners=False)


@cache
def _value_index() -> torch.Tensor:
    """(720,) position in the flattened (3, 16, 16) image of each tactile value."""
    index = _image_index()
    order = torch.argsort(index)  # position 0.. of each value 0 (zero pad) ... 720
    return order[index[order] > 0]


def values_from_image(images: torch.Tensor) -> torch.Tensor:
    """Normalised (N, 3, 16, 16) images -> the normalised (N, 720) values they show (inverse of `image`)."""
    return images.reshape(len(images), -1)[:, _value_index().to(images.device)]


def stacked_values(values: torch.Tensor) -> torch.Tensor:
    """Normalised (N, 720) -> (N, 45, 4, 4): pads x axes as channels over the 4x4 taxel grid."""
    grid = values.reshape(len(values), NUM_PADS, TAXEL_GRID, TAXEL_GRID, NUM_AXES)
    return grid.permute(0, 1, 4, 2, 3).reshape(len(values), NUM_PADS * NUM_AXES, TAXEL_GRID, TAXEL_GRID)


def stacked(tactile: torch.Tensor) -> torch.Tensor:
    """(N, 720) raw -> normalised (N, 45, 4, 4)."""
    return stacked_values(normalize(tactile))


def per_pad(tactile: torch.Tensor) -> torch.Tensor:
    """(N, 720) raw -> normalised (N, 15, 3, 4, 4): one 3-channel 4x4 image per pad."""
    return stacked(tactile).reshape(len(tactile), NUM_PADS, NUM_AXES, TAXEL_GRID, TAXEL_GRID)
