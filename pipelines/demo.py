"""`tdex demo` (`make demo`): the main job on an embedded default, with no arguments.

Synthesizes a small play set and a small demonstration set, ingests them as a 1 cm play
dataset and a 2 cm demo dataset, validates both and prints a summary. Everything goes under
``outputs/`` and the demo replaces its own previous outputs there.
"""

from __future__ import annotations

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
    print(f"done in {time.perf_counter() - started:.0f} s. Next: tdex info {reports[0].root}")
    return 0
