"""Options of `tdex sim`, importable without mujoco."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tdex_data.errors import ConfigError

RECORDING_MINUTES = 1.0  # play is cut into recordings of at most this length
DEFAULT_TASKS = "joystick,cup,bowl,book,bottle_cap"
QUICK_TASKS = "joystick,bottle_cap"  # --quick with the default tasks: two of them, to stay within 5 minutes
DEFAULT_REPRESENTATIONS = "pca,sum"
DEFAULT_PLAY_AMOUNTS = "1,2.5"
# the tasks of each study, as in the paper: its unseen-object rollouts are of cups and bowls, its
# representation ablations of book, cup (architectures) and bowl (PCA, sums), its play-amount
# study of book and cup
DEFAULT_UNSEEN_TASKS = "cup,bowl"
DEFAULT_REPRESENTATION_TASKS = "cup,bowl,book"
DEFAULT_PLAY_AMOUNT_TASKS = "cup,book"


@dataclass(kw_only=True)
class RecordingOptions:
    """What every simulated recording set needs: where, which seed, which cameras, how many processes."""

    # folder that receives the recordings (demonstration_1, ...)
    out: Path = field(metadata={"help": "folder to write the recordings into"})
    # seed of everything random
    seed: int = field(default=0, metadata={"help": "random seed"})
    # cameras per recording (0 writes none), and their frame size
    cameras: int = field(default=2, metadata={"help": "cameras per recording (0-2)"})
    height: int = field(default=240, metadata={"help": "camera image height (px)"})
    width: int = field(default=320, metadata={"help": "camera image width (px)"})
    # processes simulating recordings in parallel (results do not depend on it)
    workers: int = field(default=1, metadata={"help": "parallel simulation processes"})
    overwrite: bool = field(default=False, metadata={"help": "replace existing recordings"})

    def check_recording(self, what: str) -> None:
        if not 0 <= self.cameras <= 2 or self.workers < 1:
            raise ConfigError(f"{what}: --cameras must be 0-2 and --workers >= 1")
        if self.height < 64 or self.width < 64 or self.height % 2 or self.width % 2:
            raise ConfigError(f"{what}: --height and --width must be even and >= 64")


@dataclass(kw_only=True)
class SimPlayConfig(RecordingOptions):
    """Options of `tdex sim play`."""

    # minutes of play in total, cut into recordings of at most 1 minute
    minutes: float = field(default=2.0, metadata={"help": "minutes of play in total"})

    def validate(self) -> None:
        if self.minutes <= 0:
            raise ConfigError("sim play: --minutes must be > 0")
        self.check_recording("sim play")

    def recording_seconds(self) -> list[float]:
        total = self.minutes * 60.0
        full = int(total // (RECORDING_MINUTES * 60))
        rest = total - full * RECORDING_MINUTES * 60
        return [RECORDING_MINUTES * 60.0] * full + ([rest] if rest > 1e-6 else [])


@dataclass(kw_only=True)
class SimDemosConfig(RecordingOptions):
    """Options of `tdex sim demos`."""

    # the task to demonstrate (tdex_sim.tasks.TASKS)
    task: str = field(metadata={"help": "task name, e.g. joystick"})
    # number of successful demonstrations (the paper: 6 per task)
    n: int = field(default=6, metadata={"help": "number of demonstrations"})
    # seen objects, or the changed ones of the generalisation row
    variant: str = field(default="seen", metadata={"help": "seen | unseen"})

    def validate(self, tasks: dict) -> None:
        if self.task not in tasks:
            raise ConfigError(f"sim demos: --task must be one of {', '.join(tasks)}, got {self.task!r}")
        if self.n < 1 or self.variant not in ("seen", "unseen"):
            raise ConfigError("sim demos: --n must be >= 1 and --variant seen or unseen")
        self.check_recording("sim demos")


# what --quick sets: two tasks with every study on both, 1 min of play, 3 demos, 2 rollouts, few epochs
QUICK: dict[str, Any] = {
    "tasks": QUICK_TASKS,
    "play_minutes": 1.0,
    "play_amounts": "0",  # the untrained encoder: no second BYOL run
    "representations": "sum",
    "unseen_tasks": "all",
    "representation_tasks": "all",
    "play_amount_tasks": "all",
    "demos": 3,
    "rollouts": 2,
    "tactile_epochs": 4,
    "image_epochs": 2,
    "bc_epochs": 10,
}


@dataclass
class SimBenchConfig:
    """Options of `tdex bench sim`: the whole chain, from simulated play to closed-loop success rates."""

    out: Path = field(default=Path("outputs/bench"), metadata={"help": "folder of every stage's output"})
    # tasks (tdex_sim.tasks.TASKS) and policies (T-Dex, NN-Image, NN-Tactile, NN-Task, NN-Torque, BC)
    tasks: str = field(default=DEFAULT_TASKS, metadata={"help": "tasks, comma-separated"})
    policies: str = field(
        default="T-Dex,NN-Image,NN-Tactile,NN-Task,NN-Torque,BC", metadata={"help": "policies, comma-separated"}
    )
    play_minutes: float = field(default=5.0, metadata={"help": "minutes of simulated play"})
    # which of --tasks each study runs on (all: every one; none: skip the study)
    unseen_tasks: str = field(
        default=DEFAULT_UNSEEN_TASKS, metadata={"help": "tasks of the unseen-object row (all | none | list)"}
    )
    representation_tasks: str = field(
        default=DEFAULT_REPRESENTATION_TASKS, metadata={"help": "tasks of the representation study (all | none | list)"}
    )
    play_amount_tasks: str = field(
        default=DEFAULT_PLAY_AMOUNT_TASKS, metadata={"help": "tasks of the play-amount study (all | none | list)"}
    )
    # the play-amount study: T-Dex with tactile encoders trained on the first M minutes of play (0: untrained)
    play_amounts: str = field(default=DEFAULT_PLAY_AMOUNTS, metadata={"help": "play minutes for the play-amount study"})
    # the representation study: T-Dex with a tactile ablation (tdex train --architecture) in place of BYOL cnn3
    representations: str = field(
        default=DEFAULT_REPRESENTATIONS,
        metadata={"help": "tactile ablations for T-Dex (pca, sum, alexnet, raw, ...); none: skip"},
    )
    demos: int = field(default=6, metadata={"help": "expert demonstrations per task (the paper: 6)"})
    rollouts: int = field(default=10, metadata={"help": "rollouts per task and policy, from fixed starts"})
    tactile_epochs: int = field(default=20, metadata={"help": "BYOL epochs of the tactile encoders"})
    image_epochs: int = field(default=10, metadata={"help": "BYOL epochs of the image encoder"})
    image_size: int = field(default=64, metadata={"help": "image encoder input (px; the paper: 224)"})
    bc_epochs: int = field(default=20, metadata={"help": "epochs of the BC baseline"})
    height: int = field(default=120, metadata={"help": "camera height (px)"})
    width: int = field(default=160, metadata={"help": "camera width (px)"})
    seed: int = field(default=0, metadata={"help": "random seed of every stage"})
    # --quick: the CI-sized run (`QUICK`), for every option left at its default
    quick: bool = field(default=False, metadata={"help": "a small run that finishes in a few minutes"})
    workers: int = field(default=2, metadata={"help": "parallel simulation processes"})
    overwrite: bool = field(default=False, metadata={"help": "replace an existing bench folder"})

    def resolved(self) -> SimBenchConfig:
        """The configuration that runs: --quick replaces every option still at its default with its
        CI-sized value (`QUICK`); options given on the command line are kept (a value equal to the
        default counts as not given)."""
        if not self.quick:
            return self
        from dataclasses import fields, replace

        defaults = {f.name: f.default for f in fields(self)}
        return replace(self, **{k: v for k, v in QUICK.items() if getattr(self, k) == defaults[k]})

    def task_list(self) -> list[str]:
        return [t.strip() for t in self.tasks.split(",") if t.strip()]

    def study_tasks(self, study: str) -> list[str]:
        """The tasks of ``--tasks`` that a study (``unseen``, ``representation``, ``play_amount``) runs on."""
        chosen = getattr(self, f"{study}_tasks").strip()
        if chosen == "all":
            return self.task_list()
        names = {t.strip() for t in chosen.split(",") if t.strip() and t.strip() != "none"}
        return [t for t in self.task_list() if t in names]

    def representation_list(self) -> list[str]:
        """The tactile ablations of the representation study (``none``: none)."""
        return [r.strip() for r in self.representations.split(",") if r.strip() and r.strip() != "none"]

    def amounts(self) -> list[float]:
        """The play amounts below the full play set (the full set is the main T-Dex row); 0 is the
        tactile encoder at its seeded initialisation, without pre-training."""
        values = sorted({float(v) for v in self.play_amounts.split(",") if v.strip()})
        return [v for v in values if 0 <= v < self.play_minutes]
