"""Reading and writing recordings in the Open-Teach recorder layout.

One folder per recording holds one HDF5 file per stream (`contract.H5_STREAMS`) and, per
camera, an XVID ``.avi`` with a pickled ``.metadata`` dict whose ``timestamps`` list gives
each frame's time in milliseconds. The reader validates what it reads and raises
`RawFormatError` naming the recording, the file and the problem; it never returns data it
has not checked. The writer is what `tdex synth` (and future simulators) record through.
"""

from __future__ import annotations

import hashlib
import pickle
import re
from collections.abc import Iterator
from pathlib import Path
from types import TracebackType
from typing import Any

import av
import h5py
import numpy as np

from tdex_data.contract import (
    CAMERA_METADATA_FILE,
    CAMERA_MS_PER_S,
    CAMERA_TIMESTAMPS_KEY,
    CAMERA_VIDEO_FILE,
    H5_STREAMS,
    TIMESTAMPS_KEY,
    RawStream,
)
from tdex_data.errors import RawFormatError

# h5py and libhdf5 raise many types (OSError, KeyError, RuntimeError, ValueError...) on damaged
# files; at the file boundary every one of them means "this file is unreadable".
_H5_ERRORS = (Exception,)
READ_BLOCK_ROWS = 8192  # rows decompressed at a time when picking sparse rows from an .h5
HASH_BLOCK_BYTES = 1 << 22  # 4 MiB reads when hashing raw files
XVID_BIT_RATE = 3_000_000  # bits/s for synthetic XVID video; 640x480 at 30 fps looks clean
_CAMERA_FILE_RE = re.compile(r"^cam_(\d+)_rgb_video\.avi$")
_NATURAL_SPLIT_RE = re.compile(r"(\d+)")


def natural_key(name: str) -> list[Any]:
    """Sort key that orders ``demonstration_2`` before ``demonstration_10``."""
    return [int(part) if part.isdigit() else part for part in _NATURAL_SPLIT_RE.split(name)]


def find_recordings(raw_root: Path) -> list[Path]:
    """Recording folders under ``raw_root`` in natural order of their names.

    Every sub-folder not starting with "." is a recording, so an empty or incomplete one is
    reported (as a missing file) instead of silently dropped. Raises `RawFormatError` when
    ``raw_root`` is missing or holds no sub-folder.
    """
    raw_root = Path(raw_root)
    if not raw_root.is_dir():
        raise RawFormatError(raw_root, None, "raw root is not a directory")
    folders = [p for p in raw_root.iterdir() if p.is_dir() and not p.name.startswith(".")]
    if not folders:
        stream_files = sorted(s.file for s in H5_STREAMS)
        raise RawFormatError(
            raw_root, None, f"no recording folders found (expected sub-folders holding {stream_files})"
        )
    return sorted(folders, key=lambda p: natural_key(p.name))


class _MetadataUnpickler(pickle.Unpickler):
    """Unpickler for camera metadata that only builds plain containers and numpy scalars/arrays.

    The metadata is a pickle written by the recorder; refusing arbitrary globals keeps a damaged
    or hostile file from running code.
    """

    _ALLOWED: frozenset[tuple[str, str]] = frozenset(
        {
            ("builtins", "dict"),
            ("builtins", "list"),
            ("builtins", "tuple"),
            ("builtins", "float"),
            ("builtins", "int"),
            ("builtins", "str"),
            ("numpy", "dtype"),
            ("numpy", "ndarray"),
            ("numpy.core.multiarray", "scalar"),
            ("numpy._core.multiarray", "scalar"),
            ("numpy.core.multiarray", "_reconstruct"),
            ("numpy._core.multiarray", "_reconstruct"),
        }
    )

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in self._ALLOWED:
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"refusing to load {module}.{name}")


def _check_timestamps(times: np.ndarray, recording: Path, file: str, key: str) -> np.ndarray:
    if times.ndim != 1:
        raise RawFormatError(recording, file, f"'{key}' has shape {times.shape}, expected (N,)")
    if times.size == 0:
        raise RawFormatError(recording, file, f"'{key}' is empty (recording holds no samples)")
    if not np.issubdtype(times.dtype, np.number):
        raise RawFormatError(recording, file, f"'{key}' has dtype {times.dtype}, expected numbers")
    times = times.astype(np.float64, copy=False)
    bad = ~np.isfinite(times)
    if bad.any():
        raise RawFormatError(recording, file, f"'{key}' holds a non-finite value at row {int(np.argmax(bad))}")
    steps = np.diff(times)
    if (steps <= 0).any():
        row = int(np.argmax(steps <= 0)) + 1
        what = "duplicated" if steps[row - 1] == 0 else "decreasing"
        raise RawFormatError(recording, file, f"'{key}' is not strictly increasing: {what} timestamp at row {row}")
    return times


class RawRecording:
    """Validated, lazy access to one recording folder.

    Timestamps are float64 seconds on the recording clock; arrays come back as float32 with
    the per-sample shapes of `contract.RawStream.arrays`.
    """

    def __init__(self, folder: Path | str):
        self.folder = Path(folder)
        self.name = self.folder.name
        if not self.folder.is_dir():
            raise RawFormatError(self.folder, None, "recording folder does not exist")

    # -- HDF5 streams ---------------------------------------------------------------------
    def _open(self, stream: RawStream) -> h5py.File:
        path = self.folder / stream.file
        if not path.is_file():
            raise RawFormatError(self.folder, stream.file, "file is missing")
        try:
            return h5py.File(path, "r")
        except _H5_ERRORS as exc:
            raise RawFormatError(self.folder, stream.file, f"cannot open HDF5 file ({exc})") from exc

    def _dataset(self, handle: h5py.File, stream: RawStream, key: str) -> h5py.Dataset:
        if key not in handle:
            raise RawFormatError(self.folder, stream.file, f"missing dataset '{key}'")
        dataset = handle[key]
        if not isinstance(dataset, h5py.Dataset):
            raise RawFormatError(self.folder, stream.file, f"'{key}' is not a dataset")
        return dataset

    def timestamps(self, stream: RawStream) -> np.ndarray:
        """Strictly increasing float64 timestamps (s) of a stream, checked against its arrays."""
        with self._open(stream) as handle:
            try:
                times = np.asarray(self._dataset(handle, stream, TIMESTAMPS_KEY)[()])
                for key, shape in stream.arrays.items():
                    dataset = self._dataset(handle, stream, key)
                    if tuple(dataset.shape[1:]) != shape:
                        raise RawFormatError(
                            self.folder,
                            stream.file,
                            f"'{key}' has shape {dataset.shape}, expected (N, {', '.join(map(str, shape))})",
                        )
                    if not np.issubdtype(dataset.dtype, np.number):
                        raise RawFormatError(self.folder, stream.file, f"'{key}' has dtype {dataset.dtype}")
                    if dataset.shape[0] != times.shape[0]:
                        raise RawFormatError(
                            self.folder,
                            stream.file,
                            f"'{key}' has {dataset.shape[0]} rows but '{TIMESTAMPS_KEY}' has {times.shape[0]}",
                        )
            except RawFormatError:
                raise
            except _H5_ERRORS as exc:
                raise RawFormatError(self.folder, stream.file, f"cannot read ({exc})") from exc
        return _check_timestamps(times, self.folder, stream.file, TIMESTAMPS_KEY)

    def read_array(self, stream: RawStream, key: str, rows: np.ndarray | None = None) -> np.ndarray:
        """Rows of one array as float32, shape ``(len(rows), *per_sample_shape)``.

        ``rows`` must be non-decreasing (repeats allowed); ``None`` reads every row. Sparse
        rows are picked block by block, so memory stays bounded by `READ_BLOCK_ROWS`.
        Non-finite values are an error.
        """
        if key not in stream.arrays:
            raise KeyError(f"{stream.file} has no array '{key}' in the contract")
        with self._open(stream) as handle:
            try:
                dataset = self._dataset(handle, stream, key)
                if rows is None:
                    values = np.asarray(dataset[()], dtype=np.float32)
                else:
                    values = self._pick_rows(dataset, np.asarray(rows, dtype=np.int64))
            except RawFormatError:
                raise
            except _H5_ERRORS as exc:
                raise RawFormatError(self.folder, stream.file, f"cannot read '{key}' ({exc})") from exc
        if values.shape[1:] != stream.arrays[key]:
            raise RawFormatError(
                self.folder,
                stream.file,
                f"'{key}' has per-sample shape {values.shape[1:]}, expected {stream.arrays[key]}",
            )
        finite = np.isfinite(values.reshape(len(values), -1)).all(axis=1)
        if not finite.all():
            bad = int(np.argmin(finite))
            row = bad if rows is None else int(rows[bad])
            raise RawFormatError(self.folder, stream.file, f"'{key}' holds NaN or inf at row {row}")
        return values

    @staticmethod
    def _pick_rows(dataset: h5py.Dataset, rows: np.ndarray) -> np.ndarray:
        out = np.empty((len(rows), *dataset.shape[1:]), dtype=np.float32)
        if len(rows) == 0:
            return out
        if (np.diff(rows) < 0).any():
            raise ValueError("rows must be non-decreasing")
        if rows[0] < 0 or rows[-1] >= dataset.shape[0]:
            raise ValueError(f"row {int(rows[-1])} outside 0..{dataset.shape[0] - 1}")
        start = 0
        while start < len(rows):
            block_begin = int(rows[start])
            block_end = min(block_begin + READ_BLOCK_ROWS, dataset.shape[0])
            stop = int(np.searchsorted(rows, block_end, side="left"))
            block = np.asarray(dataset[block_begin:block_end], dtype=np.float32)
            out[start:stop] = block[rows[start:stop] - block_begin]
            start = stop
        return out

    # -- Cameras -------------------------------------------------------------------------
    def cameras(self) -> list[int]:
        """Camera numbers that have a video file, ascending."""
        found = [int(m.group(1)) for p in self.folder.iterdir() if (m := _CAMERA_FILE_RE.match(p.name))]
        return sorted(found)

    def camera_timestamps(self, camera: int) -> np.ndarray:
        """Per-frame times (s) from a camera's metadata pickle (stored there in milliseconds)."""
        file = CAMERA_METADATA_FILE.format(camera=camera)
        path = self.folder / file
        if not path.is_file():
            raise RawFormatError(self.folder, file, "file is missing")
        try:
            with path.open("rb") as handle:
                metadata = _MetadataUnpickler(handle).load()
        except Exception as exc:  # any unpickling failure means a damaged file
            raise RawFormatError(self.folder, file, f"cannot unpickle metadata ({type(exc).__name__}: {exc})") from exc
        if not isinstance(metadata, dict) or CAMERA_TIMESTAMPS_KEY not in metadata:
            raise RawFormatError(self.folder, file, f"metadata has no '{CAMERA_TIMESTAMPS_KEY}' entry")
        try:
            times_ms = np.asarray(metadata[CAMERA_TIMESTAMPS_KEY], dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise RawFormatError(self.folder, file, f"'{CAMERA_TIMESTAMPS_KEY}' is not a list of numbers") from exc
        return _check_timestamps(times_ms, self.folder, file, CAMERA_TIMESTAMPS_KEY) / CAMERA_MS_PER_S

    def _open_video(self, camera: int) -> tuple[av.container.InputContainer, str]:
        file = CAMERA_VIDEO_FILE.format(camera=camera)
        path = self.folder / file
        if not path.is_file():
            raise RawFormatError(self.folder, file, "file is missing")
        try:
            container = av.open(str(path))
        except (av.FFmpegError, OSError) as exc:
            raise RawFormatError(self.folder, file, f"cannot open video ({exc})") from exc
        if not container.streams.video:
            container.close()
            raise RawFormatError(self.folder, file, "holds no video stream")
        return container, file

    def camera_info(self, camera: int) -> tuple[int, int, int]:
        """``(frames, height, width)`` of a camera video, frames as the container header says."""
        container, _ = self._open_video(camera)
        with container:
            stream = container.streams.video[0]
            info = int(stream.frames), int(stream.codec_context.height), int(stream.codec_context.width)
        return info

    def camera_frames(self, camera: int) -> Iterator[av.VideoFrame]:
        """Decoded frames of a camera video in order, as PyAV frames in the source pixel format.

        Frames are streamed: only the current one is held. A decoding failure is a
        `RawFormatError` naming the frame.
        """
        container, file = self._open_video(camera)
        decoded = 0
        with container:
            stream = container.streams.video[0]
            stream.thread_type = "AUTO"
            try:
                for frame in container.decode(stream):
                    yield frame
                    decoded += 1
            except av.FFmpegError as exc:
                raise RawFormatError(self.folder, file, f"cannot decode frame {decoded} ({exc})") from exc

    # -- Lineage ---------------------------------------------------------------------------
    def files(self, cameras: list[int] | None = None) -> list[str]:
        """Names of the raw files read for the given cameras (all if ``None``), sorted."""
        names = [s.file for s in H5_STREAMS]
        for camera in self.cameras() if cameras is None else cameras:
            names += [CAMERA_VIDEO_FILE.format(camera=camera), CAMERA_METADATA_FILE.format(camera=camera)]
        return sorted(n for n in names if (self.folder / n).is_file())

    def file_digest(self, name: str) -> str:
        """sha256 of one raw file, hex."""
        digest = hashlib.sha256()
        with (self.folder / name).open("rb") as handle:
            while chunk := handle.read(HASH_BLOCK_BYTES):
                digest.update(chunk)
        return digest.hexdigest()


class CameraWriter:
    """Writes one camera as the recorder does: XVID frames plus a metadata pickle (ms)."""

    def __init__(self, folder: Path, camera: int, height: int, width: int, fps: float):
        self.video_path = folder / CAMERA_VIDEO_FILE.format(camera=camera)
        self.metadata_path = folder / CAMERA_METADATA_FILE.format(camera=camera)
        self.fps = fps
        self._container = av.open(str(self.video_path), mode="w", format="avi")
        self._stream = self._container.add_stream("mpeg4", rate=round(fps))
        self._stream.codec_context.codec_tag = "XVID"
        self._stream.width = width
        self._stream.height = height
        self._stream.pix_fmt = "yuv420p"
        self._stream.bit_rate = XVID_BIT_RATE
        self._times_ms: list[float] = []

    def write(self, rgb: np.ndarray, time_s: float) -> None:
        """Append one ``(H, W, 3)`` uint8 RGB frame taken at ``time_s`` seconds."""
        frame = av.VideoFrame.from_ndarray(rgb, format="rgb24")
        frame.pts = len(self._times_ms)
        for packet in self._stream.encode(frame):
            self._container.mux(packet)
        self._times_ms.append(float(time_s) * CAMERA_MS_PER_S)

    def close(self) -> None:
        for packet in self._stream.encode():
            self._container.mux(packet)
        self._container.close()
        start, end = (self._times_ms[0], self._times_ms[-1]) if self._times_ms else (0.0, 0.0)
        metadata = {
            CAMERA_TIMESTAMPS_KEY: self._times_ms,
            "num_image_frames": len(self._times_ms),
            "record_start_time": start,
            "record_end_time": end,
            "record_duration": (end - start) / CAMERA_MS_PER_S,
            "record_frequency": self.fps,
        }
        with self.metadata_path.open("wb") as handle:
            pickle.dump(metadata, handle)

    def __enter__(self) -> CameraWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()


class RecordingWriter:
    """Writes one recording folder in the Open-Teach layout (gzip-compressed HDF5 streams)."""

    def __init__(self, folder: Path | str):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)

    def write_stream(self, stream: RawStream, timestamps: np.ndarray, **arrays: np.ndarray) -> None:
        """Write a stream's timestamps (s) and every array the contract names for it."""
        missing = set(stream.arrays) - set(arrays)
        if missing:
            raise ValueError(f"{stream.file}: missing arrays {sorted(missing)}")
        n = len(timestamps)
        with h5py.File(self.folder / stream.file, "w") as handle:
            handle.create_dataset(TIMESTAMPS_KEY, data=np.asarray(timestamps, dtype=np.float64), compression="gzip")
            for key, shape in stream.arrays.items():
                values = np.asarray(arrays[key], dtype=np.float32)
                if values.shape != (n, *shape):
                    raise ValueError(f"{stream.file}: '{key}' has shape {values.shape}, expected {(n, *shape)}")
                handle.create_dataset(key, data=values, compression="gzip", chunks=True)
            # The recorder also writes scalar bookkeeping datasets; readers ignore them.
            handle.create_dataset("num_datapoints", data=n)
            handle.create_dataset("record_frequency", data=stream.nominal_hz)

    def camera(self, camera: int, height: int, width: int, fps: float) -> CameraWriter:
        return CameraWriter(self.folder, camera, height, width, fps)
