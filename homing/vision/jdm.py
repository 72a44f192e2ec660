"""Jeffrey divergence measure (eq. 9), its channel mean (eq. 10) and the termination test."""

from __future__ import annotations

from typing import Literal

import numpy as np

TerminationRule = Literal["min_channel_view", "min_view_mean"]


def jdm(h: np.ndarray, k: np.ndarray, axis: int = -1) -> np.ndarray:
    """Eq. 9: JDM(H, K) = Σ_i h_i log(2h_i / (h_i + k_i)) + k_i log(2k_i / (h_i + k_i)).

    Natural log, on fraction histograms (so 0 ≤ JDM ≤ 2 log 2), summed over ``axis`` (the bins);
    the other axes broadcast. 0 · log 0 = 0, so empty bins give finite values, never NaN.
    """
    h, k = np.broadcast_arrays(np.asarray(h, dtype=np.float64), np.asarray(k, dtype=np.float64))
    s = h + k
    safe = np.where(s > 0, s, 1.0)  # bins empty in both: both terms are 0
    # h·log(2h/s) with h = 0 is 0: replace the log's argument by 1 where h = 0.
    th = h * np.log(np.where(h > 0, 2.0 * h / safe, 1.0))
    tk = k * np.log(np.where(k > 0, 2.0 * k / safe, 1.0))
    return np.sum(th + tk, axis=axis)


def jdm_to_views(hist: np.ndarray, stored: np.ndarray) -> np.ndarray:
    """JDM(c, j) between the current view's (|C|, |B|) histograms and each stored view's.

    ``stored`` has shape (m, |C|, |B|); the result has shape (m, |C|), indexed [j, c].
    """
    return jdm(hist[None], stored, axis=-1)


def jdm_bar(jdm_vc: np.ndarray) -> np.ndarray:
    """Eq. 10: JDM-bar_t(j) = Σ_c JDM_t(c, j) / |C|, from the (m, |C|) matrix; shape (m,)."""
    return jdm_vc.mean(axis=-1)


def is_home(jdm_vc: np.ndarray, psi: float, rule: TerminationRule = "min_channel_view") -> bool:
    """Termination test: has the robot reached a stored view?

    - ``"min_channel_view"`` (default, section IV-E): min_{c, j} JDM(c, j) < ψ — one channel
      of one stored view matching well is enough.
    - ``"min_view_mean"`` (Fig. 3, the "until" line): min_j JDM-bar(j) < ψ — all channels of
      one stored view must match on average (far more selective, see docs/learner.md).
    """
    if rule == "min_channel_view":
        return bool(jdm_vc.min() < psi)
    if rule == "min_view_mean":
        return bool(jdm_bar(jdm_vc).min() < psi)
    raise ValueError(f"unknown termination rule {rule!r}")
