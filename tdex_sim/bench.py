"""`tdex bench sim`: the whole T-Dex chain in the simulator, ending in closed-loop success rates.

Stages, each the library call behind a CLI stage (the equivalent commands are written to
``commands.sh``): simulated play and expert demonstrations (`tdex sim`), ingestion (1 cm play,
2 cm demos, `tdex ingest`), BYOL tactile on play and image on the demos plus a tactile encoder
on the demos only for NN-Task (`tdex train`), one index per task (`tdex index`), then rollouts:
every policy from the same fixed start configurations of every task, with a Wilson 95 %
interval per cell; every policy on the unseen objects, T-Dex with each tactile ablation
(``--representations``) and T-Dex with encoders trained on less play (``--play-amounts``), each
study on its own tasks (``--unseen-tasks`` etc.; by default the paper's). Writes
``results.md`` / ``results.json`` (tables, configuration, seeds, versions), one video of a
success and of a failure per cell under ``videos/``, and the first T-Dex rollout of each task
with its retrieved neighbours as a Rerun recording under ``rollouts/``.
"""

from __future__ import annotations

import json
import math
import shutil
import sys
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from tdex_data.errors import ConfigError
from tdex_models.config import ENCODERS, FIXED_FEATURES
from tdex_sim.config import SimBenchConfig, SimDemosConfig, SimPlayConfig
from tdex_sim.tasks import TASKS, start_configurations

START_SEED_OFFSET = 1000  # the rollouts' start configurations never coincide with a demonstration's
BENCH_POLICIES = ("T-Dex", "NN-Image", "NN-Tactile", "NN-Task", "NN-Torque", "BC")
RECORDED_POLICY = "T-Dex"  # whose first rollout per task is also written as a Rerun recording


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % by default)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass
class Cell:
    task: str
    policy: str
    successes: int
    rollouts: int
    seconds: list[float]

    def row(self) -> dict[str, Any]:
        low, high = wilson(self.successes, self.rollouts)
        return {**asdict(self), "rate": self.successes / max(self.rollouts, 1), "ci95": [low, high]}


def _actor(policy_name: str, index: Any, encoders: dict[str, Any], bc: Any, image_size: int) -> Any:
    """The observation -> action function of one policy."""
    import torch

    from tdex_models.bc import predict
    from tdex_models.index import embed_frames, embed_tactile
    from tdex_models.policy import POLICIES, NearestNeighbourPolicy
    from tdex_sim.rollout import resize_frame

    if policy_name == "BC":

        def act_bc(obs: dict[str, np.ndarray]) -> np.ndarray:
            frame = resize_frame(obs["frame"], image_size)[None]
            with torch.no_grad():
                return predict(bc, frame, obs["tactile"][None])[0]

        return act_bc
    policy = NearestNeighbourPolicy(index, POLICIES[policy_name])
    tactile_encoder = encoders["tactile_task" if policy_name == "NN-Task" else "tactile"]

    def act(obs: dict[str, np.ndarray]) -> np.ndarray:
        query: dict[str, np.ndarray] = {}
        with torch.no_grad():
            if "image" in policy.search.weights:
                query["image"] = embed_frames(encoders["image"], resize_frame(obs["frame"], image_size)[None])[0]
            if "tactile" in policy.search.weights:
                query["tactile"] = embed_tactile(tactile_encoder, obs["tactile"][None])[0]
        if "torque" in policy.search.weights:
            query["torque"] = obs["torque"]
        act.decision = policy.act(query)  # type: ignore[attr-defined]  # kept for the rollout recording
        return act.decision.action  # type: ignore[attr-defined]

    act.reset = policy.reset  # type: ignore[attr-defined]
    act.index = index  # type: ignore[attr-defined]
    return act


def _write_video(path: Path, frames: list[np.ndarray], fps: float) -> None:
    import av

    path.parent.mkdir(parents=True, exist_ok=True)
    with av.logging.Capture(), av.open(str(path), "w") as container:  # Capture: no encoder banner per video
        stream = container.add_stream("libx264", rate=round(fps))
        stream.height, stream.width = frames[0].shape[:2]
        stream.pix_fmt = "yuv420p"
        for frame in frames:
            for packet in stream.encode(av.VideoFrame.from_ndarray(frame, format="rgb24")):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)


def run_bench(config: SimBenchConfig, progress: bool = True) -> dict[str, Any]:
    """Run every stage under ``config.out``; returns what ``results.json`` holds."""
    from tdex_data.config import IngestConfig
    from tdex_data.ingest import ingest
    from tdex_data.ingest_meta import tool_versions
    from tdex_models.bc import BcConfig, train_bc
    from tdex_models.checkpoint import load_encoder
    from tdex_models.config import TrainConfig
    from tdex_models.index import build_index
    from tdex_models.train import train
    from tdex_sim.demos import simulate_demos
    from tdex_sim.play import simulate_play

    run = config.resolved()
    tasks = run.task_list()
    policies = [p.strip() for p in run.policies.split(",") if p.strip()]
    studies = ",".join((run.unseen_tasks, run.representation_tasks, run.play_amount_tasks)).split(",")
    study_tasks = [t.strip() for t in studies if t.strip() not in ("", "all", "none")]
    unknown = [t for t in tasks + study_tasks if t not in TASKS] + [p for p in policies if p not in BENCH_POLICIES]
    if unknown or not tasks or not policies:
        raise ConfigError(f"bench sim: unknown tasks or policies {unknown}; tasks: {list(TASKS)}, {BENCH_POLICIES}")
    wrong = [r for r in run.representation_list() if r not in ENCODERS + FIXED_FEATURES or r == "cnn3"]
    if wrong:
        choices = ", ".join(r for r in ENCODERS + FIXED_FEATURES if r != "cnn3")
        raise ConfigError(f"bench sim: unknown --representations {wrong}; choose from {choices} or none")
    out = Path(run.out)
    if out.exists() and any(out.iterdir()):
        if not run.overwrite:
            raise ConfigError(f"bench sim: {out} is not empty; pass --overwrite to replace it")
        shutil.rmtree(out)
    started = time.perf_counter()
    timings: dict[str, float] = {}

    def stage(name: str) -> None:
        timings[name] = round(time.perf_counter() - started - sum(timings.values()), 1)
        if progress:
            print(f"== {name} done ({timings[name]:.0f} s)", flush=True)

    size: dict[str, Any] = {"cameras": 1, "height": run.height, "width": run.width, "workers": run.workers}
    simulate_play(SimPlayConfig(out=out / "raw" / "play", minutes=run.play_minutes, seed=run.seed, **size), progress)
    for task in tasks:
        simulate_demos(SimDemosConfig(task=task, out=out / "raw" / task, n=run.demos, seed=run.seed, **size), progress)
    stage("simulate")
    quiet: dict[str, Any] = {"workers": 1, "overwrite": True}
    ingest(
        IngestConfig(
            raw_root=out / "raw" / "play",
            output_root=out / "datasets" / "play",
            repo_id="sim/play",
            kind="play",
            **quiet,
        ),
        progress=False,
    )
    for task in tasks:
        ingest(
            IngestConfig(
                raw_root=out / "raw" / task,
                output_root=out / "datasets" / task,
                repo_id=f"sim/{task}",
                kind="demo",
                **quiet,
            ),
            progress=False,
        )
    stage("ingest")
    models = out / "models"
    play_frames = _frames(out / "datasets" / "play")
    byol = TrainConfig(
        datasets=str(out / "datasets" / "play"),
        out=models / "tactile",
        epochs=run.tactile_epochs,
        batch_size=max(2, min(256, play_frames // 2)),
        seed=run.seed,
    )
    train(byol, progress=False)
    encoders: dict[str, dict[str, Any]] = {}
    for task in tasks:
        demo_root = str(out / "datasets" / task)
        batch = max(2, min(64, _frames(out / "datasets" / task) // 2))
        train(replace(byol, datasets=demo_root, out=models / f"{task}_tactile_task", batch_size=batch), progress=False)
        train(
            replace(
                byol,
                datasets=demo_root,
                out=models / f"{task}_image",
                encoder="image",
                epochs=run.image_epochs,
                batch_size=batch,
                image_size=run.image_size,
            ),
            progress=False,
        )
        encoders[task] = {
            "tactile": load_encoder(models / "tactile" / "best"),
            "tactile_task": load_encoder(models / f"{task}_tactile_task" / "best"),
            "image": load_encoder(models / f"{task}_image" / "best"),
        }
    stage("train")
    indices = {}
    for task in tasks:
        index = build_index(
            [out / "datasets" / task], models / "tactile" / "best", models / f"{task}_image" / "best", progress=False
        )
        index.save(out / "index" / task)
        task_index = build_index(
            [out / "datasets" / task],
            models / f"{task}_tactile_task" / "best",
            models / f"{task}_image" / "best",
            progress=False,
        )
        indices[task] = (index, task_index)
    stage("index")
    bc_models = {}
    if "BC" in policies:
        from tdex_data.camera_frames import camera_frames_of_episodes
        from tdex_data.dataset_columns import read_columns

        for task in tasks:
            index = indices[task][0]
            root = out / "datasets" / task
            frames = np.concatenate(camera_frames_of_episodes(root, 0, (run.image_size,) * 2))
            tactile = read_columns(root, ["observation.tactile"])["observation.tactile"]
            rows = np.flatnonzero(index.has_next)
            bc_models[task] = train_bc(
                frames[rows],
                tactile[rows],
                index.next_action[rows],
                encoders[task]["image"],
                encoders[task]["tactile"],
                BcConfig(epochs=run.bc_epochs, seed=run.seed),
            )
        stage("bc")

    def actor(name: str, task: str) -> Any:
        index = indices[task][1] if name == "NN-Task" else indices[task][0]
        return _actor(name, index, encoders[task], bc_models.get(task), run.image_size)

    cells: list[Cell] = []
    for task in tasks:
        starts = start_configurations(TASKS[task], run.rollouts, run.seed + START_SEED_OFFSET)
        for name in policies:
            rrd = out / "rollouts" / f"{task}_{name}.rrd" if name == RECORDED_POLICY else None
            cells.append(_run_cell(run, task, name, actor(name, task), starts, progress, out / "videos", rrd))
    stage("rollouts")
    unseen: list[Cell] = []
    for task in run.study_tasks("unseen"):
        starts = start_configurations(TASKS[task], run.rollouts, run.seed + START_SEED_OFFSET, "unseen")
        for name in policies:
            unseen.append(_run_cell(run, task, f"{name} unseen", actor(name, task), starts, progress))
    if unseen:
        stage("unseen objects")
    ablations = _representation_study(run, run.study_tasks("representation"), encoders, models, byol, progress)
    if ablations:
        stage("representations")
    play_study = _play_amount_study(run, run.study_tasks("play_amount"), encoders, models, byol, cells, progress)
    if play_study:
        stage("play amounts")
    results = {
        "command": " ".join(["tdex", "bench", "sim", *sys.argv[3:]]) if sys.argv[1:3] == ["bench", "sim"] else "",
        "config": {k: str(v) if isinstance(v, Path) else v for k, v in asdict(run).items()},
        "versions": tool_versions(),
        "seconds": timings,
        "cells": [c.row() for c in cells],
        "unseen": [c.row() for c in unseen],
        "representations": [c.row() for c in ablations],
        "play_amounts": [c.row() for c in play_study],
    }
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    (out / "results.md").write_text(results_markdown(results, tasks, policies))
    (out / "commands.sh").write_text(_commands(run, tasks))
    return results


def _tdex_with_tactile(
    run: SimBenchConfig,
    tasks: list[str],
    encoders: dict[str, dict[str, Any]],
    models: Path,
    tactile: Any,
    label: str,
    progress: bool,
) -> list[Cell]:
    """Train the tactile encoder ``tactile`` (a TrainConfig), index each task with it, roll T-Dex out."""
    from tdex_models.checkpoint import load_encoder
    from tdex_models.index import build_index
    from tdex_models.train import train

    if not tasks:  # a study with no task of this run: no encoder to train
        return []
    train(tactile, progress=False)
    checkpoint = Path(tactile.out) / "best"
    encoder = load_encoder(checkpoint)  # once: every task's T-Dex shares it
    cells = []
    for task in tasks:
        index = build_index(
            [run.out / "datasets" / task], checkpoint, models / f"{task}_image" / "best", progress=False
        )
        task_encoders = {**encoders[task], "tactile": encoder}
        act = _actor("T-Dex", index, task_encoders, None, run.image_size)
        starts = start_configurations(TASKS[task], run.rollouts, run.seed + START_SEED_OFFSET)
        cells.append(_run_cell(run, task, label, act, starts, progress))
    return cells


def _representation_study(
    run: SimBenchConfig,
    tasks: list[str],
    encoders: dict[str, dict[str, Any]],
    models: Path,
    byol: Any,
    progress: bool,
) -> list[Cell]:
    """T-Dex with each tactile ablation of the model issue in place of the BYOL encoder (same play data)."""
    study: list[Cell] = []
    for representation in run.representation_list():
        tactile = replace(byol, out=models / f"tactile_{representation}", architecture=representation)
        study += _tdex_with_tactile(run, tasks, encoders, models, tactile, f"T-Dex {representation}", progress)
    return study


def _play_amount_study(
    run: SimBenchConfig,
    tasks: list[str],
    encoders: dict[str, dict[str, Any]],
    models: Path,
    byol: Any,
    cells: list[Cell],
    progress: bool,
) -> list[Cell]:
    """T-Dex with tactile encoders trained on the first M minutes of play (0: untrained); writes play_amount.png."""
    from tdex_models.plots import success_vs_play

    study: list[Cell] = []
    for minutes in run.amounts():
        # 0 minutes: no play at all, the encoder as initialised from the same seed
        epochs = byol.epochs if minutes else 0
        tactile = replace(byol, out=models / f"tactile_{minutes:g}min", minutes=minutes or None, epochs=epochs)
        study += _tdex_with_tactile(run, tasks, encoders, models, tactile, f"T-Dex {minutes:g} min", progress)
    if study:
        curves: dict[str, list[tuple[float, float, float, float]]] = {}
        for cell in [*study, *(c for c in cells if c.policy == "T-Dex" and c.task in tasks)]:
            minutes = run.play_minutes if cell.policy == "T-Dex" else float(cell.policy.split()[1])
            row = cell.row()
            curves.setdefault(cell.task, []).append((minutes, row["rate"], *row["ci95"]))
        success_vs_play(run.out / "play_amount.png", curves)
    return study


def _run_cell(
    run: SimBenchConfig,
    task: str,
    policy: str,
    act: Any,
    starts: list[Any],
    progress: bool,
    videos: Path | None = None,
    rrd: Path | None = None,
) -> Cell:
    """Roll ``act`` out from every start; with ``videos``, keep one success and one failure as mp4;
    with ``rrd``, write the first rollout with its retrieved neighbours as a Rerun recording."""
    from tdex_sim.rollout import POLICY_HZ, rollout

    cell = Cell(task, policy, 0, len(starts), [])
    kept: dict[bool, list[np.ndarray]] = {}
    for i, instance in enumerate(starts):
        if hasattr(act, "reset"):
            act.reset()
        recorder = _DecisionRecorder(act) if rrd is not None and i == 0 else None
        keep = recorder is not None or (videos is not None and len(kept) < 2)  # frames only while needed
        result = rollout(
            TASKS[task],
            instance,
            recorder or act,
            seed=run.seed + i,
            frame_size=(run.height, run.width),
            keep_frames=keep,
        )
        cell.successes += result.success
        cell.seconds.append(result.seconds)
        if recorder is not None and rrd is not None:
            outcome = "success" if result.success else "failure"
            recorder.save(rrd, f"{task} {policy} rollout 0 ({outcome})", policy, result)
        if videos is not None and result.frames and result.success not in kept:
            kept[result.success] = result.frames
    for success, frames in kept.items():
        assert videos is not None
        _write_video(videos / f"{task}_{policy}_{'success' if success else 'failure'}.mp4", frames, POLICY_HZ)
    if progress:
        print(f"   {task:<10} {policy:<11} {cell.successes}/{cell.rollouts}", flush=True)
    return cell


class _DecisionRecorder:
    """Wraps a nearest-neighbour actor: keeps every observed tactile reading and decision."""

    def __init__(self, act: Any):
        self.act = act
        self.tactile: list[np.ndarray] = []
        self.decisions: list[Any] = []  # tdex_models.policy.Decision, one per step

    def __call__(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        action = self.act(observation)
        self.tactile.append(observation["tactile"])
        self.decisions.append(self.act.decision)
        return np.asarray(action)

    def save(self, path: Path, name: str, policy: str, result: Any) -> None:
        """Write the rollout (``result`` holds its frames) to ``path`` as a Rerun recording."""
        from functools import partial

        from tdex_sim.rollout import POLICY_HZ
        from tdex_viz.rollout import log_rollout, save_rollout

        log = partial(
            log_rollout,
            index=self.act.index,
            policy=policy,
            frames=result.frames,
            tactile=self.tactile,
            decisions=self.decisions,
            hz=POLICY_HZ,
        )
        save_rollout(path, name, policy, self.decisions[0].neighbours.rows.shape[1], log)


def _frames(root: Path) -> int:
    return int(json.loads((root / "meta" / "info.json").read_text())["total_frames"])


def _share(cell: dict[str, Any]) -> str:
    """``successes/rollouts (low-high %)`` of a cell row."""
    low, high = cell["ci95"]
    return f"{cell['successes']}/{cell['rollouts']} ({100 * low:.0f}-{100 * high:.0f} %)"


def _table(cells: list[dict[str, Any]], tasks: list[str], columns: list[str], suffix: str = "") -> list[str]:
    """A tasks x columns markdown table of the cells whose policy is ``column + suffix``."""
    by = {(c["task"], c["policy"]): c for c in cells}
    lines = ["| task | " + " | ".join(columns) + " |", "|---|" + "---|" * len(columns)]
    for task in tasks:
        row = [_share(by[(task, column + suffix)]) if (task, column + suffix) in by else "-" for column in columns]
        lines.append(f"| {task} | " + " | ".join(row) + " |")
    return lines


def _tasks_in(cells: list[dict[str, Any]], tasks: list[str]) -> list[str]:
    """The tasks, in the bench's order, that a study's cells cover."""
    covered = {c["task"] for c in cells}
    return [t for t in tasks if t in covered]


def results_markdown(results: dict[str, Any], tasks: list[str], policies: list[str]) -> str:
    """The success-rate tables (tasks x policies, successes / rollouts and the 95 % interval)."""
    lines = _table(results["cells"], tasks, policies)
    if results.get("unseen"):
        lines += ["", "Unseen objects (changed size; the same start positions and hidden parameters):", ""]
        lines += _table(results["unseen"], _tasks_in(results["unseen"], tasks), policies, " unseen")
    if results.get("representations"):
        names = list(dict.fromkeys(c["policy"].removeprefix("T-Dex ") for c in results["representations"]))
        lines += ["", "Tactile representation (T-Dex; cnn3 is BYOL, the T-Dex column above):", ""]
        rows = [{**c, "policy": "cnn3"} for c in results["cells"] if c["policy"] == "T-Dex"]
        rows += [{**c, "policy": c["policy"].removeprefix("T-Dex ")} for c in results["representations"]]
        lines += _table(rows, _tasks_in(results["representations"], tasks), ["cnn3", *names])
    if results.get("play_amounts"):
        lines += ["", "Play amount (T-Dex; the full play set is the T-Dex column above):", ""]
        lines += ["| task | minutes of play | successes |", "|---|---|---|"]
        for c in results["play_amounts"]:
            lines.append(f"| {c['task']} | {c['policy'].split()[1]} | {_share(c)} |")
    config = results["config"]
    lines += [
        "",
        f"{config['rollouts']} rollouts per cell from the same fixed start configurations per task; Wilson 95 % "
        f"intervals. Play {config['play_minutes']:g} min, {config['demos']} demos per task, tactile BYOL "
        f"{config['tactile_epochs']} epochs (cnn3), image BYOL {config['image_epochs']} epochs (ResNet-18 at "
        f"{config['image_size']} px), seed {config['seed']}.",
        "",
        "Stage times (s): " + ", ".join(f"{k} {v:g}" for k, v in results["seconds"].items()),
        "Versions: " + ", ".join(f"{k} {v}" for k, v in results["versions"].items()),
    ]
    return "\n".join(lines) + "\n"


def _commands(run: SimBenchConfig, tasks: list[str]) -> str:
    """The CLI commands equivalent to the stages run (documentation of what the bench did)."""
    o = run.out
    lines = [f"tdex sim play --out={o}/raw/play --minutes={run.play_minutes:g} --seed={run.seed} --cameras=1"]
    for t in tasks:
        lines.append(f"tdex sim demos --task={t} --n={run.demos} --out={o}/raw/{t} --seed={run.seed} --cameras=1")
    lines.append(f"tdex ingest --raw-root={o}/raw/play --output-root={o}/datasets/play --repo-id=sim/play --kind=play")
    for t in tasks:
        lines.append(f"tdex ingest --raw-root={o}/raw/{t} --output-root={o}/datasets/{t} --repo-id=sim/{t} --kind=demo")
    lines.append(
        f"tdex train --encoder=tactile --datasets={o}/datasets/play --out={o}/models/tactile "
        f"--epochs={run.tactile_epochs}"
    )
    for representation in run.representation_list():
        lines.append(
            f"tdex train --encoder=tactile --architecture={representation} --datasets={o}/datasets/play "
            f"--out={o}/models/tactile_{representation} --epochs={run.tactile_epochs}"
        )
    for t in tasks:
        lines.append(
            f"tdex train --encoder=image --datasets={o}/datasets/{t} --out={o}/models/{t}_image "
            f"--epochs={run.image_epochs} --image-size={run.image_size}"
        )
        lines.append(
            f"tdex index --dataset={o}/datasets/{t} --tactile-encoder={o}/models/tactile/best "
            f"--image-encoder={o}/models/{t}_image/best --out={o}/index/{t}"
        )
    return "\n".join(lines) + "\n"
