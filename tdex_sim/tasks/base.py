"""What every simulated task defines: its start configurations, scene, success test and expert.

A task instance is drawn from a seed: the object's position inside the task's 10 x 15 cm box
(as in the paper), and hidden physical parameters that vision cannot see (stiffness, friction,
mass). The ``unseen`` variant changes the object itself (size, mass, friction) for the
generalisation row of the bench. The expert is scripted from privileged state (the instance);
the policies only ever see the sensors.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tdex_sim.play import KeyframeController
from tdex_sim.scene import Scene

BOX_X = 0.10  # m: extent of the start-position box along x (towards the fingers)
BOX_Y = 0.15  # m: along y
VARIANTS = ("seen", "unseen")
HOME_HAND = np.array([0.0, 0.1, 0.1, 0.1] * 3 + [0.6, 0.2, 0.1, 0.1])  # every demo and rollout starts here
HOME_WRIST = np.zeros(6)  # the wrist at its mount pose


@dataclass(frozen=True)
class TaskInstance:
    """One start configuration of a task."""

    task: str
    xy: tuple[float, float]  # object position on the table, m
    hidden: dict[str, float] = field(default_factory=dict)  # physical parameters vision cannot see
    variant: str = "seen"

    def to_json(self) -> dict[str, Any]:
        return {"task": self.task, "xy": list(self.xy), "hidden": dict(self.hidden), "variant": self.variant}


class Task:
    """Base of the tasks: subclasses set the class attributes and implement the four methods."""

    name = ""
    description = ""
    time_limit_s = 10.0  # the paper's limits, scaled to the simulation
    box_centre = (0.06, 0.0)  # centre of the start-position box on the table, m

    def sample(self, rng: np.random.Generator, variant: str = "seen") -> TaskInstance:
        """A start configuration: position in the box, hidden parameters."""
        if variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}")
        x = self.box_centre[0] + rng.uniform(-BOX_X / 2, BOX_X / 2)
        y = self.box_centre[1] + rng.uniform(-BOX_Y / 2, BOX_Y / 2)
        return TaskInstance(self.name, (float(x), float(y)), self.hidden(rng), variant)

    def hidden(self, rng: np.random.Generator) -> dict[str, float]:
        raise NotImplementedError

    def scene(self, instance: TaskInstance) -> Scene:
        raise NotImplementedError

    def success(self, model: Any, data: Any, instance: TaskInstance) -> bool:
        raise NotImplementedError

    def expert(self, instance: TaskInstance, rng: np.random.Generator) -> KeyframeController:
        raise NotImplementedError


def joint_position(model: Any, data: Any, joint: str) -> float:
    """The position of a task object's joint (hinge angle, rad) in the simulator state."""
    return float(data.qpos[model.jnt_qposadr[model.joint(joint).id]])


def start_configurations(task: Task, count: int, seed: int, variant: str = "seen") -> list[TaskInstance]:
    """The fixed start configurations of a task (the bench's 10 per task): start ``i`` uses rng([seed, i])."""
    return [task.sample(np.random.default_rng([seed, i]), variant) for i in range(count)]
