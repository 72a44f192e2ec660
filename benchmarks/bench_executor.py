"""Wall time of the same trials under the process pool and under Ray, and Ray's start-up.

    .venv/bin/python benchmarks/bench_executor.py [--trials 2] [--episodes 20] [--steps 300]

The trials are the train stage's (``params.yaml``, camera and all) on freshly rendered stored
views and the committed thresholds, each into a new run directory. Each round runs them once
under ``executor.backend: processes`` and once under ``ray`` with a Ray started here with
``--workers`` CPUs, the order alternating between rounds. A run's wall time is
``run_parallel`` from its call to its return (the pool's spawned processes and Ray's worker
processes start inside it); Ray's start-up (``ray.init``) and shut-down are timed apart. The
two run directories are compared file by file (sha256).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("LP_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]


def inputs(tmp: Path):
    from homing.experiment.build import load_thresholds
    from homing.experiment.config import Params
    from homing.experiment.inputs import Inputs
    from homing.sim import snapshots
    from homing.sim.world import World

    params = Params.load(ROOT / "params.yaml")
    poses = snapshots.stored_view_poses(params.world, params.snapshots)
    snapshots.save(tmp, params.world, poses, snapshots.capture(World(params.world), poses))
    _, meta = snapshots.load(tmp)
    thresholds = load_thresholds(ROOT / "data" / "calibration" / "thresholds.json")
    return Inputs(params, thresholds, meta["views"], tmp)


def hashes(out: Path) -> dict[str, str]:
    return {
        p.relative_to(out).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(out.rglob("*"))
        if p.is_file()
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=2)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--steps", type=int, default=300, help="step limit per episode")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()

    import ray

    from homing.experiment.config import ExecutorParams
    from homing.experiment.parallel import connect_ray, run_parallel
    from homing.experiment.train import Budget, prepare_trials, run_trial

    tmp = Path(tempfile.mkdtemp(prefix="bench_executor_"))
    data = inputs(tmp / "snapshots")
    budget = Budget(list(range(args.trials)), args.episodes, args.steps)
    log = data.params.train.log
    backends = {
        name: ExecutorParams(backend=name, address=None, max_retries=3, dashboard=False)
        for name in ("processes", "ray")
    }
    walls: dict[str, list[float]] = {name: [] for name in backends}
    starts, stops, same, steps = [], [], True, 0
    for r in range(args.rounds):
        order = ["processes", "ray"] if r % 2 == 0 else ["ray", "processes"]
        outs = {}
        for name in order:
            out = tmp / f"round{r}_{name}"
            specs, _ = prepare_trials(
                data, data.params.trained(), budget, out, log, stage="train", train=vars(budget)
            )
            if name == "ray":
                t = time.perf_counter()
                connect_ray(backends[name], args.workers)
                starts.append(time.perf_counter() - t)
            total = args.trials * args.episodes
            t = time.perf_counter()
            rows = run_parallel(run_trial, specs, args.workers, name, total, 0, backends[name])
            walls[name].append(time.perf_counter() - t)
            if name == "ray":
                t = time.perf_counter()
                ray.shutdown()
                stops.append(time.perf_counter() - t)
            steps = sum(row["steps"] for trial in rows for row in trial)
            outs[name] = hashes(out)
        same &= outs["processes"] == outs["ray"]
        for out in outs:
            shutil.rmtree(tmp / f"round{r}_{out}")  # about 5 KB a step

    ratios = [ray_ / pool for ray_, pool in zip(walls["ray"], walls["processes"], strict=True)]
    print(
        f"executor: {args.trials} trials x {args.episodes} episodes (<= {args.steps} steps, "
        f"{steps} in all) in {args.workers} workers, {args.rounds} rounds"
    )
    for name in backends:
        times = ", ".join(f"{w:.1f}" for w in walls[name])
        print(f"  {name:<10} wall {statistics.median(walls[name]):7.2f} s  (rounds: {times})")
    print(
        f"  ray / processes   {statistics.median(ratios):7.3f}   (target <= 1.05; rounds: "
        + ", ".join(f"{x:.3f}" for x in ratios)
        + ")"
    )
    print(
        f"  ray start-up      {statistics.median(starts):7.2f} s   (ray.init, apart from the wall)"
    )
    print(f"  ray shut-down     {statistics.median(stops):7.2f} s")
    print(f"  same bytes        {'yes' if same else 'NO'}   (every file of the run directories)")
    shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
