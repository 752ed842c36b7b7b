"""`tdex index`: embed every frame of demo datasets into a kNN index folder."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from tdex_data.errors import ConfigError
from tdex_models.config import IndexConfig


def run(config: IndexConfig) -> int:
    from tdex_models.index import build_index

    out = Path(config.out)
    if out.exists() and not config.overwrite:
        raise ConfigError(f"{out}: exists; pass --overwrite to replace it")
    if config.tactile_encoder is None and config.image_encoder is None:
        raise ConfigError("give --tactile-encoder and/or --image-encoder (checkpoint folders of tdex train)")
    index = build_index(config.roots(), config.tactile_encoder, config.image_encoder, config.camera)
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".tdex-index-", dir=out.parent))
    try:
        index.save(staging)
        if out.exists():
            shutil.rmtree(out)
        staging.rename(out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    dims = ", ".join(f"{m} {v.shape[1]}" for m, v in index.features.items())
    print(f"indexed {len(index)} frames of {len(config.roots())} dataset(s) -> {out} ({dims})")
    return 0
