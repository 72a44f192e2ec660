"""Per-episode schedules: Boyan's learning rate (eq. 14) and the exploration rate ε (V-B)."""

from __future__ import annotations

from homing.learner.config import EpsilonSchedule


def boyan_alpha(episode: int, alpha0: float, n0: float, final_episode: int) -> float:
    """Eq. 14: α_ep = α₀ · (n₀·N + 1) / (n₀·N + ep), N = final_episode, episodes counted from 1.

    So α₁ = α₀, and α falls to α₀ (n₀N + 1)/(n₀N + N) at the last episode.
    """
    if episode < 1:
        raise ValueError(f"episodes are counted from 1, got {episode}")
    n0_n = n0 * final_episode
    return alpha0 * ((n0_n + 1.0) / (n0_n + episode))  # exactly α₀ at episode 1


def epsilon_at(
    episode: int,
    epsilon0: float,
    epsilon_min: float,
    final_episode: int,
    decay_fraction: float,
    kind: EpsilonSchedule = "exponential",
) -> float:
    """ε for an episode (counted from 1): ε₀ at episode 1, falling to ε_min by episode
    1 + decay_fraction·N, then constant. The paper says only that ε starts near 0.5 and is
    'dropped gradually through episodes' (section V-B), so the shape is a parameter:
    'exponential' (geometric interpolation), 'linear', or 'constant' (ε₀ throughout)."""
    if episode < 1:
        raise ValueError(f"episodes are counted from 1, got {episode}")
    if kind == "constant" or epsilon0 == epsilon_min:
        return epsilon0
    span = decay_fraction * final_episode
    progress = 1.0 if span <= 0 else min(1.0, (episode - 1) / span)
    if kind == "exponential":
        if epsilon_min <= 0:
            raise ValueError("an exponential ε schedule needs epsilon_min > 0")
        return epsilon0 * (epsilon_min / epsilon0) ** progress
    if kind == "linear":
        return epsilon0 + (epsilon_min - epsilon0) * progress
    raise ValueError(f"unknown epsilon schedule {kind!r}")
