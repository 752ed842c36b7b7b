"""Deciding the steps of an episode: which times are kept, and which raw row each stream gives.

`plan_steps` reads only timestamps and the hand and arm positions of a recording (small
arrays), applies the alignment and subsampling rules and returns a `StepPlan`. Materialising
the plan (tactile rows, video frames) is `episode.build_episode`'s job.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tdex_data.alignment import AlignMode, LagStats, Span, align_rows, common_span, lag_stats
from tdex_data.contract import (
    ARM_STREAM,
    CAMERA_METADATA_FILE,
    CAMERA_VIDEO_FILE,
    H5_STREAMS,
    HAND_STREAM,
    TACTILE_STREAM,
    camera_stream_name,
    stream_file,
)
from tdex_data.errors import AlignmentError, RawFormatError
from tdex_data.kinematics import fingertips as forward_kinematics
from tdex_data.raw_format import RawRecording
from tdex_data.subsample import Rule, spatial_keep


@dataclass
class StepPlan:
    """The steps of one recording and the raw row of every stream at each step."""

    recording: str  # path of the recording folder
    rule: str
    step_times: np.ndarray  # (n,) float64 seconds on the recording clock
    rows: dict[str, np.ndarray]  # stream name -> (n,) int64 raw row, in source_index order
    fingertips: np.ndarray  # (n, 12) float64 metres, FK of the hand rows
    span: Span
    candidates: int  # samples the rule chose from (hand samples, or tactile samples for 'none')
    source_rows: dict[str, int]  # rows (frames) held by each raw stream
    lags: dict[str, LagStats] = field(default_factory=dict)
    camera_sizes: dict[int, tuple[int, int]] = field(default_factory=dict)  # camera -> (height, width)

    @property
    def num_steps(self) -> int:
        return len(self.step_times)

    def source_index(self) -> np.ndarray:
        """(n, k) int64 rows in `contract.source_index_names` order."""
        return np.stack(list(self.rows.values()), axis=1)


def _stream_times(recording: RawRecording, cameras: list[int]) -> dict[str, np.ndarray]:
    times = {stream.name: recording.timestamps(stream) for stream in H5_STREAMS}
    for camera in cameras:
        times[camera_stream_name(camera)] = recording.camera_timestamps(camera)
    return times


def _check_camera(recording: RawRecording, camera: int, num_timestamps: int) -> tuple[int, int]:
    frames, height, width = recording.camera_info(camera)
    if frames and frames != num_timestamps:
        raise RawFormatError(
            recording.folder,
            CAMERA_VIDEO_FILE.format(camera=camera),
            f"video holds {frames} frames but {CAMERA_METADATA_FILE.format(camera=camera)} "
            f"lists {num_timestamps} timestamps",
        )
    return height, width


def _check_overlap(recording: RawRecording, times: dict[str, np.ndarray], span: Span) -> None:
    if span.end >= span.start:
        return
    first = max(times, key=lambda name: times[name][0])
    last = min(times, key=lambda name: times[name][-1])
    raise AlignmentError(
        recording.folder,
        f"streams do not overlap: {stream_file(last)} ends at {times[last][-1]:.3f} s before "
        f"{stream_file(first)} starts at {times[first][0]:.3f} s",
    )


def plan_steps(
    recording: RawRecording,
    cameras: list[int],
    rule: Rule,
    threshold_m: float,
    align: AlignMode = "next",
    max_lag_ms: float | None = 100.0,
) -> StepPlan:
    """Plan the steps of ``recording`` under a subsampling rule.

    Spatial rules choose among hand samples inside the common span; ``none`` takes every
    tactile sample inside it. Each stream's row is aligned to the step time (next-or-equal
    unless ``align='nearest'``). Raises `AlignmentError` when the streams do not overlap, no
    step remains, or (with ``max_lag_ms`` set) a stream lags a step by more than that.
    """
    times = _stream_times(recording, cameras)
    camera_sizes = {c: _check_camera(recording, c, len(times[camera_stream_name(c)])) for c in cameras}
    span = common_span(times)
    _check_overlap(recording, times, span)

    base = TACTILE_STREAM.name if rule == "none" else HAND_STREAM.name
    base_times = times[base]
    first, stop = np.searchsorted(base_times, [span.start, span.end], side="left")
    stop += int(stop < len(base_times) and base_times[stop] == span.end)  # keep a sample exactly at the end
    candidates = np.arange(first, stop, dtype=np.int64)
    if len(candidates) == 0:
        raise AlignmentError(
            recording.folder, f"no sample of {stream_file(base)} lies inside the common span of the streams"
        )

    hand_times = times[HAND_STREAM.name]
    hand_positions = recording.read_array(HAND_STREAM, "positions")
    if rule == "none":
        step_times = base_times[candidates]
        hand_rows = align_rows(hand_times, step_times, align)
        tips = forward_kinematics(hand_positions[hand_rows])
    else:
        candidate_times = hand_times[candidates]
        arm_rows = align_rows(times[ARM_STREAM.name], candidate_times, align)
        arm_xyz = recording.read_array(ARM_STREAM, "positions", arm_rows)
        candidate_tips = forward_kinematics(hand_positions[candidates])
        kept = spatial_keep(candidate_tips, arm_xyz, threshold_m, rule)
        step_times = candidate_times[kept]
        tips = candidate_tips[kept]

    rows = {name: align_rows(stream_times, step_times, align) for name, stream_times in times.items()}
    lags = {name: lag_stats(times[name], rows[name], step_times) for name in rows}
    if max_lag_ms is not None:
        for name, lag in lags.items():
            if lag.max_ms > max_lag_ms:
                raise AlignmentError(
                    recording.folder,
                    f"{stream_file(name)} lags a step by {lag.max_ms:.1f} ms (limit {max_lag_ms:g} ms; "
                    "a gap in the recording?) - pass --allow-lag to accept it",
                )
    return StepPlan(
        recording=str(recording.folder),
        rule=rule,
        step_times=step_times,
        rows=rows,
        fingertips=tips,
        span=span,
        candidates=len(candidates),
        source_rows={name: len(t) for name, t in times.items()},
        lags=lags,
        camera_sizes=camera_sizes,
    )
