"""tdex_viz: Rerun recordings of tdex datasets (episodes) and of kNN retrievals (neighbours).

Names are imported on first use, so the command line loads without rerun or torch.
"""

from __future__ import annotations

from tdex_data.lazy_exports import lazy_exports

_EXPORTS = {
    "log_episode": "tdex_viz.episode",
    "episode_blueprint": "tdex_viz.episode",
    "log_neighbours": "tdex_viz.neighbours",
    "TactileColours": "tdex_viz.tactile_colours",
    "serve_web": "tdex_viz.viewer",
}

__all__, __getattr__, __dir__ = lazy_exports("tdex_viz", _EXPORTS)
