"""Offline evaluation (`tdex eval`): leave-one-demonstration-out action prediction.

No robot is reachable, so each policy is scored on the demonstrations themselves: for every
demonstration e, the policy may retrieve from (or BC trains on) all the other demonstrations,
and acts on e's frames in order from a fresh reject buffer. Its action for frame t is compared
with the action the demonstrator actually took next (frame t+1's ``action``):

- **hand** error: mean absolute error over the 16 commanded joints, degrees;
- **arm position** error: Euclidean distance of the end-effector targets, mm;
- **arm orientation** error: angle between the quaternions, degrees;
- **agreement** (retrieval policies): share of frames whose chosen neighbour sits at the same
  moment of its own demonstration, ``|progress(neighbour) - progress(query)| <= window`` with
  progress = frame / (length - 1).

Rows: the paper's policies (`policy.POLICIES`), BC, a *random neighbour* floor, and for each
tactile representation given, T-Dex and NN-Tactile with it. Differences from T-Dex come with a
95 % confidence interval from a bootstrap over whole held-out demonstrations (frames of one
demonstration are not independent); with few demonstrations the intervals are wide and the
summary says so rather than declaring a winner.
"""

from __future__ import annotations

import csv
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tdex_data.camera_frames import camera_frames_of_episodes
from tdex_data.contract import ARM_POSITION_DIM, NUM_HAND_JOINTS, TACTILE
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import ConfigError
from tdex_models import plots
from tdex_models.bc import BcConfig, predict, train_bc
from tdex_models.checkpoint import load_encoder
from tdex_models.config import EvalConfig
from tdex_models.encoders import TactileEncoder
from tdex_models.image_encoder import ImageEncoder
from tdex_models.index import FrameIndex, load_index, with_tactile
from tdex_models.policy import POLICIES, NearestNeighbourPolicy

METRICS = ("hand_deg", "arm_pos_mm", "arm_rot_deg")  # lower is better
METRIC_TITLES = {
    "hand_deg": "hand joints (deg)",
    "arm_pos_mm": "arm position (mm)",
    "arm_rot_deg": "arm rotation (deg)",
}
BOOTSTRAP = 2000  # resamples of the held-out demonstrations
FEW_DEMOS = 5  # below this many demonstrations the summary warns that its intervals are coarse
RESULTS = ("results.md", "results.csv", "results.png")


def action_errors(predicted: np.ndarray, truth: np.ndarray) -> dict[str, np.ndarray]:
    """Per-frame errors of (T, 23) predicted vs true actions; see the module docstring."""
    hand = np.degrees(np.abs(predicted[:, :NUM_HAND_JOINTS] - truth[:, :NUM_HAND_JOINTS]).mean(axis=1))
    arm = slice(NUM_HAND_JOINTS, NUM_HAND_JOINTS + ARM_POSITION_DIM)
    position = 1000.0 * np.linalg.norm(predicted[:, arm] - truth[:, arm], axis=1)
    q_pred = predicted[:, arm.stop :].astype(np.float64)
    q_true = truth[:, arm.stop :].astype(np.float64)
    dot = np.abs((q_pred * q_true).sum(axis=1)) / (np.linalg.norm(q_pred, axis=1) * np.linalg.norm(q_true, axis=1))
    rotation = np.degrees(2.0 * np.arccos(np.clip(dot, 0.0, 1.0)))
    return {"hand_deg": hand, "arm_pos_mm": position, "arm_rot_deg": rotation}


def _progress(index: FrameIndex) -> np.ndarray:
    keys = index.episode_keys()
    lengths = {k: int((keys == k).sum()) for k in np.unique(keys)}
    return np.array([f / max(1, lengths[k] - 1) for f, k in zip(index.frame, keys, strict=True)])


@dataclass
class RowResult:
    """One policy's per-frame errors over every held-out frame, and their demonstration."""

    name: str
    group: str  # "policy", "baseline" or "representation"
    errors: dict[str, np.ndarray]  # metric -> (F,)
    demo: np.ndarray  # (F,) episode key of each frame
    agreement: np.ndarray | None = None  # (F,) bool, retrieval policies only
    seconds: float = 0.0
    note: str = ""

    def mean(self, metric: str) -> float:
        return float(self.errors[metric].mean())


@dataclass
class EvalReport:
    rows: list[RowResult]
    demos: int
    frames: int
    out: Path
    summary: list[str] = field(default_factory=list)


class _Folds:
    """The held-out demonstrations of an index and their query frames."""

    def __init__(self, index: FrameIndex):
        self.index = index
        self.keys = index.episode_keys()
        self.demos = [int(k) for k in np.unique(self.keys)]
        if len(self.demos) < 2:
            raise ConfigError("leave-one-demonstration-out needs an index of at least 2 demonstrations")
        self.progress = _progress(index)

    def queries(self, demo: int) -> np.ndarray:
        return np.flatnonzero((self.keys == demo) & self.index.has_next)


def _neighbour_row(
    name: str,
    group: str,
    index: FrameIndex,
    folds: _Folds,
    config: EvalConfig,
    choose: Callable[[int, np.ndarray], np.ndarray],
    note: str,
) -> RowResult:
    """Score a retrieval rule: ``choose(demo, queries)`` gives the index row acted from for each query."""
    started = time.perf_counter()
    errors: dict[str, list[np.ndarray]] = {m: [] for m in METRICS}
    agreement, demos = [], []
    for demo in folds.demos:
        queries = folds.queries(demo)
        chosen = choose(demo, queries)
        for metric, values in action_errors(index.next_action[chosen], index.next_action[queries]).items():
            errors[metric].append(values)
        agreement.append(np.abs(folds.progress[chosen] - folds.progress[queries]) <= config.agreement_window)
        demos.append(np.full(len(queries), demo))
    return RowResult(
        name=name,
        group=group,
        errors={m: np.concatenate(v) for m, v in errors.items()},
        demo=np.concatenate(demos),
        agreement=np.concatenate(agreement),
        seconds=time.perf_counter() - started,
        note=note,
    )


def _retrieval_row(
    name: str, group: str, index: FrameIndex, weights: dict[str, float], folds: _Folds, config: EvalConfig
) -> RowResult:
    def choose(demo: int, queries: np.ndarray) -> np.ndarray:
        policy = NearestNeighbourPolicy(
            index, weights, k=config.k, reject=config.reject, scaling=config.scaling, exclude=folds.keys == demo
        )
        return policy.rollout({m: index.features[m][queries] for m in weights})

    note = "+".join(f"{m}×{w:g}" for m, w in weights.items())
    return _neighbour_row(name, group, index, folds, config, choose, note)


def _random_row(index: FrameIndex, folds: _Folds, config: EvalConfig) -> RowResult:
    rng = np.random.default_rng(config.seed)

    def choose(demo: int, queries: np.ndarray) -> np.ndarray:
        return rng.choice(np.flatnonzero(index.has_next & (folds.keys != demo)), size=len(queries))

    note = "uniform over the other demonstrations"
    return _neighbour_row("Random neighbour", "baseline", index, folds, config, choose, note)


def _bc_row(index: FrameIndex, folds: _Folds, config: EvalConfig, progress: bool) -> RowResult | None:
    tactile_info, image_info = index.info.get("tactile_encoder"), index.info.get("image_encoder")
    if not tactile_info or not image_info:
        return None
    tactile_encoder = load_encoder(tactile_info["path"])
    image_encoder = load_encoder(image_info["path"])
    if not isinstance(tactile_encoder, TactileEncoder) or not isinstance(image_encoder, ImageEncoder):
        return None  # BC needs two networks; fitted features (PCA, sums) have no gradient
    started = time.perf_counter()
    size = (image_encoder.spec.image_size,) * 2
    roots = [Path(d["root"]) for d in index.info["datasets"]]
    frames = np.concatenate([np.concatenate(camera_frames_of_episodes(r, index.info["camera"], size)) for r in roots])
    tactile = np.concatenate([read_columns(r, [TACTILE])[TACTILE] for r in roots])
    errors: dict[str, list[np.ndarray]] = {m: [] for m in METRICS}
    demos = []
    bc = BcConfig(epochs=config.bc_epochs, end_to_end=config.bc_end_to_end, seed=config.seed)
    for demo in folds.demos:
        train = np.flatnonzero(index.has_next & (folds.keys != demo))
        model = train_bc(frames[train], tactile[train], index.next_action[train], image_encoder, tactile_encoder, bc)
        queries = folds.queries(demo)
        predicted = predict(model, frames[queries], tactile[queries])
        for metric, values in action_errors(predicted, index.next_action[queries]).items():
            errors[metric].append(values)
        demos.append(np.full(len(queries), demo))
    mode = "end to end" if config.bc_end_to_end else "frozen encoders"
    return RowResult(
        name="BC",
        group="baseline",
        errors={m: np.concatenate(v) for m, v in errors.items()},
        demo=np.concatenate(demos),
        seconds=time.perf_counter() - started,
        note=f"MLP on image+tactile features, {mode}, {config.bc_epochs} epochs",
    )


def bootstrap_difference(a: RowResult, b: RowResult, metric: str, seed: int = 0) -> tuple[float, float, float]:
    """Mean of ``a - b`` per frame (same frames) and its 95 % interval, resampling whole demonstrations."""
    if not np.array_equal(a.demo, b.demo):
        raise ValueError(f"{a.name} and {b.name} were not scored on the same frames")
    diff = a.errors[metric] - b.errors[metric]
    demos = np.unique(a.demo)
    sums = np.array([diff[a.demo == d].sum() for d in demos])
    counts = np.array([(a.demo == d).sum() for d in demos])
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, len(demos), size=(BOOTSTRAP, len(demos)))
    means = sums[picks].sum(axis=1) / counts[picks].sum(axis=1)
    low, high = np.percentile(means, [2.5, 97.5])
    return float(diff.mean()), float(low), float(high)


def evaluate(config: EvalConfig, progress: bool = True) -> EvalReport:
    """Score every policy and representation; write results.md/.csv/.png into ``config.out``."""
    config.check()
    out = Path(config.out)
    existing = [name for name in RESULTS if (out / name).exists()]
    if existing and not config.overwrite:
        raise ConfigError(f"{out}: holds {', '.join(existing)} already; pass --overwrite to replace them")
    index = load_index(config.index)
    folds = _Folds(index)
    missing = [m for m in ("image", "tactile") if m not in index.features]
    if missing:
        raise ConfigError(
            f"{config.index}: the index has no {' or '.join(missing)} features; build it with both encoders"
        )
    tdex = {"tactile": config.tactile_weight, "image": config.image_weight}
    rows = [_retrieval_row("T-Dex", "policy", index, tdex, folds, config)]
    for name, weights in POLICIES.items():
        if name == "T-Dex":
            continue
        if name == "NN-Task":
            if config.task_tactile_encoder is None:
                continue
            task_index = with_tactile(index, config.task_tactile_encoder)
            rows.append(_retrieval_row(name, "policy", task_index, tdex, folds, config))
            continue
        rows.append(_retrieval_row(name, "policy", index, weights, folds, config))
    if config.bc_epochs > 0:
        bc = _bc_row(index, folds, config, progress)
        if bc is not None:
            rows.append(bc)
    rows.append(_random_row(index, folds, config))
    for name, checkpoint in config.representation_map().items():
        started = time.perf_counter()
        variant = with_tactile(index, checkpoint)
        embed_s = time.perf_counter() - started
        for policy, weights in (("T-Dex", tdex), ("NN-Tactile", {"tactile": 1.0})):
            row = _retrieval_row(f"{policy} [{name}]", "representation", variant, weights, folds, config)
            dim = variant.features["tactile"].shape[1]
            row.note += f"; D={dim}, load + embed {1e6 * embed_s / len(index):.0f} µs/frame"
            rows.append(row)
    report = EvalReport(rows=rows, demos=len(folds.demos), frames=len(rows[0].demo), out=out)
    report.summary = _summary(rows, config.seed)
    _write(report, config)
    return report


def _summary(rows: list[RowResult], seed: int) -> list[str]:
    by_name = {r.name: r for r in rows}
    tdex = by_name["T-Dex"]
    demos = len(np.unique(tdex.demo))
    lines = []
    if demos < FEW_DEMOS:
        lines.append(
            f"Only {demos} demonstrations: an interval from resampling so few is coarse; read the verdicts below "
            "as indications, not as established differences."
        )
    for other in rows:
        if other is tdex or other.group == "representation":
            continue
        mean, low, high = bootstrap_difference(other, tdex, "hand_deg", seed)
        verdict = (
            "T-Dex is better"
            if low > 0
            else f"{other.name} is better"
            if high < 0
            else "no clear difference (the interval contains 0)"
        )
        lines.append(f"{other.name} − T-Dex, hand error: {mean:+.2f}° [95 % CI {low:+.2f}, {high:+.2f}]: {verdict}")
    return lines


def _fmt(value: float | None, digits: int = 2) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def _write(report: EvalReport, config: EvalConfig) -> None:
    out = report.out
    out.mkdir(parents=True, exist_ok=True)
    header = ["policy", "group", *METRICS, "agreement", "seconds", "note"]
    table: list[list[Any]] = []
    for row in report.rows:
        agreement = None if row.agreement is None else float(row.agreement.mean())
        table.append([row.name, row.group, *(row.mean(m) for m in METRICS), agreement, row.seconds, row.note])
    tmp = out / "results.csv.tmp"
    with tmp.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for line in table:
            writer.writerow(["" if v is None else v for v in line])
    tmp.replace(out / "results.csv")
    md = [
        f"# Offline evaluation: leave one demonstration out ({report.demos} demonstrations, "
        f"{report.frames} held-out frames)",
        "",
        f"Index: `{config.index}`; k={config.k}, reject buffer {config.reject}, scaling {config.scaling}. "
        "Errors are means over every held-out frame of the action against the demonstrator's next action "
        "(lower is better); agreement is the share of frames whose neighbour is at the same phase of its "
        f"demonstration (±{config.agreement_window:g}).",
        "",
        "| policy | hand (deg) | arm position (mm) | arm rotation (deg) | agreement | note |",
        "|---|---|---|---|---|---|",
    ]
    for line in table:
        name, _, hand, pos, rot, agreement, _, note = line
        md.append(
            f"| {name} | {_fmt(hand)} | {_fmt(pos, 1)} | {_fmt(rot)} | "
            f"{_fmt(None if agreement is None else 100 * agreement, 0)}{'' if agreement is None else ' %'} | {note} |"
        )
    md += ["", "## Differences from T-Dex (bootstrap over demonstrations)", ""]
    md += [f"- {line}" for line in report.summary]
    (out / "results.md.tmp").write_text("\n".join(md) + "\n")
    (out / "results.md.tmp").replace(out / "results.md")
    names = [row.name for row in report.rows]
    columns = {METRIC_TITLES[m]: [row.mean(m) for row in report.rows] for m in METRICS}
    title = f"Leave-one-demonstration-out action error ({report.demos} demos, {report.frames} frames; lower is better)"
    groups = [row.group for row in report.rows]
    plots.grouped_bars(out / "results.png", title, names, columns, "mean error", groups)
