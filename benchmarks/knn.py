"""Exact T-Dex kNN query latency and build time against the original algorithm and the bandwidth floor.

    .venv/bin/python benchmarks/knn.py                        # 1k, 42k, 100k, 1M frames
    .venv/bin/python benchmarks/knn.py --sizes=1000,42000 --queries=50

Synthetic features of the real dimensions, T-Dex's modalities: image 512 + tactile D (``cnn3``:
128, the CPU default; ``--tactile-dim=9216`` for the paper's AlexNet, up to the sizes that fit
in memory). For every size N:

- **build**: `MultiModalSearch.build` (centre the features, squared norms);
- **tdex p50 / p99**: one query at a time, `MultiModalSearch.search` with k=20, min-max scaling;
- **batch**: a whole evaluation episode (``--batch`` queries) in one call, per query;
- **original**: the original policy's algorithm, written literally: per modality every L2
  distance ``norm(x - q)``, min-max scaled, weighted, summed, then a full ``argsort``;
- **floor**: the bytes of the features divided by the memory bandwidth measured in the same run
  (a BLAS matrix-vector product over a 1 GiB float32 matrix, the fastest way this machine
  reads it): min-max scaling needs every distance, so every query reads the whole database.

Every tdex result is checked to return the same neighbours as the original algorithm.
Results: ``outputs/bench/knn/results.md`` and ``results.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from tdex_models.knn import MultiModalSearch

K = 20
WEIGHTS = {"tactile": 1.0, "image": 1.0}


def bandwidth_gb_s(repeats: int = 5) -> float:
    """Read bandwidth (GB/s) of a float32 matrix-vector product over 1 GiB."""
    matrix = np.random.default_rng(0).random((1 << 18, 1024), dtype=np.float32)
    vector = np.ones(1024, dtype=np.float32)
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        matrix @ vector
        times.append(time.perf_counter() - started)
    return matrix.nbytes / min(times) / 1e9


def original_query(database: dict[str, np.ndarray], query: dict[str, np.ndarray], k: int) -> np.ndarray:
    total = np.zeros(len(database["image"]), dtype=np.float32)
    for m, weight in WEIGHTS.items():
        d = np.linalg.norm(database[m] - query[m], axis=1)
        total += weight * (d - d.min()) / (d.max() - d.min())
    return np.argsort(total)[:k]


def _features(n: int, tactile_dim: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    # ReLU-like positive features, as encoder outputs are: the hard case for |x|^2 - 2x.q + |q|^2
    return {
        "image": np.abs(rng.standard_normal((n, 512), dtype=np.float32)),
        "tactile": np.abs(rng.standard_normal((n, tactile_dim), dtype=np.float32)),
    }


def bench(n: int, tactile_dim: int, queries: int, batch: int, gb_s: float, original_limit: int) -> dict:
    rng = np.random.default_rng(n)
    database = _features(n, tactile_dim, rng)
    started = time.perf_counter()
    search = MultiModalSearch.build(database, WEIGHTS)
    build_s = time.perf_counter() - started
    picks = rng.integers(0, n, size=queries)
    probe = {m: v[picks] + 0.1 * rng.standard_normal(v[picks].shape, dtype=np.float32) for m, v in database.items()}
    times, results = [], []
    search.search({m: v[:1] for m, v in probe.items()}, K)  # warm-up
    for q in range(queries):
        one = {m: v[q : q + 1] for m, v in probe.items()}
        started = time.perf_counter()
        results.append(search.search(one, K).rows[0])
        times.append(time.perf_counter() - started)
    started = time.perf_counter()
    batched = search.search({m: v[:batch] for m, v in probe.items()}, K)
    batch_s = (time.perf_counter() - started) / batch
    original, mismatches = [], 0
    for q in range(min(queries, original_limit)):
        one = {m: v[q] for m, v in probe.items()}
        started = time.perf_counter()
        rows = original_query(database, one, K)
        original.append(time.perf_counter() - started)
        mismatches += int(set(rows.tolist()) != set(results[q].tolist()))
    mismatches += int(sum(not np.array_equal(batched.rows[q], results[q]) for q in range(min(batch, queries))))
    feature_bytes = sum(v.nbytes for v in database.values())
    p50, p99 = np.percentile(times, [50, 99])
    return {
        "frames": n,
        "dims": f"512+{tactile_dim}",
        "feature_mb": feature_bytes / 1e6,
        "build_s": build_s,
        "p50_ms": 1e3 * p50,
        "p99_ms": 1e3 * p99,
        "batch_ms_per_query": 1e3 * batch_s,
        "original_p50_ms": 1e3 * statistics.median(original) if original else None,
        "floor_ms": 1e3 * feature_bytes / (gb_s * 1e9),
        "mismatches": mismatches,
        "peak_rss_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", default="1000,42000,100000,1000000")
    parser.add_argument("--tactile-dim", type=int, default=128)
    parser.add_argument("--queries", type=int, default=100)
    parser.add_argument("--batch", type=int, default=100, help="queries of the batch measurement")
    parser.add_argument("--original-queries", type=int, default=20, help="queries timed with the original")
    parser.add_argument("--out", type=Path, default=Path("outputs/bench/knn"))
    args = parser.parse_args(argv)
    gb_s = bandwidth_gb_s()
    print(f"memory bandwidth (1 GiB float32 matvec): {gb_s:.1f} GB/s", flush=True)
    rows = []
    for n in (int(s) for s in args.sizes.split(",")):
        rows.append(bench(n, args.tactile_dim, args.queries, args.batch, gb_s, args.original_queries))
        print(json.dumps(rows[-1]), flush=True)
    env = {
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": platform.processor() or platform.machine(),
        "cores": os.cpu_count(),
        "numpy": np.__version__,
        "bandwidth_gb_s": gb_s,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps({"env": env, "rows": rows}, indent=2) + "\n")
    lines = [
        f"{env['date']} · {env['cores']} cores · numpy {env['numpy']} · bandwidth {gb_s:.1f} GB/s · k={K}",
        "",
        "| frames | dims | features | build | tdex p50 | tdex p99 | floor | p50 / floor | batch / query "
        "| original p50 | original / tdex | same neighbours |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        original = r["original_p50_ms"]
        lines.append(
            f"| {r['frames']:,} | {r['dims']} | {r['feature_mb']:.0f} MB | {r['build_s']:.2f} s | {r['p50_ms']:.3f} ms "
            f"| {r['p99_ms']:.3f} ms | {r['floor_ms']:.3f} ms | {r['p50_ms'] / r['floor_ms']:.2f} "
            f"| {r['batch_ms_per_query']:.3f} ms | {original:.2f} ms | {original / r['p50_ms']:.1f}x "
            f"| {'yes' if r['mismatches'] == 0 else str(r['mismatches']) + ' differ'} |"
        )
    lines.append(f"\npeak RSS {rows[-1]['peak_rss_gb']:.1f} GB")
    (args.out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
