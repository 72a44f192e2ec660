"""Configuration of the Sarsa(λ) learner: the ``agent`` section of params.yaml, one type.

Each field defaults to the paper's value where the paper states one (sections IV-G to V-A,
Fig. 3); the values it leaves open (α₀, n₀, ε_min, how ε falls) have no default and must be
given. ``n_features`` and ``final_episode`` are set by the experiment that builds the learner
(from the vision front end and the stage's episodes); params.yaml never states them.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, SerializerFunctionWrapHandler, model_serializer, model_validator

from homing.actions import ACTIONS
from homing.params import Strict

Prob = Annotated[float, Field(ge=0, le=1)]
PolicyKind = Literal["eps_gibbs", "eps_greedy", "gibbs"]
AlphaSchedule = Literal["boyan", "constant"]
EpsilonSchedule = Literal["exponential", "linear", "constant"]
TraceKind = Literal["accumulating", "replacing", "dutch"]
UpdateForm = Literal["paper", "textbook"]
ScheduleClock = Literal["episodes", "arrivals"]

SIZES = frozenset({"n_features", "n_actions", "final_episode", "tracked_components"})
"""Fields the experiment sets (not params.yaml): left out of a run's recorded params."""


class SarsaConfig(Strict):
    """Everything the learner needs. The field order is part of the checkpoint format."""

    model_config = {**Strict.model_config, "populate_by_name": True}

    n_features: Annotated[int, Field(ge=1)] = 774
    """n: length of φ(s) handed to the learner (the paper's n = m·|C|·|B| = 3·3·86 = 774)."""
    n_actions: Annotated[int, Field(ge=1)] = len(ACTIONS)
    """|A|; one linear network θ(a) per action (section IV-H)."""
    gamma: Prob = 1.0
    """γ, the discount rate (section V-A: 1)."""
    lam: Prob = Field(0.8, alias="lambda")
    """λ, the eligibility-trace decay (section V-A: 0.8); ``lambda`` in params.yaml."""
    alpha_schedule: AlphaSchedule = "boyan"
    """'boyan': α per episode from eq. 14; 'constant': α = alpha0 throughout."""
    alpha0: Annotated[float, Field(ge=0)]
    """α₀ of eq. 14 (the paper: 'a low learning rate', no value)."""
    n0: Annotated[float, Field(gt=0)]
    """n₀ of eq. 14, as a fraction of final_episode (no value in the paper)."""
    final_episode: Annotated[int, Field(ge=1)] = 500
    """N of eq. 14 and of the ε schedule (section V: 500 episodes)."""
    policy: PolicyKind = "eps_gibbs"
    """'eps_gibbs': (Gibbs + ε-greedy)/2 (eq. 17); pure 'eps_greedy' (eq. 16); 'gibbs' (eq. 15)."""
    temperature: Annotated[float, Field(gt=0)] = 1.0
    """τ of the Gibbs soft-max, exp(Q/τ) (eq. 15 has τ = 1)."""
    epsilon_schedule: EpsilonSchedule
    """How ε falls per episode from epsilon0 to epsilon_min ('through episodes', no form given);
    'constant' keeps epsilon0."""
    epsilon0: Prob = 0.5
    """ε at episode 1 (section V-B: 'almost 50%')."""
    epsilon_min: Prob
    """ε after the decay (no value in the paper)."""
    epsilon_decay_fraction: Annotated[float, Field(gt=0)]
    """ε reaches epsilon_min after this fraction of final_episode, then stays there; above 1,
    not within the run (a short run keeping a longer run's schedule)."""
    schedule_clock: ScheduleClock = "episodes"
    """What the α (eq. 14) and ε schedules count. 'episodes': the episode number, as the paper
    ('dropped gradually through episodes'). 'arrivals' (ours): 1 + the number of episodes that
    ended at home so far, so a trial that has not yet found home keeps exploring and learning
    at the start values instead of cooling down by the calendar."""
    traces: TraceKind = "accumulating"
    """'accumulating' (eq. 13), 'replacing' (e ← φ where |φ| exceeds the decayed |e|), or
    'dutch': true online Sarsa(λ) (van Seijen et al. 2016; not in the paper), which needs the
    'textbook' update form."""
    update: UpdateForm = "paper"
    """'paper': Fig. 3, only θ(a_t) moves, by α δ e(a_t); 'textbook': every θ(a) by α δ e(a)."""
    theta_init: float = 1.0
    """θ₀: every weight starts here (Fig. 3: θ₀(a) = 1), unless pessimistic_init."""
    centring: bool = False
    """Ours: subtract a running mean from φ and append a bias feature (constant 1)."""
    pessimistic_init: bool = False
    """Ours: the bias weight starts at bias_init, the others at weight_init. Appends the bias
    feature even without centring."""
    bias_init: float = 0.0
    """Initial bias weight when pessimistic_init (not in the paper; 0 is neutral)."""
    weight_init: float = 0.0
    """Initial value of the non-bias weights when pessimistic_init (not in the paper)."""
    tracked_components: tuple[Annotated[int, Field(ge=0)], ...] = ()
    """θ component indices reported per episode (Fig. 5c); empty: 5 evenly spread indices."""
    epsilon_miss_window: Annotated[int, Field(ge=0)] = 0
    """Ours, an option: W > 0 keeps ε at least ε₀ × the share of the last W episodes that did
    not reach home, so a trial that stops arriving explores again; 0: the schedule alone."""

    advantage_gap: Annotated[float, Field(ge=0, lt=1)] = 0.0
    """Ours, an option: β of advantage learning (Baird 1999; Bellemare et al. 2016, AAAI): the
    TD error also subtracts β (max_b Q(s_t, b) − Q(s_t, a_t)), which widens the gap between the
    greedy action's Q and the others', so small moves of θ flip fewer greedy actions; 0: the
    Sarsa error of Fig. 3."""

    @model_serializer(mode="wrap")
    def _dump(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        # Left out while off, so the records, fingerprints and checkpoints of runs without the
        # options are those of runs before they existed.
        data = handler(self)
        for option in ("epsilon_miss_window", "advantage_gap"):
            if not getattr(self, option):
                data.pop(option, None)
        return data

    @model_validator(mode="after")
    def _consistent(self) -> SarsaConfig:
        if self.epsilon_min > self.epsilon0:
            raise ValueError("epsilon_min: must not exceed epsilon0")
        if self.traces == "dutch" and self.update != "textbook":
            raise ValueError(
                "traces: 'dutch' (true online Sarsa) moves every θ(a): set update: textbook"
            )
        if any(i >= self.n_features for i in self.tracked_components):
            raise ValueError("tracked_components: must index the features")
        return self

    @property
    def has_bias(self) -> bool:
        """Whether a constant bias feature is appended to φ."""
        return self.centring or self.pessimistic_init

    @property
    def n_weights(self) -> int:
        """Length of each θ(a): n, plus 1 for the bias feature."""
        return self.n_features + int(self.has_bias)

    @classmethod
    def paper(cls, **overrides: Any) -> SarsaConfig:
        """The paper's stated values, with stand-ins for the values it leaves open (α₀ = 1e-4,
        n₀ = 0.2, ε from 0.5 to 0.05 exponentially over 60 % of the run), for tests and
        benchmarks; ``overrides`` by field name. A run's values come from params.yaml."""
        open_values: dict[str, Any] = {
            "alpha0": 1e-4,
            "n0": 0.2,
            "epsilon_min": 0.05,
            "epsilon_decay_fraction": 0.6,
            "epsilon_schedule": "exponential",
        }
        return cls(**{**open_values, **overrides})

    def sized(self, n_features: int, final_episode: int, n_actions: int) -> SarsaConfig:
        """This configuration for a front end of ``n_features``, a run of ``final_episode`` and
        ``n_actions`` actions."""
        return self.model_validate(
            {
                **self.model_dump(),
                "n_features": n_features,
                "final_episode": final_episode,
                "n_actions": n_actions,
            }
        )

    def recorded(self) -> dict[str, Any]:
        """The section as params.yaml spells it, without the sizes the experiment sets."""
        return self.model_dump(by_alias=True, exclude=set(SIZES))
