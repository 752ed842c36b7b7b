"""Tactile representations at equal training budget: retrieval quality against training compute.

    .venv/bin/python benchmarks/representations.py                 # all representations, 3 epochs each
    .venv/bin/python benchmarks/representations.py --encoders=cnn3,alexnet --epochs=2

Answers the question of the model issue: does a native-resolution encoder (``cnn3``) retrieve as
well as the paper's AlexNet@224, and at what fraction of the compute? On the `make demo` sets
(synthesized and ingested here under ``outputs/bench/representations/``), every tactile
representation is trained with BYOL on the play set for the same number of epochs and batch
(or fitted, for ``pca`` and ``sum``), one ResNet-18 image encoder is trained on the demo frames,
and `tdex_models.evaluate` scores T-Dex and NN-Tactile with each representation, leaving one
demonstration out. Reported per representation: feature size, training seconds and samples/s,
and the hand-joint error and neighbour agreement of both policies.

Results: ``outputs/bench/representations/results.md`` (+ the evaluation's own table and plot).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import time
from datetime import UTC, datetime
from pathlib import Path

from pipelines.demo import DemoConfig
from pipelines.demo import run as run_demo
from tdex_models.config import EvalConfig, TrainConfig
from tdex_models.evaluate import evaluate
from tdex_models.index import build_index
from tdex_models.train import train

ALL = "cnn3,alexnet,resnet18,stacked,shared,raw,pca,sum"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--encoders", default=ALL)
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--batch-size", type=int, default=64)
    parser.add_argument("--out", type=Path, default=Path("outputs/bench/representations"))
    args = parser.parse_args(argv)
    out = args.out
    if not (out / "datasets" / "demo").is_dir():
        run_demo(DemoConfig(out=out, models=False))
    play, demo = out / "datasets" / "play", out / "datasets" / "demo"
    models = out / "models"
    trained: dict[str, dict] = {}
    image = models / "image_resnet18"
    if not (image / "best").is_dir():
        train(TrainConfig(datasets=str(demo), out=image, encoder="image", epochs=3, image_size=64, batch_size=64))
    for name in args.encoders.split(","):
        folder = models / f"tactile_{name}"
        if not (folder / "best").is_dir():
            options = TrainConfig(
                datasets=str(play), out=folder, architecture=name, epochs=args.epochs, batch_size=args.batch_size
            )
            started = time.perf_counter()
            report = train(options)
            seconds = time.perf_counter() - started
            (folder / "timing.json").write_text(
                json.dumps({"seconds": seconds, "samples_per_s": report.samples_per_s}) + "\n"
            )
        trained[name] = json.loads((folder / "timing.json").read_text())
        print(f"{name}: {trained[name]}", flush=True)
    first = args.encoders.split(",")[0]
    index = models / "index"
    build_index([demo], models / f"tactile_{first}" / "best", image / "best").save(index)
    report = evaluate(
        EvalConfig(
            index=index,
            out=out / "eval",
            representations=",".join(f"{n}={models / f'tactile_{n}' / 'best'}" for n in trained),
            bc_epochs=0,
            overwrite=True,
        )
    )
    rows = {r["policy"]: r for r in csv.DictReader((report.out / "results.csv").open())}
    lines = [
        f"{datetime.now(UTC):%Y-%m-%d %H:%M UTC} · {platform.machine()} · {os.cpu_count()} cores · "
        f"{args.epochs} epochs, batch {args.batch_size} on {report.frames} held-out frames of {report.demos} demos",
        "",
        "| tactile representation | D | training | samples/s | T-Dex hand (deg) | T-Dex agreement "
        "| NN-Tactile hand (deg) | NN-Tactile agreement |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, timing in trained.items():
        tdex, tactile = rows[f"T-Dex [{name}]"], rows[f"NN-Tactile [{name}]"]
        dim = tdex["note"].split("D=")[1].split(",")[0]
        lines.append(
            f"| {name} | {dim} | {timing['seconds']:.0f} s | {timing['samples_per_s']:.0f} | "
            f"{float(tdex['hand_deg']):.2f} | {100 * float(tdex['agreement']):.0f} % | "
            f"{float(tactile['hand_deg']):.2f} | {100 * float(tactile['agreement']):.0f} % |"
        )
    image_row = rows["NN-Image"]
    lines.append(
        f"\nNN-Image (no tactile): hand {float(image_row['hand_deg']):.2f} deg, agreement "
        f"{100 * float(image_row['agreement']):.0f} %; random neighbour: hand "
        f"{float(rows['Random neighbour']['hand_deg']):.2f} deg."
    )
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
