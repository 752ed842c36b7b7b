"""Encoder checkpoints: ``model.safetensors`` (weights) beside ``config.json`` (how to rebuild it).

The JSON holds the encoder spec (architecture, shuffled-pad seed), the input normalisation,
which network's weights were saved (online or EMA target), the training data (dataset roots
with a fingerprint of their stored tactile column), the training options, the seed, the best
loss and the library versions. `load_encoder` rebuilds a `TactileEncoder` in one call.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import torch
from safetensors.torch import load_file, save_file

from tdex_data.ingest_meta import package_version
from tdex_models.encoders import EncoderSpec, TactileEncoder

WEIGHTS_FILE = "model.safetensors"
CONFIG_FILE = "config.json"
FORMAT_VERSION = 1
NORMALIZATION = "clamp +-1000, (v + 1000) / 2000; ImageNet mean/std for alexnet and resnet18"


def save_encoder(folder: Path, encoder: TactileEncoder, info: dict[str, Any]) -> Path:
    """Write ``encoder`` and ``info`` (training data, options, loss...) into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    tensors = {k: v.detach().cpu().contiguous() for k, v in encoder.state_dict().items()}
    save_file(tensors, str(folder / WEIGHTS_FILE))
    config = {
        "format_version": FORMAT_VERSION,
        "kind": "tactile_encoder",
        "encoder": {"name": encoder.spec.name, "shuffle_seed": encoder.spec.shuffle_seed},
        "feature_dim": encoder.feature_dim,
        "input_normalization": NORMALIZATION,
        "versions": {name: package_version(name) for name in ("tdex", "torch", "torchvision", "lightly", "lerobot")},
        **info,
    }
    (folder / CONFIG_FILE).write_text(json.dumps(config, indent=2) + "\n")
    return folder


def read_config(folder: Path) -> dict[str, Any]:
    path = Path(folder) / CONFIG_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no encoder config (not a tdex checkpoint?)")
    config = json.loads(path.read_text())
    if config.get("format_version") != FORMAT_VERSION or config.get("kind") != "tactile_encoder":
        raise ValueError(f"{path}: not a tdex tactile-encoder checkpoint of format {FORMAT_VERSION}")
    return dict(config)


def load_encoder(folder: Path | str, device: str | torch.device = "cpu") -> TactileEncoder:
    """The encoder saved in ``folder``, in eval mode."""
    config = read_config(Path(folder))
    spec = EncoderSpec(config["encoder"]["name"], config["encoder"]["shuffle_seed"])
    encoder = TactileEncoder(spec)
    encoder.load_state_dict(load_file(str(Path(folder) / WEIGHTS_FILE), device=str(device)))
    return encoder.to(device).eval()
