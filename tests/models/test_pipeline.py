"""The model stages end to end through the CLI: train (tactile, image, pca) -> index -> eval."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from pipelines.cli import main
from tdex_data.contract import TACTILE
from tdex_data.dataset_columns import read_columns
from tdex_models.index import load_index


@pytest.fixture(scope="module")
def models(raw_factory, tmp_path_factory):
    base = tmp_path_factory.mktemp("pipeline")
    play = raw_factory.dataset(base / "play", "play", recordings=1, seconds=12.0, cameras=1)
    demo = raw_factory.dataset(base / "demo", "demo", recordings=3, seconds=10.0, cameras=1)
    common = ["--epochs=1", "--seed=0"]
    assert main(["train", f"--datasets={play}", f"--out={base / 'cnn3'}", "--batch-size=32", *common]) == 0
    assert main(["train", f"--datasets={play}", f"--out={base / 'pca'}", "--architecture=pca"]) == 0
    assert (
        main(
            [
                "train",
                "--encoder=image",
                f"--datasets={demo}",
                f"--out={base / 'img'}",
                "--image-size=32",
                "--batch-size=16",
                *common,
            ]
        )
        == 0
    )
    index = base / "index"
    args = [f"--dataset={demo}", f"--tactile-encoder={base / 'cnn3' / 'best'}", f"--out={index}"]
    assert main(["index", *args, f"--image-encoder={base / 'img' / 'best'}"]) == 0
    return {"base": base, "play": play, "demo": demo, "index": index}


@pytest.mark.slow
def test_index_holds_every_demo_frame_with_its_features(models):
    index = load_index(models["index"])
    tactile = read_columns(models["demo"], [TACTILE])[TACTILE]
    assert len(index) == len(tactile) > 10
    assert {m: v.shape[1] for m, v in index.features.items()} == {
        "image": 512,
        "tactile": 128,
        "arm": 7,
        "fingertips": 12,
        "torque": 16,
    }
    assert len(np.unique(index.episode)) == 3 and (~index.has_next).sum() == 3
    assert index.info["image_encoder"]["encoder"] == {"name": "resnet18", "image_size": 32, "layer": "last"}
    assert (models["base"] / "pca" / "explained_variance.png").stat().st_size > 1000
    # absolute paths: the index works from any working directory
    assert Path(index.info["tactile_encoder"]["path"]).is_absolute()
    assert all(Path(d["root"]).is_absolute() for d in index.info["datasets"])


@pytest.mark.slow
def test_eval_writes_the_table_and_retrieval_beats_a_random_neighbour(models, capsys):
    out = models["base"] / "eval"
    pca = models["base"] / "pca" / "best"
    args = ["eval", f"--index={models['index']}", f"--out={out}", f"--representations=pca={pca}", "--bc-epochs=1"]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert "| T-Dex |" in printed and "Differences from T-Dex" in printed
    rows = {r["policy"]: r for r in csv.DictReader((out / "results.csv").open())}
    expected = {"T-Dex", "NN-Image", "NN-Tactile", "NN-Torque", "BC", "Random neighbour"}
    assert expected | {"T-Dex [pca]", "NN-Tactile [pca]"} == set(rows)
    for name in ("T-Dex", "NN-Image", "NN-Torque"):
        assert float(rows[name]["hand_deg"]) < float(rows["Random neighbour"]["hand_deg"]), name
        assert float(rows[name]["agreement"]) > float(rows["Random neighbour"]["agreement"]), name
    assert (out / "results.png").stat().st_size > 1000
    assert main(args) == 1  # results exist: refused without --overwrite
    assert "--overwrite" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_errors_are_one_line(models, tmp_path, capsys):
    index_args = [f"--dataset={models['demo']}", f"--out={models['index']}"]
    assert main(["index", *index_args, f"--tactile-encoder={models['base'] / 'pca' / 'best'}"]) == 1
    assert "exists" in capsys.readouterr().err
    assert main(["index", f"--dataset={models['demo']}", f"--out={tmp_path / 'i'}"]) == 1
    assert "--tactile-encoder" in capsys.readouterr().err
    assert main(["index", f"--dataset={models['demo']}", f"--out={tmp_path / 'i'}", f"--image-encoder={tmp_path}"]) == 1
    err = capsys.readouterr().err.strip()
    assert "not a tdex checkpoint" in err and len(err.splitlines()) == 1
    tactile_only = tmp_path / "tactile_only"
    assert (
        main(
            [
                "index",
                f"--dataset={models['demo']}",
                f"--out={tactile_only}",
                "--tactile-encoder=" + str(models["base"] / "cnn3" / "best"),
            ]
        )
        == 0
    )
    assert main(["eval", f"--index={tactile_only}", f"--out={tmp_path / 'e'}"]) == 1
    assert "no image features" in capsys.readouterr().err
    assert (
        main(
            [
                "train",
                "--encoder=image",
                f"--datasets={models['demo']}",
                f"--out={tmp_path / 't'}",
                "--architecture=cnn3",
            ]
        )
        == 1
    )
    assert "resnet18, alexnet" in capsys.readouterr().err


@pytest.mark.slow
def test_neighbours_recording_holds_k_ranks_per_policy_for_every_frame(models, tmp_path):
    from tests.fixtures.rrd import rows_per_entity

    rrd = tmp_path / "nn.rrd"
    args = [f"--index={models['index']}", f"--dataset={models['demo']}", "--episode=1", "--k=3", f"--save={rrd}"]
    assert main(["viz", "neighbours", *args]) == 0
    frames = int((load_index(models["index"]).episode == 1).sum())
    rows = rows_per_entity(rrd)
    assert rows["/query/camera"] == rows["/query/tactile"] == frames
    for policy in ("T-Dex", "NN-Image", "NN-Tactile"):
        for rank in (1, 2, 3):
            assert rows[f"/neighbours/{policy}/rank_{rank}/camera"] == frames
        assert rows[f"/neighbours/{policy}/chosen/text"] == frames
        assert "/neighbours/" + policy + "/rank_4/camera" not in rows
    assert rows["/neighbours/T-Dex/distances/tactile"] == rows["/neighbours/T-Dex/distances/image"] == frames
    assert main(["viz", "neighbours", *args[:-1], f"--save={tmp_path / 'x.rrd'}", "--policies=NN-Nothing"]) == 1
