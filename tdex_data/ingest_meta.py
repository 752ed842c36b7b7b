"""tdex's own metadata file of a dataset (``meta/tdex_ingest.json``) and the lineage digests.

LeRobot rewrites ``info.json`` through a dataclass that drops unknown keys, so how a dataset was
made lives in a file of our own: the ingestion settings, tool versions, the source recording of
each episode with sha256 of its raw files, the alignment statistics, and a digest of each stored
column per episode so `tdex validate` can tell whether the data still is what was ingested.
"""

from __future__ import annotations

import hashlib
import json
from importlib import metadata as package_metadata
from pathlib import Path
from typing import Any

import numpy as np

from tdex_data.contract import TDEX_META_FILE
from tdex_data.errors import DatasetError

META_FORMAT_VERSION = 1  # bump when the layout of tdex_ingest.json changes


def column_digest(values: np.ndarray) -> str:
    """sha256 of a column's values as stored (dtype and C order), hex."""
    return hashlib.sha256(np.ascontiguousarray(values).tobytes()).hexdigest()


def package_version(name: str) -> str:
    try:
        return package_metadata.version(name)
    except package_metadata.PackageNotFoundError:
        return "unknown"


def tool_versions() -> dict[str, str]:
    """Versions of the packages that shape a dataset's bytes."""
    return {name: package_version(name) for name in ("tdex", "lerobot", "av", "h5py", "numpy", "pyarrow")}


def write_ingest_meta(root: Path, meta: dict[str, Any]) -> Path:
    """Write ``meta/tdex_ingest.json`` under a dataset root; returns its path."""
    path = Path(root) / TDEX_META_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"format_version": META_FORMAT_VERSION, **meta}, indent=2) + "\n")
    return path


def read_ingest_meta(root: Path) -> dict[str, Any]:
    """Read ``meta/tdex_ingest.json``; `DatasetError` when it is missing or unreadable."""
    path = Path(root) / TDEX_META_FILE
    if not path.is_file():
        raise DatasetError(root, f"{TDEX_META_FILE} is missing (not a dataset written by tdex ingest?)")
    try:
        meta = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise DatasetError(root, f"{TDEX_META_FILE} is not valid JSON ({exc})") from exc
    if not isinstance(meta, dict) or meta.get("format_version") != META_FORMAT_VERSION:
        raise DatasetError(root, f"{TDEX_META_FILE} has an unknown format_version")
    return meta
