"""The behaviour-cloning baseline of T-Dex: an MLP on image + tactile features, trained on actions.

As the paper's BC: image features (ResNet-18, 512) and tactile features concatenated, then an
MLP 512 -> 128 -> 64 -> 23 (ReLU between), trained with MSE on the next step's action with the
same optimiser as BYOL (Adam, lr 1e-3, weight decay 1e-5). ``end_to_end=True`` (the paper)
fine-tunes both encoders through the loss; ``False`` trains only the MLP on frozen features
(cheaper, and the only choice for fitted tactile features such as PCA). Actions are z-scored
with the training set's mean and std (a joint in radians and a position in metres would
otherwise weigh differently in the MSE); predictions are mapped back.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from tdex_data.contract import STATE_DIM
from tdex_models.encoders import TactileEncoder
from tdex_models.image_encoder import ImageEncoder

HIDDEN = (512, 128, 64)  # the paper's MLP
STD_FLOOR = 1e-6  # an action dimension that never changes keeps a finite z-score


def mlp(in_dim: int, out_dim: int = STATE_DIM) -> nn.Sequential:
    layers: list[nn.Module] = []
    for width in HIDDEN:
        layers += [nn.Linear(in_dim, width), nn.ReLU(inplace=True)]
        in_dim = width
    return nn.Sequential(*layers, nn.Linear(in_dim, out_dim))


@dataclass
class BcConfig:
    epochs: int = 20
    batch_size: int = 64
    lr: float = 1e-3
    weight_decay: float = 1e-5
    end_to_end: bool = True
    seed: int = 0


class BehaviourCloning(nn.Module):
    """``forward(frames (N, H, W, 3) uint8, tactile (N, 720)) -> actions (N, 23)``."""

    action_mean: torch.Tensor
    action_std: torch.Tensor

    def __init__(self, image_encoder: ImageEncoder, tactile_encoder: TactileEncoder, actions: np.ndarray):
        super().__init__()
        self.image_encoder = copy.deepcopy(image_encoder)
        self.tactile_encoder = copy.deepcopy(tactile_encoder)
        self.head = mlp(image_encoder.feature_dim + tactile_encoder.feature_dim)
        self.register_buffer("action_mean", torch.from_numpy(actions.mean(axis=0)).float())
        self.register_buffer("action_std", torch.from_numpy(np.maximum(actions.std(axis=0), STD_FLOOR)).float())

    def normalised(self, frames: torch.Tensor, tactile: torch.Tensor) -> torch.Tensor:
        features = torch.cat([self.image_encoder(frames), self.tactile_encoder(tactile)], dim=1)
        return self.head(features)

    def forward(self, frames: torch.Tensor, tactile: torch.Tensor) -> torch.Tensor:
        return self.normalised(frames, tactile) * self.action_std + self.action_mean


def train_bc(
    frames: np.ndarray,
    tactile: np.ndarray,
    actions: np.ndarray,
    image_encoder: ImageEncoder,
    tactile_encoder: TactileEncoder,
    config: BcConfig | None = None,
) -> BehaviourCloning:
    """Train the BC baseline on (frames, tactile) -> actions; returns it in eval mode."""
    config = config or BcConfig()
    torch.manual_seed(config.seed)
    model = BehaviourCloning(image_encoder, tactile_encoder, actions)
    if not config.end_to_end:
        for encoder in (model.image_encoder, model.tactile_encoder):
            encoder.requires_grad_(False)
    trainable = [p for p in model.parameters() if p.requires_grad]
    optimizer = torch.optim.Adam(trainable, lr=config.lr, weight_decay=config.weight_decay)
    generator = torch.Generator().manual_seed(config.seed)
    x_frames, x_tactile = torch.from_numpy(frames), torch.from_numpy(np.asarray(tactile, dtype=np.float32))
    target = (torch.from_numpy(actions).float() - model.action_mean) / model.action_std
    for _ in range(config.epochs):
        model.train()
        if not config.end_to_end:  # frozen encoders keep their BatchNorm statistics
            model.image_encoder.eval()
            model.tactile_encoder.eval()
        order = torch.randperm(len(target), generator=generator)
        for start in range(0, len(order), config.batch_size):
            rows = order[start : start + config.batch_size]
            if len(rows) < 2 and config.end_to_end:
                continue  # BatchNorm cannot train on a batch of one
            loss = nn.functional.mse_loss(model.normalised(x_frames[rows], x_tactile[rows]), target[rows])
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
    return model.eval()


@torch.no_grad()
def predict(model: BehaviourCloning, frames: np.ndarray, tactile: np.ndarray, batch: int = 128) -> np.ndarray:
    """(N, 23) actions of a trained model, float32."""
    x_frames, x_tactile = torch.from_numpy(frames), torch.from_numpy(np.asarray(tactile, dtype=np.float32))
    parts = [model(x_frames[s : s + batch], x_tactile[s : s + batch]) for s in range(0, len(x_frames), batch)]
    return torch.cat(parts).numpy().astype(np.float32)
