"""The upper bound: the ground-truth shortest path (homing.sim.planner), followed in the env.

The policy plans from the pose it is put down at to within ``heldout.planner_radius`` /
``planner_heading_deg`` of a stored-view pose (the plan the yardstick's shortest paths are),
and plays the plan's actions. It reads the true pose, which no other policy may. The env
still judges it: the episode ends only where the JDM terminates, and success is the same rule
as everyone's. Where a plan ends without the JDM terminating (it often does not fire
3 cm / 15 degrees from a stored view: docs/notebook.md), it plans again from where it stands
with both tolerances halved, up to ``refinements`` times; after that it gives up (Go_Forward
to the step limit). It plans again at the same tolerance when the robot is more than
``replan_distance`` from where the plan put it (an abduction; the physics' drift is <1 mm).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from homing.actions import Action
from homing.sim.config import Pose2D, WorldConfig


class Planner:
    def __init__(
        self,
        world: WorldConfig,
        goals: list[Pose2D],
        radius: float,
        heading_deg: float,
        refinements: int,
        replan_distance: float,
    ):
        self.world, self.goals = world, goals
        self.radius0, self.heading0 = radius, heading_deg
        self.refinements, self.replan_distance = refinements, replan_distance
        self.reset()

    def reset(self) -> None:
        self.level = 0
        self.actions: list[int] = []
        self.path = np.empty((0, 3))
        self.plans = 0
        """Plans made this episode (one if the first plan's end terminates)."""

    def _plan(self, pose) -> None:
        from homing.sim.planner import shortest_path

        scale = 0.5**self.level
        plan = shortest_path(
            self.world, tuple(pose), self.goals, self.radius0 * scale, self.heading0 * scale
        )
        self.actions, self.path, self.plans = list(plan.actions), plan.path[1:], self.plans + 1

    def act(self, obs: np.ndarray, info: dict[str, Any]) -> int:
        pose = np.asarray(info["pose"], dtype=float)
        if self.plans == 0:
            self._plan(pose)
        elif self.actions and math.dist(pose[:2], self.expected[:2]) > self.replan_distance:
            self._plan(pose)  # displaced: the rest of the plan is from elsewhere
        while not self.actions and self.level < self.refinements:
            self.level += 1  # at the plan's end and no termination: closer to the view
            self._plan(pose)
        if not self.actions:
            return int(Action.GO_FORWARD)  # given up
        self.expected, self.path = self.path[0], self.path[1:]
        return self.actions.pop(0)
