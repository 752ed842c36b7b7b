import numpy as np
import pytest
import torch

from tdex_data.contract import NUM_PADS, TACTILE_DIM
from tdex_data.tactile_image import normalize as normalize_np
from tdex_data.tactile_image import tactile_image
from tdex_models import tactile_input


@pytest.fixture
def batch():
    return torch.from_numpy(np.random.default_rng(0).normal(0, 600, (5, TACTILE_DIM)).astype(np.float32))


def test_image_is_the_normalised_tdex_data_layout(batch):
    images = tactile_input.image(batch)
    assert images.shape == (5, 3, 16, 16)
    expected = normalize_np(tactile_image(batch.numpy())).transpose(0, 3, 1, 2)
    np.testing.assert_allclose(images.numpy(), expected, rtol=0, atol=1e-7)
    assert (images[:, :, :4, :4] == 0.5).all()  # the zero pad, normalised


def test_stacked_channels_are_pad_major_then_axis(batch):
    stacked = tactile_input.stacked(batch)
    assert stacked.shape == (5, 45, 4, 4)
    raw = tactile_input.normalize(batch).reshape(5, NUM_PADS, 16, 3)
    pad, axis, row, col = 7, 2, 1, 3
    assert stacked[2, pad * 3 + axis, row, col] == raw[2, pad, row * 4 + col, axis]
    assert tactile_input.per_pad(batch).shape == (5, NUM_PADS, 3, 4, 4)


def test_values_read_back_out_of_the_image(batch):
    values = tactile_input.values_from_image(tactile_input.image(batch))
    assert torch.equal(values, tactile_input.normalize(batch))


def test_pad_permutation_is_seeded_and_moves_whole_pads(batch):
    permutation = tactile_input.pad_permutation(3)
    assert torch.equal(permutation, tactile_input.pad_permutation(3))
    assert not torch.equal(permutation, tactile_input.pad_permutation(4))
    assert sorted(permutation.tolist()) == list(range(NUM_PADS))
    moved = tactile_input.permute_pads(batch, permutation).reshape(5, NUM_PADS, 48)
    for pad in range(NUM_PADS):
        assert torch.equal(moved[:, pad], batch.reshape(5, NUM_PADS, 48)[:, permutation[pad]])


def test_resize_keeps_range_and_reaches_224(batch):
    resized = tactile_input.resize(tactile_input.image(batch), 224)
    assert resized.shape == (5, 3, 224, 224)
    assert resized.min() >= 0.0 and resized.max() <= 1.0
