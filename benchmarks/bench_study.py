"""The study's scaling: a tiny design on one worker, on a one-node and on a two-node Ray cluster.

    .venv/bin/python benchmarks/bench_study.py [--seeds 2] [--episodes 3] [--steps 100]

The design is ``params.yaml``'s with ``study.design`` replaced by a tiny one (``ours`` and
``paper`` × ``--seeds`` seeds × ``--episodes`` episodes of at most ``--steps`` steps, greedy
from ``--heldout-starts`` held-out starts, also of at most ``--steps`` steps), camera and all,
on stored views rendered afresh and the committed thresholds and yardstick (``data/``). It
runs three ways, each in a fresh Python process into a fresh run directory:

- ``processes``: ``executor.backend: processes`` with ``study.workers: 1`` (in that process);
- ``ray1``: a ``ray.cluster_utils.Cluster`` of one node with 1 CPU;
- ``ray2``: a ``Cluster`` of two nodes (two raylets on this machine), 1 CPU each.

A run's wall time is ``study()`` from its call to its return (Ray's workers start, and the
driver joins the cluster, inside it; the cluster's own start is timed apart). Its CPU time is
that of the process and every process under it, read with psutil before the cluster shuts
down, so other work on the machine does not count; under Ray it misses the workers' time. The
metrics JSON and every file of the run directory are compared by sha256 across the three.
The trial-episode and held-out-episode costs come from the ``processes`` run, where every job
runs in the measuring process.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("LP_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data"
MODES = ("processes", "ray1", "ray2")
LABELS = {
    "processes": "processes, 1 worker",
    "ray1": "Ray, 1 node x 1 CPU",
    "ray2": "Ray, 2 nodes x 1 CPU",
}


def tree_cpu(seen: dict[int, float]) -> float:
    """CPU seconds of this process and its descendants alive now, folded into ``seen``
    (pid -> its latest reading), so a process that has exited keeps its last reading."""
    import psutil

    me = psutil.Process()
    for p in [me, *me.children(recursive=True)]:
        try:
            t = p.cpu_times()
            seen[p.pid] = t.user + t.system + (t.children_user + t.children_system)
        except psutil.Error:
            pass
    return sum(seen.values())


def render_snapshots(out: Path) -> None:
    """The stored views of params.yaml's world, rendered afresh (they are no git file)."""
    from homing.experiment.config import Params
    from homing.sim import snapshots
    from homing.sim.world import World

    params = Params.load(ROOT / "params.yaml")
    poses = snapshots.stored_view_poses(params.world, params.snapshots)
    snapshots.save(out, params.world, poses, snapshots.capture(World(params.world), poses))


def hashes(out: Path) -> dict[str, str]:
    return {
        p.relative_to(out).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(out.rglob("*"))
        if p.is_file()
    }


def write_params(args: argparse.Namespace, mode: str, path: Path) -> None:
    from homing.params import read_params

    data = read_params(ROOT / "params.yaml")
    data["study"] |= {
        "design": "bench",
        "designs": {
            "bench": {
                "variants": ["ours", "paper"],
                "seeds": list(range(100, 100 + args.seeds)),
                "episodes": args.episodes,
                "window": args.episodes,
                "heldout_starts": args.heldout_starts,
            }
        },
        "max_episode_steps": args.steps,
        "workers": 1 if mode == "processes" else 2,
    }
    data["evaluate"]["max_episode_steps"] = args.steps
    data["executor"] |= {"backend": "processes" if mode == "processes" else "ray"}
    path.write_text(json.dumps(data))  # JSON is YAML


def run_one(args: argparse.Namespace) -> None:
    """One way, in this process: the study into ``args.out``; its figures as JSON on stdout."""
    from homing.experiment.inputs import Inputs
    from homing.experiment.study import study
    from homing.files import write_json

    out = Path(args.out)
    params = out / "params.yaml"
    write_params(args, args.one, params)
    cluster, start = None, 0.0
    if args.one != "processes":
        from ray.cluster_utils import Cluster

        t = time.perf_counter()
        cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
        if args.one == "ray2":
            cluster.add_node(num_cpus=1)
        cluster.wait_for_nodes()
        start = time.perf_counter() - t
        data = json.loads(params.read_text())
        data["executor"]["address"] = cluster.address
        params.write_text(json.dumps(data))
    inputs = Inputs.load(params, Path(args.snapshots), DATA / "calibration" / "thresholds.json")
    seen: dict[int, float] = {}
    cpu0 = tree_cpu(seen)
    cost: dict[str, float] = {}
    t = time.perf_counter()
    result = study(inputs, DATA / "heldout" / "yardstick.json", out / "study", cost)
    wall = time.perf_counter() - t
    cpu = tree_cpu(seen) - cpu0
    if cluster is not None:
        cluster.shutdown()
    write_json(out / "study.json", result)
    figures = {"wall_s": wall, "cpu_s": cpu, "cluster_start_s": start, **cost}
    print("BENCH " + json.dumps(figures))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--steps", type=int, default=100, help="step limit per episode")
    parser.add_argument("--heldout-starts", type=int, default=2)
    parser.add_argument("--one", choices=MODES, help=argparse.SUPPRESS)
    parser.add_argument("--out", help=argparse.SUPPRESS)
    parser.add_argument("--snapshots", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        return run_one(args)

    tmp = Path(tempfile.mkdtemp(prefix="bench_study_"))
    render_snapshots(tmp / "snapshots")
    figures, files = {}, {}
    for mode in MODES:
        out = tmp / mode
        out.mkdir()
        argv = [sys.executable, __file__, "--one", mode, "--out", str(out)]
        argv += ["--snapshots", str(tmp / "snapshots")]
        argv += ["--seeds", str(args.seeds), "--episodes", str(args.episodes)]
        argv += ["--steps", str(args.steps), "--heldout-starts", str(args.heldout_starts)]
        proc = subprocess.run(argv, capture_output=True, text=True, cwd=ROOT)
        if proc.returncode != 0:
            sys.exit(f"bench_study: {mode} failed:\n{proc.stderr[-3000:]}")
        line = next(s for s in proc.stdout.splitlines() if s.startswith("BENCH "))
        figures[mode] = json.loads(line.removeprefix("BENCH "))
        files[mode] = (hashes(out / "study"), (out / "study.json").read_bytes())

    p = figures["processes"]
    print(
        f"study: 2 variants x {args.seeds} seeds x {args.episodes} episodes (<= {args.steps} "
        f"steps, {p['trial_steps']} in all), greedy from {args.heldout_starts} held-out starts "
        f"({p['heldout_episodes']} episodes, {p['heldout_steps']} steps)"
    )
    for mode, label in LABELS.items():
        f = figures[mode]
        extra = (
            f"  (cluster start {f['cluster_start_s']:.1f} s apart)" if mode != "processes" else ""
        )
        cpu = "CPU" if mode == "processes" else "CPU seen"  # Ray's workers' time escapes it
        print(f"  {label:<22} wall {f['wall_s']:7.1f} s   {cpu} {f['cpu_s']:7.1f} s{extra}")
    speedup = figures["ray1"]["wall_s"] / figures["ray2"]["wall_s"]
    print(f"  2 nodes over 1 node     {speedup:5.2f}x (wall)")
    ep = p["trial_cpu_s"] / p["trial_episodes"]
    st = p["trial_cpu_s"] / p["trial_steps"]
    print(f"  trial episode           {ep:6.2f} CPU s ({1000 * st:.2f} ms a step)")
    if p["heldout_episodes"]:
        ep = p["heldout_cpu_s"] / p["heldout_episodes"]
        st = p["heldout_cpu_s"] / p["heldout_steps"]
        print(f"  held-out episode        {ep:6.2f} CPU s ({1000 * st:.2f} ms a step)")
    same_json = len({files[m][1] for m in MODES}) == 1
    same_run = len({json.dumps(files[m][0]) for m in MODES}) == 1
    print(f"  same metrics JSON       {'yes' if same_json else 'NO'}   (sha256, across the three)")
    print(f"  same run directory      {'yes' if same_run else 'NO'}   (every file, sha256)")
    print("BENCH_FIGURES " + json.dumps(figures))
    import shutil

    shutil.rmtree(tmp)
    if not (same_json and same_run):
        sys.exit(1)


if __name__ == "__main__":
    main()
