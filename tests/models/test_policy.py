"""The nearest-neighbour policy: next-step actions inside the episode, the reject buffer."""

from __future__ import annotations

import numpy as np
import pytest

from tdex_models.index import FrameIndex, _next_actions, load_index
from tdex_models.policy import NearestNeighbourPolicy


def _index(episodes=(5, 4), dim=3):
    """Frames on a line: frame i of the index has feature i, action i (so neighbours are predictable)."""
    episode = np.concatenate([np.full(n, e) for e, n in enumerate(episodes)]).astype(np.int64)
    frame = np.concatenate([np.arange(n) for n in episodes]).astype(np.int64)
    n = len(episode)
    actions = np.repeat(np.arange(n, dtype=np.float32)[:, None], 23, axis=1)
    features = {"tactile": np.repeat(np.arange(n, dtype=np.float32)[:, None], dim, axis=1)}
    return FrameIndex(
        features=features,
        dataset=np.zeros(n, dtype=np.int64),
        episode=episode,
        frame=frame,
        next_action=_next_actions(actions, episode),
    )


def test_next_action_never_crosses_into_the_next_episode():
    index = _index()
    assert np.isnan(index.next_action[4]).all() and np.isnan(index.next_action[8]).all()
    assert index.next_action[3][0] == 4 and index.next_action[5][0] == 6
    assert index.has_next.tolist() == [True] * 4 + [False] + [True] * 3 + [False]


def test_the_last_frame_of_an_episode_is_never_chosen():
    index = _index()
    policy = NearestNeighbourPolicy(index, {"tactile": 1.0}, k=1, reject=0)
    decision = policy.act({"tactile": np.full(3, 4.0, dtype=np.float32)})  # exactly frame 4, the last of episode 0
    assert decision.row in (3, 5) and not np.isnan(decision.action).any()
    assert decision.action[0] == index.next_action[decision.row][0]


def test_the_reject_buffer_moves_on_and_forgets_after_its_size():
    index = _index(episodes=(20,))
    policy = NearestNeighbourPolicy(index, {"tactile": 1.0}, k=5, reject=3)
    query = {"tactile": np.full(3, 10.0, dtype=np.float32)}
    rows = [policy.act(query).row for _ in range(5)]
    assert rows[:3] == [10, 9, 11] or rows[:3] == [10, 11, 9]  # nearest first, then the next nearest not used
    assert len(set(rows[:4])) == 4  # four distinct while the buffer holds three
    policy.reset()
    assert policy.act(query).row == 10
    without = NearestNeighbourPolicy(index, {"tactile": 1.0}, k=5, reject=0)
    assert [without.act(query).row for _ in range(3)] == [10, 10, 10]


def test_rollout_equals_a_sequence_of_act_calls_and_exclude_holds_out_a_demo():
    index = _index(episodes=(6, 6, 6))
    rng = np.random.default_rng(0)
    queries = {"tactile": rng.uniform(0, 17, size=(8, 3)).astype(np.float32)}
    held_out = index.episode == 1
    policy = NearestNeighbourPolicy(index, {"tactile": 1.0}, k=4, reject=2, exclude=held_out)
    batch = policy.rollout(queries)
    policy.reset()
    one_by_one = [policy.act({"tactile": q}).row for q in queries["tactile"]]
    assert batch.tolist() == one_by_one
    assert not held_out[batch].any()


def test_index_round_trips_through_its_folder(tmp_path):
    index = _index()
    index.info = {"datasets": [{"root": "x"}], "camera": 0}
    loaded = load_index(index.save(tmp_path / "idx"))
    assert np.array_equal(loaded.features["tactile"], index.features["tactile"])
    assert np.array_equal(loaded.next_action, index.next_action, equal_nan=True)
    assert loaded.info["camera"] == 0 and len(loaded) == len(index)


def test_bad_policy_options_are_refused():
    with pytest.raises(ValueError, match="k must be"):
        NearestNeighbourPolicy(_index(), {"tactile": 1.0}, k=0)
