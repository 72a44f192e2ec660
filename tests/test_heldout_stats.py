"""The interval helper behind every multi-seed figure, and the JDM-bar descent's catchment."""

from __future__ import annotations

import math

import numpy as np

from homing.experiment.catchment import descent_catchment
from homing.experiment.stats import interval
from homing.sim.config import Pose2D


def test_the_interval_of_many_trials_is_the_normal_one():
    rng = np.random.default_rng(3)
    v = rng.normal(0.6, 0.1, size=400)
    e = interval(v, 0.95, 4000, seed=1)
    half = 1.96 * v.std(ddof=1) / math.sqrt(v.size)  # the standard error, not the spread
    assert math.isclose(e.mean, v.mean())
    assert math.isclose(e.high - e.low, 2 * half, rel_tol=0.15)
    assert e.low < v.mean() < e.high and e.n == 400


def test_eight_trials_one_of_which_failed():
    e = interval([1, 1, 1, 1, 1, 1, 1, 0], 0.95, 10_000, seed=0)
    assert e.mean == 0.875 and e.high == 1.0
    assert 0.4 <= e.low <= 0.75  # BCa: wider than the percentile interval's 0.625 here
    narrower = interval([1, 1, 1, 1, 1, 1, 1, 0], 0.5, 10_000, seed=0)
    assert narrower.low > e.low


def test_degenerate_and_missing_values():
    same = interval([0.5] * 8)
    assert (same.mean, same.low, same.high, same.n) == (0.5, 0.5, 0.5, 8)
    one = interval([0.3, math.nan, math.nan])
    assert (one.mean, one.low, one.high, one.n) == (0.3, None, None, 1)
    none = interval([math.nan])
    assert none.mean is None and none.n == 0
    assert interval([0.1, 0.9, 0.4], seed=2) == interval([0.1, 0.9, 0.4], seed=2)
    assert set(interval([0.1, 0.9]).as_dict()) == {"mean", "ci_low", "ci_high", "n"}


def _grid(world, spacing: float, headings: int):
    sx, sy = world.arena.size
    xs, ys = np.arange(spacing / 2, sx, spacing), np.arange(spacing / 2, sy, spacing)
    yaws = np.arange(headings) * 2 * math.pi / headings
    return np.array([(x, y, a) for x in xs for y in ys for a in yaws])


def test_descent_on_a_bowl_gets_home_from_everywhere_and_a_false_minimum_holds_some(params):
    world = params.world
    view = Pose2D(x=0.575, y=0.525, yaw_deg=0.0)
    poses = _grid(world, 0.05, 8)
    d = np.hypot(poses[:, 0] - view.x, poses[:, 1] - view.y)
    turn = np.abs((poses[:, 2] + math.pi) % (2 * math.pi) - math.pi)
    bowl = d + 0.05 * turn
    jdm = np.repeat(bowl[:, None, None], 3, axis=2)  # one view, three channels
    r = descent_catchment(world, [view], poses, jdm, 0.05, 8, 0.15, 30.0)
    assert r["share"] == 1.0 and r["local_minima_far"] == 0
    pit = np.hypot(poses[:, 0] - 0.175, poses[:, 1] - 0.175)
    trapped = np.minimum(bowl, 0.2 + 2 * pit)  # a second, shallower basin in the far corner
    r2 = descent_catchment(
        world, [view], poses, np.repeat(trapped[:, None, None], 3, 2), 0.05, 8, 0.15, 30.0
    )
    assert 0.5 < r2["share"] < 1.0 and r2["local_minima_far"] >= 1
    assert r2["poses"] == r["poses"] < len(poses)  # poses near the view are left out
