"""Materialising one episode from a recording and its `StepPlan`: arrays, videos, file hashes.

This runs in worker processes, so it imports nothing heavy (no lerobot, no torch): it reads the
raw rows the plan names, encodes the camera videos and hashes the raw files. Writing the
result into the dataset is `lerobot_writer`'s job.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import av
import numpy as np

from tdex_data.contract import (
    ACTION,
    ARM_STREAM,
    CAMERA_VIDEO_FILE,
    EFFORT,
    FINGERTIPS,
    HAND_COMMAND_STREAM,
    HAND_STREAM,
    SOURCE_INDEX,
    SOURCE_TIME,
    STATE,
    TACTILE,
    TACTILE_DIM,
    TACTILE_STREAM,
    camera_stream_name,
)
from tdex_data.errors import RawFormatError
from tdex_data.raw_format import RawRecording
from tdex_data.steps import StepPlan
from tdex_data.video import EncodedVideo, SourceVideoError, VideoSettings, encode_selected_frames


@dataclass
class CameraJob:
    """How one camera of an episode is to be encoded."""

    camera: int
    path: Path  # where the episode video is written
    sample_positions: list[int]  # output frames returned as RGB samples for the stats
    sample_stride: int  # pixel stride of those samples


@dataclass
class BuiltEpisode:
    """Everything the dataset writer needs for one episode."""

    recording: str
    arrays: dict[str, np.ndarray]  # feature name -> (n, ...) array in the dataset dtype
    videos: dict[int, EncodedVideo] = field(default_factory=dict)  # camera -> encoded video
    file_digests: dict[str, str] = field(default_factory=dict)  # raw file name -> sha256


def episode_arrays(recording: RawRecording, plan: StepPlan) -> dict[str, np.ndarray]:
    """The non-video features of an episode, read from the raw rows the plan names.

    Values are copied bit for bit from the raw float32 arrays; ``observation.fingertips`` is
    the FK of the hand rows, stored as float32.
    """
    rows = plan.rows
    tactile = recording.read_array(TACTILE_STREAM, "sensor_values", rows[TACTILE_STREAM.name])
    hand = recording.read_array(HAND_STREAM, "positions", rows[HAND_STREAM.name])
    effort = recording.read_array(HAND_STREAM, "efforts", rows[HAND_STREAM.name])
    command = recording.read_array(HAND_COMMAND_STREAM, "positions", rows[HAND_COMMAND_STREAM.name])
    arm_xyz = recording.read_array(ARM_STREAM, "positions", rows[ARM_STREAM.name])
    arm_quat = recording.read_array(ARM_STREAM, "orientations", rows[ARM_STREAM.name])
    return {
        TACTILE: tactile.reshape(plan.num_steps, TACTILE_DIM),
        STATE: np.concatenate([hand, arm_xyz, arm_quat], axis=1),
        EFFORT: effort,
        FINGERTIPS: plan.fingertips.astype(np.float32),
        ACTION: np.concatenate([command, arm_xyz, arm_quat], axis=1),
        SOURCE_TIME: plan.step_times.astype(np.float64),
        SOURCE_INDEX: plan.source_index(),
    }


def build_episode(
    plan: StepPlan,
    cameras: list[CameraJob],
    settings: VideoSettings | None,
    on_progress: Callable[[int], None] | None = None,
) -> BuiltEpisode:
    """Read, encode and hash one recording according to ``plan``."""
    recording = RawRecording(plan.recording)
    built = BuiltEpisode(recording=plan.recording, arrays=episode_arrays(recording, plan))
    for job in cameras:
        if settings is None:
            raise ValueError("camera jobs need video settings")
        try:
            built.videos[job.camera] = encode_selected_frames(
                recording.camera_frames(job.camera),
                plan.rows[camera_stream_name(job.camera)],
                job.path,
                settings,
                sample_positions=job.sample_positions,
                sample_stride=job.sample_stride,
                expected_frames=plan.source_rows[camera_stream_name(job.camera)],
                on_progress=on_progress,
            )
        except SourceVideoError as exc:
            raise RawFormatError(recording.folder, CAMERA_VIDEO_FILE.format(camera=job.camera), str(exc)) from exc
        except av.FFmpegError as exc:
            file = CAMERA_VIDEO_FILE.format(camera=job.camera)
            raise RawFormatError(recording.folder, file, f"cannot re-encode its frames ({exc})") from exc
    built.file_digests = {
        name: recording.file_digest(name) for name in recording.files([job.camera for job in cameras])
    }
    return built
