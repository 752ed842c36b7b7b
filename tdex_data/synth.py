"""Synthetic teleoperation recordings in the Open-Teach layout, for tests, demos and benchmarks.

A recording is generated from one *session script*: keyframes of the hand's commanded pose,
of the extra flexion it commands past contact ("squeeze"), of the arm's end-effector pose and
of the objects on the table, joined by minimum-jerk segments. Every stream is sampled from
that one script at its own jittered timestamps, so the streams agree with each other: the
measured joints trail the command by a lag and stop at the object while squeezing, the pads of
the squeezing fingers press exactly then, and each camera frame draws the scene at its own
time. ``play`` strings random reach / grasp / pinch / push / fidget primitives with pauses;
``demo`` performs one structured task (reach, grasp, lift and turn, put down, release,
retract) on an object whose pose varies per recording.

Recording ``n`` (folder ``demonstration_n``, from 1) draws everything from
``np.random.default_rng([seed, n])``, so the output does not depend on ``workers``. A call
writes into a temporary sibling of ``out`` and moves the recordings into place only when all
of them are complete.

``synthesize(SynthConfig(out=Path("raw/play"), seconds=60))`` writes ``raw/play/demonstration_1``
and ``_2``; the script behind a recording can also be inspected without writing anything:

>>> session = build_session(np.random.default_rng([0, 1]), "demo", 20.0)
>>> len(session.contacts), session.objects.shape[1:]  # one grasp of one object
(1, (1, 4))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import cv2
import numpy as np

from tdex_data.contract import (
    ARM_STREAM,
    CAMERA_HZ,
    DATASET_KINDS,
    FINGER_PADS,
    FINGERTIP_ORDER,
    HAND_COMMAND_STREAM,
    HAND_STREAM,
    NUM_HAND_JOINTS,
    NUM_PADS,
    TACTILE_STREAM,
    TAXEL_GRID,
    TAXELS_PER_PAD,
)
from tdex_data.errors import ConfigError
from tdex_data.kinematics import allegro_right_hand
from tdex_data.raw_format import RecordingWriter
from tdex_data.recording_set import write_recording_set

# --- Recordings and clocks ------------------------------------------------------------------
MIN_IMAGE_SIDE = 64  # smallest camera height/width accepted (pixels, must also be even)
BASE_EPOCH_S = 1702480000.0  # ROS epoch seconds of the first synthetic session (Dec 2023)
RECORDING_SPACING_S = 60.0  # idle time between consecutive recordings, on top of their length
RECORDING_START_SPREAD_S = 30.0  # random extra delay before each recording starts
START_OFFSET_MAX_S = 0.5  # each stream starts up to this long after the recording starts
END_OFFSET_MAX_S = 0.3  # ... and stops up to this long before the recording ends
PERIOD_JITTER = 0.1  # sample intervals vary uniformly by ±10 % of the nominal period
SCRIPT_MARGIN_S = 1.0  # the session script runs this much past the recording length

# --- Motion limits --------------------------------------------------------------------------
MIN_JERK_PEAK = 1.875  # peak speed of a min-jerk move = 1.875 · distance / duration
ARM_SPEED_MAX = 0.15  # m/s, peak end-effector speed
ARM_SPEED_MIN = 0.05  # m/s, slowest peak speed drawn for a move
ARM_TURN_MAX = 1.0  # rad/s, peak wrist rotation speed
JOINT_SPEED_MAX = 2.0  # rad/s, peak commanded joint speed
JOINT_MARGIN = 0.03  # keyframes keep this fraction of each joint's range inside its limits
JOINT_CLIP_RAD = 1e-3  # measured joints are clipped this far inside the limits
WORKSPACE_CENTER = np.array([0.45, 0.0, 0.25])  # m, centre of the end-effector workspace
WORKSPACE_HALF = np.array([0.15, 0.15, 0.10])  # m, half extent (30 × 30 × 20 cm)
TURN_LIMIT_RAD = np.array([0.25, 0.2, 0.6])  # roll, pitch, yaw offsets of the wrist in play

# --- Hand model -----------------------------------------------------------------------------
LAG_RANGE_S = (0.02, 0.04)  # measured joints trail the command by this delay
BLOCKED_FRACTION = 0.85  # share of the squeeze the object stops (the rest still moves)
TRACKING_WOBBLE_RAD = 0.003  # amplitude of the smooth tracking error per joint
WOBBLE_HZ = (0.3, 3.0)  # frequency range of the tracking error's sinusoids
WOBBLE_TERMS = 3  # sinusoids per joint
EFFORT_GAIN = (4.0, 6.0)  # PD-like torque per rad of (command - measured)
EFFORT_NOISE = 0.01  # std of the effort noise
EFFORT_LIMIT = 1.5  # |effort| is clipped here (Allegro torques sit within about ±1)
# Flexion joints per finger (the squeeze acts on them); joints 0, 4, 8 abduct, 12 opposes.
FLEX_JOINTS: dict[str, tuple[int, ...]] = {
    "index": (1, 2, 3),
    "middle": (5, 6, 7),
    "ring": (9, 10, 11),
    "thumb": (13, 14, 15),
}
SQUEEZE_RAD = (0.06, 0.15)  # extra flexion commanded past contact, per joint (grasp, pinch)
PUSH_SQUEEZE_RAD = (0.03, 0.08)  # ... when pushing

# Hand postures: per joint (low, high) radians, drawn uniformly; order index, middle, ring,
# thumb, each [abduction/opposition, flex, flex, flex].
_FINGER = tuple[tuple[float, float], ...]
_OPEN_FINGER: _FINGER = ((-0.1, 0.1), (0.0, 0.2), (0.0, 0.2), (0.0, 0.2))
_WIDE_FINGER: _FINGER = ((-0.15, 0.15), (0.0, 0.15), (0.0, 0.15), (0.0, 0.15))
_RELAXED_FINGER: _FINGER = ((-0.2, 0.2), (0.1, 0.9), (0.1, 0.9), (0.1, 0.9))
_POWER_FINGER: _FINGER = ((-0.1, 0.1), (0.5, 0.8), (0.5, 0.8), (0.3, 0.6))
_PINCH_INDEX: _FINGER = ((-0.1, 0.05), (0.6, 0.85), (0.5, 0.75), (0.3, 0.5))
_TUCKED_FINGER: _FINGER = ((-0.1, 0.1), (0.0, 0.3), (0.0, 0.3), (0.0, 0.3))
_PUSH_FINGER: _FINGER = ((-0.1, 0.1), (0.2, 0.45), (0.2, 0.4), (0.1, 0.3))
POSTURES: dict[str, tuple[tuple[float, float], ...]] = {
    "open": _OPEN_FINGER * 3 + ((0.35, 0.6), (0.1, 0.4), (0.0, 0.3), (0.0, 0.3)),
    "wide": _WIDE_FINGER * 3 + ((0.7, 1.0), (0.1, 0.3), (0.0, 0.2), (0.0, 0.2)),
    "relaxed": _RELAXED_FINGER * 3 + ((0.4, 1.2), (0.1, 0.9), (0.0, 0.8), (0.0, 0.8)),
    "power": _POWER_FINGER * 3 + ((1.0, 1.3), (0.5, 0.9), (0.3, 0.6), (0.3, 0.6)),
    "pinch": _PINCH_INDEX + _TUCKED_FINGER * 2 + ((1.1, 1.35), (0.8, 1.1), (0.4, 0.7), (0.4, 0.7)),
    "push": _PUSH_FINGER * 3 + ((0.4, 0.7), (0.2, 0.5), (0.2, 0.5), (0.2, 0.5)),
}
DEMO_POSTURE_SPREAD = 0.3  # demos draw postures from this fraction of the play ranges

# --- Scene ----------------------------------------------------------------------------------
TABLE_Z = 0.07  # m, table top height in the arm base frame
TABLE_X = (0.1, 1.0)  # m, table extent
TABLE_Y = (-0.5, 0.5)
OBJECT_X = (0.48, 0.72)  # m, where play objects rest (reachable with the grasp offset)
OBJECT_Y = (-0.09, 0.09)
OBJECT_SIZE = ((0.04, 0.07), (0.04, 0.07), (0.05, 0.09))  # m, box side x, y and height ranges
GRASP_OFFSET = np.array([0.15, 0.0, -0.07])  # m, object centre relative to the wrist when held
DEMO_OBJECT_CENTER = (0.62, 0.0)  # m, centre of the demo object's pose box
DEMO_OBJECT_BOX = (0.10, 0.15)  # m, the demo object's x and y vary within this box
DEMO_OBJECT_YAW = 0.3  # rad, ± yaw of the demo object
DEMO_HOME = np.array([0.40, 0.0, 0.31])  # m, wrist pose the demos start and end at
# Base wrist orientation: the palm faces down, fingers point away from the robot (+x).
BASE_QUATERNION = np.array([0.0, np.sqrt(0.5), 0.0, np.sqrt(0.5)])  # x, y, z, w: +90° about y
WRIST_IN_PALM = np.array([0.0, 0.0, -0.095])  # m, the arm's end-effector point in the palm frame

# --- Tactile model --------------------------------------------------------------------------
FORCE_PER_RAD = 1500.0  # normal reading per rad of blocked squeeze, summed over a finger
NORMAL_LIMIT = 1000.0  # readings are clipped here (the original code clamps at ±1000)
SHEAR_LIMIT = 150.0  # |shear| is clipped here
SHEAR_STATIC = (20.0, 80.0)  # range of the grip's constant shear per contact
SHEAR_PER_MPS = 1000.0  # shear per m/s of arm motion while in contact
SHEAR_PER_RADPS = 30.0  # shear per rad/s of finger flexion while in contact
SHEAR_FORCE_SCALE = 200.0  # shear saturates as tanh(normal / this)
BLOB_SIGMA = (0.7, 1.4)  # taxels, spread of a contact blob on the 4 × 4 grid
TACTILE_NOISE = (2.0, 4.0)  # range of the per-recording sensor noise std
DRIFT_AMPLITUDE = (1.0, 5.0)  # range of the slow drift amplitude per pad and axis
DRIFT_PERIOD_S = (30.0, 300.0)  # range of the drift period
TACTILE_CHUNK = 8192  # samples generated at a time (bounds temporary memory)
PAD_FINGER = np.array(
    [FINGERTIP_ORDER.index(f) for p in range(NUM_PADS) for f, pads in FINGER_PADS.items() if p in pads]
)

# --- Cameras --------------------------------------------------------------------------------
# (eye, target) in metres for cameras 0 and 1; further cameras circle the table.
CAMERA_VIEWS = (
    ((1.15, 0.05, 0.62), (0.55, 0.0, 0.12)),
    ((0.60, -0.80, 0.55), (0.52, 0.0, 0.12)),
)
CAMERA_ORBIT = (0.85, 0.55, 2.4)  # radius, height (m) and azimuth step (rad) of cameras ≥ 2
FOCAL_FRACTION = 0.85  # focal length as a fraction of the image width
NEAR_M = 0.05  # points closer than this to a camera are pushed to it
WALL_TOP, WALL_BOTTOM = (205, 208, 214), (170, 174, 182)  # RGB
TABLE_COLOR, TABLE_LINE = (150, 118, 84), (132, 102, 72)
ARM_COLOR, PALM_COLOR, FINGER_COLOR = (70, 70, 78), (45, 45, 50), (95, 95, 105)
TIP_IDLE, TIP_PRESSED = np.array([225.0, 225.0, 225.0]), np.array([235.0, 40.0, 30.0])
TIP_FULL_FORCE = 400.0  # pad reading drawn fully red
OBJECT_COLORS = ((200, 50, 45), (45, 90, 200), (230, 190, 40))  # RGB of play objects
DEMO_OBJECT_COLOR = (40, 160, 70)
Colors = tuple[tuple[int, int, int], ...]  # RGB per object
PALM_CORNERS = np.array([[0.0, 0.055, 0.01], [0.0, -0.055, 0.01], [0.0, -0.045, -0.09], [0.0, 0.045, -0.09]])


@dataclass
class SynthConfig:
    """Options of `tdex synth`: what to synthesize and where."""

    # folder that receives one sub-folder per recording (demonstration_1, ...)
    out: Path = field(metadata={"help": "folder to write the recordings into"})
    # play (random primitives with pauses) or demo (one structured task per recording)
    kind: str = field(default="play", metadata={"help": "play | demo"})
    # number of recording folders to write
    recordings: int = field(default=2, metadata={"help": "number of recordings"})
    # length of each recording in seconds
    seconds: float = field(default=30.0, metadata={"help": "length of each recording (s)"})
    # seed of everything random; recording n uses default_rng([seed, n])
    seed: int = field(default=0, metadata={"help": "random seed"})
    # number of cameras per recording (0 writes none)
    cameras: int = field(default=2, metadata={"help": "cameras per recording"})
    # camera image height in pixels (even, >= 64)
    height: int = field(default=480, metadata={"help": "image height (px)"})
    # camera image width in pixels (even, >= 64)
    width: int = field(default=640, metadata={"help": "image width (px)"})
    # processes writing recordings in parallel (results do not depend on it)
    workers: int = field(default=1, metadata={"help": "parallel writer processes"})
    # replace recordings already in `out` instead of refusing
    overwrite: bool = field(default=False, metadata={"help": "replace existing recordings"})

    def validate(self) -> None:
        """Raise `ConfigError` naming the first invalid option."""
        if self.kind not in DATASET_KINDS:
            raise ConfigError(f"synth: kind must be one of {', '.join(DATASET_KINDS)}, got {self.kind!r}")
        checks = [
            (self.recordings >= 1, f"recordings must be >= 1, got {self.recordings}"),
            (self.seconds > 0, f"seconds must be > 0, got {self.seconds}"),
            (self.cameras >= 0, f"cameras must be >= 0, got {self.cameras}"),
            (self.workers >= 1, f"workers must be >= 1, got {self.workers}"),
        ]
        for name in ("height", "width"):
            value = getattr(self, name)
            ok = value >= MIN_IMAGE_SIDE and value % 2 == 0
            checks.append((ok, f"{name} must be even and >= {MIN_IMAGE_SIDE}, got {value}"))
        for ok, message in checks:
            if not ok:
                raise ConfigError(f"synth: {message}")


# =============================================================================================
# Writing recordings
# =============================================================================================


def synthesize(config: SynthConfig, progress: bool = True) -> list[Path]:
    """Write ``config.recordings`` synthetic recordings under ``config.out``; return their paths.

    Recordings are written into a temporary sibling folder of ``out`` and moved into place
    when all are complete; on any error the temporary folder is removed and ``out`` is left
    as it was. Existing ``demonstration_*`` folders in ``out`` are an error unless
    ``config.overwrite``, which replaces all of them. Raises `ConfigError` for invalid options.
    """
    config.validate()
    write_one = partial(_write_recording, config)
    return write_recording_set(
        Path(config.out),
        config.recordings,
        write_one,
        workers=config.workers,
        overwrite=config.overwrite,
        what=f"synth {config.kind}",
        progress=progress,
    )


def _write_recording(config: SynthConfig, number: int, folder: Path) -> Path:
    """Generate recording ``number`` from ``default_rng([seed, number])`` and write it to ``folder``."""
    rng = np.random.default_rng([config.seed, number])
    epoch = BASE_EPOCH_S + (number - 1) * (config.seconds + RECORDING_SPACING_S)
    epoch += rng.uniform(0.0, RECORDING_START_SPREAD_S)
    session = build_session(rng, config.kind, config.seconds)
    writer = RecordingWriter(folder)

    t = stream_times(rng, HAND_COMMAND_STREAM.nominal_hz, config.seconds)
    writer.write_stream(HAND_COMMAND_STREAM, epoch + t, positions=session.hand_command(t))

    t = stream_times(rng, HAND_STREAM.nominal_hz, config.seconds)
    positions, velocities, efforts = hand_state(session, rng, t)
    writer.write_stream(HAND_STREAM, epoch + t, positions=positions, velocitys=velocities, efforts=efforts)

    t = stream_times(rng, ARM_STREAM.nominal_hz, config.seconds)
    arm_xyz, arm_quat = session.arm_pose(t)
    writer.write_stream(ARM_STREAM, epoch + t, positions=arm_xyz, orientations=arm_quat)

    t = stream_times(rng, TACTILE_STREAM.nominal_hz, config.seconds)
    writer.write_stream(TACTILE_STREAM, epoch + t, sensor_values=tactile_values(session, rng, t))

    for camera in range(config.cameras):
        t = stream_times(rng, CAMERA_HZ, config.seconds)
        scene = SceneCamera.for_camera(camera, config.height, config.width)
        frames = FrameGeometry.compute(session, scene, t)
        with writer.camera(camera, config.height, config.width, CAMERA_HZ) as video:
            for k in range(len(t)):
                video.write(frames.draw(k), float(epoch + t[k]))
    return folder


def stream_times(rng: np.random.Generator, hz: float, seconds: float) -> np.ndarray:
    """Jittered sample times (s from the recording start, float64, strictly increasing).

    The stream starts 0–`START_OFFSET_MAX_S` after the recording start, stops up to
    `END_OFFSET_MAX_S` before ``seconds``, and each interval is the nominal period ±
    `PERIOD_JITTER`. At least two samples are returned.
    """
    start = rng.uniform(0.0, START_OFFSET_MAX_S)
    end = max(seconds - rng.uniform(0.0, END_OFFSET_MAX_S), start)
    period = 1.0 / hz
    count = int(np.ceil((end - start) / (period * (1.0 - PERIOD_JITTER)))) + 2
    steps = period * (1.0 + rng.uniform(-PERIOD_JITTER, PERIOD_JITTER, count - 1))
    times = start + np.concatenate([[0.0], np.cumsum(steps)])
    keep = max(int(np.searchsorted(times, end, side="right")), 2)
    return times[:keep]


# =============================================================================================
# The session script: keyframes joined by minimum-jerk segments
# =============================================================================================


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk progress s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1]; speed and acceleration vanish at the ends."""
    return tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))


def min_jerk_rate(tau: np.ndarray) -> np.ndarray:
    """ds/dτ of `min_jerk`: 30 τ² (1 − τ)²."""
    return 30.0 * tau**2 * (1.0 - tau) ** 2


def interpolate(times: np.ndarray, values: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Value and time derivative at ``t`` of min-jerk segments through keyframes.

    ``times`` (K,) strictly increasing, ``values`` (K, ...). Before the first and after the
    last keyframe the value holds still. Returns arrays of shape (len(t), ...).
    """
    segment = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    start = times[segment]
    duration = times[segment + 1] - start
    raw = (t - start) / duration
    tau = np.clip(raw, 0.0, 1.0)
    inside = (raw >= 0.0) & (raw <= 1.0)
    delta = values[segment + 1] - values[segment]
    shape = (len(t),) + (1,) * (values.ndim - 1)
    value = values[segment] + delta * min_jerk(tau).reshape(shape)
    rate = delta * (np.where(inside, min_jerk_rate(tau), 0.0) / duration).reshape(shape)
    return value, rate


@dataclass(frozen=True)
class Contact:
    """How the pads press during one contact: per-pad weight, blob shape and grip shear."""

    weights: np.ndarray  # (15,) share of the finger's force each pad feels (0 = untouched)
    blobs: np.ndarray  # (15, 16) peak-normalised Gaussian over each pad's taxels
    shear_direction: np.ndarray  # (15, 2) unit vector of the grip's static shear (x, y)
    shear_static: float  # magnitude of that static shear at full grip


@dataclass(frozen=True)
class Session:
    """Continuous-time world state of one recording, evaluated at any times (s from start).

    Tracks share keyframe times; segment k (between keyframes k and k+1) belongs to contact
    ``segment_contact[k]`` or to none (-1).
    """

    times: np.ndarray  # (K,) s
    reach: np.ndarray  # (K, 16) rad, commanded pose without the squeeze
    squeeze: np.ndarray  # (K, 16) rad, extra flexion commanded past contact (0 when free)
    arm_xyz: np.ndarray  # (K, 3) m, end-effector position
    arm_rpy: np.ndarray  # (K, 3) rad, world roll/pitch/yaw offsets from BASE_QUATERNION
    objects: np.ndarray  # (K, M, 4) object centre x, y, z (m) and yaw (rad)
    object_sizes: np.ndarray  # (M, 3) m, box sides
    object_colors: Colors  # RGB per object
    segment_contact: np.ndarray  # (K-1,) int, contact index per segment or -1
    contacts: tuple[Contact, ...]
    lag_s: float  # measured joints trail the command by this delay
    wobble: np.ndarray  # (3, 16, WOBBLE_TERMS) amplitude (rad), frequency (Hz), phase (rad)

    def hand_command(self, t: np.ndarray) -> np.ndarray:
        """Commanded joints (N, 16), rad, strictly within the joint limits."""
        reach, _ = interpolate(self.times, self.reach, t)
        squeeze, _ = interpolate(self.times, self.squeeze, t)
        return reach + squeeze

    def hand_measured(self, t: np.ndarray) -> np.ndarray:
        """Measured joints (N, 16), rad: the command delayed by ``lag_s``, blocked by the object, wobbling."""
        reach, _ = interpolate(self.times, self.reach, t - self.lag_s)
        squeeze, _ = interpolate(self.times, self.squeeze, t - self.lag_s)
        amplitude, frequency, phase = self.wobble
        wobble = (amplitude * np.sin(2 * np.pi * frequency * t[:, None, None] + phase)).sum(axis=2)
        hand = allegro_right_hand()
        q = reach + (1.0 - BLOCKED_FRACTION) * squeeze + wobble
        return np.clip(q, hand.lower + JOINT_CLIP_RAD, hand.upper - JOINT_CLIP_RAD)

    def arm_pose(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End-effector position (N, 3) m and unit quaternion (N, 4) x, y, z, w."""
        xyz, _ = interpolate(self.times, self.arm_xyz, t)
        rpy, _ = interpolate(self.times, self.arm_rpy, t)
        return xyz, orientation(rpy)

    def arm_velocity(self, t: np.ndarray) -> np.ndarray:
        """End-effector velocity (N, 3), m/s."""
        return interpolate(self.times, self.arm_xyz, t)[1]

    def object_poses(self, t: np.ndarray) -> np.ndarray:
        """Object centres and yaws (N, M, 4): x, y, z in m, yaw in rad."""
        return interpolate(self.times, self.objects, t)[0]

    def contact_at(self, t: np.ndarray) -> np.ndarray:
        """Index of the contact each time falls in (N,), -1 for none; uses the measured (lagged) time."""
        segment = np.clip(np.searchsorted(self.times, t - self.lag_s, side="right") - 1, 0, len(self.times) - 2)
        return self.segment_contact[segment]

    def pad_forces(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Peak normal reading per pad (N, 15) and finger flexion speed per pad (N, 15), rad/s.

        A finger's force is `FORCE_PER_RAD` times the squeeze the object blocks, summed over
        its flexion joints, so pads press exactly while the fingers squeeze.
        """
        squeeze, squeeze_rate = interpolate(self.times, self.squeeze, t - self.lag_s)
        _, reach_rate = interpolate(self.times, self.reach, t - self.lag_s)
        finger_force = np.stack([squeeze[:, FLEX_JOINTS[f]].sum(axis=1) for f in FINGERTIP_ORDER], axis=1)
        finger_force *= FORCE_PER_RAD * BLOCKED_FRACTION
        flex_rate = reach_rate + (1.0 - BLOCKED_FRACTION) * squeeze_rate
        finger_rate = np.stack([flex_rate[:, FLEX_JOINTS[f]].mean(axis=1) for f in FINGERTIP_ORDER], axis=1)
        weights = np.vstack([*(c.weights for c in self.contacts), np.zeros(NUM_PADS)])  # last row: none
        force = finger_force[:, PAD_FINGER] * weights[self.contact_at(t)]
        return np.minimum(force, NORMAL_LIMIT), finger_rate[:, PAD_FINGER]


def hand_state(session: Session, rng: np.random.Generator, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Measured positions (rad), velocities (rad/s, d/dt of positions) and efforts, each (N, 16).

    Efforts are a PD-like term gain · (command − measured) plus noise, clipped to ±`EFFORT_LIMIT`.
    """
    positions = session.hand_measured(t)
    velocities = np.gradient(positions, t, axis=0)
    gain = rng.uniform(*EFFORT_GAIN, NUM_HAND_JOINTS)
    efforts = gain * (session.hand_command(t) - positions) + rng.normal(0.0, EFFORT_NOISE, positions.shape)
    return positions, velocities, np.clip(efforts, -EFFORT_LIMIT, EFFORT_LIMIT)


def tactile_values(session: Session, rng: np.random.Generator, t: np.ndarray) -> np.ndarray:
    """Bias-subtracted XELA readings (N, 15, 16, 3) float32: noise, slow drift and contact blobs.

    Normal force is axis 2; shear (axes 0, 1) follows the grip and the tangential motion of
    the arm and fingers while a pad is pressed.
    """
    noise_std = rng.uniform(*TACTILE_NOISE)
    drift_amplitude = rng.uniform(*DRIFT_AMPLITUDE, (NUM_PADS, 3))
    drift_frequency = 1.0 / rng.uniform(*DRIFT_PERIOD_S, (NUM_PADS, 3))
    drift_phase = rng.uniform(0.0, 2 * np.pi, (NUM_PADS, 3))
    taxel_scale = rng.normal(1.0, 0.25, (NUM_PADS, TAXELS_PER_PAD, 3))
    blobs = np.stack([*(c.blobs for c in session.contacts), np.zeros((NUM_PADS, TAXELS_PER_PAD))])
    statics = np.stack([*(c.shear_direction * c.shear_static for c in session.contacts), np.zeros((NUM_PADS, 2))])
    values = np.empty((len(t), NUM_PADS, TAXELS_PER_PAD, 3), dtype=np.float32)
    for begin in range(0, len(t), TACTILE_CHUNK):
        tc = t[begin : begin + TACTILE_CHUNK]
        chunk = rng.standard_normal((len(tc), NUM_PADS, TAXELS_PER_PAD, 3), dtype=np.float32) * noise_std
        angle = 2 * np.pi * drift_frequency * tc[:, None, None] + drift_phase
        drift = drift_amplitude * (np.sin(angle) - np.sin(drift_phase))  # zero at the start-up bias
        chunk += (drift[:, :, None, :] * taxel_scale).astype(np.float32)
        force, finger_rate = session.pad_forces(tc)
        contact = session.contact_at(tc)
        grip = np.tanh(force / SHEAR_FORCE_SCALE)[:, :, None]
        arm_xy = session.arm_velocity(tc)[:, None, :2]
        shear = grip * (statics[contact] + SHEAR_PER_MPS * arm_xy + SHEAR_PER_RADPS * finger_rate[:, :, None])
        shear = np.clip(shear, -SHEAR_LIMIT, SHEAR_LIMIT)
        blob = blobs[contact]  # (n, 15, 16)
        chunk[..., 2] += (force[:, :, None] * blob).astype(np.float32)
        chunk[..., :2] += (blob[..., None] * shear[:, :, None, :]).astype(np.float32)
        values[begin : begin + len(tc)] = chunk
    return values


# --- Quaternions (x, y, z, w) -----------------------------------------------------------------


def quaternion_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a ⊗ b of quaternions (..., 4) stored x, y, z, w."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def _axis_quaternion(axis: int, angle: np.ndarray) -> np.ndarray:
    q = np.zeros((len(angle), 4))
    q[:, axis] = np.sin(angle / 2)
    q[:, 3] = np.cos(angle / 2)
    return q


def orientation(rpy: np.ndarray) -> np.ndarray:
    """Wrist quaternions (N, 4) x, y, z, w: Rz(yaw) Ry(pitch) Rx(roll) applied after `BASE_QUATERNION`."""
    q = quaternion_multiply(_axis_quaternion(2, rpy[:, 2]), _axis_quaternion(1, rpy[:, 1]))
    q = quaternion_multiply(q, _axis_quaternion(0, rpy[:, 0]))
    q = quaternion_multiply(q, np.broadcast_to(BASE_QUATERNION, q.shape))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3) of unit quaternions (N, 4) x, y, z, w."""
    x, y, z, w = q.T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=1),
        ],
        axis=1,
    )


def _yaw_matrix(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


# --- Script building ------------------------------------------------------------------------


def safe_joint_range() -> tuple[np.ndarray, np.ndarray]:
    """Joint limits shrunk by `JOINT_MARGIN` of each range (16,) rad: where keyframes may lie."""
    hand = allegro_right_hand()
    margin = JOINT_MARGIN * (hand.upper - hand.lower)
    return hand.lower + margin, hand.upper - margin


def draw_posture(
    rng: np.random.Generator, name: str, spread: float = 1.0, center: np.ndarray | None = None
) -> np.ndarray:
    """A hand posture (16,) rad from `POSTURES`, within the safe joint range.

    ``spread`` scales each joint's range around its middle (or ``center``, when given).
    """
    bounds = np.array(POSTURES[name])
    middle = bounds.mean(axis=1) if center is None else center
    q = middle + spread * (rng.random(NUM_HAND_JOINTS) - 0.5) * (bounds[:, 1] - bounds[:, 0])
    low, high = safe_joint_range()
    return np.clip(q, low, high)


def draw_squeeze(
    rng: np.random.Generator, reach: np.ndarray, fingers: tuple[str, ...], span: tuple[float, float]
) -> np.ndarray:
    """Extra flexion (16,) rad on the flexion joints of ``fingers``, keeping reach + squeeze in range."""
    squeeze = np.zeros(NUM_HAND_JOINTS)
    for finger in fingers:
        joints = list(FLEX_JOINTS[finger])
        squeeze[joints] = rng.uniform(*span, len(joints))
    return np.clip(squeeze, 0.0, safe_joint_range()[1] - reach)


def draw_contact(rng: np.random.Generator, pads: dict[int, tuple[float, float]]) -> Contact:
    """A contact pressing each pad of ``pads`` (pad -> weight range) with a Gaussian blob."""
    weights = np.zeros(NUM_PADS)
    blobs = np.zeros((NUM_PADS, TAXELS_PER_PAD))
    rows, cols = np.divmod(np.arange(TAXELS_PER_PAD), TAXEL_GRID)  # taxel = row * 4 + col
    for pad, span in pads.items():
        weights[pad] = rng.uniform(*span)
        center = rng.uniform(0.0, TAXEL_GRID - 1, 2)
        sigma = rng.uniform(*BLOB_SIGMA)
        blobs[pad] = np.exp(-((rows - center[0]) ** 2 + (cols - center[1]) ** 2) / (2 * sigma**2))
    angle = rng.uniform(0.0, 2 * np.pi, NUM_PADS)
    direction = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    return Contact(weights, blobs, direction, float(rng.uniform(*SHEAR_STATIC)))


def _optional_pads(
    rng: np.random.Generator, pads: tuple[int, ...], chance: float, span: tuple[float, float]
) -> dict[int, tuple[float, float]]:
    """Each of ``pads`` with probability ``chance``, mapped to the weight range ``span``."""
    return {pad: span for pad in pads if rng.random() < chance}


def power_contact(rng: np.random.Generator) -> Contact:
    """Whole-hand grasp: fingertip pads, often the middle pads, sometimes the palm-side pads."""
    tips = {FINGER_PADS[f][0]: (0.6, 1.2) for f in FINGER_PADS}
    middles = _optional_pads(rng, tuple(FINGER_PADS[f][1] for f in FINGER_PADS), 0.6, (0.1, 0.5))
    proximal = _optional_pads(rng, tuple(p for pads in FINGER_PADS.values() for p in pads[2:]), 0.3, (0.05, 0.3))
    return draw_contact(rng, {**proximal, **middles, **tips})


def pinch_contact(rng: np.random.Generator) -> Contact:
    """Thumb-index pinch: both fingertip pads, sometimes the index's second pad."""
    pads = {FINGER_PADS["thumb"][0]: (0.8, 1.3), FINGER_PADS["index"][0]: (0.8, 1.3)}
    return draw_contact(rng, {**_optional_pads(rng, (FINGER_PADS["index"][1],), 0.4, (0.1, 0.4)), **pads})


def push_contact(rng: np.random.Generator) -> Contact:
    """Pushing with index, middle and ring: their tip pads, often the second pads."""
    fingers = ("index", "middle", "ring")
    middles = _optional_pads(rng, tuple(FINGER_PADS[f][1] for f in fingers), 0.5, (0.1, 0.4))
    return draw_contact(rng, {**middles, **{FINGER_PADS[f][0]: (0.4, 1.0) for f in fingers}})


def clip_workspace(xyz: np.ndarray) -> np.ndarray:
    """Clip an end-effector position (3,) m into the workspace box."""
    return np.clip(xyz, WORKSPACE_CENTER - WORKSPACE_HALF, WORKSPACE_CENTER + WORKSPACE_HALF)


@dataclass
class _Carry:
    contact: int
    obj: int | None  # object moved with the wrist, if any
    xyz: np.ndarray  # wrist position when the contact began
    yaw: float  # wrist yaw when the contact began
    pose: np.ndarray | None  # object pose when the contact began


class ScriptBuilder:
    """Appends phases to a session script; every track gets a keyframe at each phase's end.

    A phase moves the named tracks to new targets with a min-jerk profile and holds the
    others. Its duration is stretched so the arm, the wrist and the joints stay under
    `ARM_SPEED_MAX` (or the move's own peak speed), `ARM_TURN_MAX` and `JOINT_SPEED_MAX`.
    """

    def __init__(self, reach: np.ndarray, xyz: np.ndarray, rpy: np.ndarray, objects: np.ndarray):
        self.times = [0.0]
        self.reach = [reach]
        self.squeeze = [np.zeros(NUM_HAND_JOINTS)]
        self.xyz = [clip_workspace(xyz)]
        self.rpy = [rpy]
        self.objects = [objects]
        self.segment_contact: list[int] = []
        self.contacts: list[Contact] = []
        self._carry: _Carry | None = None

    @property
    def now(self) -> float:
        return self.times[-1]

    def phase(
        self,
        duration: float,
        reach: np.ndarray | None = None,
        squeeze: np.ndarray | None = None,
        xyz: np.ndarray | None = None,
        rpy: np.ndarray | None = None,
        arm_speed: float = ARM_SPEED_MAX,
    ) -> None:
        """Move to the given targets over ``duration`` s (or longer, to respect the speed limits)."""
        reach = self.reach[-1] if reach is None else reach
        squeeze = self.squeeze[-1] if squeeze is None else squeeze
        xyz = self.xyz[-1] if xyz is None else clip_workspace(xyz)
        rpy = self.rpy[-1] if rpy is None else rpy
        joint_move = np.abs(reach + squeeze - self.reach[-1] - self.squeeze[-1]).max()
        duration = max(
            duration,
            MIN_JERK_PEAK * float(np.linalg.norm(xyz - self.xyz[-1])) / min(arm_speed, ARM_SPEED_MAX),
            MIN_JERK_PEAK * float(np.abs(rpy - self.rpy[-1]).max()) / ARM_TURN_MAX,
            MIN_JERK_PEAK * float(joint_move) / JOINT_SPEED_MAX,
            1e-3,
        )
        objects = self.objects[-1].copy()
        carry = self._carry
        if carry is not None and carry.obj is not None and carry.pose is not None:
            turn = float(rpy[2] - carry.yaw)  # the held object turns with the wrist, about the wrist
            objects[carry.obj, :3] = xyz + _yaw_matrix(turn) @ (carry.pose[:3] - carry.xyz)
            objects[carry.obj, 3] = carry.pose[3] + turn
        self.times.append(self.now + duration)
        self.reach.append(reach)
        self.squeeze.append(squeeze)
        self.xyz.append(xyz)
        self.rpy.append(rpy)
        self.objects.append(objects)
        self.segment_contact.append(-1 if carry is None else carry.contact)

    def hold(self, duration: float) -> None:
        """Keep every track still for ``duration`` s."""
        self.phase(duration)

    def begin_contact(self, contact: Contact, obj: int | None) -> None:
        """Following phases belong to ``contact``; ``obj`` (if any) moves with the wrist."""
        self.contacts.append(contact)
        pose = None if obj is None else self.objects[-1][obj].copy()
        self._carry = _Carry(len(self.contacts) - 1, obj, self.xyz[-1].copy(), float(self.rpy[-1][2]), pose)

    def end_contact(self) -> None:
        """Close the current contact; the squeeze must have been released (zero) by now."""
        if np.any(self.squeeze[-1] != 0.0):
            raise RuntimeError("end_contact() before the squeeze was released")
        self._carry = None

    def build(self, lag_s: float, wobble: np.ndarray, sizes: np.ndarray, colors: Colors) -> Session:
        """The finished script as a `Session` with the given hand lag, tracking wobble and objects."""
        return Session(
            times=np.asarray(self.times),
            reach=np.asarray(self.reach),
            squeeze=np.asarray(self.squeeze),
            arm_xyz=np.asarray(self.xyz),
            arm_rpy=np.asarray(self.rpy),
            objects=np.asarray(self.objects),
            object_sizes=sizes,
            object_colors=colors,
            segment_contact=np.asarray(self.segment_contact, dtype=np.int64),
            contacts=tuple(self.contacts),
            lag_s=lag_s,
            wobble=wobble,
        )


def _up(dz: float) -> np.ndarray:
    """A vertical offset (3,) of ``dz`` metres."""
    return np.array([0.0, 0.0, dz])


def grasp_wrist(pose: np.ndarray) -> np.ndarray:
    """Wrist position (3,) m that holds an object whose pose is ``pose`` (x, y, z, yaw)."""
    return pose[:3] - _yaw_matrix(float(pose[3])) @ GRASP_OFFSET


def _grasp(
    b: ScriptBuilder,
    rng: np.random.Generator,
    obj: int,
    style: str,
    spread: float = 1.0,
    lift: float = 0.06,
    place: np.ndarray | None = None,
    turn: float = 0.0,
    speed: float = ARM_SPEED_MAX,
) -> None:
    """Approach object ``obj`` from above, close (power or pinch), squeeze, lift, move, put down, let go."""
    pose = b.objects[-1][obj]
    wrist = grasp_wrist(pose)
    above = wrist + _up(rng.uniform(0.06, 0.10))
    rpy = np.array([0.0, 0.0, pose[3]]) + rng.normal(0.0, 0.03, 3) * spread
    b.phase(rng.uniform(1.0, 1.8), reach=draw_posture(rng, "wide", spread), xyz=above, rpy=rpy, arm_speed=speed)
    b.phase(rng.uniform(0.8, 1.2), xyz=wrist, arm_speed=speed)
    closed = draw_posture(rng, style, spread)
    b.phase(rng.uniform(0.8, 1.4), reach=closed)
    fingers = ("index", "middle", "ring", "thumb") if style == "power" else ("index", "thumb")
    b.begin_contact(power_contact(rng) if style == "power" else pinch_contact(rng), obj)
    b.phase(rng.uniform(0.3, 0.6), squeeze=draw_squeeze(rng, closed, fingers, SQUEEZE_RAD))
    target = wrist if place is None else grasp_wrist(np.array([*place, pose[2], pose[3]]))
    b.phase(rng.uniform(0.8, 1.4), xyz=wrist + _up(lift), rpy=rpy + np.array([0.0, 0.0, turn]), arm_speed=speed)
    b.hold(rng.uniform(0.3, 1.0))
    b.phase(rng.uniform(0.8, 1.4), xyz=target, arm_speed=speed)
    b.phase(rng.uniform(0.3, 0.5), squeeze=np.zeros(NUM_HAND_JOINTS))
    b.end_contact()
    b.phase(rng.uniform(0.7, 1.2), reach=draw_posture(rng, "open", spread))
    b.phase(rng.uniform(0.8, 1.2), xyz=b.xyz[-1] + _up(rng.uniform(0.06, 0.10)), arm_speed=speed)


def _push(b: ScriptBuilder, rng: np.random.Generator, obj: int) -> None:
    """Press index, middle and ring against object ``obj`` and slide it 5–12 cm across the table."""
    pose = b.objects[-1][obj]
    angle = rng.uniform(0.0, 2 * np.pi)
    direction = np.array([np.cos(angle), np.sin(angle)])
    goal = np.clip(
        pose[:2] + direction * rng.uniform(0.05, 0.12), [OBJECT_X[0], OBJECT_Y[0]], [OBJECT_X[1], OBJECT_Y[1]]
    )
    start = grasp_wrist(pose) - np.r_[direction * 0.02, -0.01]
    rpy = np.array([0.0, 0.0, pose[3]])
    b.phase(rng.uniform(1.0, 1.6), reach=draw_posture(rng, "push"), xyz=start + _up(0.07), rpy=rpy)
    b.phase(rng.uniform(0.8, 1.2), xyz=start)
    b.begin_contact(push_contact(rng), obj)
    b.phase(
        rng.uniform(0.3, 0.5),
        squeeze=draw_squeeze(rng, b.reach[-1], ("index", "middle", "ring"), PUSH_SQUEEZE_RAD),
    )
    b.phase(
        rng.uniform(1.0, 2.0),
        xyz=start + np.r_[goal - pose[:2], 0.0],
        arm_speed=rng.uniform(ARM_SPEED_MIN, 0.1),
    )
    b.phase(rng.uniform(0.3, 0.5), squeeze=np.zeros(NUM_HAND_JOINTS))
    b.end_contact()
    b.phase(rng.uniform(0.8, 1.2), xyz=b.xyz[-1] + _up(0.07), reach=draw_posture(rng, "open"))


def _reach(b: ScriptBuilder, rng: np.random.Generator) -> None:
    """Move the wrist to a random workspace point and the hand to a random relaxed posture."""
    xyz = WORKSPACE_CENTER + rng.uniform(-1.0, 1.0, 3) * WORKSPACE_HALF
    rpy = rng.uniform(-1.0, 1.0, 3) * TURN_LIMIT_RAD
    posture = draw_posture(rng, "relaxed" if rng.random() < 0.6 else "open")
    b.phase(
        rng.uniform(1.0, 2.5),
        reach=posture,
        xyz=xyz,
        rpy=rpy,
        arm_speed=rng.uniform(ARM_SPEED_MIN, ARM_SPEED_MAX),
    )


def _fidget(b: ScriptBuilder, rng: np.random.Generator) -> None:
    """Two or three hand-only posture changes with the arm still."""
    for _ in range(int(rng.integers(2, 4))):
        b.phase(rng.uniform(0.8, 1.6), reach=draw_posture(rng, "relaxed"))


def _place_objects(rng: np.random.Generator, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Random resting poses (count, 4) and sizes (count, 3) of play objects, kept apart."""
    sizes = np.stack([rng.uniform(*span, count) for span in OBJECT_SIZE], axis=1)
    poses = np.zeros((count, 4))
    for k in range(count):
        for _ in range(20):
            xy = rng.uniform([OBJECT_X[0], OBJECT_Y[0]], [OBJECT_X[1], OBJECT_Y[1]])
            if all(np.linalg.norm(xy - poses[j, :2]) > 0.09 for j in range(k)):
                break
        poses[k] = [xy[0], xy[1], TABLE_Z + sizes[k, 2] / 2, rng.uniform(-0.4, 0.4)]
    return poses, sizes


# Play primitives and how often each is drawn.
PLAY_PRIMITIVES = ("grasp", "pinch", "push", "reach", "fidget", "pause")
PLAY_WEIGHTS = (0.24, 0.16, 0.12, 0.2, 0.08, 0.2)
PAUSE_AFTER = 0.5  # chance of a pause after any primitive
PAUSE_S = (2.0, 6.0)  # length of a pause


def _play_primitive(b: ScriptBuilder, rng: np.random.Generator, primitive: str, obj: int) -> None:
    """Append one play primitive (see `PLAY_PRIMITIVES`); ``obj`` is the object it may use."""
    if primitive in ("grasp", "pinch"):
        box_low, box_high = [OBJECT_X[0], OBJECT_Y[0]], [OBJECT_X[1], OBJECT_Y[1]]
        place = rng.uniform(box_low, box_high) if rng.random() < 0.5 else None
        style = "power" if primitive == "grasp" else "pinch"
        speed = rng.uniform(ARM_SPEED_MIN, ARM_SPEED_MAX)
        _grasp(b, rng, obj, style, lift=rng.uniform(0.03, 0.10), place=place, speed=speed)
    elif primitive == "push":
        _push(b, rng, obj)
    elif primitive == "reach":
        _reach(b, rng)
    elif primitive == "fidget":
        _fidget(b, rng)
    if primitive == "pause" or rng.random() < PAUSE_AFTER:
        b.hold(rng.uniform(*PAUSE_S))


def _play_script(rng: np.random.Generator, seconds: float) -> tuple[ScriptBuilder, np.ndarray, Colors]:
    """Random primitives with pauses until ``seconds`` (plus a margin) are covered.

    The operator starts with the hand still above one object and goes for it first (grasp,
    pinch or push), so even a short recording holds a contact.
    """
    count = int(rng.integers(1, 3))
    poses, sizes = _place_objects(rng, count)
    colors = tuple(OBJECT_COLORS[k] for k in rng.permutation(len(OBJECT_COLORS))[:count])
    obj = int(rng.integers(count))
    start = grasp_wrist(poses[obj]) + _up(0.08) + rng.uniform(-0.04, 0.04, 3)
    b = ScriptBuilder(draw_posture(rng, "open"), start, np.zeros(3), poses)
    b.hold(rng.uniform(0.8, 1.5))
    primitive = PLAY_PRIMITIVES[int(rng.integers(3))]  # grasp, pinch or push
    while True:
        _play_primitive(b, rng, primitive, obj)
        if b.now >= seconds + SCRIPT_MARGIN_S:
            return b, sizes, colors
        primitive = PLAY_PRIMITIVES[rng.choice(len(PLAY_PRIMITIVES), p=PLAY_WEIGHTS)]
        obj = int(rng.integers(count))


def _demo_script(rng: np.random.Generator, seconds: float) -> tuple[ScriptBuilder, np.ndarray, Colors]:
    """Reach, grasp, lift and turn, put down, release, retract; then hold until the end.

    The task takes 12–15 s; a shorter recording stops part-way through it, as a recorder
    stopped early would.
    """
    offset = (rng.random(2) - 0.5) * np.array(DEMO_OBJECT_BOX)
    size = np.array([[0.05, 0.06, 0.08]]) + rng.uniform(-0.003, 0.003, (1, 3))
    pose = np.array(
        [
            [
                DEMO_OBJECT_CENTER[0] + offset[0],
                DEMO_OBJECT_CENTER[1] + offset[1],
                TABLE_Z + size[0, 2] / 2,
                rng.uniform(-DEMO_OBJECT_YAW, DEMO_OBJECT_YAW),
            ]
        ]
    )
    home = DEMO_HOME + rng.normal(0.0, 0.005, 3)
    b = ScriptBuilder(draw_posture(rng, "open", DEMO_POSTURE_SPREAD), home, np.zeros(3), pose)
    b.hold(rng.uniform(0.8, 1.5))
    _grasp(
        b,
        rng,
        0,
        "power",
        DEMO_POSTURE_SPREAD,
        lift=rng.uniform(0.08, 0.10),
        turn=rng.uniform(0.5, 0.7),
        speed=rng.uniform(0.10, 0.13),
    )
    b.phase(rng.uniform(1.5, 2.0), xyz=home, rpy=np.zeros(3), reach=draw_posture(rng, "open", DEMO_POSTURE_SPREAD))
    b.hold(max(seconds + SCRIPT_MARGIN_S - b.now, 0.5))
    return b, size, (DEMO_OBJECT_COLOR,)


def build_session(rng: np.random.Generator, kind: str, seconds: float) -> Session:
    """The session script of one recording (``kind`` play or demo) covering ``seconds`` s."""
    builder, sizes, colors = (_play_script if kind == "play" else _demo_script)(rng, seconds)
    lag = rng.uniform(*LAG_RANGE_S)
    wobble = np.stack(
        [
            rng.uniform(0.3, 1.0, (NUM_HAND_JOINTS, WOBBLE_TERMS)) * TRACKING_WOBBLE_RAD / WOBBLE_TERMS,
            rng.uniform(*WOBBLE_HZ, (NUM_HAND_JOINTS, WOBBLE_TERMS)),
            rng.uniform(0.0, 2 * np.pi, (NUM_HAND_JOINTS, WOBBLE_TERMS)),
        ]
    )
    return builder.build(lag, wobble, sizes, colors)


# =============================================================================================
# Cameras: a cached background plus a few primitives per frame
# =============================================================================================


@dataclass(frozen=True)
class SceneCamera:
    """A pinhole camera looking at the table; world frame = arm base, metres."""

    rotation: np.ndarray  # (3, 3) world -> camera rows: right, down, forward
    eye: np.ndarray  # (3,) m
    focal_px: float
    height: int
    width: int

    @staticmethod
    def for_camera(camera: int, height: int, width: int) -> SceneCamera:
        """Camera ``camera``: front and side views for 0 and 1, then points on an orbit."""
        if camera < len(CAMERA_VIEWS):
            eye, target = (np.asarray(v, dtype=np.float64) for v in CAMERA_VIEWS[camera])
        else:
            radius, lift, step = CAMERA_ORBIT
            target = np.array([0.55, 0.0, TABLE_Z])
            azimuth = camera * step
            eye = target + np.array([radius * np.cos(azimuth), radius * np.sin(azimuth), lift])
        forward = (target - eye) / np.linalg.norm(target - eye)
        right = np.cross(forward, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        down = np.cross(forward, right)
        return SceneCamera(np.stack([right, down, forward]), eye, FOCAL_FRACTION * width, height, width)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (..., 2) int32 (x right, y down) of world points (..., 3)."""
        cam = (points - self.eye) @ self.rotation.T
        depth = np.maximum(cam[..., 2], NEAR_M)
        u = self.focal_px * cam[..., 0] / depth + self.width / 2
        v = self.focal_px * cam[..., 1] / depth + self.height / 2
        return np.rint(np.stack([u, v], axis=-1)).clip(-4 * self.width, 4 * self.width).astype(np.int32)

    def background(self) -> np.ndarray:
        """The static scene (H, W, 3) uint8 RGB: wall, table with a grid, robot base."""
        ramp = np.linspace(0.0, 1.0, self.height)[:, None]
        wall = (1 - ramp) * np.array(WALL_TOP) + ramp * np.array(WALL_BOTTOM)
        image = np.ascontiguousarray(np.broadcast_to(wall[:, None, :], (self.height, self.width, 3)).astype(np.uint8))
        (x0, x1), (y0, y1) = TABLE_X, TABLE_Y
        corners = np.array([[x0, y0, TABLE_Z], [x1, y0, TABLE_Z], [x1, y1, TABLE_Z], [x0, y1, TABLE_Z]])
        cv2.fillConvexPoly(image, self.project(corners), TABLE_COLOR)
        thickness = max(1, self.width // 320)
        for x in np.arange(0.2, x1, 0.1):
            a, b = self.project(np.array([[x, y0, TABLE_Z], [x, y1, TABLE_Z]]))
            cv2.line(image, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), TABLE_LINE, thickness)
        for y in np.arange(y0 + 0.1, y1, 0.1):
            a, b = self.project(np.array([[x0, y, TABLE_Z], [x1, y, TABLE_Z]]))
            cv2.line(image, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), TABLE_LINE, thickness)
        base = self.project(np.array([0.0, 0.0, TABLE_Z]))
        cv2.circle(image, (int(base[0]), int(base[1])), max(3, self.width // 25), ARM_COLOR, -1)
        return image


def _box_corners(poses: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Corners (N, M, 8, 3) of boxes: bottom face then top face, each counter-clockwise."""
    signs = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64)
    yaw = poses[..., 3]
    cos, sin = np.cos(yaw)[..., None], np.sin(yaw)[..., None]
    local = signs[None, None] * sizes[None, :, None, :2] / 2  # (1, M, 4, 2)
    x = poses[..., 0:1] + cos * local[..., 0] - sin * local[..., 1]
    y = poses[..., 1:2] + sin * local[..., 0] + cos * local[..., 1]
    half = sizes[None, :, 2:3] / 2
    bottom = np.stack([x, y, np.broadcast_to(poses[..., 2:3] - half, x.shape)], axis=-1)
    top = np.stack([x, y, np.broadcast_to(poses[..., 2:3] + half, x.shape)], axis=-1)
    return np.concatenate([bottom, top], axis=2)


@dataclass(frozen=True)
class FrameGeometry:
    """Everything a camera draws, projected to pixels for every frame at once (small arrays)."""

    background: np.ndarray  # (H, W, 3) uint8
    objects: np.ndarray  # (F, M, 8, 2) int32 box corners
    object_colors: Colors
    base: tuple[int, int]  # arm base pixel
    wrist: np.ndarray  # (F, 2) int32
    palm: np.ndarray  # (F, 4, 2) int32
    fingers: np.ndarray  # (F, 4, 5, 2) int32
    tip_colors: np.ndarray  # (F, 4, 3) uint8, tinted by how hard the finger's pads press
    thickness: int

    @staticmethod
    def compute(session: Session, camera: SceneCamera, t: np.ndarray) -> FrameGeometry:
        """Project the scene of ``session`` at frame times ``t`` (s from recording start)."""
        xyz, quat = session.arm_pose(t)
        rotation = quaternion_matrix(quat)  # (F, 3, 3) palm -> world
        palm_points = np.concatenate(
            [
                allegro_right_hand().chain_points(session.hand_measured(t)).reshape(len(t), -1, 3),
                np.broadcast_to(PALM_CORNERS, (len(t), 4, 3)),
            ],
            axis=1,
        )
        world = xyz[:, None, :] + np.einsum("fij,fpj->fpi", rotation, palm_points - WRIST_IN_PALM)
        pixels = camera.project(world)
        force, _ = session.pad_forces(t)
        finger_force = np.stack([force[:, list(FINGER_PADS[f])].max(axis=1) for f in FINGERTIP_ORDER], axis=1)
        share = np.clip(finger_force / TIP_FULL_FORCE, 0.0, 1.0)[..., None]
        tips = (1 - share) * TIP_IDLE + share * TIP_PRESSED
        base = camera.project(np.array([0.0, 0.0, TABLE_Z + 0.05]))
        return FrameGeometry(
            background=camera.background(),
            objects=camera.project(_box_corners(session.object_poses(t), session.object_sizes)),
            object_colors=session.object_colors,
            base=(int(base[0]), int(base[1])),
            wrist=camera.project(xyz),
            palm=pixels[:, -4:],
            fingers=pixels[:, :-4].reshape(len(t), len(FINGERTIP_ORDER), 5, 2),
            tip_colors=tips.astype(np.uint8),
            thickness=max(1, camera.width // 160),
        )

    def draw(self, k: int) -> np.ndarray:
        """Frame ``k`` (H, W, 3) uint8 RGB: objects, then the arm link and the hand."""
        image = self.background.copy()
        for obj, color in enumerate(self.object_colors):
            corners = self.objects[k, obj]
            cv2.fillConvexPoly(image, cv2.convexHull(corners), _shade(color, 0.7))
            cv2.fillConvexPoly(image, corners[4:], color)
        wrist = (int(self.wrist[k, 0]), int(self.wrist[k, 1]))
        cv2.line(image, self.base, wrist, ARM_COLOR, 4 * self.thickness)
        cv2.fillConvexPoly(image, self.palm[k], PALM_COLOR)
        cv2.polylines(image, list(self.fingers[k]), False, FINGER_COLOR, 2 * self.thickness)
        radius = 2 * self.thickness
        for f in range(len(FINGERTIP_ORDER)):
            tip = self.fingers[k, f, -1]
            color = self.tip_colors[k, f]
            cv2.circle(image, (int(tip[0]), int(tip[1])), radius, (int(color[0]), int(color[1]), int(color[2])), -1)
        return image


def _shade(color: tuple[int, int, int], factor: float) -> tuple[int, int, int]:
    return (int(color[0] * factor), int(color[1] * factor), int(color[2] * factor))
