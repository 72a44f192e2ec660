"""Vision: view → fraction histograms → RBF features (eq. 8, 19), JDM (eq. 9–10), reward (11–12).

Pure numpy; knows nothing of the simulator or the learner.
"""

from homing.vision.histogram import N_CHANNELS, HistogramBinner, histograms, n_bins, n_features
from homing.vision.jdm import TerminationRule, is_home, jdm, jdm_bar, jdm_to_views
from homing.vision.pipeline import FeaturesConfig, HomingVision, ViewMeasures
from homing.vision.rbf import SigmaEstimator, rbf_features
from homing.vision.reward import HomingReward, RewardConfig, RewardParts

__all__ = [
    "FeaturesConfig",
    "N_CHANNELS",
    "HistogramBinner",
    "HomingReward",
    "HomingVision",
    "RewardConfig",
    "RewardParts",
    "SigmaEstimator",
    "TerminationRule",
    "ViewMeasures",
    "histograms",
    "is_home",
    "jdm",
    "jdm_bar",
    "jdm_to_views",
    "n_bins",
    "n_features",
    "rbf_features",
]
