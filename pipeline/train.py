"""Stage `train`: the paper's experiment (section V), trials x episodes, every step logged."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from homing.errors import exit_on_error
from homing.experiment import summary
from homing.experiment.build import load_thresholds
from homing.experiment.calibrate import FeaturesConfig
from homing.experiment.config import TrainParams, as_dict, named_variant
from homing.experiment.train import TrialSpec, prepare_run_dir, run_trials, write_tsv
from homing.params import read_params, validate
from homing.records.meta import params_hash
from homing.sim.config import Pose2D, WorldConfig
from homing.sim.planner import shortest_path
from homing.sim.snapshots import load as load_snapshots


@exit_on_error
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--snapshots", type=Path, default=Path("data/snapshots"))
    parser.add_argument("--thresholds", type=Path, default=Path("data/calibration/thresholds.json"))
    parser.add_argument("--out", type=Path, default=Path("data/train"))
    parser.add_argument("--metrics", type=Path, default=Path("data/metrics/train.json"))
    parser.add_argument("--plots", type=Path, default=Path("data/plots/train.tsv"))
    args = parser.parse_args()

    # Validate everything before touching any output.
    params = read_params(args.params)
    world = validate(WorldConfig, params.get("world"), "world")
    features = validate(FeaturesConfig, params.get("features"), "features")
    train = validate(TrainParams, params.get("train"), "train")
    variant = named_variant(params, train.config)
    thresholds = load_thresholds(args.thresholds)
    _, views_meta = load_snapshots(args.snapshots)

    recorded = {
        "world": world.model_dump(),
        "features": features.model_dump(),
        "variant": as_dict(variant),
        "train": train.model_dump(),
        "thresholds": thresholds,
        "stored_views": views_meta["views"],
    }
    resumed = prepare_run_dir(args.out, params_hash(recorded))
    if resumed:
        print(f"train: resuming the run in {args.out}")
    specs = [
        TrialSpec(
            trial=k,
            seed=seed,
            episodes=train.episodes,
            out=str(args.out),
            world=world.model_dump(),
            variant=as_dict(variant),
            features=features.model_dump(),
            thresholds=thresholds,
            snapshots=str(args.snapshots),
            params=recorded,
            log=train.log.model_dump(),
            max_episode_steps=train.max_episode_steps,
        )
        for k, seed in enumerate(train.seeds)
    ]
    per_trial = run_trials(specs, train.workers, desc=f"train[{train.config}]")

    views = [Pose2D(x=v["x"], y=v["y"], yaw_deg=v["yaw_deg"]) for v in views_meta["views"]]
    best = shortest_path(world, (world.start.x, world.start.y, world.start.yaw), views)
    result = summary.run_summary(per_trial, best.steps)
    result["config"] = train.config
    args.metrics.parent.mkdir(parents=True, exist_ok=True)
    args.metrics.write_text(json.dumps(result, indent=2) + "\n")
    args.plots.parent.mkdir(parents=True, exist_ok=True)
    columns = ("steps", "return", "epsilon", "alpha", "explore_share", "reached_home")
    write_tsv(args.plots, summary.curves(per_trial, columns))
    print(
        f"train[{train.config}]: "
        f"{result['converged_trials']}/{result['n_trials']} trials converged, "
        f"last-50 mean {result['last_mean_steps']:.0f} steps "
        f"({result['last_mean_over_shortest']:.2f}x the shortest path of {best.steps})"
    )


if __name__ == "__main__":
    main()
