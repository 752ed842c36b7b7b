"""`tdex info`: describe a dataset."""

from __future__ import annotations

from pathlib import Path


def run(root: Path) -> int:
    from tdex_data.info import describe

    print(describe(root))
    return 0
