"""The action-selection policy: Gibbs soft-max (eq. 15), ε-greedy (eq. 16), their mix (eq. 17)."""

from __future__ import annotations

import numpy as np

from homing.learner.config import PolicyKind


def greedy_mask(q: np.ndarray) -> np.ndarray:
    """The actions whose Q equals the maximum (the argmax set; several when tied)."""
    return q == q.max()


def gibbs(q: np.ndarray, temperature: float = 1.0) -> np.ndarray:
    """Eq. 15: Gibbs(a) = exp(Q(s, a)/τ) / Σ_j exp(Q(s, a_j)/τ).

    The maximum is subtracted before exp (the ratio is unchanged), so Q of 1e4 cannot overflow;
    the paper's τ is 1.
    """
    z = np.exp((q - q.max()) / temperature)
    return z / z.sum()


def epsilon_greedy(q: np.ndarray, epsilon: float) -> np.ndarray:
    """Eq. 16: 1 − ε + ε/|A| for the argmax action, ε/|A| for the others.

    Ties (e.g. every Q equal at θ₀ = 1) share the greedy mass 1 − ε equally, which is the
    distribution of a uniformly random tie-break; the paper's argmax does not say.
    """
    mask = greedy_mask(q)
    p = np.full(q.shape, epsilon / q.size)
    p[mask] += (1.0 - epsilon) / mask.sum()
    return p


def epsilon_gibbs(q: np.ndarray, epsilon: float, temperature: float = 1.0) -> np.ndarray:
    """Eq. 17, normalised: π = (Gibbs + Pr_ε) / 2.

    Eq. 17 as printed adds two distributions that each sum to 1, so it sums to 2; dividing by 2
    makes it a distribution: an even mixture of eq. 15 and eq. 16.
    """
    return 0.5 * (gibbs(q, temperature) + epsilon_greedy(q, epsilon))


def action_probabilities(
    q: np.ndarray, epsilon: float, temperature: float = 1.0, kind: PolicyKind = "eps_gibbs"
) -> np.ndarray:
    """π(φ(s), ·) for the configured policy kind."""
    if kind == "eps_gibbs":
        return epsilon_gibbs(q, epsilon, temperature)
    if kind == "eps_greedy":
        return epsilon_greedy(q, epsilon)
    if kind == "gibbs":
        return gibbs(q, temperature)
    raise ValueError(f"unknown policy kind {kind!r}")


def sample_action(p: np.ndarray, rng: np.random.Generator) -> int:
    """Draw an action index from the distribution p (one uniform draw, inverse CDF)."""
    cdf = np.cumsum(p)
    return min(int(np.searchsorted(cdf, rng.random() * cdf[-1], side="right")), p.size - 1)
