"""tdex_models: the T-Dex tactile encoders, their ablations and BYOL pre-training.

Indices, policies and evaluation come next (issue 3). Names are imported on first use, so the
command line and its options load without torch.
"""

from __future__ import annotations

from tdex_data.lazy_exports import lazy_exports

_EXPORTS = {
    "ENCODERS": "tdex_models.config",
    "TrainConfig": "tdex_models.config",
    "EncoderSpec": "tdex_models.encoders",
    "TactileEncoder": "tdex_models.encoders",
    "PcaFeatures": "tdex_models.tactile_features",
    "SumFeatures": "tdex_models.tactile_features",
    "TactileAugment": "tdex_models.augment",
    "Byol": "tdex_models.byol",
    "train": "tdex_models.train",
    "load_encoder": "tdex_models.checkpoint",
}

__all__, __getattr__, __dir__ = lazy_exports("tdex_models", _EXPORTS)
