"""Writing built episodes into a LeRobot v3.0 dataset.

LeRobot's own `LeRobotDatasetMetadata` writes ``info.json``, ``stats.json``, the tasks and the
episodes tables (``create``, ``save_episode_tasks``, ``save_episode``, ``update_video_info``,
``finalize``), and its stats functions compute the per-episode stats, so the metadata is exactly
what LeRobot writes itself (camera stats come from `image_stats`, exact on the same sampled
frames LeRobot would use). What differs from `LeRobotDataset.add_frame`/`save_episode` is the
bulk path: an episode's frames arrive as whole arrays, go to the data parquet in one write, and
its videos arrive already encoded (streamed from the source by `tdex_data.video`) instead of
as PNG files to re-encode. Episode videos are concatenated (no re-encode) into per-camera files
of up to ``video_files_size_in_mb`` as LeRobot does, but once per file instead of once per
episode.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

import av
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from lerobot.configs.video import RGBEncoderConfig
from lerobot.datasets.compute_stats import compute_episode_stats
from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
from lerobot.datasets.feature_utils import get_hf_features_from_features
from lerobot.datasets.io_utils import write_info
from lerobot.datasets.video_utils import concatenate_video_files, get_video_duration_in_s

from tdex_data.contract import ROBOT_TYPE, camera_key
from tdex_data.episode import BuiltEpisode
from tdex_data.ingest_meta import column_digest

MB = 1024 * 1024
DATA_COMPRESSION = "snappy"  # as LeRobot's writer


@dataclass
class _VideoFile:
    """The per-camera video file being filled: its place and the episode videos queued for it."""

    chunk: int = 0
    file: int = 0
    duration_s: float = 0.0
    size_bytes: int = 0
    pending: list[Path] = field(default_factory=list)


def _next_file(chunk: int, file: int, chunks_size: int) -> tuple[int, int]:
    file += 1
    if file >= chunks_size:
        return chunk + 1, 0
    return chunk, file


class LeRobotEpisodeWriter:
    """Appends `BuiltEpisode`s to a new LeRobot dataset at ``root``.

    Call `finalize` when every episode is added; `abort` releases the files without finishing
    (the caller then removes ``root``).
    """

    def __init__(self, root: Path, repo_id: str, fps: int, features: dict[str, dict], encoder: RGBEncoderConfig):
        self.root = Path(root)
        self.encoder = encoder
        self.meta = LeRobotDatasetMetadata.create(
            repo_id=repo_id, fps=fps, features=features, robot_type=ROBOT_TYPE, root=self.root, use_videos=True
        )
        self.fps = fps
        self._hf_features = get_hf_features_from_features(self.meta.features)
        self._schema = self._hf_features.arrow_schema
        self._data_writer: pq.ParquetWriter | None = None
        self._data_chunk, self._data_file, self._data_bytes = 0, 0, 0
        self._videos = {key: _VideoFile() for key in self.meta.video_keys}
        self._frames = 0

    # -- public ----------------------------------------------------------------------------
    def add_episode(self, built: BuiltEpisode, task: str) -> tuple[int, dict[str, str]]:
        """Write one episode; returns its episode index and the sha256 of each stored column."""
        episode_index = self.meta.total_episodes
        n = len(next(iter(built.arrays.values())))
        self.meta.save_episode_tasks([task])
        task_index = self.meta.get_task_index(task)
        columns = self._columns(built.arrays, n, episode_index, task_index)
        stats = compute_episode_stats(columns, {k: self.meta.features[k] for k in columns})
        metadata = self._write_data(columns, n)
        for camera, video in built.videos.items():
            key = camera_key(camera)
            if video.frames != n:
                raise ValueError(f"{key}: {video.frames} video frames for {n} steps")
            stats[key] = video.histogram.stats()
            metadata.update(self._queue_video(key, video.path))
        self.meta.save_episode(episode_index, n, [task], stats, metadata)
        self._frames += n
        return episode_index, {key: column_digest(values) for key, values in columns.items()}

    def finalize(self) -> None:
        """Flush the data and video files and write the final metadata."""
        self._close_data()
        for key, state in self._videos.items():
            self._flush_video(key, state)
        if self.meta.total_episodes > 0:
            for key in self.meta.video_keys:
                self.meta.update_video_info(key, video_encoder=self.encoder)
            write_info(self.meta.info, self.root)
        self.meta.finalize()

    def abort(self) -> None:
        """Close open files so nothing writes into ``root`` after it is removed."""
        self._close_data()
        self.meta.finalize()  # idempotent; makes the metadata's __del__ a no-op

    # -- data ------------------------------------------------------------------------------
    def _columns(
        self, arrays: dict[str, np.ndarray], n: int, episode_index: int, task_index: int
    ) -> dict[str, np.ndarray]:
        columns = {}
        for key, values in arrays.items():
            shape = tuple(self.meta.features[key]["shape"])
            columns[key] = values.reshape(n) if shape == (1,) else values.reshape(n, *shape)
        frame_index = np.arange(n, dtype=np.int64)
        columns["timestamp"] = (frame_index / self.fps).astype(np.float32)
        columns["frame_index"] = frame_index
        columns["episode_index"] = np.full(n, episode_index, dtype=np.int64)
        columns["index"] = np.arange(self._frames, self._frames + n, dtype=np.int64)
        columns["task_index"] = np.full(n, task_index, dtype=np.int64)
        return columns

    def _table(self, columns: dict[str, np.ndarray]) -> pa.Table:
        arrays = []
        for schema_field in self._schema:
            values = columns[schema_field.name]
            if pa.types.is_fixed_size_list(schema_field.type):
                flat = pa.array(np.ascontiguousarray(values).reshape(-1), type=schema_field.type.value_type)
                arrays.append(pa.FixedSizeListArray.from_arrays(flat, values.shape[1]))
            else:
                arrays.append(pa.array(values, type=schema_field.type))
        return pa.Table.from_arrays(arrays, schema=self._schema)

    def _write_data(self, columns: dict[str, np.ndarray], n: int) -> dict:
        table = self._table(columns)
        limit = self.meta.data_files_size_in_mb * MB
        if self._data_writer is not None and self._data_bytes + table.nbytes >= limit:
            self._close_data()
            self._data_chunk, self._data_file = _next_file(self._data_chunk, self._data_file, self.meta.chunks_size)
        if self._data_writer is None:
            path = self.root / self.meta.data_path.format(chunk_index=self._data_chunk, file_index=self._data_file)
            path.parent.mkdir(parents=True, exist_ok=True)
            self._data_writer = pq.ParquetWriter(path, schema=self._schema, compression=DATA_COMPRESSION)
            self._data_bytes = 0
        self._data_writer.write_table(table)
        self._data_bytes += table.nbytes
        return {
            "data/chunk_index": self._data_chunk,
            "data/file_index": self._data_file,
            "dataset_from_index": self._frames,
            "dataset_to_index": self._frames + n,
        }

    def _close_data(self) -> None:
        if self._data_writer is not None:
            self._data_writer.close()
            self._data_writer = None

    # -- videos ----------------------------------------------------------------------------
    def _queue_video(self, key: str, path: Path) -> dict:
        state = self._videos[key]
        size = path.stat().st_size
        duration = get_video_duration_in_s(path)
        if state.pending and state.size_bytes + size >= self.meta.video_files_size_in_mb * MB:
            self._flush_video(key, state)
            state.chunk, state.file = _next_file(state.chunk, state.file, self.meta.chunks_size)
            state.duration_s, state.size_bytes = 0.0, 0
        metadata = {
            f"videos/{key}/chunk_index": state.chunk,
            f"videos/{key}/file_index": state.file,
            f"videos/{key}/from_timestamp": state.duration_s,
            f"videos/{key}/to_timestamp": state.duration_s + duration,
        }
        state.pending.append(path)
        state.duration_s += duration
        state.size_bytes += size
        return metadata

    def _flush_video(self, key: str, state: _VideoFile) -> None:
        if not state.pending:
            return
        target = self.root / self.meta.video_path.format(video_key=key, chunk_index=state.chunk, file_index=state.file)
        target.parent.mkdir(parents=True, exist_ok=True)
        if len(state.pending) == 1:
            shutil.move(str(state.pending[0]), str(target))
        else:
            previous = av.logging.get_level()
            av.logging.set_level(av.logging.ERROR)  # FFmpeg's remux notes ("moov atom", bitstream filters)
            try:
                concatenate_video_files(state.pending, target)
            finally:
                av.logging.set_level(previous)
            for path in state.pending:
                path.unlink()
        state.pending.clear()
