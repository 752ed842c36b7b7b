"""A readable description of a tdex dataset: what `tdex info` prints."""

from __future__ import annotations

import json
from pathlib import Path

from tdex_data.errors import DatasetError
from tdex_data.ingest_meta import read_ingest_meta


def describe(root: Path | str) -> str:
    """Episodes, frames, features, source recordings and ingestion settings of a dataset."""
    root = Path(root)
    info_path = root / "meta" / "info.json"
    if not info_path.is_file():
        raise DatasetError(root, "meta/info.json is missing (not a LeRobot dataset?)")
    info = json.loads(info_path.read_text())
    meta = read_ingest_meta(root)
    settings = meta["settings"]
    totals = meta["totals"]
    rule = settings["rule"] if settings["rule"] == "none" else f"{settings['rule']} {settings['threshold_cm']:g} cm"
    lines = [
        f"dataset     {root}",
        f"repo id     {settings['repo_id']}   kind {settings['kind']}   task {settings['task']!r}",
        f"format      LeRobot {info['codebase_version']}, fps {info['fps']} "
        "(nominal; the real time is observation.source_time)",
        f"episodes    {info['total_episodes']}   frames {info['total_frames']}",
        f"reduction   {totals['tactile_samples']} tactile samples over {totals['seconds'] / 60:.1f} min -> "
        f"{totals['steps']} steps ({100 * totals['steps'] / max(1, totals['tactile_samples']):.1f} %)",
        f"settings    rule {rule}, align {settings['align']}, max lag {settings['max_lag_ms']:g} ms, "
        f"cameras {meta['cameras']}",
        f"video       {meta['video_encoder']['vcodec']} {meta['video_encoder']['pix_fmt']} "
        + " ".join(f"{k}={v}" for k, v in meta["video_encoder"]["options"].items()),
        "versions    " + ", ".join(f"{k} {v}" for k, v in meta["versions"].items()),
        f"created     {meta['created']} from {meta['raw_root']}",
        "",
        "features",
    ]
    for key, ft in info["features"].items():
        lines.append(f"  {key:<32} {ft['dtype']:<8} {tuple(ft['shape'])}")
    lines += ["", "episodes (source recording, steps, seconds, worst lag)"]
    for rec in meta["recordings"]:
        worst = max(rec["lags_ms"].items(), key=lambda kv: kv[1]["max_ms"])
        lines.append(
            f"  {rec['episode_index']:>4}  {rec['path']:<28} {rec['steps']:>7} steps  "
            f"{rec['span']['seconds']:>8.1f} s  {worst[0]} {worst[1]['max_ms']:.1f} ms"
        )
    return "\n".join(lines)
