"""tdex_models: the T-Dex tactile encoders, their ablations and BYOL (training, indices and
policies come next; see issue 3)."""

from tdex_models.augment import TactileAugment
from tdex_models.byol import Byol
from tdex_models.encoders import ENCODERS, EncoderSpec, TactileEncoder
from tdex_models.tactile_features import PcaFeatures, SumFeatures

__all__ = ["ENCODERS", "Byol", "EncoderSpec", "PcaFeatures", "SumFeatures", "TactileAugment", "TactileEncoder"]
