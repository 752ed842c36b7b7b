"""The `tdex` command: one sub-command per stage.

    tdex synth    --out=DIR --kind=play|demo --recordings=N --seconds=S --seed=K [--cameras=2]
    tdex ingest   --raw-root=DIR --output-root=DIR --repo-id=USER/NAME --kind=play|demo [...]
    tdex validate DATASET_ROOT
    tdex info     DATASET_ROOT
    tdex train    --encoder=tactile|image --datasets=ROOT[,ROOT] --out=DIR [--architecture=cnn3 ...]
    tdex index    --dataset=ROOT --tactile-encoder=CKPT --image-encoder=CKPT --out=DIR
    tdex eval     --index=DIR --out=DIR [--representations=NAME=CKPT,...]
    tdex viz      episode DATASET_ROOT --episode=N [--save=FILE.rrd | --web]
    tdex viz      neighbours --index=DIR --dataset=ROOT --episode=N [--k=5] [--save=FILE.rrd | --web]
    tdex publish  DATASET_ROOT --repo-id=USER/NAME [--private] [--tags=...] [--revision=BRANCH] [--dry-run]
    tdex publish-model CKPT --repo-id=USER/NAME [--private] [--tags=...] [--revision=BRANCH] [--dry-run]
    tdex sim      play --out=DIR [--minutes=2] [--seed=0] [--cameras=2]
    tdex sim      demos --task=joystick|cup|bowl|book|bottle_cap --n=6 --out=DIR [--seed=0]
    tdex bench    sim [--quick] [--out=outputs/bench] [--tasks=...] [--policies=...]
    tdex demo

Errors of the toolkit's own kinds are printed as one line, with exit status 1.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pipelines.options import add_dataclass_arguments, dataclass_from_args
from tdex_data.errors import TdexError


def _parser() -> argparse.ArgumentParser:
    from pipelines.demo import DemoConfig
    from tdex_data.config import IngestConfig
    from tdex_data.hub_config import PublishConfig
    from tdex_data.synth import SynthConfig
    from tdex_models.config import EvalConfig, IndexConfig, PublishModelConfig, TrainConfig
    from tdex_sim.config import SimBenchConfig, SimDemosConfig, SimPlayConfig
    from tdex_viz.config import EpisodeVizConfig, NeighboursVizConfig

    parser = argparse.ArgumentParser(
        prog="tdex",
        description="Tactile teleoperation recordings -> LeRobot datasets (T-Dex).",
        epilog="Run 'tdex COMMAND --help' for the options of a command.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    synth = commands.add_parser(
        "synth",
        help="write synthetic raw recordings (Open-Teach layout)",
        description="Write physically plausible synthetic recordings in the Open-Teach layout.",
    )
    add_dataclass_arguments(synth, SynthConfig)
    ingest = commands.add_parser(
        "ingest",
        help="raw recordings -> LeRobot v3.0 dataset",
        description="Align, subsample and write a folder of raw recordings as one LeRobot v3.0 dataset "
        "(one episode per recording). Unset options take the defaults of datasets/<kind>.json.",
    )
    add_dataclass_arguments(ingest, IngestConfig)
    validate = commands.add_parser(
        "validate",
        help="re-check a dataset (exit 1 on any defect)",
        description="Check schema, lineage, stats and video frame counts of a dataset, and that LeRobot loads it.",
    )
    validate.add_argument("root", type=Path, metavar="DATASET_ROOT")
    info = commands.add_parser(
        "info",
        help="describe a dataset",
        description="Print episodes, frames, features, source recordings and ingestion settings of a dataset.",
    )
    info.add_argument("root", type=Path, metavar="DATASET_ROOT")
    train = commands.add_parser(
        "train",
        help="BYOL pre-training of a tactile or image encoder",
        description="Pre-train a tactile encoder (on observation.tactile) or an image encoder (on a camera) with "
        "BYOL on LeRobot datasets, keeping the lowest-loss checkpoint in OUT/best; --architecture=pca|sum fits "
        "the non-learned tactile features instead.",
    )
    add_dataclass_arguments(train, TrainConfig)
    index = commands.add_parser(
        "index",
        help="embed demo datasets into a kNN index",
        description="Embed every frame of demo datasets (image, tactile, arm pose, fingertips, torque) with their "
        "frame ids and next-step actions into an index folder that tdex_models.load_index reads in one call.",
    )
    add_dataclass_arguments(index, IndexConfig)
    evaluate = commands.add_parser(
        "eval",
        help="offline evaluation of T-Dex and its baselines",
        description="Leave-one-demonstration-out action error and neighbour agreement of T-Dex, NN-Image, "
        "NN-Tactile, NN-Task, NN-Torque, BC and the tactile representations; writes Markdown, CSV and PNG.",
    )
    add_dataclass_arguments(evaluate, EvalConfig)
    viz = commands.add_parser(
        "viz",
        help="browse an episode or retrieved neighbours in Rerun",
        description="Rerun recordings with a layout for tactile data: saved (--save), served on 127.0.0.1 "
        "(--web) or sent to a spawned native viewer (default).",
    )
    views = viz.add_subparsers(dest="view", required=True, metavar="VIEW")
    episode = views.add_parser(
        "episode",
        help="one episode: cameras, tactile heat maps, pads on the hand, joints, arm, forces",
        description="One episode of a dataset on the frame and source-time timelines.",
    )
    episode.add_argument("root", type=Path, nargs="?", metavar="DATASET_ROOT", help="dataset (or --dataset)")
    add_dataclass_arguments(episode, EpisodeVizConfig)
    neighbours = views.add_parser(
        "neighbours",
        help="each frame's top-k neighbours per policy, distances and the chosen one",
        description="For every frame of an episode: its nearest neighbours in an index per policy (T-Dex, "
        "NN-Image, NN-Tactile tabs), per-modality distances as bars, and the neighbour the policy chose.",
    )
    add_dataclass_arguments(neighbours, NeighboursVizConfig)
    hub = (
        " The Hub is HF_ENDPOINT (default huggingface.co) and the token HF_TOKEN (or 'hf auth login'). Re-running "
        "is safe: unchanged files are not sent, the same content makes no new revision, an interrupted upload "
        "resumes."
    )
    publish = commands.add_parser(
        "publish",
        help="push a dataset to a Hub with its dataset card (tactile layout, streams, lineage)",
        description="Validate a dataset and push it with LeRobot's push_to_hub (creating the version tag LeRobot "
        "loads), with a dataset card from datasets/templates/dataset_card.md and the tactile layout figure." + hub,
    )
    publish.add_argument("dataset_root", type=Path, nargs="?", metavar="DATASET_ROOT", help="dataset (or --root)")
    add_dataclass_arguments(publish, PublishConfig)
    publish_model = commands.add_parser(
        "publish-model",
        help="push an encoder checkpoint to a Hub with its model card (data fingerprints, config, loss curve)",
        description="Push a checkpoint folder written by tdex train as a model repository, with a model card from "
        "datasets/templates/model_card.md and the loss curve." + hub,
    )
    publish_model.add_argument("ckpt", type=Path, nargs="?", metavar="CKPT", help="checkpoint (or --checkpoint)")
    add_dataclass_arguments(publish_model, PublishModelConfig)
    sim = commands.add_parser(
        "sim",
        help="record in the MuJoCo simulator (Allegro hand, 15 tactile pads) in the Open-Teach layout",
        description="Simulated recordings that tdex ingest reads like real ones: 500 Hz physics, tactile 100 Hz, "
        "hand 300 Hz, arm 60 Hz, cameras 30 Hz, each on its own clock.",
    )
    sims = sim.add_subparsers(dest="sim_command", required=True, metavar="WHAT")
    play = sims.add_parser(
        "play",
        help="task-agnostic play (reach, grasp, pinch, push, fidget near objects)",
        description="Task-agnostic, contact-rich play around random objects, deterministic from --seed, cut into "
        "recordings of at most a minute.",
    )
    add_dataclass_arguments(play, SimPlayConfig)
    demos = sims.add_parser(
        "demos",
        help="scripted expert demonstrations of a task (kept only when they succeed)",
        description="Expert demonstrations of a simulated task from random start configurations; each recording "
        "also holds tdex_sim.json (the start configuration, hidden parameters and outcome).",
    )
    add_dataclass_arguments(demos, SimDemosConfig)
    bench = commands.add_parser(
        "bench",
        help="closed-loop benchmarks (sim: success rates of every policy in the simulator)",
        description="Benchmarks that run the whole chain.",
    )
    benches = bench.add_subparsers(dest="bench_command", required=True, metavar="WHAT")
    bench_sim = benches.add_parser(
        "sim",
        help="play + demos -> ingest -> BYOL -> index -> closed-loop rollouts -> success-rate table",
        description="The T-Dex chain in the simulator, ending in a success-rate table (tasks x policies, Wilson "
        "95 % intervals), videos of a success and a failure per cell, under --out.",
    )
    add_dataclass_arguments(bench_sim, SimBenchConfig)
    demo = commands.add_parser(
        "demo",
        help="the main job at small size: synthesize, ingest, train, index, evaluate, write outputs/demo.rrd",
        description="The main job on an embedded default (what 'make demo' runs).",
    )
    add_dataclass_arguments(demo, DemoConfig)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "synth":
            from pipelines import synth
            from tdex_data.synth import SynthConfig

            return synth.run(dataclass_from_args(SynthConfig, args))
        if args.command == "ingest":
            from pipelines import ingest
            from tdex_data.config import IngestConfig

            return ingest.run(dataclass_from_args(IngestConfig, args))
        if args.command == "validate":
            from pipelines import validate

            return validate.run(args.root)
        if args.command == "info":
            from pipelines import info

            return info.run(args.root)
        if args.command == "train":
            from pipelines import train
            from tdex_models.config import TrainConfig

            return train.run(dataclass_from_args(TrainConfig, args))
        if args.command == "index":
            from pipelines import index
            from tdex_models.config import IndexConfig

            return index.run(dataclass_from_args(IndexConfig, args))
        if args.command == "eval":
            from pipelines import evaluate
            from tdex_models.config import EvalConfig

            return evaluate.run(dataclass_from_args(EvalConfig, args))
        if args.command == "viz":
            from dataclasses import replace

            from pipelines import viz
            from tdex_viz.config import EpisodeVizConfig, NeighboursVizConfig

            if args.view == "episode":
                config = dataclass_from_args(EpisodeVizConfig, args)
                return viz.run_episode(replace(config, dataset=args.root) if args.root else config)
            return viz.run_neighbours(dataclass_from_args(NeighboursVizConfig, args))
        if args.command in ("sim", "bench"):
            from pipelines import sim
            from tdex_sim.config import SimBenchConfig, SimDemosConfig, SimPlayConfig

            if args.command == "bench":
                return sim.run_bench(dataclass_from_args(SimBenchConfig, args))
            if args.sim_command == "demos":
                return sim.run_demos(dataclass_from_args(SimDemosConfig, args))
            return sim.run_play(dataclass_from_args(SimPlayConfig, args))
        if args.command in ("publish", "publish-model"):
            from dataclasses import replace

            from pipelines import publish
            from tdex_data.hub_config import PublishConfig
            from tdex_models.config import PublishModelConfig

            if args.command == "publish":
                config = dataclass_from_args(PublishConfig, args)
                return publish.run_dataset(replace(config, root=args.dataset_root) if args.dataset_root else config)
            model = dataclass_from_args(PublishModelConfig, args)
            return publish.run_model(replace(model, checkpoint=args.ckpt) if args.ckpt else model)
        from pipelines import demo

        return demo.run(dataclass_from_args(demo.DemoConfig, args))
    except TdexError as exc:
        print(f"tdex {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"tdex {args.command}: interrupted; nothing was written", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
