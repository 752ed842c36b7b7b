"""Options of the model stages, importable without torch (so `tdex --help` starts fast)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from tdex_data.errors import ConfigError

ENCODERS = ("alexnet", "resnet18", "cnn3", "stacked", "shared", "raw")  # see tdex_models.encoders
EMA_DECAY = 0.99  # the original's constant BYOL target decay


@dataclass
class TrainConfig:
    """Options of `tdex train`."""

    # comma-separated LeRobot dataset roots (play, task demos, or both for NN-Task)
    datasets: str = field(metadata={"help": "dataset roots, comma-separated"})
    # folder for the checkpoints: best/ (lowest training loss) and last/ (for --resume)
    out: Path = field(metadata={"help": "checkpoint folder"})
    # what to train: only tactile encoders exist so far
    encoder: str = field(default="tactile", metadata={"help": "tactile (image encoders: not yet)"})
    # architecture, see tdex_models.encoders (the paper: alexnet; on CPU cnn3 is the practical one)
    architecture: str = field(default="cnn3", metadata={"help": f"one of {', '.join(ENCODERS)}"})
    # none, imagenet (torchvision's cache) or a state-dict path
    weights: str = field(default="none", metadata={"help": "none | imagenet | PATH"})
    # seed of the shuffled-pads ablation; unset keeps pads in place
    shuffle_seed: int | None = field(default=None, metadata={"help": "shuffled-pads seed (ablation)"})
    # frames per batch (paper: 1024 tactile)
    batch_size: int = field(default=1024, metadata={"help": "batch size"})
    # passes over the data (paper: up to 1000, GPU work)
    epochs: int = field(default=10, metadata={"help": "epochs"})
    # Adam learning rate and weight decay (paper: 1e-3, 1e-5)
    lr: float = field(default=1e-3, metadata={"help": "learning rate"})
    weight_decay: float = field(default=1e-5, metadata={"help": "weight decay"})
    # EMA decay of the target network; constant as the original, or a cosine schedule to 1
    ema_decay: float = field(default=EMA_DECAY, metadata={"help": "target EMA decay"})
    ema_schedule: str = field(default="constant", metadata={"help": "constant | cosine"})
    # one augmentation per batch (the original) or per sample
    per_sample_augment: bool = field(default=False, metadata={"help": "draw augmentations per sample"})
    # keep only the first M minutes of recorded time (play-amount study); unset keeps all
    minutes: float | None = field(default=None, metadata={"help": "use the first M minutes of data"})
    # which weights the checkpoint holds: the EMA target (as T-Dex deployed) or the online network
    save: str = field(default="target", metadata={"help": "target | online"})
    seed: int = field(default=0, metadata={"help": "random seed"})
    # continue from <out>/last
    resume: bool = field(default=False, metadata={"help": "continue from the last checkpoint"})

    def roots(self) -> list[Path]:
        roots = [Path(p) for p in self.datasets.split(",") if p.strip()]
        if not roots:
            raise ConfigError("--datasets must name at least one dataset root")
        return roots

    def check(self) -> None:
        if self.encoder != "tactile":
            raise ConfigError("--encoder=image is not built yet; only --encoder=tactile")
        if self.architecture not in ENCODERS:
            raise ConfigError(f"--architecture must be one of {', '.join(ENCODERS)}, got {self.architecture!r}")
        if self.ema_schedule not in ("constant", "cosine") or self.save not in ("target", "online"):
            raise ConfigError("--ema-schedule must be constant|cosine and --save target|online")
        if self.batch_size < 2 or self.epochs < 1 or not 0.0 <= self.ema_decay <= 1.0:
            raise ConfigError("--batch-size must be >= 2, --epochs >= 1 and --ema-decay in [0, 1]")
