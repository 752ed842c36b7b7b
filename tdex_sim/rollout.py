"""Closed-loop rollouts: a policy drives the simulated hand from what its sensors see.

At `POLICY_HZ` the policy observes — the camera frame rendered at the dataset's frame size and
area-resized to the image encoder's input (as `tdex index` embeds the dataset's frames), the
tactile reading (with the sensor's noise), the hand's joint torques — and the hand and wrist
then track the chosen action until the next decision: the commanded joints, and the palm pose
turned into wrist targets (`tdex_sim.scene.wrist_targets`). The targets move towards the action
no faster than a real arm and hand would (`MAX_WRIST_SPEED`, `MAX_WRIST_TURN`,
`MAX_FINGER_SPEED`, each above the experts' peak speeds): without the limit the wrist reaches
a distant neighbour's pose within a decision and the thrown hand can knock an object into a
"success". A rollout succeeds when the task's success state has held for `SUCCESS_HOLD_S`, and
ends then or at the task's time limit; it is deterministic from its seed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import cv2
import numpy as np

from tdex_data.contract import NUM_HAND_JOINTS, TACTILE_DIM
from tdex_sim.scene import CAMERAS, TIMESTEP, build_model, wrist_targets
from tdex_sim.tactile import TactileNoise, TactileSensor
from tdex_sim.tasks.base import HOME_HAND, HOME_WRIST, Task, TaskInstance

POLICY_HZ = 10.0  # decisions per second (the paper's robot ran at ~15 Hz)
MAX_WRIST_SPEED = 0.4  # m/s: the wrist's targets move at most this fast (the experts peak at 0.35)
MAX_WRIST_TURN = 1.5  # rad/s per wrist hinge (the experts: 1.15)
MAX_FINGER_SPEED = 3.0  # rad/s per finger joint (the experts: 2.8)
SUCCESS_HOLD_S = 0.5  # s: the success state must last this long (an object knocked through it does not count)

# observation {"frame": (H, W, 3) uint8, "tactile": (720,), "torque": (16,)} -> action (23,)
Actor = Callable[[dict[str, np.ndarray]], np.ndarray]


@dataclass
class RolloutResult:
    """How one rollout went."""

    success: bool
    seconds: float  # simulated time until success held for SUCCESS_HOLD_S (or the limit)
    actions: list[np.ndarray] = field(default_factory=list)  # the executed actions, one per decision
    frames: list[np.ndarray] = field(default_factory=list)  # the camera frame of every decision (when kept)


def rollout(
    task: Task,
    instance: TaskInstance,
    act: Actor,
    seed: int,
    camera: int = 0,
    frame_size: tuple[int, int] = (240, 320),
    keep_frames: bool = False,
) -> RolloutResult:
    """Run ``act`` on ``instance`` from the home pose until success or the time limit."""
    import mujoco

    from tdex_sim.recorder import make_renderer

    rng = np.random.default_rng(seed)
    model = build_model(task.scene(instance))
    data = mujoco.MjData(model)
    sensor = TactileSensor(model, TactileNoise(), rng)
    renderer = make_renderer(model, frame_size)
    camera_name = list(CAMERAS)[camera]
    hand, wrist = HOME_HAND.copy(), HOME_WRIST.copy()  # the targets sent to the actuators
    hand_goal, wrist_goal = hand.copy(), wrist.copy()  # where the last action asks them to go
    result = RolloutResult(success=False, seconds=task.time_limit_s)
    steps_per_decision = round(1.0 / (POLICY_HZ * TIMESTEP))
    held = 0  # physics steps the success state has lasted
    try:
        mujoco.mj_forward(model, data)
        for step in range(round(task.time_limit_s / TIMESTEP)):
            if step % steps_per_decision == 0:
                renderer.update_scene(data, camera_name)
                frame = renderer.render()
                observation = {
                    "frame": frame,
                    "tactile": sensor.read(data, data.time).reshape(TACTILE_DIM),
                    "torque": data.actuator_force[:NUM_HAND_JOINTS].astype(np.float32),
                }
                action = np.asarray(act(observation), dtype=np.float64)
                hand_goal, wrist_goal = action[:NUM_HAND_JOINTS], wrist_targets(action[16:19], action[19:23])
                result.actions.append(action)
                if keep_frames:
                    result.frames.append(frame)
            hand, wrist = limited_step(hand, wrist, hand_goal, wrist_goal)
            data.ctrl[:NUM_HAND_JOINTS] = hand
            data.ctrl[NUM_HAND_JOINTS:] = wrist
            mujoco.mj_step(model, data)
            held = held + 1 if task.success(model, data, instance) else 0
            if held * TIMESTEP >= SUCCESS_HOLD_S - 1e-9:
                result.success, result.seconds = True, float(data.time)
                break
    finally:
        renderer.close()
    return result


def limited_step(
    hand: np.ndarray, wrist: np.ndarray, hand_goal: np.ndarray, wrist_goal: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One physics step of the targets towards the goals, within the speed limits."""
    reach = MAX_WRIST_SPEED * TIMESTEP
    move = wrist_goal[:3] - wrist[:3]
    distance = float(np.linalg.norm(move))
    position = wrist[:3] + (move if distance <= reach else move * (reach / distance))
    turn = MAX_WRIST_TURN * TIMESTEP
    angles = wrist[3:] + np.clip(wrist_goal[3:] - wrist[3:], -turn, turn)
    fingers = MAX_FINGER_SPEED * TIMESTEP
    return hand + np.clip(hand_goal - hand, -fingers, fingers), np.concatenate([position, angles])


def resize_frame(frame: np.ndarray, size: int) -> np.ndarray:
    """Area-resize a frame to ``size`` x ``size``, as `tdex_data.camera_frames` does for the index."""
    return np.asarray(cv2.resize(frame, (size, size), interpolation=cv2.INTER_AREA))
