import pytest
import torch

from tdex_data.contract import TACTILE_DIM
from tdex_models.config import ENCODERS
from tdex_models.encoders import EncoderSpec, TactileEncoder

EXPECTED_DIMS = {"alexnet": 9216, "resnet18": 512, "cnn3": 128, "stacked": 128, "shared": 240, "raw": 256}


@pytest.fixture
def tactile():
    return torch.randn(3, TACTILE_DIM) * 300


@pytest.mark.parametrize("name", ENCODERS)
def test_every_encoder_maps_a_batch_to_its_feature_dim(name, tactile):
    torch.manual_seed(0)
    encoder = TactileEncoder(EncoderSpec(name)).eval()
    with torch.no_grad():
        features = encoder(tactile)
    assert encoder.feature_dim == EXPECTED_DIMS[name]
    assert features.shape == (3, EXPECTED_DIMS[name]) and torch.isfinite(features).all()
    assert not torch.allclose(features[0], features[1])  # different touches, different features


def test_shuffled_pads_change_the_input_and_travel_with_the_weights(tactile):
    plain = TactileEncoder(EncoderSpec("cnn3"))
    shuffled = TactileEncoder(EncoderSpec("cnn3", shuffle_seed=7))
    assert not torch.equal(plain.images(tactile), shuffled.images(tactile))
    rebuilt = TactileEncoder(EncoderSpec("cnn3", shuffle_seed=7))
    rebuilt.load_state_dict(shuffled.state_dict())
    assert torch.equal(rebuilt.pad_permutation, shuffled.pad_permutation)


def test_weights_from_a_file(tmp_path, tactile):
    import torchvision

    torch.manual_seed(1)
    reference = torchvision.models.resnet18(weights=None)
    path = tmp_path / "resnet18.pth"
    torch.save(reference.state_dict(), path)
    encoder = TactileEncoder(EncoderSpec("resnet18"), weights=path).eval()
    reference.fc = torch.nn.Identity()
    reference.eval()
    with torch.no_grad():
        assert torch.allclose(encoder(tactile), reference(encoder.inputs(encoder.images(tactile))))


def test_bad_names_and_weights_are_refused():
    with pytest.raises(ValueError, match="unknown tactile encoder"):
        EncoderSpec("vgg")
    with pytest.raises(ValueError, match="no pretrained weights"):
        TactileEncoder(EncoderSpec("cnn3"), weights="imagenet")
    with pytest.raises(ValueError, match="shuffled"):
        EncoderSpec("raw", shuffle_seed=1)
