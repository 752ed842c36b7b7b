"""faiss's exact flat L2 index against tdex's `MultiModalSearch`, same data, one query, 2 threads.

faiss is not a tdex dependency; this script measured the choice. Run it where faiss-cpu is installed:

    python3 -m venv /tmp/faiss && /tmp/faiss/bin/pip install faiss-cpu numpy
    PYTHONPATH=. /tmp/faiss/bin/python benchmarks/knn_faiss.py

Columns: tdex's full exact search (every distance, per-query min-max, top 20); faiss
``IndexFlatL2.search`` per modality with k=20 (top-k only: it cannot give the farthest distance
the min-max scaling needs, so it is a lower bound of a faiss-based policy); and faiss with k=N
(every distance, what the scaling needs).
"""

from __future__ import annotations

import time

import faiss
import numpy as np

from tdex_models.knn import MultiModalSearch


def _ms(f, n: int = 100) -> float:
    for _ in range(5):
        f()
    started = time.perf_counter()
    for _ in range(n):
        f()
    return (time.perf_counter() - started) / n * 1e3


def _row(n: int, rng: np.random.Generator) -> str:
    db = {
        "image": np.abs(rng.standard_normal((n, 512), dtype=np.float32)),
        "tactile": np.abs(rng.standard_normal((n, 128), dtype=np.float32)),
    }
    query = {m: v[3:4] + 0.1 for m, v in db.items()}
    image, tactile = faiss.IndexFlatL2(512), faiss.IndexFlatL2(128)
    image.add(db["image"])
    tactile.add(db["tactile"])
    search = MultiModalSearch.build(db, {"image": 1.0, "tactile": 1.0})
    tdex = _ms(lambda: search.search(query, 20))
    top = _ms(lambda: (image.search(query["image"], 20), tactile.search(query["tactile"], 20)))
    every = _ms(lambda: (image.search(query["image"], n), tactile.search(query["tactile"], n)), 10)
    return f"| {n:,} | {tdex:.3f} ms | {top:.3f} ms | {every:.3f} ms |"


def main() -> None:
    faiss.omp_set_num_threads(2)
    rng = np.random.default_rng(0)
    print(f"faiss {faiss.__version__}, numpy {np.__version__}\n")
    print("| frames | tdex exact search | faiss top-20 per modality | faiss all distances (k=N) |")
    print("|---|---|---|---|")
    for n in (1000, 42000, 100000):
        print(_row(n, rng))


if __name__ == "__main__":
    main()
