"""tdex_models: the T-Dex tactile encoders and their ablations (BYOL training, indices and
policies come next; see issue 3)."""

from tdex_models.encoders import ENCODERS, EncoderSpec, TactileEncoder
from tdex_models.tactile_features import PcaFeatures, SumFeatures

__all__ = ["ENCODERS", "EncoderSpec", "PcaFeatures", "SumFeatures", "TactileEncoder"]
