"""BYOL pre-training of encoders on LeRobot datasets (`tdex train --encoder=tactile|image`).

Tactile encoders read ``observation.tactile`` straight from the datasets' parquet files (no
video decoding); image encoders read one camera's frames, decoded once and area-resized to the
network input (`tdex_data.camera_frames`). Either may keep only the first ``minutes`` of
recorded time (the play-amount study). Training is `byol.Byol` with the paper's optimiser (Adam,
lr 1e-3, weight decay 1e-5) and augmentations (`augment`). The non-learned tactile features
``pca`` and ``sum`` are fitted instead, into the same checkpoint format (a PCA also writes
``<out>/explained_variance.png``).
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
from typing import Any, cast

import numpy as np
import torch
from tqdm import tqdm

from tdex_data.camera_frames import read_camera_frames
from tdex_data.contract import SOURCE_TIME, TACTILE, camera_key
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import ConfigError
from tdex_models import plots
from tdex_models.augment import ImageAugment, TactileAugment
from tdex_models.byol import Byol
from tdex_models.checkpoint import save_encoder
from tdex_models.config import FIXED_FEATURES, TrainConfig
from tdex_models.encoders import EncoderSpec, FeatureEncoder, TactileEncoder
from tdex_models.image_encoder import ImageEncoder, ImageEncoderSpec
from tdex_models.tactile_features import PcaFeatures, SumFeatures

STATE_FILE = "state.pt"  # <out>/last/: everything needed to resume
EXPLAINED_VARIANCE_PLOT = "explained_variance.png"  # <out>/ of a PCA fit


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


def _frame_mask(root: Path, minutes: float | None) -> np.ndarray | None:
    """Mask of the frames in the first ``minutes`` of a dataset (None: keep all, nothing read)."""
    if minutes is None:
        return None
    columns = read_columns(root, [SOURCE_TIME, "episode_index"])
    return _first_minutes(columns[SOURCE_TIME], columns["episode_index"], minutes)


def load_tactile(roots: list[Path], minutes: float | None = None) -> tuple[torch.Tensor, list[dict[str, Any]]]:
    """All (or the first ``minutes`` of) ``observation.tactile`` rows of the datasets, and their fingerprints."""
    parts, sources = [], []
    for root in roots:
        tactile = read_columns(root, [TACTILE])[TACTILE]
        digest = hashlib.sha256(np.ascontiguousarray(tactile).tobytes()).hexdigest()
        keep = _frame_mask(root, minutes)
        tactile = tactile if keep is None else tactile[keep]
        sources.append({"root": str(root.resolve()), "frames": len(tactile), "tactile_sha256": digest})
        parts.append(tactile)
    return torch.from_numpy(np.concatenate(parts)), sources


def load_frames(
    roots: list[Path], camera: int, size: int, minutes: float | None = None
) -> tuple[torch.Tensor, list[dict[str, Any]]]:
    """Every (or the first ``minutes`` of) frame of ``camera``, area-resized to size x size, uint8 (N, S, S, 3)."""
    parts, sources = [], []
    for root in roots:
        frames = read_camera_frames(root, camera, size=(size, size))
        keep = _frame_mask(root, minutes)
        frames = frames if keep is None else frames[keep]
        videos = sorted((root / "videos" / camera_key(camera)).rglob("*.mp4"))
        digest = hashlib.sha256(b"".join(hashlib.sha256(p.read_bytes()).digest() for p in videos)).hexdigest()
        sources.append({"root": str(root.resolve()), "frames": len(frames), "camera": camera, "videos_sha256": digest})
        parts.append(frames)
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
    loader_wait: float = 0.0  # share of the time spent gathering and augmenting batches


def byol_step(
    model: Byol,
    optimizer: torch.optim.Optimizer,
    raw: torch.Tensor,
    augment: TactileAugment | ImageAugment,
    generator: torch.Generator,
    decay: float,
) -> tuple[float, float]:
    """One BYOL update on a batch of raw inputs: (loss, seconds spent making the two views)."""
    started = time.perf_counter()
    images = model.encoder.images(raw)
    view_a, view_b = augment(images, generator), augment(images, generator)
    prepare_s = time.perf_counter() - started
    loss = model.loss(view_a, view_b)
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    optimizer.step()
    model.update_target(decay)
    return float(loss.detach()), prepare_s


def train(config: TrainConfig, progress: bool = True) -> TrainReport:
    """Pre-train an encoder with BYOL (or fit a fixed tactile feature); see the module docstring."""
    config.check()
    out = Path(config.out)
    if not config.resume and ((out / "best").exists() or (out / "last").exists()):
        raise ConfigError(f"{out}: holds checkpoints already; pass --resume to continue")
    if config.encoder == "tactile" and config.arch in FIXED_FEATURES:
        return _fit_features(config, out)
    encoder: FeatureEncoder
    augment: TactileAugment | ImageAugment
    if config.encoder == "image":
        data, sources = load_frames(config.roots(), config.camera, config.image_size, config.minutes)
        torch.manual_seed(config.seed)
        encoder = ImageEncoder(ImageEncoderSpec(config.arch, config.image_size, config.layer), weights=config.weights)
        augment = ImageAugment(per_sample=config.per_sample_augment)
    else:
        data, sources = load_tactile(config.roots(), config.minutes)
        torch.manual_seed(config.seed)
        encoder = TactileEncoder(EncoderSpec(config.arch, config.shuffle_seed, config.layer), weights=config.weights)
        augment = TactileAugment(per_sample=config.per_sample_augment)
    if len(data) < config.batch:
        raise ConfigError(f"the datasets hold {len(data)} frames, fewer than one batch of {config.batch}")
    return _byol(config, out, data, sources, encoder, augment, progress)


def _fit_features(config: TrainConfig, out: Path) -> TrainReport:
    tactile, sources = load_tactile(config.roots(), config.minutes)
    started = time.perf_counter()
    features = (
        PcaFeatures.fit(tactile.numpy(), components=min(config.pca_components, *tactile.shape))
        if config.arch == "pca"
        else SumFeatures.fit(tactile.numpy())
    )
    info: dict[str, Any] = {"training": {"datasets": sources, "options": _options(config)}, "seed": config.seed}
    if isinstance(features, PcaFeatures):
        info["explained_variance"] = features.explained()
    save_encoder(out / "best", features, info)
    if isinstance(features, PcaFeatures):
        plots.explained_variance(out / EXPLAINED_VARIANCE_PLOT, features.explained_variance_ratio, features.dim)
    elapsed = time.perf_counter() - started
    return TrainReport(out=out, losses=[], best_epoch=0, samples_per_s=len(tactile) / max(elapsed, 1e-9))


def _byol(
    config: TrainConfig,
    out: Path,
    data: torch.Tensor,
    sources: list[dict[str, Any]],
    encoder: FeatureEncoder,
    augment: TactileAugment | ImageAugment,
    progress: bool,
) -> TrainReport:
    model = Byol(encoder)
    optimizer = torch.optim.Adam(
        [p for p in model.parameters() if p.requires_grad], lr=config.lr, weight_decay=config.weight_decay
    )
    generator = torch.Generator().manual_seed(config.seed)
    losses: list[float] = []
    if config.resume:
        state = torch.load(out / "last" / STATE_FILE, weights_only=False)
        model.load_state_dict(state["model"])
        optimizer.load_state_dict(state["optimizer"])
        generator.set_state(state["generator"])
        losses = state["losses"]
    batches = len(data) // config.batch
    total_steps = config.epochs * batches
    info = {"training": {"datasets": sources, "options": _options(config)}, "seed": config.seed}
    if config.encoder == "image":
        info["camera"] = config.camera
    started, seen, waited = time.perf_counter(), 0, 0.0
    for epoch in range(len(losses), config.epochs):
        model.train()
        order = torch.randperm(len(data), generator=generator)
        total = 0.0
        bar = tqdm(range(batches), desc=f"epoch {epoch + 1}/{config.epochs}", disable=not progress, leave=False)
        for b in bar:
            gather_started = time.perf_counter()
            raw = data[order[b * config.batch : (b + 1) * config.batch]]
            gathered_s = time.perf_counter() - gather_started
            loss, prepare_s = byol_step(
                model, optimizer, raw, augment, generator, _decay(config, epoch * batches + b, total_steps)
            )
            waited += gathered_s + prepare_s
            total += loss
            seen += len(raw)
            bar.set_postfix(loss=f"{loss:.4f}", samples_s=f"{seen / (time.perf_counter() - started):.0f}")
        losses.append(total / batches)
        best = int(np.argmin(losses))
        weights = cast(
            TactileEncoder | ImageEncoder, model.target_encoder if config.save == "target" else model.encoder
        )
        epoch_info = {**info, "weights_of": config.save, "epoch": epoch + 1, "loss": losses[-1], "losses": losses}
        if best == epoch:
            save_encoder(out / "best", weights, epoch_info)
        save_encoder(out / "last", weights, epoch_info)
        torch.save(
            {
                "model": model.state_dict(),
                "optimizer": optimizer.state_dict(),
                "generator": generator.get_state(),
                "losses": losses,
            },
            out / "last" / STATE_FILE,
        )
    if config.epochs == 0:  # the no-pre-training baseline: the seeded initialisation as it is
        initial = cast(TactileEncoder | ImageEncoder, model.target_encoder)
        save_encoder(out / "best", initial, {**info, "weights_of": "initialisation", "epoch": 0})
    elapsed = time.perf_counter() - started
    return TrainReport(
        out=out,
        losses=losses,
        best_epoch=int(np.argmin(losses)) + 1 if losses else 0,
        samples_per_s=seen / max(elapsed, 1e-9),
        loader_wait=waited / max(elapsed, 1e-9),
    )


def _options(config: TrainConfig) -> dict[str, Any]:
    options = dataclasses.asdict(config)
    options["out"] = str(config.out)
    return options
