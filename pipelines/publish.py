"""`tdex publish` and `tdex publish-model`: a dataset or an encoder checkpoint to a Hub."""

from __future__ import annotations

from typing import TYPE_CHECKING

from tdex_data.hub_config import PublishConfig

if TYPE_CHECKING:
    from tdex_data.hub import PublishResult
    from tdex_models.config import PublishModelConfig


def _report(result: PublishResult) -> int:
    from huggingface_hub import constants

    print(result.plan())
    print(result.summary())
    if not result.dry_run:
        prefix = "datasets/" if result.repo_type == "dataset" else ""
        print(f"{constants.ENDPOINT}/{prefix}{result.repo_id}/tree/{result.branch}")
    return 0


def run_dataset(config: PublishConfig) -> int:
    from tdex_data.publish import publish_dataset

    return _report(publish_dataset(config))


def run_model(config: PublishModelConfig) -> int:
    from tdex_models.publish import publish_model

    return _report(publish_model(config))
