import math

import numpy as np
import pytest

from homing.learner import (
    action_probabilities,
    epsilon_gibbs,
    epsilon_greedy,
    gibbs,
    sample_action,
)

Q = np.array([1.0, 2.0, 3.0])


def test_eq15_gibbs_hand_computed():
    z = math.exp(-2) + math.exp(-1) + 1.0
    np.testing.assert_allclose(gibbs(Q), [math.exp(-2) / z, math.exp(-1) / z, 1 / z])
    np.testing.assert_allclose(gibbs(Q), [0.0900306, 0.2447285, 0.6652410], atol=1e-7)


def test_gibbs_temperature():
    # exp(q/τ) with q = [0, 2 ln 2], τ = 2 → [1, 2] / 3
    np.testing.assert_allclose(gibbs(np.array([0.0, 2 * math.log(2)]), 2.0), [1 / 3, 2 / 3])


def test_eq16_epsilon_greedy_hand_computed():
    # ε = 0.3, |A| = 3: 1 − 0.3 + 0.1 for the argmax, 0.1 for the others
    np.testing.assert_allclose(epsilon_greedy(Q, 0.3), [0.1, 0.1, 0.8])


def test_eq16_ties_share_the_greedy_mass():
    np.testing.assert_allclose(epsilon_greedy(np.array([5.0, 5.0, 1.0]), 0.3), [0.45, 0.45, 0.1])


def test_eq17_is_the_normalised_sum():
    expected = (np.array([0.0900306, 0.2447285, 0.6652410]) + [0.1, 0.1, 0.8]) / 2
    np.testing.assert_allclose(epsilon_gibbs(Q, 0.3), expected, atol=1e-7)


@pytest.mark.parametrize("kind", ["eps_gibbs", "eps_greedy", "gibbs"])
@pytest.mark.parametrize(
    "q", [Q, np.full(3, 774.0), np.array([1e4, 1e4 - 1, -1e4]), np.array([-1e4, 0.0, 1e4])]
)
def test_probabilities_sum_to_one_without_overflow(kind, q):
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        p = action_probabilities(q, epsilon=0.2, temperature=1.0, kind=kind)
    assert np.all(np.isfinite(p)) and np.all(p >= 0)
    assert p.sum() == pytest.approx(1.0, abs=1e-12)


def test_gibbs_at_1e4_picks_the_max():
    p = gibbs(np.array([1e4, 1e4 - 50, 0.0]))
    assert p[0] == pytest.approx(1.0) and p[2] == 0.0


def test_sampling_frequencies_follow_the_distribution():
    rng = np.random.default_rng(0)
    p = np.array([0.2, 0.5, 0.3])
    draws = np.array([sample_action(p, rng) for _ in range(20000)])
    np.testing.assert_allclose(np.bincount(draws, minlength=3) / draws.size, p, atol=0.015)
    assert sample_action(np.array([0.0, 0.0, 1.0]), rng) == 2
