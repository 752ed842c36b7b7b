"""Simulated tasks: the scripted experts succeed; success is read from the simulator state."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from tdex_sim.scene import TIMESTEP, build_model
from tdex_sim.tasks import TASKS, start_configurations
from tdex_sim.tasks.base import BOX_X, BOX_Y


def _run_expert(task, instance, seed):
    model = build_model(task.scene(instance))
    data = mujoco.MjData(model)
    controller = task.expert(instance, np.random.default_rng(seed))
    assert not task.success(model, data, instance)  # nothing is done at the start
    for _ in range(round(task.time_limit_s / TIMESTEP)):
        hand, wrist = controller(data.time)
        data.ctrl[:16], data.ctrl[16:] = hand, wrist
        mujoco.mj_step(model, data)
    return task.success(model, data, instance)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(TASKS))
@pytest.mark.parametrize("variant", ["seen", "unseen"])
def test_experts_succeed_on_fixed_seeds(name, variant):
    task = TASKS[name]
    starts = start_configurations(task, 10, seed=123, variant=variant)
    successes = sum(_run_expert(task, instance, i) for i, instance in enumerate(starts))
    # demonstrations are of seen objects: their expert must reach 90 %; the unseen objects only serve
    # the generalisation rollouts, where the expert just has to still mostly work
    needed = 9 if variant == "seen" else 7
    assert successes >= needed, f"{name} ({variant}): expert succeeded {successes}/10"


def test_start_configurations_are_fixed_and_inside_the_box():
    for task in TASKS.values():
        a = start_configurations(task, 10, seed=5)
        assert a == start_configurations(task, 10, seed=5)  # the same starts for every policy
        xs, ys = np.array([i.xy for i in a]).T
        assert np.ptp(xs) <= BOX_X and np.ptp(ys) <= BOX_Y
        assert len({tuple(sorted(i.hidden.items())) for i in a}) == 10  # hidden parameters vary


@pytest.mark.parametrize("name", sorted(TASKS))
def test_a_task_left_alone_does_not_succeed(name):
    task = TASKS[name]
    instance = start_configurations(task, 1, seed=0)[0]
    model = build_model(task.scene(instance))
    data = mujoco.MjData(model)
    for _ in range(round(2.0 / TIMESTEP)):
        mujoco.mj_step(model, data)
    assert not task.success(model, data, instance)
