"""Retrieved neighbours as a Rerun recording: the paper's "nearest neighbours" figure for any frame.

For every frame of a query episode, the query's camera frame and tactile image are logged
next to, for each policy (T-Dex, NN-Image, NN-Tactile by default, one tab each), its top-k
neighbours from the index's demonstrations (camera frame and tactile image per rank), the
per-modality scaled distances of those k as bar charts, and the neighbour the policy chose
(after its reject buffer), whose next action it would execute. When the query episode belongs
to the index, it is left out of the database, as in `tdex eval`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from tdex_data.camera_frames import camera_frames_of_episodes
from tdex_data.contract import SOURCE_TIME, TACTILE
from tdex_data.dataset_columns import read_columns
from tdex_data.errors import ConfigError
from tdex_models.index import FrameIndex, build_index, load_index
from tdex_models.knn import Neighbours
from tdex_models.policy import POLICIES, NearestNeighbourPolicy
from tdex_viz.episode import send_images, tactile_views, time_columns
from tdex_viz.tactile_colours import TactileColours

DEFAULT_POLICIES = ("T-Dex", "NN-Image", "NN-Tactile")
THUMB = (120, 160)  # (height, width) of the neighbours' camera frames


def _query(index: FrameIndex, root: Path, episode: int) -> tuple[FrameIndex, np.ndarray, np.ndarray | None]:
    """The query frames' features, their rows, and the index rows to leave out (if the episode is indexed)."""
    roots = [str(Path(d["root"]).resolve()) for d in index.info["datasets"]]
    if str(root.resolve()) in roots:
        number = roots.index(str(root.resolve()))
        rows = np.flatnonzero((index.dataset == number) & (index.episode == episode))
        return index, rows, (index.dataset == number) & (index.episode == episode)
    tactile = index.info.get("tactile_encoder") or {}
    image = index.info.get("image_encoder") or {}
    queries = build_index([root], tactile.get("path"), image.get("path"), index.info.get("camera"), progress=False)
    return queries, np.flatnonzero(queries.episode == episode), None


def log_neighbours(
    index_dir: Path | str,
    root: Path | str,
    episode: int,
    rec: rr.RecordingStream,
    k: int = 5,
    policies: tuple[str, ...] = DEFAULT_POLICIES,
    reject: int = 10,
) -> int:
    """Log the retrievals of ``policies`` for every frame of ``episode`` of ``root``; returns the frame count."""
    root = Path(root)
    index = load_index(index_dir)
    unknown = [p for p in policies if p not in POLICIES]
    if unknown:
        raise ConfigError(f"unknown policies {unknown}; choose from {', '.join(POLICIES)}")
    queries, rows, exclude = _query(index, root, episode)
    if not len(rows):
        raise ConfigError(f"{root}: episode {episode} has no frames")
    columns = read_columns(root, [TACTILE, SOURCE_TIME, "episode_index"])
    own = columns["episode_index"] == episode
    times = time_columns(np.arange(len(rows)), columns[SOURCE_TIME][own])
    colours = TactileColours.from_stats(root)
    camera = int(index.info.get("camera") or 0)
    send_images(rec, "query/camera", times, camera_frames_of_episodes(root, camera, THUMB, [episode])[0], 85)
    send_images(rec, "query/tactile", times, tactile_views(columns[TACTILE][own], colours)["combined"], None)
    frames, tactile_images = index_thumbnails(index, camera, colours)
    for name in policies:
        weights = {m: w for m, w in POLICIES[name].items() if m in index.features}
        if len(weights) < len(POLICIES[name]):
            continue  # the index lacks a modality of this policy
        policy = NearestNeighbourPolicy(index, weights, k=k, reject=reject, exclude=exclude)
        observations = {m: queries.features[m][rows] for m in weights}
        found = policy.search.search(observations, k)
        policy.reset()
        chosen = np.array([policy.choose(found, i) for i in range(len(rows))])
        log_retrievals(
            rec, f"neighbours/{name}", times, columns[SOURCE_TIME][own], found, chosen, frames, tactile_images, index
        )
    return len(rows)


def index_thumbnails(index: FrameIndex, camera: int, colours: TactileColours) -> tuple[np.ndarray, np.ndarray]:
    """Every index row's camera frame (at `THUMB`) and tactile image, read from the indexed datasets."""
    frames = np.concatenate(
        [np.concatenate(camera_frames_of_episodes(d["root"], camera, THUMB)) for d in index.info["datasets"]]
    )
    tactile = np.concatenate([read_columns(d["root"], [TACTILE])[TACTILE] for d in index.info["datasets"]])
    return frames, tactile_views(tactile, colours)["combined"]


def log_retrievals(
    rec: rr.RecordingStream,
    base: str,
    times: list[Any],
    seconds: np.ndarray,
    found: Neighbours,
    chosen: np.ndarray,
    frames: np.ndarray,
    tactile_images: np.ndarray,
    index: FrameIndex,
) -> None:
    """Under ``base``: each rank's camera frame and tactile image, the chosen neighbour, distance bars.

    ``found`` holds the k neighbours of each of T queries, ``chosen`` the (T,) index rows picked
    after the reject buffer, ``frames`` / ``tactile_images`` the index rows' camera frames and
    tactile images.
    """
    for rank in range(found.rows.shape[1]):
        picked = found.rows[:, rank]
        send_images(rec, f"{base}/rank_{rank + 1}/camera", times, frames[picked], 85)
        send_images(rec, f"{base}/rank_{rank + 1}/tactile", times, tactile_images[picked], None)
    send_images(rec, f"{base}/chosen/camera", times, frames[chosen], 85)
    _bar_charts(rec, base, found.per_modality, seconds)
    text = [
        f"chosen: rank {int(np.flatnonzero(found.rows[i] == c)[0]) + 1}, "
        f"episode {int(index.episode[c])}, frame {int(index.frame[c])}"
        for i, c in enumerate(chosen)
    ]
    rec.send_columns(f"{base}/chosen/text", indexes=times, columns=rr.TextDocument.columns(text=text))


def _bar_charts(rec: rr.RecordingStream, base: str, per_modality: dict[str, np.ndarray], seconds: np.ndarray) -> None:
    """Per-modality scaled distances of the k neighbours, one bar chart per frame.

    Logged frame by frame: a bar chart holds one 1-D tensor per row, which `send_columns`
    cannot batch in rerun 0.33.
    """
    for i, second in enumerate(seconds):
        rec.set_time("frame", sequence=i)
        rec.set_time("source_time", timestamp=np.datetime64(int(second * 1e9), "ns"))
        for modality, distances in per_modality.items():
            rec.log(f"{base}/distances/{modality}", rr.BarChart(distances[i]))


def neighbours_blueprint(policies: tuple[str, ...], k: int) -> rrb.Blueprint:
    """The neighbours layout as a whole blueprint."""
    return rrb.Blueprint(neighbours_layout(policies, k), collapse_panels=False)


def neighbours_layout(policies: tuple[str, ...], k: int, name: str = "neighbours") -> rrb.Horizontal:
    """Query on the left; one tab per policy: the k neighbours, the chosen one, distance bars."""
    tabs: list[Any] = []
    for name in policies:
        base = f"neighbours/{name}"
        ranks = [
            rrb.Vertical(
                rrb.Spatial2DView(origin=f"{base}/rank_{r}/camera", name=f"#{r}"),
                rrb.Spatial2DView(origin=f"{base}/rank_{r}/tactile", name=f"#{r} tactile"),
            )
            for r in range(1, k + 1)
        ]
        bars = [rrb.BarChartView(origin=f"{base}/distances/{m}", name=f"{m} distance") for m in POLICIES[name]]
        tabs.append(
            rrb.Vertical(
                rrb.Horizontal(*ranks),
                rrb.Horizontal(
                    rrb.Spatial2DView(origin=f"{base}/chosen/camera", name="chosen"),
                    rrb.TextDocumentView(origin=f"{base}/chosen/text", name="choice"),
                    *bars,
                ),
                name=name,
            )
        )
    return rrb.Horizontal(
        rrb.Vertical(
            rrb.Spatial2DView(origin="query/camera", name="query"),
            rrb.Spatial2DView(origin="query/tactile", name="query tactile"),
        ),
        rrb.Tabs(*tabs),
        column_shares=[1, 4],
        name=name,
    )
