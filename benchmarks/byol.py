"""BYOL training throughput of tdex's loop against a plain torch loop, same model and batch.

    .venv/bin/python benchmarks/byol.py                  # alexnet@224, resnet18@224 (batch 32), cnn3@16 (batch 1024)
    .venv/bin/python benchmarks/byol.py --steps=3 --encoders=cnn3

For each tactile encoder, the same `Byol` model (encoder, lightly heads, EMA target) is trained
for ``--steps`` updates (after one warm-up update) two ways, in the same process, alternating:

- **tdex**: `tdex_models.train.byol_step` fed from an in-memory (N, 720) tactile tensor by
  random batch gather, as `tdex train` does: raw -> tactile image -> two augmented views ->
  loss -> Adam -> EMA; the time spent gathering and augmenting is the "loader wait";
- **reference**: a loop written directly against torch: the two views are made once before
  timing, then online forward, target forward, the loss as an expression, backward, Adam step
  and an EMA written with ``torch._foreach_lerp_``; nothing else.

Reported: samples/s of both (median over steps), their ratio (target >= 0.95), and the loader
wait share. Results go to ``outputs/bench/byol/results.md`` and ``results.json``.
"""

from __future__ import annotations

import argparse
import copy
import json
import os
import platform
import statistics
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import torch

from tdex_models.augment import TactileAugment
from tdex_models.byol import Byol
from tdex_models.config import EMA_DECAY
from tdex_models.encoders import EncoderSpec, TactileEncoder
from tdex_models.train import byol_step

BATCH = {"alexnet": 32, "resnet18": 32, "cnn3": 1024}  # the paper's 1024 only fits CPU time for cnn3
POOL = 4096  # tactile rows in memory to draw batches from


def _reference_step(model: Byol, optimizer: torch.optim.Optimizer, view_a: torch.Tensor, view_b: torch.Tensor) -> None:
    online = lambda x: model.predictor(model.projector(model.encoder.encode_images(x)))  # noqa: E731
    p_a, p_b = online(view_a), online(view_b)
    with torch.no_grad():
        z_a = model.target_projector(model.target_encoder.encode_images(view_a))
        z_b = model.target_projector(model.target_encoder.encode_images(view_b))
    cos = torch.nn.functional.cosine_similarity
    loss = (2 - 2 * cos(p_a, z_b, dim=1).mean()) + (2 - 2 * cos(p_b, z_a, dim=1).mean())
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    optimizer.step()
    with torch.no_grad():
        for online_part, target_part in (
            (model.encoder, model.target_encoder),
            (model.projector, model.target_projector),
        ):
            torch._foreach_lerp_(list(target_part.parameters()), list(online_part.parameters()), 1 - EMA_DECAY)


def bench(name: str, steps: int, seed: int = 0) -> dict:
    torch.manual_seed(seed)
    batch = BATCH[name]
    pool = torch.from_numpy(np.random.default_rng(seed).normal(0, 300, size=(POOL, 720)).astype(np.float32))
    model = Byol(TactileEncoder(EncoderSpec(name)))
    reference = copy.deepcopy(model)
    opt = torch.optim.Adam([p for p in model.parameters() if p.requires_grad], lr=1e-3, weight_decay=1e-5)
    ref_opt = torch.optim.Adam([p for p in reference.parameters() if p.requires_grad], lr=1e-3, weight_decay=1e-5)
    generator = torch.Generator().manual_seed(seed)
    augment = TactileAugment()
    images = reference.encoder.images(pool[:batch])
    views = augment(images, generator), augment(images, generator)
    tdex_s, ref_s, waits = [], [], []
    for step in range(steps + 1):  # step 0 warms both up
        started = time.perf_counter()
        raw = pool[torch.randint(0, POOL, (batch,), generator=generator)]
        gathered = time.perf_counter() - started
        _, prepare = byol_step(model, opt, raw, augment, generator, EMA_DECAY)
        elapsed = time.perf_counter() - started
        started = time.perf_counter()
        _reference_step(reference, ref_opt, *views)
        ref_elapsed = time.perf_counter() - started
        if step:
            tdex_s.append(elapsed)
            ref_s.append(ref_elapsed)
            waits.append((gathered + prepare) / elapsed)
    tdex_rate, ref_rate = batch / statistics.median(tdex_s), batch / statistics.median(ref_s)
    return {
        "encoder": name,
        "input": "224x224" if name in ("alexnet", "resnet18") else "16x16",
        "batch": batch,
        "steps": steps,
        "tdex_samples_s": tdex_rate,
        "reference_samples_s": ref_rate,
        "ratio": tdex_rate / ref_rate,
        "loader_wait": statistics.median(waits),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--encoders", default="alexnet,resnet18,cnn3")
    parser.add_argument("--steps", type=int, default=4, help="timed updates per loop (after one warm-up)")
    parser.add_argument("--out", type=Path, default=Path("outputs/bench/byol"))
    args = parser.parse_args(argv)
    rows = []
    for name in args.encoders.split(","):
        print(f"== {name}", flush=True)
        rows.append(bench(name, args.steps))
        print(json.dumps(rows[-1]), flush=True)
    env = {
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": platform.processor() or platform.machine(),
        "cores": os.cpu_count(),
        "torch_threads": torch.get_num_threads(),
        "torch": torch.__version__,
        "device": "cpu",
    }
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps({"env": env, "rows": rows}, indent=2) + "\n")
    lines = [
        f"{env['date']} · {env['cores']} cores, {env['torch_threads']} torch threads · torch {env['torch']} · CPU",
        "",
        "| encoder | input | batch | tdex samples/s | reference samples/s | tdex / reference | loader wait |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['encoder']} | {r['input']} | {r['batch']} | {r['tdex_samples_s']:.1f} | "
            f"{r['reference_samples_s']:.1f} | {r['ratio']:.2f} | {100 * r['loader_wait']:.1f} % |"
        )
    (args.out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
