"""Per-step cost of the vision front end and the learner (µs per step), n = 3 · 86 · m at 160 × 120.

    .venv/bin/python benchmarks/bench_learner.py            # smooth random textures
    .venv/bin/python benchmarks/bench_learner.py --sim      # frames from homing.sim, if it runs

Frames are crops of one smooth random panorama (camera-like pans); the stored views are three
crops of it. Each part is timed over the same frame sequence; "total" is the whole per-step
pipeline (observe → reward → Sarsa(λ) step) as a training loop would call it.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from homing.learner import SarsaConfig, SarsaLambda
from homing.vision import FeaturesConfig, HomingReward, HomingVision, RewardConfig
from homing.vision.jdm import is_home, jdm_bar, jdm_to_views
from homing.vision.rbf import rbf_features


def smooth_panorama(rng: np.random.Generator, h: int, w: int, cell: int = 12) -> np.ndarray:
    """Bilinearly upsampled colour noise plus a little pixel noise: blobs like a textured wall."""
    gh, gw = h // cell + 2, w // cell + 2
    coarse = rng.random((gh, gw, 3))
    ys, xs = np.linspace(0, gh - 1.001, h), np.linspace(0, gw - 1.001, w)
    y0, x0 = ys.astype(int), xs.astype(int)
    fy, fx = (ys - y0)[:, None, None], (xs - x0)[None, :, None]
    top = coarse[y0][:, x0] * (1 - fx) + coarse[y0][:, x0 + 1] * fx
    bot = coarse[y0 + 1][:, x0] * (1 - fx) + coarse[y0 + 1][:, x0 + 1] * fx
    img = (top * (1 - fy) + bot * fy) * 230 + rng.normal(0, 4, (h, w, 3)) + 10
    return np.clip(img, 0, 255).astype(np.uint8)


def synthetic_frames(n: int, views: int = 3, seed: int = 0, h: int = 120, w: int = 160):
    rng = np.random.default_rng(seed)
    pano = smooth_panorama(rng, h, 6 * w)
    stored = [np.ascontiguousarray(pano[:, 2 * w + 20 * j : 3 * w + 20 * j]) for j in range(views)]
    offsets = np.clip(np.cumsum(rng.integers(-6, 7, n)) + 3 * w, 0, 5 * w)
    frames = [np.ascontiguousarray(pano[:, x : x + w]) for x in offsets]
    return stored, frames


def sim_frames(n: int, views: int = 3, seed: int = 0):
    """A random walk from the training start; the first frames stand in for stored views
    (only the cost is measured here, not the homing)."""
    from homing.sim.env import HomingEnv  # optional: only with --sim

    env = HomingEnv()
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    frames = [obs]
    for _ in range(n - 1):
        obs, *_ = env.step(int(rng.integers(3)))
        frames.append(obs)
    return frames[:views], frames


def per_step_us(fn, items) -> float:
    t0 = time.perf_counter()
    for it in items:
        fn(it)
    return (time.perf_counter() - t0) / len(items) * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=5, help="report the best of this many")
    parser.add_argument("--sim", action="store_true", help="render frames with homing.sim")
    parser.add_argument("--views", type=int, default=3, help="stored views m (n = 3 · 86 · m)")
    args = parser.parse_args()

    if args.sim:
        stored, frames = sim_frames(args.steps, args.views)
        source = "homing.sim frames"
    else:
        stored, frames = synthetic_frames(args.steps, args.views)
        source = "smooth random textures"
    features = FeaturesConfig(bin_size=3, sigma_min=1e-3)
    vision = HomingVision(stored, features, psi=-1.0, termination="min_channel_view")  # no stop
    for f in frames[:100]:  # a warm σ, as after a few episodes
        vision.observe(f)
    hists = [vision.binner(f) for f in frames]
    diffs = [h[None] - vision.stored for h in hists]
    measures = [vision.observe(f, update_sigma=False) for f in frames]

    def jdm_part(h):
        jvc = jdm_to_views(h, vision.stored)
        return jdm_bar(jvc), is_home(jvc, 0.035)

    def rbf_part(d):
        vision.sigma.update(d)
        return rbf_features(d, vision.sigma.sigma)

    reward_cfg = RewardConfig(jdm_floor=1e-3, punishment=-5.0)  # eq. 12 as written
    reward = HomingReward(reward_cfg, psi_prime=0.08)
    reward.reset(measures[0].jdm_bar)

    def learner_part(cfg: SarsaConfig):
        agent = SarsaLambda(cfg, rng=0)
        agent.begin_episode(measures[0].phi)
        return lambda m: agent.step(-1.0, m.phi, False)

    def full_step_fn():
        agent = SarsaLambda(SarsaConfig.paper(n_features=vision.n_features), rng=0)
        r = HomingReward(reward_cfg, psi_prime=0.08)
        m0 = vision.observe(frames[0])
        r.reset(m0.jdm_bar)
        agent.begin_episode(m0.phi)

        def step(frame):
            m = vision.observe(frame)
            parts = r.step(m.jdm_bar, m.home)
            agent.step(parts.total, m.phi, m.home)

        return step

    parts = {
        "histograms (3 x 86 bins)": lambda: per_step_us(vision.binner, frames),
        "RBF features + sigma (eq. 8, 19)": lambda: per_step_us(rbf_part, diffs),
        "JDM + JDM-bar + home test (eq. 9, 10)": lambda: per_step_us(jdm_part, hists),
        "reward (eq. 11, 12)": lambda: per_step_us(
            lambda m: reward.step(m.jdm_bar, False), measures
        ),
        "Sarsa(lambda) step, paper config": lambda: per_step_us(
            learner_part(SarsaConfig.paper(n_features=vision.n_features)), measures
        ),
        "Sarsa(lambda) step, centred with bias": lambda: per_step_us(
            learner_part(SarsaConfig.paper(n_features=vision.n_features, centring=True)), measures
        ),
        "TOTAL observe + reward + step (paper)": lambda: per_step_us(full_step_fn(), frames),
    }
    print(
        f"{source}: {len(frames)} frames of {frames[0].shape}, n = {vision.n_features}, "
        f"best of {args.repeats}"
    )
    for name, run in parts.items():
        best = min(run() for _ in range(args.repeats))
        print(f"  {name:<40s} {best:8.1f} us/step")


if __name__ == "__main__":
    main()
