"""The augmentations of T-Dex's BYOL: tactile (`TactileAugment`) and camera images (`ImageAugment`).

Tactile ones act on batches of normalised (N, 3, 16, 16) tactile images.

As in the paper: a random resized crop (scale 0.9-1.0, applied with p 0.5) and a 3x3 Gaussian
blur (sigma 1-2, p 0.5); no colour jitter, grayscale or flips, which would change what the
values mean. The original drew one augmentation per batch and applied it to every sample;
that is the default here (``per_sample=False``), and ``per_sample=True`` draws one per sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torchvision.transforms.v2.functional as TF


class _Augment:
    """One draw per batch (``per_sample=False``) or per sample of a subclass's ``_one``."""

    per_sample: bool

    def __call__(self, images: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        if not self.per_sample:
            return self._one(images, generator)
        return torch.stack([self._one(image[None], generator)[0] for image in images])

    def _one(self, images: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        raise NotImplementedError

    @staticmethod
    def _uniform(low: float, high: float, generator: torch.Generator) -> float:
        return low + (high - low) * float(torch.rand((), generator=generator))


@dataclass(frozen=True)
class TactileAugment(_Augment):
    """Paper defaults; ``__call__(images, generator) -> augmented images`` (same shape)."""

    crop_scale: tuple[float, float] = (0.9, 1.0)
    crop_p: float = 0.5
    blur_kernel: int = 3
    blur_sigma: tuple[float, float] = (1.0, 2.0)
    blur_p: float = 0.5
    per_sample: bool = False  # the original shares one draw across the batch

    def _one(self, images: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        """One draw of the augmentation, applied to the whole (N, 3, H, W) tensor."""
        height, width = images.shape[-2:]
        if float(torch.rand((), generator=generator)) < self.crop_p:
            scale = self._uniform(*self.crop_scale, generator)
            ratio = self._uniform(3 / 4, 4 / 3, generator)  # torchvision's default aspect range
            crop_h = max(1, min(height, round((scale * height * width / ratio) ** 0.5)))
            crop_w = max(1, min(width, round((scale * height * width * ratio) ** 0.5)))
            top = int(torch.randint(0, height - crop_h + 1, (), generator=generator))
            left = int(torch.randint(0, width - crop_w + 1, (), generator=generator))
            images = TF.resized_crop(images, top, left, crop_h, crop_w, [height, width], antialias=False)
        if float(torch.rand((), generator=generator)) < self.blur_p:
            sigma = self._uniform(*self.blur_sigma, generator)
            images = TF.gaussian_blur(images, [self.blur_kernel, self.blur_kernel], [sigma, sigma])
        return images


@dataclass(frozen=True)
class ImageAugment(_Augment):
    """The image augmentations of T-Dex's BYOL, on (N, 3, H, W) images in [0, 1].

    Colour jitter (brightness, contrast, saturation 0.8, hue 0.2; p 0.2, its four adjustments in
    a random order as torchvision's ``ColorJitter``), random grayscale (p 0.2) and a 3x3
    Gaussian blur (sigma 1-2, p 0.2). One draw per batch by default, as the tactile ones.
    """

    jitter: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 0.2)
    jitter_p: float = 0.2
    grayscale_p: float = 0.2
    blur_kernel: int = 3
    blur_sigma: tuple[float, float] = (1.0, 2.0)
    blur_p: float = 0.2
    per_sample: bool = False

    def _one(self, images: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
        if float(torch.rand((), generator=generator)) < self.jitter_p:
            brightness, contrast, saturation, hue = self.jitter
            adjustments = [
                (TF.adjust_brightness, self._uniform(max(0.0, 1 - brightness), 1 + brightness, generator)),
                (TF.adjust_contrast, self._uniform(max(0.0, 1 - contrast), 1 + contrast, generator)),
                (TF.adjust_saturation, self._uniform(max(0.0, 1 - saturation), 1 + saturation, generator)),
                (TF.adjust_hue, self._uniform(-hue, hue, generator)),
            ]
            for i in torch.randperm(len(adjustments), generator=generator).tolist():
                adjust, factor = adjustments[i]
                images = adjust(images, factor)
        if float(torch.rand((), generator=generator)) < self.grayscale_p:
            images = TF.rgb_to_grayscale(images, num_output_channels=3)
        if float(torch.rand((), generator=generator)) < self.blur_p:
            sigma = self._uniform(*self.blur_sigma, generator)
            images = TF.gaussian_blur(images, [self.blur_kernel, self.blur_kernel], [sigma, sigma])
        return images
