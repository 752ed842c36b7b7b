"""End-to-end ingestion: synthesize -> ingest -> load with LeRobot -> compare with the raw rows."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from tdex_data.config import IngestConfig
from tdex_data.contract import (
    ACTION,
    CAMERA_METADATA_FILE,
    EFFORT,
    FINGERTIPS,
    H5_STREAMS,
    SOURCE_INDEX,
    SOURCE_TIME,
    STATE,
    TACTILE,
    TDEX_META_FILE,
    camera_key,
    source_index_names,
)
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import ConfigError
from tdex_data.ingest import STAGING_PREFIX, ingest
from tdex_data.kinematics import fingertips
from tdex_data.raw_format import RawRecording, find_recordings
from tdex_data.validate import validate

MIN_PSNR_DB = 30.0  # decoded episode video vs decoded source frame, every frame (measured ~40+ dB)
MEAN_PSNR_DB = 35.0
NEIGHBOUR_DISTINCT_DB = 40.0  # consecutive source frames closer than this count as the same picture


def _ingest(raw: Path, out: Path, **kwargs) -> object:
    options = {"raw_root": raw, "output_root": out, "repo_id": "test/ds", "kind": "play", "workers": 1} | kwargs
    return ingest(IngestConfig(**options), progress=False)


def _raw_tables(recording: Path) -> dict[str, dict[str, np.ndarray]]:
    tables = {}
    for stream in H5_STREAMS:
        with h5py.File(recording / stream.file) as handle:
            tables[stream.name] = {key: handle[key][()] for key in handle if key in {*stream.arrays, "timestamps"}}
    return tables


def _psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
    return float("inf") if mse == 0 else 10 * np.log10(255.0**2 / mse)


@pytest.fixture(scope="module")
def play_dataset(raw_factory, tmp_path_factory):
    raw = raw_factory.get("play", recordings=2, seconds=6.0, cameras=2)
    out = tmp_path_factory.mktemp("ingest") / "play"
    report = _ingest(raw, out, workers=2)
    return raw, out, report


@pytest.mark.slow
def test_round_trip_is_bit_exact_and_video_within_psnr(play_dataset):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    raw, out, _ = play_dataset
    dataset = LeRobotDataset("test/ds", root=out)
    columns = read_columns(out, [SOURCE_INDEX, SOURCE_TIME, "episode_index"])
    names = source_index_names([0, 1])
    recordings = find_recordings(raw)
    tables = [_raw_tables(r) for r in recordings]
    frames = {}
    for e, recording in enumerate(recordings):
        rec = RawRecording(recording)
        for camera in (0, 1):
            frames[e, camera] = [f.to_ndarray(format="rgb24") for f in rec.camera_frames(camera)]
    psnrs = []
    identity_checks = 0
    assert len(dataset) == len(columns[SOURCE_INDEX]) > 20
    for i in range(len(dataset)):
        item = dataset[i]
        episode = int(columns["episode_index"][i])
        rows = dict(zip(names, columns[SOURCE_INDEX][i].tolist(), strict=True))
        raw_t = tables[episode]
        np.testing.assert_array_equal(
            item[TACTILE].numpy(), raw_t["tactile"]["sensor_values"][rows["tactile"]].reshape(-1)
        )
        hand = raw_t["hand"]
        arm = np.concatenate([raw_t["arm"]["positions"][rows["arm"]], raw_t["arm"]["orientations"][rows["arm"]]])
        np.testing.assert_array_equal(item[STATE].numpy(), np.concatenate([hand["positions"][rows["hand"]], arm]))
        np.testing.assert_array_equal(item[EFFORT].numpy(), hand["efforts"][rows["hand"]])
        command = raw_t["hand_command"]["positions"][rows["hand_command"]]
        np.testing.assert_array_equal(item[ACTION].numpy(), np.concatenate([command, arm]))
        np.testing.assert_array_equal(
            item[FINGERTIPS].numpy(), fingertips(hand["positions"][rows["hand"]]).astype(np.float32)
        )
        # spatial rules: the step time is the hand sample's own timestamp, exactly (float64)
        assert columns[SOURCE_TIME][i] == hand["timestamps"][rows["hand"]]
        for camera in (0, 1):
            decoded = (item[camera_key(camera)].numpy().transpose(1, 2, 0) * 255).round()
            source = frames[episode, camera]
            row = rows[f"cam_{camera}"]
            psnrs.append(_psnr(decoded, source[row]))
            # the stored frame is source frame `row`, not a neighbour: wherever a neighbour differs
            # visibly from it, the decoded frame must be closer to `row`
            for other in (row - 1, row + 1):
                if 0 <= other < len(source) and _psnr(source[other], source[row]) < NEIGHBOUR_DISTINCT_DB:
                    assert psnrs[-1] > _psnr(decoded, source[other]), f"step {i} cam {camera} looks like frame {other}"
                    identity_checks += 1
    assert min(psnrs) >= MIN_PSNR_DB, f"worst frame PSNR {min(psnrs):.1f} dB"
    assert np.mean(psnrs) >= MEAN_PSNR_DB
    assert identity_checks > len(dataset)  # most steps have a distinguishable neighbour


def _reference_steps(
    recording: Path, threshold: float, rule: str = "combined", align: str = "next"
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """An independent, literal implementation of the issue's alignment + combined rule."""
    tables = _raw_tables(recording)
    times = {name: t["timestamps"] for name, t in tables.items()}
    for camera in (0, 1):
        import pickle

        with open(recording / CAMERA_METADATA_FILE.format(camera=camera), "rb") as handle:
            times[f"cam_{camera}"] = np.asarray(pickle.load(handle)["timestamps"]) / 1000.0
    t0 = max(t[0] for t in times.values())
    t_end = min(t[-1] for t in times.values())
    hand_t = times["hand"]
    arm_t = times["arm"]

    def next_row(stream_t, t):
        row = 0
        while stream_t[row] < t:
            row += 1
        return row

    def pick(stream_t, t):
        row = next_row(stream_t, t)
        if align == "nearest" and row > 0 and t - stream_t[row - 1] <= stream_t[row] - t:
            return row - 1
        return row

    candidates = [i for i in range(len(hand_t)) if t0 <= hand_t[i] <= t_end]
    tips = fingertips(tables["hand"]["positions"][candidates])
    arm = np.array([tables["arm"]["positions"][pick(arm_t, hand_t[i])] for i in candidates], dtype=np.float64)
    kept = [0]
    for j in range(1, len(candidates)):
        r = kept[-1]
        hand, moved = np.linalg.norm(tips[j] - tips[r]), np.linalg.norm(arm[j] - arm[r])
        if (rule == "combined" and hand + moved > threshold) or (
            rule == "separate" and (hand > threshold or moved > 2 * threshold)
        ):
            kept.append(j)
    step_times = hand_t[[candidates[j] for j in kept]]
    rows = {name: np.array([pick(t, s) for s in step_times]) for name, t in times.items()}
    return step_times, rows


@pytest.mark.slow
def test_steps_match_a_literal_reference_implementation(play_dataset):
    raw, out, _ = play_dataset
    columns = read_columns(out, [SOURCE_INDEX, SOURCE_TIME, "episode_index"])
    names = source_index_names([0, 1])
    for episode, recording in enumerate(find_recordings(raw)):
        mask = columns["episode_index"] == episode
        step_times, rows = _reference_steps(recording, 0.01)
        np.testing.assert_array_equal(columns[SOURCE_TIME][mask], step_times)
        for k, name in enumerate(names):
            np.testing.assert_array_equal(columns[SOURCE_INDEX][mask][:, k], rows[name], err_msg=name)


@pytest.mark.slow
@pytest.mark.parametrize(("rule", "align"), [("separate", "next"), ("combined", "nearest")])
def test_other_rule_and_alignment_match_the_reference(raw_factory, tmp_path, rule, align):
    raw = raw_factory.get("play", recordings=1, seconds=6.0, cameras=2)
    out = tmp_path / "ds"
    _ingest(raw, out, rule=rule, align=align, fps=7, task="stacking")
    columns = read_columns(out, [SOURCE_INDEX, SOURCE_TIME])
    step_times, rows = _reference_steps(find_recordings(raw)[0], 0.01, rule, align)
    np.testing.assert_array_equal(columns[SOURCE_TIME], step_times)
    for k, name in enumerate(source_index_names([0, 1])):
        np.testing.assert_array_equal(columns[SOURCE_INDEX][:, k], rows[name], err_msg=name)
    info = json.loads((out / "meta/info.json").read_text())
    assert info["fps"] == 7
    meta = json.loads((out / TDEX_META_FILE).read_text())
    assert meta["settings"]["task"] == "stacking" and meta["settings"]["rule"] == rule
    assert validate(out).ok


def test_recordings_are_taken_in_natural_order(tmp_path):
    for name in ["demonstration_10", "demonstration_2", "demonstration_1", "demonstration_9", ".hidden"]:
        (tmp_path / name).mkdir()
    names = [p.name for p in find_recordings(tmp_path)]
    assert names == ["demonstration_1", "demonstration_2", "demonstration_9", "demonstration_10"]


@pytest.mark.slow
def test_meta_records_lineage_settings_and_reduction(play_dataset):
    raw, out, report = play_dataset
    meta = json.loads((out / TDEX_META_FILE).read_text())
    assert meta["settings"]["rule"] == "combined" and meta["settings"]["threshold_cm"] == 1.0
    assert [r["folder"] for r in meta["recordings"]] == [p.name for p in find_recordings(raw)]
    first = RawRecording(find_recordings(raw)[0])
    assert meta["recordings"][0]["files_sha256"]["touch_sensor_values.h5"] == first.file_digest(
        "touch_sensor_values.h5"
    )
    totals = meta["totals"]
    assert totals["steps"] == report.steps < totals["tactile_samples"] / 5  # 1 cm keeps a small fraction
    for stream in ("tactile", "arm", "cam_0"):
        lag = totals["lags_ms"][stream]
        assert 0 < lag["worst_episode_p99_ms"] <= lag["max_ms"] < 100
        episodes = [r["lags_ms"][stream] for r in meta["recordings"]]
        assert lag["max_ms"] == max(e["max_ms"] for e in episodes)
        assert all(0 < e["p99_ms"] <= e["max_ms"] for e in episodes)
    summary = report.format()
    assert f"{totals['tactile_samples']} tactile samples -> {totals['steps']} steps" in summary
    assert validate(out).ok


@pytest.mark.slow
def test_rule_none_keeps_every_tactile_sample_at_100_fps(raw_factory, tmp_path):
    raw = raw_factory.get("play", recordings=1, seconds=3.0, cameras=1)
    out = tmp_path / "none"
    report = _ingest(raw, out, rule="none")
    info = json.loads((out / "meta/info.json").read_text())
    assert info["fps"] == 100
    columns = read_columns(out, [SOURCE_TIME, SOURCE_INDEX])
    recording = find_recordings(raw)[0]
    times = [t["timestamps"] for t in _raw_tables(recording).values()]
    times.append(RawRecording(recording).camera_timestamps(0))
    t0, t_end = max(t[0] for t in times), min(t[-1] for t in times)
    tactile_t = times[0]
    np.testing.assert_array_equal(columns[SOURCE_TIME], tactile_t[(tactile_t >= t0) & (tactile_t <= t_end)])
    assert report.steps == len(columns[SOURCE_TIME])
    np.testing.assert_array_equal(np.diff(columns[SOURCE_INDEX][:, 0]), 1)  # consecutive tactile rows
    assert validate(out).ok


@pytest.mark.slow
def test_demo_defaults_task_from_folder_threshold_and_camera_choice(raw_factory, tmp_path):
    source = raw_factory.get("demo", recordings=1, seconds=6.0, cameras=2)
    raw = tmp_path / "cup_unstacking"
    raw.symlink_to(source, target_is_directory=True)
    out = tmp_path / "demo"
    _ingest(raw, out, kind="demo", cameras="1")
    meta = json.loads((out / TDEX_META_FILE).read_text())
    assert meta["settings"]["task"] == "cup_unstacking" and meta["settings"]["threshold_cm"] == 2.0
    info = json.loads((out / "meta/info.json").read_text())
    assert camera_key(1) in info["features"] and camera_key(0) not in info["features"]
    assert info["features"][SOURCE_INDEX]["names"] == source_index_names([1])
    assert validate(out).ok


@pytest.mark.slow
def test_workers_do_not_change_the_data(play_dataset, tmp_path):
    raw, out, _ = play_dataset
    single = tmp_path / "single"
    _ingest(raw, single, workers=1)
    digests = [json.loads((d / TDEX_META_FILE).read_text())["recordings"] for d in (out, single)]
    assert [r["column_sha256"] for r in digests[0]] == [r["column_sha256"] for r in digests[1]]


@pytest.mark.slow
def test_never_overwrites_without_being_asked(play_dataset, tmp_path):
    raw, existing, _ = play_dataset
    out = tmp_path / "ds"
    shutil.copytree(existing, out)
    (out / "keep.txt").write_text("precious")
    with pytest.raises(ConfigError, match="--overwrite"):
        _ingest(raw, out)
    assert (out / "keep.txt").read_text() == "precious"
    _ingest(raw, out, overwrite=True)
    assert not (out / "keep.txt").exists() and validate(out).ok
    assert not list(tmp_path.glob(STAGING_PREFIX + "*"))


@pytest.mark.slow
def test_overwrite_refuses_a_folder_that_is_not_a_tdex_dataset(play_dataset, tmp_path):
    raw, _, _ = play_dataset
    out = tmp_path / "home"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    with pytest.raises(ConfigError, match="not a dataset written by tdex"):
        _ingest(raw, out, overwrite=True)
    assert (out / "thesis.tex").read_text() == "precious"


def test_output_inside_raw_root_is_refused(raw_factory, tmp_path):
    raw = raw_factory.copy(tmp_path, kind="play", recordings=1, seconds=3.0, cameras=0)
    with pytest.raises(ConfigError, match="raw-root"):
        _ingest(raw, raw / "dataset")
