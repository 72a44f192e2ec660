import numpy as np
import pytest

from homing.learner import Action, SarsaConfig, SarsaLambda


def test_paper_preset():
    c = SarsaConfig.paper()
    assert (c.n_features, c.n_actions, c.gamma, c.lam, c.theta_init) == (774, 3, 1.0, 0.8, 1.0)
    assert (c.policy, c.update, c.traces, c.alpha_schedule) == (
        "eps_gibbs",
        "paper",
        "accumulating",
        "boyan",
    )
    assert c.epsilon0 == 0.5 and not c.centring and not c.pessimistic_init and not c.has_bias
    agent = SarsaLambda(c, rng=0)
    assert agent.theta.shape == (3, 774) and np.all(agent.theta == 1.0)
    phi = np.random.default_rng(0).random(774)
    np.testing.assert_allclose(agent.q_values(phi), phi.sum())  # Q = θ(a)·φ with θ = 1
    assert [a.name for a in Action] == ["LEFT_FORWARD", "RIGHT_FORWARD", "GO_FORWARD"]


def test_centring_bias_and_pessimistic_start():
    c = SarsaConfig.paper(n_features=4, centring=True, pessimistic_init=True, bias_init=-50.0)
    agent = SarsaLambda(c, rng=0)
    assert agent.theta.shape == (3, 5)
    np.testing.assert_array_equal(agent.theta[:, :4], 0.0)
    np.testing.assert_array_equal(agent.theta[:, 4], -50.0)
    out = agent.begin_episode(np.array([1.0, 1.0, 0.5, 0.0]))
    np.testing.assert_allclose(out.q_values, -50.0)  # first vector centres to 0; bias 1
    agent.step(-1.0, np.array([0.0, 1.0, 0.5, 0.0]), terminated=False)
    np.testing.assert_allclose(agent.centring.mean, [0.5, 1.0, 0.5, 0.0])
    x = agent.centring(np.array([1.0, 1.0, 1.0, 1.0]), update=False)
    np.testing.assert_allclose(x, [0.5, 0.0, 0.5, 1.0, 1.0])


def test_a0_is_sampled_from_the_policy_not_fixed_to_go_forward():
    c = SarsaConfig.paper(
        n_features=2,
        policy="eps_greedy",
        epsilon_schedule="constant",
        epsilon0=0.0,
        epsilon_min=0.0,
    )
    agent = SarsaLambda(c, rng=0)
    agent.theta[:] = [[5.0, 0.0], [0.0, 0.0], [1.0, 0.0]]
    assert agent.begin_episode(np.array([1.0, 0.0])).action == Action.LEFT_FORWARD


def test_exploratory_flag_marks_non_greedy_actions():
    c = SarsaConfig.paper(
        n_features=3,
        policy="eps_greedy",
        epsilon_schedule="constant",
        epsilon0=1.0,
        epsilon_min=1.0,
        alpha_schedule="constant",
        alpha0=0.0,
    )
    agent = SarsaLambda(c, rng=1)
    agent.theta[:] = np.diag([1.0, 2.0, 3.0])
    phi = np.ones(3)  # Q = [1, 2, 3]: greedy is 2
    outs = [agent.begin_episode(phi)] + [agent.step(-1.0, phi, False) for _ in range(2999)]
    flags = np.array([o.exploratory for o in outs])
    np.testing.assert_array_equal(flags, [o.action != 2 for o in outs])
    assert flags.mean() == pytest.approx(2 / 3, abs=0.03)  # ε = 1: uniform
    stats = agent.end_episode()
    assert stats.exploratory_actions == flags.sum() and stats.actions_chosen == 3000


def test_no_exploratory_flag_when_all_actions_tie():
    agent = SarsaLambda(SarsaConfig.paper(n_features=5), rng=0)
    assert not agent.begin_episode(np.ones(5)).exploratory  # θ = 1: every Q equal


def test_episode_stats_alpha_epsilon_and_theta_summaries():
    c = SarsaConfig.paper(
        n_features=6, final_episode=4, alpha0=0.1, n0=0.5, tracked_components=(0, 5)
    )
    agent = SarsaLambda(c, rng=0)
    rows = []
    for _ in range(4):
        agent.begin_episode(np.ones(6))
        agent.step(-1.0, np.ones(6), terminated=True)
        rows.append(agent.end_episode())
    assert rows[0].alpha == 0.1 and rows[0].epsilon == 0.5
    assert rows[-1].alpha == pytest.approx(0.1 * (2 + 1) / (2 + 4))  # eq. 14 at N = 4
    assert rows[-1].theta_components.shape == (3, 2) and rows[-1].theta_mean.shape == (3,)
    d = rows[-1].as_dict()
    assert {"alpha", "epsilon", "steps", "theta_mean/a0", "theta/a2/i5"} <= d.keys()
    assert rows[-1].bias_weights is None


def test_same_seed_same_actions_and_generator_is_used():
    c = SarsaConfig.paper(n_features=3)
    phi = np.array([0.1, 0.2, 0.3])
    runs = []
    for _ in range(2):
        agent = SarsaLambda(c, rng=np.random.default_rng(42))
        out = agent.begin_episode(phi)
        acts = [out.action] + [agent.step(-1.0, phi, False).action for _ in range(50)]
        runs.append(acts)
    assert runs[0] == runs[1] and len(set(runs[0])) > 1


def test_misuse_is_an_error():
    agent = SarsaLambda(SarsaConfig.paper(n_features=2), rng=0)
    with pytest.raises(RuntimeError):
        agent.step(-1.0, np.ones(2), False)
    agent.begin_episode(np.ones(2))
    with pytest.raises(RuntimeError):
        agent.begin_episode(np.ones(2))
    agent.step(0.0, np.ones(2), terminated=True)
    with pytest.raises(RuntimeError):
        agent.step(0.0, np.ones(2), terminated=False)
    with pytest.raises(ValueError):
        SarsaConfig.paper(n_features=2, gamma=1.5)


def test_arrivals_clock_holds_the_schedules_until_home_is_reached(tmp_path):
    c = SarsaConfig.paper(
        n_features=2, alpha0=0.01, n0=0.1, final_episode=10, schedule_clock="arrivals"
    )
    agent = SarsaLambda(c, rng=0)
    phi = np.array([1.0, 0.5])

    def episode(home: bool):
        agent.begin_episode(phi)
        agent.step(-1.0, phi, terminated=home)
        return agent.end_episode()

    for _ in range(3):  # truncated episodes: the schedules stand still
        stats = episode(home=False)
        assert (stats.alpha, stats.epsilon) == (c.alpha0, c.epsilon0)
    episode(home=True)
    assert agent.arrivals == 1 and agent.clock == 2 and agent.episode == 5
    assert agent.alpha < c.alpha0 and agent.epsilon < c.epsilon0
    assert agent.epsilon == agent.epsilon_at(2)
    stats = episode(home=False)
    assert stats.epsilon == agent.episode_epsilon == agent.epsilon_at(2)
    agent.save(tmp_path / "a.npz")
    assert SarsaLambda.load(tmp_path / "a.npz").clock == 2

    by_episode = SarsaLambda(SarsaConfig.paper(n_features=2, final_episode=10), rng=0)
    by_episode.begin_episode(phi)
    by_episode.step(-1.0, phi, terminated=False)
    by_episode.end_episode()
    assert by_episode.clock == 2 and by_episode.arrivals == 0


def test_epsilon_rises_again_when_a_trial_stops_reaching_home(tmp_path):
    # ε falls to its floor within 2 arrivals; then misses push it back up to ε₀ × their share.
    c = SarsaConfig.paper(
        n_features=2,
        final_episode=10,
        epsilon_decay_fraction=0.2,
        schedule_clock="arrivals",
        epsilon_miss_window=4,
    )
    agent = SarsaLambda(c, rng=0)
    phi = np.array([1.0, 0.5])

    def episode(home: bool) -> float:
        agent.begin_episode(phi)
        agent.step(-1.0, phi, terminated=home)
        return agent.end_episode().epsilon

    for _ in range(4):
        episode(home=True)
    assert agent.epsilon == pytest.approx(c.epsilon_min)  # 4 of the last 4 home: the schedule
    seen = [episode(home=False) for _ in range(4)]
    # the episode after k misses of the last 4 runs at ε₀ · k / 4 where that beats the floor
    assert seen == pytest.approx([c.epsilon_min, 0.125, 0.25, 0.375])
    assert agent.epsilon == c.epsilon0
    agent.save(tmp_path / "a.npz")
    again = SarsaLambda.load(tmp_path / "a.npz")
    assert again.epsilon == c.epsilon0 and again._recent == "0000"
    episode(home=True)
    assert agent.epsilon == pytest.approx(0.375)  # one of the last four home

    off = SarsaConfig.paper(n_features=2, final_episode=10, schedule_clock="arrivals")
    assert "epsilon_miss_window" not in off.model_dump()  # records of runs without it unchanged
    assert c.recorded()["epsilon_miss_window"] == 4


def test_advantage_learning_widens_the_gap_to_the_greedy_action():
    """β > 0 subtracts β (max_b Q(s, b) − Q(s, a)) from δ: a non-greedy action's Q falls
    further below the greedy one's than plain Sarsa leaves it; a greedy one's update is Sarsa's."""
    phi = np.array([1.0, 0.0])

    def after_one_step(beta: float, action: int) -> np.ndarray:
        c = SarsaConfig.paper(n_features=2, update="textbook", advantage_gap=beta, gamma=0.9)
        agent = SarsaLambda(c, rng=0)
        agent.theta[:] = [[1.0, 0.0], [3.0, 0.0], [2.0, 0.0]]  # Q(s) = 1, 3, 2: a1 greedy
        agent.begin_episode(phi)
        agent._action = action
        agent.step(-1.0, phi, terminated=True)
        return agent.theta @ phi

    sarsa, advantage = after_one_step(0.0, 0), after_one_step(0.5, 0)
    # δ = −1 − 1 = −2 for Sarsa; −2 − 0.5 (3 − 1) = −3 with β = 0.5: a0 moves 1.5 × as far
    assert (sarsa[0] - 1.0) / (advantage[0] - 1.0) == pytest.approx(2 / 3)
    assert sarsa[1:] == pytest.approx([3.0, 2.0]) and advantage[1:] == pytest.approx([3.0, 2.0])
    assert after_one_step(0.5, 1) == pytest.approx(after_one_step(0.0, 1))  # greedy: no gap
    off = SarsaConfig.paper(n_features=2)
    assert "advantage_gap" not in off.model_dump()  # records of runs without it unchanged
    assert SarsaConfig.paper(n_features=2, advantage_gap=0.5).recorded()["advantage_gap"] == 0.5


def test_q_weights_keep_a_policy_however_the_centring_mean_moves():
    """q_weights folds the centring mean into the constant: set back later, under another
    mean, Q is the one that was saved (a kept policy, homing/experiment/keep.py)."""
    c = SarsaConfig.paper(n_features=3, centring=True, update="textbook")
    agent = SarsaLambda(c, rng=1)
    rng = np.random.default_rng(2)
    phis = rng.random((6, 3))
    agent.begin_episode(phis[0])
    for phi in phis[1:3]:
        agent.step(-1.0, phi, terminated=False)
    saved, q_then = agent.q_weights(), [agent.q_values(p) for p in phis]
    for phi in phis[3:]:
        agent.step(-1.0, phi, terminated=False)  # θ and the centring mean move on
    assert not np.allclose([agent.q_values(p) for p in phis], q_then)
    agent.set_q_weights(saved)
    assert np.allclose([agent.q_values(p) for p in phis], q_then)
    with pytest.raises(ValueError, match="shape"):
        agent.set_q_weights(saved[:, :3])
    plain = SarsaLambda(SarsaConfig.paper(n_features=3), rng=1)  # no bias feature
    with pytest.raises(ValueError, match="constant"):
        plain.set_q_weights(saved)
