"""Re-checking a written dataset: LeRobot loads it, and it still is what was ingested.

`validate` collects every defect it finds instead of stopping at the first:

- files: the data, episode, stats and video files LeRobot needs are all there;
- schema: the features in ``info.json`` are tdex's contract for the recorded cameras;
- lineage: one episode per recorded source folder, episode lengths, ``source_index`` rows in
  range and non-decreasing, ``source_time`` strictly increasing, ``frame_index``/``index``/
  ``timestamp`` consistent with the fps, and every stored column's sha256 equal to the digest
  taken at ingestion (a changed row is caught here);
- stats: ``stats.json`` agrees with min/max/mean/count recomputed from the data, and its
  quantiles are ordered within min..max;
- videos: each episode's slice of each video file holds exactly one frame per step;
- LeRobot: `LeRobotDataset` opens the dataset and decodes the first and last frame of every
  episode.
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import av
import numpy as np
import pyarrow as pa

from tdex_data.contract import SOURCE_INDEX, SOURCE_TIME, camera_key, dataset_features, source_index_names
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import DatasetError
from tdex_data.ingest_meta import column_digest, read_ingest_meta

STATS_SPREAD_RTOL = 1e-4  # stats.json vs recomputed: this fraction of the values' spread ...
STATS_EPS_FACTOR = 64  # ... plus this many float epsilons of the value's magnitude (running float32 means)
QUANTILE_KEYS = ("q01", "q10", "q50", "q90", "q99")
QUANTILE_SLACK = 1e-9  # LeRobot's quantile histograms pad min and max by 1e-10
FRAME_TIME_EPS = 1e-4  # s; LeRobot's default timestamp tolerance
# what malformed metadata or data files raise while being checked
_DEFECTS = (KeyError, IndexError, TypeError, ValueError, OSError, pa.ArrowException, av.FFmpegError, DatasetError)


@dataclass
class ValidationReport:
    """Problems found in a dataset, one line each; empty when the dataset is sound."""

    root: Path
    problems: list[str] = field(default_factory=list)
    checked: list[str] = field(default_factory=list)  # names of the checks that ran

    @property
    def ok(self) -> bool:
        return not self.problems

    def raise_for_problems(self) -> None:
        if self.problems:
            more = f" (and {len(self.problems) - 1} more)" if len(self.problems) > 1 else ""
            raise DatasetError(self.root, self.problems[0] + more)


def _load_json(root: Path, name: str) -> Any:
    path = root / name
    if not path.is_file():
        raise DatasetError(root, f"{name} is missing")
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise DatasetError(root, f"{name} is not valid JSON ({exc})") from exc


def _episodes(root: Path) -> list[dict[str, Any]]:
    import pyarrow.parquet as pq

    files = sorted(root.glob("meta/episodes/*/*.parquet"))
    if not files:
        raise DatasetError(root, "meta/episodes/ holds no parquet file")
    rows: list[dict[str, Any]] = []
    for path in files:
        rows += pq.read_table(path).to_pylist()
    return sorted(rows, key=lambda r: r["episode_index"])


def _video_path(root: Path, info: dict[str, Any], key: str, episode: dict[str, Any]) -> Path:
    return root / info["video_path"].format(
        video_key=key,
        chunk_index=episode[f"videos/{key}/chunk_index"],
        file_index=episode[f"videos/{key}/file_index"],
    )


def _frame_times(path: Path) -> np.ndarray:
    """Presentation times (s) of every packet of a video file's first video stream, sorted."""
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        times = [float(p.pts * p.time_base) for p in container.demux(stream) if p.pts is not None]
    return np.sort(np.asarray(times))


def _check_files(root: Path, info: dict[str, Any], episodes: list[dict[str, Any]], report: ValidationReport) -> None:
    for episode in episodes:
        data = root / info["data_path"].format(
            chunk_index=episode["data/chunk_index"], file_index=episode["data/file_index"]
        )
        if not data.is_file():
            report.problems.append(f"episode {episode['episode_index']}: data file {data.relative_to(root)} is missing")
        for key in _video_keys(info):
            path = _video_path(root, info, key, episode)
            if not path.is_file():
                report.problems.append(
                    f"episode {episode['episode_index']}: video file {path.relative_to(root)} is missing"
                )
    report.checked.append("files")


def _video_keys(info: dict[str, Any]) -> list[str]:
    return [k for k, ft in info["features"].items() if ft["dtype"] == "video"]


def _check_schema(info: dict[str, Any], meta: dict[str, Any], report: ValidationReport) -> None:
    sizes = {}
    for camera in meta["cameras"]:
        shape = info["features"].get(camera_key(camera), {}).get("shape", (0, 0))
        sizes[camera] = (int(shape[0]), int(shape[1]))
    expected = dataset_features(sizes)
    for key, spec in expected.items():
        found = info["features"].get(key)
        if found is None:
            report.problems.append(f"info.json: feature {key} is missing")
            continue
        for attr in ("dtype", "shape", "names"):
            want, got = spec[attr], found.get(attr)
            if attr == "shape":
                want, got = list(want), list(got or [])
            if want != got:
                report.problems.append(f"info.json: feature {key} has {attr} {got}, expected {want}")
    for key in info["features"]:
        if key not in expected and key not in ("timestamp", "frame_index", "episode_index", "index", "task_index"):
            report.problems.append(f"info.json: unexpected feature {key}")
    report.checked.append("schema")


def _check_lineage(
    root: Path, meta: dict[str, Any], episodes: list[dict[str, Any]], report: ValidationReport
) -> dict[str, np.ndarray]:
    recordings = meta["recordings"]
    if len(recordings) != len(episodes):
        report.problems.append(f"{len(episodes)} episodes but {len(recordings)} source recordings in meta")
    keys = list(recordings[0]["column_sha256"]) if recordings else []
    columns = read_columns(root, sorted({*keys, "episode_index", "frame_index", "timestamp", "index"}))
    names = source_index_names(meta["cameras"])
    fps = _load_json(root, "meta/info.json")["fps"]
    for recording, episode in zip(recordings, episodes, strict=False):
        index = episode["episode_index"]
        start, stop = episode["dataset_from_index"], episode["dataset_to_index"]
        where = f"episode {index} ({recording['folder']})"
        if (
            recording["episode_index"] != index
            or recording["steps"] != episode["length"]
            or stop - start != episode["length"]
        ):
            report.problems.append(
                f"{where}: length {episode['length']} but the source recording gave {recording['steps']} steps"
            )
            continue
        if not (columns["episode_index"][start:stop] == index).all():
            report.problems.append(f"{where}: rows {start}..{stop - 1} do not all belong to episode {index}")
            continue
        for key, digest in recording["column_sha256"].items():
            if column_digest(columns[key][start:stop]) != digest:
                report.problems.append(f"{where}: column {key} differs from what was ingested (sha256 mismatch)")
        frame_index = np.arange(stop - start)
        if not (columns["frame_index"][start:stop] == frame_index).all():
            report.problems.append(f"{where}: frame_index is not 0..{stop - start - 1}")
        if not (columns["index"][start:stop] == frame_index + start).all():
            report.problems.append(f"{where}: index is not {start}..{stop - 1}")
        # LeRobot finds the video frame of a step at from_timestamp + timestamp: it must be frame_index / fps
        if not (columns["timestamp"][start:stop] == (frame_index / fps).astype(np.float32)).all():
            report.problems.append(f"{where}: timestamp is not frame_index / fps")
        rows = columns[SOURCE_INDEX][start:stop]
        for k, name in enumerate(names):
            limit = recording["source_rows"][name]
            if rows[:, k].min() < 0 or rows[:, k].max() >= limit:
                report.problems.append(f"{where}: source_index {name} outside 0..{limit - 1}")
            if (np.diff(rows[:, k]) < 0).any():
                report.problems.append(f"{where}: source_index {name} goes backwards")
        if (np.diff(columns[SOURCE_TIME][start:stop]) <= 0).any():
            report.problems.append(f"{where}: source_time is not strictly increasing")
    report.checked.append("lineage")
    return columns


def _check_stats(root: Path, info: dict[str, Any], columns: dict[str, np.ndarray], report: ValidationReport) -> None:
    stats = _load_json(root, "meta/stats.json")
    for key, values in columns.items():
        if key not in stats:
            report.problems.append(f"stats.json: no stats for {key}")
            continue
        data = values.astype(np.float64).reshape(len(values), -1)
        # std is not compared: LeRobot computes it as sqrt(E[x^2] - mean^2), which loses most digits for
        # offset values (for epoch-second source times it is off by several percent)
        expected = {"min": data.min(axis=0), "max": data.max(axis=0), "mean": data.mean(axis=0)}
        # LeRobot accumulates in the column's own precision: allow its rounding, relative to the values' size
        # and spread, nothing more
        spread = expected["max"] - expected["min"]
        precision = np.finfo(np.float64 if values.dtype == np.float64 else np.float32).eps
        for name, want in expected.items():
            found = np.asarray(stats[key][name], dtype=np.float64).reshape(-1)
            tolerance = STATS_SPREAD_RTOL * spread + STATS_EPS_FACTOR * precision * np.abs(want)
            if found.shape != want.shape or (np.abs(found - want) > tolerance).any():
                report.problems.append(f"stats.json: {key} {name} disagrees with the data")
        quantiles = [np.asarray(stats[key][q], dtype=np.float64).reshape(-1) for q in QUANTILE_KEYS]
        bounds = [expected["min"], *quantiles, expected["max"]]
        slack = tolerance + QUANTILE_SLACK
        if any(((high - low) < -slack).any() for low, high in itertools.pairwise(bounds)):
            report.problems.append(f"stats.json: {key} quantiles are not ordered within min..max")
        if int(np.asarray(stats[key]["count"]).reshape(-1)[0]) != len(values):
            report.problems.append(
                f"stats.json: {key} count {stats[key]['count']} but the data has {len(values)} frames"
            )
    for key in _video_keys(info):
        if key not in stats:
            report.problems.append(f"stats.json: no stats for {key}")
    report.checked.append("stats")


def _check_videos(root: Path, info: dict[str, Any], episodes: list[dict[str, Any]], report: ValidationReport) -> None:
    fps = info["fps"]
    cache: dict[Path, np.ndarray] = {}
    for key in _video_keys(info):
        for episode in episodes:
            path = _video_path(root, info, key, episode)
            if not path.is_file():
                continue  # reported by the file check
            if path not in cache:
                try:
                    cache[path] = _frame_times(path)
                except (av.FFmpegError, IndexError) as exc:
                    report.problems.append(f"{path.relative_to(root)}: cannot read video ({exc})")
                    cache[path] = np.zeros(0)
            start = episode[f"videos/{key}/from_timestamp"]
            times = cache[path]
            frames = int(
                (
                    (times >= start - FRAME_TIME_EPS) & (times < episode[f"videos/{key}/to_timestamp"] - FRAME_TIME_EPS)
                ).sum()
            )
            if frames != episode["length"]:
                report.problems.append(
                    f"episode {episode['episode_index']}: {path.relative_to(root)} holds {frames} frames for its "
                    f"{episode['length']} steps"
                )
            expected_last = start + (episode["length"] - 1) / fps
            if frames and not np.isclose(times, expected_last, atol=FRAME_TIME_EPS).any():
                report.problems.append(
                    f"episode {episode['episode_index']}: {key} has no frame at {expected_last:.3f} s"
                )
    report.checked.append("videos")


def _check_lerobot_loads(
    root: Path, info: dict[str, Any], episodes: list[dict[str, Any]], report: ValidationReport
) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    meta = read_ingest_meta(root)
    try:
        dataset = LeRobotDataset(meta["settings"]["repo_id"], root=root)
        for episode in episodes:
            for index in {episode["dataset_from_index"], episode["dataset_to_index"] - 1}:
                dataset[index]
    except Exception as exc:  # whatever LeRobot raises is a defect to report, not to crash on
        report.problems.append(f"LeRobotDataset cannot load it: {type(exc).__name__}: {exc}".splitlines()[0])
    report.checked.append("lerobot")


def validate(root: Path | str) -> ValidationReport:
    """Check a dataset written by `tdex ingest`; see the module docstring for what is checked."""
    root = Path(root)
    report = ValidationReport(root=root)
    if not root.is_dir():
        raise DatasetError(root, "dataset root does not exist")
    info = _load_json(root, "meta/info.json")
    meta = read_ingest_meta(root)
    try:
        episodes = _episodes(root)
    except _DEFECTS as exc:
        raise DatasetError(root, f"meta/episodes cannot be read ({type(exc).__name__}: {exc})") from exc
    if info.get("total_episodes") != len(episodes):
        report.problems.append(
            f"info.json counts {info.get('total_episodes')} episodes, meta/episodes holds {len(episodes)}"
        )
    checks: list[tuple[str, Callable[[], object]]] = [
        ("files", lambda: _check_files(root, info, episodes, report)),
        ("schema", lambda: _check_schema(info, meta, report)),
        ("lineage", lambda: columns.update(_check_lineage(root, meta, episodes, report))),
        ("stats", lambda: _check_stats(root, info, columns, report)),
        ("videos", lambda: _check_videos(root, info, episodes, report)),
    ]
    columns: dict[str, np.ndarray] = {}
    for name, check in checks:
        try:
            check()
        except _DEFECTS as exc:  # a malformed file is a defect to report, not a crash
            report.problems.append(f"{name} check failed: {type(exc).__name__}: {exc}".splitlines()[0])
    if report.ok:  # LeRobot would try the Hub for missing files; only load a complete dataset
        _check_lerobot_loads(root, info, episodes, report)
    return report
