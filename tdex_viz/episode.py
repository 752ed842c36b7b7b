"""One dataset episode as a Rerun recording, with a blueprint laid out for tactile data.

Entities (every time-varying one on two timelines: ``frame`` = frame_index, and
``source_time`` = the recording clock from ``observation.source_time``):

| entity | what |
|---|---|
| ``cameras/cam_<i>`` | camera frames (JPEG at ``jpeg_quality``, downscaled by ``image_scale``) |
| ``tactile/combined`` | the paper's 16x16 tactile image (x, y, z as RGB, fixed ±1000 scaling) |
| ``tactile/x``, ``/y``, ``/z`` | one heat map per axis on the dataset's fixed colour scale |
| ``hand/outline``, ``/pads``, ``/shear`` | pads on a hand schematic: colour = normal force, arrow = shear |
| ``series/hand_joints/state`` and ``/action`` | the 16 measured vs commanded joints |
| ``series/arm/state`` and ``/action`` | arm position and quaternion, measured vs commanded |
| ``series/finger_force/<finger>`` | total normal force per finger |

Everything is sent as columns (`rr.send_columns`), one call per entity, not one per frame.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from tdex_data.camera_frames import camera_frames_of_episodes
from tdex_data.contract import (
    ACTION,
    ARM_NAMES,
    AXES,
    FINGER_PADS,
    NUM_HAND_JOINTS,
    NUM_PADS,
    SOURCE_TIME,
    STATE,
    TACTILE,
    TAXELS_PER_PAD,
    camera_key,
)
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import DatasetError
from tdex_data.tactile_image import normalize, tactile_image
from tdex_viz.hand_schematic import PAD_HALF, pad_centres, pad_labels
from tdex_viz.tactile_colours import TactileColours

SHEAR_ARROW = 0.6  # arrow length of a full-scale mean shear, in pad widths
JPEG_QUALITY = 85  # default camera compression (None: lossless PNG)
OUTLINE = (160, 160, 160)  # pad outlines on the hand schematic
ARROW = (20, 20, 20)  # shear arrows


def encode(images: np.ndarray, jpeg_quality: int | None) -> list[bytes]:
    """(N, H, W, 3) RGB -> encoded bytes per image: JPEG at ``jpeg_quality`` or lossless PNG."""
    ext, params = (".jpg", [cv2.IMWRITE_JPEG_QUALITY, jpeg_quality]) if jpeg_quality else (".png", [])
    out = []
    for image in images:
        ok, buffer = cv2.imencode(ext, np.ascontiguousarray(image[..., ::-1]), params)
        if not ok:
            raise ValueError(f"cannot encode a {image.shape} image as {ext}")
        out.append(buffer.tobytes())
    return out


def send_images(
    rec: rr.RecordingStream, entity: str, times: list[Any], images: np.ndarray, quality: int | None
) -> None:
    blobs = encode(images, quality)
    media = "image/jpeg" if quality else "image/png"
    rec.send_columns(
        entity, indexes=times, columns=rr.EncodedImage.columns(blob=blobs, media_type=[media] * len(blobs))
    )


def time_columns(frames: np.ndarray, seconds: np.ndarray) -> list[Any]:
    stamps = (np.asarray(seconds, dtype=np.float64) * 1e9).astype("datetime64[ns]")
    return [rr.TimeColumn("frame", sequence=frames), rr.TimeColumn("source_time", timestamp=stamps)]


def tactile_views(tactile: np.ndarray, colours: TactileColours) -> dict[str, np.ndarray]:
    """(T, 720) raw -> ``{combined, x, y, z}`` (T, 16, 16, 3) uint8 images."""
    image = tactile_image(tactile)  # (T, 16, 16, 3) raw values
    views = {"combined": (normalize(image) * 255).round().astype(np.uint8)}
    for axis, name in enumerate(AXES):
        views[name] = colours.axis(image[..., axis], axis)
    return views


def _scalars(rec: rr.RecordingStream, entity: str, times: list[Any], values: np.ndarray, names: list[str]) -> None:
    rec.log(entity, rr.SeriesLines(names=names), static=True)
    rec.send_columns(
        entity, indexes=times, columns=rr.Scalars.columns(scalars=values).partition([values.shape[1]] * len(values))
    )


def log_hand(
    rec: rr.RecordingStream, times: list[Any], tactile: np.ndarray, colours: TactileColours, prefix: str = ""
) -> None:
    """The pads on the hand schematic: disc colour = mean normal force, arrow = mean shear."""
    centres = pad_centres()
    pads = np.asarray(tactile, dtype=np.float64).reshape(len(tactile), NUM_PADS, TAXELS_PER_PAD, len(AXES)).mean(axis=2)
    rec.log(
        f"{prefix}hand/outline",
        rr.Boxes2D(centers=centres, half_sizes=np.full((NUM_PADS, 2), PAD_HALF), labels=pad_labels(), colors=OUTLINE),
        static=True,
    )
    rec.log(f"{prefix}hand/pads", rr.Points2D(positions=centres, radii=PAD_HALF * 0.9), static=True)
    colors = colours.normal(pads[..., 2]).reshape(-1, 3)
    rec.send_columns(
        f"{prefix}hand/pads",
        indexes=times,
        columns=rr.Points2D.columns(colors=colors).partition([NUM_PADS] * len(pads)),
    )
    rec.log(
        f"{prefix}hand/shear", rr.Arrows2D(origins=centres, vectors=np.zeros_like(centres), colors=ARROW), static=True
    )
    shear = np.stack([colours.unit(pads[..., 0], 0), colours.unit(pads[..., 1], 1)], axis=-1) * SHEAR_ARROW
    rec.send_columns(
        f"{prefix}hand/shear",
        indexes=times,
        columns=rr.Arrows2D.columns(vectors=shear.reshape(-1, 2)).partition([NUM_PADS] * len(pads)),
    )


def finger_forces(tactile: np.ndarray) -> dict[str, np.ndarray]:
    """Total normal force (sum of z over the finger's taxels) per finger: name -> (T,)."""
    z = np.asarray(tactile, dtype=np.float64).reshape(len(tactile), NUM_PADS, TAXELS_PER_PAD, len(AXES))[..., 2]
    return {finger: z[:, list(pads)].sum(axis=(1, 2)) for finger, pads in FINGER_PADS.items()}


def log_episode(
    root: Path | str,
    episode: int,
    rec: rr.RecordingStream,
    image_scale: float = 1.0,
    jpeg_quality: int | None = JPEG_QUALITY,
    prefix: str = "",
) -> int:
    """Log episode ``episode`` of the dataset at ``root`` into ``rec``; returns its frame count."""
    root = Path(root)
    columns = read_columns(root, [TACTILE, STATE, ACTION, SOURCE_TIME, "episode_index", "frame_index"])
    rows = columns["episode_index"] == episode
    if not rows.any():
        episodes = np.unique(columns["episode_index"])
        raise DatasetError(root, f"has no episode {episode} (episodes {episodes.min()}-{episodes.max()})")
    tactile, state, action = columns[TACTILE][rows], columns[STATE][rows], columns[ACTION][rows]
    times = time_columns(columns["frame_index"][rows], columns[SOURCE_TIME][rows])
    for camera in camera_numbers(root):
        frames = camera_frames_of_episodes(root, camera, _scaled(root, camera, image_scale), episodes=[episode])[0]
        send_images(rec, f"{prefix}cameras/cam_{camera}", times, frames, jpeg_quality)
    colours = TactileColours.from_stats(root)
    for name, images in tactile_views(tactile, colours).items():
        send_images(rec, f"{prefix}tactile/{name}", times, images, None)
    log_hand(rec, times, tactile, colours, prefix)
    joints = [f"joint {j}" for j in range(NUM_HAND_JOINTS)]
    _scalars(rec, f"{prefix}series/hand_joints/state", times, state[:, :NUM_HAND_JOINTS], joints)
    _scalars(rec, f"{prefix}series/hand_joints/action", times, action[:, :NUM_HAND_JOINTS], joints)
    _scalars(rec, f"{prefix}series/arm/state", times, state[:, NUM_HAND_JOINTS:], ARM_NAMES)
    _scalars(rec, f"{prefix}series/arm/action", times, action[:, NUM_HAND_JOINTS:], [f"{n} cmd" for n in ARM_NAMES])
    for finger, force in finger_forces(tactile).items():
        _scalars(rec, f"{prefix}series/finger_force/{finger}", times, force[:, None], [finger])
    return int(rows.sum())


def camera_numbers(root: Path) -> list[int]:
    """The cameras a dataset holds, from its info.json features."""
    features = json.loads((root / "meta" / "info.json").read_text())["features"]
    prefix = camera_key(0)[:-1]
    return sorted(int(key[len(prefix) :]) for key in features if key.startswith(prefix))


def _scaled(root: Path, camera: int, scale: float) -> tuple[int, int] | None:
    if scale == 1.0:
        return None
    shape = json.loads((root / "meta" / "info.json").read_text())["features"][camera_key(camera)]["shape"]
    return max(2, round(shape[0] * scale)), max(2, round(shape[1] * scale))


def episode_blueprint(cameras: list[int], prefix: str = "") -> rrb.Blueprint:
    """The episode layout as a whole blueprint."""
    return rrb.Blueprint(episode_layout(cameras, prefix), collapse_panels=False)


def episode_layout(cameras: list[int], prefix: str = "", name: str = "episode") -> rrb.Horizontal:
    """Cameras left, tactile views and the hand schematic in the middle, time series right."""
    return rrb.Horizontal(
        rrb.Vertical(*[rrb.Spatial2DView(origin=f"{prefix}cameras/cam_{c}", name=f"cam {c}") for c in cameras]),
        rrb.Vertical(
            rrb.Grid(
                *[rrb.Spatial2DView(origin=f"{prefix}tactile/{n}", name=f"tactile {n}") for n in ("combined", *AXES)]
            ),
            rrb.Spatial2DView(origin=f"{prefix}hand", name="pads: normal force, shear"),
        ),
        rrb.Vertical(
            rrb.TimeSeriesView(origin=f"{prefix}series/hand_joints", name="hand joints: state vs action"),
            rrb.TimeSeriesView(origin=f"{prefix}series/arm", name="arm pose: state vs action"),
            rrb.TimeSeriesView(origin=f"{prefix}series/finger_force", name="normal force per finger"),
        ),
        column_shares=[2, 2, 3],
        name=name,
    )
