"""Shared fixtures. Hugging Face caches go to a per-session temporary folder, offline.

The environment is set before anything imports huggingface_hub or lerobot, which read it at
import time.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

_CACHE = Path(tempfile.mkdtemp(prefix="tdex-tests-hf-"))
os.environ["HF_HOME"] = str(_CACHE / "hf")
os.environ["HF_LEROBOT_HOME"] = str(_CACHE / "lerobot")
os.environ["HF_HUB_OFFLINE"] = "1"
os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering of tdex_sim; read when mujoco is imported

import pytest  # noqa: E402

from tests.fixtures.hub_server import LocalHub  # noqa: E402
from tests.fixtures.recordings import RawFactory  # noqa: E402


@pytest.fixture(scope="session")
def raw_factory(tmp_path_factory: pytest.TempPathFactory) -> RawFactory:
    """Builds (and caches) synthetic raw recording sets; copy before damaging one."""
    return RawFactory(tmp_path_factory.mktemp("raw"))


@pytest.fixture
def hub(tmp_path: Path):
    """A Hub-compatible server on 127.0.0.1 (tests.fixtures.hub_server), stopped after the test."""
    with LocalHub(tmp_path / "hub-storage") as server:
        yield server
        assert not server.server_errors, server.server_errors[0]
