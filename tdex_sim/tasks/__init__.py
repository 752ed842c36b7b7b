"""The simulated tasks, by name, in the paper's order: all five of its tasks.

Each is a `tdex_sim.tasks.base.Task`.
"""

from __future__ import annotations

from tdex_sim.tasks.base import Task, TaskInstance, start_configurations
from tdex_sim.tasks.book import BookTask
from tdex_sim.tasks.bottle_cap import BottleCapTask
from tdex_sim.tasks.bowl import BowlTask
from tdex_sim.tasks.cup import CupTask
from tdex_sim.tasks.joystick import JoystickTask

TASKS: dict[str, Task] = {
    task.name: task for task in (JoystickTask(), CupTask(), BowlTask(), BookTask(), BottleCapTask())
}

__all__ = ["TASKS", "Task", "TaskInstance", "start_configurations"]
