"""Image-difference descent from images alone, no learning: Zeil et al.'s "run-down".

Zeil, Hofmann & Chahl (2003), "Catchment areas of panoramic snapshots in outdoor scenes",
J. Opt. Soc. Am. A 20(3):450–469, found that the whole-image RMS pixel difference to a
snapshot falls smoothly towards the place it was taken, so that a simple descent homes: keep
going while the difference falls, turn when it rises. Here the robot cannot turn on the spot
and sees a forward view, so the run-down is: Go_Forward while the difference to the stored
views fell on the last step, otherwise one turning action (``turn``: always left, always
right, or alternating sides at each new bout of turning). The episode ends where the project's
termination ends it (the JDM test with ψ), never by the policy.

The difference is the smallest over the stored views of either
  - ``jdm``: JDM-bar(j) (eq. 10), as the task measures it (``info['measures'].jdm_bar``), or
  - ``rms``: the RMS pixel difference IDF_j = sqrt(mean_{u,v,c} (I(u,v,c) − S_j(u,v,c))²) of the
    camera image I against stored view S_j, in grey levels 0..255 (Zeil et al., eq. 1).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from homing.actions import Action

Difference = Literal["jdm", "rms"]
Turn = Literal["left", "right", "alternate"]


def rms_difference(image: np.ndarray, stored: np.ndarray) -> np.ndarray:
    """IDF of one image against each stored view: (m,) RMS pixel differences (Zeil et al. 2003).

    ``stored``: (m, H, W, C) float32; ``image``: (H, W, C), any numeric dtype."""
    d = stored - image.astype(np.float32)[None]
    return np.sqrt(np.mean(d * d, axis=(1, 2, 3)))


class Descent:
    """The run-down on ``difference``: forward while it falls by more than ``tolerance``."""

    def __init__(
        self,
        difference: Difference,
        turn: Turn,
        tolerance: float = 0.0,
        stored: list[np.ndarray] | None = None,
    ):
        if difference == "rms" and not stored:
            raise ValueError("descent on the RMS difference needs the stored view images")
        self.difference, self.turn, self.tolerance = difference, turn, tolerance
        self.stored = None if stored is None else np.stack(stored).astype(np.float32)
        self.reset()

    def reset(self) -> None:
        self.last: float | None = None
        self.turning = False
        self.side = Action.RIGHT_FORWARD  # 'alternate' starts its first bout on the left

    def measure(self, obs: np.ndarray, info: dict[str, Any]) -> float:
        if self.difference == "jdm":
            return float(np.min(info["measures"].jdm_bar))
        return float(np.min(rms_difference(obs, self.stored)))

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> int:
        now = self.measure(obs, info)
        fell = self.last is None or now < self.last - self.tolerance  # the first step runs
        self.last = now
        if fell:
            self.turning = False
            return int(Action.GO_FORWARD)
        if not self.turning:  # a new bout of turning
            self.turning = True
            if self.turn == "alternate":
                self.side = (
                    Action.LEFT_FORWARD
                    if self.side == Action.RIGHT_FORWARD
                    else Action.RIGHT_FORWARD
                )
            else:
                self.side = Action.LEFT_FORWARD if self.turn == "left" else Action.RIGHT_FORWARD
        return int(self.side)
