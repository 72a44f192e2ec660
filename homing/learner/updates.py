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
    'dutch' traces belong to true online Sarsa(λ) and are updated by ``true_online_update``.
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


def true_online_update(
    theta: np.ndarray,
    z: np.ndarray,
    action: int,
    x: np.ndarray,
    delta: float,
    q_sa: float,
    q_old: float,
    alpha: float,
    gamma: float,
    lam: float,
) -> None:
    """True online Sarsa(λ) (van Seijen et al. 2016, JMLR 17(145), Algorithm 2), in place.

    Not in the paper. With one network per action the feature vector of (s, a) is x in the
    block of a and 0 elsewhere, so the dutch trace and the weight update read, per step:
    z ← γλ z + (1 − α γ λ z(a)ᵀx) x in block a;  θ ← θ + α (δ + Q − Q_old) z − α (Q − Q_old) x
    in block a, with Q = θ(a)ᵀx before the update and Q_old the previous step's Q(s', a').
    Every θ(a) moves by its own trace, as the 'textbook' update form.
    """
    zx = float(z[action] @ x)
    z *= gamma * lam
    z[action] += (1.0 - alpha * gamma * lam * zx) * x
    theta += (alpha * (delta + q_sa - q_old)) * z
    theta[action] -= (alpha * (q_sa - q_old)) * x
