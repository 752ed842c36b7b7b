"""Expert demonstrations of a simulated task, recorded in the Open-Teach layout.

Demonstration ``n`` draws its start configuration from ``np.random.default_rng([seed, n, attempt])``
and is kept only if the scripted expert succeeds (as the paper keeps successful teleoperated
demonstrations); a failed attempt is redrawn, at most `MAX_ATTEMPTS` times. Each recording
folder also gets ``tdex_sim.json``: the task instance (position, hidden parameters) and the
outcome, which the ingestion ignores.
"""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import numpy as np

from tdex_data.errors import ConfigError
from tdex_data.recording_set import write_recording_set
from tdex_sim.config import SimDemosConfig
from tdex_sim.scene import build_model
from tdex_sim.tasks import TASKS

MAX_ATTEMPTS = 5  # start configurations tried per demonstration before giving up
SIDECAR = "tdex_sim.json"  # the instance and outcome of a simulated recording


def _demonstrate(config: SimDemosConfig, number: int, folder: Path) -> Path:
    from tdex_sim.recorder import SimRecorder

    task = TASKS[config.task]
    for attempt in range(MAX_ATTEMPTS):
        rng = np.random.default_rng([config.seed, number, attempt])
        instance = task.sample(rng, config.variant)
        model = build_model(task.scene(instance))
        recorder = SimRecorder(model, rng, config.cameras, (config.height, config.width))
        recorder.run(task.expert(instance, rng), task.time_limit_s, folder)
        if task.success(model, recorder.data, instance):
            sidecar = {**instance.to_json(), "attempt": attempt, "success": True, "seconds": task.time_limit_s}
            (folder / SIDECAR).write_text(json.dumps(sidecar, indent=2) + "\n")
            return folder
    raise ConfigError(f"sim demos: the {task.name} expert failed {MAX_ATTEMPTS} start configurations for demo {number}")


def simulate_demos(config: SimDemosConfig, progress: bool = True) -> list[Path]:
    """Write ``config.n`` successful expert demonstrations of ``config.task`` under ``config.out``."""
    config.validate(TASKS)
    return write_recording_set(
        Path(config.out),
        config.n,
        partial(_demonstrate, config),
        workers=config.workers,
        overwrite=config.overwrite,
        what=f"sim demos {config.task}",
        progress=progress,
    )
