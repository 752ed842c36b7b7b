"""`tdex viz episode|neighbours`: Rerun recordings of an episode or of a policy's retrievals."""

from __future__ import annotations

import signal
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tdex_data.errors import ConfigError
from tdex_viz.config import EpisodeVizConfig, NeighboursVizConfig, ViewerOptions


def _deliver(options: ViewerOptions, name: str, blueprint: Any, log: Callable[[Any], int]) -> int:
    """Log into a file (atomically), the web viewer, or a spawned viewer, as ``options`` say."""
    import rerun as rr

    from tdex_viz.viewer import APP_ID, save_recording, serve_web, stop, web_url

    options.check()
    if options.save is None and not options.web:
        rec = rr.RecordingStream(APP_ID, recording_id=name)
        rec.spawn(default_blueprint=blueprint)
        frames = log(rec)
        rec.flush()
        print(f"sent {frames} frames of {name} to the viewer")
        return 0
    target = Path(options.save) if options.save is not None else Path(tempfile.mkdtemp(prefix="tdex-viz-")) / "viz.rrd"
    frames = save_recording(target, name, blueprint, log)
    print(f"wrote {frames} frames of {name} to {target} (open it with: rerun {target})")
    if not options.web:
        return 0
    server = serve_web(target, options.web_port, options.grpc_port)
    print(
        f"web viewer on {web_url(options.web_port, options.grpc_port)} (bound to 127.0.0.1; Ctrl-C stops it)",
        flush=True,
    )
    previous = signal.signal(signal.SIGTERM, _interrupt)  # a terminated tdex stops its server too
    try:
        while server.poll() is None:
            time.sleep(0.5)
        raise ConfigError(f"the web viewer exited: {(server.stderr.read() if server.stderr else b'').decode()[-300:]}")
    finally:
        stop(server)
        signal.signal(signal.SIGTERM, previous)


def _interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def run_episode(config: EpisodeVizConfig) -> int:
    from tdex_viz.episode import camera_numbers, episode_blueprint, log_episode

    config.check()
    root = Path(config.dataset)
    if not (root / "meta" / "info.json").is_file():
        raise ConfigError(f"{root}: not a dataset (no meta/info.json)")
    quality = config.jpeg_quality or None
    return _deliver(
        config,
        f"{root.name}/episode_{config.episode}",
        episode_blueprint(camera_numbers(root)),
        lambda rec: log_episode(root, config.episode, rec, config.image_scale, quality),
    )


def run_neighbours(config: NeighboursVizConfig) -> int:
    from tdex_models.policy import POLICIES
    from tdex_viz.neighbours import log_neighbours, neighbours_blueprint

    config.check()
    policies = config.policy_names()
    unknown = [p for p in policies if p not in POLICIES]
    if unknown:
        raise ConfigError(f"--policies: unknown {', '.join(unknown)}; choose from {', '.join(POLICIES)}")
    return _deliver(
        config,
        f"{Path(config.dataset).name}/episode_{config.episode}/neighbours",
        neighbours_blueprint(policies, config.k),
        lambda rec: log_neighbours(
            config.index, config.dataset, config.episode, rec, config.k, policies, config.reject
        ),
    )
