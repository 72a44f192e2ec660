"""Eq. 13, the Fig. 3 δ and θ update, and a two-step Sarsa(λ) example by hand."""

import numpy as np
import pytest

from homing.learner import SarsaConfig, SarsaLambda, sarsa_update, td_error, update_traces
from homing.learner.updates import true_online_update


def test_eq13_traces_decay_by_gamma_lambda_and_accumulate():
    e = np.array([[1.0, 2.0], [3.0, 4.0]])
    update_traces(e, action=1, x=np.array([0.5, 0.5]), gamma=0.9, lam=0.8, kind="accumulating")
    np.testing.assert_allclose(e, [[0.72, 1.44], [2.16 + 0.5, 2.88 + 0.5]])


def test_replacing_traces():
    e = np.array([[1.0, 0.1]])
    update_traces(e, action=0, x=np.array([0.4, 0.5]), gamma=1.0, lam=0.5, kind="replacing")
    np.testing.assert_allclose(e, [[0.5, 0.5]])  # decayed 0.5 kept; 0.05 replaced by 0.5


def test_fig3_td_error():
    assert td_error(-1.0, q_sa=2.0, q_next=3.0, gamma=0.9, terminal=False) == pytest.approx(-0.3)
    assert td_error(-1.0, q_sa=2.0, q_next=3.0, gamma=0.9, terminal=True) == -3.0


def test_fig3_update_paper_moves_only_the_taken_action():
    theta = np.zeros((2, 2))
    e = np.array([[1.0, 2.0], [3.0, 4.0]])
    sarsa_update(theta, e, action=0, delta=-2.0, alpha=0.1, form="paper")
    np.testing.assert_allclose(theta, [[-0.2, -0.4], [0.0, 0.0]])
    sarsa_update(theta, e, action=0, delta=-2.0, alpha=0.1, form="textbook")
    np.testing.assert_allclose(theta, [[-0.4, -0.8], [-0.6, -0.8]])


def greedy_config(**kw) -> SarsaConfig:
    return SarsaConfig.paper(
        n_features=2,
        n_actions=2,
        gamma=0.9,
        lam=0.5,
        alpha_schedule="constant",
        alpha0=0.1,
        policy="eps_greedy",
        epsilon_schedule="constant",
        epsilon0=0.0,
        epsilon_min=0.0,
        **kw,
    )


@pytest.mark.parametrize("form, theta0_final", [("paper", [0.89, 0.0]), ("textbook", [0.80, 0.0])])
def test_two_step_sarsa_lambda_by_hand(form, theta0_final):
    agent = SarsaLambda(greedy_config(update=form), rng=0)
    agent.theta[:] = [[1.0, 0.0], [0.0, 1.0]]
    # φ0 = [1, 0]: Q = [1, 0] → a0 = 0
    out = agent.begin_episode(np.array([1.0, 0.0]))
    assert out.action == 0
    # step 1: r = −1, φ1 = [0, 1], Q(φ1) = [0, 1] → a1 = 1
    #   δ0 = −1 + 0.9·1 − 1 = −1.1;  e(0) = φ0 = [1, 0];  θ(0) += 0.1·(−1.1)·[1, 0] = [0.89, 0]
    out = agent.step(-1.0, np.array([0.0, 1.0]), terminated=False)
    assert out.action == 1 and out.delta == pytest.approx(-1.1)
    np.testing.assert_allclose(agent.theta, [[0.89, 0.0], [0.0, 1.0]])
    # step 2 (terminal): r = −1; δ1 = −1 − θ(1)·φ1 = −2
    #   e(0) = 0.45·[1, 0];  e(1) = φ1 = [0, 1];  θ(1) += 0.1·(−2)·[0, 1] = [0, 0.8]
    #   paper: θ(0) stays [0.89, 0]; textbook: θ(0) += 0.1·(−2)·[0.45, 0] = [0.80, 0]
    out = agent.step(-1.0, np.array([1.0, 1.0]), terminated=True)
    assert out.action is None and out.delta == pytest.approx(-2.0)
    np.testing.assert_allclose(agent.traces, [[0.45, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(agent.theta, [theta0_final, [0.0, 0.8]])
    stats = agent.end_episode()
    assert stats.steps == 2 and stats.episode_return == -2.0 and stats.terminated


def test_truncation_bootstraps_and_traces_reset_next_episode():
    agent = SarsaLambda(greedy_config(), rng=0)
    agent.theta[:] = [[2.0, 0.0], [0.0, 3.0]]
    agent.begin_episode(np.array([1.0, 0.0]))  # a0 = 0, Q = 2
    out = agent.step(-1.0, np.array([0.0, 1.0]), terminated=False)  # a1 = 1, Q = 3
    assert out.delta == pytest.approx(-1.0 + 0.9 * 3.0 - 2.0)  # bootstrapped: 0.7
    stats = agent.end_episode()  # the step limit: not terminal
    assert not stats.terminated
    agent.begin_episode(np.array([0.0, 1.0]))
    np.testing.assert_array_equal(agent.traces, 0.0)


def test_true_online_sarsa_with_lambda_0_is_one_step_sarsa():
    """With λ = 0 the dutch trace is x itself and the Q_old terms cancel: θ += α δ x."""
    runs = []
    for traces in ("dutch", "accumulating"):
        c = SarsaConfig.paper(
            n_features=4, lam=0.0, traces=traces, update="textbook", alpha_schedule="constant"
        )
        agent = SarsaLambda(c.model_copy(update={"alpha0": 0.1}), rng=0)
        phis = np.random.default_rng(3).random((12, 4))
        agent.begin_episode(phis[0])
        for phi in phis[1:]:
            agent.step(-1.0, phi, terminated=False)
        runs.append(agent.theta.copy())
    np.testing.assert_allclose(runs[0], runs[1], rtol=0, atol=1e-12)
    assert not np.allclose(runs[0], SarsaConfig.paper(n_features=4).theta_init)  # it learned


def test_true_online_update_matches_the_stacked_algorithm():
    """One step of Algorithm 2 (van Seijen et al. 2016) on the stacked (|A|·n) vectors."""
    rng = np.random.default_rng(0)
    theta, z = rng.normal(size=(3, 4)), rng.normal(size=(3, 4))
    x = rng.normal(size=4)
    a, alpha, gamma, lam, delta, q_old = 1, 0.05, 0.9, 0.7, 0.3, -0.2
    q = float(theta[a] @ x)
    w, zz, xs = theta.ravel().copy(), z.ravel().copy(), np.zeros(12)
    xs[a * 4 : (a + 1) * 4] = x
    zz = gamma * lam * zz + (1 - alpha * gamma * lam * (z.ravel() @ xs)) * xs
    w = w + alpha * (delta + q - q_old) * zz - alpha * (q - q_old) * xs
    true_online_update(theta, z, a, x, delta, q, q_old, alpha, gamma, lam)
    np.testing.assert_allclose(theta.ravel(), w, rtol=0, atol=1e-12)
    np.testing.assert_allclose(z.ravel(), zz, rtol=0, atol=1e-12)


def test_dutch_traces_need_the_textbook_update():
    with pytest.raises(ValueError, match="textbook"):
        SarsaConfig.paper(n_features=2, traces="dutch", update="paper")
