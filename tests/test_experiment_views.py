"""Stored-view subsets: a configuration may compare with some of the stored views only (the
paper's m = 3 inside our m = 7), with thresholds calibrated for that subset."""

from __future__ import annotations

import numpy as np
import pytest

from homing.errors import HomingError, ParamsError
from homing.experiment import calibrate as cal
from homing.experiment.build import thresholds_for, used_views
from homing.sim.config import Pose2D


def test_the_paper_uses_the_three_views_of_section_v_and_ours_all(params):
    assert params.variant("ours").termination.views is None
    paper = params.variant("paper").termination.views
    angles = params.snapshots.angles_deg
    assert [angles[j] for j in paper] == [-30.0, 0.0, 30.0]
    assert paper in params.calibrate.view_subsets


def test_a_subset_takes_its_own_thresholds_and_an_uncalibrated_one_is_a_clear_error(params):
    calibrated = {
        "psi": {"min_view_mean": {"psi": 0.010}},
        "psi_prime": 0.08,
        "subsets": {"1,3,5": {"psi": {"min_view_mean": {"psi": 0.012}}, "psi_prime": 0.07}},
    }
    assert thresholds_for(params.variant("ours"), calibrated) == (0.010, 0.08)
    assert thresholds_for(params.variant("m_3"), calibrated) == (0.012, 0.07)
    del calibrated["subsets"]
    with pytest.raises(HomingError, match=r"calibrate.view_subsets"):
        thresholds_for(params.variant("m_3"), calibrated)


def test_used_views_picks_the_subset_and_names_an_index_out_of_range(params):
    v = params.variant("m_3")
    poses = [Pose2D(x=0.1 * j, y=0.0, yaw_deg=0.0) for j in range(7)]
    images, views = used_views(v, list("abcdefg")), used_views(v, poses)
    assert images == ["b", "d", "f"] and [p.x for p in views] == pytest.approx([0.1, 0.3, 0.5])
    with pytest.raises(HomingError, match=r"termination.views .* only 3 stored views"):
        used_views(v, poses[:3])
    with pytest.raises(ParamsError, match=r"calibrate.view_subsets\[0\]"):
        cal.checked_subsets([[0, 5]], 5)


def test_subset_thresholds_equal_a_calibration_with_those_views_alone(params):
    rng = np.random.default_rng(0)
    m, d = 3, 6
    views = [Pose2D(x=0.5 + 0.1 * j, y=0.5, yaw_deg=90.0) for j in range(m)]
    cfg = params.calibrate

    def measured(poses: np.ndarray) -> cal.Measured:
        return cal.Measured(poses, rng.uniform(0.01, 0.5, (len(poses), m, 3)))

    grid = measured(np.column_stack([rng.uniform(0, 1, (40, 2)), rng.uniform(-3, 3, 40)]))
    local = measured(np.array([[v.x, v.y, v.yaw] for v in views]))
    rays = measured(np.zeros((m * d, 3)))
    distances = np.arange(d) * 0.05
    sub = [0, 2]
    via_subset = cal.choose_thresholds(
        grid.of_views(sub),
        local.of_views(sub),
        rays.of_views(sub),
        (m, d),
        distances,
        [views[j] for j in sub],
        cfg,
        rays_of=sub,
    )
    # The same measures with only views 0 and 2 ever stored (their rays alone).
    only = np.concatenate([np.arange(d), 2 * d + np.arange(d)])
    alone = cal.choose_thresholds(
        cal.Measured(grid.poses, grid.jdm[:, sub]),
        cal.Measured(local.poses, local.jdm[:, sub]),
        cal.Measured(rays.poses[only], rays.jdm[only][:, sub]),
        (2, d),
        distances,
        [views[0], views[2]],
        cfg,
    )
    assert via_subset["psi"] == alone["psi"]
    assert via_subset["psi_prime"] == alone["psi_prime"]
