"""A kNN index of demonstration frames: features per modality, frame ids and next-step actions.

`build_index` embeds every frame of one or more demo datasets:

| modality | from | D |
|---|---|---|
| ``image`` | a camera frame through an image encoder | 512 (ResNet-18) |
| ``tactile`` | ``observation.tactile`` through a tactile encoder or fitted feature | encoder's |
| ``arm`` | arm position and quaternion (``observation.state[16:23]``) | 7 |
| ``fingertips`` | ``observation.fingertips`` | 12 |
| ``torque`` | ``observation.effort`` | 16 |

Each frame keeps its id (dataset, episode, frame index) and the action a policy executes when
it retrieves that frame: the ``action`` of the next frame of the same episode (the original code
stepped from the last frame of one demonstration into the first of the next; here the last
frame of an episode has no next action and is never returned by a policy).

`FrameIndex.save` writes a folder (``index.json`` + ``features.safetensors``) that
`load_index` reads back in one call:

>>> index = load_index("outputs/index")          # doctest: +SKIP
>>> index.features["tactile"].shape, len(index)  # doctest: +SKIP
((146, 128), 146)
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from safetensors.numpy import load_file, save_file
from tqdm import tqdm

from tdex_data.camera_frames import camera_frames_of_episodes
from tdex_data.contract import ACTION, EFFORT, FINGERTIPS, NUM_HAND_JOINTS, STATE, TACTILE
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import DatasetError, ModelError
from tdex_data.ingest_meta import column_digest, package_version
from tdex_models.checkpoint import Encoder, load_encoder, read_config
from tdex_models.encoders import FeatureEncoder
from tdex_models.image_encoder import ImageEncoder
from tdex_models.tactile_features import PcaFeatures, SumFeatures

MODALITIES = ("image", "tactile", "arm", "fingertips", "torque")
INDEX_FILE = "index.json"
ARRAYS_FILE = "features.safetensors"
FORMAT_VERSION = 1
EMBED_BATCH = 128  # frames per encoder forward pass
ARM_SLICE = slice(NUM_HAND_JOINTS, None)  # arm xyz + quaternion inside observation.state


@dataclass
class FrameIndex:
    """Features of every indexed frame; row i of every array is the same frame."""

    features: dict[str, np.ndarray]  # modality -> (N, D) float32
    dataset: np.ndarray  # (N,) int64: which of info["datasets"]
    episode: np.ndarray  # (N,) int64: episode_index in that dataset
    frame: np.ndarray  # (N,) int64: frame_index in that episode
    next_action: np.ndarray  # (N, 23) float32: action of the next frame of the episode (NaN for the last)
    info: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.frame)

    @property
    def has_next(self) -> np.ndarray:
        """(N,) bool: frames with a next step in their episode (the ones a policy may act from)."""
        return ~np.isnan(self.next_action).any(axis=1)

    def episode_keys(self) -> np.ndarray:
        """(N,) int64 unique per (dataset, episode): the unit of leave-one-demonstration-out."""
        return self.dataset * (int(self.episode.max(initial=0)) + 1) + self.episode

    def save(self, folder: Path | str) -> Path:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        arrays = {f"features.{m}": np.ascontiguousarray(v) for m, v in self.features.items()}
        arrays |= {"dataset": self.dataset, "episode": self.episode, "frame": self.frame}
        arrays["next_action"] = np.ascontiguousarray(self.next_action)
        save_file(arrays, str(folder / ARRAYS_FILE))
        info = {"format_version": FORMAT_VERSION, "modalities": {m: v.shape[1] for m, v in self.features.items()}}
        (folder / INDEX_FILE).write_text(json.dumps({**info, **self.info}, indent=2) + "\n")
        return folder


def load_index(folder: Path | str) -> FrameIndex:
    """The index saved in ``folder`` by `FrameIndex.save` (or `tdex index`)."""
    folder = Path(folder)
    path = folder / INDEX_FILE
    if not path.is_file() or not (folder / ARRAYS_FILE).is_file():
        raise ModelError(folder, f"no {INDEX_FILE} and {ARRAYS_FILE} (not a tdex index?)")
    info = json.loads(path.read_text())
    if info.get("format_version") != FORMAT_VERSION:
        raise ModelError(path, f"index format {info.get('format_version')}, expected {FORMAT_VERSION}")
    arrays = load_file(str(folder / ARRAYS_FILE))
    features = {m: arrays[f"features.{m}"] for m in info["modalities"]}
    return FrameIndex(
        features=features,
        dataset=arrays["dataset"],
        episode=arrays["episode"],
        frame=arrays["frame"],
        next_action=arrays["next_action"],
        info={k: v for k, v in info.items() if k not in ("format_version", "modalities")},
    )


@torch.no_grad()
def embed_tactile(encoder: Encoder, tactile: np.ndarray, progress: bool = False) -> np.ndarray:
    """(N, 720) raw tactile -> (N, D) float32 features of a tactile encoder or fitted feature."""
    if isinstance(encoder, PcaFeatures | SumFeatures):
        return encoder.transform(tactile)
    if isinstance(encoder, ImageEncoder):
        raise ValueError("an image encoder cannot embed tactile data")
    return _embed(encoder, torch.from_numpy(np.array(tactile, dtype=np.float32)), progress, "tactile")


@torch.no_grad()
def embed_frames(encoder: ImageEncoder, frames: np.ndarray, progress: bool = False) -> np.ndarray:
    """(N, H, W, 3) uint8 frames -> (N, D) float32 image features."""
    return _embed(encoder, torch.from_numpy(frames), progress, "image")


def _embed(encoder: FeatureEncoder, data: torch.Tensor, progress: bool, what: str) -> np.ndarray:
    """Features of ``data`` in batches of EMBED_BATCH (caller holds torch.no_grad), float32."""
    encoder.eval()
    batches = tqdm(range(0, len(data), EMBED_BATCH), desc=f"embedding {what}", disable=not progress, leave=False)
    parts = [encoder(data[s : s + EMBED_BATCH]).numpy() for s in batches]
    return np.concatenate(parts).astype(np.float32) if parts else np.zeros((0, encoder.feature_dim), np.float32)


def _next_actions(actions: np.ndarray, episodes: np.ndarray) -> np.ndarray:
    nxt = np.full_like(actions, np.nan)
    same = episodes[1:] == episodes[:-1]
    nxt[:-1][same] = actions[1:][same]
    return nxt


def _checkpoint_info(path: Path | str | None) -> dict[str, Any] | None:
    if path is None:
        return None
    config = read_config(path)
    # absolute, so the index works from any working directory
    resolved = str(Path(path).resolve())
    return {"path": resolved, "kind": config["kind"], "encoder": config["encoder"], "training": config.get("training")}


def build_index(
    roots: list[Path],
    tactile_encoder: Path | str | None = None,
    image_encoder: Path | str | None = None,
    camera: int | None = None,
    progress: bool = True,
) -> FrameIndex:
    """Embed every frame of the datasets ``roots``; see the module docstring.

    ``tactile_encoder`` / ``image_encoder`` are checkpoint folders (`tdex train`); a modality
    whose encoder is not given is left out. ``camera`` defaults to the camera the image encoder
    was trained on.
    """
    tactile_model = load_encoder(tactile_encoder) if tactile_encoder is not None else None
    image_model = load_encoder(image_encoder) if image_encoder is not None else None
    if image_model is not None and not isinstance(image_model, ImageEncoder):
        raise ModelError(str(image_encoder), "a tactile encoder or feature, not an image encoder")
    if isinstance(tactile_model, ImageEncoder):
        raise ModelError(str(tactile_encoder), "an image encoder, not a tactile one")
    if camera is None:
        camera = int(read_config(image_encoder).get("camera", 0)) if image_encoder is not None else 0
    parts: dict[str, list[np.ndarray]] = {m: [] for m in MODALITIES}
    ids: dict[str, list[np.ndarray]] = {"dataset": [], "episode": [], "frame": [], "next_action": []}
    datasets = []
    for number, root in enumerate(roots):
        root = Path(root)
        columns = read_columns(root, [TACTILE, STATE, EFFORT, FINGERTIPS, ACTION, "episode_index", "frame_index"])
        if len(columns[TACTILE]) == 0:
            raise DatasetError(root, "holds no frames to index")
        episodes = columns["episode_index"].astype(np.int64)
        if tactile_model is not None:
            parts["tactile"].append(embed_tactile(tactile_model, columns[TACTILE], progress))
        if image_model is not None:
            frames = camera_frames_of_episodes(root, camera, size=(image_model.spec.image_size,) * 2)
            parts["image"].append(embed_frames(image_model, np.concatenate(frames), progress))
        parts["arm"].append(columns[STATE][:, ARM_SLICE].astype(np.float32))
        parts["fingertips"].append(columns[FINGERTIPS].astype(np.float32))
        parts["torque"].append(columns[EFFORT].astype(np.float32))
        ids["dataset"].append(np.full(len(episodes), number, dtype=np.int64))
        ids["episode"].append(episodes)
        ids["frame"].append(columns["frame_index"].astype(np.int64))
        ids["next_action"].append(_next_actions(columns[ACTION].astype(np.float32), episodes))
        digest = column_digest(columns[TACTILE])
        datasets.append({"root": str(root.resolve()), "frames": len(episodes), "tactile_sha256": digest})
    info = {
        "datasets": datasets,
        "camera": camera,
        "tactile_encoder": _checkpoint_info(tactile_encoder),
        "image_encoder": _checkpoint_info(image_encoder),
        "versions": {name: package_version(name) for name in ("tdex", "torch", "lerobot")},
    }
    return FrameIndex(
        features={m: np.concatenate(v) for m, v in parts.items() if v},
        dataset=np.concatenate(ids["dataset"]),
        episode=np.concatenate(ids["episode"]),
        frame=np.concatenate(ids["frame"]),
        next_action=np.concatenate(ids["next_action"]),
        info=info,
    )


def with_tactile(index: FrameIndex, encoder: Path | str, progress: bool = False) -> FrameIndex:
    """A copy of ``index`` whose ``tactile`` modality comes from another encoder (ablations)."""
    model = load_encoder(encoder)
    tactile = np.concatenate([read_columns(Path(d["root"]), [TACTILE])[TACTILE] for d in index.info["datasets"]])
    features = dict(index.features)
    features["tactile"] = embed_tactile(model, tactile, progress)
    return FrameIndex(
        features=features,
        dataset=index.dataset,
        episode=index.episode,
        frame=index.frame,
        next_action=index.next_action,
        info={**index.info, "tactile_encoder": _checkpoint_info(encoder)},
    )
