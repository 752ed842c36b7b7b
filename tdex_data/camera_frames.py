"""Every camera frame of a dataset, decoded once, in frame order (for image encoders and indices).

`LeRobotDataset.__getitem__` seeks and decodes each frame on its own; models that see every
frame (BYOL on demonstration images, embedding a demo set into an index) would decode each
video file once per frame. `read_camera_frames` finds each episode's video file and time range
through LeRobot's own `LeRobotDatasetMetadata` and decodes the range sequentially with PyAV,
resizing every frame to ``size`` on the way, so memory is ``frames x size^2 x 3`` bytes.

>>> frames = read_camera_frames("outputs/datasets/demo", camera=0, size=(96, 96))  # doctest: +SKIP
>>> frames.shape, frames.dtype                                                       # doctest: +SKIP
((146, 96, 96, 3), dtype('uint8'))
"""

from __future__ import annotations

from pathlib import Path

import av
import cv2
import numpy as np

from tdex_data.contract import camera_key
from tdex_data.errors import DatasetError
from tdex_data.ingest_meta import read_ingest_meta

FRAME_TIME_EPS = 1e-4  # s: a frame at an episode's from_timestamp belongs to it despite rounding


def camera_frames_of_episodes(
    root: Path | str, camera: int = 0, size: tuple[int, int] | None = None, episodes: list[int] | None = None
) -> list[np.ndarray]:
    """Per episode (in episode order, or of ``episodes``), its ``(length, H, W, 3)`` uint8 RGB frames.

    ``size`` is ``(height, width)`` to resize to (area interpolation), or None for the stored size.
    """
    from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata

    root = Path(root)
    key = camera_key(camera)
    meta = LeRobotDatasetMetadata(read_ingest_meta(root)["settings"]["repo_id"], root=root)
    if key not in meta.video_keys:
        raise DatasetError(root, f"has no camera {camera} ({key}); cameras: {', '.join(meta.video_keys) or 'none'}")
    wanted = list(range(meta.total_episodes)) if episodes is None else episodes
    missing = [e for e in wanted if not 0 <= e < meta.total_episodes]
    if missing:
        raise DatasetError(root, f"has no episode {missing[0]} (episodes 0-{meta.total_episodes - 1})")
    frames_per_episode = []
    for index in wanted:
        episode = meta.episodes[index]
        path = meta.root / meta.get_video_file_path(index, key)
        start = float(episode[f"videos/{key}/from_timestamp"])
        frames = _decode_range(path, start, int(episode["length"]), size)
        if len(frames) != episode["length"]:
            raise DatasetError(root, f"{path.relative_to(root)}: {len(frames)} frames for {episode['length']} steps")
        frames_per_episode.append(frames)
    return frames_per_episode


def read_camera_frames(root: Path | str, camera: int = 0, size: tuple[int, int] | None = None) -> np.ndarray:
    """Every frame of ``camera`` in dataset order: ``(total_frames, H, W, 3)`` uint8 RGB."""
    return np.concatenate(camera_frames_of_episodes(root, camera, size))


def _decode_range(path: Path, start: float, count: int, size: tuple[int, int] | None) -> np.ndarray:
    frames: list[np.ndarray] = []
    try:
        with av.open(str(path)) as container:
            stream = container.streams.video[0]
            time_base = float(stream.time_base or 1.0)
            container.seek(int(start / time_base), stream=stream, backward=True, any_frame=False)
            for frame in container.decode(stream):
                if frame.pts is None or frame.pts * time_base < start - FRAME_TIME_EPS:
                    continue
                rgb: np.ndarray = frame.to_ndarray(format="rgb24")
                if size is not None and rgb.shape[:2] != size:
                    rgb = np.asarray(cv2.resize(rgb, (size[1], size[0]), interpolation=cv2.INTER_AREA))
                frames.append(rgb)
                if len(frames) == count:
                    break
    except av.FFmpegError as exc:
        raise DatasetError(path.parent, f"{path.name}: cannot decode ({exc})") from exc
    if not frames:
        return np.zeros((0, *(size or (0, 0)), 3), dtype=np.uint8)
    return np.stack(frames)
