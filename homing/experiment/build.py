"""Turn validated sections into the model's objects: vision front end, reward, learner, env."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from homing.errors import HomingError
from homing.experiment.calibrate import ThresholdsFile, subset_key
from homing.experiment.config import Variant
from homing.files import read_json
from homing.learner import SarsaLambda
from homing.sim.config import Pose2D, WorldConfig
from homing.vision import HomingReward, HomingVision

if TYPE_CHECKING:
    import gymnasium as gym

T = TypeVar("T")


def load_thresholds(path: str | Path) -> dict:
    """thresholds.json as calibrate wrote it, checked (one line if missing or damaged)."""
    path = Path(path)
    if not path.is_file():
        raise HomingError(f"{path}: no calibrated thresholds; run `dvc repro calibrate` first")
    return read_json(path, "calibrate", ThresholdsFile)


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


@dataclass
class Experiment:
    """A world with the JDM task plugged in, and a learner: what a trial or an evaluation runs."""

    world: WorldConfig
    views: list[Pose2D]
    vision: HomingVision
    agent: SarsaLambda
    env: gym.Env
    """The registered env, its time limit at ``world.max_episode_steps``."""
    arena: dict[str, Any]
    """Layout for the logs' maps: arena, objects, home, start, stored views, ψ and ψ′."""


def build_experiment(
    world: WorldConfig,
    variant: Variant,
    thresholds: tuple[float, float],
    snapshots: Path,
    episodes: int,
    seed: int,
    learn_sigma: bool,
) -> Experiment:
    """Everything one trial or evaluation runs, from its typed spec; its world has the
    variant's actions (``Variant.actions``)."""
    from homing.experiment.task import JDMTask
    from homing.sim import make_env
    from homing.sim import snapshots as snaps
    from homing.sim.scene import layout

    world = world.model_copy(update={"actions": world.actions.only(variant.actions)})
    images, meta = snaps.load(snapshots)
    images, views = (
        used_views(variant, images),
        used_views(variant, snaps.view_poses(meta["views"])),
    )
    psi, psi_prime = thresholds
    vision = HomingVision(images, variant.features, psi, variant.termination.rule)
    agent = SarsaLambda(
        variant.agent.sized(vision.n_features, episodes, len(world.actions.names)),
        rng=np.random.default_rng(seed),
    )
    task = JDMTask(vision, HomingReward(variant.reward, psi_prime), learn_sigma)
    env = make_env(world, task)
    arena = {
        **layout(world),
        "stored_views": [{"x": p.x, "y": p.y, "yaw": p.yaw} for p in views],
        "thresholds": {"psi": psi, "psi_prime": psi_prime},
    }
    return Experiment(world, views, vision, agent, env, arena)
