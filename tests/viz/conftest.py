"""Fixtures of the viewer tests: one small ingested play dataset with a camera."""

from __future__ import annotations

import pytest

from tdex_data.config import IngestConfig
from tdex_data.ingest import ingest


@pytest.fixture(scope="package")
def dataset(raw_factory, tmp_path_factory):
    raw = raw_factory.get("play", recordings=2, seconds=6.0, cameras=1)
    out = tmp_path_factory.mktemp("viz") / "play"
    ingest(IngestConfig(raw_root=raw, output_root=out, repo_id="t/play", kind="play", workers=1), progress=False)
    return out
