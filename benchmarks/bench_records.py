"""Bytes and time per step of the episode logs, and the time to replay one in Rerun.

    .venv/bin/python benchmarks/bench_records.py [--steps 1000] [--source auto|sim|synthetic]

Frames come from the SAPIEN arena (``homing.sim``) along a random path when it is available
(``--source sim``), else from ``homing.records.synthetic`` (textured panorama crops); φ and
JDM come from ``homing.vision`` on those frames when available, else from the synthetic RBF.
Everything is computed before timing: the write figure is ``EpisodeWriter.write_step`` alone,
JPEG encoding included. Sizes are split by writing the same episode without images and
without φ and taking differences of the compressed file sizes.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from homing.records import EpisodeWriter, RunMeta, read_episode, synthetic
from homing.records.writer import StepRecord, encode_jpeg

PSI = 0.035
"""ψ of the JDM test in these frames (about the calibrated one; only the logs' size matters)."""


def sim_steps(n_steps: int, seed: int) -> tuple[list[StepRecord], dict, str]:
    """Real frames from the arena along a smooth random path; φ/JDM from homing.vision."""
    from homing.experiment.config import Params
    from homing.sim.env import HomingEnv
    from homing.sim.snapshots import capture, stored_view_poses
    from homing.vision import HomingVision

    params = Params.load()
    env = HomingEnv(config=params.world)
    cfg = env.cfg
    poses = stored_view_poses(cfg, params.snapshots)
    vision = HomingVision(capture(env.world, poses), params.features, PSI, "min_channel_view")
    rng = np.random.default_rng(seed)
    sx, sy = cfg.arena.size
    x, y, yaw = cfg.start.x, cfg.start.y, cfg.start.yaw
    steps, prev = [], None
    for t in range(n_steps):
        a = int(rng.integers(3))
        yaw += (0.25, -0.25, 0.0)[a]
        nx, ny = x + 0.015 * math.cos(yaw), y + 0.015 * math.sin(yaw)
        if cfg.pose_problem(nx, ny) or not (0.08 < nx < sx - 0.08 and 0.08 < ny < sy - 0.08):
            yaw += math.pi / 2  # turn away from walls and objects instead of pushing into them
        else:
            x, y = nx, ny
        img = env.place(x, y, yaw)
        vm = vision.observe(img)
        delta = 0.0 if prev is None else float(np.max(prev - vm.jdm_bar))
        prev = vm.jdm_bar
        steps.append(
            StepRecord(
                step=t,
                image=img,
                phi=vm.phi,
                action=a,
                reward={
                    "cost": -1.0,
                    "delta_jdm": delta,
                    "position": 0.0,
                    "punishment": 0.0,
                    "total": -1.0 + delta,
                },
                jdm=vm.jdm,
                jdm_mean=vm.jdm_bar,
                q=rng.normal(-1, 0.3, 3),
                epsilon=0.5,
                alpha=0.05,
                exploratory=bool(rng.random() < 0.5),
                pose=(x, y, yaw),
                truncated=t == n_steps - 1,
            )
        )
    home = cfg.home
    layout = {
        "arena": {"size": list(cfg.arena.size)},
        "objects": [{"name": n, "x": ox, "y": oy, "radius": r} for n, ox, oy, r in cfg.obstacles()],
        "home": {"x": home.x, "y": home.y, "yaw": home.yaw},
        "stored_views": [{"x": p.x, "y": p.y, "yaw": p.yaw} for p in poses],
        "thresholds": {"psi": PSI, "psi_prime": 0.05},
    }
    return steps, layout, "sim (SAPIEN arena frames, homing.vision φ)"


def get_steps(source: str, n_steps: int, seed: int) -> tuple[list[StepRecord], dict, str]:
    if source in ("auto", "sim"):
        try:
            return sim_steps(n_steps, seed)
        except Exception as err:  # the arena is being built concurrently; fall back, say so
            if source == "sim":
                raise
            print(f"(sim unavailable: {type(err).__name__}: {err}; using synthetic frames)")
    steps = list(synthetic.steps(n_steps, seed=seed))
    return steps, synthetic.ARENA_LAYOUT, "synthetic (textured panorama crops, synthetic RBF φ)"


def write(path: Path, steps: list[StepRecord], meta: RunMeta, **opts) -> tuple[float, int]:
    """Write an episode; returns (µs per write_step, file bytes)."""
    dt = np.zeros(len(steps))
    with EpisodeWriter(path, meta, trial=0, episode=0, overwrite=True, **opts) as w:
        for i, s in enumerate(steps):
            t0 = time.perf_counter()
            w.write_step(s)
            dt[i] = time.perf_counter() - t0
    # The mean carries the zstd cost of each closed chunk (paid by the step that closes it).
    return float(dt.mean() * 1e6), path.stat().st_size


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--source", choices=["auto", "sim", "synthetic"], default="auto")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--qualities", type=int, nargs="+", default=[60, 75, 85, 95])
    args = ap.parse_args()

    steps, layout, label = get_steps(args.source, args.steps, args.seed)
    gc.collect()  # drop the simulator before timing anything
    n = steps[0].phi.size
    phi = np.stack([s.phi for s in steps])
    print(f"source: {label}; {len(steps)} steps, image {steps[0].image.shape}, n = {n}")
    print(
        f"φ: min {phi.min():.3g}, median {np.median(phi):.3g}, "
        f"share > 0.9: {(phi > 0.9).mean():.0%}, share > 0.99: {(phi > 0.99).mean():.0%}"
    )
    meta = RunMeta(params={"bench": True, "steps": args.steps}, seed=args.seed, arena=layout)
    no_img = [dataclasses.replace(s, image=None) for s in steps]
    bare = [dataclasses.replace(s, image=None, phi=np.zeros(0, np.float32)) for s in steps]

    t0 = time.perf_counter()
    for s in steps:
        encode_jpeg(s.image, 75)
    jpeg_us = (time.perf_counter() - t0) / len(steps) * 1e6

    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        _, rest = write(d / "bare.mcap", bare, meta)
        print(
            f"\nJPEG encode alone (q75): {jpeg_us:.0f} µs/step; all figures per step, "
            f"mean over {len(steps)} steps"
        )
        print(
            f"{'phi dtype':>9} {'jpeg q':>6} | {'total B':>8} {'image B':>8} {'phi B':>6} "
            f"{'rest B':>6} | {'write µs':>8}"
        )
        for dtype in ("float32", "float16"):
            _, nophi = write(d / "noimg.mcap", no_img, meta, phi_dtype=dtype)
            for q in args.qualities:
                us, total = write(d / "full.mcap", steps, meta, phi_dtype=dtype, jpeg_quality=q)
                t = len(steps)
                print(
                    f"{dtype:>9} {q:>6} | {total / t:8.0f} {(total - nophi) / t:8.0f} "
                    f"{(nophi - rest) / t:6.0f} {rest / t:6.0f} | {us:8.0f}"
                )

        # The defaults, end to end: write, read back, replay to .rrd.
        path = d / "default.mcap"
        runs = [write(path, steps, meta)[0] for _ in range(3)]
        us, total = min(runs), path.stat().st_size
        t0 = time.perf_counter()
        ep = read_episode(path)
        read_s = time.perf_counter() - t0
        err = np.abs(ep.phi - phi.astype(np.float32)).max()
        from homing.records.replay import replay

        t0 = time.perf_counter()
        ep = read_episode(path, jpeg=True)
        replay(ep, save=d / "default.rrd")  # returns the recording already flushed
        replay_s = time.perf_counter() - t0
        rrd = (d / "default.rrd").stat().st_size
        print(
            f"\ndefaults: {total / len(steps):.0f} B/step, write {us:.0f} µs/step (best of "
            f"3 runs: {', '.join(f'{r:.0f}' for r in runs)}), max |φ error| {err:.2g}"
        )
        print(f"read_episode (no images): {read_s * 1e3:.0f} ms for {len(steps)} steps")
        print(
            f"replay to .rrd (read with JPEG bytes + send_columns + save): {replay_s:.2f} s, "
            f".rrd {rrd / 1e6:.1f} MB"
        )


if __name__ == "__main__":
    main()
