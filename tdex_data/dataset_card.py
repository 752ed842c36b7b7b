"""The dataset card of a published tdex dataset.

LeRobot's own card (``create_lerobot_dataset_card``: YAML header with the ``LeRobot`` tag and
the parquet config, ``meta/info.json``, citation) is kept, so the Hub shows a dataset like any
other LeRobot dataset; tdex fills its description from ``datasets/templates/dataset_card.md``
with what only ``meta/tdex_ingest.json`` knows: sensors and measured stream rates, the tactile
layout (figure `LAYOUT_PNG_PATH`, uploaded beside the data), the subsampling rule, frame counts
before and after, the source recordings, and how to load the data with LeRobot and tdex.

The card holds no time of publishing, so the same dataset always gives the same card bytes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from tdex_data.config import DESCRIPTORS_DIR, descriptor
from tdex_data.contract import (
    ARM_STREAM,
    FEATURE_DESCRIPTIONS,
    HAND_COMMAND_STREAM,
    HAND_STREAM,
    TACTILE_STREAM,
    camera_key,
    camera_stream_name,
)
from tdex_data.errors import DatasetError
from tdex_data.ingest_meta import read_ingest_meta

TEMPLATE = DESCRIPTORS_DIR / "templates" / "dataset_card.md"
LAYOUT_PNG_PATH = "tdex/tactile_layout.png"  # where the layout figure goes in the repo
DEFAULT_TAGS = ("tdex", "tactile", "dexterous-manipulation", "allegro-hand", "xela", "t-dex")
PAPER_URL = "https://arxiv.org/abs/2303.12076"
CITATION = """@article{guzey2023dexterity,
  title={Dexterity from Touch: Self-Supervised Pre-Training of Tactile Representations with Robotic Play},
  author={Guzey, Irmak and Evans, Ben and Chintala, Soumith and Pinto, Lerrel},
  journal={arXiv preprint arXiv:2303.12076},
  year={2023}
}"""

STREAM_CONTENTS = {  # what each raw stream carries, for the card's sensor table
    TACTILE_STREAM.name: ("XELA uSkin, 15 pads x 16 taxels x 3 axes", "720"),
    HAND_STREAM.name: ("Allegro hand joint positions, velocities, efforts", "16 + 16 + 16"),
    HAND_COMMAND_STREAM.name: ("Allegro commanded joint positions", "16"),
    ARM_STREAM.name: ("Kinova end-effector position and orientation", "3 + 4"),
}


def _streams(meta: dict[str, Any], info: dict[str, Any]) -> list[dict[str, Any]]:
    """One row per raw stream: what it holds and its rate measured over all recordings."""
    seconds = sum(rec["span"]["seconds"] for rec in meta["recordings"]) or float("nan")
    rows = {name: sum(rec["source_rows"][name] for rec in meta["recordings"]) for name in STREAM_CONTENTS}
    streams = [
        {"name": name, "what": what, "size": size, "hz": rows[name] / seconds}
        for name, (what, size) in STREAM_CONTENTS.items()
    ]
    for camera in meta["cameras"]:
        name = camera_stream_name(camera)
        height, width, _ = info["features"][camera_key(camera)]["shape"]
        frames = sum(rec["source_rows"][name] for rec in meta["recordings"])
        streams.append({"name": name, "what": "RGB camera", "size": f"{height}x{width}x3", "hz": frames / seconds})
    return streams


def _subsampling(settings: dict[str, Any]) -> str:
    if settings["rule"] == "none":
        return "none: every aligned tactile sample is a frame"
    return (
        f"`{settings['rule']}`, threshold {settings['threshold_cm']:g} cm: a frame is kept once the arm or a "
        "fingertip has moved that far since the last kept frame (T-Dex: 1 cm for play, 2 cm for demonstrations)"
    )


def card_context(root: Path | str, repo_id: str) -> dict[str, Any]:
    """The values the card template is rendered with, read from the dataset's metadata."""
    root = Path(root)
    meta = read_ingest_meta(root)
    info_path = root / "meta" / "info.json"
    try:
        info = json.loads(info_path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise DatasetError(root, f"meta/info.json cannot be read ({exc})") from exc
    settings = meta["settings"]
    encoder = meta["video_encoder"]
    description = descriptor(settings["kind"]).get("description", "")
    features = [
        {"key": key, "dtype": ft["dtype"], "shape": tuple(ft["shape"]), "meaning": FEATURE_DESCRIPTIONS.get(key, "")}
        for key, ft in info["features"].items()
        if key in FEATURE_DESCRIPTIONS or key.startswith("observation.images.")
    ]
    for feature in features:
        if feature["key"].startswith("observation.images."):
            feature["meaning"] = "the camera frame of that step (video)"
    return {
        "repo_id": repo_id,
        "description": description,
        "settings": settings,
        "totals": meta["totals"],
        "recordings": meta["recordings"],
        "cameras": meta["cameras"],
        "versions": meta["versions"],
        "info": info,
        "codebase_version": info["codebase_version"],
        "streams": _streams(meta, info),
        "subsampling": _subsampling(settings),
        "video": f"{encoder['vcodec']} {encoder['pix_fmt']} "
        + " ".join(f"{k}={v}" for k, v in encoder["options"].items()),
        "features": features,
        "layout_png": LAYOUT_PNG_PATH,
    }


def render_description(root: Path | str, repo_id: str) -> str:
    """The tdex part of the card (Markdown), from ``datasets/templates/dataset_card.md``."""
    import jinja2

    template = jinja2.Template(TEMPLATE.read_text(), undefined=jinja2.StrictUndefined, keep_trailing_newline=True)
    return template.render(**card_context(root, repo_id)).strip() + "\n"


def dataset_card(root: Path | str, repo_id: str, tags: list[str], license: str | None) -> Any:
    """The whole card as a ``huggingface_hub.DatasetCard``: LeRobot's card with tdex's description."""
    from lerobot.datasets.dataset_metadata import LeRobotDatasetMetadata
    from lerobot.datasets.utils import create_lerobot_dataset_card

    info = LeRobotDatasetMetadata(repo_id, root=root).info
    fields = card_fields(root, repo_id)
    return create_lerobot_dataset_card(tags=tags, dataset_info=info, license=license, repo_id=repo_id, **fields)


def card_fields(root: Path | str, repo_id: str) -> dict[str, str]:
    """The fields of LeRobot's card template that tdex fills (``push_to_hub(**card_kwargs)``)."""
    return {
        "dataset_description": render_description(root, repo_id),
        "paper": PAPER_URL,
        "citation_bibtex": CITATION,
    }
