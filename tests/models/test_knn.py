"""Exact multi-modality kNN: equal to the literal float64 algorithm, scaling as specified."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tdex_models.knn import MultiModalSearch, brute_force_scores, scale


def _database(rng, n, dims=(("image", 32), ("tactile", 16), ("torque", 4)), offset=5.0):
    # a common offset makes |x|^2 large against the distances: the case float32 cancellation hurts
    return {m: (rng.normal(size=(n, d)) + offset).astype(np.float32) for m, d in dims}


def _assert_exact(search, database, queries, weights, scaling, k):
    found = search.search(queries, k)
    for q in range(len(found.rows)):
        query = {m: v[q] for m, v in queries.items()}
        if search.candidates is None:
            reference = brute_force_scores(database, query, weights, scaling)
        else:  # the database a search scales over is its candidate rows
            subset = {m: v[search.candidates] for m, v in database.items()}
            reference = np.full(len(search.candidates), np.inf)
            reference[search.candidates] = brute_force_scores(subset, query, weights, scaling)
        best = np.sort(reference)[:k]
        # the returned rows score (in float64) what the k best score, up to float32 resolution
        np.testing.assert_allclose(reference[found.rows[q]], best, rtol=0, atol=2e-5 * max(1.0, best[-1]))
        np.testing.assert_allclose(found.scores[q], reference[found.rows[q]], atol=2e-5 * max(1.0, best[-1]))
        assert len(set(found.rows[q].tolist())) == k
        assert np.all(np.diff(found.scores[q]) >= 0)


@pytest.mark.parametrize("scaling", ["minmax", "fixed"])
def test_search_equals_brute_force(scaling):
    rng = np.random.default_rng(0)
    database = _database(rng, 300)
    weights = {"tactile": 2.0, "image": 1.0}
    search = MultiModalSearch.build(database, weights, scaling)
    queries = {m: v[:7] + rng.normal(scale=0.3, size=v[:7].shape).astype(np.float32) for m, v in database.items()}
    _assert_exact(search, database, queries, weights, scaling, k=10)


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(2, 60),
    k=st.integers(1, 70),
    seed=st.integers(0, 10_000),
    weights=st.dictionaries(st.sampled_from(["image", "tactile", "torque"]), st.floats(0.1, 3.0), min_size=1),
)
def test_search_equals_brute_force_on_random_databases(n, k, seed, weights):
    rng = np.random.default_rng(seed)
    database = _database(rng, n)
    candidates = rng.random(n) < 0.8
    candidates[0] = True
    search = MultiModalSearch.build(database, weights, "minmax", candidates)
    queries = {m: rng.normal(size=(3, v.shape[1])).astype(np.float32) + 5.0 for m, v in database.items()}
    _assert_exact(search, database, queries, weights, "minmax", k=min(k, int(candidates.sum())))
    assert np.all(candidates[search.search(queries, k).rows])  # never a row outside the candidates


def test_minmax_maps_each_query_to_0_1_and_fixed_divides_by_the_largest_pairwise_distance():
    d = np.array([[2.0, 4.0, 3.0], [1.0, 1.0, 1.0]], dtype=np.float32)
    np.testing.assert_allclose(scale(d.copy(), "minmax"), [[0, 1, 0.5], [0, 0, 0]])
    np.testing.assert_allclose(scale(d.copy(), "fixed", max_distance=4.0), d / 4)
    points = {"tactile": np.array([[0.0, 0.0], [3.0, 4.0], [0.0, 1.0]], dtype=np.float32)}
    search = MultiModalSearch.build(points, {"tactile": 1.0}, "fixed")
    assert search.blocks["tactile"].max_distance == pytest.approx(5.0)


def test_a_query_equal_to_a_frame_finds_it_first_and_large_batches_match_single_queries():
    rng = np.random.default_rng(1)
    database = _database(rng, 2000, dims=(("image", 8),))
    search = MultiModalSearch.build(database, {"image": 1.0})
    batch = search.search({"image": database["image"][:600]}, 5)  # more than one query block
    assert np.array_equal(batch.rows[:, 0], np.arange(600))
    single = search.search({"image": database["image"][599:600]}, 5)
    assert np.array_equal(single.rows[0], batch.rows[599])


def test_bad_weights_are_refused():
    database = _database(np.random.default_rng(2), 10)
    with pytest.raises(ValueError, match="arm"):
        MultiModalSearch.build(database, {"arm": 1.0})
    with pytest.raises(ValueError, match="scaling"):
        MultiModalSearch.build(database, {"image": 1.0}, "softmax")
