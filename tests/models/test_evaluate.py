"""Evaluation arithmetic: action errors per group, the demonstration bootstrap."""

from __future__ import annotations

import numpy as np
import pytest

from tdex_models.evaluate import RowResult, action_errors, bootstrap_difference


def _actions(hand=0.0, xyz=(0.0, 0.0, 0.0), quat=(0.0, 0.0, 0.0, 1.0)):
    return np.array([[hand] * 16 + list(xyz) + list(quat)], dtype=np.float32)


def test_action_errors_are_in_degrees_and_millimetres():
    angle = np.radians(30.0)
    turned = (0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2))
    errors = action_errors(_actions(np.radians(2.0), (0.003, 0.004, 0.0), turned), _actions())
    assert errors["hand_deg"][0] == pytest.approx(2.0, abs=1e-4)
    assert errors["arm_pos_mm"][0] == pytest.approx(5.0, abs=1e-3)
    assert errors["arm_rot_deg"][0] == pytest.approx(30.0, abs=1e-3)
    flipped = tuple(-v for v in turned)  # q and -q are the same rotation
    assert action_errors(_actions(quat=flipped), _actions(quat=turned))["arm_rot_deg"][0] == pytest.approx(0, abs=0.1)


def _row(name, values, demo):
    zeros = np.zeros_like(values)
    return RowResult(name, "policy", {"hand_deg": values, "arm_pos_mm": zeros, "arm_rot_deg": zeros}, demo)


def test_bootstrap_interval_excludes_zero_only_for_a_consistent_difference():
    demo = np.repeat(np.arange(6), 20)
    rng = np.random.default_rng(0)
    base = rng.uniform(1, 5, size=len(demo))
    better = _row("a", base, demo)
    worse = _row("b", base + 1.0 + rng.normal(0, 0.1, size=len(demo)), demo)
    mean, low, high = bootstrap_difference(worse, better, "hand_deg")
    assert mean == pytest.approx(1.0, abs=0.05) and 0 < low < mean < high
    # a difference that flips sign between demonstrations is not established
    mixed = _row("c", base + np.where(demo % 2 == 0, 1.0, -1.0), demo)
    _, low, high = bootstrap_difference(mixed, better, "hand_deg")
    assert low < 0 < high
    with pytest.raises(ValueError, match="same frames"):
        bootstrap_difference(_row("d", base[:-1], demo[:-1]), better, "hand_deg")
