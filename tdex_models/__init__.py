"""tdex_models: the T-Dex encoders and their ablations, BYOL pre-training, kNN indices, policies, evaluation.

Names are imported on first use, so the command line and its options load without torch.
"""

from __future__ import annotations

from tdex_data.lazy_exports import lazy_exports

_EXPORTS = {
    "ENCODERS": "tdex_models.config",
    "TrainConfig": "tdex_models.config",
    "IndexConfig": "tdex_models.config",
    "EvalConfig": "tdex_models.config",
    "EncoderSpec": "tdex_models.encoders",
    "TactileEncoder": "tdex_models.encoders",
    "ImageEncoder": "tdex_models.image_encoder",
    "ImageEncoderSpec": "tdex_models.image_encoder",
    "PcaFeatures": "tdex_models.tactile_features",
    "SumFeatures": "tdex_models.tactile_features",
    "TactileAugment": "tdex_models.augment",
    "ImageAugment": "tdex_models.augment",
    "Byol": "tdex_models.byol",
    "train": "tdex_models.train",
    "load_encoder": "tdex_models.checkpoint",
    "FrameIndex": "tdex_models.index",
    "build_index": "tdex_models.index",
    "load_index": "tdex_models.index",
    "MultiModalSearch": "tdex_models.knn",
    "NearestNeighbourPolicy": "tdex_models.policy",
    "POLICIES": "tdex_models.policy",
    "BehaviourCloning": "tdex_models.bc",
    "train_bc": "tdex_models.bc",
    "evaluate": "tdex_models.evaluate",
    "PublishModelConfig": "tdex_models.config",
    "publish_model": "tdex_models.publish",
}

__all__, __getattr__, __dir__ = lazy_exports("tdex_models", _EXPORTS)
