"""Reading a dataset's stored columns exactly, straight from its parquet files.

`LeRobotDataset.__getitem__` returns float64 features as float32 tensors, which loses the
recording clock (float32 resolves 128 s at epoch magnitudes). Read ``observation.source_time``
and the lineage columns with `read_columns` instead:

>>> cols = read_columns("outputs/datasets/play", ["observation.source_time", "episode_index"])  # doctest: +SKIP
>>> cols["observation.source_time"].dtype                                                     # doctest: +SKIP
dtype('float64')
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from tdex_data.errors import DatasetError

DATA_GLOB = "data/*/*.parquet"  # LeRobot v3.0: data/chunk-XXX/file-XXX.parquet


def data_files(root: Path | str) -> list[Path]:
    """The data parquet files of a dataset, in chunk/file order."""
    files = sorted(Path(root).glob(DATA_GLOB))
    if not files:
        raise DatasetError(root, "no data/chunk-*/file-*.parquet files")
    return files


def _to_numpy(column: pa.ChunkedArray) -> np.ndarray:
    array = column.combine_chunks()
    if pa.types.is_fixed_size_list(array.type):
        width = array.type.list_size
        return array.flatten().to_numpy(zero_copy_only=False).reshape(len(array), width)
    return array.to_numpy(zero_copy_only=False)


def read_columns(root: Path | str, keys: list[str]) -> dict[str, np.ndarray]:
    """Columns of every frame in storage order, as numpy arrays in their stored dtype.

    Vector features come back as (N, k), scalar features as (N,).
    """
    tables = []
    for path in data_files(root):
        try:
            tables.append(pq.read_table(path, columns=keys))
        except (OSError, pa.ArrowException, KeyError) as exc:
            raise DatasetError(root, f"{path.relative_to(root)}: cannot read columns {keys} ({exc})") from exc
    table = pa.concat_tables(tables)
    return {key: _to_numpy(table.column(key)) for key in keys}
