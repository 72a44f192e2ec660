"""Params models of the experiment's sections: agent, reward, termination, train, evaluate.

``agent``, ``reward`` and ``termination`` hold *our* configuration (the default run); the
``paper`` section holds the overrides that turn it into the paper exactly as written. A
variant (``ours``, ``paper``, or an ablation) is ours with a set of overrides applied.
"""

from __future__ import annotations

import copy
from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from homing.errors import ParamsError
from homing.params import Strict, validate

Prob = Annotated[float, Field(ge=0, le=1)]


class AgentParams(Strict):
    """Section ``agent``: Sarsa(λ) with linear networks (sections IV-G to IV-I, Fig. 3)."""

    gamma: Prob
    lambda_: Prob = Field(alias="lambda")
    alpha0: Annotated[float, Field(gt=0)]
    n0: Annotated[float, Field(gt=0)]
    alpha_schedule: Literal["boyan", "constant"] = "boyan"
    policy: Literal["eps_gibbs", "eps_greedy", "gibbs"] = "eps_gibbs"
    temperature: Annotated[float, Field(gt=0)] = 1.0
    epsilon0: Prob = 0.5
    epsilon_min: Prob = 0.05
    epsilon_decay_fraction: Annotated[float, Field(gt=0)] = 0.6
    """ε reaches epsilon_min after this fraction of the run; above 1, not within the run (a
    short run that keeps a longer run's schedule: ``same_schedules``)."""
    epsilon_schedule: Literal["exponential", "linear", "constant"] = "exponential"
    schedule_clock: Literal["episodes", "arrivals"] = "episodes"
    """Ours: 'arrivals' counts the α and ε schedules in episodes that reached home."""
    traces: Literal["accumulating", "replacing"] = "accumulating"
    update: Literal["paper", "textbook"] = "paper"
    theta_init: float = 1.0
    centring: bool = False
    pessimistic_init: bool = False
    bias_init: float = -50.0
    weight_init: float = 0.0

    model_config = {**Strict.model_config, "populate_by_name": True}

    @model_validator(mode="after")
    def _epsilon_order(self) -> AgentParams:
        if self.epsilon_min > self.epsilon0:
            raise ValueError("epsilon_min: must not exceed epsilon0")
        return self


class RewardParams(Strict):
    """Section ``reward``: eq. 11–12 and the punishment of section IV-L."""

    shaping: bool = True
    step_cost: float = -1.0
    home_cost: float = 0.0
    delta_weight: float = 1.0
    delta_cap: Annotated[float, Field(gt=0)] | None = None
    """Clip on the weighted ΔJDM-bar; None: no cap (eq. 12 as written)."""
    position_weight: float = 1.0
    position_cap: Annotated[float, Field(gt=0)] | None = None
    """Cap on the weighted 1/JDM; None: no cap."""
    jdm_floor: Annotated[float, Field(gt=0)] = 1e-3
    punishment: float = -5.0
    potential: bool = False
    """Ours: the differential part as potential-based shaping on JDM-bar (Ng et al. 1999)."""
    potential_gamma: Annotated[float, Field(ge=0, le=1)] = 1.0
    potential_clip: Annotated[float, Field(gt=0)] | None = None
    """Φ is flat beyond this JDM-bar; None: no clip."""
    potential_log: bool = False
    stall_cost: float = 0.0
    """Ours: extra cost of a step whose view did not change (a blocked move); 0 = the paper."""
    stall_tolerance: Annotated[float, Field(gt=0)] = 1e-3
    psi_prime_scale: Annotated[float, Field(gt=0)] = 1.0
    """ψ′ used = this × the calibrated ψ′ (the paper variant rescales by its own ratio)."""


class TerminationParams(Strict):
    """Section ``termination``: which test ends an episode, with the calibrated ψ."""

    rule: Literal["min_channel_view", "min_view_mean"] = "min_view_mean"
    """'min_channel_view': section IV-E, min over c, j; 'min_view_mean': Fig. 3, min_j JDM-bar."""
    psi_prime_from_psi: float | None = None
    """If set, ψ′ = this × ψ instead of the calibrated ψ′ (the paper's ratio is 2 / 1.7)."""
    views: Annotated[list[Annotated[int, Field(ge=0)]], Field(min_length=1)] | None = None
    """The stored views (indices into data/snapshots) this configuration compares with, for
    its features and its termination; None: all of them. A subset needs its own ψ and ψ′:
    list it in calibrate.view_subsets."""


class Variant(Strict):
    """One complete learner configuration."""

    agent: AgentParams
    reward: RewardParams
    termination: TerminationParams


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def variant(params: dict, overrides: dict | None = None, name: str = "ours") -> Variant:
    """Ours (sections agent/reward/termination) with ``overrides`` applied, validated."""
    for section in ("agent", "reward", "termination"):
        if section not in params:
            raise ParamsError(f"params.yaml: missing section '{section}'")
    base = {k: params[k] for k in ("agent", "reward", "termination")}
    # Ours is the agent/reward/termination sections themselves: name the keys as they stand.
    return validate(Variant, _merge(base, overrides or {}), "" if name == "ours" else name)


def named_variant(params: dict, name: str) -> Variant:
    """``ours``, ``paper`` (the section of that name), or an entry of ``ablation.variants``."""
    if name == "ours":
        return variant(params)
    if name == "paper":
        return variant(params, params.get("paper", {}), "paper")
    variants = params.get("ablation", {}).get("variants", {})
    if name not in variants:
        known = ["ours", "paper", *variants]
        raise ParamsError(f"unknown configuration '{name}'; choose one of {known}")
    spec = dict(variants[name] or {})
    preset = spec.pop("preset", "ours")
    base = params.get("paper", {}) if preset == "paper" else {}
    return variant(params, _merge(base, spec), f"ablation.variants.{name}")


class LogParams(Strict):
    jpeg_quality: Annotated[int, Field(ge=10, le=100)] = 75
    phi_dtype: Literal["float16", "float32"] = "float16"


class TrainParams(Strict):
    """Section ``train``: the experiment of section V."""

    config: str = "ours"
    """Which configuration trains: 'ours' or 'paper' (or an ablation variant's name)."""
    seeds: Annotated[list[int], Field(min_length=1)]
    """One seed per trial (section V: 8 trials)."""
    episodes: Annotated[int, Field(ge=1)] = 500
    """Episodes per trial (section V: 500)."""
    max_episode_steps: Annotated[int, Field(ge=1)] | None = None
    """Step limit per episode; None keeps world.max_episode_steps."""
    workers: Annotated[int, Field(ge=1, le=16)] = 2
    """Trials run in this many processes at once (dvc repro runs stages one at a time)."""
    log: LogParams = LogParams()

    @model_validator(mode="after")
    def _distinct_seeds(self) -> TrainParams:
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError("seeds: must be distinct (one per trial)")
        return self


def as_dict(model: Strict) -> dict[str, Any]:
    return model.model_dump(by_alias=True)


class AblationParams(Strict):
    """Section ``ablation``: ours, the paper, and ours with one change off, on a smaller budget."""

    seeds: Annotated[list[int], Field(min_length=1)]
    episodes: Annotated[int, Field(ge=1)] = 100
    max_episode_steps: Annotated[int, Field(ge=1)] = 500
    workers: Annotated[int, Field(ge=1, le=16)] = 2
    window: Annotated[int, Field(ge=1)] = 20
    """Episodes averaged at the start and end of each trial."""
    variants: dict[str, dict[str, Any] | None]
    log: LogParams = LogParams()


def same_schedules(v: Variant, episodes: int, reference: int) -> Variant:
    """``v`` for a run of ``episodes`` with the ε and Boyan α schedules of a ``reference``-episode
    run, in absolute episodes: the fractions are rescaled, so a run shorter than the ε decay ends
    with ε still falling, where the reference run is at that episode."""
    scale = reference / episodes
    agent = v.agent.model_copy(
        update={
            "epsilon_decay_fraction": v.agent.epsilon_decay_fraction * scale,
            "n0": v.agent.n0 * scale,
        }
    )
    return v.model_copy(update={"agent": agent})


def describe(spec: dict | None) -> str:
    """'agent.gamma=1.0, reward.shaping=True' for a variant's overrides."""
    spec = dict(spec or {})
    preset = spec.pop("preset", None)
    flat: list[str] = [] if preset in (None, "ours") else [f"the {preset} configuration"]

    def walk(prefix: str, d: dict) -> None:
        for k, v in d.items():
            if isinstance(v, dict):
                walk(f"{prefix}{k}.", v)
            else:
                flat.append(f"{prefix}{k}={v}")

    walk("", spec)
    return ", ".join(flat) or "none (ours)"
