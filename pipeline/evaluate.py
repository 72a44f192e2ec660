"""Stage `evaluate`: trained learners, greedy and final policy, from many starts (no learning)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from tqdm import tqdm

from homing.errors import HomingError, exit_on_error
from homing.experiment import evaluate as ev
from homing.experiment.config import TrainParams, as_dict, named_variant
from homing.experiment.inputs import load_inputs, stage_parser
from homing.experiment.parallel import run_parallel
from homing.experiment.train import CHECKPOINT, trial_dir, write_tsv
from homing.params import validate


@exit_on_error
def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--train", type=Path, default=Path("data/train"))
    parser.add_argument("--out", type=Path, default=Path("data/evaluate"))
    parser.add_argument("--metrics", type=Path, default=Path("data/metrics/evaluate.json"))
    args = parser.parse_args()

    inputs = load_inputs(args)
    world = inputs.world
    train = validate(TrainParams, inputs.params.get("train"), "train")
    p = validate(ev.EvaluateParams, inputs.params.get("evaluate"), "evaluate")
    variant = named_variant(inputs.params, train.config)
    views = inputs.view_poses(variant)
    checkpoints = [trial_dir(args.train, k) / CHECKPOINT for k in range(len(train.seeds))]
    missing = [str(c) for c in checkpoints if not c.exists()]
    if missing:
        raise HomingError(f"no trained learner at {missing[0]}; run 'dvc repro train' first")

    if args.out.exists():  # a fresh evaluation: stale logs would mix with the new ones
        shutil.rmtree(args.out)
    starts = []
    for s in tqdm(
        ev.start_poses(world, views, p), desc="shortest paths", unit="start", leave=False
    ):
        steps, metres = ev.plan_length(world, s.displaced_to or s.pose, views, p)
        starts.append((s.kind, s.pose, s.displaced_to, s.home_in_view, steps, metres))
    recorded = {"evaluate": p.model_dump(), "train": train.model_dump()}
    specs = [
        ev.EvalSpec(
            trial=k,
            checkpoint=str(c),
            evaluate=p.model_dump(),
            starts=starts,
            episodes_trained=train.episodes,
            **inputs.run_fields(as_dict(variant), args.out, recorded, train.log.model_dump()),
        )
        for k, c in enumerate(checkpoints)
    ]
    total = len(specs) * len(starts) * len(p.policies)
    results = run_parallel(ev.run_evaluation, specs, train.workers, "evaluate episodes", total)
    rows = [r for rs in results for r in rs]

    summary = ev.summarise(rows)
    summary["success_radius_m"] = p.success_radius
    summary["success_heading_deg"] = p.success_heading_deg
    args.metrics.parent.mkdir(parents=True, exist_ok=True)
    args.metrics.write_text(json.dumps(summary, indent=2) + "\n")
    write_tsv(args.out / "episodes.tsv", rows)
    listed = [
        {
            "index": i,
            "kind": k,
            "pose": list(pose),
            "displaced_to": list(to) if to else None,
            "home_in_view": seen,
            "shortest_steps": steps,
            "shortest_m": metres,
        }
        for i, (k, pose, to, seen, steps, metres) in enumerate(starts)
    ]
    (args.out / "starts.json").write_text(json.dumps(listed, indent=1) + "\n")
    for policy in p.policies:
        s = summary[policy]
        print(
            f"evaluate[{policy}]: success {s['success_rate']:.0%}, from the training start "
            f"{s['training_start_successes']}/{s['trials']}, SPL {s['spl']:.2f}, "
            f"false terminations {s['false_terminations']}"
        )


if __name__ == "__main__":
    main()
