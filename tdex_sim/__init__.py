"""tdex_sim: a MuJoCo Allegro hand with 15 tactile pads that records in the Open-Teach layout.

>>> from tdex_sim import SimPlayConfig, simulate_play          # doctest: +SKIP
>>> simulate_play(SimPlayConfig(out="raw/sim_play", minutes=2))  # doctest: +SKIP

MuJoCo renders offscreen through EGL (Mesa on these machines); ``MUJOCO_GL`` must be set
before mujoco is imported, so it is set here unless the user chose another backend. Names are
imported on first use: the command line loads without mujoco or torch.
"""

from __future__ import annotations

import os

from tdex_data.lazy_exports import lazy_exports

os.environ.setdefault("MUJOCO_GL", "egl")

_EXPORTS = {
    "SimPlayConfig": "tdex_sim.config",
    "SimDemosConfig": "tdex_sim.config",
    "SimBenchConfig": "tdex_sim.config",
    "simulate_play": "tdex_sim.play",
    "simulate_demos": "tdex_sim.demos",
    "run_bench": "tdex_sim.bench",
    "rollout": "tdex_sim.rollout",
    "TASKS": "tdex_sim.tasks",
    "TactileSensor": "tdex_sim.tactile",
    "build_model": "tdex_sim.scene",
    "wrist_targets": "tdex_sim.scene",
}

__all__, __getattr__, __dir__ = lazy_exports("tdex_sim", _EXPORTS)
