"""The model card of a published encoder checkpoint, from its ``config.json``.

Rendered from ``datasets/templates/model_card.md``: what the encoder is, its input and output,
the training data fingerprints, the loss per epoch (also drawn: `LOSS_PNG_PATH`), every training
option and how to load it. Holds no time of publishing, so one checkpoint gives one card.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from tdex_data.config import DESCRIPTORS_DIR
from tdex_data.errors import DatasetError, ModelError
from tdex_data.ingest_meta import read_ingest_meta

TEMPLATE = DESCRIPTORS_DIR / "templates" / "model_card.md"
LOSS_PNG_PATH = "loss_curve.png"  # where the loss figure goes in the repo
DEFAULT_TAGS = ("tdex", "t-dex", "tactile", "robotics", "dexterous-manipulation")
KIND_TEXT = {
    "tactile_encoder": (
        "Tactile encoder",
        "A BYOL-pre-trained encoder of the 720 XELA tactile values of an Allegro hand.",
    ),
    "image_encoder": ("Image encoder", "A BYOL-pre-trained encoder of camera frames of dexterous manipulation."),
    "tactile_features": ("Tactile features", "A fitted, non-learned tactile representation (an ablation of T-Dex)."),
}
INPUT_SHAPES = {
    "tactile_encoder": "(N, 720) raw tactile",
    "tactile_features": "(N, 720) raw tactile",
    "image_encoder": "(N, H, W, 3) uint8 RGB",
}


def read_config(checkpoint: Path) -> dict[str, Any]:
    """A checkpoint's ``config.json``; `ModelError` when it is missing or not a tdex checkpoint."""
    from tdex_models.checkpoint import CONFIG_FILE, KINDS, WEIGHTS_FILE

    path = Path(checkpoint) / CONFIG_FILE
    if not (Path(checkpoint) / WEIGHTS_FILE).is_file() or not path.is_file():
        raise ModelError(checkpoint, f"not a checkpoint folder ({CONFIG_FILE} and {WEIGHTS_FILE} expected)")
    try:
        config = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ModelError(path, f"cannot be read ({exc})") from exc
    if not isinstance(config, dict) or config.get("kind") not in KINDS:
        raise ModelError(path, f"kind must be one of {', '.join(KINDS)}")
    return config


def _dataset_rows(config: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for entry in config.get("training", {}).get("datasets", []):
        fingerprint_kind = next((k for k in ("tactile_sha256", "videos_sha256") if k in entry), None)
        repo_id = None
        root = Path(entry["root"])
        if (root / "meta").is_dir():  # the repo id the dataset was ingested under, when it is still here
            try:
                repo_id = read_ingest_meta(root)["settings"]["repo_id"]
            except (DatasetError, KeyError):  # not a tdex dataset any more: the card just omits the id
                repo_id = None
        rows.append(
            {
                "name": root.name,
                "repo_id": repo_id,
                "frames": entry.get("frames", "?"),
                "fingerprint_kind": (fingerprint_kind or "sha256").replace("_sha256", " sha256"),
                "fingerprint": entry.get(fingerprint_kind, "not recorded") if fingerprint_kind else "not recorded",
            }
        )
    return rows


def model_card_text(checkpoint: Path, repo_id: str, tags: list[str], license: str | None, with_loss: bool) -> str:
    """The card's Markdown (YAML header included)."""
    from huggingface_hub import ModelCard, ModelCardData

    config = read_config(checkpoint)
    title, what = KIND_TEXT[config["kind"]]
    card_data = ModelCardData(license=license, library_name="tdex", tags=list(tags), pipeline_tag="feature-extraction")
    card = ModelCard.from_template(
        card_data,
        template_str=TEMPLATE.read_text(),
        title=f"{title}: {config['encoder']['name']}",
        what=what,
        config=config,
        repo_id=repo_id,
        datasets=_dataset_rows(config),
        options=config.get("training", {}).get("options", {}),
        loss_png=LOSS_PNG_PATH if with_loss else None,
        input_shape=INPUT_SHAPES[config["kind"]],
    )
    return str(card)


def loss_png(checkpoint: Path) -> bytes | None:
    """The loss curve of a trained encoder, or None for fitted features (no loss)."""
    from tdex_models.plots import loss_curve_png

    config = read_config(checkpoint)
    losses = config.get("losses")
    if not losses:
        return None
    return loss_curve_png(
        [float(x) for x in losses], config.get("epoch"), f"BYOL pre-training: {config['encoder']['name']}"
    )
