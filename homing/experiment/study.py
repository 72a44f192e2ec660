"""The study: the variants × seeds × episodes of ``study.designs[study.design]``, every trial
measured on its learning and, greedy, on a stratified subset of the held-out yardstick, and
the variants ranked per measure by interquartile mean (IQM) with stratified-bootstrap
intervals (rliable; Agarwal et al. 2021). Whether a variant differs from the reference is
read from the interval of the probability that it improves on it: resolved if the interval
excludes 1/2, else not.

Every variant's trials share one pool of workers (or Ray); the shorter trials keep the train
stage's ε and α schedules in absolute episodes (``same_schedules``)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from homing.experiment import summary
from homing.experiment.config import StudyParams, describe, same_schedules
from homing.experiment.inputs import Inputs
from homing.experiment.train import Budget, prepare_trials, remove_stale_runs, train_trials


@dataclass(frozen=True)
class Measure:
    label: str
    higher_is_better: bool
    heldout: bool = False


MEASURES = {
    "home_share": Measure(
        "share of the last window's episodes from the training start that reached home", True
    ),
    "steps_ratio": Measure(
        "their mean steps over the shortest path from the training start", False
    ),
    "total_steps": Measure("env steps the trial took in all", False),
    "heldout_success": Measure("greedy policy: success from the held-out starts", True, True),
    "heldout_spl": Measure("greedy policy: SPL from the held-out starts", True, True),
}


# ---- the design ----------------------------------------------------------------------------


def heldout_subset(starts: list[dict], n: int) -> list[dict]:
    """``n`` of the yardstick's held-out starts, stratified: spread evenly over the heading
    sectors, and within each sector over the distance to home (evenly spaced quantiles).
    It depends on the yardstick alone, so every variant and design sees the same starts."""
    held = [s for s in starts if s["kind"] == "heldout"]
    if n >= len(held):
        return held
    sectors = sorted({s["sector"] for s in held})
    share = [n // len(sectors) + (k < n % len(sectors)) for k in range(len(sectors))]
    chosen = []
    for sector, k in zip(sectors, share, strict=True):
        ranked = sorted(
            (s for s in held if s["sector"] == sector), key=lambda s: s["home_distance_m"]
        )
        picks = ((np.arange(k) + 0.5) * len(ranked) / k).astype(int) if k else []
        chosen += [ranked[i] for i in picks]
    return sorted(chosen, key=lambda s: s["index"])


def expand(study: StudyParams) -> list[tuple[str, int, int]]:
    """(variant, trial, seed) of every trial the chosen design runs, in the order they run."""
    d = study.chosen
    return [(name, k, seed) for name in study.design_variants() for k, seed in enumerate(d.seeds)]


# ---- the ranking -----------------------------------------------------------------------------


def _estimates(scores: dict[str, Any], func, st: StudyParams) -> tuple[dict, dict]:
    """rliable's point estimates and stratified-bootstrap intervals, the same every run.

    rliable 1.2 draws its resamples from NumPy's global generator (``np.random.choice``)
    whatever ``random_state`` says, so that generator is seeded here and restored after."""
    from rliable import library

    saved = np.random.get_state()  # noqa: NPY002 (rliable uses the legacy global generator)
    np.random.seed(st.seed)  # noqa: NPY002
    try:
        return library.get_interval_estimates(
            scores, func, reps=st.resamples, confidence_interval_size=st.confidence
        )
    finally:
        np.random.set_state(saved)  # noqa: NPY002


def rank(
    scores: dict[str, np.ndarray], reference: str, higher_is_better: bool, st: StudyParams
) -> list[dict]:
    """Variants best first by IQM of ``scores`` (variant → per-trial values; NaN: not
    measured), each with its interval and the probability that it improves on ``reference``
    (with its interval); ``resolved``: that interval excludes 1/2."""
    from rliable import metrics

    sign = 1.0 if higher_is_better else -1.0
    finite = {k: np.asarray(v, float)[np.isfinite(v)].reshape(-1, 1) for k, v in scores.items()}
    usable = {k: v for k, v in finite.items() if len(v) >= 2}
    iqm, iqm_ci = _estimates(usable, lambda x: np.array([metrics.aggregate_iqm(x)]), st)
    pairs = {
        k: [sign * v, sign * usable[reference]]
        for k, v in usable.items()
        if k != reference and reference in usable
    }
    poi, poi_ci = _estimates(
        pairs, lambda x, y: np.array([metrics.probability_of_improvement(x, y)]), st
    )
    rows = []
    for name, values in finite.items():
        row: dict[str, Any] = {"variant": name, "trials": len(values)}
        if name in usable:
            row |= {
                "iqm": float(iqm[name][0]),
                "ci_low": float(iqm_ci[name][0][0]),
                "ci_high": float(iqm_ci[name][1][0]),
            }
        else:
            row |= {"iqm": None, "ci_low": None, "ci_high": None}
        if name in pairs:
            lo, hi = float(poi_ci[name][0][0]), float(poi_ci[name][1][0])
            row["p_improves"] = {"p": float(poi[name][0]), "ci_low": lo, "ci_high": hi}
            row["verdict"] = "better" if lo > 0.5 else "worse" if hi < 0.5 else "not resolved"
        else:
            row["p_improves"] = None
            row["verdict"] = "reference" if name == reference else "not measured"
        rows.append(row)
    key = [(r["iqm"] is None, -sign * (r["iqm"] or 0.0)) for r in rows]
    return [r for _, r in sorted(zip(key, rows, strict=True), key=lambda t: t[0])]


def rankings(trials: dict[str, dict[str, dict]], st: StudyParams) -> dict[str, dict]:
    """Per measure measured: its ranking (``rank``) over the variants' per-trial values."""
    out = {}
    for measure, m in MEASURES.items():
        scores = {
            name: np.array(
                [math.nan if t.get(measure) is None else t[measure] for t in per.values()], float
            )
            for name, per in trials.items()
        }
        if not any(np.isfinite(v).any() for v in scores.values()):
            continue
        out[measure] = {
            "label": m.label,
            "higher_is_better": m.higher_is_better,
            "ranking": rank(scores, st.reference, m.higher_is_better, st),
        }
    return out


# ---- the stage ---------------------------------------------------------------------------------


def learning_measures(rows: list[dict], window: int, shortest: int) -> dict[str, Any]:
    """A trial's learning: of its last ``window`` episodes from the training start, the share
    that reached home and their mean steps over the shortest path; its env steps in all."""
    s = summary.trial_summary(rows, window)
    last = s["last_mean_steps"]
    return {
        "home_share": s["home_rate_last"],
        "steps_ratio": last / shortest if math.isfinite(last) else math.nan,
        "total_steps": s["total_steps"],
        "arrivals": int(sum(r["reached_home"] for r in rows)),
        "window": s["window"],
    }


def heldout_measures(rows: list[dict]) -> dict[str, float]:
    from homing.experiment.evaluate import spl

    a = np.array([[r["success"], r["shortest_m"], r["path_m"]] for r in rows], dtype=float)
    return {
        "heldout_success": float(a[:, 0].mean()),
        "heldout_spl": spl(a[:, 0], a[:, 1], a[:, 2]),
    }


def cpu_seconds() -> float:
    """CPU time of this process and of its finished, reaped children (the process pool's
    workers once the pool is closed; not Ray's workers, which are no children of it)."""
    import resource

    own, kids = (resource.getrusage(w) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def study(
    inputs: Inputs, yardstick_path: Path, out: Path, cost: dict[str, float] | None = None
) -> dict[str, Any]:
    """Every trial of the chosen design trained under ``out/<variant>`` (resumable), its greedy
    policy run from the held-out subset (logged under ``out/<variant>/heldout``), and the
    rankings: the table of data/metrics/study.json. ``cost``, if given, receives each phase's
    wall and CPU seconds (``cpu_seconds``), episodes and steps: what no result depends on."""
    from homing.experiment import heldout
    from homing.experiment.evaluate import EvalSpec, checkpoint_path, run_evaluation
    from homing.experiment.parallel import run_parallel
    from homing.sim.snapshots import view_poses

    params, st = inputs.params, inputs.params.study
    d, names = st.chosen, st.design_variants()
    judge_views = view_poses(inputs.views)
    yardstick = heldout.load(yardstick_path, params.world, judge_views, params.heldout)
    shortest = next(s for s in yardstick["starts"] if s["kind"] == "training")["shortest_steps"]
    subset = heldout_subset(yardstick["starts"], d.heldout_starts)

    budget = Budget(d.seeds, d.episodes, st.max_episode_steps)
    for stale in remove_stale_runs(out, names):
        print(f"study: removed {stale}, a variant not in the design")
    specs, variants, recorded = [], {}, {}
    for name in names:
        variants[name] = same_schedules(params.variant(name), d.episodes, params.train.episodes)
        trials, _ = prepare_trials(
            inputs, variants[name], budget, out / name, st.log, stage="study", study=vars(budget)
        )
        specs += trials
        recorded[name] = trials[0].params
    t0, c0 = time.monotonic(), cpu_seconds()
    results = train_trials(specs, st.workers, "study episodes", params.executor)
    t_train, c_train = time.monotonic() - t0, cpu_seconds() - c0
    trial_rows = [r for rows in results for r in rows]
    per: dict[str, dict[str, dict]] = {name: {} for name in names}
    for s, rows in zip(specs, results, strict=True):
        name = s.out.name
        per[name][str(s.trial)] = learning_measures(rows, d.window, shortest)

    t0, c0, heldout_rows = time.monotonic(), cpu_seconds(), []
    if subset:
        greedy = params.evaluate.model_copy(update={"policies": ["greedy"]})
        evals = []
        for name in names:
            run = out / name
            fields = inputs.run_fields(
                variants[name],
                run / "heldout",
                {**recorded[name], "evaluate": greedy.model_dump()},
                st.log,
                params.evaluate.max_episode_steps,
            )
            evals += [
                EvalSpec(
                    trial=k,
                    **fields,
                    evaluate=greedy,
                    heldout=params.heldout,
                    judge_views=judge_views,
                    checkpoint=checkpoint_path(run, k),
                    starts=subset,
                    grid=[],
                    episodes_trained=d.episodes,
                )
                for k in range(len(d.seeds))
            ]
        results = run_parallel(
            run_evaluation,
            evals,
            st.workers,
            "study held-out episodes",
            len(evals) * len(subset),
            0,
            params.executor,
        )
        for e, res in zip(evals, results, strict=True):
            per[e.out.parent.name][str(e.trial)] |= heldout_measures(res["episodes"])
            heldout_rows += res["episodes"]
    t_eval, c_eval = time.monotonic() - t0, cpu_seconds() - c0
    if cost is not None:
        cost |= {
            "trial_wall_s": t_train,
            "trial_cpu_s": c_train,
            "trial_episodes": len(trial_rows),
            "trial_steps": sum(r["steps"] for r in trial_rows),
            "heldout_wall_s": t_eval,
            "heldout_cpu_s": c_eval,
            "heldout_episodes": len(heldout_rows),
            "heldout_steps": sum(r["steps"] for r in heldout_rows),
        }
    print(f"study: trials {t_train:.0f} s, held-out episodes {t_eval:.0f} s (wall)")

    return {
        "design": {
            "name": st.design,
            "variants": len(names),
            "seeds": d.seeds,
            "episodes": d.episodes,
            "max_episode_steps": st.max_episode_steps,
            "window": d.window,
            "heldout_starts": [s["index"] for s in subset],
            "confidence": st.confidence,
            "resamples": st.resamples,
        },
        "reference": st.reference,
        "shortest_path_steps": shortest,
        "not_run": st.not_run,
        "variants": {
            name: {
                "description": "the paper exactly as written"
                if name == "paper"
                else describe(st.all_variants()[name]),
                "trials": per[name],
            }
            for name in names
        },
        "rankings": rankings(per, st),
    }
