"""Stage `ablation`: ours, the paper as written, and ours with one change each (params)."""

from __future__ import annotations

import json
from pathlib import Path

from homing.analysis.figures import ablation_bars
from homing.analysis.report import ablation_markdown
from homing.errors import exit_on_error
from homing.experiment import summary
from homing.experiment.config import (
    AblationParams,
    TrainParams,
    as_dict,
    describe,
    named_variant,
    same_schedules,
)
from homing.experiment.inputs import load_inputs, stage_parser
from homing.experiment.parallel import run_parallel
from homing.experiment.train import (
    CHECKPOINT,
    episodes_done,
    prepare_run_dir,
    remove_stale_runs,
    run_trial,
    trial_dir,
    trial_specs,
)
from homing.params import validate
from homing.records.meta import params_hash


@exit_on_error
def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--train-metrics", type=Path, default=Path("data/metrics/train.json"))
    parser.add_argument("--out", type=Path, default=Path("data/ablation"))
    parser.add_argument("--metrics", type=Path, default=Path("data/metrics/ablation.json"))
    parser.add_argument("--report", type=Path, default=Path("data/ablation.md"))
    parser.add_argument("--figure", type=Path, default=Path("data/ablation.png"))
    args = parser.parse_args()

    inputs = load_inputs(args)
    ab = validate(AblationParams, inputs.params.get("ablation"), "ablation")
    train = validate(TrainParams, inputs.params.get("train"), "train")
    budget = {"seeds": ab.seeds, "episodes": ab.episodes, "max_episode_steps": ab.max_episode_steps}

    for stale in remove_stale_runs(args.out, ab.variants):
        print(f"ablation: removed {stale}, a variant no longer in params.yaml")
    specs, done = [], 0
    for name in ab.variants:
        out = args.out / name
        # The ablation's shorter trials keep the train stage's schedules in absolute episodes.
        v = named_variant(inputs.params, name)
        variant = as_dict(same_schedules(v, ab.episodes, train.episodes))
        recorded = inputs.recorded(variant, ablation=budget)
        prepare_run_dir(out, params_hash(recorded))
        trials = trial_specs(
            inputs,
            variant,
            ab.seeds,
            ab.episodes,
            out,
            recorded,
            log=ab.log.model_dump(),
            max_episode_steps=ab.max_episode_steps,
        )
        done += sum(episodes_done(trial_dir(out, s.trial) / CHECKPOINT) for s in trials)
        specs += trials
    results = run_parallel(
        run_trial, specs, ab.workers, "ablation episodes", len(specs) * ab.episodes, done
    )

    shortest = (
        json.loads(args.train_metrics.read_text())["shortest_path_steps"]
        if args.train_metrics.exists()
        else 0
    )
    table = {}
    for name in ab.variants:
        per_trial = {
            s.trial: r for s, r in zip(specs, results, strict=True) if Path(s.out).name == name
        }
        trials = {
            str(k): summary.trial_summary(rows, ab.window) for k, rows in sorted(per_trial.items())
        }
        table[name] = {
            "description": describe(ab.variants[name])
            if name != "paper"
            else "the paper exactly as written",
            "trials": trials,
            "n_trials": len(trials),
            "converged_trials": sum(t["converged"] for t in trials.values()),
            "last_mean_steps": sum(t["last_mean_steps"] for t in trials.values()) / len(trials),
            "home_rate_last": sum(t["home_rate_last"] for t in trials.values()) / len(trials),
            "arrivals": int(sum(r["reached_home"] for rows in per_trial.values() for r in rows)),
        }
    result = {
        "settings": {
            "seeds": ab.seeds,
            "episodes": ab.episodes,
            "max_episode_steps": ab.max_episode_steps,
            "window": ab.window,
        },
        "shortest_path_steps": shortest,
        "variants": table,
    }
    args.metrics.parent.mkdir(parents=True, exist_ok=True)
    args.metrics.write_text(json.dumps(result, indent=2) + "\n")
    ablation_bars(table, shortest, args.figure)
    args.report.write_text(ablation_markdown(result, args.figure.name))
    for name, t in table.items():
        print(
            f"ablation[{name}]: {t['converged_trials']}/{t['n_trials']} converged, "
            f"last mean {t['last_mean_steps']:.0f} steps, home {t['home_rate_last']:.0%}"
        )


if __name__ == "__main__":
    main()
