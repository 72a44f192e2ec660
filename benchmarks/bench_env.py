"""Env steps per second at the default resolution, against bare SAPIEN physics + render.

    .venv/bin/python benchmarks/bench_env.py [--rounds N]

"bare" is what any SAPIEN program pays for one control period: the same number of PhysX
steps on the same scene, then one render and read-back of the camera picture. The env's
overhead is the ratio of the two (target: at most 1.2), taken round by round: env and bare
run the same 100 actions back to back, and the median of the rounds' ratios is reported.
"first picture" is the one-off cost of a process's first World (lavapipe builds the
renderer's shared resources) and of a later one, built after the first was dropped
(homing.sim.world keeps those resources for the process).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from homing.experiment.config import Params
from homing.sim import HomingEnv
from homing.sim.config import WorldConfig


def bare_step(env: HomingEnv) -> None:
    scene, cam = env.world.scene, env.world.robot.camera
    for _ in range(env.cfg.actions.substeps):
        scene.step()
    scene.update_render()
    cam.take_picture()
    cam.get_picture("Color")


def timed(fn, n: int) -> float:
    t0 = time.perf_counter()
    for i in range(n):
        fn(i)
    return (time.perf_counter() - t0) / n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=30)
    parser.add_argument("--params", default="params.yaml")
    args = parser.parse_args()

    cfg = Params.load(args.params).world
    firsts = []
    for _ in range(2):
        t0 = time.perf_counter()
        env = HomingEnv(config=cfg)
        env.reset(seed=0)
        firsts.append(time.perf_counter() - t0)
        del env
    env = HomingEnv(config=cfg)
    actions = np.random.default_rng(0).integers(0, 3, 100)
    env.reset(seed=0)
    for _ in range(20):  # warm up: shader compilation, texture upload
        env.step(2)

    def env_step(i: int) -> None:
        if i == 0:  # every round starts in the open, as training mostly runs
            env.reset(options={"pose": (0.3, 0.5, 0.0)})
        env.step(int(actions[i]))

    def bare(i: int) -> None:
        if i == 0:
            env.world.place(0.3, 0.5, 0.0)
        robot = env.world.robot
        robot.drive(*robot.speeds(*cfg.actions.wheels(int(actions[i]))))
        bare_step(env)

    # Short rounds, each of the env and then bare on the same 100 actions from the same pose:
    # a pair sees the same machine load, so the median of the pairs' ratios is the overhead
    # (this VM's speed drifts by 10-20 % within a minute, more than the overhead itself).
    t_env, t_bare = [], []
    for _ in range(args.rounds):
        t_env.append(timed(env_step, 100))
        t_bare.append(timed(bare, 100))
    e, b = min(t_env), min(t_bare)
    ratios = np.array(t_env) / np.array(t_bare)
    q25, ratio, q75 = np.percentile(ratios, [25, 50, 75])
    cam = cfg.camera
    print(f"env ({cam.width}x{cam.height}, {cfg.actions.substeps} physics steps per action)")
    print(f"  env.step            {e * 1e3:7.3f} ms  ({1 / e:6.1f} steps/s)")
    print(f"  bare physics+render {b * 1e3:7.3f} ms  ({1 / b:6.1f} steps/s)")
    print(f"  overhead ratio      {ratio:7.3f}  (target <= 1.2; the median of {args.rounds} paired")
    print(f"                               rounds' ratios, quartiles {q25:.3f}-{q75:.3f})")
    print(f"  first picture       {firsts[0]:7.2f} s   (a process's first World)")
    print(f"                      {firsts[1]:7.2f} s   (a later World of the same process)")
    env.close()
    print("render + read-back, same 40 poses, per world.camera.shader")
    for shader, ms in render_times(cfg).items():
        print(f"  {shader:<19} {ms:7.3f} ms")


def render_times(cfg: WorldConfig, n_poses: int = 40, repeats: int = 10) -> dict[str, float]:
    """Mean ``World.render`` time of each shader over the same random free poses."""
    from homing.sim.world import World

    rng = np.random.default_rng(1)
    poses = []
    while len(poses) < n_poses:
        x, y = rng.uniform(0.05, 1.1), rng.uniform(0.05, 0.95)
        if not cfg.pose_problem(x, y):
            poses.append((x, y, rng.uniform(-np.pi, np.pi)))
    times = {}
    for shader in ("default", "minimal", "minimal_one_pass"):
        camera = cfg.camera.model_copy(update={"shader": shader})
        world = World(cfg.model_copy(update={"camera": camera}))
        world.render()  # compiles the pack
        t = 0.0
        for pose in poses:
            world.place(*pose)
            t0 = time.perf_counter()
            for _ in range(repeats):
                world.render()
            t += time.perf_counter() - t0
        times[shader] = t / (n_poses * repeats) * 1e3
        del world
    return times


if __name__ == "__main__":
    main()
