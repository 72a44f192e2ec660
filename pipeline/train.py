"""Stage `train`: the paper's experiment (section V), trials x episodes, every step logged."""

from __future__ import annotations

import json
from pathlib import Path

from homing.errors import exit_on_error
from homing.experiment import summary
from homing.experiment.config import TrainParams, as_dict, named_variant
from homing.experiment.inputs import load_inputs, stage_parser
from homing.experiment.train import prepare_run_dir, run_trials, trial_specs, write_tsv
from homing.params import validate
from homing.records.meta import params_hash
from homing.sim.planner import shortest_path


@exit_on_error
def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--out", type=Path, default=Path("data/train"))
    parser.add_argument("--metrics", type=Path, default=Path("data/metrics/train.json"))
    parser.add_argument("--plots", type=Path, default=Path("data/plots/train.tsv"))
    args = parser.parse_args()

    # Validate everything before touching any output.
    inputs = load_inputs(args)
    train = validate(TrainParams, inputs.params.get("train"), "train")
    chosen = named_variant(inputs.params, train.config)
    variant = as_dict(chosen)
    recorded = inputs.recorded(variant, train=train.model_dump())
    if prepare_run_dir(args.out, params_hash(recorded)):
        print(f"train: resuming the run in {args.out}")
    specs = trial_specs(
        inputs,
        variant,
        train.seeds,
        train.episodes,
        args.out,
        recorded,
        log=train.log.model_dump(),
        max_episode_steps=train.max_episode_steps,
    )
    per_trial = run_trials(specs, train.workers, desc=f"train[{train.config}]")

    world, near = inputs.world, inputs.thresholds["near"]
    start, views = (world.start.x, world.start.y, world.start.yaw), inputs.view_poses(chosen)
    best = shortest_path(world, start, views)
    fewest = shortest_path(world, start, views, near["radius_m"], near["heading_deg"])
    result = summary.run_summary(per_trial, best.steps, fewest.steps)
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
