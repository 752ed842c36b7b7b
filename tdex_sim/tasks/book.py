"""Book opening: slide the fingers under the overhanging cover and flip it open.

The cover's hinge friction (a detent) and its mass are hidden; the hand occludes the cover's
edge while it lifts. Success: the cover is turned past the vertical (`SUCCESS_ANGLE`) within the
time limit; the hinge's friction holds it wherever the hand leaves it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tdex_sim.play import KeyframeController
from tdex_sim.scene import MOUNT_POS, Scene
from tdex_sim.tasks.base import HOME_HAND, HOME_WRIST, Task, TaskInstance, joint_position

SUCCESS_ANGLE = 1.6  # rad: past the vertical (a frictional hinge stays where it is left)
COVER_THICKNESS = 0.006  # m
OVERHANG = 0.015  # m: the cover sticks out over the pages at the free edge
FLAT = np.array([0.0] * 12 + [0.263, 0.0, 0.0, 0.0])  # fingers straight, thumb at its lower rotation
TILT = 0.3  # rad: the fingers point down by this much when they slide under the cover
FINGER_LENGTH = 0.136  # m: palm to fingertip, straight
SIZES = {"seen": (0.06, 0.045, 0.042), "unseen": (0.066, 0.05, 0.046)}  # half length, half width, height (m)


class BookTask(Task):
    name = "book"
    description = "open a book lying on the table"
    time_limit_s = 10.0

    def hidden(self, rng: np.random.Generator) -> dict[str, float]:
        return {"friction": float(rng.uniform(0.005, 0.03)), "cover_mass": float(rng.uniform(0.03, 0.08))}

    def scene(self, instance: TaskInstance) -> Scene:
        x, y = instance.xy
        half_length, half_width, height = SIZES[instance.variant]
        hidden = instance.hidden
        cover = f"{half_length + OVERHANG / 2:.4f} {half_width:.4f} {COVER_THICKNESS / 2:.4f}"
        fixtures = f"""
<body name="book" pos="{x:.6f} {y:.6f} 0">
  <geom type="box" size="{half_length:.4f} {half_width:.4f} {height / 2:.4f}" pos="0 0 {height / 2:.4f}"
    rgba="0.2 0.3 0.6 1" class="object"/>
  <body name="cover" pos="{half_length:.4f} 0 {height + COVER_THICKNESS / 2:.4f}">
    <joint name="cover_hinge" type="hinge" axis="0 1 0" range="0 2.9" frictionloss="{hidden["friction"]:.6f}"
      damping="0.01"/>
    <geom type="box" size="{cover}" pos="{-(half_length + OVERHANG / 2):.4f} 0 0" rgba="0.8 0.3 0.2 1"
      mass="{hidden["cover_mass"]:.6f}" class="object"/>
  </body>
</body>"""
        return Scene(fixtures=fixtures)

    def success(self, model: Any, data: Any, instance: TaskInstance) -> bool:
        return bool(joint_position(model, data, "cover_hinge") >= SUCCESS_ANGLE)

    def expert(self, instance: TaskInstance, rng: np.random.Generator) -> KeyframeController:
        """Fingertips level with the gap under the cover's edge, slide in, then lift and sweep it over."""
        x, y = instance.xy
        half_length, _, height = SIZES[instance.variant]
        edge = x - half_length - OVERHANG
        tip_height = height - 0.02
        palm = np.array([edge + 0.02 - FINGER_LENGTH * np.cos(TILT), y, tip_height + FINGER_LENGTH * np.sin(TILT)])
        palm = palm + rng.normal(0, 0.002, 3)

        reach = 2 * (half_length - SIZES["seen"][0])  # a longer cover: sweep farther

        def wrist(offset: tuple[float, float, float], pitch: float = 0.0) -> np.ndarray:
            stretched = np.array(offset) * np.array([1.0 + reach / 0.1 if offset[0] > 0 else 1.0, 1.0, 1.0])
            return np.concatenate([palm + stretched - np.array(MOUNT_POS), [0.0, TILT + pitch, 0.0]])

        return KeyframeController(
            [
                (0.0, HOME_HAND, HOME_WRIST),
                (1.2, FLAT, wrist((-0.05, 0, 0.06))),
                (2.2, FLAT, wrist((-0.05, 0, 0))),
                (3.2, FLAT, wrist((0, 0, 0))),
                (4.2, FLAT, wrist((0.01, 0, 0.04), -0.2)),
                (5.7, FLAT, wrist((0.03, 0, 0.09), -0.6)),
                (7.2, FLAT, wrist((0.05, 0, 0.12), -0.9)),
                (8.7, FLAT, wrist((0.13, 0, 0.14), -1.1)),
                (self.time_limit_s, FLAT, wrist((0.0, 0, 0.15), -0.3)),
            ]
        )
