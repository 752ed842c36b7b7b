"""Cup unstacking: lift the top cup out of the cup it is stacked in, leaving the bottom one down.

The two cups' mass and the friction of the fit between them are hidden: a tight fit drags the
bottom cup along unless the lift is slow and straight, and the hand hides the rim while it
grasps. Success: the top cup is clear of the bottom one's rim (`CLEARANCE`) while the bottom cup
still stands on the table, within the time limit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tdex_sim.play import KeyframeController
from tdex_sim.scene import Scene
from tdex_sim.tasks.base import HOME_HAND, HOME_WRIST, Task, TaskInstance
from tdex_sim.tasks.grasp import GRASP, PREGRASP, grasp_wrist

CLEARANCE = 0.01  # m: the top cup's bottom this far above the bottom cup's rim counts as unstacked
LIFT = 0.08  # m: how far the expert lifts
WALL = 0.003  # m: half thickness of the bottom cup's walls
# bottom cup (inner half width, height), top cup (radius, half height), m
SIZES = {"seen": ((0.025, 0.04), (0.021, 0.03)), "unseen": ((0.029, 0.04), (0.025, 0.03))}
SEAT = 0.02  # m: the top cup's bottom rests this high inside the bottom cup (on a ledge); its top is 8 cm up


class CupTask(Task):
    name = "cup"
    description = "take the top cup off a stack of two"
    time_limit_s = 8.0

    def hidden(self, rng: np.random.Generator) -> dict[str, float]:
        return {
            "fit_friction": float(rng.uniform(0.3, 1.0)),
            "top_mass": float(rng.uniform(0.05, 0.12)),
            "bottom_mass": float(rng.uniform(0.08, 0.2)),
        }

    def _sizes(self, instance: TaskInstance) -> tuple[tuple[float, float], tuple[float, float]]:
        return SIZES[instance.variant]

    def top_centre(self, instance: TaskInstance) -> np.ndarray:
        _, (_, half_height) = self._sizes(instance)
        return np.array([*instance.xy, SEAT + half_height])

    def scene(self, instance: TaskInstance) -> Scene:
        x, y = instance.xy
        (inner, height), (radius, half_height) = self._sizes(instance)
        hidden = instance.hidden
        wall_mass = hidden["bottom_mass"] / 5
        walls = "".join(
            f'<geom type="box" size="{sx:.4f} {sy:.4f} {height / 2:.4f}" pos="{px:.4f} {py:.4f} {height / 2:.4f}" '
            f'mass="{wall_mass:.5f}" rgba="0.2 0.5 0.8 1" friction="{hidden["fit_friction"]:.4f} 0.01 0.001" '
            'class="object"/>'
            for sx, sy, px, py in (
                (WALL, inner + 2 * WALL, inner + WALL, 0.0),
                (WALL, inner + 2 * WALL, -inner - WALL, 0.0),
                (inner, WALL, 0.0, inner + WALL),
                (inner, WALL, 0.0, -inner - WALL),
            )
        )
        top_z = SEAT + half_height + 0.0005
        fixtures = f"""
<body name="bottom_cup" pos="{x:.6f} {y:.6f} 0"><freejoint name="bottom_cup_free"/>
  <geom type="box" size="{inner:.4f} {inner:.4f} {SEAT / 2:.4f}" pos="0 0 {SEAT / 2:.4f}" mass="{wall_mass:.5f}"
    rgba="0.2 0.5 0.8 1" class="object"/>
  {walls}
</body>
<body name="top_cup" pos="{x:.6f} {y:.6f} {top_z:.5f}"><freejoint name="top_cup_free"/>
  <geom type="cylinder" size="{radius:.4f} {half_height:.4f}" mass="{hidden["top_mass"]:.5f}" rgba="0.95 0.5 0.2 1"
    friction="{hidden["fit_friction"]:.4f} 0.01 0.001" class="object"/>
</body>"""
        return Scene(fixtures=fixtures)

    def success(self, model: Any, data: Any, instance: TaskInstance) -> bool:
        (_, height), (_, half_height) = self._sizes(instance)
        top = data.body("top_cup").xpos
        bottom = data.body("bottom_cup").xpos
        return bool(top[2] - half_height >= bottom[2] + height + CLEARANCE and bottom[2] < 0.005)

    def expert(self, instance: TaskInstance, rng: np.random.Generator) -> KeyframeController:
        """Grasp the top cup from above by its upper half, close, lift straight up."""
        _, (_, half_height) = self._sizes(instance)
        grip = self.top_centre(instance) + np.array([0, 0, half_height * 0.9]) + rng.normal(0, 0.0015, 3)
        return KeyframeController(
            [
                (0.0, HOME_HAND, HOME_WRIST),
                (1.2, PREGRASP, grasp_wrist(grip, 0.0, 0.05)),
                (2.2, PREGRASP, grasp_wrist(grip)),
                (3.0, GRASP, grasp_wrist(grip)),
                (5.5, GRASP, grasp_wrist(grip, 0.0, LIFT)),
                (self.time_limit_s, GRASP, grasp_wrist(grip, 0.0, LIFT)),
            ]
        )
