"""Fixtures of the viewer tests: one small ingested play dataset with a camera."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="package")
def dataset(raw_factory, tmp_path_factory):
    return raw_factory.dataset(tmp_path_factory.mktemp("viz") / "play", recordings=2, seconds=6.0, cameras=1)
