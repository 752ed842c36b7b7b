"""BYOL pre-training of a tactile encoder on LeRobot datasets (`tdex train --encoder=tactile`).

Reads ``observation.tactile`` straight from the datasets' parquet files (no video decoding),
optionally keeps only the first ``minutes`` of recorded time (the play-amount study), and trains
`byol.Byol` with the paper's optimiser (Adam, lr 1e-3, weight decay 1e-5) and augmentations.
After every epoch the checkpoint with the lowest mean training loss so far is kept in
``<out>/best`` (as the original), and ``<out>/last`` holds what `resume` needs (weights,
optimiser, random state). The original deployed the EMA target's weights; ``save="target"`` is
the default for that reason, ``"online"`` saves the online encoder.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from tdex_data.contract import SOURCE_TIME, TACTILE
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import ConfigError
from tdex_models.augment import TactileAugment
from tdex_models.byol import Byol
from tdex_models.checkpoint import save_encoder
from tdex_models.config import TrainConfig
from tdex_models.encoders import EncoderSpec, TactileEncoder

STATE_FILE = "state.pt"  # <out>/last/: everything needed to resume


def _first_minutes(times: np.ndarray, episodes: np.ndarray, minutes: float) -> np.ndarray:
    """Mask of the frames inside the first ``minutes`` of recorded time, episodes in order."""
    keep = np.zeros(len(times), dtype=bool)
    budget = minutes * 60.0
    for episode in np.unique(episodes):
        rows = np.flatnonzero(episodes == episode)
        elapsed = times[rows] - times[rows[0]]
        keep[rows[elapsed < budget]] = True
        budget -= float(elapsed[-1]) if len(rows) else 0.0
        if budget <= 0:
            break
    return keep


def load_tactile(roots: list[Path], minutes: float | None = None) -> tuple[torch.Tensor, list[dict[str, Any]]]:
    """All (or the first ``minutes`` of) ``observation.tactile`` rows of the datasets, and their fingerprints."""
    parts, sources = [], []
    for root in roots:
        columns = read_columns(root, [TACTILE, SOURCE_TIME, "episode_index"])
        tactile = columns[TACTILE]
        if minutes is not None:
            tactile = tactile[_first_minutes(columns[SOURCE_TIME], columns["episode_index"], minutes)]
        digest = hashlib.sha256(np.ascontiguousarray(columns[TACTILE]).tobytes()).hexdigest()
        sources.append({"root": str(root), "frames": len(tactile), "tactile_sha256": digest})
        parts.append(tactile)
    return torch.from_numpy(np.concatenate(parts)), sources


def _decay(config: TrainConfig, step: int, total: int) -> float:
    if config.ema_schedule == "constant":
        return config.ema_decay
    return 1.0 - (1.0 - config.ema_decay) * (math.cos(math.pi * step / max(1, total)) + 1) / 2


@dataclass
class TrainReport:
    out: Path
    losses: list[float]  # mean training loss per epoch
    best_epoch: int
    samples_per_s: float


def train(config: TrainConfig, progress: bool = True) -> TrainReport:
    """Pre-train a tactile encoder with BYOL; see the module docstring."""
    config.check()
    tactile, sources = load_tactile(config.roots(), config.minutes)
    if len(tactile) < config.batch_size:
        raise ConfigError(f"the datasets hold {len(tactile)} frames, fewer than one batch of {config.batch_size}")
    torch.manual_seed(config.seed)
    encoder = TactileEncoder(EncoderSpec(config.architecture, config.shuffle_seed), weights=config.weights)
    model = Byol(encoder)
    optimizer = torch.optim.Adam(
        [p for p in model.parameters() if p.requires_grad], lr=config.lr, weight_decay=config.weight_decay
    )
    generator = torch.Generator().manual_seed(config.seed)
    augment = TactileAugment(per_sample=config.per_sample_augment)
    losses: list[float] = []
    out = Path(config.out)
    if config.resume:
        state = torch.load(out / "last" / STATE_FILE, weights_only=False)
        model.load_state_dict(state["model"])
        optimizer.load_state_dict(state["optimizer"])
        generator.set_state(state["generator"])
        losses = state["losses"]
    elif (out / "best").exists() or (out / "last").exists():
        raise ConfigError(f"{out}: holds checkpoints already; pass --resume to continue")
    batches = len(tactile) // config.batch_size
    total_steps = config.epochs * batches
    info = {"training": {"datasets": sources, "options": _options(config)}, "seed": config.seed}
    started, seen = time.perf_counter(), 0
    for epoch in range(len(losses), config.epochs):
        model.train()
        order = torch.randperm(len(tactile), generator=generator)
        total = 0.0
        bar = tqdm(range(batches), desc=f"epoch {epoch + 1}/{config.epochs}", disable=not progress, leave=False)
        for b in bar:
            rows = order[b * config.batch_size : (b + 1) * config.batch_size]
            images = model.encoder.images(tactile[rows])
            loss = model.loss(augment(images, generator), augment(images, generator))
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            model.update_target(_decay(config, epoch * batches + b, total_steps))
            total += float(loss.detach())
            seen += len(rows)
            bar.set_postfix(
                loss=f"{float(loss.detach()):.4f}", samples_s=f"{seen / (time.perf_counter() - started):.0f}"
            )
        losses.append(total / batches)
        best = int(np.argmin(losses))
        weights = model.target_encoder if config.save == "target" else model.encoder
        if best == epoch:
            save_encoder(
                out / "best", weights, {**info, "weights_of": config.save, "epoch": epoch + 1, "loss": losses[-1]}
            )
        save_encoder(out / "last", weights, {**info, "weights_of": config.save, "epoch": epoch + 1, "loss": losses[-1]})
        torch.save(
            {
                "model": model.state_dict(),
                "optimizer": optimizer.state_dict(),
                "generator": generator.get_state(),
                "losses": losses,
            },
            out / "last" / STATE_FILE,
        )
    elapsed = time.perf_counter() - started
    return TrainReport(
        out=out, losses=losses, best_epoch=int(np.argmin(losses)) + 1, samples_per_s=seen / max(elapsed, 1e-9)
    )


def _options(config: TrainConfig) -> dict[str, Any]:
    options = dataclasses.asdict(config)
    options["out"] = str(config.out)
    return options
