import math

import pytest

from homing.learner import boyan_alpha, epsilon_at


def test_eq14_boyan_alpha_first_and_last_episode():
    # α₀ = 0.01, n₀ = 0.2, N = 500: n₀N = 100
    assert boyan_alpha(1, 0.01, 0.2, 500) == 0.01
    assert boyan_alpha(500, 0.01, 0.2, 500) == pytest.approx(0.01 * 101 / 600)
    assert boyan_alpha(250, 0.01, 0.2, 500) == pytest.approx(0.01 * 101 / 350)
    with pytest.raises(ValueError):
        boyan_alpha(0, 0.01, 0.2, 500)


def test_boyan_alpha_decreases():
    alphas = [boyan_alpha(ep, 1e-3, 0.2, 100) for ep in range(1, 101)]
    assert all(a > b for a, b in zip(alphas[:-1], alphas[1:], strict=True))


def test_epsilon_exponential_linear_constant():
    # decay over 0.6·500 = 300 episodes: ε₀ at 1, ε_min at 301, geometric mean half way
    args = (0.5, 0.05, 500, 0.6)
    assert epsilon_at(1, *args) == 0.5
    assert epsilon_at(151, *args) == pytest.approx(math.sqrt(0.5 * 0.05))
    assert epsilon_at(301, *args) == pytest.approx(0.05)
    assert epsilon_at(500, *args) == pytest.approx(0.05)
    assert epsilon_at(151, *args, kind="linear") == pytest.approx(0.275)
    assert epsilon_at(400, *args, kind="constant") == 0.5
