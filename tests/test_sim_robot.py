"""The Khepera's motion in PhysX: actions move it as the kinematics say; obstacles stop it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from homing.actions import ACTIONS
from homing.errors import SimError
from homing.params import validate
from homing.sim import HomingEnv
from homing.sim.config import WorldConfig
from tests.conftest import world_params

GO, LEFT, RIGHT = (
    ACTIONS.index("Go_Forward"),
    ACTIONS.index("Left_Forward"),
    ACTIONS.index("Right_Forward"),
)


def expected_motion(cfg, action: int) -> tuple[float, float]:
    """(distance, turn) of one control period from differential-drive kinematics."""
    left, right = cfg.actions.wheels(action)
    r, axle, t = cfg.robot.wheel_radius, cfg.robot.axle, cfg.actions.control_period
    return r * (left + right) / 2 * t, r * (right - left) / axle * t


def test_go_forward_moves_the_expected_distance(env, world_cfg):
    env.reset(options={"pose": (0.4, 0.5, 0.3)})
    _, _, _, _, info = env.step(GO)
    distance, turn = expected_motion(world_cfg, GO)
    assert turn == 0
    assert info["moved"] == pytest.approx(distance, rel=0.02)
    x, y, yaw = info["pose"]
    assert yaw == pytest.approx(0.3, abs=1e-4)
    assert math.atan2(y - 0.5, x - 0.4) == pytest.approx(0.3, abs=1e-3)


@pytest.mark.parametrize("action", [LEFT, RIGHT])
def test_turning_actions_turn_and_change_the_image(env, world_cfg, action):
    before, _ = env.reset(options={"pose": (0.5, 0.5, 0.0)})
    after, _, _, _, info = env.step(action)
    _, turn = expected_motion(world_cfg, action)
    assert info["pose"][2] == pytest.approx(turn, rel=0.02)
    assert np.abs(after.astype(int) - before.astype(int)).mean() > 5


TURNS = {"Turn_Left": [-1.5, 1.5], "Turn_Right": [1.5, -1.5]}


def test_turns_on_the_spot_follow_the_papers_actions_and_turn_in_place():
    data = world_params(width=80, height=60)
    data["actions"]["wheel_speeds"] = {**TURNS, **data["actions"]["wheel_speeds"]}  # any order
    cfg = validate(WorldConfig, data, "world")
    assert cfg.actions.names == (*ACTIONS, "Turn_Left", "Turn_Right")
    env = HomingEnv(config=cfg)
    try:
        assert env.action_space.n == 5
        for action, sign in ((3, 1), (4, -1)):
            before, _ = env.reset(options={"pose": (0.5, 0.5, 0.0)})
            after, _, _, _, info = env.step(action)
            _, turn = expected_motion(cfg, action)
            assert turn == pytest.approx(sign * expected_motion(cfg, LEFT)[1])  # the arcs' turn
            assert info["pose"][2] == pytest.approx(turn, rel=0.02)
            assert info["moved"] < 1e-4  # on the spot
            assert np.abs(after.astype(int) - before.astype(int)).mean() > 5
    finally:
        env.close()


def test_a_wall_stops_the_robot_upright_and_in_place(env, world_cfg):
    radius = world_cfg.robot.diameter / 2
    wall_x = world_cfg.arena.size[0]
    env.reset(options={"pose": (wall_x - 0.2, 0.4, 0.0)})
    for _ in range(40):  # 60 cm of driving for 20 cm of room
        _, _, _, _, info = env.step(GO)
    x, y, yaw = info["pose"]
    assert x == pytest.approx(wall_x - radius, abs=1e-3)
    assert y == pytest.approx(0.4, abs=1e-3)
    assert yaw == pytest.approx(0.0, abs=1e-3)
    assert info["moved"] < 1e-4  # blocked: pushing on does not move it
    pose = env.world.robot.entity.pose
    assert pose.p[2] == pytest.approx(env.world.robot.z, abs=1e-6)  # not lifted
    w, qx, qy, _ = pose.q
    assert abs(qx) < 1e-6 and abs(qy) < 1e-6  # not tipped


def test_an_object_stops_the_robot(env, world_cfg):
    cone = world_cfg.objects.cone
    reach = cone.radius + world_cfg.robot.diameter / 2
    env.reset(options={"pose": (cone.x - 0.25, cone.y, 0.0)})
    for _ in range(30):
        _, _, _, _, info = env.step(GO)
    x, y, _ = info["pose"]
    assert math.hypot(x - cone.x, y - cone.y) == pytest.approx(reach, abs=2e-3)


def test_placing_at_an_impossible_pose_is_a_clear_error(env, world_cfg):
    with pytest.raises(SimError, match="outside the arena"):
        env.place(-0.1, 0.5, 0.0)
    cone = world_cfg.objects.cone
    with pytest.raises(SimError, match="overlaps the cone"):
        env.place(cone.x, cone.y, 0.0)


def test_a_planned_shortest_path_replays_in_physx(env, world_cfg, params):
    from homing.sim.planner import shortest_path
    from homing.sim.snapshots import stored_view_poses

    views = stored_view_poses(world_cfg, params.snapshots)
    s = world_cfg.start
    plan = shortest_path(world_cfg, (s.x, s.y, s.yaw), views)
    assert 40 <= plan.steps <= 80  # the action sizes were chosen for this (README)
    env.reset()
    for a in plan.actions:
        _, _, _, _, info = env.step(a)
    assert np.allclose(info["pose"][:2], plan.path[-1][:2], atol=2e-3)
    assert info["pose"][2] == pytest.approx(plan.path[-1][2], abs=1e-2)


@pytest.mark.parametrize(
    "free_turning, friction, free", [(True, 0.3, True), (False, 0.0, True), (False, 0.3, False)]
)
def test_a_turn_pressed_into_a_corner_is_pinned_only_by_friction_on_the_turn(
    world_cfg, free_turning, friction, free
):
    """robot.free_turning (ours) lets the robot turn out of a corner it drives into, with
    friction on; without it only frictionless contacts do, and PhysX's default friction pins
    the same turns (the corner trap seen in training: docs/notebook.md)."""
    from homing.sim.world import World

    robot = world_cfg.robot.model_copy(update={"free_turning": free_turning})
    world = World(world_cfg.model_copy(update={"contact_friction": friction, "robot": robot}))
    sx, sy = world_cfg.arena.size
    radius = world_cfg.robot.diameter / 2
    world.place(sx - radius - 0.015, sy - radius - 0.015, math.radians(45))  # facing the corner
    for _ in range(6):  # drive into it
        world.act(GO)
    _, _, yaw0 = world.pose()
    turns = 15
    for _ in range(turns):
        world.act(LEFT)
    x, y, yaw = world.pose()
    turned = math.degrees((yaw - yaw0) % (2 * math.pi))
    expected = turns * math.degrees(expected_motion(world_cfg, LEFT)[1])
    if free:
        assert turned > 0.8 * expected
    else:
        assert turned < 0.5 * expected
    assert x < sx - radius + 1e-3 and y < sy - radius + 1e-3  # and the walls still hold it
