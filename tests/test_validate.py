"""`tdex validate` catches a dataset that was tampered with."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from tdex_data.config import IngestConfig
from tdex_data.contract import TACTILE
from tdex_data.errors import DatasetError
from tdex_data.ingest import ingest
from tdex_data.validate import validate


@pytest.fixture(scope="module")
def dataset(raw_factory, tmp_path_factory) -> Path:
    raw = raw_factory.get("play", recordings=2, seconds=4.0, cameras=1, seed=5)
    out = tmp_path_factory.mktemp("validate") / "ds"
    ingest(IngestConfig(raw_root=raw, output_root=out, repo_id="t/ds", workers=1), progress=False)
    return out


@pytest.fixture
def copy(dataset, tmp_path) -> Path:
    target = tmp_path / "ds"
    shutil.copytree(dataset, target)
    return target


def test_a_sound_dataset_passes_every_check(dataset):
    report = validate(dataset)
    assert report.ok, report.problems
    assert report.checked == ["files", "schema", "lineage", "stats", "videos", "lerobot"]


def test_a_deleted_video_file_is_caught(copy):
    next(copy.glob("videos/*/*/*.mp4")).unlink()
    report = validate(copy)
    assert any("video file" in p and "missing" in p for p in report.problems), report.problems
    with pytest.raises(DatasetError, match="missing"):
        report.raise_for_problems()


def test_a_changed_parquet_row_is_caught(copy):
    path = next(copy.glob("data/*/*.parquet"))
    table = pq.read_table(path)
    tactile = np.stack(table.column(TACTILE).to_pylist()).astype(np.float32)
    tactile[3, 100] += 1.0  # one value of one frame
    column = pa.FixedSizeListArray.from_arrays(pa.array(tactile.reshape(-1)), tactile.shape[1])
    table = table.set_column(table.schema.get_field_index(TACTILE), table.schema.field(TACTILE), column)
    pq.write_table(table, path)
    problems = validate(copy).problems
    assert any("episode 0" in p and TACTILE in p and "differs" in p for p in problems), problems


def test_a_truncated_video_is_caught(copy):
    path = next(copy.glob("videos/*/*/*.mp4"))
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 3])
    assert not validate(copy).ok


def test_edited_stats_are_caught(copy):
    path = copy / "meta/stats.json"
    stats = json.loads(path.read_text())
    stats[TACTILE]["mean"][0] += 5.0
    path.write_text(json.dumps(stats))
    assert any("stats.json" in p and TACTILE in p for p in validate(copy).problems)


def test_a_changed_schema_is_caught(copy):
    path = copy / "meta/info.json"
    info = json.loads(path.read_text())
    info["features"][TACTILE]["names"][0] = "renamed"
    path.write_text(json.dumps(info))
    assert any("names" in p for p in validate(copy).problems)


def test_a_folder_that_is_not_a_tdex_dataset_raises(tmp_path):
    (tmp_path / "meta").mkdir()
    (tmp_path / "meta" / "info.json").write_text("{}")
    with pytest.raises(DatasetError, match=r"tdex_ingest\.json"):
        validate(tmp_path)
