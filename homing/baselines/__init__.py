"""Policies that do not learn, measured on the held-out yardstick like a trained run.

Every baseline is a ``Policy`` (homing/baselines/policy.py): ``reset()``, ``act(obs, info)``.
``BASELINES`` names each one: how to build it for one job, and whether it is stochastic (it
then runs once per ``baselines.seeds`` entry, and its figures carry intervals over seeds). A
new baseline (a deep RL policy, say) is one more entry here and a name in ``baselines.run``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from homing.baselines.policy import Policy

if TYPE_CHECKING:
    from homing.experiment.baselines import BaselineSpec
    from homing.experiment.build import Experiment


@dataclass(frozen=True)
class Baseline:
    build: Callable[[Experiment, BaselineSpec], Policy]
    """The policy for one job: its experiment (env, vision, stored views) and spec (seed,
    settings, stored-view poses, the yardstick's planner tolerances)."""
    stochastic: bool
    what: str
    """One line for the report."""


def _random_walk(x: Experiment, spec: BaselineSpec) -> Policy:
    from homing.baselines.random_walk import RandomWalk

    return RandomWalk([spec.seed, spec.stream])


def _descent(difference: str) -> Callable[[Experiment, BaselineSpec], Policy]:
    def build(x: Experiment, spec: BaselineSpec) -> Policy:
        from homing.baselines.descent import Descent
        from homing.experiment.build import used_views
        from homing.sim import snapshots

        d = spec.settings.descent
        stored = None
        if difference == "rms":  # the views the termination compares with
            stored = used_views(spec.variant, snapshots.load(spec.snapshots)[0])
        return Descent(difference, d.turn, d.tolerance, stored)  # type: ignore[arg-type]

    return build


def _planner(x: Experiment, spec: BaselineSpec) -> Policy:
    from homing.baselines.planner import Planner

    h, p = spec.heldout, spec.settings.planner
    return Planner(
        x.world,
        spec.judge_views,
        h.planner_radius,
        h.planner_heading_deg,
        p.refinements,
        p.replan_distance,
    )


BASELINES: dict[str, Baseline] = {
    "random_walk": Baseline(_random_walk, True, "uniform over the three actions (the floor)"),
    "descent_jdm": Baseline(
        _descent("jdm"), False, "run-down on min_j JDM-bar (Zeil et al. 2003), no learning"
    ),
    "descent_rms": Baseline(
        _descent("rms"), False, "run-down on the RMS pixel difference (Zeil et al. 2003)"
    ),
    "planner": Baseline(_planner, False, "the ground-truth shortest path (the upper bound)"),
}
