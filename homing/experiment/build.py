"""Turn validated params into the model's objects: vision front end, reward, learner."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from homing.errors import HomingError
from homing.experiment.calibrate import FeaturesConfig
from homing.experiment.config import Variant
from homing.learner import SarsaConfig, SarsaLambda
from homing.vision import HomingReward, HomingVision, RewardConfig, VisionConfig


def load_thresholds(path: str | Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise HomingError(f"{path}: no calibrated thresholds; run 'dvc repro calibrate' first")
    return json.loads(path.read_text())


def thresholds_for(v: Variant, calibrated: dict) -> tuple[float, float]:
    """(ψ, ψ′) of a variant: the calibrated ψ of its termination rule, and ψ′."""
    psi = float(calibrated["psi"][v.termination.rule]["psi"])
    if v.termination.psi_prime_from_psi is not None:
        psi_prime = v.termination.psi_prime_from_psi * psi
    else:
        psi_prime = float(calibrated["psi_prime"]) * v.reward.psi_prime_scale
    return psi, psi_prime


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
