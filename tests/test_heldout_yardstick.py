"""The held-out yardstick: stratified starts away from home, its own seed, a catchment grid."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from homing.errors import HomingError
from homing.experiment import heldout
from homing.experiment.config import Params
from homing.params import read_params, validate
from homing.sim.planner import clearance
from homing.sim.snapshots import stored_view_poses
from tests.conftest import PARAMS_FILE

VIEWS = stored_view_poses(
    Params.load(PARAMS_FILE).world, Params.load(PARAMS_FILE).snapshots
)  # the stored views of the test params, as the snapshots stage places them


def no_planner(pose):
    return 10, 0.1  # every pose solvable: the stratification alone is under test


def with_changes(**sections) -> Params:
    data = read_params(PARAMS_FILE)
    for name, changes in sections.items():
        data[name] = {**data[name], **changes}
    return validate(Params, data, "")


def test_starts_are_stratified_over_the_free_floor_and_over_headings(params):
    p, world = params.heldout, params.world
    starts, _ = heldout.heldout_starts(world, VIEWS, p, no_planner)
    assert len(starts) == p.starts >= 100
    # Over headings: n/H per sector, each heading inside its sector.
    sectors = Counter(s["sector"] for s in starts)
    assert set(sectors.values()) == {p.starts // p.heading_strata}
    width = 2 * math.pi / p.heading_strata
    for s in starts:
        lo = -math.pi + s["sector"] * width
        assert lo <= s["pose"][2] < lo + width
    # Over the floor: each cell holds its share of the free area, to within one start.
    area = heldout.free_share(world, VIEWS, p)
    expected = area / area.sum() * p.starts
    got = np.zeros_like(area)
    for s in starts:
        i, j = s["cell"]
        got[j, i] += 1
        x, y, _ = s["pose"]
        assert i * p.cell_size <= x < (i + 1) * p.cell_size
        assert j * p.cell_size <= y < (j + 1) * p.cell_size
    assert np.all(np.abs(got - expected) < 1) and got.sum() == p.starts
    assert (got > 0).sum() >= 0.8 * (area > 0).sum()  # spread over most cells
    # A cell's starts face different ways.
    by_cell: dict = {}
    for s in starts:
        by_cell.setdefault(tuple(s["cell"]), []).append(s["sector"])
    assert all(len(set(v)) == min(len(v), p.heading_strata) for v in by_cell.values())


def test_no_start_is_near_home_or_against_an_obstacle(params):
    p, world = params.heldout, params.world
    starts, abductions = heldout.heldout_starts(world, VIEWS, p, no_planner)
    poses = np.array([s["pose"] for s in starts] + [a["pose"] for a in abductions])
    assert len(abductions) == p.abductions
    need = world.robot.diameter / 2 + p.start_clearance
    assert np.all(clearance(world, poses[:, 0], poses[:, 1]) >= need)
    for v in VIEWS:  # outside the success region whatever the heading
        assert np.all(np.hypot(poses[:, 0] - v.x, poses[:, 1] - v.y) > p.success_radius)


def test_the_starts_have_their_own_seed(params):
    def poses(par: Params):
        s, a = heldout.heldout_starts(par.world, VIEWS, par.heldout, no_planner)
        return [x["pose"] for x in s + a]

    base = poses(params)
    assert poses(params) == base  # deterministic
    other_training = with_changes(
        train={"seeds": [11, 12, 13]},
        evaluate={"seed": 5},
        agent={"gamma": 0.9},
        study={"seed": 7, "max_episode_steps": 50},
    )
    assert poses(other_training) == base
    assert poses(with_changes(heldout={"seed": 1})) != base


def test_a_start_the_planner_cannot_solve_is_drawn_again(params):
    tried = []

    def planner(pose):  # unsolvable: the lower half of every heading sector
        tried.append(pose)
        width = 2 * math.pi / params.heldout.heading_strata
        frac = ((pose[2] + math.pi) / width) % 1
        return (-1, math.nan) if frac < 0.5 else (12, 0.2)

    starts, _ = heldout.heldout_starts(params.world, VIEWS, params.heldout, planner)
    assert len(tried) > len(starts) + params.heldout.abductions  # some were drawn again
    width = 2 * math.pi / params.heldout.heading_strata
    assert all(((s["pose"][2] + math.pi) / width) % 1 >= 0.5 for s in starts)
    assert all(s["shortest_steps"] == 12 for s in starts)

    def never(pose):
        return -1, math.nan

    with pytest.raises(HomingError, match="heldout.cell_size"):
        heldout.heldout_starts(params.world, VIEWS, params.heldout, never)


def test_allocation_is_proportional_by_largest_remainders():
    counts = heldout.allocate(np.array([[0.5, 0.3], [0.2, 0.0]]), 7)
    assert counts.tolist() == [[4, 2], [1, 0]]  # quotas 3.5, 2.1, 1.4, 0: remainders .5, .4
    assert heldout.allocate(np.array([1.0, 1.0, 1.0]), 4).sum() == 4


def test_the_catchment_grid_is_centred_and_leaves_out_home_and_obstacles(params):
    p, world = params.heldout, params.world
    grid = np.array(heldout.catchment_grid(world, VIEWS, p))
    sx, sy = world.arena.size
    s = p.catchment_spacing
    for values, size in ((grid[:, 0], sx), (grid[:, 1], sy)):
        n = int(size / s)
        first = (size - (n - 1) * s) / 2  # centred: equal margins
        k = (np.unique(values) - first) / s
        assert np.allclose(k, np.round(k)) and k.min() >= 0 and k.max() <= n - 1
    assert len(grid) % p.catchment_headings == 0
    positions = grid[:: p.catchment_headings]
    assert np.allclose(
        np.sort(np.unique(grid[:, 2])),
        np.sort([math.atan2(math.sin(a), math.cos(a)) for a in np.arange(4) * math.pi / 2]),
    )
    for v in VIEWS:
        assert np.all(np.hypot(positions[:, 0] - v.x, positions[:, 1] - v.y) > p.success_radius)
    # 15 cm x 4 headings over the 1.15 x 1 m arena: 7 x 6 positions, less home and the objects.
    assert 100 <= len(grid) <= 7 * 6 * 4


def test_the_yardstick_with_the_planner_and_its_check_on_load(params, tmp_path):
    small = with_changes(heldout={"starts": 3, "abductions": 1, "catchment_spacing": 0.4})
    y = heldout.build(small.world, VIEWS, small.heldout)
    kinds = [s["kind"] for s in y["starts"]]
    assert kinds == ["training", "heldout", "heldout", "heldout", "abduction"]
    assert [s["index"] for s in y["starts"]] == list(range(5))
    assert y["starts"][0]["shortest_steps"] > 0 and y["starts"][-1]["displaced_to"] is not None
    assert all(s["shortest_steps"] > 0 and s["shortest_m"] > 0 for s in y["starts"])
    path = tmp_path / "yardstick.json"
    heldout.write(path, y)
    loaded = heldout.load(path, small.world, VIEWS, small.heldout)
    assert [s["pose"] for s in loaded["starts"]] == [list(s["pose"]) for s in y["starts"]]
    with pytest.raises(HomingError, match="dvc repro heldout"):
        heldout.load(path, small.world, VIEWS, params.heldout)
    with pytest.raises(HomingError, match="missing; run `dvc repro heldout`"):
        heldout.load(tmp_path / "none.json", small.world, VIEWS, small.heldout)


def test_the_yardstick_is_the_same_for_a_world_with_turns_on_the_spot(params):
    # The planner plans with the paper's three actions, so turns change no start and no path.
    speeds = params.world.actions.wheel_speeds
    turning = params.world.model_copy(
        update={
            "actions": params.world.actions.model_copy(
                update={"wheel_speeds": {**speeds, "Turn_Left": [-1.5, 1.5]}}
            )
        }
    )
    assert heldout.definition(turning, VIEWS, params.heldout) == heldout.definition(
        params.world, VIEWS, params.heldout
    )
    faster = params.world.model_copy(
        update={
            "actions": params.world.actions.model_copy(
                update={"wheel_speeds": {**speeds, "Go_Forward": [5.0, 5.0]}}
            )
        }
    )
    assert heldout.definition(faster, VIEWS, params.heldout) != heldout.definition(
        params.world, VIEWS, params.heldout
    )
