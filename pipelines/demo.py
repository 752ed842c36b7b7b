"""`tdex demo` (`make demo`): the main job on an embedded default, with no arguments.

Synthesizes a small play set and a small demonstration set, ingests them as a 1 cm play
dataset and a 2 cm demo dataset, validates both, then runs the model stages at CPU size:
BYOL tactile encoders on the play set (cnn3, and the raw and shuffled-pads ablations), the
fitted PCA and sum features, a BYOL ResNet-18 on the demo camera frames, a task-only tactile
encoder (NN-Task), the kNN index of the demo set and the offline evaluation, whose table it
prints. Everything goes under ``outputs/`` and the demo replaces its own previous outputs there.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

from tdex_data.config import IngestConfig
from tdex_data.synth import SynthConfig

DEMO_TASK = "bowl_unstacking"  # folder name of the demo raw root, hence the demos' task text


@dataclass
class DemoConfig:
    """Sizes of the demo run; the defaults finish in about a minute on 2 cores."""

    # folder that receives raw/ and datasets/
    out: Path = field(default=Path("outputs"), metadata={"help": "output folder"})
    # play recordings and their length
    play_recordings: int = field(default=2, metadata={"help": "play recordings to synthesize"})
    play_seconds: float = field(default=60.0, metadata={"help": "length of each play recording, s"})
    # demonstrations and their length
    demo_recordings: int = field(default=3, metadata={"help": "demonstrations to synthesize"})
    demo_seconds: float = field(default=20.0, metadata={"help": "length of each demonstration, s"})
    # camera image size
    height: int = field(default=240, metadata={"help": "camera height, px"})
    width: int = field(default=320, metadata={"help": "camera width, px"})
    seed: int = field(default=0, metadata={"help": "random seed of the synthetic recordings"})
    # model stages after ingestion (BYOL, index, eval); off: ingestion only
    models: bool = field(default=True, metadata={"help": "train, index and evaluate after ingesting"})
    # BYOL epochs of the tactile encoders and of the image encoder; the image encoder's input side
    tactile_epochs: int = field(default=5, metadata={"help": "BYOL epochs of each tactile encoder"})
    image_epochs: int = field(default=3, metadata={"help": "BYOL epochs of the image encoder"})
    image_size: int = field(default=64, metadata={"help": "image encoder input side, px (paper: 224)"})
    bc_epochs: int = field(default=10, metadata={"help": "BC epochs per held-out demonstration"})


def run(config: DemoConfig) -> int:
    from tdex_data.ingest import ingest
    from tdex_data.synth import synthesize
    from tdex_data.validate import validate

    started = time.perf_counter()
    sets = {  # kind -> (raw root, recordings, seconds, seed)
        "play": (config.out / "raw" / "play", config.play_recordings, config.play_seconds, config.seed),
        "demo": (config.out / "raw" / DEMO_TASK, config.demo_recordings, config.demo_seconds, config.seed + 1),
    }
    reports = []
    for kind, (raw, recordings, seconds, seed) in sets.items():
        print(f"== synthesizing {recordings} {kind} recordings of {seconds:g} s under {raw}")
        synthesize(
            SynthConfig(
                out=raw,
                kind=kind,
                recordings=recordings,
                seconds=seconds,
                seed=seed,
                height=config.height,
                width=config.width,
                cameras=2,
                overwrite=True,
            )
        )
        print(f"== ingesting {kind} data")
        output = config.out / "datasets" / kind
        ingest_config = IngestConfig(
            raw_root=raw, output_root=output, repo_id=f"tdex/synthetic_{kind}", kind=kind, overwrite=True
        )
        reports.append(ingest(ingest_config))
    print("== validating")
    for report in reports:
        result = validate(report.root)
        print(f"{report.root}: {'ok' if result.ok else 'DEFECTS'} ({', '.join(result.checked)})")
        for problem in result.problems:
            print(f"  {problem}")
        if not result.ok:
            return 1
    print("\n== summary")
    for report in reports:
        print(report.format() + "\n")
    if config.models:
        _models(config, play=reports[0].root, demo=reports[1].root)
    print(f"done in {time.perf_counter() - started:.0f} s. Next: tdex info {reports[0].root}")
    return 0


def _frames(root: Path) -> int:
    return int(json.loads((root / "meta" / "info.json").read_text())["total_frames"])


def _models(config: DemoConfig, play: Path, demo: Path) -> None:
    import shutil
    from dataclasses import replace

    from tdex_models.config import EvalConfig, IndexConfig, TrainConfig
    from tdex_models.evaluate import evaluate
    from tdex_models.index import build_index
    from tdex_models.train import train

    models = config.out / "models"
    shutil.rmtree(models, ignore_errors=True)  # the demo's own previous run
    # the paper's batches (1024 tactile, 64 image), shrunk to what the small demo sets hold
    play_batch, demo_batch = min(256, _frames(play) // 2), min(64, _frames(demo) // 2)
    play_byol = TrainConfig(
        datasets=str(play), out=models, epochs=config.tactile_epochs, batch_size=play_batch, seed=config.seed
    )
    runs = {  # each lands in outputs/models/<name>/best
        "tactile_cnn3": replace(play_byol, architecture="cnn3"),
        "tactile_raw": replace(play_byol, architecture="raw"),
        "tactile_cnn3_shuffled": replace(play_byol, architecture="cnn3", shuffle_seed=1),
        "tactile_pca": replace(play_byol, architecture="pca"),
        "tactile_sum": replace(play_byol, architecture="sum"),
        "tactile_task": replace(play_byol, datasets=str(demo), batch_size=demo_batch),  # NN-Task: demos only
        "image_resnet18": replace(
            play_byol,
            datasets=str(demo),
            encoder="image",
            epochs=config.image_epochs,
            batch_size=demo_batch,
            image_size=config.image_size,
        ),
    }
    for name, options in runs.items():
        print(f"== training {name} ({options.encoder} {options.arch})")
        trained = train(replace(options, out=models / name))
        if trained.losses:
            print(
                f"   loss {trained.losses[0]:.3f} -> {min(trained.losses):.3f}, {trained.samples_per_s:.0f} samples/s"
            )
    print("== indexing the demo set")
    index_config = IndexConfig(
        dataset=str(demo),
        out=models / "index",
        tactile_encoder=models / "tactile_cnn3" / "best",
        image_encoder=models / "image_resnet18" / "best",
    )
    build_index(index_config.roots(), index_config.tactile_encoder, index_config.image_encoder).save(index_config.out)
    print("== offline evaluation (leave one demonstration out)")
    ablations = ("raw", "cnn3_shuffled", "pca", "sum")
    report = evaluate(
        EvalConfig(
            index=index_config.out,
            out=config.out / "eval",
            representations=",".join(f"{a}={models / ('tactile_' + a) / 'best'}" for a in ablations),
            task_tactile_encoder=models / "tactile_task" / "best",
            bc_epochs=config.bc_epochs,
            seed=config.seed,
            overwrite=True,
        )
    )
    print((report.out / "results.md").read_text())
    print("== Rerun recording of the first demonstration and its retrieved neighbours")
    rrd = _recording(config.out / "demo.rrd", demo, index_config.out)
    print(f"wrote {rrd}; open it with: .venv/bin/rerun {rrd}")
    print(f"or in a browser: .venv/bin/tdex viz episode {demo} --episode=0 --web")
    play = config.out / "datasets" / "play"
    print(f"publish the play set: .venv/bin/tdex publish {play} --repo-id=USER/NAME --dry-run (then without)")


def _recording(path: Path, demo: Path, index: Path) -> Path:
    """outputs/demo.rrd: episode 0 of the demo set (tab 1) and its neighbours per policy (tab 2)."""
    import rerun as rr
    import rerun.blueprint as rrb

    from tdex_viz.config import NEIGHBOUR_POLICIES
    from tdex_viz.episode import camera_numbers, episode_layout, log_episode
    from tdex_viz.neighbours import log_neighbours, neighbours_layout
    from tdex_viz.viewer import save_recording

    policies = tuple(NEIGHBOUR_POLICIES.split(","))
    blueprint = rrb.Blueprint(
        rrb.Tabs(episode_layout(camera_numbers(demo), "episode/"), neighbours_layout(policies, 5)),
        collapse_panels=False,
    )

    def log(rec: rr.RecordingStream) -> int:
        log_neighbours(index, demo, 0, rec, k=5, policies=policies)
        return log_episode(demo, 0, rec, prefix="episode/")

    save_recording(path, "tdex-demo", blueprint, log)
    return path
