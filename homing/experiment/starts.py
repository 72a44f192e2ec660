"""Where a training episode begins: the paper's one training start, or starts that cover the
arena (exploring starts, a curriculum outward from home, or a mixture of both).

Each episode's start is drawn from its own seeded stream, ``(trial seed, episode)``, so a
resumed trial draws the same starts as an uninterrupted one without any state to save.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from homing.params import Strict
from homing.sim.config import Pose2D, WorldConfig

Pose = tuple[float, float, float]
START_STREAM = 17
"""Second word of the start stream's seed, so it never coincides with the learner's stream."""
VALIDATION_STREAM = 23
"""Second word of the validation starts' seed (homing/experiment/keep.py)."""


class StartsConfig(Strict):
    """Section ``starts``: the start rule of a training episode (section V: always the same)."""

    rule: Literal["fixed", "exploring", "curriculum", "mixture"] = "fixed"
    """'fixed': world.start (the paper). 'exploring': a random free pose, any heading.
    'curriculum': a random free pose within ``radius0 + growth × arrivals`` of home, so the
    trial starts near home and moves out as it gets home. 'mixture': world.start with
    probability ``p_fixed``, an exploring start otherwise."""
    p_fixed: Annotated[float, Field(ge=0, le=1)]
    """'mixture': the probability of the training start."""
    radius0: Annotated[float, Field(gt=0)]
    """'curriculum': the first episodes start within this many metres of home."""
    growth: Annotated[float, Field(ge=0)]
    """'curriculum': metres added to the radius for each episode that got home."""
    clearance: Annotated[float, Field(ge=0)]
    """Room between a start's robot footprint and any wall or object."""


class StartSampler:
    """Draws each episode's start; poses inside the termination region are never drawn (an
    episode that starts there would end at once)."""

    def __init__(
        self,
        cfg: StartsConfig,
        world: WorldConfig,
        views: list[Pose2D],
        near: tuple[float, float],
        seed: int,
    ):
        self.cfg, self.world, self.views, self.seed = cfg, world, views, seed
        self.near_radius, self.near_heading = near[0], math.radians(near[1])
        s = world.start
        self.fixed: Pose = (s.x, s.y, s.yaw)

    def pose(self, episode: int, arrivals: int) -> Pose:
        c = self.cfg
        if c.rule == "fixed":
            return self.fixed
        rng = np.random.default_rng([self.seed, START_STREAM, episode])
        if c.rule == "mixture" and rng.random() < c.p_fixed:
            return self.fixed
        radius = c.radius0 + c.growth * arrivals if c.rule == "curriculum" else math.inf
        return self._free_pose(rng, radius)

    def validation_poses(self, n: int, seed: int) -> list[Pose]:
        """``n`` free poses away from home, as exploring starts are drawn, from their own
        stream ``(seed, VALIDATION_STREAM)``: the same for every trial of a run."""
        rng = np.random.default_rng([seed, VALIDATION_STREAM])
        return [self._free_pose(rng, math.inf) for _ in range(n)]

    def _free_pose(self, rng: np.random.Generator, radius: float) -> Pose:
        from homing.sim.planner import clearance, near_any

        sx, sy = self.world.arena.size
        home = self.world.home
        need = self.world.robot.diameter / 2 + self.cfg.clearance
        for _ in range(100):  # vectorised batches of candidates; nearly always the first
            x, y = rng.uniform(0, sx, 256), rng.uniform(0, sy, 256)
            yaw = rng.uniform(-math.pi, math.pi, 256)
            ok = clearance(self.world, x, y) >= need
            ok &= np.hypot(x - home.x, y - home.y) <= radius
            ok &= ~near_any(self.views, x, y, yaw, self.near_radius, self.near_heading)
            if ok.any():
                i = int(np.argmax(ok))
                return (float(x[i]), float(y[i]), float(yaw[i]))
        return self.fixed  # a radius too small to hold a free pose: the training start
