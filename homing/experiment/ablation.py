"""The ablation: ours, the paper as written, and ours with one change each, on a smaller
budget, every variant's trials in one pool of workers."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from homing.experiment import summary
from homing.experiment.config import describe, same_schedules
from homing.experiment.inputs import Inputs
from homing.experiment.train import Budget, prepare_trials, remove_stale_runs, train_trials


def ablation(inputs: Inputs, out: Path, shortest_path_steps: int) -> dict[str, Any]:
    """Every variant of ``ablation.variants`` trained under ``out/<name>``; the table of
    data/metrics/ablation.json. The shorter trials keep the train stage's schedules in
    absolute episodes (``same_schedules``)."""
    params, ab = inputs.params, inputs.params.ablation
    budget = Budget(ab.seeds, ab.episodes, ab.max_episode_steps)
    for stale in remove_stale_runs(out, list(ab.variants)):
        print(f"ablation: removed {stale}, a variant no longer in params.yaml")
    specs, names = [], []
    for name in ab.variants:
        variant = same_schedules(params.variant(name), ab.episodes, params.train.episodes)
        trials, _ = prepare_trials(
            inputs, variant, budget, out / name, ab.log, stage="ablation", ablation=vars(budget)
        )
        specs += trials
        names += [name] * len(trials)
    results = train_trials(specs, ab.workers, "ablation episodes", params.executor)

    table = {}
    for name in ab.variants:
        per_trial = {s.trial: r for s, r, n in zip(specs, results, names, strict=True) if n == name}
        trials = {
            str(k): summary.trial_summary(rows, ab.window) for k, rows in sorted(per_trial.items())
        }
        over = ab.variants[name]
        table[name] = {
            "description": "the paper exactly as written" if name == "paper" else describe(over),
            "trials": trials,
            "n_trials": len(trials),
            "converged_trials": sum(t["converged"] for t in trials.values()),
            "last_mean_steps": sum(t["last_mean_steps"] for t in trials.values()) / len(trials),
            "home_rate_last": sum(t["home_rate_last"] for t in trials.values()) / len(trials),
            "arrivals": int(sum(r["reached_home"] for rows in per_trial.values() for r in rows)),
        }
    return {
        "settings": {
            "seeds": ab.seeds,
            "episodes": ab.episodes,
            "max_episode_steps": ab.max_episode_steps,
            "window": ab.window,
        },
        "shortest_path_steps": shortest_path_steps,
        "variants": table,
    }
