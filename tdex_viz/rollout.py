"""A closed-loop rollout as a Rerun recording: what the policy saw and which neighbours it retrieved.

For every decision of a simulated rollout (`tdex_sim.rollout`): the rendered camera frame and
the tactile image the policy observed (``query/...``), the k neighbours it retrieved from the
index's demonstrations, the one it executed (after its reject buffer) and the per-modality
scaled distances — the same entities and layout as `tdex viz neighbours`, so a rollout reads
like a dataset episode. ``frame`` counts decisions; ``source_time`` is the simulated time.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from tdex_models.index import FrameIndex
from tdex_models.knn import Neighbours
from tdex_models.policy import Decision
from tdex_viz.episode import send_images, tactile_views, time_columns
from tdex_viz.neighbours import THUMB, index_thumbnails, log_retrievals, neighbours_layout
from tdex_viz.tactile_colours import TactileColours
from tdex_viz.viewer import save_recording


def log_rollout(
    rec: rr.RecordingStream,
    index: FrameIndex,
    policy: str,
    frames: list[np.ndarray],
    tactile: list[np.ndarray],
    decisions: list[Decision],
    hz: float,
) -> int:
    """Log one rollout's observations (camera ``frames``, raw ``tactile``) and ``decisions``; returns their count."""
    import cv2

    if not decisions or not len(frames) == len(tactile) == len(decisions):
        raise ValueError("a rollout recording needs one frame, tactile reading and decision per step")
    seconds = np.arange(len(decisions)) / hz
    times = time_columns(np.arange(len(decisions)), seconds)
    colours = TactileColours.from_stats(Path(index.info["datasets"][0]["root"]))
    query = np.stack([cv2.resize(f, THUMB[::-1], interpolation=cv2.INTER_AREA) for f in frames])
    send_images(rec, "query/camera", times, query, 85)
    send_images(rec, "query/tactile", times, tactile_views(np.stack(tactile), colours)["combined"], None)
    found = Neighbours(
        rows=np.concatenate([d.neighbours.rows for d in decisions]),
        scores=np.concatenate([d.neighbours.scores for d in decisions]),
        per_modality={
            m: np.concatenate([d.neighbours.per_modality[m] for d in decisions])
            for m in decisions[0].neighbours.per_modality
        },
    )
    chosen = np.array([d.row for d in decisions])
    thumbs, tactile_images = index_thumbnails(index, int(index.info.get("camera") or 0), colours)
    log_retrievals(rec, f"neighbours/{policy}", times, seconds, found, chosen, thumbs, tactile_images, index)
    return len(decisions)


def save_rollout(path: Path, name: str, policy: str, k: int, log: Any) -> int:
    """Write a rollout recording (``log(rec)``, e.g. a `log_rollout` partial) to ``path`` atomically."""
    blueprint = rrb.Blueprint(neighbours_layout((policy,), k, name=name), collapse_panels=False)
    return int(save_recording(path, name, blueprint, log))
