"""Turn validated params into the model's objects: vision front end, reward, learner."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

import numpy as np

from homing.errors import HomingError
from homing.experiment.calibrate import FeaturesConfig, subset_key
from homing.experiment.config import Variant
from homing.learner import SarsaConfig, SarsaLambda
from homing.sim.config import Pose2D, WorldConfig
from homing.vision import HomingReward, HomingVision, RewardConfig, VisionConfig

if TYPE_CHECKING:
    from homing.sim import HomingEnv

T = TypeVar("T")


def load_thresholds(path: str | Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise HomingError(f"{path}: no calibrated thresholds; run 'dvc repro calibrate' first")
    return json.loads(path.read_text())


def calibrated_for(v: Variant, calibrated: dict) -> dict:
    """The part of thresholds.json for the stored views a variant uses (all, or a subset)."""
    if v.termination.views is None:
        return calibrated
    key = subset_key(v.termination.views)
    subsets = calibrated.get("subsets", {})
    if key not in subsets:
        raise HomingError(
            f"termination.views {v.termination.views}: no thresholds calibrated for these "
            f"stored views; add {v.termination.views} to calibrate.view_subsets"
        )
    return subsets[key]


def thresholds_for(v: Variant, calibrated: dict) -> tuple[float, float]:
    """(ψ, ψ′) of a variant: the calibrated ψ of its termination rule and stored views, and ψ′."""
    calibrated = calibrated_for(v, calibrated)
    psi = float(calibrated["psi"][v.termination.rule]["psi"])
    if v.termination.psi_prime_from_psi is not None:
        psi_prime = v.termination.psi_prime_from_psi * psi
    else:
        psi_prime = float(calibrated["psi_prime"]) * v.reward.psi_prime_scale
    return psi, psi_prime


def used_views(v: Variant, per_view: list[T]) -> list[T]:
    """The entries (images, poses, ...) of the stored views a variant compares with:
    ``termination.views``, or all of them."""
    chosen = v.termination.views
    if chosen is None:
        return per_view
    if max(chosen) >= len(per_view):
        raise HomingError(
            f"termination.views {chosen}: there are only {len(per_view)} stored views "
            f"(indices 0..{len(per_view) - 1}); change it or snapshots.m"
        )
    return [per_view[j] for j in chosen]


def make_vision(
    images: list[np.ndarray], features: FeaturesConfig, v: Variant, psi: float
) -> HomingVision:
    cfg = VisionConfig(
        bin_size=features.bin_size,
        sigma_min=features.sigma_min,
        psi=psi,
        termination=v.termination.rule,
    )
    return HomingVision(images, cfg)


def make_reward(v: Variant, psi_prime: float) -> HomingReward:
    r = v.reward
    return HomingReward(
        RewardConfig(
            psi_prime=psi_prime,
            shaping=r.shaping,
            step_cost=r.step_cost,
            home_cost=r.home_cost,
            delta_weight=r.delta_weight,
            delta_cap=math.inf if r.delta_cap is None else r.delta_cap,
            position_weight=r.position_weight,
            position_cap=math.inf if r.position_cap is None else r.position_cap,
            jdm_floor=r.jdm_floor,
            punishment=r.punishment,
            potential=r.potential,
            potential_gamma=r.potential_gamma,
            potential_clip=math.inf if r.potential_clip is None else r.potential_clip,
            potential_log=r.potential_log,
            stall_cost=r.stall_cost,
            stall_tolerance=r.stall_tolerance,
        )
    )


def agent_config(v: Variant, n_features: int, episodes: int) -> SarsaConfig:
    a = v.agent
    return SarsaConfig(
        n_features=n_features,
        gamma=a.gamma,
        lam=a.lambda_,
        alpha_schedule=a.alpha_schedule,
        alpha0=a.alpha0,
        n0=a.n0,
        final_episode=episodes,
        policy=a.policy,
        temperature=a.temperature,
        epsilon_schedule=a.epsilon_schedule,
        epsilon0=a.epsilon0,
        epsilon_min=a.epsilon_min,
        epsilon_decay_fraction=a.epsilon_decay_fraction,
        schedule_clock=a.schedule_clock,
        traces=a.traces,
        update=a.update,
        theta_init=a.theta_init,
        centring=a.centring,
        pessimistic_init=a.pessimistic_init,
        bias_init=a.bias_init,
        weight_init=a.weight_init,
    )


def make_agent(v: Variant, n_features: int, episodes: int, seed: int) -> SarsaLambda:
    return SarsaLambda(agent_config(v, n_features, episodes), rng=np.random.default_rng(seed))


@dataclass
class Experiment:
    """A world with the JDM task plugged in, and a learner: what a trial or an evaluation runs."""

    world: WorldConfig
    views: list[Pose2D]
    vision: HomingVision
    agent: SarsaLambda
    env: HomingEnv
    arena: dict
    """Layout for the logs' maps: arena, objects, home, start, stored views, ψ and ψ′."""


def build_experiment(
    world: dict,
    variant: dict,
    features: dict,
    thresholds: dict,
    snapshots: str,
    episodes: int,
    seed: int,
    max_episode_steps: int | None,
    learn_sigma: bool,
) -> Experiment:
    """Everything from plain data (specs cross process boundaries as dicts)."""
    from homing.experiment.task import JDMTask
    from homing.sim import HomingEnv
    from homing.sim import snapshots as snaps
    from homing.sim.scene import layout

    w = WorldConfig.model_validate(world)
    if max_episode_steps:
        w = w.model_copy(update={"max_episode_steps": max_episode_steps})
    v = Variant.model_validate(variant)
    images, meta = snaps.load(Path(snapshots))
    images, views = used_views(v, images), used_views(v, snaps.view_poses(meta["views"]))
    psi, psi_prime = thresholds_for(v, thresholds)
    vision = make_vision(images, FeaturesConfig.model_validate(features), v, psi)
    agent = make_agent(v, vision.n_features, episodes, seed)
    env = HomingEnv(config=w, task=JDMTask(vision, make_reward(v, psi_prime), learn_sigma))
    arena = {
        **layout(w),
        "stored_views": [{"x": p.x, "y": p.y, "yaw": p.yaw} for p in views],
        "thresholds": {"psi": psi, "psi_prime": psi_prime},
    }
    return Experiment(w, views, vision, agent, env, arena)


def record_step(
    log,
    t: int,
    obs,
    info: dict,
    action: int,
    q,
    exploratory: bool,
    epsilon: float,
    alpha: float,
    terminated: bool,
    truncated: bool,
) -> None:
    """Write one env step (view, features, JDM, reward parts, Q, pose) to an episode log."""
    m = info["measures"]
    log.write_step(
        step=t,
        image=obs,
        phi=m.phi,
        action=action,
        reward=info["reward_parts"],
        jdm=m.jdm,
        jdm_mean=m.jdm_bar,
        q=q,
        epsilon=epsilon,
        alpha=alpha,
        exploratory=exploratory,
        pose=tuple(info["pose"]),
        terminated=terminated,
        truncated=truncated,
    )
