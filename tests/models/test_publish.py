"""`tdex publish-model`: the model card and loss curve, and publishing through a local Hub."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest
import yaml

from tdex_data.errors import ConfigError, ModelError
from tdex_models.checkpoint import CONFIG_FILE
from tdex_models.config import PublishModelConfig, TrainConfig
from tdex_models.model_card import DEFAULT_TAGS, LOSS_PNG_PATH
from tdex_models.publish import model_files, publish_model
from tdex_models.train import train
from tests.fixtures.hub_cli import run

TAGS = list(DEFAULT_TAGS)


@pytest.fixture(scope="module")
def checkpoints(raw_factory, tmp_path_factory):
    """A trained cnn3 (with losses) and a fitted PCA (without), on one small dataset."""
    base = tmp_path_factory.mktemp("publish-model")
    dataset = raw_factory.dataset(base / "play", recordings=1, seconds=4.0, cameras=0, rule="none")
    options = {"datasets": str(dataset), "batch_size": 64, "epochs": 3, "seed": 1}
    train(TrainConfig(out=base / "cnn3", **options), progress=False)
    train(TrainConfig(out=base / "pca", architecture="pca", pca_components=8, **options), progress=False)
    return {"cnn3": base / "cnn3" / "best", "pca": base / "pca" / "best", "dataset": dataset}


def test_card_and_loss_curve_describe_the_checkpoint(checkpoints):
    files = {f.path_in_repo: f for f in model_files(checkpoints["cnn3"], "lab/cnn3", TAGS, "mit")}
    assert set(files) == {"README.md", CONFIG_FILE, "model.safetensors", LOSS_PNG_PATH}
    config = json.loads((checkpoints["cnn3"] / CONFIG_FILE).read_text())
    card = files["README.md"].source.decode()
    header = yaml.safe_load(card.split("---")[1])
    assert header["license"] == "mit" and header["tags"] == TAGS and header["library_name"] == "tdex"
    assert config["training"]["datasets"][0]["tactile_sha256"] in card  # the training data fingerprint
    assert "(repo id `t/play`)" in card  # read from the dataset's own meta
    for epoch, loss in enumerate(config["losses"], start=1):
        assert f"| {epoch} | {loss:.4f} |" in card
    assert 'load_encoder(snapshot_download("lab/cnn3"))' in card and "(N, 720) raw tactile -> (N, 128)" in card
    image = cv2.imdecode(np.frombuffer(files[LOSS_PNG_PATH].source, np.uint8), cv2.IMREAD_COLOR)
    assert image is not None and image.std() > 10
    assert model_files(checkpoints["cnn3"], "lab/cnn3", TAGS, "mit") == list(files.values())  # deterministic


def test_fitted_features_have_no_loss_curve(checkpoints):
    files = {f.path_in_repo for f in model_files(checkpoints["pca"], "lab/pca", TAGS, "mit")}
    assert files == {"README.md", CONFIG_FILE, "model.safetensors"}


def test_not_a_checkpoint_is_one_clear_error(tmp_path, checkpoints):
    with pytest.raises(ModelError, match="not a checkpoint folder"):
        publish_model(PublishModelConfig(repo_id="lab/x", checkpoint=tmp_path))
    with pytest.raises(ConfigError, match="CKPT"):
        publish_model(PublishModelConfig(repo_id="lab/x"))


@pytest.mark.slow
def test_publish_model_load_back_and_republish(hub, checkpoints, tmp_path):
    ckpt = str(checkpoints["cnn3"])
    dry = run(hub, tmp_path / "h0", "publish-model", ckpt, "--repo-id=lab/cnn3", "--dry-run")
    assert "4 new" in dry.stdout and not hub.repo_exists("model", "lab/cnn3")  # a dry run sends nothing
    run(hub, tmp_path / "h1", "publish-model", ckpt, "--repo-id=lab/cnn3")
    planned = {f.path_in_repo: f for f in model_files(checkpoints["cnn3"], "lab/cnn3", TAGS, "apache-2.0")}
    for path, f in planned.items():
        expected = f.source if isinstance(f.source, bytes) else f.source.read_bytes()
        assert hub.file_bytes("model", "lab/cnn3", path) == expected, path
    loaded = run(hub, tmp_path / "h2", "--compare-model", "lab/cnn3", ckpt)
    assert json.loads(loaded.stdout.strip().splitlines()[-1]) == {"outputs_equal": True}
    commits, head = hub.commit_count("model", "lab/cnn3"), hub.branch_sha("model", "lab/cnn3")
    again = run(hub, tmp_path / "h3", "publish-model", ckpt, "--repo-id=lab/cnn3")
    assert "already published" in again.stdout
    assert (hub.commit_count("model", "lab/cnn3"), hub.branch_sha("model", "lab/cnn3")) == (commits, head)
    run(hub, tmp_path / "h4", "publish-model", str(checkpoints["pca"]), "--repo-id=lab/cnn3")
    assert hub.commit_count("model", "lab/cnn3") == commits + 1  # a changed checkpoint: one new revision
