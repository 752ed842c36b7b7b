"""Publish a tdex dataset to a Hub with LeRobot's own ``push_to_hub``.

>>> result = publish_dataset(PublishConfig(repo_id="lab/play", root="ds/play"))  # doctest: +SKIP
>>> result.summary()                                                             # doctest: +SKIP
'lab/play: 1 new, 0 changed, 15 unchanged -> revision 3f2a... (new); tag v3.0 -> 3f2a...'

What is sent: every file of the dataset root that ``push_to_hub`` sends (all but ``images/``,
the staging images of LeRobot's writer), the tactile layout figure, and the dataset card
(`tdex_data.dataset_card`). The dataset is validated first and never modified: the figure
joins the files in a temporary folder of symbolic links, which is what ``push_to_hub`` uploads.

Re-running is safe. huggingface_hub compares every file with the Hub's copy before a commit, so
the same content makes no commit (the ``v3.0`` tag LeRobot needs is re-pointed at the same
revision), changed content makes one new revision, and an interrupted upload resumes: the LFS
objects that reached the Hub before the interruption are not sent again.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from tdex_data.dataset_card import DEFAULT_TAGS, LAYOUT_PNG_PATH, card_fields, dataset_card
from tdex_data.errors import HubError
from tdex_data.hub import (
    CARD_PATH,
    DEFAULT_BRANCH,
    PlannedFile,
    PublishResult,
    branch_head,
    compare_with_hub,
    ensure_repo,
    hub_errors,
    plan_folder,
)
from tdex_data.hub_config import PublishConfig
from tdex_data.layout_figure import tactile_layout_png

LEROBOT_IGNORE = ("images/",)  # what push_to_hub leaves out (the writer's staging images)


def dataset_files(root: Path, repo_id: str, tags: list[str], license: str | None) -> list[PlannedFile]:
    """Every file a publish of ``root`` sends, card and layout figure included, sorted by path."""
    files = plan_folder(root, ignore_patterns=[*LEROBOT_IGNORE, CARD_PATH, LAYOUT_PNG_PATH])
    card = str(dataset_card(root, repo_id, tags, license))  # exactly what push_to_hub writes as README.md
    files += [
        PlannedFile.from_bytes(LAYOUT_PNG_PATH, tactile_layout_png()),
        PlannedFile.from_bytes(CARD_PATH, card.encode("utf-8")),
    ]
    return sorted(files, key=lambda f: f.path_in_repo)


def _stage(files: list[PlannedFile], folder: Path) -> None:
    """Links to the dataset's files (bytes for made ones) under ``folder``; the card is pushed by LeRobot."""
    for f in files:
        if f.path_in_repo == CARD_PATH:
            continue
        target = folder / f.path_in_repo
        target.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(f.source, bytes):
            target.write_bytes(f.source)
        else:
            os.symlink(Path(f.source).resolve(), target)


def publish_dataset(config: PublishConfig) -> PublishResult:
    """Validate and publish a dataset (or, with ``dry_run``, list what would be sent)."""
    from tdex_data.validate import validate

    config.check()
    assert config.root is not None  # checked
    root = Path(config.root)
    validate(root).raise_for_problems()
    branch = config.revision or DEFAULT_BRANCH
    tags = config.card_tags(DEFAULT_TAGS)
    files = dataset_files(root, config.repo_id, tags, config.license)
    result = compare_with_hub(config.repo_id, "dataset", branch, files, config.dry_run)
    if config.dry_run:
        return result

    from lerobot.datasets.lerobot_dataset import CODEBASE_VERSION, LeRobotDataset

    ensure_repo(config.repo_id, "dataset", config.private, config.revision)
    with tempfile.TemporaryDirectory(prefix="tdex-publish-") as staging:
        _stage(files, Path(staging))
        dataset = LeRobotDataset(config.repo_id, root=staging)
        with hub_errors(config.repo_id):
            try:
                dataset.push_to_hub(
                    branch=config.revision,
                    tags=tags,
                    license=config.license,
                    private=True if config.private else None,
                    **card_fields(root, config.repo_id),
                )
            except ValueError as exc:  # the Hub's card validation answers 400 with its reason
                raise HubError(config.repo_id, f"the Hub rejected the dataset card: {exc}") from exc
    result.revision_after = branch_head(config.repo_id, "dataset", branch)
    result.tag = CODEBASE_VERSION
    return result
