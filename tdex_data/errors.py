"""Exception types of tdex, one per family. Messages name the file, the field and the problem."""

from __future__ import annotations

from pathlib import Path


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


class AlignmentError(TdexError):
    """The streams of a recording cannot be aligned under the requested settings."""

    def __init__(self, recording: Path | str, problem: str):
        self.recording = str(recording)
        self.problem = problem
        super().__init__(f"{self.recording}: {problem}")


class DatasetError(TdexError):
    """A written dataset is missing, malformed or differs from what was ingested."""

    def __init__(self, root: Path | str, problem: str):
        self.root = str(root)
        self.problem = problem
        super().__init__(f"{self.root}: {problem}")


class ConfigError(TdexError):
    """An option or config file is invalid."""
