"""`tdex validate`: re-check a dataset; non-zero exit on any defect."""

from __future__ import annotations

from pathlib import Path


def run(root: Path) -> int:
    from tdex_data.validate import validate

    report = validate(root)
    if report.ok:
        print(f"{root}: ok ({', '.join(report.checked)})")
        return 0
    for problem in report.problems:
        print(f"{root}: {problem}")
    return 1
