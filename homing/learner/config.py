"""Configuration of the Sarsa(λ) learner: a typed dataclass, one docstring per field."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any, Literal

PolicyKind = Literal["eps_gibbs", "eps_greedy", "gibbs"]
AlphaSchedule = Literal["boyan", "constant"]
EpsilonSchedule = Literal["exponential", "linear", "constant"]
TraceKind = Literal["accumulating", "replacing"]
UpdateForm = Literal["paper", "textbook"]
ScheduleClock = Literal["episodes", "arrivals"]


@dataclass(frozen=True)
class SarsaConfig:
    """Everything the learner needs; ``SarsaConfig.paper()`` is the paper's configuration.

    The defaults are the paper's choices where it states them; α₀, n₀, ε_min and the ε schedule
    are not stated in the paper (docs/learner.md lists every such choice).
    """

    n_features: int
    """n: length of the feature vector φ(s) handed to the learner (774 in the paper)."""
    n_actions: int = 3
    """|A|; one linear network θ(a) per action (section IV-H)."""
    gamma: float = 1.0
    """γ, the discount rate (section V-A: 1). The prototype needed 0.98."""
    lam: float = 0.8
    """λ, the eligibility-trace decay (section V-A: 0.8)."""
    alpha_schedule: AlphaSchedule = "boyan"
    """'boyan': α per episode from eq. 14; 'constant': α = alpha0 throughout."""
    alpha0: float = 1e-4
    """α₀ of eq. 14 (not given in the paper; the prototype tried 1e-4 to 1e-3)."""
    n0: float = 0.2
    """n₀ of eq. 14, a fraction of final_episode (not given in the paper)."""
    final_episode: int = 500
    """N = final_episode of eq. 14 and of the ε schedule (section V: 500 episodes)."""
    policy: PolicyKind = "eps_gibbs"
    """'eps_gibbs': (Gibbs + ε-greedy)/2 (eq. 17); pure 'eps_greedy' (eq. 16); 'gibbs' (eq. 15)."""
    temperature: float = 1.0
    """τ of the Gibbs soft-max, exp(Q/τ) (the paper's eq. 15 has τ = 1)."""
    epsilon_schedule: EpsilonSchedule = "exponential"
    """How ε falls per episode from epsilon0 to epsilon_min; 'constant' keeps epsilon0."""
    epsilon0: float = 0.5
    """ε at episode 1 (section V-B: 'almost 50%')."""
    epsilon_min: float = 0.05
    """ε after the decay (not given in the paper)."""
    epsilon_decay_fraction: float = 0.6
    """ε reaches epsilon_min after this fraction of final_episode, then stays there."""
    schedule_clock: ScheduleClock = "episodes"
    """What the α (eq. 14) and ε schedules count. 'episodes': the episode number, as the paper
    ('dropped gradually through episodes'). 'arrivals' (ours): 1 + the number of episodes that
    ended at home so far, so a trial that has not yet found home keeps exploring and learning
    at the start values instead of cooling down by the calendar."""
    traces: TraceKind = "accumulating"
    """'accumulating' (eq. 13) or 'replacing' (e ← φ where |φ| exceeds the decayed |e|)."""
    update: UpdateForm = "paper"
    """'paper': Fig. 3, only θ(a_t) moves, by α δ e(a_t); 'textbook': every θ(a) by α δ e(a)."""
    theta_init: float = 1.0
    """θ₀: every weight starts here (Fig. 3: θ₀(a) = 1), unless pessimistic_init."""
    centring: bool = False
    """Prototype fix 1: subtract a running mean from φ and append a bias feature (constant 1)."""
    pessimistic_init: bool = False
    """Prototype fix 2: bias weight starts at bias_init, the others at weight_init. Appends the
    bias feature even without centring."""
    bias_init: float = -50.0
    """Initial bias weight when pessimistic_init."""
    weight_init: float = 0.0
    """Initial value of the non-bias weights when pessimistic_init."""
    tracked_components: tuple[int, ...] = ()
    """θ component indices reported per episode (Fig. 5c); empty: 5 evenly spread indices."""

    def __post_init__(self) -> None:
        if self.n_features < 1 or self.n_actions < 1:
            raise ValueError("n_features and n_actions must be >= 1")
        if not (0.0 <= self.gamma <= 1.0 and 0.0 <= self.lam <= 1.0):
            raise ValueError("gamma and lam must be in [0, 1]")
        if self.final_episode < 1 or self.temperature <= 0:
            raise ValueError("final_episode must be >= 1 and temperature > 0")
        if not 0.0 <= self.epsilon_min <= self.epsilon0 <= 1.0:
            raise ValueError("need 0 <= epsilon_min <= epsilon0 <= 1")
        if any(not 0 <= i < self.n_features for i in self.tracked_components):
            raise ValueError("tracked_components must index the features")
        object.__setattr__(
            self, "tracked_components", tuple(int(i) for i in self.tracked_components)
        )

    @property
    def has_bias(self) -> bool:
        """Whether a constant bias feature is appended to φ."""
        return self.centring or self.pessimistic_init

    @property
    def n_weights(self) -> int:
        """Length of each θ(a): n, plus 1 for the bias feature."""
        return self.n_features + int(self.has_bias)

    @classmethod
    def paper(
        cls, n_features: int = 774, final_episode: int = 500, **overrides: Any
    ) -> SarsaConfig:
        """The paper as written: θ₀ = 1, γ = 1, λ = 0.8, Boyan α, (Gibbs + ε-greedy)/2 with ε from
        0.5, accumulating traces, Fig. 3's update; no centring, no bias, no pessimistic start."""
        return replace(cls(n_features=n_features, final_episode=final_episode), **overrides)

    @classmethod
    def prototype(
        cls, n_features: int = 774, final_episode: int = 400, **overrides: Any
    ) -> SarsaConfig:
        """What made the prototype learn (reference/feasibility.md): centring + bias, bias weight
        −50 and others 0, γ = 0.98, α₀ = 1e-3 (use with a cost-only reward)."""
        base = cls(
            n_features=n_features,
            final_episode=final_episode,
            gamma=0.98,
            alpha0=1e-3,
            centring=True,
            pessimistic_init=True,
            bias_init=-50.0,
            weight_init=0.0,
        )
        return replace(base, **overrides)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SarsaConfig:
        d = dict(d)
        d["tracked_components"] = tuple(d.get("tracked_components", ()))
        return cls(**d)
