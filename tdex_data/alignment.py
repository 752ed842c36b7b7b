"""Aligning streams recorded on different clocks to a common set of step times.

For a step at time t each stream contributes its first sample with timestamp >= t
("next-or-equal", as the original T-Dex preprocessing scans forward). The common span starts
at the latest first timestamp of the used streams, and a step exists only if every used stream
has a sample at or after it. ``nearest`` is offered as an option, never the default.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

AlignMode = Literal["next", "nearest"]
ALIGN_MODES: tuple[AlignMode, ...] = ("next", "nearest")
LAG_QUANTILE = 99.0  # percentile of |lag| reported beside the maximum


@dataclass(frozen=True)
class Span:
    """The time interval in which every used stream has a sample at or after t."""

    start: float  # latest first timestamp over the used streams (s)
    end: float  # earliest last timestamp over the used streams (s)

    @property
    def seconds(self) -> float:
        return max(0.0, self.end - self.start)


def common_span(times: dict[str, np.ndarray]) -> Span:
    """Span of streams given as ``name -> increasing timestamps`` (s)."""
    return Span(start=max(float(t[0]) for t in times.values()), end=min(float(t[-1]) for t in times.values()))


def align_rows(stream_times: np.ndarray, step_times: np.ndarray, mode: AlignMode = "next") -> np.ndarray:
    """Row of ``stream_times`` used for each step time, int64.

    ``next``: the first sample with timestamp >= t. ``nearest``: the sample closest in time
    (ties go to the earlier one). Step times must lie inside the stream's span for ``next``.
    """
    rows = np.searchsorted(stream_times, step_times, side="left").astype(np.int64)
    if mode == "next":
        if len(rows) and rows[-1] >= len(stream_times):
            raise ValueError("a step time lies after the stream's last sample")
        return rows
    if mode == "nearest":
        after = np.minimum(rows, len(stream_times) - 1)
        before = np.maximum(rows - 1, 0)
        take_before = np.abs(step_times - stream_times[before]) <= np.abs(stream_times[after] - step_times)
        return np.where(take_before, before, after)
    raise ValueError(f"unknown alignment mode {mode!r}")


@dataclass(frozen=True)
class LagStats:
    """How far the aligned rows lie from the step times (row time - step time), milliseconds."""

    max_ms: float  # largest |lag|
    p99_ms: float  # 99th percentile of |lag|
    mean_ms: float

    def as_dict(self) -> dict[str, float]:
        return {"max_ms": self.max_ms, "p99_ms": self.p99_ms, "mean_ms": self.mean_ms}


def lag_stats(stream_times: np.ndarray, rows: np.ndarray, step_times: np.ndarray) -> LagStats:
    lag_ms = np.abs(stream_times[rows] - step_times) * 1e3
    if lag_ms.size == 0:
        return LagStats(0.0, 0.0, 0.0)
    return LagStats(
        max_ms=float(lag_ms.max()),
        p99_ms=float(np.percentile(lag_ms, LAG_QUANTILE)),
        mean_ms=float(lag_ms.mean()),
    )
