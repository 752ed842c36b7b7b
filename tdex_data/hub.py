"""What a publish would send to a Hub, compared with what the Hub already holds.

A publish is a list of `PlannedFile`s (path in the repo, size, and both ids the Hub knows a
file by: the git blob sha1 of a regular file, the sha256 of an LFS file). Asking the Hub for
the ids it holds at a revision (``paths-info``) tells each file apart as ``new``, ``changed`` or
``unchanged``: that is what ``--dry-run`` prints, and the same comparison huggingface_hub makes
before a commit, so an unchanged publish makes no commit at all.

Hub failures become one-line `HubError`s through `hub_errors`.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from tdex_data.errors import HubError

CARD_PATH = "README.md"  # the repository card
DEFAULT_BRANCH = "main"
PATHS_INFO_BATCH = 500  # paths per paths-info request (the Hub caps the request size)
STATUSES = ("new", "changed", "unchanged")


@dataclass(frozen=True)
class PlannedFile:
    """One file of a publish: where it goes, its size and ids, and where its bytes come from."""

    path_in_repo: str
    size: int
    sha256: str  # the LFS id
    git_sha1: str  # the git blob id of a regular file
    source: Path | bytes  # a file on disk, or bytes made at publish time (card, figures)

    @classmethod
    def from_bytes(cls, path_in_repo: str, data: bytes) -> PlannedFile:
        sha256, git_sha1 = _ids(iter([data]), len(data))
        return cls(path_in_repo, len(data), sha256, git_sha1, data)

    @classmethod
    def from_path(cls, path_in_repo: str, path: Path) -> PlannedFile:
        size = path.stat().st_size
        with path.open("rb") as f:
            sha256, git_sha1 = _ids(iter(lambda: f.read(1 << 20), b""), size)
        return cls(path_in_repo, size, sha256, git_sha1, path)


def _ids(chunks: Iterator[bytes], size: int) -> tuple[str, str]:
    sha256 = hashlib.sha256()
    git = hashlib.sha1(f"blob {size}\0".encode())  # git's blob id, what the Hub reports for regular files
    for chunk in chunks:
        sha256.update(chunk)
        git.update(chunk)
    return sha256.hexdigest(), git.hexdigest()


@dataclass
class PublishResult:
    """What a publish (or a dry run) found and did."""

    repo_id: str
    repo_type: str
    branch: str
    files: list[PlannedFile]
    status: dict[str, str] | None  # per file before publishing; None: the repository or branch did not exist
    revision_before: str | None  # the branch head before publishing
    revision_after: str | None  # the branch head after publishing; None for a dry run
    tag: str | None = None  # the version tag LeRobot loads (datasets only)
    compared: bool = True  # False: offline, so the files were not compared with the Hub's

    @property
    def dry_run(self) -> bool:
        return self.revision_after is None

    @property
    def new_revision(self) -> bool:
        return not self.dry_run and self.revision_after != self.revision_before

    def counts(self) -> dict[str, int]:
        status = self.status or {}
        return {s: sum(status.get(f.path_in_repo, "new") == s for f in self.files) for s in STATUSES}

    def plan(self) -> str:
        return format_plan(self.files, self.status)

    def summary(self) -> str:
        counts = ", ".join(f"{n} {s}" for s, n in self.counts().items())
        if self.dry_run:
            unknown = "" if self.compared else " (HF_HUB_OFFLINE: not compared with the Hub, every file counted new)"
            return f"{self.repo_id} ({self.branch}): would upload {counts}{unknown}; dry run, nothing sent"
        what = "new" if self.new_revision else "unchanged: this content is already published"
        line = f"{self.repo_id} ({self.branch}): {counts} -> revision {self.revision_after} ({what})"
        return line + (f"; tag {self.tag} -> {self.revision_after}" if self.tag else "")


def branch_head(repo_id: str, repo_type: str, branch: str) -> str | None:
    """The commit a branch points at, or None when the repository or the branch does not exist."""
    from huggingface_hub import HfApi
    from huggingface_hub.errors import RepositoryNotFoundError, RevisionNotFoundError

    with hub_errors(repo_id):
        try:
            return HfApi().repo_info(repo_id, repo_type=repo_type, revision=branch).sha
        except (RepositoryNotFoundError, RevisionNotFoundError):
            return None


def ensure_repo(repo_id: str, repo_type: str, private: bool, branch: str | None) -> None:
    """Create the repository (kept as it is when it exists) and ``branch`` from main when missing.

    A private publish never goes to an existing public repository: that is a `HubError`.
    """
    from huggingface_hub import HfApi

    api = HfApi()
    with hub_errors(repo_id):
        api.create_repo(repo_id, repo_type=repo_type, private=True if private else None, exist_ok=True)
        if private and not api.repo_info(repo_id, repo_type=repo_type).private:
            raise HubError(repo_id, "exists and is public; --private only applies to a new repository (nothing sent)")
        if branch and branch != DEFAULT_BRANCH:
            api.create_branch(repo_id, branch=branch, revision=DEFAULT_BRANCH, repo_type=repo_type, exist_ok=True)


def plan_folder(folder: Path, ignore_patterns: Iterable[str] = ()) -> list[PlannedFile]:
    """Every file under ``folder`` that ``upload_folder`` would send with these ignore patterns.

    The filter is huggingface_hub's own (its default ignores of ``.git`` and caches included), so
    the plan and the upload agree.
    """
    from huggingface_hub.utils import DEFAULT_IGNORE_PATTERNS, filter_repo_objects

    folder = Path(folder)
    files = {p.relative_to(folder).as_posix(): p for p in sorted(folder.glob("**/*")) if p.is_file()}
    kept = filter_repo_objects(files, ignore_patterns=[*ignore_patterns, *DEFAULT_IGNORE_PATTERNS])
    return [PlannedFile.from_path(relpath, files[relpath]) for relpath in kept]


def hub_offline() -> bool:
    """Whether huggingface_hub is in offline mode (``HF_HUB_OFFLINE=1``)."""
    from huggingface_hub import constants

    return bool(constants.is_offline_mode())


def compare_with_hub(
    repo_id: str, repo_type: str, branch: str, files: list[PlannedFile], dry_run: bool
) -> PublishResult:
    """The result of a publish before anything is sent: each file's status and the branch head."""
    if hub_offline():
        if not dry_run:
            raise HubError(repo_id, "HF_HUB_OFFLINE is set: cannot publish offline (--dry-run works offline)")
        return PublishResult(repo_id, repo_type, branch, files, None, None, None, compared=False)
    status = remote_status(repo_id, repo_type, branch, files)
    before = branch_head(repo_id, repo_type, branch) if status is not None else None
    return PublishResult(repo_id, repo_type, branch, files, status, before, None)


def remote_status(
    repo_id: str, repo_type: str, revision: str | None, files: list[PlannedFile]
) -> dict[str, str] | None:
    """``path -> new|changed|unchanged`` against the Hub's ``revision``; None when the repo is absent."""
    from huggingface_hub import HfApi
    from huggingface_hub.errors import RepositoryNotFoundError, RevisionNotFoundError
    from huggingface_hub.hf_api import RepoFile

    api = HfApi()
    remote: dict[str, RepoFile] = {}
    with hub_errors(repo_id):
        try:
            for start in range(0, len(files), PATHS_INFO_BATCH):
                batch = [f.path_in_repo for f in files[start : start + PATHS_INFO_BATCH]]
                infos = api.get_paths_info(repo_id, batch, revision=revision, repo_type=repo_type)
                remote.update({i.path: i for i in infos if isinstance(i, RepoFile)})
        except (RepositoryNotFoundError, RevisionNotFoundError):
            return None
    status = {}
    for f in files:
        held = remote.get(f.path_in_repo)
        if held is None:
            status[f.path_in_repo] = "new"
        else:
            same = held.lfs.sha256 == f.sha256 if held.lfs is not None else held.blob_id == f.git_sha1
            status[f.path_in_repo] = "unchanged" if same else "changed"
    return status


def format_size(size: float) -> str:
    for unit in ("B", "kB", "MB", "GB"):
        if size < 1000 or unit == "GB":
            return f"{size:.0f} {unit}" if unit == "B" else f"{size:.1f} {unit}"
        size /= 1000
    raise AssertionError("unreachable")


def format_plan(files: list[PlannedFile], status: dict[str, str] | None) -> str:
    """The files of a publish, one per line with size and status, then the totals per status."""
    lines = []
    width = max((len(f.path_in_repo) for f in files), default=10)
    for f in files:
        state = status[f.path_in_repo] if status is not None else "new"
        lines.append(f"  {state:<9} {f.path_in_repo:<{width}}  {format_size(f.size):>9}")
    totals = []
    for state in STATUSES:
        chosen = [f for f in files if (status or {}).get(f.path_in_repo, "new") == state]
        if chosen:
            totals.append(f"{len(chosen)} {state} ({format_size(sum(f.size for f in chosen))})")
    lines.append("  " + ", ".join(totals))
    return "\n".join(lines)


@contextmanager
def hub_errors(repo_id: str) -> Iterator[None]:
    """Turn huggingface_hub's HTTP and network errors into a one-line `HubError`."""
    import httpx
    from huggingface_hub import constants
    from huggingface_hub.errors import HfHubHTTPError, HFValidationError

    try:
        yield
    except HFValidationError as exc:
        raise HubError(repo_id, f"invalid repo id or revision ({exc})") from exc
    except HfHubHTTPError as exc:
        first_line = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise HubError(repo_id, first_line) from exc
    except httpx.HTTPError as exc:
        raise HubError(repo_id, f"cannot reach the Hub at {constants.ENDPOINT} ({type(exc).__name__}: {exc})") from exc
