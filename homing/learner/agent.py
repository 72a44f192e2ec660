"""Linear Sarsa(λ) control with one network per action (section IV-H, Fig. 3).

The loop that drives it (CleanRL style)::

    agent = SarsaLambda(SarsaConfig.paper(), rng=seed)
    for episode in range(config.final_episode):
        out = agent.begin_episode(phi0)
        while True:
            phi, reward, terminated, truncated = env_step(out.action)
            out = agent.step(reward, phi, terminated)   # learns from the transition
            if terminated or truncated:                   # truncation: the update bootstrapped
                break
        stats = agent.end_episode()
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from homing.actions import Action
from homing.learner.centring import FeatureCentring
from homing.learner.config import SarsaConfig
from homing.learner.policy import action_probabilities, greedy_mask, sample_action
from homing.learner.schedules import boyan_alpha, epsilon_at
from homing.learner.updates import sarsa_update, td_error, true_online_update, update_traces

STATE_VERSION = 1


@dataclass(frozen=True)
class StepOutput:
    """The action to take next and what the logs need about the choice and the update."""

    action: int | None
    """a_{t+1} (None after a terminal transition: there is nothing left to do)."""
    q_values: np.ndarray
    """Q(s_{t+1}, ·) under θ before this step's update (the values a_{t+1} was drawn from)."""
    probs: np.ndarray
    """π(φ(s_{t+1}), ·) that a_{t+1} was drawn from (zeros after a terminal transition)."""
    exploratory: bool
    """a_{t+1} is not a greedy (argmax-Q) action; False when all actions tie (Fig. 6c)."""
    delta: float
    """δ_t of this update (NaN from begin_episode, where nothing is learned)."""


@dataclass(frozen=True)
class EpisodeStats:
    """Per-episode learner statistics (Fig. 5a-c, Fig. 6a-c)."""

    episode: int
    steps: int
    episode_return: float
    terminated: bool
    alpha: float
    epsilon: float
    actions_chosen: int
    exploratory_actions: int
    mean_abs_delta: float
    theta_mean: np.ndarray
    """Per action, shape (|A|,), over the non-bias weights."""
    theta_min: np.ndarray
    theta_max: np.ndarray
    theta_components: np.ndarray
    """θ at config.tracked_components, shape (|A|, k)."""
    tracked_components: tuple[int, ...]
    bias_weights: np.ndarray | None
    """θ of the bias feature per action, or None without one."""

    def as_dict(self) -> dict[str, float]:
        """Flat scalars for the logs, e.g. ``theta_mean/a0``, ``theta/a2/i386``."""
        out: dict[str, float] = {
            k: float(v)
            for k, v in asdict(self).items()
            if isinstance(v, (int, float, bool)) and k != "tracked_components"
        }
        for a in range(self.theta_mean.size):
            out[f"theta_mean/a{a}"] = float(self.theta_mean[a])
            out[f"theta_min/a{a}"] = float(self.theta_min[a])
            out[f"theta_max/a{a}"] = float(self.theta_max[a])
            for k, i in enumerate(self.tracked_components):
                out[f"theta/a{a}/i{i}"] = float(self.theta_components[a, k])
            if self.bias_weights is not None:
                out[f"theta_bias/a{a}"] = float(self.bias_weights[a])
        return out


class SarsaLambda:
    """On-policy linear Sarsa(λ): Q(s, a) = θ(a)ᵀφ(s), θ of shape (|A|, n).

    Runs on any linear-feature task. All randomness comes from one ``np.random.Generator``
    (passed in, or seeded from an int); give the agent its own so a save/load resumes exactly.

    About ``a₀``: Fig. 3 sets a₀ ← 2 (Go_Forward, 0-based; Right_Forward if read 1-based as in
    Matlab) once before the episode loop, but each episode then starts with "Generate a₀ using
    sampling of probability π(φ(s₀), a)". The sample overwrites the initial value before it is
    ever used, so we keep the assignment (``Action.GO_FORWARD`` in the constructor, as Fig. 3
    does) and sample a₀ from π in ``begin_episode``: the initial value never reaches the robot.
    """

    def __init__(self, config: SarsaConfig, rng: np.random.Generator | int | None = None):
        self.config = config
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        c = config
        self.theta = np.full((c.n_actions, c.n_weights), c.theta_init)  # Fig. 3: θ₀(a) = 1
        if c.pessimistic_init:
            self.theta[:, : c.n_features] = c.weight_init
            self.theta[:, c.n_features] = c.bias_init
        self.traces = np.zeros_like(self.theta)
        self.centring = FeatureCentring(c.n_features, centre=c.centring, bias=c.has_bias)
        self._tracked = c.tracked_components or tuple(
            int(i) for i in np.unique(np.linspace(0, c.n_features - 1, 5).round())
        )
        self.episode = 1  # the current (or next) episode, counted from 1 as in eq. 14
        self.arrivals = 0  # episodes ended by a terminal step (home), for schedule_clock
        self._recent = ""  # epsilon_miss_window: the last W episodes, "1" home, "0" not
        self._action: int | None = min(int(Action.GO_FORWARD), c.n_actions - 1)  # Fig. 3: a₀ ← 2
        self._x: np.ndarray | None = None  # learner input for s_t (centred, with bias)
        self._in_episode = False
        self._reset_episode_counters()

    # ---- schedules -------------------------------------------------------------------------
    @property
    def alpha(self) -> float:
        """α for the current episode (eq. 14, or constant)."""
        c = self.config
        if c.alpha_schedule == "constant":
            return c.alpha0
        return boyan_alpha(self.clock, c.alpha0, c.n0, c.final_episode)

    @property
    def epsilon(self) -> float:
        """ε for the current episode: the schedule's, or ε₀ × the share of the last
        ``epsilon_miss_window`` episodes that missed home where that is higher."""
        scheduled = self.epsilon_at(self.clock)
        if not self._recent:
            return scheduled
        misses = self._recent.count("0") / len(self._recent)
        return max(scheduled, self.config.epsilon0 * misses)

    @property
    def clock(self) -> int:
        """Where the schedules stand (from 1): the episode number, or 1 + arrivals so far."""
        return self.episode if self.config.schedule_clock == "episodes" else self.arrivals + 1

    @property
    def episode_epsilon(self) -> float:
        """ε fixed for the episode in progress, or for the last one ended (the final policy)."""
        return self._epsilon_ep

    def epsilon_at(self, episode: int) -> float:
        """ε of the schedule at ``episode`` (e.g. the last trained one, for the final policy)."""
        c = self.config
        return epsilon_at(
            episode,
            c.epsilon0,
            c.epsilon_min,
            c.final_episode,
            c.epsilon_decay_fraction,
            c.epsilon_schedule,
        )

    # ---- evaluation (no learning, no statistics change) ------------------------------------
    def q_values(self, phi: np.ndarray) -> np.ndarray:
        """Q(s, ·) for a raw feature vector, without updating the centring mean."""
        return self.theta @ self.centring(phi, update=False)

    def greedy_action(self, phi: np.ndarray) -> int:
        """argmax_a Q(s, a) (lowest index on ties)."""
        return int(np.argmax(self.q_values(phi)))

    def q_weights(self) -> np.ndarray:
        """Q as weights on the raw φ and a constant, shape (|A|, n + 1): Q(s, ·) = W [φ, 1].

        The centring mean is folded into the constant, so W keeps this Q however the mean
        moves later (a policy kept from mid-run, homing/experiment/select.py)."""
        n = self.config.n_features
        w = self.theta[:, :n]
        const = self.theta[:, n] if self.config.has_bias else np.zeros(len(w))
        return np.column_stack([w, const - w @ self.centring.mean])

    def set_q_weights(self, weights: np.ndarray) -> None:
        """Make Q the one ``q_weights`` returned (under the present centring mean)."""
        c = self.config
        if weights.shape != (c.n_actions, c.n_features + 1):
            want = (c.n_actions, c.n_features + 1)
            raise ValueError(f"Q weights of shape {weights.shape}, not {want}")
        w, const = weights[:, : c.n_features], weights[:, c.n_features]
        if not c.has_bias and np.any(const):
            raise ValueError("Q weights with a constant, for a learner without a bias feature")
        self.theta[:, : c.n_features] = w
        if c.has_bias:
            self.theta[:, c.n_features] = const + w @ self.centring.mean

    # ---- the Fig. 3 loop -------------------------------------------------------------------
    def begin_episode(self, phi0: np.ndarray) -> StepOutput:
        """Reset the eligibility traces, fix α_ep and ε for the episode, sample a₀ from π."""
        if self._in_episode:
            raise RuntimeError("end_episode() before starting a new episode")
        self._in_episode = True
        self._reset_episode_counters()
        self.traces.fill(0.0)  # Fig. 3: e₀(a) = 0 each episode
        self._x = self.centring(phi0, update=True)
        q = self.theta @ self._x
        self._action, probs, exploratory = self._choose(q)
        return StepOutput(self._action, q, probs, exploratory, math.nan)

    def step(self, reward: float, phi_next: np.ndarray, terminated: bool) -> StepOutput:
        """Learn from (s_t, a_t, r_{t+1}, s_{t+1}) and, unless terminal, choose a_{t+1}.

        Fig. 3 order: a_{t+1} is drawn from π(φ(s_{t+1})) under the current θ, then δ_t, the
        eligibility traces (eq. 13) and θ are updated. ``terminated`` means s_{t+1} is home
        (δ = r − Q(s_t, a_t)); for a step-limit truncation pass False, then call end_episode.
        """
        if not self._in_episode or self._x is None or self._action is None:
            raise RuntimeError("begin_episode() first (and not after a terminal step)")
        c = self.config
        x, a = self._x, self._action
        q_sa = float(self.theta[a] @ x)
        x_next = self.centring(phi_next, update=True)
        q_next = self.theta @ x_next
        if terminated:
            a_next, probs, exploratory = None, np.zeros(c.n_actions), False
            delta = td_error(reward, q_sa, 0.0, c.gamma, terminal=True)
        else:
            a_next, probs, exploratory = self._choose(q_next)
            delta = td_error(reward, q_sa, float(q_next[a_next]), c.gamma, terminal=False)
        if c.advantage_gap:  # advantage learning: the greedy action's lead over a_t counts too
            delta -= c.advantage_gap * (float((self.theta @ x).max()) - q_sa)
        if c.traces == "dutch":
            q_old, self._q_old = self._q_old, 0.0 if terminated else float(q_next[a_next])
            true_online_update(
                self.theta, self.traces, a, x, delta, q_sa, q_old, self._alpha_ep, c.gamma, c.lam
            )
        else:
            update_traces(self.traces, a, x, c.gamma, c.lam, c.traces)
            sarsa_update(self.theta, self.traces, a, delta, self._alpha_ep, c.update)
        self._x, self._action = x_next, a_next
        self._steps += 1
        self._return += reward
        self._sum_abs_delta += abs(delta)
        self._terminated = terminated
        return StepOutput(a_next, q_next, probs, exploratory, float(delta))

    def end_episode(self) -> EpisodeStats:
        """Close the episode (terminal or truncated), advance the episode counter, report."""
        if not self._in_episode:
            raise RuntimeError("no episode in progress")
        c = self.config
        w = self.theta[:, : c.n_features]
        stats = EpisodeStats(
            episode=self.episode,
            steps=self._steps,
            episode_return=self._return,
            terminated=self._terminated,
            alpha=self._alpha_ep,
            epsilon=self._epsilon_ep,
            actions_chosen=self._chosen,
            exploratory_actions=self._exploratory,
            mean_abs_delta=self._sum_abs_delta / max(self._steps, 1),
            theta_mean=w.mean(axis=1),
            theta_min=w.min(axis=1),
            theta_max=w.max(axis=1),
            theta_components=w[:, list(self._tracked)].copy(),
            tracked_components=self._tracked,
            bias_weights=self.theta[:, c.n_features].copy() if c.has_bias else None,
        )
        self._in_episode = False
        self._x = None
        self.episode += 1
        self.arrivals += int(self._terminated)
        if window := c.epsilon_miss_window:
            self._recent = (self._recent + str(int(self._terminated)))[-window:]
        return stats

    def _choose(self, q: np.ndarray) -> tuple[int, np.ndarray, bool]:
        c = self.config
        probs = action_probabilities(q, self._epsilon_ep, c.temperature, c.policy)
        a = sample_action(probs, self.rng)
        exploratory = not bool(greedy_mask(q)[a])
        self._chosen += 1
        self._exploratory += int(exploratory)
        return a, probs, exploratory

    def _reset_episode_counters(self) -> None:
        self._steps = 0
        self._return = 0.0
        self._sum_abs_delta = 0.0
        self._terminated = False
        self._chosen = 0
        self._exploratory = 0
        self._alpha_ep = self.alpha
        self._epsilon_ep = self.epsilon
        self._q_old = 0.0  # true online Sarsa(λ): Q(s', a') of the step before

    # ---- persistence -----------------------------------------------------------------------
    _COUNTERS = (
        "_steps",
        "_return",
        "_sum_abs_delta",
        "_terminated",
        "_chosen",
        "_exploratory",
        "_alpha_ep",
        "_epsilon_ep",
        "_in_episode",
        "_action",
        "episode",
        "arrivals",
    )

    def _counters(self) -> tuple[str, ...]:
        # Q_old exists only for dutch traces, the recent outcomes only with epsilon_miss_window;
        # other checkpoints keep their format byte for byte.
        counters = self._COUNTERS
        if self.config.traces == "dutch":
            counters += ("_q_old",)
        if self.config.epsilon_miss_window:
            counters += ("_recent",)
        return counters

    def state_dict(self) -> dict[str, np.ndarray]:
        """The whole learner state as arrays (``np.savez``-ready): θ, traces, centring
        statistics, episode counter and in-episode position, config and the RNG state."""
        meta = {
            "version": STATE_VERSION,
            "config": self.config.model_dump(),
            "counters": {k: getattr(self, k) for k in self._counters()},
            "bit_generator": type(self.rng.bit_generator).__name__,
            "rng_state": self.rng.bit_generator.state,
        }
        state = {
            "theta": self.theta.copy(),
            "traces": self.traces.copy(),
            "x": np.array([]) if self._x is None else self._x.copy(),
            "meta": np.array(json.dumps(meta)),
        }
        state.update({f"centring/{k}": v for k, v in self.centring.state_dict().items()})
        return state

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        meta = json.loads(str(state["meta"]))
        if meta["version"] != STATE_VERSION:
            raise ValueError(f"unsupported learner state version {meta['version']}")
        if SarsaConfig.model_validate(meta["config"]) != self.config:
            raise ValueError("state was saved with a different SarsaConfig")
        if state["theta"].shape != self.theta.shape:
            raise ValueError(f"theta shape {state['theta'].shape} != {self.theta.shape}")
        self.theta = np.array(state["theta"], dtype=np.float64)
        self.traces = np.array(state["traces"], dtype=np.float64)
        self._x = np.array(state["x"], dtype=np.float64) if state["x"].size else None
        for k, v in meta["counters"].items():
            setattr(self, k, v)
        self.centring.load_state_dict(
            {k.removeprefix("centring/"): v for k, v in state.items() if k.startswith("centring/")}
        )
        bit_generator = getattr(np.random, meta["bit_generator"])()
        bit_generator.state = meta["rng_state"]
        self.rng = np.random.Generator(bit_generator)

    def save(self, path: str | Path) -> None:
        """Write the whole state to one ``.npz`` file."""
        with open(path, "wb") as f:
            np.savez(f, **self.state_dict())

    @classmethod
    def load(cls, path: str | Path) -> SarsaLambda:
        """A fresh learner that continues exactly where the saved one stopped."""
        with np.load(path, allow_pickle=False) as data:
            state: dict[str, Any] = {k: data[k] for k in data.files}
        agent = cls(SarsaConfig.model_validate(json.loads(str(state["meta"]))["config"]))
        agent.load_state_dict(state)
        return agent
