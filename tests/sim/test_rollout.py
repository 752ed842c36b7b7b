"""Closed-loop rollouts and the bench around them."""

from __future__ import annotations

import json
import subprocess
from dataclasses import asdict

import mujoco
import numpy as np
import pytest

from tdex_data.errors import ConfigError
from tdex_sim.bench import Cell, results_markdown, run_bench, wilson
from tdex_sim.config import SimBenchConfig
from tdex_sim.rollout import rollout
from tdex_sim.scene import build_model, wrist_targets
from tdex_sim.tasks import TASKS, start_configurations
from tdex_viz.viewer import rerun_binary
from tests.fixtures.rrd import rows_per_entity


def test_wrist_targets_invert_the_wrist_kinematics():
    model = build_model()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    palm = model.body("base_link").id
    for _ in range(20):
        q = np.concatenate([rng.uniform(-0.3, 0.3, 3), rng.uniform(-1.2, 1.2, 3)])
        data.qpos[:6] = q
        mujoco.mj_kinematics(model, data)
        w, x, y, z = data.xquat[palm]
        np.testing.assert_allclose(wrist_targets(data.xpos[palm], [x, y, z, w]), q, atol=1e-9)


def _expert_actor(task, instance):
    """An actor that replays the expert's targets as palm-pose actions: closed loop, no learning."""
    controller = task.expert(instance, np.random.default_rng(0))
    model = build_model(task.scene(instance))
    data = mujoco.MjData(model)
    clock = {"t": 0.0}

    def act(observation):
        hand, wrist = controller(clock["t"])
        data.qpos[:6] = wrist
        mujoco.mj_kinematics(model, data)
        w, x, y, z = data.xquat[model.body("base_link").id]
        clock["t"] += 0.1
        return np.concatenate([hand, data.xpos[model.body("base_link").id], [x, y, z, w]])

    return act


def test_rollouts_are_deterministic_and_succeed_with_good_actions():
    task = TASKS["joystick"]
    instance = start_configurations(task, 1, seed=9)[0]
    first = rollout(task, instance, _expert_actor(task, instance), seed=4, frame_size=(64, 96))
    again = rollout(task, instance, _expert_actor(task, instance), seed=4, frame_size=(64, 96))
    assert first.success and first.seconds < task.time_limit_s
    assert first.seconds == again.seconds
    np.testing.assert_array_equal(np.array(first.actions), np.array(again.actions))
    hold = rollout(task, instance, lambda obs: _home_action(), seed=4, frame_size=(64, 96))
    assert not hold.success and hold.seconds == task.time_limit_s


def _home_action():
    from tdex_sim.scene import MOUNT_POS, MOUNT_QUAT
    from tdex_sim.tasks.base import HOME_HAND

    w, x, y, z = MOUNT_QUAT
    return np.concatenate([HOME_HAND, MOUNT_POS, [x, y, z, w]])


def test_wilson_interval():
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == 1.0
    low, high = wilson(5, 10)
    assert low == pytest.approx(0.2366, abs=1e-4) and high == pytest.approx(0.7634, abs=1e-4)


@pytest.mark.slow
def test_quick_bench_runs_end_to_end(tmp_path):
    out = tmp_path / "bench"
    results = run_bench(SimBenchConfig(out=out, quick=True, workers=1), progress=False)
    cells = {(c["task"], c["policy"]): c for c in results["cells"]}
    policies = ("T-Dex", "NN-Image", "NN-Tactile", "NN-Task", "NN-Torque", "BC")
    tasks = results["config"]["tasks"].split(",")
    assert set(cells) == {(t, p) for t in tasks for p in policies}
    for cell in cells.values():
        assert 0 <= cell["successes"] <= cell["rollouts"] == 2
        assert cell["ci95"][0] <= cell["rate"] <= cell["ci95"][1]
    assert json.loads((out / "results.json").read_text())["cells"] == results["cells"]
    table = (out / "results.md").read_text()
    assert all(f"| {t} |" in table for t in tasks) and "Wilson" in table
    assert (out / "commands.sh").read_text().startswith("tdex sim play")
    assert list((out / "videos").glob(f"{tasks[0]}_*.mp4"))
    assert [c["policy"] for c in results["play_amounts"]] == ["T-Dex 0 min"] * len(
        tasks
    )  # play-amount study (untrained)
    assert [c["policy"] for c in results["unseen"]] == [f"{p} unseen" for p in policies] * len(tasks)
    assert [c["policy"] for c in results["representations"]] == ["T-Dex sum"] * len(tasks)  # a tactile ablation
    assert "Unseen objects" in table and "Tactile representation" in table
    assert (out / "play_amount.png").stat().st_size > 10_000 and "minutes of play" in table
    # the first T-Dex rollout of each task, with what the policy saw and retrieved at every decision
    rrd = out / "rollouts" / f"{tasks[0]}_T-Dex.rrd"
    verify = subprocess.run([rerun_binary(), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr
    rows = rows_per_entity(rrd)
    decisions = rows["/query/camera"]
    assert decisions >= 1 and rows["/query/tactile"] == decisions
    assert rows["/neighbours/T-Dex/rank_1/camera"] == rows["/neighbours/T-Dex/chosen/camera"] == decisions
    with pytest.raises(Exception, match="--overwrite"):
        run_bench(SimBenchConfig(out=out, quick=True), progress=False)


def test_quick_shrinks_the_options_it_was_not_given():
    from tdex_sim.config import DEFAULT_TASKS, QUICK_TASKS

    default = SimBenchConfig()
    assert default.tasks == DEFAULT_TASKS and set(DEFAULT_TASKS.split(",")) == set(TASKS)  # every task by default
    quick = SimBenchConfig(quick=True).resolved()
    assert quick.tasks == QUICK_TASKS and quick.representation_list() == ["sum"] and quick.amounts() == [0.0]
    assert all(quick.study_tasks(s) == quick.task_list() for s in ("unseen", "representation", "play_amount"))
    given = SimBenchConfig(quick=True, tasks="cup", representations="none", play_amounts="").resolved()
    assert given.tasks == "cup" and given.representation_list() == [] and given.amounts() == []
    assert given.rollouts == 2 and given.demos == 3  # the budgets not given shrink all the same
    assert SimBenchConfig(play_amounts="2.5,0,1,9").amounts() == [0.0, 1.0, 2.5]  # below the 5 min of play
    budgets = SimBenchConfig(quick=True, rollouts=5, tactile_epochs=7).resolved()
    assert (budgets.rollouts, budgets.tactile_epochs, budgets.image_epochs) == (5, 7, 2)  # given ones are kept
    # the studies run on the paper's tasks, those of --tasks among them, in the order of --tasks
    assert default.study_tasks("unseen") == ["cup", "bowl"] and default.study_tasks("play_amount") == ["cup", "book"]
    chosen = SimBenchConfig(tasks="book,joystick", representation_tasks="joystick,book", unseen_tasks="none")
    assert chosen.study_tasks("representation") == ["book", "joystick"] and chosen.study_tasks("unseen") == []
    assert chosen.study_tasks("play_amount") == ["book"]


def test_study_tables_list_only_the_tasks_they_ran_on():
    def rows(policy, tasks):
        return [Cell(t, policy, 3, 10, [1.0] * 10).row() for t in tasks]

    results = {
        "cells": rows("T-Dex", ["joystick", "cup", "bowl"]),
        "unseen": rows("T-Dex unseen", ["bowl"]),
        "representations": rows("T-Dex sum", ["cup", "bowl"]),
        "play_amounts": [],
        "config": asdict(SimBenchConfig(rollouts=10)),
        "seconds": {"rollouts": 1.0},
        "versions": {"tdex": "0"},
    }
    table = results_markdown(results, ["joystick", "cup", "bowl"], ["T-Dex"])
    main, unseen, representation = table.split("\n\n")[:5:2]
    assert [line.split(" |")[0] for line in main.splitlines()[2:]] == ["| joystick", "| cup", "| bowl"]
    assert [line.split(" |")[0] for line in unseen.splitlines()[2:]] == ["| bowl"]
    assert [line.split(" |")[0] for line in representation.splitlines()[2:]] == ["| cup", "| bowl"]
    assert "3/10 (11-60 %)" in representation.splitlines()[2]  # the cnn3 column: the main T-Dex cell


def test_bench_rejects_unknown_representations_and_tasks_before_any_work(tmp_path):
    out = tmp_path / "bench"
    for wrong in ("cnn3", "nope"):  # cnn3 is the main T-Dex encoder, not an ablation
        with pytest.raises(ConfigError, match="--representations"):
            run_bench(SimBenchConfig(out=out, representations=f"pca,{wrong}"), progress=False)
    with pytest.raises(ConfigError, match=r"unknown tasks.*'bowls'"):
        run_bench(SimBenchConfig(out=out, unseen_tasks="cup,bowls"), progress=False)
    assert not out.exists()


def test_targets_move_within_the_speed_limits_and_reach_the_goal():
    from tdex_sim.rollout import MAX_FINGER_SPEED, MAX_WRIST_SPEED, MAX_WRIST_TURN, limited_step
    from tdex_sim.scene import TIMESTEP

    hand, wrist = np.zeros(16), np.zeros(6)
    hand_goal, wrist_goal = np.full(16, 1.2), np.array([0.3, -0.2, 0.1, 1.0, -0.5, 0.2])
    steps = 0
    while not (np.allclose(hand, hand_goal) and np.allclose(wrist, wrist_goal)):
        new_hand, new_wrist = limited_step(hand, wrist, hand_goal, wrist_goal)
        assert np.linalg.norm(new_wrist[:3] - wrist[:3]) <= MAX_WRIST_SPEED * TIMESTEP + 1e-12
        assert np.abs(new_wrist[3:] - wrist[3:]).max() <= MAX_WRIST_TURN * TIMESTEP + 1e-12
        assert np.abs(new_hand - hand).max() <= MAX_FINGER_SPEED * TIMESTEP + 1e-12
        hand, wrist, steps = new_hand, new_wrist, steps + 1
        assert steps < 10_000
    # the slowest axis sets the time: 0.37 m at 0.4 m/s, 1 rad at 1.5 rad/s, 1.2 rad at 3 rad/s
    slowest = max(np.linalg.norm([0.3, -0.2, 0.1]) / MAX_WRIST_SPEED, 1.0 / MAX_WRIST_TURN, 1.2 / MAX_FINGER_SPEED)
    assert steps * TIMESTEP == pytest.approx(slowest, abs=0.01)
