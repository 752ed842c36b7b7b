"""Options of `tdex viz episode` and `tdex viz neighbours`, importable without rerun or torch."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from tdex_data.errors import ConfigError

NEIGHBOUR_POLICIES = "T-Dex,NN-Image,NN-Tactile"  # the tabs of the neighbours view by default


@dataclass
class ViewerOptions:
    """Where a recording goes: a file, the web viewer, or (default) a native viewer spawned."""

    # write the recording to this .rrd file instead of spawning a viewer
    save: Path | None = field(default=None, metadata={"help": "write FILE.rrd instead of spawning a viewer"})
    # serve the bundled web viewer on 127.0.0.1 (never all interfaces) and print its URL
    web: bool = field(default=False, metadata={"help": "serve the web viewer on 127.0.0.1 and print the URL"})
    web_port: int = field(default=9090, metadata={"help": "web viewer port (with --web)"})
    grpc_port: int = field(default=9876, metadata={"help": "gRPC port of the web viewer's data (with --web)"})
    overwrite: bool = field(default=False, metadata={"help": "replace an existing --save file"})

    def check(self) -> None:
        if self.save is not None and Path(self.save).suffix != ".rrd":
            raise ConfigError(f"--save wants a .rrd file name, got {self.save}")
        if self.save is not None and Path(self.save).exists() and not self.overwrite:
            raise ConfigError(f"{self.save}: exists; pass --overwrite to replace it")


@dataclass
class EpisodeVizConfig(ViewerOptions):
    """Options of `tdex viz episode`."""

    # the dataset and the episode to show
    dataset: Path = field(default=Path("outputs/datasets/play"), metadata={"help": "dataset root"})
    episode: int = field(default=0, metadata={"help": "episode index"})
    # camera frames: downscale factor and JPEG quality (0: lossless PNG), to keep long episodes smooth
    image_scale: float = field(default=1.0, metadata={"help": "camera downscale factor (0.5: half size)"})
    jpeg_quality: int = field(default=85, metadata={"help": "camera JPEG quality, 1-100 (0: lossless PNG)"})

    def check(self) -> None:
        super().check()
        if not 0 < self.image_scale <= 1 or not 0 <= self.jpeg_quality <= 100:
            raise ConfigError("--image-scale must be in (0, 1] and --jpeg-quality in 0-100")


@dataclass
class NeighboursVizConfig(ViewerOptions):
    """Options of `tdex viz neighbours`."""

    # the index (tdex index) and the episode whose frames are the queries
    index: Path = field(default=Path("outputs/models/index"), metadata={"help": "index folder"})
    dataset: Path = field(default=Path("outputs/datasets/demo"), metadata={"help": "dataset of the query episode"})
    episode: int = field(default=0, metadata={"help": "query episode index"})
    k: int = field(default=5, metadata={"help": "neighbours shown per policy"})
    policies: str = field(default=NEIGHBOUR_POLICIES, metadata={"help": "policies, comma-separated (one tab each)"})
    reject: int = field(default=10, metadata={"help": "reject buffer size of the chosen neighbour"})

    def policy_names(self) -> tuple[str, ...]:
        names = tuple(p.strip() for p in self.policies.split(",") if p.strip())
        if not names:
            raise ConfigError("--policies must name at least one policy")
        return names

    def check(self) -> None:
        super().check()
        if self.k < 1 or self.reject < 0:
            raise ConfigError("--k must be >= 1 and --reject >= 0")
