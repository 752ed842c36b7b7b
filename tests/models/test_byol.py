import pytest
import torch
from torch import nn

from tdex_data.contract import TACTILE_DIM
from tdex_models.augment import TactileAugment
from tdex_models.byol import Byol
from tdex_models.encoders import EncoderSpec, TactileEncoder


@pytest.fixture
def model():
    torch.manual_seed(0)
    return Byol(TactileEncoder(EncoderSpec("cnn3")))


@pytest.fixture
def images(model):
    return model.encoder.images(torch.randn(8, TACTILE_DIM) * 300)


def test_identical_predictions_give_zero_loss(model, images):
    model.predictor = nn.Identity()  # then p = online projection = target projection at start
    model.eval()
    assert float(model.loss(images, images).detach()) == pytest.approx(0.0, abs=1e-5)


def test_gradients_reach_the_online_network_only(model, images):
    model.loss(images, images.flip(-1)).backward()
    assert all(p.grad is not None for p in model.predictor.parameters())
    assert all(p.grad is not None for p in model.encoder.parameters())
    assert all(p.grad is None and not p.requires_grad for p in model.target_encoder.parameters())
    assert all(p.grad is None for p in model.target_projector.parameters())


def _shift_online(model):
    with torch.no_grad():
        for p in model.encoder.parameters():
            p.add_(1.0)


@pytest.mark.parametrize("decay", [1.0, 0.99, 0.0])
def test_target_is_an_exponential_moving_average(model, decay):
    _shift_online(model)
    online = next(model.encoder.parameters()).detach().clone()
    before = next(model.target_encoder.parameters()).detach().clone()
    model.update_target(decay)
    after = next(model.target_encoder.parameters())
    torch.testing.assert_close(after, decay * before + (1 - decay) * online)


def test_loss_is_symmetric_in_the_views(model, images):
    model.eval()
    other = images.flip(-1)
    torch.testing.assert_close(model.loss(images, other), model.loss(other, images))


def test_augmentations_are_seeded_and_shared_across_the_batch_by_default(images):
    augment = TactileAugment(crop_p=1.0, blur_p=1.0)
    same = images[:1].repeat(4, 1, 1, 1)
    out = augment(same, torch.Generator().manual_seed(1))
    assert out.shape == same.shape and torch.allclose(out[0], out[3])
    assert not torch.allclose(out, same)
    torch.testing.assert_close(out, augment(same, torch.Generator().manual_seed(1)))
    per_sample = TactileAugment(crop_p=1.0, blur_p=1.0, per_sample=True)(same, torch.Generator().manual_seed(1))
    assert not torch.allclose(per_sample[0], per_sample[3])


def test_no_augmentation_when_probabilities_are_zero(images):
    out = TactileAugment(crop_p=0.0, blur_p=0.0)(images, torch.Generator().manual_seed(0))
    assert torch.equal(out, images)
