"""`tdex eval`: offline leave-one-demonstration-out evaluation of every policy."""

from __future__ import annotations

from tdex_models.config import EvalConfig


def run(config: EvalConfig) -> int:
    from tdex_models.evaluate import evaluate

    report = evaluate(config)
    print((report.out / "results.md").read_text())
    print(f"written: {', '.join(str(report.out / n) for n in ('results.md', 'results.csv', 'results.png'))}")
    return 0
