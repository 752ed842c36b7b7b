"""Exact nearest-neighbour search over several modalities, with T-Dex's per-query scaling.

For a query, every modality m gives the L2 distance d_m(i) to each database frame i; each is
scaled to [0, 1] and the weighted sum ``s(i) = sum_m w_m * scaled_m(i)`` ranks the frames:

The database is the frames a search may return (``candidates``; a policy leaves out frames
without a next step and, in evaluation, the held-out demonstration).

- ``scaling="minmax"`` (the original code, the default): per query, over the whole database,
  ``(d - min d) / (max d - min d)``; the nearest frame of each modality scores 0, the farthest 1.
- ``scaling="fixed"`` (the paper's wording, "the maximum distance in the dataset is 1"):
  ``d / D_m`` with ``D_m`` the largest distance between two database frames, computed exactly
  once when the search is built (``O(N^2 D)``; seconds for a paper-sized demo set).

Min-max scaling needs every distance of a query, so a search reads the whole database once per
query; the work is one matrix product per modality (``|x - q|^2 = |x|^2 - 2 x.q + |q|^2`` on
features centred on the database mean, which keeps the cancellation error of float32 far below
the gaps between neighbours) and a partial selection (``argpartition``) of the k best instead
of the original's full sort. Results equal a float64 brute-force reference up to ties within
float32 resolution (tests/models/test_knn.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tdex_models.config import SCALINGS

PAIRWISE_BLOCK = 4096  # rows per block of the exact max-pairwise-distance scan
BUILD_BLOCK = 1024  # rows centred and transposed at a time when a search is built
QUERY_BLOCK = 256  # most queries per block of a batch search
SCORE_BUDGET = 1 << 25  # most (query, row) distances held per modality at once (128 MiB of float32)


@dataclass
class ModalityBlock:
    """One modality of the database, prepared for search."""

    columns: np.ndarray  # (D, N) float32, features minus `mean`, feature-major (see `build`)
    mean: np.ndarray  # (D,) float32
    sq_norms: np.ndarray  # (N,) float32, |centred|^2
    max_distance: float = 0.0  # largest pairwise distance (fixed scaling only)

    @classmethod
    def build(cls, features: np.ndarray, fixed: bool) -> ModalityBlock:
        features = np.asarray(features, dtype=np.float32)
        mean = features.mean(axis=0, dtype=np.float64).astype(np.float32)
        # feature-major storage: OpenBLAS reads a (D, N) matrix ~15 % faster in q @ columns than
        # an (N, D) one in X @ q (27.8 vs 24 GB/s at 42k x 512). Centred and transposed a block of
        # rows at a time: cache-friendly, and no full-size temporary
        columns = np.empty((features.shape[1], len(features)), dtype=np.float32)
        sq_norms = np.empty(len(features), dtype=np.float32)
        for start in range(0, len(features), BUILD_BLOCK):
            centred = features[start : start + BUILD_BLOCK] - mean
            columns[:, start : start + BUILD_BLOCK] = centred.T
            sq_norms[start : start + BUILD_BLOCK] = np.einsum("nd,nd->n", centred, centred)
        block = cls(columns=columns, mean=mean, sq_norms=sq_norms)
        if fixed:
            block.max_distance = _max_pairwise_distance(columns, block.sq_norms)
        return block

    def distances(self, queries: np.ndarray) -> np.ndarray:
        """(Q, D) -> (Q, N) L2 distances, float32."""
        q = np.asarray(queries, dtype=np.float32) - self.mean
        sq = q @ self.columns
        sq *= np.float32(-2.0)
        sq += self.sq_norms[None, :]
        sq += np.einsum("qd,qd->q", q, q)[:, None]
        return np.sqrt(np.maximum(sq, 0.0, out=sq), out=sq)


def _max_pairwise_distance(columns: np.ndarray, sq_norms: np.ndarray) -> float:
    best = 0.0
    for start in range(0, columns.shape[1], PAIRWISE_BLOCK):
        rows = columns[:, start : start + PAIRWISE_BLOCK].T
        sq = sq_norms[start : start + PAIRWISE_BLOCK, None] - 2.0 * (rows @ columns) + sq_norms[None, :]
        best = max(best, float(np.sqrt(max(float(sq.max()), 0.0))))
    return best


def scaling_terms(distances: np.ndarray, scaling: str, max_distance: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Per query row of (Q, N) distances, ``(low, span)`` (each (Q, 1)) with scaled = (d - low) / span."""
    if scaling == "minmax":
        low = distances.min(axis=1, keepdims=True)
        span = distances.max(axis=1, keepdims=True) - low
        span[span <= 0] = 1.0  # every distance equal: all scale to 0
        return low, span
    zeros = np.zeros((len(distances), 1), dtype=np.float32)
    return zeros, np.full_like(zeros, max_distance if max_distance > 0 else 1.0)


def scale(distances: np.ndarray, scaling: str, max_distance: float = 0.0) -> np.ndarray:
    """Scaled copy of (Q, N) distances; see the module docstring."""
    low, span = scaling_terms(distances, scaling, max_distance)
    return (distances - low) / span


@dataclass
class Neighbours:
    """Top-k of a batch of queries: database rows and their scores, best first."""

    rows: np.ndarray  # (Q, k) int64
    scores: np.ndarray  # (Q, k) float32 combined scaled distance
    per_modality: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (Q, k) scaled distances


@dataclass
class MultiModalSearch:
    """Exact weighted multi-modality kNN over a fixed database; see the module docstring."""

    blocks: dict[str, ModalityBlock]
    weights: dict[str, float]
    scaling: str = "minmax"
    candidates: np.ndarray | None = None  # (N,) bool: rows that may be returned (None: all)

    @classmethod
    def build(
        cls,
        features: dict[str, np.ndarray],
        weights: dict[str, float],
        scaling: str = "minmax",
        candidates: np.ndarray | None = None,
    ) -> MultiModalSearch:
        if scaling not in SCALINGS:
            raise ValueError(f"scaling must be one of {', '.join(SCALINGS)}, got {scaling!r}")
        missing = [m for m in weights if m not in features]
        if missing or not weights:
            raise ValueError(f"weights name modalities {missing or '(none)'} the database does not hold")
        if candidates is not None:
            features = {m: f[candidates] for m, f in features.items()}
        blocks = {m: ModalityBlock.build(features[m], fixed=scaling == "fixed") for m in weights}
        return cls(blocks=blocks, weights=dict(weights), scaling=scaling, candidates=candidates)

    @property
    def size(self) -> int:
        return next(iter(self.blocks.values())).columns.shape[1]

    def _rows(self, local: np.ndarray) -> np.ndarray:
        if self.candidates is None:
            return local
        return np.flatnonzero(self.candidates)[local]

    def search(self, queries: dict[str, np.ndarray], k: int) -> Neighbours:
        """Top-``k`` database rows for each of Q queries (``{modality: (Q, D)}``), best first."""
        count = len(next(iter(queries[m] for m in self.weights)))
        k = min(k, self.size)
        rows = np.empty((count, k), dtype=np.int64)
        scores = np.empty((count, k), dtype=np.float32)
        per_modality = {m: np.empty((count, k), dtype=np.float32) for m in self.weights}
        step = max(1, min(QUERY_BLOCK, SCORE_BUDGET // self.size))
        for start in range(0, count, step):
            stop = min(count, start + step)
            distances = {m: b.distances(np.atleast_2d(queries[m])[start:stop]) for m, b in self.blocks.items()}
            # scaled_m = (d_m - low_m) / span_m; the sum is accumulated as sum(w_m / span_m * d_m) and the
            # constant sum(w_m / span_m * low_m) taken off the k results only: one pass per modality
            low, span = {}, {}
            total = None
            for m, d in distances.items():
                low[m], span[m] = scaling_terms(d, self.scaling, self.blocks[m].max_distance)
                weighted = d * (np.float32(self.weights[m]) / span[m])
                total = weighted if total is None else np.add(total, weighted, out=total)
            assert total is not None
            if k < self.size:
                top = np.argpartition(total, k - 1, axis=1)[:, :k]
            else:
                top = np.tile(np.arange(k), (len(total), 1))
            at = np.arange(len(top))[:, None]  # each query's row, for fancy indexing
            per_top = {m: (d[at, top] - low[m]) / span[m] for m, d in distances.items()}
            top_scores = sum(np.float32(self.weights[m]) * v for m, v in per_top.items())
            order = np.lexsort((top, top_scores), axis=1)  # by score, ties by row
            rows[start:stop] = self._rows(top[at, order])
            scores[start:stop] = top_scores[at, order]
            for m, values in per_top.items():
                per_modality[m][start:stop] = values[at, order]
        return Neighbours(rows=rows, scores=scores, per_modality=per_modality)


def brute_force_scores(
    database: dict[str, np.ndarray], query: dict[str, np.ndarray], weights: dict[str, float], scaling: str
) -> np.ndarray:
    """The literal float64 algorithm for one query: every distance, scaled, weighted, summed (N,).

    This is the reference `MultiModalSearch` is tested and benchmarked against; the original
    then sorted all N scores (``np.argsort``).
    """
    total = np.zeros(len(next(iter(database.values()))), dtype=np.float64)
    for m, weight in weights.items():
        x = np.asarray(database[m], dtype=np.float64)
        d = np.sqrt(((x - np.asarray(query[m], dtype=np.float64)) ** 2).sum(axis=1))
        if scaling == "minmax":
            span = d.max() - d.min()
            d = (d - d.min()) / (span if span > 0 else 1.0)
        else:
            pairwise = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(axis=2)).max()
            d = d / (pairwise if pairwise > 0 else 1.0)
        total += weight * d
    return total
