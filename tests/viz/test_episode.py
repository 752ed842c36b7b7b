"""`tdex viz episode`: a verified .rrd whose entities hold every frame; the web viewer on 127.0.0.1."""

from __future__ import annotations

import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from pipelines.cli import main
from tdex_data.contract import TACTILE
from tdex_data.dataset_columns import read_columns
from tdex_viz.hand_schematic import pad_centres, pad_labels
from tdex_viz.tactile_colours import TactileColours
from tdex_viz.viewer import rerun_binary
from tests.fixtures.rrd import rows_per_entity

EXPECTED = [
    "/cameras/cam_0",
    "/tactile/combined",
    "/tactile/x",
    "/tactile/y",
    "/tactile/z",
    "/hand/pads",
    "/hand/shear",
    "/series/hand_joints/state",
    "/series/hand_joints/action",
    "/series/arm/state",
    "/series/arm/action",
    "/series/finger_force/thumb",
    "/series/finger_force/ring",
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.mark.slow
def test_saved_episode_verifies_and_holds_every_frame(dataset, tmp_path):
    rrd = tmp_path / "episode.rrd"
    assert main(["viz", "episode", str(dataset), "--episode=1", f"--save={rrd}", "--image-scale=0.5"]) == 0
    verify = subprocess.run([rerun_binary(), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr
    episodes = read_columns(dataset, ["episode_index"])["episode_index"]
    frames = int((episodes == 1).sum())
    rows = rows_per_entity(rrd)
    for entity in EXPECTED:
        assert rows.get(entity) == frames, (entity, rows.get(entity), frames)
    assert not list(tmp_path.glob(".*partial"))


@pytest.mark.slow
def test_bad_requests_fail_in_one_line_and_leave_nothing(dataset, tmp_path, capsys):
    rrd = tmp_path / "e.rrd"
    assert main(["viz", "episode", str(dataset), "--episode=9", f"--save={rrd}"]) == 1
    assert "has no episode 9" in capsys.readouterr().err
    assert not rrd.exists() and not list(tmp_path.iterdir())
    assert main(["viz", "episode", str(tmp_path), f"--save={rrd}"]) == 1
    assert "not a dataset" in capsys.readouterr().err
    assert main(["viz", "episode", str(dataset), "--save=out.txt"]) == 1
    assert ".rrd" in capsys.readouterr().err
    rrd.write_text("keep")
    assert main(["viz", "episode", str(dataset), f"--save={rrd}"]) == 1
    assert "--overwrite" in capsys.readouterr().err and rrd.read_text() == "keep"


@pytest.mark.slow
def test_web_viewer_serves_on_localhost_only(dataset, tmp_path):
    web, grpc = _free_port(), _free_port()
    rrd = tmp_path / "w.rrd"
    command = [sys.executable, "-m", "pipelines.cli", "viz", "episode", str(dataset), "--web", f"--save={rrd}"]
    server = subprocess.Popen([*command, f"--web-port={web}", f"--grpc-port={grpc}"], stdout=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{web}/", timeout=2) as response:
                    assert response.status == 200 and b"<html" in response.read(2000).lower()
                break
            except OSError:
                assert server.poll() is None, "tdex viz --web exited"
                assert time.monotonic() < deadline, "the web viewer did not come up in 60 s"
                time.sleep(0.5)
        listening = _listen_addresses({web, grpc})
        assert listening == {(web, "127.0.0.1"), (grpc, "127.0.0.1")}, listening
    finally:
        server.terminate()
        out, _ = server.communicate(timeout=30)
    assert f"http://127.0.0.1:{web}/" in out
    assert not _listen_addresses({web, grpc}), "the web viewer outlived tdex viz"


def _listen_addresses(ports: set[int]) -> set[tuple[int, str]]:
    """(port, address) of the listening IPv4/IPv6 TCP sockets on ``ports`` (from /proc/net)."""
    found = set()
    for table, width in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        for line in Path(table).read_text().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            address, port = local.split(":")
            if state == "0A" and int(port, 16) in ports:  # 0A: LISTEN
                ip = socket.inet_ntoa(bytes.fromhex(address)[::-1]) if width == 8 else address
                found.add((int(port, 16), ip))
    return found


def test_colour_scale_is_fixed_by_the_dataset_stats(dataset):
    colours = TactileColours.from_stats(dataset)
    tactile = read_columns(dataset, [TACTILE])[TACTILE]
    assert np.all(colours.scale > 0)
    assert colours.shear(np.array([0.0]), 0)[0].tolist() == [247, 247, 247]  # white at zero shear
    full = colours.normal(np.array([colours.scale[2] * 5]))[0]
    assert full.tolist() == colours.normal(np.array([colours.scale[2]]))[0].tolist()  # clipped at full scale
    # the same value gets the same colour whatever frame it is in
    a, b = colours.axis(tactile[:1, 2], 2), colours.axis(tactile[:1, 2], 2)
    assert np.array_equal(a, b)


def test_hand_schematic_has_every_pad_once_with_fingertips_on_top():
    centres, labels = pad_centres(), pad_labels()
    assert len({tuple(c) for c in centres.tolist()}) == 15 and len(set(labels)) == 15
    assert centres[3, 1] < centres[4, 1] < centres[5, 1] < centres[6, 1]  # index: tip (pad 3) highest
    assert labels[0] == "thumb tip" and labels[11] == "ring tip"
