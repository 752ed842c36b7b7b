"""Typed options of the ingestion stage, and the per-kind defaults read from ``datasets/``.

`IngestConfig` is what `tdex ingest` parses and what `tdex_data.ingest` takes. Options left
unset (``None``) come from the descriptor of the dataset kind (``datasets/<kind>.json``);
`IngestConfig.resolve` fills them in and checks every value.
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tdex_data.alignment import ALIGN_MODES
from tdex_data.contract import DATASET_KINDS
from tdex_data.errors import ConfigError
from tdex_data.subsample import RULES

DESCRIPTORS_DIR = Path(__file__).resolve().parent.parent / "datasets"  # per-kind defaults (data, not code)


def descriptor(kind: str) -> dict[str, Any]:
    """The descriptor of a dataset kind, e.g. ``datasets/play.json``."""
    if kind not in DATASET_KINDS:
        raise ConfigError(f"--kind must be one of {', '.join(DATASET_KINDS)}, got {kind!r}")
    path = DESCRIPTORS_DIR / f"{kind}.json"
    try:
        return dict(json.loads(path.read_text()))
    except (OSError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read dataset descriptor ({exc})") from exc


def parse_cameras(value: str | list[int] | None) -> list[int] | None:
    """``"0,1"`` -> ``[0, 1]``; ``"none"`` or ``""`` -> ``[]``; ``None`` -> every camera found."""
    if value is None or isinstance(value, list):
        return value
    text = value.strip().lower()
    if text in ("", "none"):
        return []
    try:
        cameras = [int(part) for part in text.split(",")]
    except ValueError as exc:
        raise ConfigError(f"--cameras must be a comma-separated list of camera numbers, got {value!r}") from exc
    if len(set(cameras)) != len(cameras) or any(c < 0 for c in cameras):
        raise ConfigError(f"--cameras must list distinct non-negative numbers, got {value!r}")
    return cameras


@dataclass
class VideoConfig:
    """How camera frames are encoded.

    The default is H.264 (libx264, preset veryfast, crf 23, keyframe every 2 frames), not
    LeRobot 0.6's AV1 default (libsvtav1 preset 12, crf 30): on 2 cores it encodes 640x480
    about 6x faster (3.3 vs 20 ms per frame on one thread) at equal or better fidelity
    (worst-frame PSNR 44.5 vs 43.0 dB on synthetic footage) for ~1.2x the bytes, and LeRobot
    decodes both. ``--video.vcodec=libsvtav1 --video.crf=30 --video.preset=12`` gives LeRobot's.
    """

    # codec name as LeRobot spells it: h264, libsvtav1, hevc or libaom-av1
    vcodec: str = field(default="h264", metadata={"help": "video codec (LeRobot names: h264, libsvtav1, ...)"})
    # pixel format of the stored video
    pix_fmt: str = field(default="yuv420p", metadata={"help": "pixel format of the stored video"})
    # constant rate factor: lower is better quality and bigger files
    crf: int = field(default=23, metadata={"help": "constant rate factor (lower = better, bigger)"})
    # keyframe interval in frames; small values keep random access cheap for training
    gop: int = field(default=2, metadata={"help": "keyframe interval (frames)"})
    # encoder speed preset: a name for h264/hevc (veryfast, ...), a number for libsvtav1 (0-13)
    preset: str | None = field(default="veryfast", metadata={"help": "encoder speed preset"})

    def lerobot_encoder(self) -> Any:
        """These settings as LeRobot's `RGBEncoderConfig` (which checks them); `ConfigError` if unusable."""
        from lerobot.configs.video import RGBEncoderConfig

        preset: int | str | None = self.preset
        if isinstance(preset, str) and preset.isdigit():
            preset = int(preset)  # libsvtav1 takes a number
        try:
            return RGBEncoderConfig(vcodec=self.vcodec, pix_fmt=self.pix_fmt, g=self.gop, crf=self.crf, preset=preset)
        except ValueError as exc:
            raise ConfigError(f"--video options are not usable: {exc}") from exc


@dataclass
class IngestConfig:
    """Options of `tdex ingest`. ``None`` means "take the dataset kind's default"."""

    # folder holding one sub-folder per raw recording (Open-Teach layout)
    raw_root: Path = field(metadata={"help": "folder of raw recording folders"})
    # the dataset root to write (holds meta/, data/, videos/)
    output_root: Path = field(metadata={"help": "dataset root to write (meta/, data/, videos/)"})
    # Hub-style id stored in the dataset, e.g. lab/allegro_play
    repo_id: str = field(metadata={"help": "dataset id, USER/NAME"})
    # play or demo: selects the defaults in datasets/<kind>.json
    kind: str = field(default="play", metadata={"help": "dataset kind: play or demo"})
    # spatial subsampling rule: combined, separate or none (every tactile sample)
    rule: str | None = field(default=None, metadata={"help": "combined | separate | none (kind default)"})
    # subsampling threshold in centimetres (play 1, demo 2)
    threshold_cm: float | None = field(default=None, metadata={"help": "subsampling threshold, cm (kind default)"})
    # camera numbers to keep, e.g. "0,1"; unset keeps every camera; "none" keeps none
    cameras: str | None = field(default=None, metadata={"help": "cameras to keep, e.g. 0,1 (all if unset)"})
    # nominal dataset fps (LeRobot stores one); the real time is observation.source_time
    fps: int | None = field(default=None, metadata={"help": "nominal dataset fps (10, or 100 for --rule=none)"})
    # task text of every episode; unset: 'play' for play, the raw root's folder name for demos
    task: str | None = field(default=None, metadata={"help": "task text (kind default)"})
    # processes working on recordings in parallel; 0 means one per core
    workers: int = field(default=0, metadata={"help": "parallel processes (0 = one per core)"})
    # replace an existing dataset at output_root
    overwrite: bool = field(default=False, metadata={"help": "replace an existing dataset"})
    # stream alignment: next (first sample at or after the step, as T-Dex) or nearest
    align: str = field(default="next", metadata={"help": "next | nearest"})
    # refuse a recording whose alignment lag exceeds this many milliseconds in any stream
    max_lag_ms: float = field(default=100.0, metadata={"help": "largest allowed alignment lag, ms"})
    # accept recordings whose lag exceeds max_lag_ms (reported, not refused)
    allow_lag: bool = field(default=False, metadata={"help": "accept lags above --max-lag-ms"})
    # video encoding of the camera streams
    video: VideoConfig = field(default_factory=VideoConfig, metadata={"help": "video encoding"})

    def resolve(self) -> ResolvedIngestConfig:
        """Fill unset options from the kind's descriptor and check every value."""
        desc = descriptor(self.kind)
        rule = self.rule if self.rule is not None else str(desc["rule"])
        if rule not in RULES:
            raise ConfigError(f"--rule must be one of {', '.join(RULES)}, got {rule!r}")
        threshold_cm = float(self.threshold_cm if self.threshold_cm is not None else desc["threshold_cm"])
        if not threshold_cm > 0:
            raise ConfigError(f"--threshold-cm must be positive, got {threshold_cm}")
        default_fps = desc["fps_without_subsampling"] if rule == "none" else desc["fps"]
        fps = int(self.fps if self.fps is not None else default_fps)
        if fps <= 0:
            raise ConfigError(f"--fps must be a positive integer, got {fps}")
        if self.align not in ALIGN_MODES:
            raise ConfigError(f"--align must be one of {', '.join(ALIGN_MODES)}, got {self.align!r}")
        if self.workers < 0:
            raise ConfigError(f"--workers must be >= 0, got {self.workers}")
        if not self.max_lag_ms > 0:
            raise ConfigError(f"--max-lag-ms must be positive, got {self.max_lag_ms}")
        if "/" not in self.repo_id or self.repo_id.startswith("/") or self.repo_id.endswith("/"):
            raise ConfigError(f"--repo-id must look like USER/NAME, got {self.repo_id!r}")
        raw_root = Path(self.raw_root)
        task = self.task if self.task is not None else desc["task"]
        return ResolvedIngestConfig(
            raw_root=raw_root,
            output_root=Path(self.output_root),
            repo_id=self.repo_id,
            kind=self.kind,
            rule=rule,
            threshold_cm=threshold_cm,
            cameras=parse_cameras(self.cameras),
            fps=fps,
            task=str(task) if task is not None else Path(os.path.abspath(raw_root)).name,  # symlinks kept
            workers=self.workers,
            overwrite=self.overwrite,
            align=self.align,
            max_lag_ms=float(self.max_lag_ms),
            allow_lag=self.allow_lag,
            video=dataclasses.replace(self.video),
        )


@dataclass(frozen=True)
class ResolvedIngestConfig:
    """`IngestConfig` with every default filled in; what the ingestion code reads."""

    raw_root: Path
    output_root: Path
    repo_id: str
    kind: str
    rule: str
    threshold_cm: float
    cameras: list[int] | None  # None: every camera of the first recording
    fps: int
    task: str
    workers: int
    overwrite: bool
    align: str
    max_lag_ms: float
    allow_lag: bool
    video: VideoConfig

    @property
    def threshold_m(self) -> float:
        return self.threshold_cm / 100.0

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready settings, as recorded in the dataset's tdex metadata."""
        out = dataclasses.asdict(self)
        out["raw_root"] = str(self.raw_root)
        out["output_root"] = str(self.output_root)
        return out
