"""`tdex train`: BYOL pre-training of an encoder on LeRobot datasets."""

from __future__ import annotations

from tdex_models.config import TrainConfig


def run(config: TrainConfig) -> int:
    from tdex_models.train import train

    report = train(config)
    losses = ", ".join(f"{loss:.4f}" for loss in report.losses)
    print(f"trained {config.architecture} on {config.datasets}: loss per epoch {losses}")
    print(f"best epoch {report.best_epoch} -> {report.out / 'best'} ({report.samples_per_s:.0f} samples/s)")
    return 0
