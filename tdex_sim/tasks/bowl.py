"""Bowl unstacking: lift the top bowl out of the bowl it is nested in, leaving the bottom one down.

The bowls are too wide for the hand to close around, so the expert pinches the top bowl's rim on
the near side: the middle finger inside the bowl pulls the wall against the thumb outside it,
above the bottom bowl's rim, while index and ring stay straight above the rim. The bowl comes up
hanging tilted from the pinch, its far side sliding up the bottom bowl's leaning wall. The fit's
friction and both masses are hidden: a tight fit drags the bottom bowl along or carries it off
the table, and the hand hides the rim it holds. Success: the lowest point of the top bowl is
clear of the bottom bowl's rim (`CLEARANCE`) while the bottom bowl still stands upright on the
table near where it was (`STAY`), within the time limit.

Each bowl is an octagonal tray, a floor and `SIDES` leaning wall boxes, so that contacts stay
box-box and cheap.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from tdex_sim.play import KeyframeController
from tdex_sim.scene import MOUNT_POS, Scene
from tdex_sim.tasks.base import HOME_HAND, HOME_WRIST, Task, TaskInstance

SIDES = 8  # walls per bowl
WALL = 0.003  # m: half thickness of the walls and floors
FLARE = 0.4  # rad: the walls lean outwards; below ~0.35 a tilted bowl jams in the bottom one and lifts it
GAP = 0.002  # m: between the nested walls, before the top bowl settles
REST = 0.012  # m: the top bowl's underside rests this high, its walls on the bottom bowl's
STAY = 0.06  # m: the bottom bowl must still stand within this of where it started
CLEARANCE = 0.01  # m: the top bowl's lowest point this far above the bottom bowl's rim counts as unstacked
LIFT = 0.15  # m: how far the expert lifts (the bowl hangs tilted from the pinch)
GRIP_DEPTH = 0.01  # m: the pinch holds the rim this far below its top edge
THUMB = [0.94, 1.1, 1.01, 1.08]  # thumb tucked under the palm: the stop outside the rim
STRAIGHT = [0.0, 0.1, 0.1, 0.1]  # index and ring stay out of the way, above the rim
RIM_OPEN = np.array([*STRAIGHT, 0.0, 0.2, 0.9, 0.9, *STRAIGHT, *THUMB])  # middle finger half open, inside the bowl
RIM_PINCH = np.array([*STRAIGHT, 0.0, 1.4, 1.0, 0.6, *STRAIGHT, *THUMB])  # it pulls the wall against the thumb
PINCH_OFFSET = np.array([-0.006, 0.0, -0.08])  # m: the middle of the pinched wall, from the palm
# the bottom bowl's floor apothem (its walls' inner faces at the floor, from the axis) and the two
# bowls' heights, m; the top bowl's rim stands above the bottom one's
SIZES = {"seen": (0.05, 0.04, 0.05), "unseen": (0.058, 0.04, 0.047)}


def _inner(floor: float, z: float) -> float:
    """The apothem of a bowl's inner wall faces at height ``z`` above its floor's underside."""
    return floor + z * np.tan(FLARE)


def _outer(floor: float, z: float) -> float:
    return _inner(floor, z) + 2 * WALL / np.cos(FLARE)


def _floors(variant: str) -> tuple[float, float]:
    """The floor apothems of the bottom and the top bowl: the top one's outer wall meets the bottom
    one's inner wall (less `GAP`) with its underside `REST` above the table."""
    bottom = SIZES[variant][0]
    return bottom, _inner(bottom, REST) - (_outer(0.0, 0.0) + GAP)


def _tray(name: str, floor: float, height: float, mass: float, friction: float, rgba: str) -> str:
    """The geoms of an octagonal bowl: a floor and `SIDES` leaning walls, ``height`` tall."""
    piece = mass / (SIDES + 2)
    common = f'mass="{piece:.5f}" rgba="{rgba}" friction="{friction:.4f} 0.01 0.001" class="object"'
    length = height / np.cos(FLARE)  # along the leaning wall
    # the side of the octagon at mid height: the corners gape a little above, overlap a little below
    half_chord = _outer(floor, height / 2) * np.tan(np.pi / SIDES)
    radius = (_inner(floor, height / 2) + _outer(floor, height / 2)) / 2
    geoms = [f'<geom type="cylinder" size="{floor / np.cos(np.pi / SIDES):.4f} {WALL}" pos="0 0 {WALL}" {common}/>']
    for k in range(SIDES):
        a = 2 * np.pi * k / SIDES
        # Rz(a) Ry(FLARE): the wall's thickness along the radius, its top leaning outwards
        quat = (
            np.cos(a / 2) * np.cos(FLARE / 2),
            -np.sin(a / 2) * np.sin(FLARE / 2),
            np.cos(a / 2) * np.sin(FLARE / 2),
            np.sin(a / 2) * np.cos(FLARE / 2),
        )
        geoms.append(
            f'<geom type="box" size="{WALL} {half_chord:.4f} {length / 2:.4f}" '
            f'pos="{radius * np.cos(a):.5f} {radius * np.sin(a):.5f} {height / 2:.4f}" '
            f'quat="{" ".join(f"{q:.6f}" for q in quat)}" {common}/>'
        )
    return "\n  ".join(geoms)


class BowlTask(Task):
    name = "bowl"
    description = "lift the top bowl off a stack of two"
    time_limit_s = 8.0
    box_centre = (0.1, 0.0)  # the near rim, where the hand pinches, is then where the other tasks' objects are

    def hidden(self, rng: np.random.Generator) -> dict[str, float]:
        return {
            "fit_friction": float(rng.uniform(0.3, 1.0)),
            "top_mass": float(rng.uniform(0.06, 0.15)),
            "bottom_mass": float(rng.uniform(0.1, 0.25)),
        }

    def grip(self, instance: TaskInstance) -> np.ndarray:
        """The middle of the top bowl's near wall (towards the robot), `GRIP_DEPTH` below its rim."""
        _, floor = _floors(instance.variant)
        x, y = instance.xy
        z = SIZES[instance.variant][2] - GRIP_DEPTH
        radius = (_inner(floor, z) + _outer(floor, z)) / 2
        return np.array([x - radius, y, REST + z])

    def scene(self, instance: TaskInstance) -> Scene:
        x, y = instance.xy
        _, low, high = SIZES[instance.variant]
        bottom_floor, top_floor = _floors(instance.variant)
        hidden = instance.hidden
        friction = hidden["fit_friction"]
        bottom = _tray("bottom_bowl", bottom_floor, low, hidden["bottom_mass"], friction, "0.3 0.55 0.85 1")
        top = _tray("top_bowl", top_floor, high, hidden["top_mass"], friction, "0.95 0.9 0.8 1")
        fixtures = f"""
<body name="bottom_bowl" pos="{x:.6f} {y:.6f} 0"><freejoint name="bottom_bowl_free"/>
  {bottom}
</body>
<body name="top_bowl" pos="{x:.6f} {y:.6f} {REST + GAP:.5f}"><freejoint name="top_bowl_free"/>
  {top}
</body>"""
        return Scene(fixtures=fixtures)

    def success(self, model: Any, data: Any, instance: TaskInstance) -> bool:
        low, floor = SIZES[instance.variant][1], _floors(instance.variant)[1]
        top, bottom = data.body("top_bowl"), data.body("bottom_bowl")
        tilt = np.sqrt(max(0.0, 1.0 - float(top.xmat[8]) ** 2))  # sin of the angle between its axis and z
        lowest = float(top.xpos[2]) - (_outer(floor, 0.0) / np.cos(np.pi / SIDES)) * tilt  # the floor's edge
        moved = float(np.hypot(*(bottom.xpos[:2] - np.asarray(instance.xy))))
        standing = float(bottom.xpos[2]) < 0.005 and float(bottom.xmat[8]) > np.cos(0.2) and moved < STAY
        return bool(lowest >= float(bottom.xpos[2]) + low + CLEARANCE and standing)

    def expert(self, instance: TaskInstance, rng: np.random.Generator) -> KeyframeController:
        """Pinch the near rim from above (fingers inside, thumb outside), close, lift straight up."""
        grip = self.grip(instance) + rng.normal(0, 0.0015, 3) * np.array([1.0, 1.0, 0.5])

        def wrist(lift: float) -> np.ndarray:
            palm = grip - PINCH_OFFSET + np.array([0.0, 0.0, lift])
            return np.concatenate([palm - np.array(MOUNT_POS), [0.0, 0.0, 0.0]])

        return KeyframeController(
            [
                (0.0, HOME_HAND, HOME_WRIST),
                (1.2, RIM_OPEN, wrist(0.05)),
                (2.2, RIM_OPEN, wrist(0.0)),
                (3.0, RIM_PINCH, wrist(0.0)),
                (5.5, RIM_PINCH, wrist(LIFT)),
                (self.time_limit_s, RIM_PINCH, wrist(LIFT)),
            ]
        )
