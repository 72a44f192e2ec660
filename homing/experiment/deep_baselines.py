"""The deep baselines of ``baselines.deep`` in the baselines stage: trained, then measured.

Each kind × seed trains as one job (homing/baselines/deep.py: our env, reward, termination,
step limit and training starts, for ``budget`` env steps), saving its model ``saves`` times.
Each save then runs greedy on the held-out yardstick in the world of the trained
configuration: the intermediate ones (the untrained model first) from the study's held-out
subset (``heldout_subset``, the same starts the study measures ours on), the last one from
the training start and every held-out start (not the abductions), judged and summarised as
every other policy is. The curve of
held-out success against env steps per run is what the sample-efficiency figure draws.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from homing.analysis.sample_efficiency import GOAL, steps_to
from homing.experiment.config import EvaluateParams, HeldoutParams
from homing.experiment.spec import RunSpec
from homing.sim.config import Pose2D

if TYPE_CHECKING:
    from homing.baselines.deep import DeepSpec
    from homing.experiment.config import DeepParams
    from homing.experiment.inputs import Inputs


@dataclass(frozen=True, kw_only=True)
class DeepEvalSpec(RunSpec):
    """One save of one deep run, greedy from ``starts`` (``trial``: the seed's index)."""

    kind: str
    seed: int
    run: Path
    """The training run's directory (its saves)."""
    steps: int
    """Which save: env steps of training."""
    evaluate: EvaluateParams
    heldout: HeldoutParams
    judge_views: list[Pose2D]
    starts: list[dict[str, Any]]


def train_job(spec: DeepSpec, progress=None) -> dict[str, Any]:
    """One kind × seed trained; its saves' step counts and its CPU seconds."""
    from homing.baselines.deep import saved_steps, train

    t0 = time.process_time()
    train(spec)
    cpu = time.process_time() - t0
    if progress:
        progress("episode", spec.trial, 0, spec.budget)
    return {"steps": saved_steps(spec.out), "cpu_s": cpu}


def evaluate_job(spec: DeepEvalSpec, progress=None) -> dict[str, Any]:
    """The save's episodes, one judged row each (the columns of every baseline's rows)."""
    from homing.baselines.deep import load_policy, stored_images
    from homing.experiment.evaluate import run_episode, start_row

    t0 = time.process_time()
    x = spec.experiment(1, spec.seed, learn_sigma=False)  # its learner is never asked
    policy = load_policy(spec.run, spec.steps, x.vision, stored_images(spec), share=True)
    p, h = spec.evaluate, spec.heldout
    rows, steps = [], 0
    for i, s in enumerate(spec.starts):
        displaced = tuple(s["displaced_to"]) if s["displaced_to"] else None
        o = run_episode(x, tuple(s["pose"]), policy, displaced, p.abduct_after)
        rows.append(start_row(spec.trial, spec.kind, s, o, spec.judge_views, h))
        steps += o.steps
        if progress:
            progress("episode", spec.trial, i, o.steps)
    x.env.close()
    return {"rows": rows, "episode_steps": steps, "cpu_s": time.process_time() - t0}


def _success(rows: list[dict], starts: set[int]) -> float:
    return float(np.mean([r["success"] for r in rows if r["start"] in starts]))


def deep_baselines(
    inputs: Inputs, yardstick: dict, fields: dict[str, Any], out: Path
) -> tuple[dict[str, Any], list[dict]]:
    """Every kind × seed of ``baselines.deep`` trained into ``out/<kind>/seed_<s>`` and
    measured: per kind its summary (as a non-learning baseline's) and its curve; the rows."""
    from homing.baselines.deep import DeepSpec
    from homing.experiment.evaluate import summarise
    from homing.experiment.parallel import run_parallel
    from homing.experiment.stats import interval
    from homing.experiment.study import heldout_subset

    params = inputs.params
    d: DeepParams = params.baselines.deep
    p, workers = params.evaluate, params.baselines.workers
    near = inputs.thresholds["near"]
    # Training episodes end at train's step limit, as our learner's do.
    train_fields = inputs.run_fields(
        params.trained(),
        out,
        fields["params"],
        params.train.log,
        params.train.max_episode_steps,
    )
    jobs = [(kind, k, seed) for kind in d.run for k, seed in enumerate(d.seeds)]
    specs = [
        DeepSpec(
            **(train_fields | {"out": out / kind / f"seed_{seed}"}),
            trial=i,
            kind=kind,
            algo=getattr(d, kind),
            seed=seed,
            budget=d.budget,
            saves=d.saves,
            near=(near["radius_m"], near["heading_deg"]),
            downsample=d.downsample,
        )
        for i, (kind, _, seed) in enumerate(jobs)
    ]
    t0 = time.monotonic()
    trained = run_parallel(
        train_job, specs, workers, "deep baselines trained", len(specs), 0, params.executor
    )
    t_train = time.monotonic() - t0

    subset = heldout_subset(yardstick["starts"], params.study.chosen.heldout_starts)
    held = {s["index"] for s in yardstick["starts"] if s["kind"] == "heldout"}
    few = {s["index"] for s in subset}
    # The last save: the training start and every held-out start. Not the abductions: ten
    # more 300-step episodes per run, a tenth of the stage's cost, for a figure no table shows.
    final = [s for s in yardstick["starts"] if s["kind"] != "abduction"]
    eval_fields = {k: v for k, v in fields.items() if k not in {"settings"}}
    evals = []
    for spec, (kind, k, seed), res in zip(specs, jobs, trained, strict=True):
        for steps in res["steps"]:
            last = steps == res["steps"][-1]
            evals.append(
                DeepEvalSpec(
                    **(eval_fields | {"out": spec.out}),
                    trial=k,
                    kind=kind,
                    seed=seed,
                    run=spec.out,
                    steps=steps,
                    starts=final if last else subset,
                )
            )
    t0 = time.monotonic()
    results = run_parallel(
        evaluate_job,
        evals,
        workers,
        "deep baseline episodes",
        sum(len(e.starts) for e in evals),
        0,
        params.executor,
    )
    t_eval = time.monotonic() - t0
    print(f"baselines.deep: training {t_train:.0f} s, episodes {t_eval:.0f} s (wall)")

    def est(values) -> dict:
        return interval(values, p.confidence, p.resamples, p.seed).as_dict()

    trials = list(range(len(d.seeds)))
    summary: dict[str, Any] = {}
    all_rows: list[dict] = []
    for kind in d.run:
        mine = [(e, r) for e, r in zip(evals, results, strict=True) if e.kind == kind]
        budget = max(e.steps for e, _ in mine)
        final = [row for e, r in mine if e.steps == budget for row in r["rows"]]
        all_rows += final
        curve = []
        for steps in sorted({e.steps for e, _ in mine}):
            per = {e.trial: r["rows"] for e, r in mine if e.steps == steps}
            starts = held if steps == budget else few
            values = [_success(per[t], starts) for t in trials]
            curve.append(
                {
                    "env_steps": steps,
                    "starts": len(starts),
                    "success": est(values),
                    "success_on_subset": est([_success(per[t], few) for t in trials]),
                }
            )
        episode_steps = sum(r["episode_steps"] for e, r in mine)
        summary[kind] = summarise(final, trials, p)[kind] | {
            "what": WHAT[kind],
            "stochastic": True,
            "seeds": d.seeds,
            "catchment": None,
            "budget": budget,
            "curve": curve,
            "steps_to_goal": steps_to(curve),
        }
        train_cpu = sum(r["cpu_s"] for s, r in zip(specs, trained, strict=True) if s.kind == kind)
        eval_cpu = sum(r["cpu_s"] for _, r in mine)
        n_train = budget * len(d.seeds)
        print(  # the cost, not in the metrics: CPU time is not the same bytes run to run
            f"baselines.deep[{kind}]: training {n_train} env steps in {train_cpu:.0f} CPU s "
            f"({n_train / train_cpu:.0f} steps/s), episodes {episode_steps} env steps in "
            f"{eval_cpu:.0f} CPU s ({episode_steps / eval_cpu:.0f} steps/s)"
        )
    summary_settings = {
        "goal": GOAL,
        "subset": sorted(few),
        **d.model_dump(),
    }
    return {"kinds": summary, "settings": summary_settings}, all_rows


WHAT = {
    "ppo_cnn": "PPO, CnnPolicy on the camera image stacked with the stored views (SB3)",
    "ppo_mlp": "PPO, MlpPolicy on our RBF features (SB3)",
    "dqn_mlp": "DQN, MlpPolicy on our RBF features (SB3)",
}
