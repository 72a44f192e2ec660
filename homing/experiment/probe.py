"""``homing probe RUN_DIR --trial K --pose X Y YAW_DEG``: one episode of a trained learner
from a pose you name, logged to MCAP and shown in Rerun (or saved as .rrd).

For looking at the catchment map's weak cells by eye: the learner is rebuilt from the trial's
checkpoint exactly as the evaluate stage builds it, and acts without learning.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from homing.experiment.config import Params
    from homing.experiment.evaluate import Outcome, TrainedRun


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "probe",
        help="run a trained learner from a pose and replay the episode in Rerun",
        description="Run one episode of a trained trial from a pose you name (no learning), "
        "log it to MCAP and replay it in Rerun: a native viewer, a saved .rrd, or a local "
        "web viewer.",
    )
    p.add_argument("run", type=Path, metavar="RUN_DIR", help="a trained run, e.g. data/train")
    p.add_argument("--trial", type=int, required=True, help="trial number")
    p.add_argument(
        "--pose",
        type=float,
        nargs=3,
        required=True,
        metavar=("X", "Y", "YAW_DEG"),
        help="start pose: metres, metres, degrees (0 = +x, counter-clockwise)",
    )
    p.add_argument("--policy", choices=("greedy", "final"), default="greedy")
    out = p.add_mutually_exclusive_group()
    out.add_argument("--save", type=Path, metavar="OUT.rrd", help="write a recording, no viewer")
    out.add_argument(
        "--spawn", action="store_true", help="open the native viewer (the default; needs a display)"
    )
    out.add_argument("--serve", action="store_true", help="serve a web viewer on this machine")
    p.add_argument("--web-port", type=int, help="web viewer port for --serve (replay's default)")
    p.add_argument(
        "--log", type=Path, metavar="DIR", help="where the MCAP log goes (default: a temp dir)"
    )
    p.add_argument("--params", type=Path, default=Path("params.yaml"))
    p.add_argument("--snapshots", type=Path, default=Path("data/snapshots"))
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from homing.errors import HomingError
    from homing.experiment.config import Params
    from homing.experiment.evaluate import at_home, trained_run
    from homing.records import cli_replay
    from homing.sim.snapshots import load, view_poses

    x0, y0, yaw_deg = args.pose
    params = Params.load(args.params)  # before anything is built or written
    world, h = params.world, params.heldout
    problem = world.pose_problem(x0, y0)
    if problem:
        raise HomingError(f"--pose: {problem}; choose a pose on the free floor")
    replay_args = _replay_args(args)  # the viewer options refused now, not after the episode
    trained = trained_run(args.run, params)
    if args.trial not in trained.trials:
        raise HomingError(
            f"--trial {args.trial}: {args.run} has trials {trained.trials[0]}..{trained.trials[-1]}"
        )
    _, meta = load(args.snapshots)
    views = view_poses(meta["views"])
    pose = (x0, y0, math.radians(yaw_deg))
    outcome, path = probe(params, args.snapshots, trained, args.trial, pose, args.policy, args.log)
    home = at_home(views, outcome.poses[-1], h.success_radius, h.success_heading_deg)
    near = min(math.hypot(outcome.poses[-1][0] - v.x, outcome.poses[-1][1] - v.y) for v in views)
    where = f"{near:.2f} m from the nearest stored view"
    if outcome.terminated and home:
        said = f"home in {outcome.steps} steps"
    elif outcome.terminated:
        said = f"false termination after {outcome.steps} steps, {where}"
    else:
        said = f"not home after {outcome.steps} steps (the limit), {where}"
    start_home = at_home(views, pose, h.success_radius, h.success_heading_deg)
    print(
        f"probe: trial {args.trial}, {args.policy} policy from "
        f"({x0:.3f}, {y0:.3f}, {yaw_deg:.0f}°): "
        f"{said}{' (the start is inside the success region)' if start_home else ''}; log {path}",
        file=sys.stderr,
    )
    replay_args.path = path
    return cli_replay.run(replay_args)  # the episode as `homing replay MCAP` shows it


def _replay_args(args: argparse.Namespace) -> argparse.Namespace:
    """``homing replay`` options for the probe's viewer choice, checked (display, ports, the
    --save path) before anything runs."""
    from homing.cli import build_parser
    from homing.records.cli_replay import check_args

    argv = ["replay", "PROBE.mcap"]
    if args.save is not None:
        argv += ["--save", str(args.save)]
    elif args.serve:
        argv += ["--serve"] + (["--web-port", str(args.web_port)] if args.web_port else [])
    replay = build_parser().parse_args(argv)
    check_args(replay)
    return replay


def probe(
    params: Params,
    snapshots: Path,
    trained: TrainedRun,
    trial: int,
    pose: tuple[float, float, float],
    policy: str,
    log_dir: Path | None,
) -> tuple[Outcome, Path]:
    """One logged episode of ``trained``'s trial from ``pose``; (Outcome, the MCAP file)."""
    import numpy as np

    from homing.experiment.build import build_experiment
    from homing.experiment.evaluate import checkpoint_path, learner_policy, run_episode
    from homing.experiment.train import load_policy
    from homing.records import RunMeta, RunRecorder, episode_path

    p = params.evaluate
    world = params.world.model_copy(update={"max_episode_steps": p.max_episode_steps})
    x = build_experiment(
        world,
        trained.variant,
        trained.thresholds,
        snapshots,
        trained.episodes,
        0,
        learn_sigma=False,
    )
    load_policy(checkpoint_path(trained.path, trial), x.agent, x.vision)
    root = log_dir or Path(tempfile.mkdtemp(prefix="homing-probe-"))
    recorded = {
        "run": {"name": trained.name, "fingerprint": trained.fingerprint},
        "probe": {"trial": trial, "pose": list(pose), "policy": policy},
        "variant": trained.variant.recorded(),
        "evaluate": p.model_dump(),
    }
    arena = {**x.arena, "start": {"x": pose[0], "y": pose[1], "yaw": pose[2]}}
    meta = RunMeta(
        recorded, p.seed, arena, x.world.actions.names, step_period=x.world.actions.control_period
    )
    rng = np.random.default_rng([p.seed, trial])
    with RunRecorder(root, meta, **params.train.log.model_dump()).episode(trial, 0) as log:
        chosen = learner_policy(policy, x.agent, x.agent.episode_epsilon, rng)
        outcome = run_episode(x, pose, chosen, log=log)
    x.env.close()
    return outcome, episode_path(root, trial, 0)
