"""Options of the model stages, importable without torch (so `tdex --help` starts fast)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from tdex_data.errors import ConfigError
from tdex_data.hub_config import HubOptions

ENCODERS = ("alexnet", "resnet18", "cnn3", "stacked", "shared", "raw")  # see tdex_models.encoders
FIXED_FEATURES = ("pca", "sum")  # fitted, not trained: see tdex_models.tactile_features
IMAGE_ENCODERS = ("resnet18", "alexnet")  # see tdex_models.image_encoder (the paper: resnet18)
DEFAULT_ARCHITECTURE = {"tactile": "cnn3", "image": "resnet18"}  # paper: alexnet / resnet18; cnn3 is CPU-sized
DEFAULT_BATCH = {"tactile": 1024, "image": 64}  # the paper's batch sizes
EMA_DECAY = 0.99  # the original's constant BYOL target decay


def dataset_roots(value: str, flag: str) -> list[Path]:
    """Comma-separated dataset roots of an option, at least one."""
    roots = [Path(p.strip()) for p in value.split(",") if p.strip()]
    if not roots:
        raise ConfigError(f"{flag} must name at least one dataset root")
    return roots


@dataclass
class TrainConfig:
    """Options of `tdex train`."""

    # comma-separated LeRobot dataset roots (play, task demos, or both for NN-Task)
    datasets: str = field(metadata={"help": "dataset roots, comma-separated"})
    # folder for the checkpoints: best/ (lowest training loss) and last/ (for --resume)
    out: Path = field(metadata={"help": "checkpoint folder"})
    # what to train: a tactile encoder (on observation.tactile) or an image encoder (on a camera)
    encoder: str = field(default="tactile", metadata={"help": "tactile | image"})
    # tactile: a BYOL encoder or a fitted feature (pca, sum); image: resnet18 or alexnet.
    # Unset: cnn3 for tactile (the paper: alexnet, GPU-sized), resnet18 for image
    architecture: str | None = field(
        default=None,
        metadata={
            "help": f"tactile: {', '.join(ENCODERS + FIXED_FEATURES)}; image: {', '.join(IMAGE_ENCODERS)} "
            "(default cnn3 / resnet18)"
        },
    )
    # which layer's output is the feature: last (AlexNet: the 9216-D avgpool output, the paper's
    # layer -2; every other encoder: its output) or, for alexnet, fc6 / fc7 (4096-D)
    layer: str = field(default="last", metadata={"help": "feature layer: last | fc6 | fc7 (alexnet only)"})
    # none, imagenet (torchvision's cache) or a state-dict path
    weights: str = field(default="none", metadata={"help": "none | imagenet | PATH"})
    # seed of the shuffled-pads ablation; unset keeps pads in place
    shuffle_seed: int | None = field(default=None, metadata={"help": "shuffled-pads seed (ablation)"})
    # frames per batch; unset: the paper's 1024 tactile / 64 image
    batch_size: int | None = field(default=None, metadata={"help": "batch size (default 1024 tactile, 64 image)"})
    # image encoders: camera to train on and the side of the square network input
    camera: int = field(default=0, metadata={"help": "camera of the image encoder"})
    image_size: int = field(default=224, metadata={"help": "image encoder input side, px"})
    # pca: number of components kept
    pca_components: int = field(default=100, metadata={"help": "components of --architecture=pca"})
    # passes over the data (paper: up to 1000, GPU work); 0 saves the seeded initialisation untrained,
    # the no-pre-training baseline (play amount 0)
    epochs: int = field(default=10, metadata={"help": "epochs (0: save the seeded initialisation, untrained)"})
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
        return dataset_roots(self.datasets, "--datasets")

    @property
    def arch(self) -> str:
        """The architecture, its per-encoder default applied."""
        return self.architecture or DEFAULT_ARCHITECTURE.get(self.encoder, "")

    @property
    def batch(self) -> int:
        return self.batch_size if self.batch_size is not None else DEFAULT_BATCH.get(self.encoder, 0)

    def check(self) -> None:
        if self.encoder not in DEFAULT_ARCHITECTURE:
            raise ConfigError(f"--encoder must be tactile or image, got {self.encoder!r}")
        allowed = ENCODERS + FIXED_FEATURES if self.encoder == "tactile" else IMAGE_ENCODERS
        if self.arch not in allowed:
            raise ConfigError(
                f"--architecture for {self.encoder} must be one of {', '.join(allowed)}, got {self.arch!r}"
            )
        if self.layer != "last" and self.arch != "alexnet":
            raise ConfigError(f"--layer={self.layer} exists for alexnet only; {self.arch} has --layer=last")
        if self.encoder == "image" and self.shuffle_seed is not None:
            raise ConfigError("--shuffle-seed permutes tactile pads; it does not apply to --encoder=image")
        if self.ema_schedule not in ("constant", "cosine") or self.save not in ("target", "online"):
            raise ConfigError("--ema-schedule must be constant|cosine and --save target|online")
        if self.batch < 2 or self.epochs < 0 or not 0.0 <= self.ema_decay <= 1.0:
            raise ConfigError("--batch-size must be >= 2, --epochs >= 0 and --ema-decay in [0, 1]")


@dataclass
class IndexConfig:
    """Options of `tdex index`."""

    # comma-separated demo dataset roots whose frames the policy may retrieve
    dataset: str = field(metadata={"help": "demo dataset roots, comma-separated"})
    # folder that receives index.json and features.safetensors
    out: Path = field(metadata={"help": "index folder"})
    # checkpoint folders of `tdex train` (a modality without its encoder is left out)
    tactile_encoder: Path | None = field(default=None, metadata={"help": "tactile checkpoint (…/best)"})
    image_encoder: Path | None = field(default=None, metadata={"help": "image checkpoint (…/best)"})
    # camera to embed; unset: the one the image encoder was trained on
    camera: int | None = field(
        default=None, metadata={"help": "camera to embed; unset: the one the image encoder was trained on"}
    )
    # replace an existing index folder
    overwrite: bool = field(default=False, metadata={"help": "replace an existing index"})

    def roots(self) -> list[Path]:
        return dataset_roots(self.dataset, "--dataset")


SCALINGS = ("minmax", "fixed")  # see tdex_models.knn


@dataclass
class EvalConfig:
    """Options of `tdex eval` (offline, leave one demonstration out)."""

    # an index of `tdex index` with image and tactile features (T-Dex's tactile encoder)
    index: Path = field(metadata={"help": "index folder of tdex index"})
    # folder for results.md, results.csv and results.png
    out: Path = field(metadata={"help": "output folder"})
    # tactile ablations, NAME=CHECKPOINT,...: each gives a T-Dex and an NN-Tactile row
    representations: str = field(default="", metadata={"help": "tactile ablations NAME=CKPT,..."})
    # tactile encoder trained on the task demonstrations only (the NN-Task row); unset: no row
    task_tactile_encoder: Path | None = field(default=None, metadata={"help": "NN-Task's tactile checkpoint"})
    # retrieval: neighbours looked at, reject buffer, scaling, T-Dex's weights
    k: int = field(default=20, metadata={"help": "neighbours considered"})
    reject: int = field(default=10, metadata={"help": "reject buffer size (0: none)"})
    scaling: str = field(default="minmax", metadata={"help": "minmax (original) | fixed (paper)"})
    tactile_weight: float = field(default=1.0, metadata={"help": "T-Dex tactile weight"})
    image_weight: float = field(default=1.0, metadata={"help": "T-Dex image weight"})
    # the BC baseline: epochs per held-out demonstration, end to end as the paper or on frozen features
    bc_epochs: int = field(default=20, metadata={"help": "BC epochs per fold (0: no BC row)"})
    bc_end_to_end: bool = field(default=True, metadata={"help": "fine-tune the encoders in BC"})
    # a neighbour agrees when its progress through its demonstration is within this of the query's
    agreement_window: float = field(default=0.1, metadata={"help": "phase window of neighbour agreement"})
    seed: int = field(default=0, metadata={"help": "random seed (BC, random baseline, bootstrap)"})
    overwrite: bool = field(default=False, metadata={"help": "replace existing results"})

    def representation_map(self) -> dict[str, Path]:
        pairs = {}
        for item in (p.strip() for p in self.representations.split(",")):
            if not item:
                continue
            name, sep, path = item.partition("=")
            if not sep or not name or not path:
                raise ConfigError(f"--representations wants NAME=CHECKPOINT items, got {item!r}")
            pairs[name] = Path(path)
        return pairs

    def check(self) -> None:
        if self.scaling not in SCALINGS:
            raise ConfigError(f"--scaling must be one of {', '.join(SCALINGS)}, got {self.scaling!r}")
        if self.k < 1 or self.reject < 0 or self.bc_epochs < 0 or not 0 < self.agreement_window <= 1:
            raise ConfigError("--k must be >= 1, --reject and --bc-epochs >= 0, --agreement-window in (0, 1]")


@dataclass
class PublishModelConfig(HubOptions):
    """Options of `tdex publish-model`: an encoder checkpoint written by `tdex train`."""

    # the checkpoint folder (model.safetensors + config.json), e.g. outputs/models/tactile_cnn3/best
    checkpoint: Path | None = field(default=None, metadata={"help": "checkpoint folder (or CKPT)"})

    def check(self) -> None:
        super().check()
        if self.checkpoint is None:
            raise ConfigError("give the checkpoint: tdex publish-model CKPT --repo-id=USER/NAME")
