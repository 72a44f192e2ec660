"""The floor: a policy that ignores what it sees and draws each action uniformly from A."""

from __future__ import annotations

from typing import Any

import numpy as np

from homing.actions import ACTIONS


class RandomWalk:
    """Uniform over the three actions of ``homing.actions.ACTIONS``; its rng, seeded once,
    runs on across episodes (the draws of a seed are one fixed sequence)."""

    def __init__(self, seed: int | list[int]):
        self.rng = np.random.default_rng(seed)

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> int:
        return int(self.rng.integers(len(ACTIONS)))
