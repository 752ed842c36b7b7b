"""Exception types of tdex, one per family. Messages name the file, the field and the problem.

Every error can be pickled (``__reduce__`` rebuilds it from its fields), so an error raised in
an ingestion worker process reaches the main process as itself, with its one-line message.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


class TdexError(Exception):
    """Base of every error tdex raises on purpose; the CLI prints it as one line."""


class RawFormatError(TdexError):
    """A raw recording is missing, unreadable or not in the Open-Teach layout."""

    def __init__(self, recording: Path | str, file: str | None, problem: str):
        self.recording = str(recording)
        self.file = file
        self.problem = problem
        where = f"{self.recording}/{file}" if file else self.recording
        super().__init__(f"{where}: {problem}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.recording, self.file, self.problem))


class AlignmentError(TdexError):
    """The streams of a recording cannot be aligned under the requested settings."""

    def __init__(self, recording: Path | str, problem: str):
        self.recording = str(recording)
        self.problem = problem
        super().__init__(f"{self.recording}: {problem}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.recording, self.problem))


class DatasetError(TdexError):
    """A written dataset is missing, malformed or differs from what was ingested."""

    def __init__(self, root: Path | str, problem: str):
        self.root = str(root)
        self.problem = problem
        super().__init__(f"{self.root}: {problem}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.root, self.problem))


class ConfigError(TdexError):
    """An option or config file is invalid."""


class ModelError(TdexError):
    """An encoder checkpoint or kNN index is missing, malformed or of the wrong kind."""

    def __init__(self, path: Path | str, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.path, self.problem))


class HubError(TdexError):
    """Publishing to (or reading from) a Hub failed: the repo, and what went wrong."""

    def __init__(self, repo_id: str, problem: str):
        self.repo_id = repo_id
        self.problem = problem
        super().__init__(f"{repo_id}: {problem}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.repo_id, self.problem))
