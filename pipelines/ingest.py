"""`tdex ingest`: raw recordings -> one LeRobot v3.0 dataset."""

from __future__ import annotations

from tdex_data.config import IngestConfig


def run(config: IngestConfig) -> int:
    from tdex_data.ingest import ingest

    report = ingest(config)
    print(report.format())
    return 0
