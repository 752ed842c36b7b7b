"""Tests of tdex_data.synth: synthetic Open-Teach recordings that look like real sessions."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from tdex_data import synth
from tdex_data.contract import (
    ARM_STREAM,
    CAMERA_HZ,
    FINGER_PADS,
    H5_STREAMS,
    HAND_COMMAND_STREAM,
    HAND_STREAM,
    TACTILE_STREAM,
    RawStream,
)
from tdex_data.errors import ConfigError
from tdex_data.kinematics import allegro_right_hand, fingertips
from tdex_data.raw_format import RawRecording
from tdex_data.subsample import spatial_keep
from tdex_data.synth import SynthConfig, build_session, synthesize

SMALL = {"seconds": 12.0, "height": 96, "width": 128}  # keeps every recording well under a second
PRESSED = 50.0  # a pad reading above this is a contact, far above the sensor noise


def small_config(out: Path, **overrides: object) -> SynthConfig:
    options: dict = {"out": out, "recordings": 2, "cameras": 2, "seed": 3, **SMALL}
    options.update(overrides)
    return SynthConfig(**options)


@pytest.fixture(scope="session")
def play_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("synth") / "play"
    synthesize(small_config(root), progress=False)
    return root


@pytest.fixture(scope="session")
def recording(play_root: Path) -> RawRecording:
    return RawRecording(play_root / "demonstration_1")


def read_all(recording: RawRecording) -> dict[str, np.ndarray]:
    arrays = {}
    for stream in H5_STREAMS:
        arrays[f"{stream.name}/timestamps"] = recording.timestamps(stream)
        for key in stream.arrays:
            arrays[f"{stream.name}/{key}"] = recording.read_array(stream, key)
    return arrays


def first_frame(recording: RawRecording, camera: int) -> np.ndarray:
    return next(iter(recording.camera_frames(camera))).to_ndarray(format="rgb24")


def align(times: np.ndarray, to: np.ndarray) -> np.ndarray:
    """Rows of ``times`` that belong to each of ``to``: next-or-equal sample, clipped."""
    return np.clip(np.searchsorted(times, to, side="left"), 0, len(times) - 1)


def session_streams(kind: str, number: int, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """Measured joints at 300 Hz and arm xyz aligned to them, straight from the session script."""
    rng = np.random.default_rng([0, number])
    session = build_session(rng, kind, seconds)
    hand_t = synth.stream_times(rng, HAND_STREAM.nominal_hz, seconds)
    arm_t = synth.stream_times(rng, ARM_STREAM.nominal_hz, seconds)
    arm_xyz, _ = session.arm_pose(arm_t)
    return session.hand_measured(hand_t), arm_xyz[align(arm_t, hand_t)]


# --- layout, config and the atomic write -----------------------------------------------------


def test_writes_named_recordings_and_nothing_else(play_root: Path) -> None:
    assert sorted(p.name for p in play_root.iterdir()) == ["demonstration_1", "demonstration_2"]
    assert [p.name for p in play_root.parent.iterdir()] == ["play"]  # no staging folder left
    recording = RawRecording(play_root / "demonstration_2")
    assert recording.cameras() == [0, 1]
    assert set(recording.files()) >= {s.file for s in H5_STREAMS}


def test_every_config_field_has_help() -> None:
    for item in dataclasses.fields(SynthConfig):
        assert item.metadata.get("help"), item.name


@pytest.mark.parametrize(
    "overrides",
    [{"kind": "eval"}, {"recordings": 0}, {"seconds": 0.0}, {"height": 62}, {"width": 129}, {"workers": 0}],
)
def test_invalid_config_is_refused(tmp_path: Path, overrides: dict) -> None:
    with pytest.raises(ConfigError):
        synthesize(small_config(tmp_path / "out", **overrides), progress=False)
    assert list(tmp_path.iterdir()) == []


def test_refuses_existing_recordings_unless_overwrite(tmp_path: Path) -> None:
    out = tmp_path / "raw"
    synthesize(small_config(out, recordings=3, cameras=0, seconds=2.0), progress=False)
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*")}
    digest = RawRecording(out / "demonstration_1").file_digest(TACTILE_STREAM.file)
    with pytest.raises(ConfigError, match="raw") as error:
        synthesize(small_config(out, cameras=0, seconds=2.0, seed=4), progress=False)
    assert "\n" not in str(error.value)
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*")} == before
    paths = synthesize(small_config(out, cameras=0, seconds=2.0, seed=4, overwrite=True), progress=False)
    assert [p.name for p in paths] == ["demonstration_1", "demonstration_2"]
    assert sorted(p.name for p in out.iterdir()) == ["demonstration_1", "demonstration_2"]  # stale _3 gone
    assert RawRecording(paths[0]).file_digest(TACTILE_STREAM.file) != digest
    assert sorted(p.name for p in tmp_path.iterdir()) == ["raw"]


def test_failure_leaves_nothing_behind(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    original = synth._write_recording

    def fail_second(config: SynthConfig, number: int, folder: Path) -> Path:
        if number == 2:
            raise RuntimeError("disk full")
        return original(config, number, folder)

    monkeypatch.setattr(synth, "_write_recording", fail_second)
    with pytest.raises(RuntimeError, match="disk full"):
        synthesize(small_config(tmp_path / "raw", cameras=1, seconds=2.0), progress=False)
    assert list(tmp_path.iterdir()) == []


# --- determinism -------------------------------------------------------------------------------


def test_same_seed_same_recordings_regardless_of_workers(play_root: Path, tmp_path: Path) -> None:
    again = synthesize(small_config(tmp_path / "again", workers=2), progress=False)
    for number, path in enumerate(again, start=1):
        ours, theirs = RawRecording(play_root / f"demonstration_{number}"), RawRecording(path)
        a, b = read_all(ours), read_all(theirs)
        assert a.keys() == b.keys()
        for key in a:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
        for camera in (0, 1):
            np.testing.assert_array_equal(ours.camera_timestamps(camera), theirs.camera_timestamps(camera))
            np.testing.assert_array_equal(first_frame(ours, camera), first_frame(theirs, camera))


def test_other_seed_or_recording_differs(play_root: Path, tmp_path: Path) -> None:
    other = synthesize(small_config(tmp_path / "other", recordings=1, seed=4), progress=False)[0]
    first, second = RawRecording(play_root / "demonstration_1"), RawRecording(play_root / "demonstration_2")
    for candidate in (RawRecording(other), second):
        hand = candidate.read_array(HAND_STREAM, "positions")
        assert not np.array_equal(hand[:100], first.read_array(HAND_STREAM, "positions")[:100])
    assert not np.array_equal(first_frame(RawRecording(other), 0), first_frame(first, 0))


# --- clocks ------------------------------------------------------------------------------------


def stream_times(recording: RawRecording) -> dict[str, np.ndarray]:
    times = {s.name: recording.timestamps(s) for s in H5_STREAMS}
    times.update({f"cam_{c}": recording.camera_timestamps(c) for c in recording.cameras()})
    return times


def test_clocks_are_epoch_seconds_with_distinct_starts(recording: RawRecording) -> None:
    times = stream_times(recording)
    starts = np.array([t[0] for t in times.values()])
    ends = np.array([t[-1] for t in times.values()])
    assert (starts > 1.7e9).all() and (starts < 1.8e9).all()  # ROS epoch seconds, Dec 2023
    assert len(set(starts.tolist())) == len(starts) and len(set(ends.tolist())) == len(ends)
    assert starts.max() - starts.min() <= synth.START_OFFSET_MAX_S
    assert starts.max() - starts.min() > 0.01
    for t in times.values():
        assert t.dtype == np.float64 and (np.diff(t) > 0).all()


def test_rates_are_near_nominal_with_jitter(recording: RawRecording) -> None:
    nominal = {s.name: s.nominal_hz for s in H5_STREAMS} | {"cam_0": CAMERA_HZ, "cam_1": CAMERA_HZ}
    for name, t in stream_times(recording).items():
        steps = np.diff(t) * nominal[name]
        assert abs(np.median(steps) - 1.0) < 0.03, name
        assert abs(len(t) / (t[-1] - t[0]) / nominal[name] - 1.0) < 0.03, name
        assert steps.min() > 0.85 and steps.max() < 1.15 and steps.std() > 0.02, name


def test_recordings_of_a_session_follow_each_other(play_root: Path) -> None:
    first = RawRecording(play_root / "demonstration_1").timestamps(HAND_STREAM)
    second = RawRecording(play_root / "demonstration_2").timestamps(HAND_STREAM)
    assert second[0] > first[-1] + 30.0


# --- hand --------------------------------------------------------------------------------------


def test_joints_stay_strictly_within_limits(recording: RawRecording) -> None:
    hand = allegro_right_hand()
    for stream in (HAND_STREAM, HAND_COMMAND_STREAM):
        q = recording.read_array(stream, "positions")
        assert (q > hand.lower).all() and (q < hand.upper).all(), stream.name


def test_velocities_are_the_derivative_of_positions(recording: RawRecording) -> None:
    t = recording.timestamps(HAND_STREAM)
    q = recording.read_array(HAND_STREAM, "positions").astype(np.float64)
    velocity = recording.read_array(HAND_STREAM, "velocitys")
    np.testing.assert_allclose(velocity, np.gradient(q, t - t[0], axis=0), atol=0.05)
    assert np.abs(velocity).max() > 0.5  # the fingers do move


def best_lag(command_t: np.ndarray, command: np.ndarray, t: np.ndarray, measured: np.ndarray) -> float:
    """Delay (s) of ``measured`` behind ``command`` that matches them best, searched 0–80 ms."""
    lags = np.arange(0.0, 0.081, 0.0025)
    errors = []
    for lag in lags:
        shifted = np.stack([np.interp(t - lag, command_t, command[:, j]) for j in range(command.shape[1])], 1)
        errors.append(np.abs(shifted - measured).mean())
    return float(lags[int(np.argmin(errors))])


def test_measured_joints_trail_the_command(recording: RawRecording) -> None:
    lag = best_lag(
        recording.timestamps(HAND_COMMAND_STREAM),
        recording.read_array(HAND_COMMAND_STREAM, "positions"),
        recording.timestamps(HAND_STREAM),
        recording.read_array(HAND_STREAM, "positions"),
    )
    assert 0.015 <= lag <= 0.045


def test_efforts_follow_the_tracking_error(recording: RawRecording) -> None:
    t = recording.timestamps(HAND_STREAM)
    measured = recording.read_array(HAND_STREAM, "positions")
    command_t = recording.timestamps(HAND_COMMAND_STREAM)
    command = recording.read_array(HAND_COMMAND_STREAM, "positions")
    error = np.stack([np.interp(t, command_t, command[:, j]) for j in range(16)], 1) - measured
    efforts = recording.read_array(HAND_STREAM, "efforts")
    assert np.abs(efforts).max() <= synth.EFFORT_LIMIT
    assert np.corrcoef(error.ravel(), efforts.ravel())[0, 1] > 0.9


# --- arm ---------------------------------------------------------------------------------------


def test_arm_stays_in_workspace_with_unit_quaternions(recording: RawRecording) -> None:
    xyz = recording.read_array(ARM_STREAM, "positions")
    quat = recording.read_array(ARM_STREAM, "orientations")
    low, high = synth.WORKSPACE_CENTER - synth.WORKSPACE_HALF, synth.WORKSPACE_CENTER + synth.WORKSPACE_HALF
    assert (xyz >= low - 1e-6).all() and (xyz <= high + 1e-6).all()
    np.testing.assert_allclose(np.linalg.norm(quat, axis=1), 1.0, atol=1e-5)
    assert np.abs(np.einsum("ij,ij->i", quat[1:], quat[:-1])).min() > 0.99  # smooth, no jumps


def test_arm_speed_is_bounded_and_play_pauses() -> None:
    session = build_session(np.random.default_rng([0, 1]), "play", 120.0)
    t = np.arange(0.0, 120.0, 1.0 / 60.0)
    speed = np.linalg.norm(session.arm_velocity(t), axis=1)
    assert speed.max() <= synth.ARM_SPEED_MAX + 1e-9
    assert speed.max() > 0.05
    hand_speed = np.abs(np.gradient(session.hand_measured(t), t, axis=0)).max(axis=1)
    still = (speed < 1e-3) & (hand_speed < 0.1)  # the wobble of the tracking error only
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, still.astype(int), 0])).reshape(-1, 2), axis=1)
    assert runs.max() / 60.0 >= 2.0  # several seconds of stillness
    assert 0.1 < still.mean() < 0.6


# --- tactile -----------------------------------------------------------------------------------


def test_tactile_is_near_zero_at_rest(recording: RawRecording) -> None:
    values = recording.read_array(TACTILE_STREAM, "sensor_values")
    rest = values[:25]  # every script starts with the hand still and free
    assert np.abs(rest.mean()) < 3.0
    assert 1.0 < rest.std() < 8.0
    assert values.dtype == np.float32


def test_contacts_press_coherent_blobs(recording: RawRecording) -> None:
    values = recording.read_array(TACTILE_STREAM, "sensor_values")
    normal = values[..., 2]  # (N, 15, 16)
    assert normal.max() > PRESSED
    row, pad = np.unravel_index(np.argmax(normal.max(axis=2)), normal.shape[:2])
    grid = normal[row, pad].reshape(4, 4)
    peak_r, peak_c = np.unravel_index(np.argmax(grid), grid.shape)
    neighbours = [
        grid[r, c]
        for r, c in ((peak_r - 1, peak_c), (peak_r + 1, peak_c), (peak_r, peak_c - 1), (peak_r, peak_c + 1))
        if 0 <= r < 4 and 0 <= c < 4
    ]
    assert min(neighbours) > 0.2 * grid.max()
    pressed = normal[:, pad].max(axis=1) > PRESSED
    taxels = normal[pressed, pad]  # (n, 16) over the contact
    peak = peak_r * 4 + peak_c
    neighbour = peak + (1 if peak_c < 3 else -1)
    assert np.corrcoef(taxels[:, peak], taxels[:, neighbour])[0, 1] > 0.8
    assert np.abs(values[..., :2]).max() > 10.0  # shear while pressed
    assert np.abs(values[..., :2]).max() <= synth.SHEAR_LIMIT + 30.0


def test_contacts_happen_while_the_fingers_squeeze(recording: RawRecording) -> None:
    tactile_t = recording.timestamps(TACTILE_STREAM)
    normal = recording.read_array(TACTILE_STREAM, "sensor_values")[..., 2].max(axis=2)
    hand_t = recording.timestamps(HAND_STREAM)
    rows = align(hand_t, tactile_t)
    efforts = recording.read_array(HAND_STREAM, "efforts")[rows]
    q = recording.read_array(HAND_STREAM, "positions")[rows]
    index_tip = normal[:, FINGER_PADS["index"][0]]
    pressed, free = index_tip > 2 * PRESSED, index_tip < 15.0
    assert pressed.any() and free.any()
    flexion = q[:, 1:4].sum(axis=1)  # index flexion joints
    assert flexion[pressed].min() > flexion[free].mean()
    assert efforts[pressed][:, 1:4].mean() > efforts[free][:, 1:4].mean() + 0.1  # pushing against the object


# --- cameras -----------------------------------------------------------------------------------


def test_camera_frames_match_metadata(recording: RawRecording) -> None:
    for camera in recording.cameras():
        frames, height, width = recording.camera_info(camera)
        decoded = sum(1 for _ in recording.camera_frames(camera))
        assert decoded == frames == len(recording.camera_timestamps(camera))
        assert (height, width) == (SMALL["height"], SMALL["width"])


def test_frames_show_a_moving_scene_from_two_viewpoints(recording: RawRecording) -> None:
    frames = [f.to_ndarray(format="rgb24").astype(np.int16) for f in recording.camera_frames(0)]
    assert frames[0].std() > 20  # not a blank image
    assert max(np.abs(f - frames[0]).mean() for f in frames) > 1.0  # the hand moves
    assert np.abs(first_frame(recording, 1).astype(np.int16) - frames[0]).mean() > 10  # other viewpoint


# --- plausibility of the motion --------------------------------------------------------------


def kept_per_second(kind: str, threshold: float, number: int, seconds: float = 60.0) -> float:
    hand, arm = session_streams(kind, number, seconds)
    kept = spatial_keep(fingertips(hand), arm, threshold, "combined")
    return len(kept) / seconds


def test_play_subsampling_rate_is_plausible() -> None:
    # T-Dex: ~42k frames kept from 2.5 h of play at 1 cm, about 4.7 per second.
    rates = [kept_per_second("play", 0.01, n) for n in (1, 2, 3)]
    assert all(2.0 < r < 8.0 for r in rates), rates
    assert 3.0 < np.mean(rates) < 7.0, rates


def test_demo_subsampling_keeps_fewer_steps_at_2cm() -> None:
    demo = np.mean([kept_per_second("demo", 0.02, n, 20.0) for n in (1, 2)])
    play = np.mean([kept_per_second("play", 0.01, n) for n in (1, 2)])
    assert 0.5 < demo < play


def test_demos_repeat_one_task_at_varying_object_poses() -> None:
    poses = []
    for number in range(1, 6):
        session = build_session(np.random.default_rng([0, number]), "demo", 20.0)
        assert len(session.contacts) == 1  # one grasp per demonstration
        assert session.objects.shape[1] == 1
        poses.append(session.objects[0, 0, :2])
    offset = np.array(poses) - synth.DEMO_OBJECT_CENTER
    assert (np.abs(offset) <= np.array(synth.DEMO_OBJECT_BOX) / 2).all()
    assert np.ptp(offset, axis=0).min() > 0.01


def test_stream_times_cover_the_recording() -> None:
    rng = np.random.default_rng(0)
    t = synth.stream_times(rng, 100.0, 3.0)
    assert 0.0 <= t[0] <= synth.START_OFFSET_MAX_S
    assert 3.0 - synth.END_OFFSET_MAX_S - 0.011 <= t[-1] <= 3.0


@pytest.mark.parametrize("stream", [TACTILE_STREAM, HAND_STREAM, HAND_COMMAND_STREAM, ARM_STREAM])
def test_arrays_have_contract_shapes(recording: RawRecording, stream: RawStream) -> None:
    n = len(recording.timestamps(stream))
    for key, shape in stream.arrays.items():
        assert recording.read_array(stream, key).shape == (n, *shape)
