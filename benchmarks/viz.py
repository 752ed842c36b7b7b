"""Rerun recording of a long episode: tdex viz against lerobot-dataset-viz, same dataset, same run.

    .venv/bin/python benchmarks/viz.py                 # one 10-minute play episode, 2 cameras 640x480
    .venv/bin/python benchmarks/viz.py --minutes=2     # a quick check

One synthetic play recording of ``--minutes`` (cached under ``outputs/bench/cache/``) is ingested
at 1 cm into one episode; then, each as its own process, timed wall clock from start to exit,
with the size of the ``.rrd`` it writes:

- ``tdex viz episode --save`` with its defaults (JPEG 85) and at ``--image-scale=0.5``;
- ``lerobot-dataset-viz --save 1`` (LeRobot's viewer script: raw RGB frames, no tactile) and with
  its ``--display-compressed-images`` (JPEG).

Both load the same episode of the same dataset; tdex's recording also holds the tactile views,
the hand schematic and the finger forces, which LeRobot's does not. Results:
``outputs/bench/viz/results.md`` and ``results.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
CACHE = REPO_ROOT / "outputs" / "bench" / "cache"
BIN = Path(sys.executable).parent
VARIANTS = (  # (label, output folder)
    ("tdex viz episode", "tdex"),
    ("tdex viz episode --image-scale=0.5", "tdex_half"),
    ("lerobot-dataset-viz", "lerobot"),
    ("lerobot-dataset-viz --display-compressed-images", "lerobot_jpeg"),
)


def _dataset(minutes: float, out: Path) -> Path:
    from tdex_data.config import IngestConfig
    from tdex_data.ingest import ingest
    from tdex_data.synth import SynthConfig, synthesize

    raw = CACHE / f"viz_play_{minutes:g}min"
    if not (raw / ".complete").exists():
        synthesize(
            SynthConfig(out=raw, kind="play", recordings=1, seconds=minutes * 60, height=480, width=640, overwrite=True)
        )
        (raw / ".complete").write_text("")
    root = out / "dataset"
    if not (root / "meta" / "info.json").exists():
        ingest(IngestConfig(raw_root=raw, output_root=root, repo_id="tdex/bench_viz", kind="play", overwrite=True))
    return root


def _timed(name: str, command: list[str], folder: Path, log: Path) -> dict:
    """Run ``command``, which writes one .rrd into ``folder``; its wall time and the file's size."""
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*.rrd"):
        old.unlink()
    started = time.perf_counter()
    with log.open("w") as handle:
        result = subprocess.run(
            command, stdout=handle, stderr=subprocess.STDOUT, env={**os.environ, "HF_HUB_OFFLINE": "1"}
        )
    seconds = time.perf_counter() - started
    written = list(folder.glob("*.rrd"))
    if result.returncode != 0 or len(written) != 1:
        raise SystemExit(f"{name} failed (exit {result.returncode}, {len(written)} .rrd files); see {log}")
    return {"variant": name, "seconds": seconds, "rrd_mb": written[0].stat().st_size / 1e6}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "outputs" / "bench" / "viz")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    root = _dataset(args.minutes, args.out)
    frames = json.loads((root / "meta" / "info.json").read_text())["total_frames"]
    rows = []
    for name, key in VARIANTS:
        folder = args.out / key
        if key.startswith("tdex"):
            command = [
                str(BIN / "tdex"),
                "viz",
                "episode",
                str(root),
                "--episode=0",
                f"--save={folder / 'episode.rrd'}",
            ]
            command += ["--image-scale=0.5"] if key == "tdex_half" else []
        else:
            command = [str(BIN / "lerobot-dataset-viz"), "--repo-id", "tdex/bench_viz", "--root", str(root)]
            command += ["--episode-index", "0", "--save", "1", "--output-dir", str(folder)]
            command += ["--display-compressed-images"] if key == "lerobot_jpeg" else []
        rows.append(_timed(name, command, folder, args.out / f"{key}.log"))
        print(rows[-1], flush=True)
    env = {
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "cores": os.cpu_count(),
        "machine": platform.machine(),
    }
    (args.out / "results.json").write_text(json.dumps({"env": env, "frames": frames, "rows": rows}, indent=2) + "\n")
    lines = [
        f"{env['date']} · {env['cores']} cores · one {args.minutes:g}-minute episode, {frames} frames, "
        "2 cameras 640x480",
        "",
        "| variant | seconds | .rrd MB |",
        "|---|---|---|",
        *[f"| {r['variant']} | {r['seconds']:.1f} | {r['rrd_mb']:.0f} |" for r in rows],
    ]
    (args.out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
