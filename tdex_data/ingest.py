"""Ingestion: a folder of raw recordings -> one LeRobot v3.0 dataset, one episode per recording.

The main process plans each recording's steps (`steps.plan_steps`: timestamps, FK,
subsampling), hands the plan to a worker process that reads the raw rows and streams the
camera frames into episode videos (`episode.build_episode`), and appends finished episodes in
order (`lerobot_writer`). Everything is written in a staging folder beside the output and moved
into place only when complete; on any error the staging folder is removed and an existing
dataset is left untouched.
"""

from __future__ import annotations

import multiprocessing
import os
import queue
import shutil
import tempfile
import time
from collections.abc import Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from tqdm import tqdm

from tdex_data.alignment import AlignMode
from tdex_data.config import IngestConfig, ResolvedIngestConfig
from tdex_data.contract import (
    CAMERA_VIDEO_FILE,
    TACTILE_STREAM,
    TDEX_META_FILE,
    camera_stream_name,
    dataset_features,
)
from tdex_data.episode import BuiltEpisode, CameraJob, build_episode
from tdex_data.errors import ConfigError, RawFormatError
from tdex_data.ingest_meta import tool_versions, write_ingest_meta
from tdex_data.raw_format import RawRecording, find_recordings
from tdex_data.steps import StepPlan, plan_steps
from tdex_data.subsample import Rule
from tdex_data.video import VideoSettings

STAGING_PREFIX = ".tdex-staging-"  # staging folders are hidden siblings of the output root
STATS_SAMPLE_TARGET = 150  # LeRobot downsamples frames to ~150 px before image stats
STATS_SAMPLE_THRESHOLD = 300  # ... when their larger side is at least this many pixels
PROGRESS_POLL_S = 0.2  # how often the main process refreshes the progress bar while waiting


@dataclass
class EpisodeSummary:
    """What one recording became."""

    episode_index: int
    recording: str  # folder name
    seconds: float  # length of the common span
    tactile_samples: int  # rows in the raw tactile stream
    candidates: int
    steps: int
    lags: dict[str, dict[str, float]]


@dataclass
class IngestReport:
    """The result of `ingest`: where the dataset is and how the recordings were reduced."""

    root: Path
    repo_id: str
    settings: dict[str, Any]
    episodes: list[EpisodeSummary] = field(default_factory=list)
    wall_seconds: float = 0.0

    @property
    def steps(self) -> int:
        return sum(e.steps for e in self.episodes)

    @property
    def tactile_samples(self) -> int:
        return sum(e.tactile_samples for e in self.episodes)

    @property
    def seconds(self) -> float:
        return sum(e.seconds for e in self.episodes)

    def max_lags(self) -> dict[str, dict[str, float]]:
        """Per stream, the largest lag and the largest per-episode p99 lag over the episodes (ms)."""
        out: dict[str, dict[str, float]] = {}
        for episode in self.episodes:
            for stream, lag in episode.lags.items():
                worst = out.setdefault(stream, {"max_ms": 0.0, "worst_episode_p99_ms": 0.0})
                worst["max_ms"] = max(worst["max_ms"], lag["max_ms"])
                worst["worst_episode_p99_ms"] = max(worst["worst_episode_p99_ms"], lag["p99_ms"])
        return out

    def format(self) -> str:
        """A human-readable summary, as `tdex ingest` prints it."""
        s = self.settings
        rule = s["rule"] if s["rule"] == "none" else f"{s['rule']} {s['threshold_cm']:g} cm"
        lines = [
            f"dataset   {self.root}  ({self.repo_id}, {s['kind']}, rule {rule}, fps {s['fps']})",
            f"episodes  {len(self.episodes)} from {self.seconds / 60:.1f} min of recordings",
            f"frames    {self.tactile_samples} tactile samples -> {self.steps} steps "
            f"({100 * self.steps / max(1, self.tactile_samples):.1f} %)",
            "lag (ms)  "
            + ", ".join(
                f"{k} max {v['max_ms']:.1f} p99 {v['worst_episode_p99_ms']:.1f}" for k, v in self.max_lags().items()
            )
            + "  (p99: worst episode)",
        ]
        if self.wall_seconds:
            lines.append(f"time      {self.wall_seconds:.1f} s ({self.seconds / self.wall_seconds:.1f}x real time)")
        return "\n".join(lines)


# -- worker side ---------------------------------------------------------------------------
_progress_queue: Any = None  # set in each worker by _init_worker


def _init_worker(progress_queue: Any) -> None:
    global _progress_queue
    _progress_queue = progress_queue


def _build_in_worker(plan: StepPlan, jobs: list[CameraJob], settings: VideoSettings | None) -> BuiltEpisode:
    return build_episode(plan, jobs, settings, on_progress=_progress_queue.put if _progress_queue else None)


# -- main side -----------------------------------------------------------------------------
def _stats_stride(height: int, width: int) -> int:
    """Pixel stride LeRobot's image stats use (``compute_stats.auto_downsample_height_width``)."""
    if max(height, width) < STATS_SAMPLE_THRESHOLD:
        return 1
    return int(max(height, width) / STATS_SAMPLE_TARGET)


def _video_settings(config: ResolvedIngestConfig, encoder: Any, workers: int) -> VideoSettings:
    threads = max(1, (os.cpu_count() or 1) // workers)
    return VideoSettings(
        vcodec=encoder.vcodec,
        pix_fmt=encoder.pix_fmt,
        options=encoder.get_codec_options(threads, as_strings=True),
        fps=config.fps,
    )


def _check_output(config: ResolvedIngestConfig) -> None:
    out = config.output_root.resolve()
    raw = config.raw_root.resolve()
    if out == raw or raw in out.parents or out in raw.parents:
        raise ConfigError(
            f"--output-root {config.output_root} must not contain or lie inside --raw-root {config.raw_root}"
        )
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{config.output_root}: exists and is not a directory")
    if not out.exists() or not any(out.iterdir()):
        return
    if not config.overwrite:
        raise ConfigError(f"{config.output_root}: already exists; pass --overwrite to replace it")
    if not (out / "meta" / "info.json").is_file() or not (out / TDEX_META_FILE).is_file():
        raise ConfigError(
            f"{config.output_root}: is not a dataset written by tdex ingest; --overwrite only replaces those"
        )


def _plans(recordings: list[RawRecording], cameras: list[int], config: ResolvedIngestConfig) -> Iterator[StepPlan]:
    rule: Rule = config.rule  # type: ignore[assignment]
    align: AlignMode = config.align  # type: ignore[assignment]
    for recording in recordings:
        yield plan_steps(
            recording,
            cameras,
            rule,
            config.threshold_m,
            align=align,
            max_lag_ms=None if config.allow_lag else config.max_lag_ms,
        )


def _camera_jobs(plan: StepPlan, cameras: list[int], work: Path, episode_index: int) -> list[CameraJob]:
    from lerobot.datasets.compute_stats import sample_indices

    jobs = []
    for camera in cameras:
        height, width = plan.camera_sizes[camera]
        jobs.append(
            CameraJob(
                camera=camera,
                path=work / f"{camera_stream_name(camera)}_episode_{episode_index:06d}.mp4",
                sample_positions=sample_indices(plan.num_steps),
                sample_stride=_stats_stride(height, width),
            )
        )
    return jobs


def _episode_summary(index: int, plan: StepPlan) -> EpisodeSummary:
    return EpisodeSummary(
        episode_index=index,
        recording=Path(plan.recording).name,
        seconds=plan.span.seconds,
        tactile_samples=plan.source_rows[TACTILE_STREAM.name],
        candidates=plan.candidates,
        steps=plan.num_steps,
        lags={name: lag.as_dict() for name, lag in plan.lags.items()},
    )


def _recording_meta(
    summary: EpisodeSummary, plan: StepPlan, built: BuiltEpisode, digests: dict[str, str], raw_root: Path
) -> dict[str, Any]:
    return {
        "episode_index": summary.episode_index,
        "folder": summary.recording,
        "path": os.path.relpath(plan.recording, raw_root),  # lexical: a symlinked folder keeps its name
        "files_sha256": built.file_digests,
        "source_rows": plan.source_rows,
        "span": {"start": plan.span.start, "end": plan.span.end, "seconds": plan.span.seconds},
        "candidates": plan.candidates,
        "steps": plan.num_steps,
        "lags_ms": summary.lags,
        "column_sha256": digests,  # every stored column, as written
    }


def _replace_output(staged: Path, output: Path, staging: Path) -> None:
    """Put ``staged`` at ``output`` (same filesystem: each rename is atomic); an old one is restored on failure."""
    replaced = staging / "replaced"
    if output.exists():
        output.rename(replaced)
    try:
        staged.rename(output)
    except OSError:
        if replaced.exists():
            replaced.rename(output)
        raise


class _Ingestion:
    """The state of one ingestion run: the worker pool, the episodes in flight and the writer."""

    def __init__(self, cfg: ResolvedIngestConfig, recordings: list[RawRecording], staging: Path, progress: bool):
        self.cfg = cfg
        self.recordings = recordings
        self.cameras = sorted(cfg.cameras if cfg.cameras is not None else recordings[0].cameras())
        self.workers = min(cfg.workers or os.cpu_count() or 1, len(recordings))
        self.encoder = cfg.video.lerobot_encoder()
        self.settings = _video_settings(cfg, self.encoder, self.workers) if self.cameras else None
        self.work, self.staged = staging / "work", staging / "dataset"
        self.work.mkdir()
        self.report = IngestReport(root=cfg.output_root, repo_id=cfg.repo_id, settings=cfg.as_dict())
        self.recording_meta: list[dict[str, Any]] = []
        self.writer: Any = None  # LeRobotEpisodeWriter, created when the frame size is known
        self.camera_sizes: dict[int, tuple[int, int]] = {}  # (height, width), fixed by the first recording
        self.in_flight: list[tuple[StepPlan, Future[BuiltEpisode] | None, list[CameraJob]]] = []
        context = multiprocessing.get_context("spawn")  # workers import only numpy, h5py and av
        self.progress_queue = context.Queue() if self.workers > 1 else None
        self.pool = (
            ProcessPoolExecutor(
                self.workers, mp_context=context, initializer=_init_worker, initargs=(self.progress_queue,)
            )
            if self.workers > 1
            else None
        )
        self.bar = tqdm(total=0, unit="frame", desc="ingest", disable=not progress, dynamic_ncols=True)

    def run(self) -> None:
        for index, plan in enumerate(_plans(self.recordings, self.cameras, self.cfg)):
            self._submit(plan, index)
            if len(self.in_flight) > self.workers:  # keep every worker busy, hold few results
                self._write_next()
        while self.in_flight:
            self._write_next()
        self.writer.finalize()

    def close(self, failed: bool) -> None:
        self.bar.close()
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
        if failed and self.writer is not None:
            self.writer.abort()
        self.writer = None

    def _submit(self, plan: StepPlan, index: int) -> None:
        for camera, size in plan.camera_sizes.items():
            known = self.camera_sizes.setdefault(camera, size)
            if size != known:
                raise RawFormatError(
                    plan.recording,
                    CAMERA_VIDEO_FILE.format(camera=camera),
                    f"frames are {size[1]}x{size[0]} but the dataset's are {known[1]}x{known[0]}",
                )
        self.bar.total += sum(plan.source_rows[camera_stream_name(c)] for c in self.cameras) or plan.num_steps
        self.bar.refresh()
        jobs = _camera_jobs(plan, self.cameras, self.work, index)
        future = self.pool.submit(_build_in_worker, plan, jobs, self.settings) if self.pool is not None else None
        self.in_flight.append((plan, future, jobs))

    def _result(self, plan: StepPlan, future: Future[BuiltEpisode] | None, jobs: list[CameraJob]) -> BuiltEpisode:
        if future is None:
            return build_episode(plan, jobs, self.settings, on_progress=self.bar.update)
        while True:
            try:
                result = future.result(timeout=PROGRESS_POLL_S)
            except TimeoutError:
                self._drain_progress()
                continue
            self._drain_progress()
            return result

    def _drain_progress(self) -> None:
        while self.progress_queue is not None:
            try:
                self.bar.update(self.progress_queue.get_nowait())
            except queue.Empty:
                return

    def _write_next(self) -> None:
        from tdex_data.lerobot_writer import LeRobotEpisodeWriter

        plan, future, jobs = self.in_flight.pop(0)
        built = self._result(plan, future, jobs)
        if self.writer is None:
            features = dataset_features(self.camera_sizes)
            self.writer = LeRobotEpisodeWriter(self.staged, self.cfg.repo_id, self.cfg.fps, features, self.encoder)
        index, digests = self.writer.add_episode(built, self.cfg.task)
        summary = _episode_summary(index, plan)
        self.report.episodes.append(summary)
        self.recording_meta.append(_recording_meta(summary, plan, built, digests, self.cfg.raw_root))
        self.bar.set_postfix(episodes=len(self.report.episodes), steps=self.report.steps)
        if not self.cameras:
            self.bar.update(plan.num_steps)

    def write_meta(self) -> None:
        report = self.report
        write_ingest_meta(
            self.staged,
            {
                "created": datetime.now(UTC).isoformat(timespec="seconds"),
                "versions": tool_versions(),
                "settings": self.cfg.as_dict(),
                "video_encoder": {
                    "vcodec": self.encoder.vcodec,
                    "pix_fmt": self.encoder.pix_fmt,
                    "options": self.encoder.get_codec_options(),
                },
                "cameras": self.cameras,
                "raw_root": str(self.cfg.raw_root.resolve()),
                "recordings": self.recording_meta,
                "totals": {
                    "recordings": len(report.episodes),
                    "seconds": report.seconds,
                    "tactile_samples": report.tactile_samples,
                    "candidates": sum(e.candidates for e in report.episodes),
                    "steps": report.steps,
                    "lags_ms": report.max_lags(),
                },
            },
        )


def ingest(config: IngestConfig | ResolvedIngestConfig, progress: bool = True) -> IngestReport:
    """Ingest ``config.raw_root`` into a LeRobot v3.0 dataset at ``config.output_root``.

    Raises `RawFormatError`, `AlignmentError` or `ConfigError` (all `TdexError`) with a
    one-line message naming the recording and file. Nothing is left behind on failure and an
    existing dataset is replaced only with ``overwrite``, after the new one is complete.
    """
    started = time.perf_counter()
    cfg = config.resolve() if isinstance(config, IngestConfig) else config
    recordings = [RawRecording(path) for path in find_recordings(cfg.raw_root)]
    _check_output(cfg)
    cfg.output_root.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX + cfg.output_root.name + "-", dir=cfg.output_root.parent))
    run: _Ingestion | None = None
    failed = True
    try:
        run = _Ingestion(cfg, recordings, staging, progress)
        run.run()
        run.report.wall_seconds = time.perf_counter() - started
        run.write_meta()
        _replace_output(run.staged, cfg.output_root, staging)
        failed = False
        return run.report
    finally:
        if run is not None:
            run.close(failed)
        shutil.rmtree(staging, ignore_errors=True)
