"""The learner on a task with a known optimum, and save / load / continue."""

import numpy as np
import pytest

from homing.learner import SarsaConfig, SarsaLambda

MOVES = np.array([(-1, 0), (1, 0), (0, -1), (0, 1)])  # up, down, left, right


class GridWorld:
    """A 5 x 5 grid with a wall across row 1 (open at column 0); one-hot features; −1 per step.

    From the start (0, 4) the shortest path goes left along row 0, down through the gap and
    right: 4 + 2 + 4 + 2 = 12 steps to the goal (4, 4).
    """

    size = 5
    walls = {(1, 1), (1, 2), (1, 3), (1, 4)}
    start = (0, 4)
    goal = (4, 4)
    optimum = 12
    n_features = size * size
    n_actions = 4

    def reset(self) -> np.ndarray:
        self.pos = self.start
        return self.phi()

    def phi(self) -> np.ndarray:
        x = np.zeros(self.n_features)
        x[self.pos[0] * self.size + self.pos[1]] = 1.0
        return x

    def step(self, action: int) -> tuple[np.ndarray, float, bool]:
        r, c = self.pos[0] + MOVES[action][0], self.pos[1] + MOVES[action][1]
        if 0 <= r < self.size and 0 <= c < self.size and (r, c) not in self.walls:
            self.pos = (r, c)
        return self.phi(), -1.0, self.pos == self.goal


def shortest_path(env: GridWorld) -> int:
    from collections import deque

    seen, queue = {env.start: 0}, deque([env.start])
    while queue:
        p = queue.popleft()
        for dr, dc in MOVES:
            q = (p[0] + dr, p[1] + dc)
            if 0 <= q[0] < env.size and 0 <= q[1] < env.size and q not in env.walls:
                if q not in seen:
                    seen[q] = seen[p] + 1
                    queue.append(q)
    return seen[env.goal]


def run_episodes(agent: SarsaLambda, env: GridWorld, n: int, max_steps: int = 200) -> list:
    stats = []
    for _ in range(n):
        out = agent.begin_episode(env.reset())
        for _ in range(max_steps):
            phi, reward, terminated = env.step(out.action)
            out = agent.step(reward, phi, terminated)
            if terminated:
                break
        stats.append(agent.end_episode())
    return stats


def greedy_rollout(agent: SarsaLambda, env: GridWorld, max_steps: int = 100) -> int:
    phi = env.reset()
    for t in range(1, max_steps + 1):
        phi, _, terminated = env.step(agent.greedy_action(phi))
        if terminated:
            return t
    return -1


def grid_config(**kw) -> SarsaConfig:
    base = dict(
        n_features=GridWorld.n_features,
        n_actions=GridWorld.n_actions,
        gamma=1.0,
        lam=0.8,
        theta_init=0.0,
        alpha_schedule="constant",
        alpha0=0.2,
        final_episode=150,
        epsilon0=0.5,
        epsilon_min=0.01,
    )
    base.update(kw)
    return SarsaConfig.paper(**base)


@pytest.mark.parametrize(
    "options",
    [
        dict(update="paper"),
        dict(update="textbook"),
        dict(policy="eps_greedy"),
        dict(policy="gibbs"),
        dict(traces="replacing"),
        dict(traces="dutch", update="textbook"),
        dict(centring=True, pessimistic_init=True, bias_init=-20.0, gamma=0.98),
    ],
    ids=lambda o: ",".join(f"{k}={v}" for k, v in o.items()),
)
def test_learns_the_shortest_path(options):
    env = GridWorld()
    assert shortest_path(env) == env.optimum
    agent = SarsaLambda(grid_config(**options), rng=0)
    stats = run_episodes(agent, env, 150)
    assert greedy_rollout(agent, env) == env.optimum
    assert np.mean([s.steps for s in stats[-20:]]) < 1.5 * env.optimum


def resume_config(**kw) -> SarsaConfig:
    # every piece of state in play: Boyan α, decaying ε, centring mean, bias, traces, RNG
    return grid_config(
        **kw,
        alpha_schedule="boyan",
        alpha0=0.3,
        n0=0.1,
        centring=True,
        pessimistic_init=True,
        bias_init=-5.0,
        final_episode=30,
    )


def test_save_load_continue_is_bit_identical(tmp_path):
    env = GridWorld()
    straight = SarsaLambda(resume_config(), rng=123)
    expected = run_episodes(straight, env, 30)

    first = SarsaLambda(resume_config(), rng=123)
    run_episodes(first, env, 12)
    first.save(tmp_path / "learner.npz")
    del first
    resumed = SarsaLambda.load(tmp_path / "learner.npz")
    assert resumed.episode == 13
    got = run_episodes(resumed, env, 18)

    np.testing.assert_array_equal(resumed.theta, straight.theta)
    np.testing.assert_array_equal(resumed.centring.mean, straight.centring.mean)
    assert [s.steps for s in got] == [s.steps for s in expected[12:]]
    assert [s.alpha for s in got] == [s.alpha for s in expected[12:]]


@pytest.mark.parametrize("traces", ["accumulating", "dutch"])
def test_save_load_mid_episode_continues_identically(tmp_path, traces):
    def run(stop_after: int | None) -> np.ndarray:
        env = GridWorld()
        agent = SarsaLambda(resume_config(traces=traces, update="textbook"), rng=7)
        run_episodes(agent, env, 3)
        out = agent.begin_episode(env.reset())
        for t in range(40):
            if t == stop_after:
                agent.save(tmp_path / "mid.npz")
                agent = SarsaLambda.load(tmp_path / "mid.npz")
            phi, reward, terminated = env.step(out.action)
            out = agent.step(reward, phi, terminated)
            if terminated:
                break
        agent.end_episode()
        run_episodes(agent, env, 3)
        return agent.theta

    np.testing.assert_array_equal(run(stop_after=5), run(stop_after=None))


def test_load_rejects_a_different_config(tmp_path):
    agent = SarsaLambda(resume_config(), rng=0)
    agent.save(tmp_path / "a.npz")
    other = SarsaLambda(grid_config(), rng=0)
    with np.load(tmp_path / "a.npz") as f:
        state = {k: f[k] for k in f.files}
    with pytest.raises(ValueError):
        other.load_state_dict(state)
