"""The deep baselines' cost: env steps per CPU second, training and greedy episodes, per kind.

    LP_NUM_THREADS=1 nice -n 10 .venv/bin/python benchmarks/bench_deep.py \
        --snapshots data/snapshots [--budget 1024] [--starts 4]

Runs ``homing.experiment.deep_baselines`` as the baselines stage does (one seed, one worker,
two saves), with the yardstick cut to ``--starts`` held-out starts. CPU seconds, not wall
seconds: on a shared machine they are what scales to another run's budget.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from homing.experiment import heldout
from homing.experiment.deep_baselines import deep_baselines
from homing.experiment.inputs import Inputs
from homing.experiment.study import heldout_subset
from homing.sim.snapshots import view_poses


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--snapshots", type=Path, default=Path("data/snapshots"))
    parser.add_argument("--thresholds", type=Path, default=Path("data/calibration/thresholds.json"))
    parser.add_argument("--heldout", type=Path, default=Path("data/heldout/yardstick.json"))
    parser.add_argument("--budget", type=int, default=1024)
    parser.add_argument("--starts", type=int, default=4)
    parser.add_argument("--kinds", nargs="+", default=None)
    args = parser.parse_args()

    inputs = Inputs.load(args.params, args.snapshots, args.thresholds)
    p = inputs.params
    deep = p.baselines.deep.model_copy(
        update={
            "seeds": [0],
            "budget": args.budget,
            "saves": 1,
            "run": args.kinds or p.baselines.deep.run,
        }
    )
    baselines = p.baselines.model_copy(update={"deep": deep, "workers": 1})
    study = p.study.model_copy(
        update={
            "designs": {
                p.study.design: p.study.chosen.model_copy(update={"heldout_starts": args.starts})
            }
        }
    )
    inputs = Inputs(
        p.model_copy(update={"baselines": baselines, "study": study}),
        inputs.thresholds,
        inputs.views,
        inputs.snapshots,
    )
    views = view_poses(inputs.views)
    yardstick = heldout.load(args.heldout, p.world, views, p.heldout)
    yardstick["starts"] = heldout_subset(yardstick["starts"], args.starts)
    variant = inputs.params.trained()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        recorded = inputs.recorded(variant)
        fields = inputs.run_fields(
            variant, out, recorded, p.train.log, p.evaluate.max_episode_steps
        )
        fields |= dict(
            settings=baselines, evaluate=p.evaluate, heldout=p.heldout, judge_views=views
        )
        summary, _ = deep_baselines(inputs, yardstick, fields, out / "deep")
    print(json.dumps({k: v["curve"] for k, v in summary["kinds"].items()}, indent=1))


if __name__ == "__main__":
    main()
