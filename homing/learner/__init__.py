"""Learner: linear Sarsa(λ) over a feature vector (section IV-G to IV-I, Fig. 3).

Pure numpy; knows nothing of images, the simulator or the logs.
"""

from homing.actions import Action
from homing.learner.agent import EpisodeStats, SarsaLambda, StepOutput
from homing.learner.centring import FeatureCentring
from homing.learner.config import SarsaConfig
from homing.learner.policy import (
    action_probabilities,
    epsilon_gibbs,
    epsilon_greedy,
    gibbs,
    greedy_mask,
    sample_action,
)
from homing.learner.schedules import boyan_alpha, epsilon_at
from homing.learner.updates import sarsa_update, td_error, update_traces

__all__ = [
    "Action",
    "EpisodeStats",
    "FeatureCentring",
    "SarsaConfig",
    "SarsaLambda",
    "StepOutput",
    "action_probabilities",
    "boyan_alpha",
    "epsilon_at",
    "epsilon_gibbs",
    "epsilon_greedy",
    "gibbs",
    "greedy_mask",
    "sample_action",
    "sarsa_update",
    "td_error",
    "update_traces",
]
