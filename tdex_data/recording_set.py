"""Writing a set of raw recordings safely: staged, optionally in parallel, moved into place at the end.

Used by every recorder of the project (`tdex synth`, `tdex sim`). Recording ``n`` goes to folder
``demonstration_n`` (Open-Teach names play recordings so too). All recordings are written into
a temporary sibling of ``out`` and moved into place only when every one is complete; on any
error the staging folder is removed and ``out`` is left as it was. Existing recordings in
``out`` are an error unless ``overwrite``, which replaces all of them.
"""

from __future__ import annotations

import multiprocessing
import shutil
import tempfile
from collections.abc import Callable
from concurrent.futures import FIRST_EXCEPTION, Future, ProcessPoolExecutor, wait
from pathlib import Path

from tqdm import tqdm

from tdex_data.errors import ConfigError

RECORDING_PREFIX = "demonstration_"  # Open-Teach names every recording folder so, play included

WriteOne = Callable[[int, Path], Path]  # (number, folder) -> folder; must be picklable for workers > 1


def recording_name(number: int) -> str:
    """Folder name of recording ``number`` (from 1), e.g. ``demonstration_3``."""
    return f"{RECORDING_PREFIX}{number}"


def existing_recordings(out: Path) -> list[Path]:
    """The ``demonstration_*`` folders already in ``out``."""
    if not out.is_dir():
        return []
    return sorted(p for p in out.iterdir() if p.is_dir() and p.name.startswith(RECORDING_PREFIX))


def write_recording_set(
    out: Path, count: int, write_one: WriteOne, *, workers: int, overwrite: bool, what: str, progress: bool
) -> list[Path]:
    """Write recordings 1..``count`` with ``write_one`` into ``out``; return their folders."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{what}: {out} exists and is not a folder")
    existing = existing_recordings(out)
    if existing and not overwrite:
        raise ConfigError(
            f"{what}: {out} already holds {len(existing)} recording(s) ({existing[0].name}, ...); "
            "pass --overwrite (overwrite=True) to replace them"
        )
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.{what.replace(' ', '-')}-", dir=out.parent))
    try:
        numbers = list(range(1, count + 1))
        _write_all(numbers, staging / "new", write_one, workers, what, progress)
        return _move_into_place(out, staging, numbers)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _write_all(numbers: list[int], folder: Path, write_one: WriteOne, workers: int, what: str, progress: bool) -> None:
    """Write every recording into ``folder``, in this process or a spawn-context pool."""
    folder.mkdir()
    bar = tqdm(total=len(numbers), desc=what, unit="recording", disable=not progress)
    with bar:
        if workers == 1 or len(numbers) == 1:
            for number in numbers:
                write_one(number, folder / recording_name(number))
                bar.update()
            return
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(workers, len(numbers)), mp_context=context) as pool:
            futures: list[Future[Path]] = [pool.submit(write_one, n, folder / recording_name(n)) for n in numbers]
            pending = set(futures)
            while pending:
                done, pending = wait(pending, return_when=FIRST_EXCEPTION)
                for future in done:
                    if future.exception() is not None:
                        for other in pending:
                            other.cancel()
                        future.result()  # re-raises the worker's error
                    bar.update()


def _move_into_place(out: Path, staging: Path, numbers: list[int]) -> list[Path]:
    """Swap the staged recordings into ``out``; restore the old ones if a move fails."""
    out.mkdir(parents=True, exist_ok=True)
    old = staging / "old"
    old.mkdir()
    moved_old: list[Path] = []
    moved_new: list[Path] = []
    try:
        for path in existing_recordings(out):
            path.rename(old / path.name)
            moved_old.append(path)
        for number in numbers:
            target = out / recording_name(number)
            (staging / "new" / target.name).rename(target)
            moved_new.append(target)
    except BaseException:
        for target in moved_new:
            target.rename(staging / "new" / target.name)
        for path in moved_old:
            (old / path.name).rename(path)
        raise
    return [out / recording_name(n) for n in numbers]
