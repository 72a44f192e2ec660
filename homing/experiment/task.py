"""The homing task: reward and termination from the JDM, plugged into the simulator's env.

The env knows nothing of images beyond rendering them; this task looks at each view through
the vision front end (histograms, RBF features, JDM) and returns the paper's reward
(eq. 11–12) and termination (section IV-E / Fig. 3). The same measures carry the feature
vector φ that the learner reads, so histograms are computed once per step.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from homing.records import StepRecord
from homing.sim.env import TaskResult
from homing.vision import HomingReward, HomingVision


class JDMTask:
    """``reset`` / ``evaluate`` for ``HomingEnv``; ``info['measures']`` is the ViewMeasures."""

    def __init__(self, vision: HomingVision, reward: HomingReward, learn_sigma: bool = True):
        self.vision = vision
        self.reward = reward
        self.learn_sigma = learn_sigma
        """Training updates σ (eq. 19) with every view; evaluation keeps it fixed."""

    def reset(self, observation: np.ndarray) -> dict[str, Any]:
        measures = self.vision.observe(observation, update_sigma=self.learn_sigma)
        self.reward.reset(measures.jdm_bar)
        return {"measures": measures}

    def evaluate(self, observation: np.ndarray) -> TaskResult:
        measures = self.vision.observe(observation, update_sigma=self.learn_sigma)
        parts = self.reward.step(measures.jdm_bar, measures.home)
        return TaskResult(parts.total, measures.home, {"measures": measures, "reward_parts": parts})


def step_record(
    t: int, obs: np.ndarray, info: dict[str, Any], terminated: bool, truncated: bool, **choice: Any
) -> StepRecord:
    """One env step for the episode log: what the task measured, and ``choice`` (action, q,
    exploratory, epsilon, alpha) from whoever chose the action."""
    m = info["measures"]
    return StepRecord(
        step=t,
        image=obs,
        phi=m.phi,
        reward=info["reward_parts"],
        jdm=m.jdm,
        jdm_mean=m.jdm_bar,
        pose=tuple(info["pose"]),
        terminated=terminated,
        truncated=truncated,
        **choice,
    )
