"""Bad input: a one-line error naming the recording, the file and the problem; nothing left behind."""

from __future__ import annotations

import pickle
import shutil
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tdex_data.config import IngestConfig
from tdex_data.contract import (
    ARM_STREAM,
    CAMERA_METADATA_FILE,
    CAMERA_VIDEO_FILE,
    H5_STREAMS,
    HAND_COMMAND_STREAM,
    HAND_STREAM,
    TACTILE_STREAM,
)
from tdex_data.errors import AlignmentError, RawFormatError, TdexError
from tdex_data.ingest import STAGING_PREFIX, ingest
from tdex_data.raw_format import find_recordings
from tdex_data.validate import validate

RECORDING = "demonstration_1"


def _rewrite(path: Path, key: str, values: np.ndarray) -> None:
    with h5py.File(path, "r+") as handle:
        del handle[key]
        handle.create_dataset(key, data=values)


def _read(path: Path, key: str) -> np.ndarray:
    with h5py.File(path) as handle:
        return handle[key][()]


def missing_file(rec: Path) -> None:
    (rec / HAND_COMMAND_STREAM.file).unlink()


def unreadable_file(rec: Path) -> None:
    (rec / HAND_STREAM.file).write_bytes(b"this is not an HDF5 file")


def truncated_h5(rec: Path) -> None:
    path = rec / TACTILE_STREAM.file
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def missing_key(rec: Path) -> None:
    with h5py.File(rec / HAND_STREAM.file, "r+") as handle:
        del handle["efforts"]


def wrong_shape(rec: Path) -> None:
    path = rec / TACTILE_STREAM.file
    _rewrite(path, "sensor_values", _read(path, "sensor_values")[..., :2])


def nan_values(rec: Path) -> None:
    path = rec / TACTILE_STREAM.file
    values = _read(path, "sensor_values")
    values[:, 4, 5, 2] = np.nan  # every row, so a used row is hit
    _rewrite(path, "sensor_values", values)


def inf_positions(rec: Path) -> None:
    path = rec / ARM_STREAM.file
    values = _read(path, "positions")
    values[len(values) // 2, 0] = np.inf
    _rewrite(path, "positions", values)


def non_monotonic(rec: Path) -> None:
    path = rec / HAND_STREAM.file
    times = _read(path, "timestamps")
    times[100], times[101] = times[101], times[100]
    _rewrite(path, "timestamps", times)


def duplicated_timestamp(rec: Path) -> None:
    path = rec / ARM_STREAM.file
    times = _read(path, "timestamps")
    times[50] = times[49]
    _rewrite(path, "timestamps", times)


def camera_count_mismatch(rec: Path) -> None:
    path = rec / CAMERA_METADATA_FILE.format(camera=0)
    metadata = pickle.loads(path.read_bytes())
    metadata["timestamps"] = metadata["timestamps"][:-5]
    path.write_bytes(pickle.dumps(metadata))


def corrupt_metadata(rec: Path) -> None:
    (rec / CAMERA_METADATA_FILE.format(camera=1)).write_bytes(b"\x80\x04garbage")


def corrupt_video(rec: Path) -> None:
    (rec / CAMERA_VIDEO_FILE.format(camera=0)).write_bytes(b"RIFF" + bytes(2000))


def no_overlap(rec: Path) -> None:
    path = rec / ARM_STREAM.file
    _rewrite(path, "timestamps", _read(path, "timestamps") + 3600.0)


def empty_recording(rec: Path) -> None:
    for stream in H5_STREAMS:
        with h5py.File(rec / stream.file, "r+") as handle:
            for key in (*stream.arrays, "timestamps"):
                values = handle[key][()]
                del handle[key]
                handle.create_dataset(key, data=values[:0])


def gap_in_stream(rec: Path) -> None:
    path = rec / TACTILE_STREAM.file  # drop 0.5 s of tactile samples in the middle
    times = _read(path, "timestamps")
    keep = (times < times[0] + 1.5) | (times > times[0] + 2.0)
    for key in ("timestamps", "sensor_values"):
        _rewrite(path, key, _read(path, key)[keep])


CASES: list[tuple[Callable[[Path], None], type[TdexError], str, str]] = [
    (missing_file, RawFormatError, HAND_COMMAND_STREAM.file, "missing"),
    (unreadable_file, RawFormatError, HAND_STREAM.file, "cannot open"),
    (truncated_h5, RawFormatError, TACTILE_STREAM.file, "cannot"),
    (missing_key, RawFormatError, HAND_STREAM.file, "missing dataset 'efforts'"),
    (wrong_shape, RawFormatError, TACTILE_STREAM.file, "shape"),
    (nan_values, RawFormatError, TACTILE_STREAM.file, "NaN or inf"),
    (inf_positions, RawFormatError, ARM_STREAM.file, "NaN or inf"),
    (non_monotonic, RawFormatError, HAND_STREAM.file, "decreasing timestamp at row 101"),
    (duplicated_timestamp, RawFormatError, ARM_STREAM.file, "duplicated timestamp at row 50"),
    (camera_count_mismatch, RawFormatError, CAMERA_VIDEO_FILE.format(camera=0), "frames but"),
    (corrupt_metadata, RawFormatError, CAMERA_METADATA_FILE.format(camera=1), "cannot unpickle"),
    (corrupt_video, RawFormatError, CAMERA_VIDEO_FILE.format(camera=0), "video"),
    (no_overlap, AlignmentError, ARM_STREAM.file, "do not overlap"),
    (empty_recording, RawFormatError, TACTILE_STREAM.file, "empty"),
    (gap_in_stream, AlignmentError, TACTILE_STREAM.file, "lags a step by"),
]


@pytest.fixture(scope="module")
def pristine(raw_factory) -> Path:
    return raw_factory.get("play", recordings=2, seconds=4.0, cameras=2, seed=3)


def _assert_nothing_left(parent: Path, out: Path) -> None:
    assert not out.exists(), "a partial dataset was left behind"
    assert not list(parent.glob(STAGING_PREFIX + "*")), "the staging folder was left behind"


@pytest.mark.parametrize(("damage", "error", "file", "words"), CASES, ids=[c[0].__name__ for c in CASES])
def test_bad_input_fails_cleanly(pristine, tmp_path, damage, error, file, words):
    raw = tmp_path / "raw"
    shutil.copytree(pristine, raw)
    damage(raw / RECORDING)
    out = tmp_path / "datasets" / "ds"
    with pytest.raises(error) as caught:
        ingest(IngestConfig(raw_root=raw, output_root=out, repo_id="t/ds", workers=1), progress=False)
    message = str(caught.value)
    assert "\n" not in message
    assert RECORDING in message and file in message and words in message, message
    _assert_nothing_left(out.parent, out)


def video_cut_short(rec: Path) -> None:
    path = rec / CAMERA_VIDEO_FILE.format(camera=1)  # the header still announces every frame
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * 0.6)])


WORKER_CASES = [  # damage only a worker process sees (planning reads neither)
    (nan_values, TACTILE_STREAM.file, "NaN or inf"),
    (video_cut_short, CAMERA_VIDEO_FILE.format(camera=1), "video ended after"),
]


@pytest.mark.parametrize(("damage", "file", "words"), WORKER_CASES, ids=[c[0].__name__ for c in WORKER_CASES])
def test_errors_inside_worker_processes_arrive_whole(pristine, tmp_path, damage, file, words):
    raw = tmp_path / "raw"
    shutil.copytree(pristine, raw)
    damage(raw / "demonstration_2")
    out = tmp_path / "datasets" / "ds"
    with pytest.raises(RawFormatError) as caught:
        ingest(IngestConfig(raw_root=raw, output_root=out, repo_id="t/ds", workers=2), progress=False)
    message = str(caught.value)
    assert "demonstration_2" in message and file in message and words in message, message
    _assert_nothing_left(out.parent, out)


@pytest.mark.parametrize(
    "error",
    [RawFormatError("rec", "f.h5", "bad"), RawFormatError("rec", None, "bad"), AlignmentError("rec", "gap")],
    ids=["raw", "raw-no-file", "alignment"],
)
def test_errors_survive_pickling(error):
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is type(error) and str(copy) == str(error) and copy.__dict__ == error.__dict__


def test_a_failed_overwrite_keeps_the_old_dataset(pristine, tmp_path):
    raw = tmp_path / "raw"
    shutil.copytree(pristine, raw)
    out = tmp_path / "datasets" / "ds"
    ingest(IngestConfig(raw_root=raw, output_root=out, repo_id="t/ds", workers=1), progress=False)
    missing_file(raw / RECORDING)
    with pytest.raises(RawFormatError):
        ingest(IngestConfig(raw_root=raw, output_root=out, repo_id="t/ds", workers=1, overwrite=True), progress=False)
    assert validate(out).ok
    assert not list(out.parent.glob(STAGING_PREFIX + "*"))


def test_lag_can_be_accepted_on_request(pristine, tmp_path):
    raw = tmp_path / "raw"
    shutil.copytree(pristine, raw)
    gap_in_stream(raw / RECORDING)
    out = tmp_path / "ds"
    report = ingest(
        IngestConfig(raw_root=raw, output_root=out, repo_id="t/ds", workers=1, allow_lag=True), progress=False
    )
    assert report.max_lags()["tactile"]["max_ms"] > 100


def test_an_empty_raw_root_is_refused(tmp_path):
    (tmp_path / "raw").mkdir()
    with pytest.raises(RawFormatError, match="no recording folders"):
        find_recordings(tmp_path / "raw")


# -- property: random damage never yields anything but a valid dataset or our own error -----------
DAMAGE_FILES = [s.file for s in H5_STREAMS] + [
    CAMERA_VIDEO_FILE.format(camera=0),
    CAMERA_METADATA_FILE.format(camera=0),
]


@st.composite
def damage_plans(draw):
    file = draw(st.sampled_from(DAMAGE_FILES))
    kind = draw(st.sampled_from(["truncate", "flip", "zero", "nan_rows", "shuffle_times"]))
    return file, kind, draw(st.floats(0.0, 1.0)), draw(st.integers(0, 2**31 - 1))


def _apply(rec: Path, file: str, kind: str, fraction: float, seed: int) -> None:
    path = rec / file
    rng = np.random.default_rng(seed)
    if kind in ("truncate", "flip", "zero") or not file.endswith(".h5"):
        data = bytearray(path.read_bytes())
        at = int(fraction * (len(data) - 1))
        if kind == "truncate":
            data = data[:at]
        elif kind == "flip":
            for i in rng.integers(0, len(data), 16):
                data[i] ^= 0xFF
        else:
            data[at : at + 4096] = bytes(len(data[at : at + 4096]))
        path.write_bytes(bytes(data))
        return
    with h5py.File(path, "r+") as handle:
        if kind == "nan_rows":
            key = next(k for k in handle if k not in ("timestamps", "num_datapoints", "record_frequency"))
            values = handle[key][()]
            values[rng.integers(0, len(values), 3)] = np.nan
        else:
            key = "timestamps"
            values = handle[key][()]
            rng.shuffle(values[: max(2, int(fraction * len(values)))])
        del handle[key]
        handle.create_dataset(key, data=values)


@pytest.mark.slow
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(plan=damage_plans())
def test_random_damage_gives_a_valid_dataset_or_our_error(pristine, tmp_path_factory, plan):
    base = tmp_path_factory.mktemp("damage")
    raw = base / "raw"
    shutil.copytree(pristine, raw)
    _apply(raw / RECORDING, *plan)
    out = base / "ds"
    try:
        ingest(IngestConfig(raw_root=raw, output_root=out, repo_id="t/ds", workers=1), progress=False)
    except TdexError as exc:
        assert "\n" not in str(exc)
        _assert_nothing_left(base, out)
        return
    assert validate(out).ok


def test_a_camera_size_that_changes_between_recordings_is_refused(raw_factory, tmp_path):
    from tdex_data.synth import SynthConfig, synthesize

    raw = raw_factory.copy(tmp_path, kind="play", recordings=2, seconds=4.0, cameras=2, seed=3)
    other = tmp_path / "other"
    synthesize(SynthConfig(out=other, recordings=1, seconds=4.0, cameras=2, height=64, width=96), progress=False)
    shutil.rmtree(raw / "demonstration_2")
    shutil.move(other / RECORDING, raw / "demonstration_2")
    out = tmp_path / "datasets" / "ds"
    with pytest.raises(RawFormatError, match=r"demonstration_2/cam_0_rgb_video\.avi: frames are 96x64 but"):
        ingest(IngestConfig(raw_root=raw, output_root=out, repo_id="t/ds", workers=1), progress=False)
    _assert_nothing_left(out.parent, out)
