"""BYOL (Grill et al., 2020) as T-Dex trains its encoders with it.

    "BYOL's goal is to learn a representation y which can then be used for downstream tasks.
     [...] the online network [...] is trained to predict the target network representation of
     the same image under a different augmented view." (Grill et al., §3.1)

The heads, the loss and the momentum update are lightly's (`BYOLProjectionHead`,
`BYOLPredictionHead`, `NegativeCosineSimilarity`, `update_momentum`), with T-Dex's sizes:
projector 4096 -> 256, predictor 256 -> 4096 -> 256. The loss is the paper's symmetric
2 - 2 cos(p, sg(z)) summed over both orderings of the two views; the target (encoder and
projector) is an exponential moving average of the online network, decay 0.99 by default as
in the original (constant; a cosine schedule to 1 is an option of the trainer). Only
parameters are averaged, as lightly does; BatchNorm statistics of the target are its own.
"""

from __future__ import annotations

import copy

import torch
from lightly.loss import NegativeCosineSimilarity
from lightly.models.modules.heads import BYOLPredictionHead, BYOLProjectionHead
from lightly.models.utils import deactivate_requires_grad, update_momentum
from torch import nn

from tdex_models.config import EMA_DECAY
from tdex_models.encoders import FeatureEncoder

PROJECTION_HIDDEN = 4096  # T-Dex / BYOL sizes
PROJECTION_DIM = 256
PREDICTION_HIDDEN = 4096


class Byol(nn.Module):
    """Online encoder + projector + predictor, and their EMA target."""

    def __init__(self, encoder: FeatureEncoder):
        super().__init__()
        self.encoder = encoder
        self.projector = BYOLProjectionHead(encoder.feature_dim, PROJECTION_HIDDEN, PROJECTION_DIM)
        self.predictor = BYOLPredictionHead(PROJECTION_DIM, PREDICTION_HIDDEN, PROJECTION_DIM)
        self.target_encoder = copy.deepcopy(encoder)
        self.target_projector = copy.deepcopy(self.projector)
        deactivate_requires_grad(self.target_encoder)
        deactivate_requires_grad(self.target_projector)
        self.similarity = NegativeCosineSimilarity()

    def _online(self, images: torch.Tensor) -> torch.Tensor:
        return self.predictor(self.projector(self.encoder.encode_images(images)))

    @torch.no_grad()
    def _target(self, images: torch.Tensor) -> torch.Tensor:
        return self.target_projector(self.target_encoder.encode_images(images))

    def loss(self, view_a: torch.Tensor, view_b: torch.Tensor) -> torch.Tensor:
        """Symmetric BYOL loss of two augmented views (N, 3, H, W); 0 when predictions match."""
        p_a, p_b = self._online(view_a), self._online(view_b)
        z_a, z_b = self._target(view_a), self._target(view_b)
        # 2 - 2 cos(p, z) per ordering; lightly's criterion is -cos averaged over the batch
        return (2 + 2 * self.similarity(p_a, z_b)) + (2 + 2 * self.similarity(p_b, z_a))

    @torch.no_grad()
    def update_target(self, decay: float = EMA_DECAY) -> None:
        """target <- decay * target + (1 - decay) * online (parameters only)."""
        update_momentum(self.encoder, self.target_encoder, decay)
        update_momentum(self.projector, self.target_projector, decay)
