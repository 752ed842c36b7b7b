"""Streaming camera frames from a raw video into an episode video, one kept step per frame.

The raw XVID video is decoded in order and each decoded frame is handed to the encoder once per
step that uses it, with no colour conversion when the pixel formats agree. Only the current
frame is in memory, so memory stays flat in the recording's length. The frames at the positions
the caller asks for are also converted to RGB and added to an exact histogram for the stats.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path
from typing import cast

import av
import numpy as np
from av.video.stream import VideoStream

from tdex_data.image_stats import RgbHistogram

PROGRESS_EVERY = 256  # decoded frames between progress callbacks

# SVT-AV1 prints a banner per encoder to stderr unless told otherwise; keep errors only.
os.environ.setdefault("SVT_LOG", "1")


@dataclass(frozen=True)
class VideoSettings:
    """Encoder settings as plain values (resolved from LeRobot's encoder config by the caller)."""

    vcodec: str
    pix_fmt: str
    options: dict[str, str]  # codec options, e.g. {"g": "2", "crf": "30", "preset": "12"}
    fps: int  # nominal dataset fps: frame j of the episode sits at j / fps seconds


@dataclass
class EncodedVideo:
    """What `encode_selected_frames` wrote."""

    path: Path
    frames: int  # frames in the episode video (= steps)
    decoded: int  # frames decoded from the source video
    histogram: RgbHistogram = field(default_factory=RgbHistogram)  # of the sampled frames, for stats


class SourceVideoError(ValueError):
    """The source video does not fit its plan: too few frames, another count, a changing size."""


def encode_selected_frames(
    frames: Iterable[av.VideoFrame],
    rows: np.ndarray,
    path: Path,
    settings: VideoSettings,
    sample_positions: Iterable[int] = (),
    sample_stride: int = 1,
    expected_frames: int | None = None,
    on_progress: Callable[[int], None] | None = None,
) -> EncodedVideo:
    """Encode source frame ``rows[j]`` as frame j of a new video at ``path``.

    ``rows`` is non-decreasing (a source frame may serve several steps). ``sample_positions``
    are output frame numbers whose RGB pixels, every ``sample_stride``-th in each direction, go
    into the returned histogram. The whole source is decoded so its frame count can be checked
    against ``expected_frames``; a short or long source, or one whose frame size changes, raises
    `SourceVideoError`; the encoder's own failures are `av.FFmpegError`.
    """
    rows = np.asarray(rows, dtype=np.int64)
    wanted = set(int(p) for p in sample_positions)
    result = EncodedVideo(path=path, frames=len(rows), decoded=0)
    time_base = Fraction(1, settings.fps)
    path.parent.mkdir(parents=True, exist_ok=True)
    with av.open(str(path), mode="w") as container:
        stream: VideoStream | None = None
        j = 0
        for k, frame in enumerate(frames):
            if stream is None:
                stream = cast(VideoStream, container.add_stream(settings.vcodec, settings.fps, settings.options))
                stream.pix_fmt = settings.pix_fmt
                stream.width, stream.height = frame.width, frame.height
                stream.codec_context.time_base = time_base
            elif (frame.width, frame.height) != (stream.width, stream.height):
                raise SourceVideoError(
                    f"frame {k} is {frame.width}x{frame.height} but the video started at {stream.width}x{stream.height}"
                )
            if j < len(rows) and rows[j] == k:
                source = frame if frame.format.name == settings.pix_fmt else frame.reformat(format=settings.pix_fmt)
                while j < len(rows) and rows[j] == k:
                    source.pts = j
                    source.time_base = time_base
                    container.mux(stream.encode(source))
                    if j in wanted:
                        rgb = frame.to_ndarray(format="rgb24")
                        result.histogram.add(rgb[::sample_stride, ::sample_stride])
                    j += 1
            result.decoded = k + 1
            if on_progress is not None and result.decoded % PROGRESS_EVERY == 0:
                on_progress(PROGRESS_EVERY)
        if stream is not None:
            container.mux(stream.encode(None))
    if on_progress is not None:
        on_progress(result.decoded % PROGRESS_EVERY)
    if j < len(rows):
        raise SourceVideoError(f"video ended after {result.decoded} frames but step {j} needs frame {int(rows[j])}")
    if expected_frames is not None and result.decoded != expected_frames:
        raise SourceVideoError(f"decoded {result.decoded} frames but the metadata lists {expected_frames} timestamps")
    return result
