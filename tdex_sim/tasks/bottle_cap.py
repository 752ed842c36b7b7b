"""Bottle cap opening: grasp the cap of a fixed bottle between thumb and fingers and twist it open.

The cap turns on a vertical hinge whose friction (the thread's tightness) is hidden: vision sees
the same cap at any friction, the pads feel the grip slipping or holding. The hand covers the cap
while it twists. Success: the cap is turned anticlockwise (seen from above, the opening
direction) past `SUCCESS_ANGLE` within the time limit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tdex_sim.play import KeyframeController
from tdex_sim.scene import Scene
from tdex_sim.tasks.base import HOME_HAND, HOME_WRIST, Task, TaskInstance, joint_position
from tdex_sim.tasks.grasp import GRASP, PREGRASP, grasp_wrist

SUCCESS_ANGLE = 0.8  # rad: turned at least this far in the opening direction
TWIST = 1.4  # rad: how far the expert turns its wrist
BOTTLE_HEIGHT = 0.05  # m: the bottle's shoulder (the cap sits on a neck above it)
NECK = (0.012, 0.006)  # m: radius, half height
CAP_HALF_HEIGHT = 0.011  # m
SIZES = {"seen": 0.018, "unseen": 0.022}  # cap radius, m


class BottleCapTask(Task):
    name = "bottle_cap"
    description = "twist the cap of a bottle open"
    time_limit_s = 9.0

    def hidden(self, rng: np.random.Generator) -> dict[str, float]:
        return {"friction": float(rng.uniform(0.01, 0.04)), "damping": float(rng.uniform(0.002, 0.01))}

    def cap_centre(self, instance: TaskInstance) -> np.ndarray:
        x, y = instance.xy
        return np.array([x, y, BOTTLE_HEIGHT + 2 * NECK[1] + CAP_HALF_HEIGHT])

    def scene(self, instance: TaskInstance) -> Scene:
        x, y = instance.xy
        radius = SIZES[instance.variant]
        hidden = instance.hidden
        fixtures = f"""
<body name="bottle" pos="{x:.6f} {y:.6f} 0">
  <geom type="cylinder" size="0.03 {BOTTLE_HEIGHT / 2:.4f}" pos="0 0 {BOTTLE_HEIGHT / 2:.4f}" rgba="0.3 0.6 0.4 1"
    class="object"/>
  <geom type="cylinder" size="{NECK[0]} {NECK[1]}" pos="0 0 {BOTTLE_HEIGHT + NECK[1]:.4f}" rgba="0.3 0.6 0.4 1"
    class="object"/>
  <body name="cap" pos="0 0 {BOTTLE_HEIGHT + 2 * NECK[1] + CAP_HALF_HEIGHT:.4f}">
    <joint name="cap_hinge" type="hinge" axis="0 0 1" frictionloss="{hidden["friction"]:.6f}"
      damping="{hidden["damping"]:.6f}"/>
    <geom type="cylinder" size="{radius:.4f} {CAP_HALF_HEIGHT}" rgba="0.9 0.85 0.2 1" mass="0.02"
      friction="1.2 0.01 0.001" class="object"/>
  </body>
</body>"""
        return Scene(fixtures=fixtures)

    def success(self, model: Any, data: Any, instance: TaskInstance) -> bool:
        return bool(joint_position(model, data, "cap_hinge") >= SUCCESS_ANGLE)

    def expert(self, instance: TaskInstance, rng: np.random.Generator) -> KeyframeController:
        """Half-curled fingers around the cap from above, close, twist the wrist about the cap's axis."""
        cap = self.cap_centre(instance) + rng.normal(0, 0.0015, 3) * np.array([1.0, 1.0, 0.5])
        return KeyframeController(
            [
                (0.0, HOME_HAND, HOME_WRIST),
                (1.2, PREGRASP, grasp_wrist(cap, 0.0, 0.05)),
                (2.2, PREGRASP, grasp_wrist(cap, 0.0)),
                (3.0, GRASP, grasp_wrist(cap, 0.0)),
                (5.5, GRASP, grasp_wrist(cap, TWIST)),
                (self.time_limit_s, GRASP, grasp_wrist(cap, TWIST)),
            ]
        )
