"""Shortest action sequences by breadth-first search over the robot's exact kinematics.

Ground truth for evaluation only (the learner never sees it): how many of the paper's
actions the best possible policy needs from a pose to reach a stored-view pose. Each
action is an exact arc of differential-drive motion; a move whose end point, or midpoint,
is closer to a wall or object than the robot radius is forbidden (no sliding along
obstacles, so the result is an upper bound where sliding would help, which it rarely does).
The state is discretised only to recognise revisits: cells of ``cell`` metres and
``yaw_bins`` headings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from homing.actions import ACTIONS
from homing.sim.config import Pose2D, WorldConfig


@dataclass(frozen=True)
class Plan:
    steps: int
    """Number of actions; -1 if no path was found within the search depth."""
    actions: list[int]
    path: np.ndarray
    """(steps + 1, 3) poses x, y, yaw along the plan."""


def arc(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, v: float, omega: float, t: float):
    """End pose of holding linear speed v and turn rate omega for t seconds."""
    if abs(omega) < 1e-12:
        return x + v * t * np.cos(yaw), y + v * t * np.sin(yaw), yaw
    r = v / omega
    yaw1 = yaw + omega * t
    return x + r * (np.sin(yaw1) - np.sin(yaw)), y - r * (np.cos(yaw1) - np.cos(yaw)), yaw1


def clearance(cfg: WorldConfig, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Vectorised distance to the nearest wall or object footprint."""
    sx, sy = cfg.arena.size
    d = np.minimum(np.minimum(x, sx - x), np.minimum(y, sy - y))
    o = cfg.objects
    d = np.minimum(d, np.hypot(x - o.cone.x, y - o.cone.y) - o.cone.radius)
    d = np.minimum(d, np.hypot(x - o.ball.x, y - o.ball.y) - o.ball.radius)
    tv = o.tv
    c, s = math.cos(math.radians(tv.yaw_deg)), math.sin(math.radians(tv.yaw_deg))
    u, w = c * (x - tv.x) + s * (y - tv.y), -s * (x - tv.x) + c * (y - tv.y)
    d_tv = np.hypot(
        np.maximum(np.abs(u) - tv.depth / 2, 0), np.maximum(np.abs(w) - tv.width / 2, 0)
    )
    return np.minimum(d, d_tv)


def near_any(poses: list[Pose2D], x, y, yaw, radius: float, yaw_tol: float) -> np.ndarray:
    """Whether each pose is within ``radius`` and ``yaw_tol`` (radians) of one of ``poses``."""
    hit = np.zeros(np.shape(x), dtype=bool)
    for p in poses:
        dyaw = np.abs((yaw - p.yaw + np.pi) % (2 * np.pi) - np.pi)
        hit |= (np.hypot(x - p.x, y - p.y) <= radius) & (dyaw <= yaw_tol)
    return hit


def shortest_path(
    cfg: WorldConfig,
    start: tuple[float, float, float],
    goals: list[Pose2D],
    radius: float = 0.03,
    yaw_tol_deg: float = 15.0,
    cell: float = 0.005,
    yaw_bins: int = 180,
    max_steps: int = 400,
) -> Plan:
    """Fewest actions from ``start`` to within ``radius``/``yaw_tol_deg`` of a goal pose, of
    the paper's three (``homing.actions.ACTIONS``) even where the world adds turns on the spot:
    the yardstick's shortest paths are one robot's, whichever action set a run learns with."""
    rob_r = cfg.robot.diameter / 2
    moves = []
    for a in range(len(ACTIONS)):
        left, right = cfg.actions.wheels(a)
        v = cfg.robot.wheel_radius * (left + right) / 2
        omega = cfg.robot.wheel_radius * (right - left) / cfg.robot.axle
        moves.append((v, omega))
    t = cfg.actions.control_period
    yaw_tol = math.radians(yaw_tol_deg)
    sx, sy = cfg.arena.size
    shape = (int(sx / cell) + 1, int(sy / cell) + 1, yaw_bins)

    def key(x, y, yaw):
        i = np.clip((x / cell).astype(int), 0, shape[0] - 1)
        j = np.clip((y / cell).astype(int), 0, shape[1] - 1)
        k = ((yaw % (2 * np.pi)) / (2 * np.pi) * yaw_bins).astype(int) % yaw_bins
        return np.ravel_multi_index((i, j, k), shape)

    seen = np.zeros(int(np.prod(shape)), dtype=bool)
    # Frontier columns: x, y, yaw, parent index into the history, action taken.
    fx, fy, fyaw = (np.array([v], dtype=np.float64) for v in start)
    seen[key(fx, fy, fyaw)] = True
    history = [(fx, fy, fyaw, np.array([-1]), np.array([-1]))]
    for depth in range(1, max_steps + 1):
        xs, ys, yaws, parents, acts = [], [], [], [], []
        for a, (v, omega) in enumerate(moves):
            mx, my, _ = arc(fx, fy, fyaw, v, omega, t / 2)
            nx, ny, nyaw = arc(fx, fy, fyaw, v, omega, t)
            ok = (clearance(cfg, nx, ny) >= rob_r) & (clearance(cfg, mx, my) >= rob_r)
            xs.append(nx[ok]), ys.append(ny[ok]), yaws.append(nyaw[ok])
            parents.append(np.nonzero(ok)[0]), acts.append(np.full(ok.sum(), a))
        nx, ny, nyaw = np.concatenate(xs), np.concatenate(ys), np.concatenate(yaws)
        parent, act = np.concatenate(parents), np.concatenate(acts)
        k = key(nx, ny, nyaw)
        k_unique, first = np.unique(k, return_index=True)
        fresh = first[~seen[k_unique]]
        seen[k[fresh]] = True
        fx, fy, fyaw, parent, act = nx[fresh], ny[fresh], nyaw[fresh], parent[fresh], act[fresh]
        history.append((fx, fy, fyaw, parent, act))
        if fx.size == 0:
            break
        done = near_any(goals, fx, fy, fyaw, radius, yaw_tol)
        if done.any():
            idx = int(np.nonzero(done)[0][0])
            actions, path = [], []
            for level in range(depth, 0, -1):
                hx, hy, hyaw, hp, ha = history[level]
                path.append((hx[idx], hy[idx], hyaw[idx]))
                actions.append(int(ha[idx]))
                idx = int(hp[idx])
            path.append(start)
            return Plan(depth, actions[::-1], np.array(path[::-1]))
    return Plan(-1, [], np.empty((0, 3)))
