"""Calibrate the JDM thresholds ψ and ψ′ from measured JDMs around home (paper Fig. 1).

The paper's ψ = 1.7 and ψ′ = 2 are on its own (unknown) image and histogram scale, so we
measure instead. From rendered views on a grid of poses over the whole arena, a dense grid
around each stored view, rays backing away from each stored view and a full turn on the spot
at each stored view:

- ψ (per termination rule) is ``psi_margin`` times the lowest value of the rule's statistic
  over all poses that are *far* from every stored view (farther than ``near_radius`` or
  ``near_heading_deg``): termination then fires only near a stored-view pose. The largest
  position and heading error among the poses that do terminate is the radius it implies.
- ψ′ is where JDM-bar stops falling towards home: along each backing-away ray, the largest
  distance up to which min_j JDM-bar rises monotonically (within ``monotone_tolerance``); ψ′ is
  the lowest JDM-bar reached there over the views. Below ψ′, approaching home lowers JDM-bar,
  so the shaping signals (eq. 11–12) point the right way.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import ConfigDict, Field, model_validator
from tqdm import tqdm

from homing.errors import ParamsError
from homing.params import Strict
from homing.sim.config import Pose2D, WorldConfig
from homing.sim.planner import clearance
from homing.sim.world import World
from homing.vision import HistogramBinner, jdm_bar, jdm_to_views

RULES = ("min_channel_view", "min_view_mean")
"""Termination statistics: section IV-E's min over (c, j) of JDM, Fig. 3's min_j JDM-bar."""


class CalibrateConfig(Strict):
    """Section ``calibrate`` of params.yaml (all ours: the paper sets ψ, ψ′ 'empirically')."""

    grid_spacing: Annotated[float, Field(gt=0)]
    grid_headings: Annotated[int, Field(ge=4)]
    local_radius: Annotated[float, Field(gt=0)]
    local_spacing: Annotated[float, Field(gt=0)]
    local_heading_deg: Annotated[float, Field(gt=0)]
    local_heading_step_deg: Annotated[float, Field(gt=0)]
    backoff_max: Annotated[float, Field(gt=0)]
    backoff_step: Annotated[float, Field(gt=0)]
    turn_step_deg: Annotated[float, Field(gt=0)]
    near_radius: Annotated[float, Field(gt=0)]
    near_heading_deg: Annotated[float, Field(gt=0)]
    psi_margin: Annotated[float, Field(gt=0, le=1)]
    monotone_tolerance: Annotated[float, Field(ge=0)]
    view_subsets: list[Annotated[list[Annotated[int, Field(ge=0)]], Field(min_length=1)]]
    """Subsets of the stored views (indices) a configuration may use instead of all of them
    (``termination.views``), each calibrated on its own: the paper's m = 3 inside our m = 7."""


class _Record(Strict):
    model_config = ConfigDict(strict=True, allow_inf_nan=False)


Count = Annotated[int, Field(ge=0)]
Measure = Annotated[float, Field(ge=0)]


class _RuleThreshold(_Record):
    psi: Measure
    far_min: Measure
    far_p01: Measure
    far_median: Measure
    poses_terminating: Count
    far_poses_terminating: Count
    implied_radius_m: Measure
    implied_heading_deg: Measure


class _PsiPrimeEvidence(_Record):
    monotone_reach_m: list[Measure]
    poses_below: Count
    poses_below_within_25cm: Count


class _Near(_Record):
    radius_m: Annotated[float, Field(gt=0)]
    heading_deg: Annotated[float, Field(gt=0)]


class Calibrated(_Record):
    """ψ per rule and ψ′ for one set of stored views (``choose_thresholds``)."""

    psi: dict[Literal["min_channel_view", "min_view_mean"], _RuleThreshold]
    psi_prime: Measure
    psi_prime_evidence: _PsiPrimeEvidence
    near: _Near
    poses_measured: Count

    @model_validator(mode="after")
    def _every_rule(self) -> Calibrated:
        if set(self.psi) != set(RULES):
            raise ValueError(f"psi: needs exactly the rules {list(RULES)}")
        return self


class ThresholdsFile(Calibrated):
    """The schema of ``thresholds.json``: all stored views, and each subset on its own."""

    subsets: dict[Annotated[str, Field(pattern=r"^[0-9]+(,[0-9]+)*$")], Calibrated]


def check_calibrated(thresholds: dict, cfg: CalibrateConfig, m: int, path: Path) -> None:
    """thresholds.json calibrated with these params' ``calibrate`` section for ``m`` stored
    views: else one line (damaged, or calibrated before params.yaml changed)."""
    from homing.files import damaged

    def wrong(what: str) -> None:
        raise damaged(path, f"{what}, unlike params.yaml's calibrate section", "calibrate")

    keys = [subset_key(sub) for sub in cfg.view_subsets]
    if list(thresholds["subsets"]) != keys:
        wrong(f"its subsets are {list(thresholds['subsets'])}")
    near = {"radius_m": cfg.near_radius, "heading_deg": cfg.near_heading_deg}
    for key, calibrated, n in [
        ("", thresholds, m),
        *(
            (f"subsets.{k} ", thresholds["subsets"][k], len(sub))
            for k, sub in zip(keys, cfg.view_subsets, strict=True)
        ),
    ]:
        if calibrated["near"] != near:
            wrong(f"its {key}near is {calibrated['near']}")
        if len(calibrated["psi_prime_evidence"]["monotone_reach_m"]) != n:
            wrong(f"its {key}psi_prime_evidence is not of {n} stored views")


def checked_subsets(subsets: list[list[int]], m: int) -> list[list[int]]:
    """``calibrate.view_subsets``, each checked against the m stored views there are."""
    for k, sub in enumerate(subsets):
        if max(sub) >= m or len(set(sub)) != len(sub):
            raise ParamsError(
                f"calibrate.view_subsets[{k}] = {sub}: needs distinct indices of the {m} "
                f"stored views (0..{m - 1}); change it or snapshots.m"
            )
    return subsets


def subset_key(views: list[int]) -> str:
    """The key of a stored-view subset in thresholds.json's ``subsets``: '1,3,5'."""
    return ",".join(str(j) for j in views)


@dataclass
class Measured:
    """Poses (N, 3) and their JDMs (N, m, |C|)."""

    poses: np.ndarray
    jdm: np.ndarray

    @property
    def min_channel_view(self) -> np.ndarray:
        return self.jdm.min(axis=(1, 2))

    @property
    def min_view_mean(self) -> np.ndarray:
        return jdm_bar(self.jdm).min(axis=1)

    def statistic(self, rule: str) -> np.ndarray:
        return getattr(self, rule)

    def of_views(self, views: list[int]) -> Measured:
        """The same poses measured against a subset of the stored views."""
        return Measured(self.poses, self.jdm[:, views])


def measure(
    world: World, binner: HistogramBinner, stored: np.ndarray, poses: Iterable, desc: str
) -> Measured:
    poses = np.asarray(list(poses), dtype=np.float64).reshape(-1, 3)
    out = np.empty((len(poses), stored.shape[0], stored.shape[1]))
    for i, (x, y, yaw) in enumerate(tqdm(poses, desc=desc, unit="view", leave=False)):
        world.place(x, y, yaw)
        out[i] = jdm_to_views(binner(world.render()), stored)
    return Measured(poses, out)


def view_errors(poses: np.ndarray, views: list[Pose2D]) -> tuple[np.ndarray, np.ndarray]:
    """Position and heading error (m, degrees) of each pose to its nearest stored view.

    'Nearest' is the view with the smallest position error plus heading error at 1 cm per 3°,
    so that a pose facing one view is compared with that view."""
    dpos = np.stack([np.hypot(poses[:, 0] - v.x, poses[:, 1] - v.y) for v in views], axis=1)
    dyaw = np.stack(
        [np.abs((poses[:, 2] - v.yaw + np.pi) % (2 * np.pi) - np.pi) for v in views], axis=1
    )
    best = np.argmin(dpos + np.degrees(dyaw) / 300.0, axis=1)
    rows = np.arange(len(poses))
    return dpos[rows, best], np.degrees(dyaw[rows, best])


def free(world: World, xy: np.ndarray) -> np.ndarray:
    return clearance(world.cfg, xy[:, 0], xy[:, 1]) >= world.cfg.robot.diameter / 2 + 1e-3


def arena_grid(world: World, cfg: CalibrateConfig) -> np.ndarray:
    sx, sy = world.cfg.arena.size
    xs = np.arange(cfg.grid_spacing / 2, sx, cfg.grid_spacing)
    ys = np.arange(cfg.grid_spacing / 2, sy, cfg.grid_spacing)
    xy = np.stack(np.meshgrid(xs, ys, indexing="ij"), -1).reshape(-1, 2)
    xy = xy[free(world, xy)]
    yaws = np.arange(cfg.grid_headings) * 2 * np.pi / cfg.grid_headings
    return np.array([(x, y, a) for x, y in xy for a in yaws])


def local_grid(world: World, views: list[Pose2D], cfg: CalibrateConfig) -> np.ndarray:
    r = np.arange(-cfg.local_radius, cfg.local_radius + 1e-9, cfg.local_spacing)
    offsets = np.stack(np.meshgrid(r, r, indexing="ij"), -1).reshape(-1, 2)
    offsets = offsets[np.hypot(offsets[:, 0], offsets[:, 1]) <= cfg.local_radius + 1e-9]
    h = cfg.local_heading_deg
    turns = np.radians(np.arange(-h, h + 1e-9, cfg.local_heading_step_deg))
    poses = []
    for v in views:
        xy = offsets + [v.x, v.y]
        xy = xy[free(world, xy)]
        poses += [(x, y, v.yaw + t) for x, y in xy for t in turns]
    return np.array(poses)


def backoff_rays(
    world: World, views: list[Pose2D], cfg: CalibrateConfig
) -> tuple[np.ndarray, np.ndarray]:
    """Poses backing away from each view along its ray, still facing home: (m, D, 3), distances."""
    d = np.arange(0.0, cfg.backoff_max + 1e-9, cfg.backoff_step)
    rays = np.array(
        [[(v.x - s * math.cos(v.yaw), v.y - s * math.sin(v.yaw), v.yaw) for s in d] for v in views]
    )
    return rays, d


def full_turns(views: list[Pose2D], cfg: CalibrateConfig) -> tuple[np.ndarray, np.ndarray]:
    """At each stored view, a full turn on the spot: (m, K, 3) poses and the turn angles (deg)."""
    angles = np.arange(-180.0, 180.0 + 1e-9, cfg.turn_step_deg)
    turns = np.array([[(v.x, v.y, v.yaw + math.radians(a)) for a in angles] for v in views])
    return turns, angles


def monotone_reach(profile: np.ndarray, tolerance: float) -> int:
    """Largest index k such that profile[:k+1] never falls by more than ``tolerance``."""
    running_max = np.maximum.accumulate(profile)
    broken = np.nonzero(profile < running_max - tolerance)[0]
    return int(broken[0] - 1) if broken.size else len(profile) - 1


def choose_thresholds(
    grid: Measured,
    local: Measured,
    rays: Measured,
    ray_shape: tuple[int, int],
    distances: np.ndarray,
    views: list[Pose2D],
    cfg: CalibrateConfig,
    rays_of: list[int] | None = None,
) -> dict:
    """ψ per rule and ψ′, with the evidence for each (see the module docstring).

    ``rays_of``: for a subset of the stored views, the rays (of ``ray_shape``) backing away
    from those views; the measures are then against the subset only."""
    everything = Measured(
        np.concatenate([grid.poses, local.poses]), np.concatenate([grid.jdm, local.jdm])
    )
    dpos, dyaw = view_errors(everything.poses, views)
    far = (dpos > cfg.near_radius) | (dyaw > cfg.near_heading_deg)
    psi = {}
    for rule in RULES:
        stat = everything.statistic(rule)
        value = cfg.psi_margin * float(stat[far].min())
        fires = stat < value
        psi[rule] = {
            "psi": value,
            "far_min": float(stat[far].min()),
            "far_p01": float(np.percentile(stat[far], 1)),
            "far_median": float(np.median(stat[far])),
            "poses_terminating": int(fires.sum()),
            "far_poses_terminating": int((fires & far).sum()),
            "implied_radius_m": float(dpos[fires].max()) if fires.any() else 0.0,
            "implied_heading_deg": float(dyaw[fires].max()) if fires.any() else 0.0,
        }
    profile = rays.min_view_mean.reshape(ray_shape)  # (m, D)
    if rays_of is not None:
        profile = profile[rays_of]
    reach = [monotone_reach(p, cfg.monotone_tolerance) for p in profile]
    psi_prime = float(min(p[k] for p, k in zip(profile, reach, strict=True)))
    below = everything.min_view_mean < psi_prime
    return {
        "psi": psi,
        "psi_prime": psi_prime,
        "psi_prime_evidence": {
            "monotone_reach_m": [float(distances[k]) for k in reach],
            "poses_below": int(below.sum()),
            "poses_below_within_25cm": int((below & (dpos <= 0.25)).sum()),
        },
        "near": {"radius_m": cfg.near_radius, "heading_deg": cfg.near_heading_deg},
        "poses_measured": int(len(everything.poses) + rays.poses.shape[0]),
    }


def calibrate(
    world_cfg: WorldConfig, bin_size: int, cfg: CalibrateConfig, snapshots: Path
) -> tuple[dict, dict[str, np.ndarray]]:
    """The calibrate stage: JDMs measured around home → (thresholds.json, jdm_map.npz arrays)."""
    from homing.sim import snapshots as snaps

    images, meta = snaps.load(snapshots)
    views = snaps.view_poses(meta["views"])
    world = World(world_cfg)
    binner = HistogramBinner(bin_size, images[0].shape)
    stored = np.stack([binner(img) for img in images])
    grid = measure(world, binner, stored, arena_grid(world, cfg), "arena grid")
    local = measure(world, binner, stored, local_grid(world, views, cfg), "near home")
    ray_poses, distances = backoff_rays(world, views, cfg)
    rays = measure(world, binner, stored, ray_poses.reshape(-1, 3), "back-off rays")
    turn_poses, angles = full_turns(views, cfg)
    turns = measure(world, binner, stored, turn_poses.reshape(-1, 3), "full turns")
    thresholds = choose_thresholds(grid, local, rays, ray_poses.shape[:2], distances, views, cfg)
    thresholds["subsets"] = {
        subset_key(sub): choose_thresholds(
            grid.of_views(sub),
            local.of_views(sub),
            rays.of_views(sub),
            ray_poses.shape[:2],
            distances,
            [views[j] for j in sub],
            cfg,
            rays_of=sub,
        )
        for sub in checked_subsets(cfg.view_subsets, len(views))
    }
    arrays = {
        "grid_poses": np.concatenate([grid.poses, local.poses]),
        "grid_jdm": np.concatenate([grid.jdm, local.jdm]),
        "ray_distances": distances,
        "ray_jdm": rays.jdm.reshape(*ray_poses.shape[:2], *rays.jdm.shape[1:]),
        "turn_angles": angles,
        "turn_jdm": turns.jdm.reshape(*turn_poses.shape[:2], *turns.jdm.shape[1:]),
    }
    return thresholds, arrays
