"""Joystick pulling: hook the knob of a spring-loaded lever with the fingertips and pull it back.

The lever's spring stiffness is hidden (vision sees the same lever at any stiffness; the
fingertip pads feel it), and the knob is under the fingers when they hook it. Success: the
lever is pulled back past `SUCCESS_ANGLE` within the time limit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tdex_sim.play import KeyframeController
from tdex_sim.scene import MOUNT_POS, Scene
from tdex_sim.tasks.base import HOME_HAND, HOME_WRIST, Task, TaskInstance, joint_position

PIVOT_HEIGHT = 0.02  # m: the lever's hinge above the table
SUCCESS_ANGLE = -0.5  # rad: pulled back (towards the robot) at least this far
STRAIGHT = np.array([0.0] * 12 + [0.6, 0.2, 0.1, 0.1])  # fingers straight, thumb tucked
HOOK = np.array([0.0, 0.2, 0.9, 1.2] * 3 + [0.6, 0.2, 0.1, 0.1])  # distal joints curled: a hook
SIZES = {"seen": (0.075, 0.014), "unseen": (0.065, 0.018)}  # lever length, knob radius, m


class JoystickTask(Task):
    name = "joystick"
    description = "pull a spring-loaded joystick back"
    time_limit_s = 8.0

    def hidden(self, rng: np.random.Generator) -> dict[str, float]:
        return {"stiffness": float(rng.uniform(0.02, 0.12)), "damping": float(rng.uniform(0.005, 0.02))}

    def scene(self, instance: TaskInstance) -> Scene:
        x, y = instance.xy
        length, radius = SIZES[instance.variant]
        hidden = instance.hidden
        fixtures = f"""
<body name="joystick" pos="{x:.6f} {y:.6f} 0">
  <geom type="cylinder" size="0.03 0.01" pos="0 0 0.01" rgba="0.25 0.25 0.3 1" class="object"/>
  <body name="lever" pos="0 0 {PIVOT_HEIGHT}">
    <joint name="lever_hinge" type="hinge" axis="0 1 0" range="-0.9 0.3" stiffness="{hidden["stiffness"]:.6f}"
      damping="{hidden["damping"]:.6f}"/>
    <geom type="capsule" fromto="0 0 0 0 0 {length - 0.005:.4f}" size="0.006" rgba="0.8 0.8 0.8 1" density="500"
      class="object"/>
    <geom name="knob" type="sphere" pos="0 0 {length:.4f}" size="{radius:.4f}" rgba="0.9 0.2 0.2 1" density="500"
      class="object"/>
  </body>
</body>"""
        return Scene(fixtures=fixtures)

    def success(self, model: Any, data: Any, instance: TaskInstance) -> bool:
        return bool(joint_position(model, data, "lever_hinge") <= SUCCESS_ANGLE)

    def expert(self, instance: TaskInstance, rng: np.random.Generator) -> KeyframeController:
        """Fingers straight over the knob, lower, curl into a hook beyond it, pull back 7 cm."""
        x, y = instance.xy
        length, _ = SIZES[instance.variant]
        palm = np.array([x + length - 0.105, y, PIVOT_HEIGHT + length + 0.03]) + rng.normal(0, 0.002, 3)

        def wrist(position: np.ndarray) -> np.ndarray:
            return np.concatenate([position - np.array(MOUNT_POS), np.zeros(3)])

        above, pulled = palm + np.array([0, 0, 0.04]), palm + np.array([-0.07, 0, -0.01])
        return KeyframeController(
            [
                (0.0, HOME_HAND, HOME_WRIST),
                (1.2, STRAIGHT, wrist(above)),
                (2.0, STRAIGHT, wrist(palm)),
                (2.8, HOOK, wrist(palm)),
                (4.2, HOOK, wrist(pulled)),
                (self.time_limit_s, HOOK, wrist(pulled)),
            ]
        )
