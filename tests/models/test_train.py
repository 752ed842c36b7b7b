"""BYOL pre-training end to end on a small synthetic dataset."""

from __future__ import annotations

import json

import pytest
import torch

from tdex_data.contract import TACTILE
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import ConfigError
from tdex_models.checkpoint import CONFIG_FILE, load_encoder
from tdex_models.config import TrainConfig
from tdex_models.train import train


@pytest.fixture(scope="module")
def dataset(raw_factory, tmp_path_factory):
    out = tmp_path_factory.mktemp("train") / "play"
    return raw_factory.dataset(out, recordings=1, seconds=4.0, cameras=0, rule="none")


def _config(dataset, out, **kwargs):
    options = {"datasets": str(dataset), "out": out, "batch_size": 64, "epochs": 2, "seed": 3} | kwargs
    return TrainConfig(**options)


@pytest.mark.slow
def test_train_keeps_the_best_checkpoint_and_it_loads(dataset, tmp_path):
    report = train(_config(dataset, tmp_path / "run"), progress=False)
    assert len(report.losses) == 2 and all(0 <= loss < 8 for loss in report.losses)
    config = json.loads((tmp_path / "run" / "best" / CONFIG_FILE).read_text())
    assert config["encoder"]["name"] == "cnn3" and config["weights_of"] == "target"
    assert config["loss"] == min(report.losses) and config["training"]["datasets"][0]["frames"] > 64
    encoder = load_encoder(tmp_path / "run" / "best")
    tactile = torch.from_numpy(read_columns(dataset, [TACTILE])[TACTILE][:5].copy())
    with torch.no_grad():
        assert encoder(tactile).shape == (5, 128)


@pytest.mark.slow
def test_seeded_runs_repeat_and_resume_continues_exactly(dataset, tmp_path):
    full = train(_config(dataset, tmp_path / "a"), progress=False)
    again = train(_config(dataset, tmp_path / "b"), progress=False)
    assert full.losses == again.losses
    train(_config(dataset, tmp_path / "c", epochs=1), progress=False)
    resumed = train(_config(dataset, tmp_path / "c", resume=True), progress=False)
    assert resumed.losses == pytest.approx(full.losses, rel=1e-6)
    with pytest.raises(ConfigError, match="--resume"):
        train(_config(dataset, tmp_path / "a"), progress=False)


@pytest.mark.slow
def test_minutes_keeps_the_first_part_of_the_data(dataset, tmp_path):
    report = train(_config(dataset, tmp_path / "m", epochs=1, minutes=2.5 / 60), progress=False)
    config = json.loads((report.out / "best" / CONFIG_FILE).read_text())
    frames = config["training"]["datasets"][0]["frames"]
    assert 200 <= frames <= 260  # 2.5 s of 100 Hz tactile steps


@pytest.mark.slow
def test_zero_epochs_saves_the_seeded_initialisation(dataset, tmp_path):
    from tdex_models.encoders import EncoderSpec, TactileEncoder

    report = train(_config(dataset, tmp_path / "none", epochs=0), progress=False)
    assert report.losses == [] and report.best_epoch == 0 and not (tmp_path / "none" / "last").exists()
    config = json.loads((tmp_path / "none" / "best" / CONFIG_FILE).read_text())
    assert config["weights_of"] == "initialisation" and config["epoch"] == 0
    untrained = load_encoder(tmp_path / "none" / "best")
    torch.manual_seed(3)  # the run's seed: the same initialisation
    fresh = TactileEncoder(EncoderSpec("cnn3", None, "last"), weights="none")
    trained = load_encoder(train(_config(dataset, tmp_path / "one", epochs=1), progress=False).out / "best")
    tactile = torch.from_numpy(read_columns(dataset, [TACTILE])[TACTILE][:5].copy())
    with torch.no_grad():
        assert torch.allclose(untrained(tactile), fresh.eval()(tactile), atol=1e-6)
        assert not torch.allclose(untrained(tactile), trained(tactile), atol=1e-4)


@pytest.mark.parametrize(
    ("options", "words"),
    [
        ({"encoder": "sound"}, "--encoder must be tactile or image"),
        ({"architecture": "vgg"}, "--architecture for tactile must be one of"),
        ({"encoder": "image", "architecture": "cnn3"}, "--architecture for image must be one of"),
        ({"encoder": "image", "shuffle_seed": 1}, "--shuffle-seed"),
        ({"ema_schedule": "linear"}, "--ema-schedule"),
        ({"batch_size": 1}, "--batch-size"),
        ({"datasets": " , "}, "--datasets"),
    ],
)
def test_bad_options_are_refused_before_any_work(tmp_path, options, words):
    config = TrainConfig(**({"datasets": "somewhere", "out": tmp_path / "out"} | options))
    with pytest.raises(ConfigError, match=words):
        config.check()
        config.roots()
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_too_few_frames_for_a_batch(dataset, tmp_path):
    with pytest.raises(ConfigError, match="fewer than one batch"):
        train(_config(dataset, tmp_path / "few", batch_size=100_000), progress=False)
    assert not (tmp_path / "few").exists()
