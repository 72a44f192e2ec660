"""params.yaml as one typed model: each section one type, validated once at a stage's start.

``actions``, ``agent``, ``reward``, ``termination`` and ``starts`` hold *our* configuration (the
default run); the ``paper`` section holds the overrides that turn it into the paper as written. A
variant (``ours``, ``paper``, or one of the study's) is ours with a set of overrides applied. The
library types (``SarsaConfig``, ``RewardConfig``, ``FeaturesConfig``, ``WorldConfig``, ...) are
the sections themselves; the stage sections below are all ours, so every value is required.
"""

from __future__ import annotations

import copy
import re
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field, field_validator, model_validator

from homing.actions import ACTIONS, action_set, misnamed
from homing.baselines.deep_config import DQNConfig, Kind, PPOConfig
from homing.errors import ParamsError
from homing.experiment.calibrate import CalibrateConfig
from homing.experiment.keep import SelectParams
from homing.experiment.starts import StartsConfig
from homing.learner import SarsaConfig
from homing.params import Strict, read_params, validate
from homing.sim.config import WorldConfig
from homing.sim.snapshots import SnapshotsConfig
from homing.vision import FeaturesConfig, RewardConfig, TerminationRule

Steps = Annotated[int, Field(ge=1)]
Seeds = Annotated[list[int], Field(min_length=1)]
Workers = Annotated[int, Field(ge=1, le=16)]
"""Trials run in this many processes at once (dvc repro runs one stage at a time)."""


class TerminationConfig(Strict):
    """Section ``termination``: which test ends an episode, with the calibrated ψ."""

    rule: TerminationRule = "min_channel_view"
    """'min_channel_view': section IV-E, min over c, j; 'min_view_mean': Fig. 3, min_j JDM-bar."""
    psi_prime_from_psi: float | None = None
    """If set, ψ′ = this × ψ instead of the calibrated ψ′ (the paper's ratio is 2 / 1.7)."""
    views: Annotated[list[Annotated[int, Field(ge=0)]], Field(min_length=1)] | None = None
    """The stored views (indices into data/snapshots) this configuration compares with, for
    its features and its termination; None: all of them. A subset needs its own ψ and ψ′:
    list it in calibrate.view_subsets."""


def checked_actions(names: list[str]) -> list[str]:
    """The paper's three and any turns on the spot, each once, in index order
    (``homing.actions.action_set``): the order θ's rows and the logs' names follow."""
    if problem := misnamed(names):
        raise ValueError(f"{names}: {problem}, each once")
    if len(set(names)) != len(names):
        raise ValueError(f"{names}: list the actions each once")
    expected = list(action_set(set(names)))
    if names != expected:
        raise ValueError(f"{names}: list them in index order, {expected}")
    return names


ActionNames = Annotated[list[str], AfterValidator(checked_actions)]
"""A (section IV-D) as a configuration chooses it: names of ``world.actions.wheel_speeds``."""


class Variant(Strict):
    """One complete learner configuration: what a trial's result depends on, bar the world."""

    actions: ActionNames = list(ACTIONS)
    """A (section IV-D): the actions of ``world.actions.wheel_speeds`` this configuration
    chooses among; by default the paper's three."""
    agent: SarsaConfig
    reward: RewardConfig
    termination: TerminationConfig
    starts: StartsConfig
    features: FeaturesConfig
    """The RBF features it learns on: ``features`` of params.yaml, ``parts`` its own."""

    def recorded(self) -> dict[str, Any]:
        """As params.yaml spells it (the runs' fingerprints and the logs' params record); the
        features are recorded beside it, as their own section (``Inputs.recorded``)."""
        return {
            "actions": list(self.actions),
            "agent": self.agent.recorded(),
            "reward": self.reward.model_dump(),
            "termination": self.termination.model_dump(),
            "starts": self.starts.model_dump(),
        }

    @classmethod
    def from_record(cls, variant: dict[str, Any], features: dict[str, Any]) -> Variant:
        """The configuration a run recorded: its ``recorded()`` and its features section."""
        return validate(cls, {**variant, "features": features}, "variant")


class Overrides(Strict):
    """Changes to ours: the ``paper`` section, or one variant of the study."""

    preset: Literal["ours", "paper"] = "ours"
    """Which configuration the changes apply to (the ``paper`` section itself: 'ours')."""
    actions: list[str] = []
    """The configuration's action set in place of ours' (``actions``); empty: ours'."""
    agent: dict[str, Any] = {}
    reward: dict[str, Any] = {}
    termination: dict[str, Any] = {}
    starts: dict[str, Any] = {}
    features: dict[str, Any] = {}
    """Only ``parts``: the bin size and σ's floor are calibrate's, one for every configuration."""

    @field_validator("features")
    @classmethod
    def _only_parts(cls, features: dict[str, Any]) -> dict[str, Any]:
        if other := sorted(set(features) - {"parts"}):
            raise ValueError(
                f"only parts may change per configuration, not {', '.join(other)} (the bin size "
                "and sigma_min are calibrated once): set them in `features`"
            )
        return features

    def changes(self) -> dict[str, dict[str, Any]]:
        return {k: v for k, v in self.model_dump(exclude={"preset"}).items() if v}


class LogParams(Strict):
    """How episode logs store each step (docs/records.md measures both choices)."""

    jpeg_quality: Annotated[int, Field(ge=10, le=100)]
    phi_dtype: Literal["float16", "float32"]


class TrainParams(Strict):
    """Section ``train``: the experiment of section V."""

    config: str
    """Which configuration trains: 'ours' or 'paper' (or a study variant's name)."""
    seeds: Seeds
    """One seed per trial (section V: 8 trials)."""
    episodes: Steps
    """Episodes per trial (section V: 500)."""
    max_episode_steps: Steps
    """Step limit per training episode."""
    workers: Workers
    log: LogParams
    select: SelectParams
    """Which θ each trial keeps for evaluation (homing/experiment/keep.py)."""

    @model_validator(mode="after")
    def _distinct_seeds(self) -> TrainParams:
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError("seeds: must be distinct (one per trial)")
        return self


class HeldoutParams(Strict):
    """Section ``heldout``: the yardstick every run is measured on (homing/experiment/heldout.py).

    It depends on the world and the stored views alone, with its own seed: no training or
    evaluation setting moves a start."""

    seed: int
    starts: Annotated[int, Field(ge=1)]
    """Held-out start poses, stratified over the free space and over headings."""
    cell_size: Annotated[float, Field(gt=0)]
    """Spatial strata: cells of this side, each with starts in proportion to its free area."""
    heading_strata: Annotated[int, Field(ge=1)]
    """Headings stratified in this many equal sectors."""
    abductions: Annotated[int, Field(ge=0)]
    """Poses the robot is displaced to from the training start (section VI)."""
    start_clearance: Annotated[float, Field(ge=0)]
    """Extra room between a start's robot footprint and any wall or object."""
    success_radius: Annotated[float, Field(gt=0)]
    """Success: the JDM ended the episode AND the robot is within this and success_heading_deg
    of a stored-view pose. No start lies within this of a stored view, whatever its heading."""
    success_heading_deg: Annotated[float, Field(gt=0)]
    planner_radius: Annotated[float, Field(gt=0)]
    """Shortest paths end within this and planner_heading_deg of a stored-view pose."""
    planner_heading_deg: Annotated[float, Field(gt=0)]
    catchment_spacing: Annotated[float, Field(gt=0)]
    """The catchment map's grid: positions this far apart, centred in the arena ..."""
    catchment_headings: Annotated[int, Field(ge=1)]
    """... each at this many headings, evenly spaced from 0 deg (+x)."""


class StabilityParams(Strict):
    """A trial's last training episodes judged: a test that a trial learning early can pass."""

    window: Steps
    """The last this many training episodes."""
    home_share: Annotated[float, Field(ge=0, le=1)]
    """Stable: at least this share of them reached home ..."""
    steps_ratio: Annotated[float, Field(gt=0)]
    """... in at most this many times the planner's shortest path on average."""


class EvaluateParams(Strict):
    """Section ``evaluate``: how a trained run is measured on the yardstick (no learning)."""

    seed: int
    """The final policy's action draws."""
    abduct_after: Steps
    """Steps from the training start before the robot is displaced."""
    max_episode_steps: Steps
    policies: Annotated[list[Literal["greedy", "final"]], Field(min_length=1)]
    catchment_trials: Annotated[int, Field(ge=1)] | None
    """The greedy policy of this many trials, the first ones, runs the catchment grid (all of
    a run with fewer; None: every trial)."""
    distance_edges: list[Annotated[float, Field(gt=0)]]
    """Success against the start's distance to the home point, in bins split at these (m)."""
    confidence: Annotated[float, Field(gt=0, lt=1)]
    """Level of every interval over trials (homing/experiment/stats.py)."""
    resamples: Annotated[int, Field(ge=100)]
    """Bootstrap resamples per interval."""
    stability: StabilityParams

    @model_validator(mode="after")
    def _increasing(self) -> EvaluateParams:
        e = self.distance_edges
        if any(b <= a for a, b in zip(e, e[1:], strict=False)):
            raise ValueError("distance_edges: must be increasing")
        return self


SECTIONS = ("agent", "reward", "termination", "starts")
"""The sections a variant changes (``Overrides``); a sweep's ``key`` names one of their keys."""


class SweepParams(Strict):
    """One setting swept over values: a variant per value, named ``<sweep>_<label>``."""

    key: Annotated[str, Field(pattern=r"^(agent|reward|termination|starts)\.[a-z_0-9]+$")]
    """Which setting, as ``section.key`` (e.g. ``agent.lambda``)."""
    values: (
        Annotated[list[Any], Field(min_length=1)] | Annotated[dict[str, Any], Field(min_length=1)]
    )
    """The values; a mapping gives each its label, a list labels each by itself."""
    preset: Literal["ours", "paper"] = "ours"

    def expanded(self, name: str) -> dict[str, Overrides]:
        section, key = self.key.split(".")
        labelled = (
            self.values if isinstance(self.values, dict) else {_label(v): v for v in self.values}
        )
        return {
            f"{name}_{label}": Overrides(preset=self.preset, **{section: {key: v}})
            for label, v in labelled.items()
        }


def _label(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, list):
        return "-".join(map(str, v))
    return str(v)


class DesignParams(Strict):
    """One design of the study: which variants, on which seeds, for how many episodes."""

    variants: Literal["all"] | Annotated[list[str], Field(min_length=1)]
    """Names of ``study.variants`` or of a sweep's variants; 'all': every one of them."""
    seeds: Seeds
    """One trial per seed and variant; every variant runs the same seeds."""
    episodes: Steps
    window: Steps
    """The learning measures are over each trial's last this many episodes from the start."""
    heldout_starts: Annotated[int, Field(ge=0)]
    """The greedy policy of every trial runs from this many held-out starts, the same for
    every variant, stratified over heading sectors and distance to home (0: none)."""

    @model_validator(mode="after")
    def _distinct_seeds(self) -> DesignParams:
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError("seeds: must be distinct (one per trial)")
        return self


class StudyParams(Strict):
    """Section ``study``: variants × seeds × episodes, ranked by interquartile mean with
    stratified-bootstrap intervals (homing/experiment/study.py). ``design`` picks one of
    ``designs``: the default fits ``dvc repro``'s time budget, ``full`` is the paper's scale."""

    design: str
    designs: Annotated[dict[str, DesignParams], Field(min_length=1)]
    reference: str
    """The variant every other is compared with (the probability of improving on it)."""
    variants: dict[str, Overrides | None]
    sweeps: dict[str, SweepParams]
    not_run: dict[str, str]
    """Sweeps the study declares but cannot run: name → why (the report says so)."""
    max_episode_steps: Steps
    workers: Workers
    confidence: Annotated[float, Field(gt=0, lt=1)]
    resamples: Annotated[int, Field(ge=100)]
    """Stratified-bootstrap resamples per interval."""
    seed: int
    """The bootstrap's random state."""
    log: LogParams

    def all_variants(self) -> dict[str, Overrides]:
        """The declared variants, then every sweep's, in params.yaml's order."""
        out = {k: v or Overrides() for k, v in self.variants.items()}
        for name, sweep in self.sweeps.items():
            for k, v in sweep.expanded(name).items():
                if k in out:
                    raise ValueError(f"sweeps.{name}: makes a variant '{k}' declared already")
                out[k] = v
        return out

    @property
    def chosen(self) -> DesignParams:
        return self.designs[self.design]

    def design_variants(self, design: str | None = None) -> list[str]:
        d = self.designs[design or self.design]
        return list(self.all_variants()) if d.variants == "all" else list(d.variants)

    @model_validator(mode="after")
    def _consistent(self) -> StudyParams:
        if self.design not in self.designs:
            raise ValueError(f"design: '{self.design}' is none of designs {list(self.designs)}")
        known = self.all_variants()
        for name in self.designs:
            names = self.design_variants(name)
            unknown = [v for v in names if v not in known]
            if unknown:
                raise ValueError(
                    f"designs.{name}.variants: '{unknown[0]}' is no variant (declare it in "
                    "study.variants or study.sweeps)"
                )
            if len(set(names)) != len(names):
                raise ValueError(f"designs.{name}.variants: a variant is listed twice")
            if self.reference not in names:
                raise ValueError(f"designs.{name}.variants: must include the reference")
        return self


class DescentParams(Strict):
    """The run-down's settings (homing/baselines/descent.py)."""

    turn: Literal["left", "right", "alternate"]
    """Which turning action when the difference rose: one side, or sides alternating by bout."""
    tolerance: Annotated[float, Field(ge=0)]
    """A fall smaller than this counts as a rise (0: any fall keeps it going forward)."""


class PlannerBaselineParams(Strict):
    """The planner baseline's settings (homing/baselines/planner.py)."""

    refinements: Annotated[int, Field(ge=0, le=6)]
    """Where a plan ends without the JDM terminating, plan again with the tolerances halved,
    up to this many times."""
    replan_distance: Annotated[float, Field(gt=0)]
    """Plan again when the robot is this far (m) from where the plan put it (an abduction)."""


class DeepParams(Strict):
    """``baselines.deep``: deep-RL baselines trained on our env, reward, termination and
    training starts (homing/baselines/deep.py), every kind once per seed."""

    run: list[Kind]
    """Which kinds ([]: none)."""
    seeds: Seeds
    budget: Steps
    """Env steps of training per run (kind × seed)."""
    saves: Steps
    """Models saved at budget × k / saves, k = 0..saves, each measured on the held-out starts
    (the study's subset; the last one, all of them): the sample-efficiency curve's points."""
    downsample: Annotated[int, Field(ge=1, le=8)]
    """ppo_cnn: the camera image and the stored views shrunk by this factor per side."""
    ppo_cnn: PPOConfig
    ppo_mlp: PPOConfig
    dqn_mlp: DQNConfig

    @model_validator(mode="after")
    def _consistent(self) -> DeepParams:
        if len(set(self.run)) != len(self.run):
            raise ValueError("run: each kind once")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError("seeds: must be distinct")
        if self.saves > self.budget:
            raise ValueError(f"saves: at most budget ({self.budget}), one save per env step")
        for kind in ("ppo_cnn", "ppo_mlp"):
            c: PPOConfig = getattr(self, kind)
            if kind in self.run and c.batch_size > c.n_steps:
                raise ValueError(f"{kind}.batch_size: at most {kind}.n_steps ({c.n_steps})")
        return self


CNN_MIN_SIDE = 36
"""SB3's NatureCNN (8/4, 4/2, 3/1 convolutions) needs images at least this many pixels a side."""


class BaselinesParams(Strict):
    """Section ``baselines``: policies that do not learn, on the yardstick with the evaluate
    stage's step limit, abduction and intervals (homing/baselines/)."""

    run: Annotated[list[str], Field(min_length=1)]
    """Which baselines (names in homing.baselines.BASELINES)."""
    seeds: Seeds
    """A stochastic baseline runs once per seed (the interval is over them); a deterministic
    one runs once, with the first."""
    catchment: list[str]
    """Baselines that also run the catchment grid (each one of ``run``)."""
    workers: Workers
    descent: DescentParams
    planner: PlannerBaselineParams
    deep: DeepParams

    @model_validator(mode="after")
    def _known(self) -> BaselinesParams:
        from homing.baselines import BASELINES

        for name in self.run:
            if name not in BASELINES:
                raise ValueError(f"run: unknown baseline '{name}'; choose from {list(BASELINES)}")
        if len(set(self.run)) != len(self.run):
            raise ValueError("run: each baseline once")
        for name in self.catchment:
            if name not in self.run:
                raise ValueError(f"catchment: '{name}' is not in baselines.run")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError("seeds: must be distinct")
        return self


class ExecutorParams(Strict):
    """Section ``executor``: where trials and evaluations run. No result depends on it (the
    same seeds give the same bytes under either backend), so no run records it and no stage
    reruns when it changes. README, "Running on a cluster", says what a cluster needs."""

    backend: Literal["processes", "ray"]
    """'processes': ``workers`` spawned processes here, no Ray; 'ray': one Ray task each."""
    address: str | None
    """A running Ray cluster's head, as host:port; None: the address in RAY_ADDRESS if set,
    else a Ray started here for the stage with ``workers`` CPUs."""
    max_retries: Annotated[int, Field(ge=0, le=100)]
    """Ray: a task whose worker or node died runs again up to this often (a trial resumes from
    its last checkpoint, an evaluation starts over)."""
    dashboard: bool
    """Ray started here: serve its dashboard on 127.0.0.1 (needs ``ray[default]``)."""

    @field_validator("address")
    @classmethod
    def _host_port(cls, value: str | None) -> str | None:
        if value is not None and not re.fullmatch(r"[^\s:/]+:\d{1,5}", value):
            raise ValueError("the Ray head as host:port (e.g. 10.0.0.5:6379), or null")
        return value


LABEL_MAX = 64
"""Characters of a label of ``analyze``'s run lists (a key of dvc.lock's params record)."""


class AnalyzeParams(Strict):
    """Section ``analyze``: how the figures are drawn."""

    smooth: Steps
    """Moving mean over this many episodes in Fig. 5."""
    animation_episodes: Annotated[list[int], Field(min_length=1)]
    """Training episodes (1-based; negative counts from the end) shown in learning.gif."""
    animation_frames: Steps
    """About this many frames in learning.gif, shared by its episodes (the GIF's size grows
    with them: the camera panel compresses poorly)."""
    compare: dict[str, str]
    """Other runs measured on the yardstick, shown beside the train stage's in the report:
    label → the metrics JSON that ``pipeline/evaluate.py`` wrote for that run (README,
    "Measuring another run"). A listed file that is missing is named as such in the report."""
    pooled: dict[str, Annotated[list[str], Field(min_length=1)]]
    """One configuration's seed sets measured apart, pooled into one interval over all their
    trials (homing/experiment/pooled.py): label → its runs' evaluate metrics JSONs (the
    evaluate stage's own may be one). Every other label is set against the first one, trial by
    trial, so every label lists the same seed sets in the same order."""
    compare_baselines: dict[str, str]
    """Other runs of the deep baselines, beside the stage's in the report's baselines and
    sample-efficiency tables: label → the metrics JSON that ``pipeline/baselines.py`` wrote for
    that run (README, "Deep-RL baselines": one trained longer). Only its deep kinds are read."""

    @field_validator("compare", "pooled", "compare_baselines")
    @classmethod
    def _short_labels(cls, runs: dict) -> dict:
        # DVC copies params into dvc.lock and wraps its lines at 80 columns: a longer label,
        # a YAML key, is split over two lines there, and dvc.lock no longer parses.
        long = next((label for label in runs if len(label) > LABEL_MAX), None)
        if long is not None:
            raise ValueError(
                f"label {long!r} has {len(long)} characters; at most {LABEL_MAX} (longer, DVC "
                "writes a dvc.lock it cannot read back): say the rest in a comment"
            )
        return runs


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


class Params(Strict):
    """The whole of params.yaml. ``Params.load`` validates it once; every stage starts there."""

    world: WorldConfig
    snapshots: SnapshotsConfig
    features: FeaturesConfig
    calibrate: CalibrateConfig
    actions: ActionNames
    agent: SarsaConfig
    reward: RewardConfig
    termination: TerminationConfig
    starts: StartsConfig
    paper: Overrides
    train: TrainParams
    heldout: HeldoutParams
    evaluate: EvaluateParams
    baselines: BaselinesParams
    study: StudyParams
    analyze: AnalyzeParams
    executor: ExecutorParams

    @classmethod
    def load(cls, path: str | Path = "params.yaml") -> Params:
        """Read and validate the params file; one ParamsError naming the file and every bad key."""
        data = read_params(path)
        try:
            return validate(cls, data, "")
        except ParamsError as err:
            raise ParamsError(
                f"{path}: {err}; fix it (`git diff {path}` shows what changed)"
            ) from None

    @model_validator(mode="after")
    def _variants_valid(self) -> Params:
        # Every configuration a stage may train is checked up front, with its own key path.
        speeds = self.world.actions.wheel_speeds
        for name in ("ours", "paper", *self.study.all_variants()):
            v = self.variant(name)
            if missing := [a for a in v.actions if a not in speeds]:
                raise ValueError(
                    f"variant '{name}': actions {missing} have no wheel speeds; add them to "
                    "world.actions.wheel_speeds"
                )
            views = v.termination.views
            if name != "ours" and views is not None and views not in self.calibrate.view_subsets:
                raise ValueError(
                    f"variant '{name}': termination.views {views} is not calibrated; add it "
                    "to calibrate.view_subsets"
                )
        n = self.train.episodes
        if any(e == 0 or abs(e) > n for e in self.analyze.animation_episodes):
            raise ValueError(
                f"analyze.animation_episodes: each must be 1..{n} or -1..-{n} (train.episodes)"
            )
        deep, camera = self.baselines.deep, self.world.camera
        if (
            "ppo_cnn" in deep.run
            and min(camera.width, camera.height) // deep.downsample < CNN_MIN_SIDE
        ):
            raise ValueError(
                f"baselines.deep.downsample: {deep.downsample} shrinks the {camera.width} x "
                f"{camera.height} camera below {CNN_MIN_SIDE} pixels a side, too small for "
                "ppo_cnn's CNN; choose a smaller factor"
            )
        if self.train.config not in self.variant_names:
            raise ValueError(
                f"train.config: unknown configuration; choose one of {self.variant_names}"
            )
        return self

    @property
    def variant_names(self) -> list[str]:
        return [
            "ours",
            "paper",
            *(k for k in self.study.all_variants() if k not in {"ours", "paper"}),
        ]

    def ours(self) -> Variant:
        return Variant(
            actions=self.actions,
            agent=self.agent,
            reward=self.reward,
            termination=self.termination,
            starts=self.starts,
            features=self.features,
        )

    def variant(self, name: str) -> Variant:
        """``ours``, ``paper`` (the section of that name), or a variant of the study (declared
        in ``study.variants`` or made by a sweep)."""
        if name == "ours":
            return self.ours()
        if name == "paper":
            over, where = self.paper, "paper"
        elif name in (study := self.study.all_variants()):
            over = study[name]
            where = (
                f"study.variants.{name}"
                if name in self.study.variants
                else f"study.sweeps ({name})"
            )
        else:
            raise ParamsError(f"unknown configuration '{name}'; choose one of {self.variant_names}")
        base = {**self.ours().recorded(), "features": self.features.model_dump()}
        if over.preset == "paper":
            base = _merge(base, self.paper.changes())
        return validate(Variant, _merge(base, over.changes()), where)

    def trained(self) -> Variant:
        """The configuration the train stage runs (``train.config``)."""
        return self.variant(self.train.config)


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


def describe(over: Overrides | None) -> str:
    """'agent.gamma=1.0, reward.shaping=True' for a variant's overrides."""
    over = over or Overrides()
    flat: list[str] = [] if over.preset == "ours" else [f"the {over.preset} configuration"]

    def walk(prefix: str, d: dict) -> None:
        for k, v in d.items():
            if isinstance(v, dict):
                walk(f"{prefix}{k}.", v)
            else:
                flat.append(f"{prefix}{k}={v}")

    walk("", over.changes())
    return ", ".join(flat) or "none (ours)"
