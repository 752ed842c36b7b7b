"""Image encoder, image augmentations, and the checkpoint kinds."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tdex_data.errors import ModelError
from tdex_models.augment import ImageAugment
from tdex_models.checkpoint import CONFIG_FILE, load_encoder, save_encoder
from tdex_models.encoders import EncoderSpec, TactileEncoder
from tdex_models.image_encoder import ImageEncoder, ImageEncoderSpec
from tdex_models.tactile_features import PcaFeatures, SumFeatures


def _frames(n=4, h=40, w=56, seed=0):
    return torch.from_numpy(np.random.default_rng(seed).integers(0, 256, size=(n, h, w, 3), dtype=np.uint8))


@pytest.mark.parametrize(("name", "dim"), [("resnet18", 512), ("alexnet", 9216)])
def test_image_encoder_resizes_frames_and_gives_its_feature_dim(name, dim):
    encoder = ImageEncoder(ImageEncoderSpec(name, image_size=64)).eval()
    images = encoder.images(_frames())
    assert images.shape == (4, 3, 64, 64) and float(images.min()) >= 0.0 and float(images.max()) <= 1.0
    with torch.no_grad():
        assert encoder(_frames()).shape == (4, dim)


def test_image_encoder_refuses_bad_specs_and_shapes():
    with pytest.raises(ValueError, match="unknown image encoder"):
        ImageEncoderSpec("cnn3")
    with pytest.raises(ValueError, match="image_size"):
        ImageEncoderSpec("resnet18", image_size=8)
    with pytest.raises(ValueError, match=r"\(N, H, W, 3\)"):
        ImageEncoder(ImageEncoderSpec(image_size=32)).images(torch.zeros(2, 3, 32, 32, dtype=torch.uint8))


def test_image_augment_is_seeded_keeps_range_and_applies_with_its_probability():
    images = torch.rand(8, 3, 32, 32)
    augment = ImageAugment()
    a = augment(images, torch.Generator().manual_seed(5))
    b = augment(images, torch.Generator().manual_seed(5))
    assert torch.equal(a, b) and a.shape == images.shape
    changed = [not torch.equal(augment(images, torch.Generator().manual_seed(s)), images) for s in range(200)]
    # each of three augmentations applies with p 0.2: P(any) = 1 - 0.8^3 = 0.488
    assert 0.35 < np.mean(changed) < 0.62
    always = ImageAugment(jitter_p=1.0, grayscale_p=1.0, blur_p=0.0)(images, torch.Generator().manual_seed(0))
    assert torch.allclose(always[:, 0], always[:, 1]) and torch.allclose(always[:, 1], always[:, 2])  # grayscale
    assert float(always.min()) >= 0.0 and float(always.max()) <= 1.0
    per_sample = ImageAugment(jitter_p=1.0, grayscale_p=0.0, blur_p=0.0, per_sample=True)
    out = per_sample(images[:1].repeat(4, 1, 1, 1), torch.Generator().manual_seed(1))
    assert not torch.allclose(out[0], out[1])  # one draw per sample


def test_every_checkpoint_kind_round_trips(tmp_path):
    tactile = torch.from_numpy(np.random.default_rng(0).normal(0, 300, size=(30, 720)).astype(np.float32))
    for encoder in (ImageEncoder(ImageEncoderSpec("resnet18", 48)), TactileEncoder(EncoderSpec("cnn3", 4))):
        folder = save_encoder(tmp_path / type(encoder).__name__, encoder.eval(), {"seed": 1})
        loaded = load_encoder(folder)
        assert type(loaded) is type(encoder) and loaded.spec == encoder.spec
        x = _frames(2, 48, 48) if isinstance(encoder, ImageEncoder) else tactile[:2]
        with torch.no_grad():
            assert torch.allclose(loaded(x), encoder(x))
    pca = PcaFeatures.fit(tactile.numpy(), components=5)
    sums = SumFeatures.fit(tactile.numpy())
    for features in (pca, sums):
        loaded = load_encoder(save_encoder(tmp_path / type(features).__name__, features, {}))
        np.testing.assert_array_equal(loaded.transform(tactile.numpy()), features.transform(tactile.numpy()))
    (tmp_path / "PcaFeatures" / CONFIG_FILE).write_text("{not json")
    with pytest.raises(ModelError, match="not valid JSON"):
        load_encoder(tmp_path / "PcaFeatures")
    with pytest.raises(ModelError, match="not a tdex checkpoint"):
        load_encoder(tmp_path / "nothing")


def test_alexnet_hands_over_the_chosen_layer_and_the_checkpoint_keeps_it(tmp_path):
    encoder = TactileEncoder(EncoderSpec("alexnet", layer="fc6")).eval()
    tactile = torch.zeros(2, 720)
    with torch.no_grad():
        assert encoder(tactile).shape == (2, 4096)
        features = encoder(tactile)
    loaded = load_encoder(save_encoder(tmp_path / "fc6", encoder, {}))
    assert loaded.spec.layer == "fc6"
    with torch.no_grad():
        assert torch.allclose(loaded(tactile), features)
    with pytest.raises(ValueError, match="feature layers last"):
        EncoderSpec("cnn3", layer="fc6")
    with pytest.raises(ValueError, match="feature layers last"):
        ImageEncoderSpec("resnet18", layer="fc7")
