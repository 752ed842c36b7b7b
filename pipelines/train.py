"""`tdex train`: BYOL pre-training of an encoder on LeRobot datasets."""

from __future__ import annotations

from tdex_models.config import TrainConfig


def run(config: TrainConfig) -> int:
    from tdex_models.train import train

    report = train(config)
    if not report.losses:
        print(f"fitted {config.arch} on {config.datasets} -> {report.out / 'best'}")
        return 0
    losses = ", ".join(f"{loss:.4f}" for loss in report.losses)
    print(f"trained {config.encoder} {config.arch} on {config.datasets}: loss per epoch {losses}")
    print(
        f"best epoch {report.best_epoch} -> {report.out / 'best'} ({report.samples_per_s:.0f} samples/s, "
        f"{100 * report.loader_wait:.1f} % of the time preparing batches)"
    )
    return 0
