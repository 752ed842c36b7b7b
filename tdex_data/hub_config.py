"""Options of `tdex publish` and `tdex publish-model`, importable without huggingface_hub."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from tdex_data.errors import ConfigError

REPO_ID = re.compile(r"^[A-Za-z0-9][\w.-]*/[\w.-]+$")  # USER/NAME, as the Hub spells repo ids
DEFAULT_LICENSE = "apache-2.0"  # LeRobot's push_to_hub default


@dataclass
class HubOptions:
    """Where a publish goes and how: shared by datasets and models."""

    # the Hub repository, USER/NAME (the Hub is HF_ENDPOINT, huggingface.co by default; token from HF_TOKEN)
    repo_id: str = field(metadata={"help": "Hub repository USER/NAME"})
    # create the repository private (an existing repository keeps its visibility)
    private: bool = field(default=False, metadata={"help": "create the repository private"})
    # extra card tags, comma-separated (tdex's own tags are always added)
    tags: str = field(default="", metadata={"help": "extra card tags, comma-separated"})
    # license identifier of the card (https://huggingface.co/docs/hub/repositories-licenses)
    license: str = field(default=DEFAULT_LICENSE, metadata={"help": "license identifier for the card"})
    # branch to publish to (created from main when missing); default main
    revision: str | None = field(default=None, metadata={"help": "branch to publish to; None: main"})
    # list what would be uploaded (new / changed / unchanged, with sizes) and upload nothing
    dry_run: bool = field(default=False, metadata={"help": "list what would be uploaded, upload nothing"})

    def check(self) -> None:
        if not REPO_ID.match(self.repo_id):
            raise ConfigError(f"--repo-id must look like USER/NAME, got {self.repo_id!r}")

    def card_tags(self, defaults: tuple[str, ...]) -> list[str]:
        """``defaults`` then the ``--tags`` not among them, in order."""
        extra = [tag.strip() for tag in self.tags.split(",") if tag.strip()]
        return list(dict.fromkeys([*defaults, *extra]))


@dataclass
class PublishConfig(HubOptions):
    """Options of `tdex publish`: a dataset written by `tdex ingest`."""

    # the dataset to publish (validated first: a dataset with defects is not published)
    root: Path | None = field(default=None, metadata={"help": "dataset root (or DATASET_ROOT)"})

    def check(self) -> None:
        super().check()
        if self.root is None:
            raise ConfigError("give the dataset: tdex publish DATASET_ROOT --repo-id=USER/NAME")
