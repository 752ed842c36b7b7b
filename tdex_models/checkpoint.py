"""Encoder checkpoints: ``model.safetensors`` (weights) beside ``config.json`` (how to rebuild it).

Three kinds share the format, told apart by ``config.json``'s ``kind``:

- ``tactile_encoder``: a `TactileEncoder` (architecture, shuffled-pad seed);
- ``image_encoder``: an `ImageEncoder` (backbone, input size, camera it was trained on);
- ``tactile_features``: a fitted `PcaFeatures` or `SumFeatures` (their arrays as tensors).

The JSON also holds the input normalisation, which network's weights were saved (online or
EMA target), the training data (dataset roots with a fingerprint of the stored column they
were trained on), the training options, the seed, the best loss and the library versions.
`load_encoder` rebuilds any of them in one call:

>>> encoder = load_encoder("outputs/models/tactile_cnn3/best")  # doctest: +SKIP
>>> encoder(torch.zeros(2, 720)).shape                          # doctest: +SKIP
torch.Size([2, 128])
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import torch
from safetensors.numpy import load_file as load_numpy
from safetensors.numpy import save_file as save_numpy
from safetensors.torch import load_file, save_file

from tdex_data.errors import ModelError
from tdex_data.ingest_meta import package_version
from tdex_models.encoders import EncoderSpec, TactileEncoder
from tdex_models.image_encoder import ImageEncoder, ImageEncoderSpec
from tdex_models.tactile_features import PcaFeatures, SumFeatures

WEIGHTS_FILE = "model.safetensors"
CONFIG_FILE = "config.json"
FORMAT_VERSION = 1
KINDS = ("tactile_encoder", "image_encoder", "tactile_features")
TACTILE_NORMALIZATION = "clamp +-1000, (v + 1000) / 2000; ImageNet mean/std for alexnet and resnet18"
IMAGE_NORMALIZATION = "RGB / 255, area-resized to image_size x image_size, ImageNet mean/std"
FEATURE_NORMALIZATION = "raw values (pca: centred on the fit data's mean; sum: z-scored with its mean/std)"

Encoder = TactileEncoder | ImageEncoder | PcaFeatures | SumFeatures


def _versions() -> dict[str, str]:
    return {name: package_version(name) for name in ("tdex", "torch", "torchvision", "lightly", "lerobot")}


def _write(folder: Path, header: dict[str, Any], info: dict[str, Any]) -> Path:
    config = {"format_version": FORMAT_VERSION, **header, "versions": _versions(), **info}
    (folder / CONFIG_FILE).write_text(json.dumps(config, indent=2) + "\n")
    return folder


def save_encoder(folder: Path, encoder: Encoder, info: dict[str, Any]) -> Path:
    """Write ``encoder`` and ``info`` (training data, options, loss...) into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if isinstance(encoder, PcaFeatures | SumFeatures):
        arrays = {k: np.ascontiguousarray(v) for k, v in vars(encoder).items()}
        save_numpy(arrays, str(folder / WEIGHTS_FILE))
        name = "pca" if isinstance(encoder, PcaFeatures) else "sum"
        header = {"kind": "tactile_features", "encoder": {"name": name}, "input_normalization": FEATURE_NORMALIZATION}
        return _write(folder, {**header, "feature_dim": encoder.dim}, info)
    tensors = {k: v.detach().cpu().contiguous() for k, v in encoder.state_dict().items()}
    save_file(tensors, str(folder / WEIGHTS_FILE))
    if isinstance(encoder, ImageEncoder):
        spec: dict[str, Any] = {
            "name": encoder.spec.name,
            "image_size": encoder.spec.image_size,
            "layer": encoder.spec.layer,
        }
        header = {"kind": "image_encoder", "encoder": spec, "input_normalization": IMAGE_NORMALIZATION}
    else:
        spec = {"name": encoder.spec.name, "shuffle_seed": encoder.spec.shuffle_seed, "layer": encoder.spec.layer}
        header = {"kind": "tactile_encoder", "encoder": spec, "input_normalization": TACTILE_NORMALIZATION}
    return _write(folder, {**header, "feature_dim": encoder.feature_dim}, info)


def read_config(folder: Path | str) -> dict[str, Any]:
    path = Path(folder) / CONFIG_FILE
    if not path.is_file() or not (Path(folder) / WEIGHTS_FILE).is_file():
        raise ModelError(folder, f"no {CONFIG_FILE} and {WEIGHTS_FILE} (not a tdex checkpoint?)")
    try:
        config = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ModelError(path, f"not valid JSON ({exc})") from exc
    if (
        not isinstance(config, dict)
        or config.get("format_version") != FORMAT_VERSION
        or config.get("kind") not in KINDS
    ):
        raise ModelError(path, f"not a tdex encoder checkpoint of format {FORMAT_VERSION}")
    return config


def load_encoder(folder: Path | str, device: str | torch.device = "cpu") -> Encoder:
    """The encoder (or fitted tactile feature) saved in ``folder``; networks come in eval mode."""
    config = read_config(folder)
    weights = Path(folder) / WEIGHTS_FILE
    spec = config["encoder"]
    if config["kind"] == "tactile_features":
        arrays = load_numpy(str(weights))
        return PcaFeatures(**arrays) if spec["name"] == "pca" else SumFeatures(**arrays)
    encoder: TactileEncoder | ImageEncoder
    if config["kind"] == "image_encoder":
        encoder = ImageEncoder(ImageEncoderSpec(spec["name"], spec["image_size"], spec.get("layer", "last")))
    else:
        encoder = TactileEncoder(EncoderSpec(spec["name"], spec["shuffle_seed"], spec.get("layer", "last")))
    encoder.load_state_dict(load_file(str(weights), device=str(device)))
    return encoder.to(device).eval()
