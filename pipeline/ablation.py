"""Stage `ablation`: ours, the paper as written, and ours with each change switched off."""

from __future__ import annotations

import json
from pathlib import Path

from homing.analysis.figures import ablation_bars
from homing.analysis.report import ablation_markdown
from homing.errors import exit_on_error
from homing.experiment import summary
from homing.experiment.config import AblationParams, as_dict, describe, named_variant
from homing.experiment.inputs import load_inputs, stage_parser
from homing.experiment.parallel import run_parallel
from homing.experiment.train import CHECKPOINT, TrialSpec, prepare_run_dir, run_trial, trial_dir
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
    world, features, thresholds = inputs.world, inputs.features, inputs.thresholds
    ab = validate(AblationParams, inputs.params.get("ablation"), "ablation")
    variants = {name: named_variant(inputs.params, name) for name in ab.variants}
    views_meta = {"views": inputs.views}

    specs, done = [], 0
    for name, v in variants.items():
        out = args.out / name
        recorded = {
            "world": world.model_dump(),
            "features": features.model_dump(),
            "variant": as_dict(v),
            "ablation": {
                "seeds": ab.seeds,
                "episodes": ab.episodes,
                "max_episode_steps": ab.max_episode_steps,
            },
            "thresholds": thresholds,
            "stored_views": views_meta["views"],
        }
        prepare_run_dir(out, params_hash(recorded))
        for k, seed in enumerate(ab.seeds):
            specs.append(
                TrialSpec(
                    trial=k,
                    seed=seed,
                    episodes=ab.episodes,
                    out=str(out),
                    world=world.model_dump(),
                    variant=as_dict(v),
                    features=features.model_dump(),
                    thresholds=thresholds,
                    snapshots=str(args.snapshots),
                    params=recorded,
                    log=ab.log.model_dump(),
                    max_episode_steps=ab.max_episode_steps,
                )
            )
            ckpt = trial_dir(out, k) / CHECKPOINT
            if ckpt.exists():
                import numpy as np

                with np.load(ckpt) as data:
                    done += int(data["next_episode"])
    results = run_parallel(
        run_trial, specs, ab.workers, "ablation episodes", len(specs) * ab.episodes, done
    )

    shortest = (
        json.loads(args.train_metrics.read_text())["shortest_path_steps"]
        if args.train_metrics.exists()
        else 0
    )
    table = {}
    for name in variants:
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
