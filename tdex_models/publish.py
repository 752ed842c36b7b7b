"""Publish an encoder checkpoint to a Hub as a model repository, with its model card.

>>> publish_model(PublishModelConfig(repo_id="lab/tactile-cnn3", checkpoint="models/cnn3/best"))  # doctest: +SKIP

One commit holds the checkpoint's files, the card (`tdex_models.model_card`) and the loss
curve. As for datasets (`tdex_data.publish`), huggingface_hub sends only what differs from the
Hub's copy: the same checkpoint makes no commit, a changed one makes one new revision, and an
interrupted upload resumes without sending again the LFS objects that arrived.
"""

from __future__ import annotations

from pathlib import Path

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
from tdex_models.config import PublishModelConfig
from tdex_models.model_card import DEFAULT_TAGS, LOSS_PNG_PATH, loss_png, model_card_text, read_config


def model_files(checkpoint: Path, repo_id: str, tags: list[str], license: str | None) -> list[PlannedFile]:
    """Every file a publish of ``checkpoint`` sends, card and loss curve included, sorted by path."""
    read_config(checkpoint)
    files = plan_folder(checkpoint, ignore_patterns=[CARD_PATH, LOSS_PNG_PATH])
    curve = loss_png(checkpoint)
    if curve is not None:
        files.append(PlannedFile.from_bytes(LOSS_PNG_PATH, curve))
    card = model_card_text(checkpoint, repo_id, tags, license, with_loss=curve is not None)
    files.append(PlannedFile.from_bytes(CARD_PATH, card.encode("utf-8")))
    return sorted(files, key=lambda f: f.path_in_repo)


def publish_model(config: PublishModelConfig) -> PublishResult:
    """Publish a checkpoint (or, with ``dry_run``, list what would be sent)."""
    config.check()
    assert config.checkpoint is not None  # checked
    checkpoint = Path(config.checkpoint)
    branch = config.revision or DEFAULT_BRANCH
    files = model_files(checkpoint, config.repo_id, config.card_tags(DEFAULT_TAGS), config.license)
    result = compare_with_hub(config.repo_id, "model", branch, files, config.dry_run)
    if config.dry_run:
        return result

    from huggingface_hub import CommitOperationAdd, HfApi

    ensure_repo(config.repo_id, "model", config.private, config.revision)
    operations = [CommitOperationAdd(path_in_repo=f.path_in_repo, path_or_fileobj=f.source) for f in files]
    with hub_errors(config.repo_id):
        HfApi().create_commit(
            config.repo_id,
            operations,
            commit_message=f"Upload {checkpoint.name} with tdex",
            repo_type="model",
            revision=branch,
        )
    result.revision_after = branch_head(config.repo_id, "model", branch)
    return result
