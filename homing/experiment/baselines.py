"""The baselines stage: policies that do not learn, on the held-out yardstick.

Each baseline of ``baselines.run`` (homing.baselines.BASELINES) acts from the training start,
every held-out start and the abductions, with the evaluate stage's step limit and abduction
step, in the world of the trained configuration (its stored views and JDM termination, ψ as
calibrated); the baselines of ``baselines.catchment`` also run the catchment grid. Episodes are
judged by the evaluation's own rule and summarised by its own code (success, SPL, path ratio,
false terminations, intervals over seeds): a baseline's figures read as a trained run's do.

The deep baselines of ``baselines.deep`` (homing/experiment/deep_baselines.py) train first,
then run the same way from their saved models; ``summary["deep"]`` holds their figures and
their held-out success against env steps.

A stochastic baseline runs once per seed, and its intervals are over seeds; a deterministic
one runs once (one trial: its figures have no interval). Episodes are not logged: every
baseline is cheap to rerun and deterministic for its seed.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from homing.experiment.config import BaselinesParams, EvaluateParams, HeldoutParams
from homing.experiment.deep_baselines import deep_baselines
from homing.experiment.evaluate import (
    CATCHMENT_CHUNK,
    catchment_summary,
    grid_row,
    run_episode,
    start_row,
    summarise,
)
from homing.experiment.spec import RunSpec
from homing.sim.config import Pose2D

if TYPE_CHECKING:
    from homing.experiment.inputs import Inputs


@dataclass(frozen=True, kw_only=True)
class BaselineSpec(RunSpec):
    """One baseline's episodes of one trial: yardstick starts, or a chunk of the grid."""

    name: str
    seed: int
    stream: int
    """0 for the starts, 1 + the chunk's number for the grid: a stochastic policy's rng."""
    settings: BaselinesParams
    evaluate: EvaluateParams
    heldout: HeldoutParams
    judge_views: list[Pose2D]
    starts: list[dict[str, Any]]
    grid: list[tuple[int, tuple[float, float, float]]]


def run_baseline(spec: BaselineSpec, progress=None) -> dict[str, list[dict]]:
    """The job's episodes under the baseline's policy; one judged row each."""
    from homing.baselines import BASELINES

    x = spec.experiment(1, spec.seed, learn_sigma=False)  # its learner is never asked
    policy = BASELINES[spec.name].build(x, spec)
    p, h, views = spec.evaluate, spec.heldout, spec.judge_views
    out: dict[str, list[dict]] = {"episodes": [], "catchment": []}
    done = 0
    for s in spec.starts:
        displaced = tuple(s["displaced_to"]) if s["displaced_to"] else None
        o = run_episode(x, tuple(s["pose"]), policy, displaced, p.abduct_after)
        out["episodes"].append(start_row(spec.trial, spec.name, s, o, views, h))
        done += 1
        if progress:
            progress("episode", spec.trial, done - 1, o.steps)
    for index, pose in spec.grid:
        o = run_episode(x, pose, policy)
        out["catchment"].append(
            grid_row(spec.trial, index, pose, o, views, h) | {"policy": spec.name}
        )
        done += 1
        if progress:
            progress("episode", spec.trial, done - 1, o.steps)
    x.env.close()
    return out


@dataclass(frozen=True)
class BaselinesResult:
    summary: dict[str, Any]
    """data/metrics/baselines.json."""
    rows: list[dict[str, Any]]
    catchment: list[dict[str, Any]]


def baselines(inputs: Inputs, yardstick_path: Path, out: Path) -> BaselinesResult:
    """Every baseline of ``baselines.run`` on the yardstick; rows and summary per baseline."""
    from homing.baselines import BASELINES
    from homing.experiment import heldout
    from homing.experiment.parallel import run_parallel
    from homing.sim.snapshots import view_poses

    params = inputs.params
    b, p, h = params.baselines, params.evaluate, params.heldout
    judge_views = view_poses(inputs.views)
    yardstick = heldout.load(yardstick_path, params.world, judge_views, h)
    variant = params.trained()  # its stored views, termination rule and ψ
    recorded = inputs.recorded(  # not `workers`: where the runs run is not part of them
        variant, baselines=b.model_dump(exclude={"workers"}), evaluate=p.model_dump()
    )
    fields = inputs.run_fields(variant, out, recorded, params.train.log, p.max_episode_steps)
    fields |= dict(settings=b, evaluate=p, heldout=h, judge_views=judge_views)
    if out.exists():
        shutil.rmtree(out)
    starts = yardstick["starts"]
    grid = list(enumerate(tuple(g) for g in yardstick["catchment"]["poses"]))
    chunks = [grid[i : i + CATCHMENT_CHUNK] for i in range(0, len(grid), CATCHMENT_CHUNK)]

    def seeds(name: str) -> list[int]:
        return b.seeds if BASELINES[name].stochastic else b.seeds[:1]

    specs = [
        BaselineSpec(**fields, trial=k, name=n, seed=s, stream=0, starts=starts, grid=[])
        for n in b.run
        for k, s in enumerate(seeds(n))
    ]
    specs += [
        BaselineSpec(**fields, trial=k, name=n, seed=s, stream=1 + c, starts=[], grid=chunk)
        for n in b.catchment
        for k, s in enumerate(seeds(n))
        for c, chunk in enumerate(chunks)
    ]
    total = sum(len(s.starts) + len(s.grid) for s in specs)
    results = run_parallel(
        run_baseline, specs, b.workers, "baseline episodes", total, 0, params.executor
    )
    rows = [r for res in results for r in res["episodes"]]
    catch = [r for res in results for r in res["catchment"]]
    summary: dict[str, Any] = {}
    for name in b.run:
        trials = list(range(len(seeds(name))))
        mine = [r for r in rows if r["policy"] == name]
        summary[name] = summarise(mine, trials, p)[name]
        summary[name] |= {
            "what": BASELINES[name].what,
            "stochastic": BASELINES[name].stochastic,
            "seeds": seeds(name),
            "catchment": catchment_summary([r for r in catch if r["policy"] == name], yardstick, p),
        }
    if b.deep.run:
        deep, deep_rows = deep_baselines(inputs, yardstick, fields, out / "deep")
        summary["deep"] = deep
        rows += deep_rows
    summary["settings"] = {
        "configuration": params.train.config,
        "max_episode_steps": p.max_episode_steps,
        "abduct_after": p.abduct_after,
        "confidence": p.confidence,
        "success_radius_m": h.success_radius,
        "success_heading_deg": h.success_heading_deg,
    }
    return BaselinesResult(summary, rows, catch)
