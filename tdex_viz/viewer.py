"""Sending a finished recording somewhere: an .rrd file, a spawned native viewer, or the web viewer.

The web viewer is the `rerun` command's own (``rerun --web-viewer``), started with ``--bind
127.0.0.1`` so neither its HTTP server nor its gRPC data server listens beyond this machine.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tdex_data.errors import ConfigError

LOCALHOST = "127.0.0.1"
APP_ID = "tdex"  # the Rerun application of every tdex recording


def save_recording(path: Path, recording_id: str, blueprint: Any, log: Callable[[Any], int]) -> int:
    """Write ``log(recording)`` to ``path`` atomically (a ``.partial`` file renamed when complete,
    removed on failure); returns what ``log`` returns (the frame count)."""
    import rerun as rr

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.partial")
    rec = rr.RecordingStream(APP_ID, recording_id=recording_id)
    rec.save(str(partial), default_blueprint=blueprint)
    try:
        frames = log(rec)
    except BaseException:
        rec.disconnect()
        partial.unlink(missing_ok=True)  # nothing half-written stays behind
        raise
    rec.disconnect()
    partial.replace(path)
    return frames


def rerun_binary() -> str:
    """The `rerun` command of this environment (next to the interpreter), else the one on PATH."""
    beside = Path(sys.executable).parent / "rerun"
    found = str(beside) if beside.is_file() else shutil.which("rerun")
    if not found:
        raise ConfigError("the rerun command is not installed (it comes with rerun-sdk)")
    return found


def web_url(web_port: int, grpc_port: int) -> str:
    return f"http://{LOCALHOST}:{web_port}/?url=rerun%2Bhttp%3A%2F%2F{LOCALHOST}%3A{grpc_port}%2Fproxy"


def serve_web(rrd: Path, web_port: int = 9090, grpc_port: int = 9876) -> subprocess.Popen[bytes]:
    """Start the web viewer on 127.0.0.1 serving ``rrd``; stop it with `stop`.

    It runs in a session of its own: the `rerun` launcher starts the viewer binary as a child,
    and `stop` ends the whole group, so no server outlives the command.
    """
    command = [
        rerun_binary(),
        "--web-viewer",
        "--bind",
        LOCALHOST,
        "--port",
        str(grpc_port),
        "--web-viewer-port",
        str(web_port),
        str(rrd),
    ]
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)


def stop(server: subprocess.Popen[bytes], timeout: float = 10.0) -> None:
    """End a `serve_web` process and its children."""
    if server.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(server.pid, signal.SIGTERM)
        try:
            server.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
            server.wait()
