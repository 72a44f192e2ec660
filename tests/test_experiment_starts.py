"""Training starts: the paper's fixed start, or draws that cover the free arena."""

from __future__ import annotations

import math

import numpy as np
import pytest

from homing.experiment.starts import StartSampler
from homing.sim.planner import clearance, near_any
from homing.sim.snapshots import stored_view_poses

NEAR = (0.15, 30.0)


def sampler(params, rule: str, seed: int = 0, **changes) -> StartSampler:
    cfg = params.starts.model_copy(update={"rule": rule, **changes})
    views = stored_view_poses(params.world, params.snapshots)
    return StartSampler(cfg, params.world, views, NEAR, seed)


def test_fixed_is_the_training_start_every_episode(params):
    s = sampler(params, "fixed")
    start = params.world.start
    assert {s.pose(e, e) for e in range(20)} == {(start.x, start.y, start.yaw)}


def test_exploring_starts_are_free_outside_the_termination_region_and_reproducible(params):
    s = sampler(params, "exploring")
    poses = np.array([s.pose(e, 0) for e in range(200)])
    x, y, yaw = poses.T
    need = params.world.robot.diameter / 2 + params.starts.clearance
    assert (clearance(params.world, x, y) >= need).all()
    assert not near_any(s.views, x, y, yaw, NEAR[0], math.radians(NEAR[1])).any()
    # they cover the arena: every quarter of it holds starts, and headings spread
    sx, sy = params.world.arena.size
    quarters = {(int(2 * a / sx), int(2 * b / sy)) for a, b in zip(x, y, strict=True)}
    assert quarters == {(0, 0), (0, 1), (1, 0), (1, 1)}
    assert np.ptp(yaw) > 5.0
    # the same (seed, episode) draws the same pose whatever came before (resume)
    assert sampler(params, "exploring").pose(137, 0) == s.pose(137, 0)
    assert sampler(params, "exploring", seed=1).pose(137, 0) != s.pose(137, 0)


def test_the_curriculum_moves_out_as_the_trial_gets_home(params):
    s = sampler(params, "curriculum", radius0=0.2, growth=0.05)
    home = params.world.home

    def farthest(arrivals: int) -> float:
        return max(
            math.hypot(p[0] - home.x, p[1] - home.y)
            for p in (s.pose(e, arrivals) for e in range(100))
        )

    assert farthest(0) <= 0.2
    assert 0.2 < farthest(10) <= 0.7


@pytest.mark.parametrize("p_fixed", [0.0, 0.3, 1.0])
def test_a_mixture_takes_the_training_start_with_its_probability(params, p_fixed):
    s = sampler(params, "mixture", p_fixed=p_fixed)
    share = np.mean([s.pose(e, 0) == s.fixed for e in range(400)])
    assert share == pytest.approx(p_fixed, abs=0.07)
