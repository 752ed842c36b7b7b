import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tdex_data.subsample import spatial_keep


def _reference(tips, arm, threshold, rule):
    """The rule as written in the T-Dex preprocessing: a plain loop from the last kept sample."""
    kept = [0]
    for i in range(1, len(tips)):
        r = kept[-1]
        hand = np.linalg.norm(tips[i] - tips[r])
        moved = np.linalg.norm(arm[i] - arm[r])
        if (rule == "combined" and hand + moved > threshold) or (
            rule == "separate" and (hand > threshold or moved > 2 * threshold)
        ):
            kept.append(i)
    return kept


def test_combined_hand_computed():
    # fingertips move 4 mm per sample along x, the arm 3 mm along y: 7 mm per sample combined
    n = 6
    tips = np.zeros((n, 12))
    tips[:, 0] = 0.004 * np.arange(n)
    arm = np.zeros((n, 3))
    arm[:, 1] = 0.003 * np.arange(n)
    # from 0: sample 1 -> 7 mm, sample 2 -> 14 mm > 10 mm: keep 2; then 4 (14 mm from 2)
    np.testing.assert_array_equal(spatial_keep(tips, arm, 0.01, "combined"), [0, 2, 4])


def test_separate_uses_twice_the_threshold_for_the_arm():
    n = 8
    tips = np.zeros((n, 12))
    arm = np.zeros((n, 3))
    arm[:, 0] = 0.006 * np.arange(n)  # arm alone: 6 mm per sample
    # separate: the arm must move > 20 mm -> keep 4 (24 mm); combined keeps 2 (12 mm)
    np.testing.assert_array_equal(spatial_keep(tips, arm, 0.01, "separate"), [0, 4])
    np.testing.assert_array_equal(spatial_keep(tips, arm, 0.01, "combined"), [0, 2, 4, 6])


def test_a_pause_keeps_nothing():
    tips = np.zeros((500, 12))
    arm = np.zeros((500, 3))
    np.testing.assert_array_equal(spatial_keep(tips, arm, 0.01), [0])


def test_exactly_the_threshold_is_not_kept():
    tips = np.zeros((3, 12))
    arm = np.array([[0.0, 0, 0], [0.5, 0, 0], [1.0, 0, 0]])  # 0.5 m steps, exactly representable
    np.testing.assert_array_equal(spatial_keep(tips, arm, 0.5, "combined"), [0, 2])


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    n=st.integers(1, 700),
    rule=st.sampled_from(["combined", "separate"]),
    threshold=st.sampled_from([0.002, 0.01, 0.02]),
)
def test_matches_the_plain_loop_on_random_walks(seed, n, rule, threshold):
    rng = np.random.default_rng(seed)
    still = rng.random(n) < 0.5  # pauses in between moves
    tips = np.cumsum(rng.normal(0, 0.002, (n, 12)) * ~still[:, None], axis=0)
    arm = np.cumsum(rng.normal(0, 0.002, (n, 3)) * ~still[:, None], axis=0)
    assert spatial_keep(tips, arm, threshold, rule).tolist() == _reference(tips, arm, threshold, rule)


def test_rejects_mismatched_rows():
    with pytest.raises(ValueError):
        spatial_keep(np.zeros((3, 12)), np.zeros((2, 3)), 0.01)
