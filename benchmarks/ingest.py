"""Ingestion benchmark: tdex against a naive LeRobot script and a PyAV floor, on one synthetic play set.

The three variants turn the same raw recordings (Open-Teach layout, written once by
`tdex_data.synth` and cached under ``outputs/bench/cache/``) into episodes with the same kept steps
(the play defaults: combined rule at 1 cm, fps 10). tdex and the floor run once per video profile:
``h264`` (tdex's default: libx264 veryfast, crf 23, gop 2) and ``av1`` (LeRobot's default: libsvtav1
preset 12, crf 30, gop 2); the naive script always uses LeRobot's defaults, as a user's script would:

tdex
    ``tdex_data.ingest.ingest`` with ``workers=W``: plans in the main process, streams camera
    frames from the raw video into episode videos in W worker processes, writes the dataset.
naive
    What a user would write against LeRobot's public API, in one process: ``LeRobotDataset.create``
    with default image-writer settings, then per recording ``plan_steps`` + ``episode_arrays`` for the
    numeric rows, PyAV decoding of every camera video (``to_ndarray(format="rgb24")`` for the kept
    frames), one ``add_frame`` per kept step, ``save_episode``, and ``finalize`` at the end.
floor
    A lower bound for tdex: only the video work, in plain PyAV with W processes. Each worker decodes
    its recording's camera videos in full and encodes the frames at the kept rows (planned before
    the clock starts) with tdex's codec options, handing decoded frames to the encoder unconverted
    when the pixel formats agree, as tdex does. No numeric data, stats, hashing or dataset files.

Each variant runs in its own child process (``--variant``); the parent samples the RSS of the
child's whole process tree every 50 ms and keeps the peak of the sum. Wall times are measured
inside the child around the work itself (modules already imported); ``process s`` is the child's
lifetime including interpreter start and imports. tdex is also run on one recording of a quarter
of the length and on one of the full length to show that its memory does not grow with length.

Run from the repository root: ``.venv/bin/python benchmarks/ingest.py`` (``--help`` for the flags).
Results go to ``<out>/results.md`` and ``<out>/results.json``.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import Any

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = REPO_ROOT / "outputs" / "bench" / "ingest"
DEFAULT_CACHE = REPO_ROOT / "outputs" / "bench" / "cache"  # outputs/ is git-ignored
CACHE_MARKER = ".complete"  # written into a cached raw set once synthesis finished
SAMPLE_INTERVAL_S = 0.05  # RSS sampling period of the parent
MB = 1024 * 1024
CAMERAS, HEIGHT, WIDTH, SEED = 2, 480, 640, 0
FLOOR_TARGET = 1.25  # tdex wall / floor wall should stay at or below this
REALTIME_TARGET = 10.0  # tdex should ingest at least this many recorded seconds per second
VARIANTS = ("tdex", "naive", "floor")
PROFILES = ("h264", "av1")  # video settings: tdex's default, LeRobot's default


def video_profile(name: str) -> Any:
    """The `VideoConfig` of a profile."""
    from tdex_data.config import VideoConfig

    if name == "h264":
        return VideoConfig()
    if name == "av1":
        return VideoConfig(vcodec="libsvtav1", crf=30, gop=2, preset="12")
    raise ValueError(f"unknown video profile {name!r}")


os.environ.setdefault("SVT_LOG", "1")  # as tdex_data.video: no SVT-AV1 banner per encoder, in every variant


# =============================================================================================
# Results
# =============================================================================================


@dataclass
class RunResult:
    """One run of one variant, as measured by the child (work) and the parent (memory, process)."""

    variant: str
    wall_s: float  # the work itself, measured in the child
    steps: int  # kept steps written
    seconds: float  # recorded seconds covered (sum of the common spans)
    episodes: int
    process_s: float = 0.0  # child lifetime incl. interpreter start and imports
    peak_tree_rss_mb: float = 0.0  # peak of the summed RSS of the child and its descendants
    max_process_rss_mb: float = 0.0  # largest single-process peak RSS (ru_maxrss) in the tree


@dataclass
class Summary:
    """The median of the repeated runs of one variant (peak memory: the largest)."""

    label: str
    runs: list[RunResult] = field(default_factory=list)

    @property
    def wall_s(self) -> float:
        return statistics.median(r.wall_s for r in self.runs)

    @property
    def process_s(self) -> float:
        return statistics.median(r.process_s for r in self.runs)

    @property
    def steps(self) -> int:
        return self.runs[0].steps

    @property
    def seconds(self) -> float:
        return self.runs[0].seconds

    @property
    def steps_per_s(self) -> float:
        return self.steps / self.wall_s

    @property
    def realtime(self) -> float:
        return self.seconds / self.wall_s

    @property
    def peak_mb(self) -> float:
        return max(r.peak_tree_rss_mb for r in self.runs)

    @property
    def max_process_mb(self) -> float:
        return max(r.max_process_rss_mb for r in self.runs)

    def as_dict(self) -> dict[str, Any]:
        return {
            "label": self.label,
            "wall_s": self.wall_s,
            "process_s": self.process_s,
            "steps": self.steps,
            "seconds": self.seconds,
            "steps_per_s": self.steps_per_s,
            "realtime_factor": self.realtime,
            "peak_tree_rss_mb": self.peak_mb,
            "max_process_rss_mb": self.max_process_mb,
            "runs": [asdict(r) for r in self.runs],
        }


# =============================================================================================
# Data
# =============================================================================================


def raw_set(cache: Path, recordings: int, seconds: float) -> tuple[Path, float]:
    """A cached synthetic play set of ``recordings`` x ``seconds`` and the seconds spent synthesizing it now."""
    from tdex_data.synth import SynthConfig, synthesize

    folder = cache / f"play_r{recordings}_s{seconds:g}_c{CAMERAS}_{WIDTH}x{HEIGHT}_seed{SEED}"
    if (folder / CACHE_MARKER).is_file():
        return folder, 0.0
    print(f"synthesizing {recordings} x {seconds:g} s into {folder} (cached for later runs)", flush=True)
    started = time.perf_counter()
    config = SynthConfig(
        out=folder,
        kind="play",
        recordings=recordings,
        seconds=seconds,
        seed=SEED,
        cameras=CAMERAS,
        height=HEIGHT,
        width=WIDTH,
        workers=max(1, min(recordings, os.cpu_count() or 1)),
        overwrite=True,
    )
    synthesize(config, progress=False)
    spent = time.perf_counter() - started
    (folder / CACHE_MARKER).write_text(f"synthesized in {spent:.1f} s\n")
    return folder, spent


def _plans(raw: Path) -> tuple[list[Any], list[int], int]:
    """The tdex play plans of every recording (same rule, threshold and alignment as `ingest`), cameras, fps."""
    from tdex_data.config import IngestConfig
    from tdex_data.raw_format import RawRecording, find_recordings
    from tdex_data.steps import plan_steps

    cfg = IngestConfig(raw_root=raw, output_root=raw, repo_id="bench/plan", kind="play").resolve()
    recordings = [RawRecording(p) for p in find_recordings(raw)]
    cameras = recordings[0].cameras()
    plans = [
        plan_steps(r, cameras, cfg.rule, cfg.threshold_m, align=cfg.align, max_lag_ms=cfg.max_lag_ms)  # type: ignore[arg-type]
        for r in recordings
    ]
    return plans, cameras, cfg.fps


# =============================================================================================
# Variants (each runs in a child process)
# =============================================================================================


def run_tdex(raw: Path, dest: Path, workers: int, profile: str) -> dict[str, Any]:
    """tdex's own ingestion."""
    import tdex_data.lerobot_writer  # noqa: F401  (import lerobot before the clock starts, as the others)
    from tdex_data.config import IngestConfig
    from tdex_data.ingest import ingest

    started = time.perf_counter()
    report = ingest(
        IngestConfig(
            raw_root=raw,
            output_root=dest,
            repo_id="bench/tdex",
            kind="play",
            workers=workers,
            video=video_profile(profile),
        ),
        progress=False,
    )
    wall = time.perf_counter() - started
    return {"wall_s": wall, "steps": report.steps, "seconds": report.seconds, "episodes": len(report.episodes)}


class _RgbFrames:
    """Sequential random access to the RGB frames of one video, decoding forward only."""

    def __init__(self, path: Path):
        import av

        self._container = av.open(str(path))
        self._frames = self._container.decode(video=0)
        self._index = -1
        self._frame: Any = None
        self._rgb: Any = None

    def get(self, k: int) -> Any:
        """Frame ``k`` (non-decreasing across calls) as an (h, w, 3) uint8 array."""
        while self._index < k:
            self._frame, self._rgb = next(self._frames), None
            self._index += 1
        if self._rgb is None:
            self._rgb = self._frame.to_ndarray(format="rgb24")
        return self._rgb

    def close(self) -> None:
        for _ in self._frames:  # decode the rest, as a script reading whole videos would
            pass
        self._container.close()


def run_naive(raw: Path, dest: Path) -> dict[str, Any]:
    """A straightforward single-process script against LeRobot's public API."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from tdex_data.config import IngestConfig
    from tdex_data.contract import CAMERA_VIDEO_FILE, ROBOT_TYPE, camera_key, camera_stream_name, dataset_features
    from tdex_data.episode import episode_arrays
    from tdex_data.raw_format import RawRecording, find_recordings
    from tdex_data.steps import plan_steps

    cfg = IngestConfig(raw_root=raw, output_root=dest, repo_id="bench/naive", kind="play").resolve()
    started = time.perf_counter()
    recordings = [RawRecording(p) for p in find_recordings(raw)]
    cameras = recordings[0].cameras()
    dataset: Any = None
    steps, seconds = 0, 0.0
    for recording in recordings:
        plan = plan_steps(recording, cameras, cfg.rule, cfg.threshold_m, align=cfg.align, max_lag_ms=cfg.max_lag_ms)  # type: ignore[arg-type]
        if dataset is None:
            dataset = LeRobotDataset.create(
                repo_id=cfg.repo_id,
                fps=cfg.fps,
                root=dest,
                features=dataset_features(plan.camera_sizes),
                robot_type=ROBOT_TYPE,
                use_videos=True,
            )
        arrays = episode_arrays(recording, plan)
        scalar = {key for key, ft in dataset.meta.features.items() if tuple(ft["shape"]) == (1,) and key in arrays}
        videos = {c: _RgbFrames(recording.folder / CAMERA_VIDEO_FILE.format(camera=c)) for c in cameras}
        for j in range(plan.num_steps):
            frame: dict[str, Any] = {
                key: values[j : j + 1] if key in scalar else values[j] for key, values in arrays.items()
            }
            for camera, video in videos.items():
                frame[camera_key(camera)] = video.get(int(plan.rows[camera_stream_name(camera)][j]))
            frame["task"] = cfg.task
            dataset.add_frame(frame)
        for video in videos.values():
            video.close()
        dataset.save_episode()
        steps += plan.num_steps
        seconds += plan.span.seconds
    dataset.finalize()
    wall = time.perf_counter() - started
    return {"wall_s": wall, "steps": steps, "seconds": seconds, "episodes": len(recordings)}


FloorJob = tuple[dict[str, list[int]], str, str, str, dict[str, str], int]


def _floor_episode(job: FloorJob) -> int:
    """Decode each camera video of one recording in full; encode the kept frames. Returns frames written."""
    import av
    import numpy as np

    video_rows, out_dir, vcodec, pix_fmt, options, fps = job
    time_base = Fraction(1, fps)
    written = 0
    for index, (video_path, row_list) in enumerate(video_rows.items()):
        rows = np.asarray(row_list, dtype=np.int64)
        target = Path(out_dir) / f"video_{index}.mp4"
        target.parent.mkdir(parents=True, exist_ok=True)
        with av.open(video_path) as source, av.open(str(target), "w") as out:
            video = source.streams.video[0]
            video.thread_type = "AUTO"
            stream: Any = None
            j = 0
            for k, frame in enumerate(source.decode(video)):
                if stream is None:
                    stream = out.add_stream(vcodec, rate=fps, options=options)
                    stream.pix_fmt = pix_fmt
                    stream.width, stream.height = frame.width, frame.height
                    stream.codec_context.time_base = time_base
                if j < len(rows) and rows[j] == k:
                    picture = frame if frame.format.name == pix_fmt else frame.reformat(format=pix_fmt)
                    while j < len(rows) and rows[j] == k:
                        picture.pts, picture.time_base = j, time_base
                        out.mux(stream.encode(picture))
                        j += 1
            if stream is not None:
                out.mux(stream.encode(None))
        written += j
    return written


def _processes(workers: int, recordings: int) -> int:
    """Worker processes tdex uses for ``workers`` (0 = one per core) and that many recordings."""
    return min(workers or os.cpu_count() or 1, recordings)


def codec_settings(processes: int, profile: str) -> dict[str, Any]:
    """tdex's encoder settings of a profile for ``processes`` workers (cores // workers encoder threads).

    Computed in the parent and handed to the floor child, so the floor does not import LeRobot (and torch).
    """
    encoder = video_profile(profile).lerobot_encoder()
    threads = max(1, (os.cpu_count() or 1) // processes)
    return {
        "vcodec": encoder.vcodec,
        "pix_fmt": encoder.pix_fmt,
        "options": encoder.get_codec_options(threads, as_strings=True),
        "profile": profile,
    }


def run_floor(raw: Path, dest: Path, workers: int, codec: dict[str, Any]) -> dict[str, Any]:
    """Decode + encode only, in plain PyAV, with as many processes as tdex uses."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from tdex_data.contract import CAMERA_VIDEO_FILE, camera_stream_name

    plans, cameras, fps = _plans(raw)  # before the clock: planning is not what the floor measures
    processes = _processes(workers, len(plans))
    jobs: list[FloorJob] = [
        (
            {
                str(Path(plan.recording) / CAMERA_VIDEO_FILE.format(camera=c)): plan.rows[
                    camera_stream_name(c)
                ].tolist()
                for c in cameras
            },
            str(dest / f"episode_{i:06d}"),
            codec["vcodec"],
            codec["pix_fmt"],
            codec["options"],
            fps,
        )
        for i, plan in enumerate(plans)
    ]
    started = time.perf_counter()
    if processes > 1:
        with ProcessPoolExecutor(processes, mp_context=multiprocessing.get_context("spawn")) as pool:
            written = sum(pool.map(_floor_episode, jobs))
    else:
        written = sum(_floor_episode(job) for job in jobs)
    wall = time.perf_counter() - started
    steps = sum(p.num_steps for p in plans)
    if written != steps * len(cameras):
        raise RuntimeError(f"floor wrote {written} frames, expected {steps * len(cameras)}")
    return {"wall_s": wall, "steps": steps, "seconds": sum(p.span.seconds for p in plans), "episodes": len(plans)}


def child_main(args: argparse.Namespace) -> None:
    """Entry point of one variant in a child process: run it, write the JSON result."""
    import resource

    raw, dest = Path(args.raw), Path(args.dest)
    if args.variant == "tdex":
        result = run_tdex(raw, dest, args.workers, json.loads(args.codec)["profile"])
    elif args.variant == "naive":
        result = run_naive(raw, dest)
    else:
        result = run_floor(raw, dest, args.workers, json.loads(args.codec))
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    result["max_process_rss_mb"] = max(own, children) / 1024  # ru_maxrss is in KiB on Linux
    Path(args.result).write_text(json.dumps(result))


# =============================================================================================
# Parent: running children, measuring memory
# =============================================================================================


def _tree_rss(process: Any) -> int:
    """Summed RSS (bytes) of ``process`` and all its descendants; vanished processes count 0."""
    import psutil

    total = 0
    try:
        members = [process, *process.children(recursive=True)]
    except psutil.Error:
        return 0
    for member in members:
        with contextlib.suppress(psutil.Error):
            total += member.memory_info().rss
    return total


def run_variant(variant: str, raw: Path, dest: Path, workers: int, label: str, codec: dict[str, Any]) -> RunResult:
    """Run one variant in a child process, sampling its process tree's RSS every 50 ms.

    The child's output goes to ``<dest>.log`` (LeRobot prints progress bars and muxer notes).
    """
    import psutil

    if dest.exists():
        shutil.rmtree(dest)
    dest.parent.mkdir(parents=True, exist_ok=True)
    result_file = dest.parent / f".{dest.name}.result.json"
    result_file.unlink(missing_ok=True)
    command = [sys.executable, str(Path(__file__).resolve()), "--variant", variant]
    command += ["--raw", str(raw), "--dest", str(dest), "--workers", str(workers), "--result", str(result_file)]
    command += ["--codec", json.dumps(codec)]
    log = dest.parent / f"{dest.name}.log"
    print(f"  {label} ...", end="", flush=True)
    with log.open("w") as log_file:
        started = time.perf_counter()
        child = subprocess.Popen(command, cwd=REPO_ROOT, stdout=log_file, stderr=subprocess.STDOUT)
        process = psutil.Process(child.pid)
        peak = 0
        while child.poll() is None:
            peak = max(peak, _tree_rss(process))
            time.sleep(SAMPLE_INTERVAL_S)
        process_s = time.perf_counter() - started
    if child.returncode != 0:
        tail = "".join(log.read_text().splitlines(keepends=True)[-20:])
        raise RuntimeError(f"variant {variant} failed with exit status {child.returncode}; end of {log}:\n{tail}")
    data = json.loads(result_file.read_text())
    result_file.unlink()
    run = RunResult(variant=variant, process_s=process_s, peak_tree_rss_mb=peak / MB, **data)
    print(f" {run.wall_s:.1f} s, {run.steps} steps, peak {run.peak_tree_rss_mb:.0f} MB", flush=True)
    return run


# =============================================================================================
# Report
# =============================================================================================


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def environment() -> dict[str, Any]:
    """Where the numbers come from."""
    import av
    import lerobot

    return {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "lerobot": getattr(lerobot, "__version__", "?"),
        "av": av.__version__,
        "ffmpeg": ".".join(str(v) for v in av.library_versions.get("libavcodec", ())),
    }


def _ratio(a: Summary | None, b: Summary | None) -> float | None:
    return a.wall_s / b.wall_s if a is not None and b is not None else None


def render(env: dict[str, Any], params: dict[str, Any], rows: list[Summary], ratios: dict[str, Any]) -> str:
    """The Markdown report."""
    codecs = "; ".join(
        f"{name}: {c['vcodec']} {c['pix_fmt']} " + " ".join(f"{k}={v}" for k, v in c["options"].items())
        for name, c in params["codecs"].items()
    )
    lines = [
        "# Ingestion benchmark",
        "",
        f"{env['date']} · {env['cpu']} · {env['cores']} cores · Python {env['python']} · "
        f"lerobot {env['lerobot']} · av {env['av']} (libavcodec {env['ffmpeg']})",
        "",
        f"Data: {params['recordings']} synthetic play recordings x {params['seconds_per_recording']:g} s "
        f"({params['minutes']:g} min), {CAMERAS} cameras {WIDTH}x{HEIGHT} XVID 30 fps; combined rule 1 cm, fps 10; "
        f"workers {params['workers']}; repeats {params['repeats']} (median wall, largest peak).",
        "",
        f"Video profiles: {codecs}; the naive script uses LeRobot's defaults (av1).",
        "",
        "| variant | steps | recorded s | wall s | steps/s | x real time | peak RSS MB (tree) | process s |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for s in rows:
        lines.append(
            f"| {s.label} | {s.steps} | {s.seconds:.1f} | {s.wall_s:.1f} | {s.steps_per_s:.1f} | {s.realtime:.1f} | "
            f"{s.peak_mb:.0f} | {s.process_s:.1f} |"
        )
    lines.append("")
    for name in params["codecs"]:
        r = ratios[name]
        lines.append(
            f"- {name}: tdex / floor wall {_fmt(r['tdex_over_floor'])} (target <= {FLOOR_TARGET}); "
            f"naive / tdex {_fmt(r['naive_over_tdex'])}; tdex {r['tdex_realtime']:.1f}x real time "
            f"({'meets' if r['tdex_realtime'] >= REALTIME_TARGET else 'misses'} the {REALTIME_TARGET:g}x target)"
        )
    length = params["seconds_per_recording"]
    lines.append(
        f"- tdex peak RSS, 1 recording of {length / 4:g} s vs {length:g} s: "
        f"{ratios['memory_short_mb']:.0f} MB vs {ratios['memory_long_mb']:.0f} MB (ratio {ratios['memory_ratio']:.2f})"
    )
    lines += [
        "",
        "wall s: the work inside the child process (imports excluded); process s: the child's whole life. "
        "Peak RSS: the largest sum of RSS over the child and its worker processes, sampled every 50 ms "
        "(pages shared between processes count once in each).",
        "",
        f"Benchmark wall time: {params['benchmark_wall_s']:.0f} s "
        f"(synthesis of the raw sets: {params['synthesis_s']:.0f} s; 0 when cached).",
    ]
    return "\n".join(lines) + "\n"


def _fmt(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.2f}"


# =============================================================================================
# Main
# =============================================================================================


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        description="Benchmark tdex ingestion against a naive LeRobot script and a PyAV decode+encode floor.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--minutes", type=float, default=10.0, help="total minutes of synthetic play to ingest")
    parser.add_argument("--recordings", type=int, default=4, help="number of recordings the minutes are split into")
    parser.add_argument("--workers", type=int, default=2, help="worker processes for tdex and the floor (0 = per core)")
    parser.add_argument("--repeats", type=int, default=1, help="runs per variant; the table shows the median wall")
    parser.add_argument("--skip-naive", action="store_true", help="leave out the naive LeRobot script (~33 steps/s)")
    parser.add_argument(
        "--profiles",
        type=lambda text: text.split(","),
        default=list(PROFILES),
        help="video profiles for tdex and the floor: h264 (tdex default), av1 (LeRobot default)",
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output folder (datasets, results.md/json)")
    parser.add_argument("--cache", type=Path, default=DEFAULT_CACHE, help="folder of cached synthetic raw sets")
    internal = parser.add_argument_group("internal", "used by the script itself to run one variant in a child process")
    internal.add_argument("--variant", choices=VARIANTS, help="run only this variant and write its result")
    internal.add_argument("--raw", help="raw root of the variant")
    internal.add_argument("--dest", help="output folder of the variant")
    internal.add_argument("--result", help="JSON file the variant's result is written to")
    internal.add_argument("--codec", default="{}", help="JSON encoder settings of the floor variant")
    args = parser.parse_args(argv)
    if not args.profiles or any(p not in PROFILES for p in args.profiles):
        parser.error(f"--profiles must be a comma-separated subset of {','.join(PROFILES)}")
    if args.minutes <= 0 or args.recordings < 1 or args.repeats < 1 or args.workers < 0:
        parser.error("--minutes must be > 0, --recordings and --repeats >= 1, --workers >= 0")
    return args


def _repeat(variant: str, raw: Path, dest: Path, args: argparse.Namespace, label: str, codec: dict) -> Summary:
    summary = Summary(label)
    for _ in range(args.repeats):
        summary.runs.append(run_variant(variant, raw, dest, args.workers, label, codec))
    return summary


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    out: Path = args.out.resolve()
    os.environ["HF_HOME"] = str(out / "hf")  # inherited by the children, before they import lerobot
    os.environ["HF_LEROBOT_HOME"] = str(out / "hf" / "lerobot")
    if args.variant is not None:
        child_main(args)
        return

    started = time.perf_counter()
    seconds = args.minutes * 60 / args.recordings
    cache: Path = args.cache.resolve()
    (raw, synth_main), (raw_long, synth_long), (raw_short, synth_short) = (
        raw_set(cache, args.recordings, seconds),
        raw_set(cache, 1, seconds),
        raw_set(cache, 1, seconds / 4),
    )

    from tdex_data.raw_format import find_recordings

    processes = _processes(args.workers, len(find_recordings(raw)))
    codecs = {name: codec_settings(processes, name) for name in args.profiles}
    print(f"benchmarking on {raw}", flush=True)
    rows: list[Summary] = []
    ratios: dict[str, Any] = {}
    naive = (
        None
        if args.skip_naive
        else _repeat("naive", raw, out / "naive", args, "naive LeRobot script", codecs[args.profiles[0]])
    )
    for name, codec in codecs.items():
        tdex = _repeat("tdex", raw, out / f"tdex_{name}", args, f"tdex ({name})", codec)
        floor = _repeat("floor", raw, out / f"floor_{name}", args, f"floor ({name}, PyAV decode+encode)", codec)
        for other in (floor, naive):
            if other is not None and other.steps != tdex.steps:
                raise RuntimeError(f"{other.label} kept {other.steps} steps, tdex {tdex.steps}")
        rows += [tdex, floor]
        ratios[name] = {
            "tdex_over_floor": _ratio(tdex, floor),
            "naive_over_tdex": _ratio(naive, tdex),
            "tdex_realtime": tdex.realtime,
            "tdex_meets_floor_target": (_ratio(tdex, floor) or 0.0) <= FLOOR_TARGET,
            "tdex_meets_realtime_target": tdex.realtime >= REALTIME_TARGET,
        }
    if naive is not None:
        rows.append(naive)
    print("memory against recording length", flush=True)
    first = codecs[args.profiles[0]]
    short = Summary(
        f"tdex ({args.profiles[0]}), 1 x {seconds / 4:g} s",
        [run_variant("tdex", raw_short, out / "tdex_short", args.workers, "short", first)],
    )
    long = Summary(
        f"tdex ({args.profiles[0]}), 1 x {seconds:g} s",
        [run_variant("tdex", raw_long, out / "tdex_long", args.workers, "long", first)],
    )
    rows += [short, long]
    ratios |= {
        "memory_short_mb": short.peak_mb,
        "memory_long_mb": long.peak_mb,
        "memory_ratio": long.peak_mb / short.peak_mb,
    }
    params = {
        "minutes": args.minutes,
        "recordings": args.recordings,
        "seconds_per_recording": seconds,
        "workers": args.workers,
        "repeats": args.repeats,
        "skip_naive": args.skip_naive,
        "raw": str(raw),
        "codecs": codecs,
        "benchmark_wall_s": time.perf_counter() - started,
        "synthesis_s": synth_main + synth_long + synth_short,  # 0 when every raw set came from the cache
    }
    env = environment()
    text = render(env, params, rows, ratios)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.md").write_text(text)
    payload = {"environment": env, "parameters": params, "ratios": ratios, "variants": [s.as_dict() for s in rows]}
    (out / "results.json").write_text(json.dumps(payload, indent=2) + "\n")
    print()
    print(text, end="")
    print(f"\nwritten to {out / 'results.md'} and {out / 'results.json'}")


if __name__ == "__main__":
    main()
