"""RBF features of the histogram differences (eq. 8) and their widths σ_i (eq. 19).

A feature is indexed by (stored view j, channel c, bin i); the flat feature vector is the
C-order ravel of the (m, |C|, |B|) array, so index = (j·|C| + c)·|B| + i.
"""

from __future__ import annotations

import numpy as np


def rbf_features(diff: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Eq. 8: φ_i(s_t(c, j)) = exp(−‖h_i(s_t(c)) − h_i(v(c, j))‖² / (2σ_i²)).

    ``diff`` holds h_i(s_t(c)) − h_i(v(c, j)) (one scalar per feature, so the norm is |·|);
    ``sigma`` has the same shape (or broadcasts) and must be > 0 (see ``SigmaEstimator``).
    """
    return np.exp(-(diff * diff) / (2.0 * sigma * sigma))


class SigmaEstimator:
    """Incremental eq. 19: σ_i = ((1 / (|T| − 1)) Σ_T ‖h_i(s_{t+1}(c, j)) − h_i(v(c, j))‖²)^½.

    As written, eq. 19 is a root mean square about zero (not about the mean difference) with
    the |T| − 1 denominator; it is implemented so, from running sums: |T| (``count``) and the
    per-feature sum of squared differences. While |T| < 2, or where every difference so far
    was 0, σ_i is undefined or 0; σ_i is floored at ``sigma_min`` so eq. 8 stays finite.
    """

    def __init__(self, shape: tuple[int, ...], sigma_min: float):
        if sigma_min <= 0:
            raise ValueError(f"sigma_min must be > 0, got {sigma_min}")
        self.shape = tuple(shape)
        self.sigma_min = float(sigma_min)
        self.count = 0  # |T|: the differences seen so far, one per observed view
        self.sum_sq = np.zeros(self.shape)

    def update(self, diff: np.ndarray) -> None:
        """Add one time step's differences (shape ``self.shape``) to the running sums."""
        self.count += 1
        self.sum_sq += diff * diff

    @property
    def sigma(self) -> np.ndarray:
        """Current σ_i (eq. 19), floored at ``sigma_min``."""
        if self.count < 2:
            return np.full(self.shape, self.sigma_min)
        return np.maximum(np.sqrt(self.sum_sq / (self.count - 1)), self.sigma_min)

    def stats(self) -> dict[str, float]:
        """Summary of σ for the per-episode logs (the paper: σ settles after ~10 episodes)."""
        s = self.sigma
        return {
            "sigma_mean": float(s.mean()),
            "sigma_min": float(s.min()),
            "sigma_max": float(s.max()),
            "sigma_floored_fraction": float(np.mean(s <= self.sigma_min)),
            "sigma_count": float(self.count),
        }

    def state_dict(self) -> dict[str, np.ndarray]:
        return {"count": np.array(self.count, dtype=np.int64), "sum_sq": self.sum_sq.copy()}

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        sum_sq = np.asarray(state["sum_sq"], dtype=np.float64)
        if sum_sq.shape != self.shape:
            raise ValueError(f"sum_sq shape {sum_sq.shape} != {self.shape}")
        self.count = int(state["count"])
        self.sum_sq = sum_sq.copy()
