"""Simulated play: deterministic from the seed, and tdex ingest reads it like a real recording."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from tdex_data.config import IngestConfig
from tdex_data.contract import CAMERA_HZ, H5_STREAMS, TACTILE_STREAM
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import ConfigError
from tdex_data.ingest import ingest
from tdex_data.raw_format import RawRecording
from tdex_data.validate import validate
from tdex_sim.config import SimPlayConfig
from tdex_sim.play import simulate_play


def _arrays(folder):
    out = {}
    for stream in H5_STREAMS:
        with h5py.File(folder / stream.file) as handle:
            out.update({f"{stream.name}/{k}": handle[k][:] for k in (*stream.arrays, "timestamps")})
    return out


def test_a_recording_is_deterministic_from_its_seed(tmp_path):
    config = {"minutes": 2.0 / 60, "cameras": 0, "seed": 3}
    a = simulate_play(SimPlayConfig(out=tmp_path / "a", **config), progress=False)
    b = simulate_play(SimPlayConfig(out=tmp_path / "b", **config), progress=False)
    c = simulate_play(SimPlayConfig(out=tmp_path / "c", **{**config, "seed": 4}), progress=False)
    first, second, other = _arrays(a[0]), _arrays(b[0]), _arrays(c[0])
    assert first.keys() == second.keys()
    for key in first:
        np.testing.assert_array_equal(first[key], second[key], err_msg=key)
    assert not np.array_equal(first["tactile/sensor_values"], other["tactile/sensor_values"])


def test_rates_follow_the_real_recorder(tmp_path):
    folder = simulate_play(
        SimPlayConfig(out=tmp_path / "r", minutes=3.0 / 60, cameras=1, height=64, width=96), progress=False
    )[0]
    recording = RawRecording(folder)
    streams = [(s.name, recording.timestamps(s), s.nominal_hz) for s in H5_STREAMS]
    streams.append(("cam_0", recording.camera_timestamps(0), CAMERA_HZ))
    starts = []
    for name, times, hz in streams:
        rate = (len(times) - 1) / (times[-1] - times[0])
        assert rate == pytest.approx(hz, rel=0.05), name
        assert np.all(np.diff(times) > 0), name
        starts.append(times[0])
    assert np.ptp(starts) > 0.001  # every stream has its own clock and start


@pytest.mark.slow
def test_simulated_play_ingests_and_validates(tmp_path):
    simulate_play(
        SimPlayConfig(out=tmp_path / "raw", minutes=10.0 / 60, cameras=1, height=96, width=128), progress=False
    )
    report = ingest(
        IngestConfig(
            raw_root=tmp_path / "raw", output_root=tmp_path / "ds", repo_id="sim/play", kind="play", workers=1
        ),
        progress=False,
    )
    assert report.steps > 10
    assert validate(tmp_path / "ds").ok
    tactile = read_columns(tmp_path / "ds", ["observation.tactile"])["observation.tactile"]
    assert np.abs(tactile).max() > 100  # contacts reach hundreds of counts, as on the real pads
    assert TACTILE_STREAM.name == "tactile"


def test_bad_options_are_one_clear_error(tmp_path):
    with pytest.raises(ConfigError, match="minutes"):
        simulate_play(SimPlayConfig(out=tmp_path, minutes=0), progress=False)
    with pytest.raises(ConfigError, match="even"):
        simulate_play(SimPlayConfig(out=tmp_path, height=65), progress=False)


def test_the_sim_commands(tmp_path, capsys):
    from pipelines.cli import main

    assert main(["sim", "play", f"--out={tmp_path / 'play'}", "--minutes=0.02", "--cameras=0"]) == 0
    assert (tmp_path / "play" / "demonstration_1" / TACTILE_STREAM.file).is_file()
    assert main(["sim", "demos", "--task=joystick", "--n=1", f"--out={tmp_path / 'demos'}", "--cameras=0"]) == 0
    sidecar = json.loads((tmp_path / "demos" / "demonstration_1" / "tdex_sim.json").read_text())
    assert sidecar["task"] == "joystick" and sidecar["success"] is True and "stiffness" in sidecar["hidden"]
    capsys.readouterr()
    assert main(["sim", "demos", "--task=nope", f"--out={tmp_path / 'x'}"]) == 1
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "--task must be one of joystick, cup, bowl, book, bottle_cap" in error
    assert main(["sim", "play", f"--out={tmp_path / 'play'}", "--minutes=0.02", "--cameras=0"]) == 1  # no overwrite
    assert "--overwrite" in capsys.readouterr().err
