"""Run a controller in the simulator and write what the sensors saw as an Open-Teach recording.

Physics steps at 500 Hz. Each stream samples at its own rate — tactile 100 Hz, hand state and
command 300 Hz, arm 60 Hz, cameras 30 Hz (the real recorder's, `tdex_data.contract`) — at the
first physics step at or after its next scheduled time, the schedule jittered per sample, and
stamps the sample on its own clock (a per-stream offset and timestamp noise on a ROS-like
epoch), so the ingestion has real clock alignment to do. Everything goes through the project's
raw-format writer (`tdex_data.raw_format.RecordingWriter`), exactly the layout `tdex ingest` reads.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tdex_data.contract import (
    ARM_STREAM,
    CAMERA_HZ,
    HAND_COMMAND_STREAM,
    HAND_STREAM,
    NUM_HAND_JOINTS,
    TACTILE_STREAM,
)
from tdex_data.errors import ConfigError
from tdex_data.raw_format import RecordingWriter
from tdex_sim.hand import hand_joint_names
from tdex_sim.scene import CAMERAS, TIMESTEP
from tdex_sim.tactile import TactileNoise, TactileSensor

EPOCH_S = 1733000000.0  # ROS-like epoch seconds of the first simulated session
SCHEDULE_JITTER = 0.15  # std of a sample's schedule, as a fraction of the stream period
CLOCK_OFFSET_S = 0.004  # std of a stream clock's offset from the simulation clock, s
STAMP_NOISE_S = 0.0003  # std of timestamp noise per sample, s
START_DELAY_S = 0.25  # streams start within this many seconds of each other

# (hand targets (16,), wrist targets (6,)) for the time t (s) and the current state
Controller = Callable[[float, object], tuple[np.ndarray, np.ndarray]]


@dataclass
class _Stream:
    hz: float
    offset: float
    next_time: float
    times: list[float]

    def due(self, t: float) -> bool:
        return t + 1e-12 >= self.next_time


def make_renderer(model, size: tuple[int, int]):
    import mujoco

    try:
        return mujoco.Renderer(model, *size)
    except mujoco.FatalError as exc:
        backend = os.environ.get("MUJOCO_GL", "unset")
        raise ConfigError(
            f"sim: offscreen rendering failed with MUJOCO_GL={backend} ({exc}); set MUJOCO_GL=egl before mujoco is "
            "imported (import tdex_sim first), or record with --cameras=0"
        ) from exc


class SimRecorder:
    """One recording: ``run(controller, seconds)`` steps the physics and logs every stream."""

    def __init__(self, model, rng: np.random.Generator, cameras: int = 2, size: tuple[int, int] = (240, 320)):
        import mujoco

        self.mujoco, self.model, self.rng = mujoco, model, rng
        self.data = mujoco.MjData(model)
        self.cameras = list(CAMERAS)[:cameras]
        self.size = size
        self.tactile = TactileSensor(model, TactileNoise(), rng)
        names = hand_joint_names()
        self.qpos = np.array([model.jnt_qposadr[model.joint(n).id] for n in names])
        self.qvel = np.array([model.jnt_dofadr[model.joint(n).id] for n in names])
        self.palm = model.body("base_link").id
        self.epoch = EPOCH_S + rng.uniform(0, 1e5)

    def _stream(self, hz: float) -> _Stream:
        return _Stream(hz, self.rng.normal(0, CLOCK_OFFSET_S), self.rng.uniform(0, START_DELAY_S), [])

    def _advance(self, stream: _Stream, t: float) -> None:
        stream.times.append(self.epoch + t + stream.offset + self.rng.normal(0, STAMP_NOISE_S))
        period = 1.0 / stream.hz
        stream.next_time += period * (1 + self.rng.normal(0, SCHEDULE_JITTER))
        stream.next_time = max(stream.next_time, t + 0.25 * period)

    def run(self, controller: Controller, seconds: float, folder: Path) -> Path:
        """Simulate ``seconds`` under ``controller`` and write the recording into ``folder``."""
        model, data, mj = self.model, self.data, self.mujoco
        writer = RecordingWriter(folder)
        tactile, hand, command, arm = (self._stream(hz) for hz in (100.0, 300.0, 300.0, 60.0))
        cams = [self._stream(CAMERA_HZ) for _ in self.cameras]
        rows: dict[str, list[np.ndarray]] = {k: [] for k in ("tactile", "pos", "vel", "eff", "cmd", "xyz", "quat")}
        renderer = make_renderer(model, self.size) if self.cameras else None
        videos = [writer.camera(i, *self.size, CAMERA_HZ) for i in range(len(self.cameras))]
        try:
            mj.mj_forward(model, data)
            for step in range(round(seconds / TIMESTEP)):
                t = step * TIMESTEP
                hand_target, wrist_target = controller(t, data)
                data.ctrl[:NUM_HAND_JOINTS] = hand_target
                data.ctrl[NUM_HAND_JOINTS:] = wrist_target
                mj.mj_step(model, data)
                t = data.time
                if tactile.due(t):
                    rows["tactile"].append(self.tactile.read(data, t))
                    self._advance(tactile, t)
                if hand.due(t):
                    rows["pos"].append(data.qpos[self.qpos].copy())
                    rows["vel"].append(data.qvel[self.qvel].copy())
                    rows["eff"].append(data.actuator_force[:NUM_HAND_JOINTS].copy())
                    self._advance(hand, t)
                if command.due(t):
                    rows["cmd"].append(data.ctrl[:NUM_HAND_JOINTS].copy())
                    self._advance(command, t)
                if arm.due(t):
                    rows["xyz"].append(data.xpos[self.palm].copy())
                    w, x, y, z = data.xquat[self.palm]
                    rows["quat"].append(np.array([x, y, z, w]))
                    self._advance(arm, t)
                for name, stream, video in zip(self.cameras, cams, videos, strict=True):
                    if stream.due(t) and renderer is not None:
                        renderer.update_scene(data, name)
                        self._advance(stream, t)
                        video.write(renderer.render(), stream.times[-1])
        finally:
            for video in videos:
                video.close()
            if renderer is not None:
                renderer.close()
        writer.write_stream(TACTILE_STREAM, np.array(tactile.times), sensor_values=np.stack(rows["tactile"]))
        writer.write_stream(
            HAND_STREAM,
            np.array(hand.times),
            positions=np.stack(rows["pos"]),
            velocitys=np.stack(rows["vel"]),
            efforts=np.stack(rows["eff"]),
        )
        writer.write_stream(HAND_COMMAND_STREAM, np.array(command.times), positions=np.stack(rows["cmd"]))
        writer.write_stream(
            ARM_STREAM, np.array(arm.times), positions=np.stack(rows["xyz"]), orientations=np.stack(rows["quat"])
        )
        return Path(folder)
