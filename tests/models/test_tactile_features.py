import numpy as np
import pytest

from tdex_data.contract import NUM_PADS, TACTILE_DIM
from tdex_models.tactile_features import PcaFeatures, SumFeatures, pad_axis_sums


@pytest.fixture
def low_rank():
    rng = np.random.default_rng(0)
    return rng.normal(size=(400, 5)) @ rng.normal(size=(5, TACTILE_DIM)) * 100 + 3.0


def test_pca_finds_the_rank_and_projects_orthonormally(low_rank):
    pca = PcaFeatures.fit(low_rank, components=5)
    assert pca.explained() == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(pca.components @ pca.components.T, np.eye(5), atol=1e-9)
    assert np.all(np.diff(pca.explained_variance_ratio) <= 1e-12)
    projected = pca.transform(low_rank)
    assert projected.shape == (400, 5) and projected.dtype == np.float32
    np.testing.assert_allclose(projected.mean(axis=0), 0.0, atol=1e-2)
    assert PcaFeatures.fit(low_rank, components=2).explained() < 1.0


def test_pad_axis_sums_match_a_loop():
    rng = np.random.default_rng(1)
    tactile = rng.normal(size=(3, TACTILE_DIM))
    sums = pad_axis_sums(tactile)
    pads = tactile.reshape(3, NUM_PADS, 16, 3)
    assert sums.shape == (3, 45)
    assert sums[2, 4 * 3 + 1] == pytest.approx(pads[2, 4, :, 1].sum())


def test_sum_features_are_z_scored_on_their_fit_data(low_rank):
    features = SumFeatures.fit(low_rank)
    z = features.transform(low_rank)
    assert features.dim == 45
    np.testing.assert_allclose(z.mean(axis=0), 0.0, atol=1e-4)
    np.testing.assert_allclose(z.std(axis=0), 1.0, atol=1e-4)


def test_shapes_are_checked():
    with pytest.raises(ValueError, match="720"):
        SumFeatures.fit(np.zeros((4, 10)))
