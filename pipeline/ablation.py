"""Stage `ablation`: ours, the paper as written, and ours with each change switched off."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from homing.errors import exit_on_error
from homing.experiment import summary
from homing.experiment.build import load_thresholds
from homing.experiment.calibrate import FeaturesConfig
from homing.experiment.config import AblationParams, as_dict, describe, named_variant
from homing.experiment.parallel import run_parallel
from homing.experiment.train import CHECKPOINT, TrialSpec, prepare_run_dir, run_trial, trial_dir
from homing.params import read_params, validate
from homing.records.meta import params_hash
from homing.sim.config import WorldConfig
from homing.sim.snapshots import load as load_snapshots


@exit_on_error
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--snapshots", type=Path, default=Path("data/snapshots"))
    parser.add_argument("--thresholds", type=Path, default=Path("data/calibration/thresholds.json"))
    parser.add_argument("--train-metrics", type=Path, default=Path("data/metrics/train.json"))
    parser.add_argument("--out", type=Path, default=Path("data/ablation"))
    parser.add_argument("--metrics", type=Path, default=Path("data/metrics/ablation.json"))
    args = parser.parse_args()

    params = read_params(args.params)
    world = validate(WorldConfig, params.get("world"), "world")
    features = validate(FeaturesConfig, params.get("features"), "features")
    ab = validate(AblationParams, params.get("ablation"), "ablation")
    variants = {name: named_variant(params, name) for name in ab.variants}
    thresholds = load_thresholds(args.thresholds)
    _, views_meta = load_snapshots(args.snapshots)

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
    for name, t in table.items():
        print(
            f"ablation[{name}]: {t['converged_trials']}/{t['n_trials']} converged, "
            f"last mean {t['last_mean_steps']:.0f} steps, home {t['home_rate_last']:.0%}"
        )


if __name__ == "__main__":
    main()
