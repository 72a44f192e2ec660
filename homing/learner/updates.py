"""The learning rules: eligibility traces (eq. 13) and the Sarsa(λ) update of Fig. 3."""

from __future__ import annotations

import numpy as np

from homing.learner.config import TraceKind, UpdateForm


def update_traces(
    e: np.ndarray, action: int, x: np.ndarray, gamma: float, lam: float, kind: TraceKind
) -> None:
    """Eq. 13, in place on e of shape (|A|, n): every e(a) ← γλ e(a); then e(a_t) += φ(s_t).

    'replacing' instead sets e(a_t)_i ← φ_i(s_t) wherever |φ_i| exceeds the decayed |e_i| — for
    one-hot features that is the usual e_i ← 1 (Singh & Sutton 1996); it is not in the paper.
    """
    e *= gamma * lam
    if kind == "accumulating":
        e[action] += x
    elif kind == "replacing":
        row = e[action]
        np.copyto(row, x, where=np.abs(x) > np.abs(row))
    else:
        raise ValueError(f"unknown trace kind {kind!r}")


def td_error(reward: float, q_sa: float, q_next: float, gamma: float, terminal: bool) -> float:
    """Fig. 3: δ_t = r_{t+1} + γ φ(s_{t+1})ᵀθ(a_{t+1}) − φ(s_t)ᵀθ(a_t).

    On a terminal transition there is no next action: δ_t = r_{t+1} − Q(s_t, a_t). A step-limit
    truncation is not terminal, so it bootstraps.
    """
    return reward - q_sa if terminal else reward + gamma * q_next - q_sa


def sarsa_update(
    theta: np.ndarray, e: np.ndarray, action: int, delta: float, alpha: float, form: UpdateForm
) -> None:
    """Fig. 3's parameter update, in place on θ of shape (|A|, n).

    - 'paper' (Fig. 3 as written): θ(a_t) ← θ(a_t) + α_ep e(a_t) δ_t; the other networks keep
      their weights though their traces are non-zero.
    - 'textbook' (Sutton & Barto, linear Sarsa(λ)): θ(a) ← θ(a) + α_ep e(a) δ_t for every a.
    """
    if form == "paper":
        theta[action] += (alpha * delta) * e[action]
    elif form == "textbook":
        theta += (alpha * delta) * e
    else:
        raise ValueError(f"unknown update form {form!r}")
