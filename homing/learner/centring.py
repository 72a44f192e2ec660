"""Feature centring with a bias feature (ours, not in the paper; docs/learner.md says why).

Most of the 774 RBF features are ≈ 1 in every state (bins empty in both histograms differ by
0), so with raw φ all states share one drifting value per action. Subtracting a running mean
leaves the part of φ that tells states apart; the appended constant 1 carries the common value.
"""

from __future__ import annotations

import numpy as np


class FeatureCentring:
    """Running (cumulative) mean of the features seen so far; x = [φ − mean, 1]."""

    def __init__(self, n_features: int, centre: bool, bias: bool):
        self.centre = centre
        self.bias = bias
        self.count = 0
        self.mean = np.zeros(n_features)

    def __call__(self, phi: np.ndarray, update: bool) -> np.ndarray:
        """The learner's input for φ. With ``update`` the mean first absorbs φ (so the first
        vector of a run centres to 0); without, it is left alone (evaluation)."""
        phi = np.array(phi, dtype=np.float64)  # a copy: the learner keeps it for the next step
        if self.centre:
            if update:
                self.count += 1
                self.mean += (phi - self.mean) / self.count
            phi = phi - self.mean
        if self.bias:
            phi = np.append(phi, 1.0)
        return phi

    def state_dict(self) -> dict[str, np.ndarray]:
        return {"count": np.array(self.count, dtype=np.int64), "mean": self.mean.copy()}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        self.count = int(state["count"])
        self.mean = np.asarray(state["mean"], dtype=np.float64).copy()
