"""Tactile encoders of T-Dex and its ablations, selectable by name.

Learned encoders (trained with BYOL in a later stage) map ``observation.tactile`` (N, 720) to
features (N, D):

| name | input | network | D |
|---|---|---|---|
| ``alexnet`` | image, resized to 224 | torchvision AlexNet up to its avgpool (the paper's choice) | 9216 |
| ``resnet18`` | image, resized to 224 | torchvision ResNet-18 without its classifier | 512 |
| ``cnn3`` | image at its native 16x16 | three 3x3 conv layers | 128 |
| ``stacked`` | 45 channels of 4x4 | two 3x3 conv layers | 128 |
| ``shared`` | one 4x4x3 image per pad | one small CNN shared by the 15 pads, outputs concatenated | 15 x 16 |
| ``raw`` | the 720-vector | MLP 720 -> 512 -> 256 | 256 |

Every image encoder takes ``shuffle_seed`` for the "shuffled pads" ablation: the pads are put at
a fixed, seeded permutation of the block positions, stored with the model. ``weights`` is
``"none"`` (random initialisation, the default: these machines cannot download), ``"imagenet"``
(torchvision's own mechanism: works where the weights are cached under ``$TORCH_HOME`` or
reachable) or a path to a state dict.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
from torch import nn

from tdex_data.contract import NUM_PADS, TACTILE_DIM
from tdex_models import tactile_input
from tdex_models.config import ENCODERS

IMAGENET_INPUT = 224  # torchvision's ImageNet models see 224x224 inputs
IMAGENET_MEAN = (0.485, 0.456, 0.406)  # applied after the fixed [0, 1] scaling, as the original
IMAGENET_STD = (0.229, 0.224, 0.225)
# Feature layers: "last" is the network's output before the BYOL projector (AlexNet: the 9216-D
# avgpool output, the paper's "layer -2"; ResNet-18: the 512-D pooled output). AlexNet can also
# hand over its first or second classifier layer (4096-D, after ReLU), as other T-Dex configs did.
FEATURE_LAYERS = {"alexnet": ("last", "fc6", "fc7")}
ALEXNET_FC_DIM = 4096


def check_layer(name: str, layer: str) -> None:
    layers = FEATURE_LAYERS.get(name, ("last",))
    if layer not in layers:
        raise ValueError(f"encoder {name!r} has feature layers {', '.join(layers)}; got {layer!r}")


@dataclass(frozen=True)
class EncoderSpec:
    """What is needed to rebuild an encoder: stored with every checkpoint."""

    name: str
    shuffle_seed: int | None = None  # None: pads at their true positions
    layer: str = "last"  # which layer's output is the feature, see FEATURE_LAYERS

    def __post_init__(self) -> None:
        if self.name not in ENCODERS:
            raise ValueError(f"unknown tactile encoder {self.name!r}; choose one of {', '.join(ENCODERS)}")
        check_layer(self.name, self.layer)
        if self.shuffle_seed is not None and self.name == "raw":
            raise ValueError("the shuffled-pads ablation applies to image encoders, not 'raw'")


def _conv_stack(channels: list[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for c_in, c_out in itertools.pairwise(channels):
        layers += [nn.Conv2d(c_in, c_out, kernel_size=3, padding=1), nn.BatchNorm2d(c_out), nn.ReLU(inplace=True)]
    return nn.Sequential(*layers)


class FeatureEncoder(nn.Module):
    """What BYOL trains: ``images(raw) -> views``, ``encode_images(views) -> (N, feature_dim)``."""

    feature_dim: int

    def images(self, raw: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def encode_images(self, images: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def forward(self, raw: torch.Tensor) -> torch.Tensor:
        return self.encode_images(self.images(raw))


class TactileEncoder(FeatureEncoder):
    """``forward(tactile (N, 720) raw values) -> features (N, feature_dim)``."""

    pad_permutation: torch.Tensor  # (15,) buffer: pad shown at each pad position
    mean: torch.Tensor  # (1, 3, 1, 1) buffers: ImageNet normalisation of the image encoders
    std: torch.Tensor

    def __init__(self, spec: EncoderSpec, weights: str | Path = "none"):
        super().__init__()
        self.spec = spec
        permutation = tactile_input.pad_permutation(spec.shuffle_seed) if spec.shuffle_seed is not None else None
        self.register_buffer("pad_permutation", permutation if permutation is not None else torch.arange(NUM_PADS))
        self.body, self.feature_dim = _body(spec.name, weights, spec.layer)
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1))
        self.register_buffer("std", torch.tensor(IMAGENET_STD).view(1, 3, 1, 1))

    def images(self, tactile: torch.Tensor) -> torch.Tensor:
        """Raw (N, 720) -> the normalised (N, 3, 16, 16) tactile images this encoder sees.

        The image is where augmentations act, for every encoder: the other views (stacked,
        per pad, raw) are read back out of the (augmented) image.
        """
        if self.spec.shuffle_seed is not None:
            tactile = tactile_input.permute_pads(tactile, self.pad_permutation)
        return tactile_input.image(tactile)

    def inputs(self, images: torch.Tensor) -> torch.Tensor:
        """The network input for a batch of tactile images."""
        name = self.spec.name
        if name in ("alexnet", "resnet18"):
            return (tactile_input.resize(images, IMAGENET_INPUT) - self.mean) / self.std
        if name == "cnn3":
            return images
        values = tactile_input.values_from_image(images)
        if name == "stacked":
            return tactile_input.stacked_values(values)
        if name == "shared":
            return tactile_input.stacked_values(values).reshape(len(values), NUM_PADS, 3, 4, 4)
        return values

    def encode_images(self, images: torch.Tensor) -> torch.Tensor:
        """Features of a batch of (possibly augmented) tactile images."""
        x = self.inputs(images)
        if self.spec.name == "shared":  # one CNN for every pad: fold pads into the batch
            return self.body(x.flatten(0, 1)).reshape(len(x), -1)
        return self.body(x)


def _torchvision(name: str, weights: str | Path) -> Any:
    import torchvision

    builder = torchvision.models.alexnet if name == "alexnet" else torchvision.models.resnet18
    model = builder(weights="IMAGENET1K_V1" if weights == "imagenet" else None)
    if weights not in ("none", "imagenet"):
        model.load_state_dict(torch.load(Path(weights), map_location="cpu", weights_only=True))
    return model


def imagenet_backbone(name: str, weights: str | Path, layer: str = "last") -> tuple[nn.Module, int]:
    """AlexNet up to its avgpool (9216-D) or a classifier layer, or ResNet-18 without its classifier (512-D)."""
    check_layer(name, layer)
    if name == "alexnet":
        alexnet = _torchvision(name, weights)
        body = nn.Sequential(alexnet.features, alexnet.avgpool, nn.Flatten())
        if layer == "last":
            return body, 256 * 6 * 6
        # classifier: Dropout, Linear(9216, 4096), ReLU, Dropout, Linear(4096, 4096), ReLU, Linear(4096, 1000)
        keep = 3 if layer == "fc6" else 6
        return nn.Sequential(*body, *list(alexnet.classifier.children())[:keep]), ALEXNET_FC_DIM
    if name == "resnet18":
        resnet = _torchvision(name, weights)
        resnet.fc = nn.Identity()
        return resnet, 512
    raise ValueError(f"no ImageNet backbone named {name!r}; choose alexnet or resnet18")


def _body(name: str, weights: str | Path, layer: str = "last") -> tuple[nn.Module, int]:
    if name in ("alexnet", "resnet18"):
        return imagenet_backbone(name, weights, layer)
    if weights != "none":
        raise ValueError(f"encoder {name!r} has no pretrained weights; use --weights=none")
    if name == "cnn3":
        return nn.Sequential(_conv_stack([3, 32, 64, 128]), nn.AdaptiveAvgPool2d(1), nn.Flatten()), 128
    if name == "stacked":
        return nn.Sequential(_conv_stack([45, 64, 128]), nn.AdaptiveAvgPool2d(1), nn.Flatten()), 128
    if name == "shared":
        return nn.Sequential(_conv_stack([3, 16, 16]), nn.AdaptiveAvgPool2d(1), nn.Flatten()), NUM_PADS * 16
    return nn.Sequential(nn.Linear(TACTILE_DIM, 512), nn.ReLU(inplace=True), nn.Linear(512, 256)), 256
