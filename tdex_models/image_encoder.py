"""The camera-image encoder of T-Dex: an ImageNet backbone trained with BYOL on demo frames.

``forward(frames (N, H, W, 3) uint8 RGB) -> features (N, feature_dim)``. The paper uses
ResNet-18 (512-D), trained on the task's demonstration images only; AlexNet (9216-D) is the
other choice. Frames are resized to ``image_size`` (224 as torchvision's ImageNet models;
smaller sizes cost quadratically less and are what the CPU defaults of `make demo` use), scaled
to [0, 1] (where the augmentations act), then ImageNet-normalised.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import torch

from tdex_models.config import IMAGE_ENCODERS
from tdex_models.encoders import (
    IMAGENET_INPUT,
    IMAGENET_MEAN,
    IMAGENET_STD,
    FeatureEncoder,
    check_layer,
    imagenet_backbone,
)
from tdex_models.tactile_input import resize

MIN_IMAGE_SIZE = 32  # ResNet-18 halves the side five times; AlexNet's avgpool adapts


@dataclass(frozen=True)
class ImageEncoderSpec:
    """What is needed to rebuild an image encoder: stored with every checkpoint."""

    name: str = "resnet18"
    image_size: int = IMAGENET_INPUT  # side of the square network input, px
    layer: str = "last"  # which layer's output is the feature (tdex_models.encoders.FEATURE_LAYERS)

    def __post_init__(self) -> None:
        check_layer(self.name, self.layer)
        if self.name not in IMAGE_ENCODERS:
            raise ValueError(f"unknown image encoder {self.name!r}; choose one of {', '.join(IMAGE_ENCODERS)}")
        if self.image_size < MIN_IMAGE_SIZE:
            raise ValueError(f"image_size must be >= {MIN_IMAGE_SIZE} px, got {self.image_size}")


class ImageEncoder(FeatureEncoder):
    """ImageNet backbone on RGB camera frames; see the module docstring."""

    mean: torch.Tensor  # (1, 3, 1, 1) ImageNet normalisation
    std: torch.Tensor

    def __init__(self, spec: ImageEncoderSpec, weights: str | Path = "none"):
        super().__init__()
        self.spec = spec
        self.body, self.feature_dim = imagenet_backbone(spec.name, weights, spec.layer)
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1))
        self.register_buffer("std", torch.tensor(IMAGENET_STD).view(1, 3, 1, 1))

    def images(self, frames: torch.Tensor) -> torch.Tensor:
        """(N, H, W, 3) uint8 -> (N, 3, S, S) float in [0, 1], S = image_size."""
        if frames.ndim != 4 or frames.shape[-1] != 3:
            raise ValueError(f"expected frames of shape (N, H, W, 3), got {tuple(frames.shape)}")
        return resize(frames.permute(0, 3, 1, 2).float() / 255.0, self.spec.image_size)

    def encode_images(self, images: torch.Tensor) -> torch.Tensor:
        return self.body((images - self.mean) / self.std)
