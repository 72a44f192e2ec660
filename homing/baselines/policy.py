"""The policy contract: what the evaluation code drives, learned or not.

A policy sees what a robot sees and what the task measures, step by step, in Gymnasium's
order: ``reset()`` once before an episode, then ``act(obs, info)`` for each step, ``obs`` the
camera image (H × W × 3, uint8) and ``info`` the env's info of the last reset or step
(``measures``: the JDM task's ViewMeasures; ``pose``: x, y, yaw, which only ground-truth
policies such as the planner may read). ``act`` returns an index into ``homing.actions.ACTIONS``.

A policy that wants its choices in the episode logs also sets ``choice`` after each ``act``:
the StepRecord fields ``q``, ``exploratory`` and ``epsilon`` (the learner's policies do).
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Policy(Protocol):
    def reset(self) -> None:
        """Forget the last episode (an rng, if any, runs on across episodes)."""

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> int:
        """The action for this step."""
