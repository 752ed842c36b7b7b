"""Task-agnostic play in the simulator: what the tactile encoder is pre-trained on.

A play session strings random primitives — reach and grasp an object, pinch it between thumb
and index, push it, fidget the fingers, pause — each a few keyframes of wrist and hand targets
joined by minimum-jerk segments, aimed at the objects on the table, failures included (a grasp
closes wherever the object happens to be by then). Recording ``n`` of a set draws everything,
objects included, from ``np.random.default_rng([seed, n])``: the output depends only on the seed.

>>> simulate_play(SimPlayConfig(out="raw/sim_play", minutes=2, seed=0))  # doctest: +SKIP
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np

from tdex_data.contract import NUM_HAND_JOINTS
from tdex_data.recording_set import write_recording_set
from tdex_sim.config import SimPlayConfig
from tdex_sim.scene import MOUNT_POS, Scene, build_model, default_objects

FINGER_REACH = 0.15  # palm-to-fingertip distance along the fingers, m (where to put the palm to reach)
OPEN_HAND = np.array([0.0, 0.1, 0.1, 0.1] * 3 + [0.6, 0.2, 0.1, 0.1])
POWER_GRASP = np.array([0.0, 1.1, 1.0, 0.8] * 3 + [1.2, 0.9, 0.8, 0.8])
PINCH = np.array([0.0, 0.9, 0.7, 0.6] + [0.0, 0.1, 0.1, 0.1] * 2 + [1.3, 0.8, 0.7, 0.6])


def _min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10 - 15 * s + 6 * s * s)


class KeyframeController:
    """Targets interpolated between keyframes ``(time, hand (16,), wrist (6,))`` by minimum jerk."""

    def __init__(self, keyframes: list[tuple[float, np.ndarray, np.ndarray]]):
        self.times = np.array([k[0] for k in keyframes])
        self.hand = np.stack([k[1] for k in keyframes])
        self.wrist = np.stack([k[2] for k in keyframes])

    def __call__(self, t: float, data: object = None) -> tuple[np.ndarray, np.ndarray]:
        i = int(np.searchsorted(self.times, t, side="right")) - 1
        if i >= len(self.times) - 1:
            return self.hand[-1], self.wrist[-1]
        i = max(i, 0)
        s = _min_jerk((t - self.times[i]) / max(self.times[i + 1] - self.times[i], 1e-9))
        return self.hand[i] + s * (self.hand[i + 1] - self.hand[i]), self.wrist[i] + s * (
            self.wrist[i + 1] - self.wrist[i]
        )


def _wrist_over(xy: np.ndarray, height: float, rng: np.random.Generator, tilt: float = 0.25) -> np.ndarray:
    """Wrist joint targets that put the fingertips over ``xy`` with the palm ``height`` above the table."""
    palm = np.array([xy[0] - FINGER_REACH * 0.8, xy[1], height])
    rotation = rng.uniform(-tilt, tilt, 3) * np.array([1.0, 0.6, 1.0])
    return np.concatenate([palm - np.array(MOUNT_POS), rotation])


def play_keyframes(rng: np.random.Generator, seconds: float, objects: list[np.ndarray]) -> list:
    """Keyframes of one play session: random primitives aimed at the object positions."""
    frames: list[tuple[float, np.ndarray, np.ndarray]] = []
    t = 0.0
    home = np.concatenate([np.zeros(3), np.zeros(3)])
    frames.append((t, OPEN_HAND, home))
    while t < seconds:
        kind = rng.choice(["grasp", "pinch", "push", "fidget", "pause"], p=[0.35, 0.2, 0.2, 0.15, 0.1])
        target = objects[rng.integers(len(objects))][:2] + rng.normal(0, 0.015, 2)
        hover = _wrist_over(target, rng.uniform(0.09, 0.13), rng)
        low = hover.copy()
        low[2] -= rng.uniform(0.04, 0.08)
        jitter = rng.normal(0, 0.15, NUM_HAND_JOINTS)
        if kind == "grasp":
            closed = POWER_GRASP * rng.uniform(0.7, 1.2) + jitter
            lift = low.copy()
            lift[2] += rng.uniform(0.02, 0.06)
            steps = [
                (1.0, OPEN_HAND, hover),
                (0.8, OPEN_HAND, low),
                (0.8, closed, low),
                (1.0, closed, lift),
                (0.8, closed, low),
                (0.6, OPEN_HAND, low),
                (0.6, OPEN_HAND, hover),
            ]
        elif kind == "pinch":
            closed = PINCH * rng.uniform(0.8, 1.2) + jitter * 0.5
            steps = [
                (1.0, OPEN_HAND, hover),
                (0.8, OPEN_HAND, low),
                (0.8, closed, low),
                (0.6, closed, low),
                (0.6, OPEN_HAND, hover),
            ]
        elif kind == "push":
            pushed = low.copy()
            pushed[:2] += rng.normal(0, 0.04, 2)
            curled = OPEN_HAND + np.abs(jitter)
            steps = [(1.0, curled, hover), (0.8, curled, low), (1.2, curled, pushed), (0.8, curled, hover)]
        elif kind == "fidget":
            steps = [
                (0.6, np.clip(POWER_GRASP * rng.uniform(0, 1, NUM_HAND_JOINTS) + jitter, -0.2, 1.5), low)
                for _ in range(3)
            ]
        else:
            steps = [(rng.uniform(0.5, 1.5), frames[-1][1], frames[-1][2])]
        for duration, hand, wrist in steps:
            t += duration * rng.uniform(0.8, 1.25)
            frames.append((t, np.asarray(hand, dtype=np.float64), np.asarray(wrist, dtype=np.float64)))
    return frames


def _simulate_recording(config: SimPlayConfig, seconds: list[float], number: int, folder: Path) -> Path:
    from tdex_sim.recorder import SimRecorder

    rng = np.random.default_rng([config.seed, number])
    scene = Scene(default_objects(rng))
    model = build_model(scene)
    keyframes = play_keyframes(rng, seconds[number - 1], [np.array(o.pos) for o in scene.objects])
    recorder = SimRecorder(model, rng, config.cameras, (config.height, config.width))
    return recorder.run(KeyframeController(keyframes), seconds[number - 1], folder)


def simulate_play(config: SimPlayConfig, progress: bool = True) -> list[Path]:
    """Write ``config.minutes`` of simulated play under ``config.out``; return the recording folders."""
    config.validate()
    seconds = config.recording_seconds()
    return write_recording_set(
        Path(config.out),
        len(seconds),
        partial(_simulate_recording, config, seconds),
        workers=config.workers,
        overwrite=config.overwrite,
        what="sim play",
        progress=progress,
    )
