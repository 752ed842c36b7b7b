import numpy as np
import pytest
from lerobot.datasets.compute_stats import get_feature_stats

from tdex_data.image_stats import RgbHistogram


@pytest.fixture
def frames():
    rng = np.random.default_rng(0)
    base = rng.integers(0, 256, (20, 30, 40, 3), dtype=np.uint8)
    base[..., 1] //= 2  # channels with different ranges
    return base


def test_agrees_with_lerobots_image_stats(frames):
    histogram = RgbHistogram()
    for frame in frames:
        histogram.add(frame)
    ours = histogram.stats()
    theirs = get_feature_stats(frames.transpose(0, 3, 1, 2), axis=(0, 2, 3), keepdims=True)
    theirs = {k: v if k == "count" else np.squeeze(v / 255.0, axis=0) for k, v in theirs.items()}
    assert ours.keys() == theirs.keys()
    np.testing.assert_array_equal(ours["count"], theirs["count"])
    for key, rtol in (("min", 0), ("max", 0), ("mean", 1e-5), ("std", 1e-3)):  # LeRobot sums squares in float32
        assert ours[key].shape == theirs[key].shape == (3, 1, 1)
        np.testing.assert_allclose(ours[key], theirs[key], rtol=rtol, atol=1e-6, err_msg=key)
    for key in ("q01", "q10", "q50", "q90", "q99"):  # LeRobot's are approximate: 5000 bins, interpolated
        np.testing.assert_allclose(ours[key], theirs[key], atol=1.5 / 255, err_msg=key)


def test_constant_frames_have_zero_spread():
    histogram = RgbHistogram()
    histogram.add(np.full((4, 4, 3), 51, dtype=np.uint8))
    stats = histogram.stats()
    assert np.allclose(stats["min"], 0.2) and np.allclose(stats["q99"], 0.2) and np.allclose(stats["std"], 0)


def test_rejects_non_uint8_frames():
    with pytest.raises(ValueError, match="uint8"):
        RgbHistogram().add(np.zeros((4, 4, 3), dtype=np.float32))
