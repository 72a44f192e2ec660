"""The catchment of the JDM-bar's steepest descent: the bar a learned policy's catchment is set
against, from calibrate's JDM map alone (no learning, no simulation).

On calibrate's regular arena grid (``calibrate.grid_spacing`` × ``grid_headings``) each pose
follows its steepest descent of min_j JDM-bar_j over its 26 neighbours in (x, y, heading) to
where it stops, and counts as home if it stops within ``heldout.success_radius`` and
``success_heading_deg`` of a stored view. Poses within ``success_radius`` of a stored view are
left out, as from the catchment grid. The grid is coarser than an action and the robot cannot
step sideways, so this is a landscape's measure, not a policy's (docs/notebook.md,
2026-12-15, the shaping potential's landscape on the JDM map).
"""

from __future__ import annotations

import math

import numpy as np

from homing.sim.config import Pose2D, WorldConfig


def descent_catchment(
    world: WorldConfig,
    views: list[Pose2D],
    poses: np.ndarray,
    jdm: np.ndarray,
    spacing: float,
    headings: int,
    radius: float,
    heading_deg: float,
) -> dict[str, float | int]:
    """Share of the arena grid's poses (``poses`` (N, 3), ``jdm`` (N, views, channels), the
    grid first as calibrate writes it) whose steepest descent ends near a stored view."""
    from homing.sim.planner import near_any

    sx, sy = world.arena.size
    nx, ny = len(np.arange(spacing / 2, sx, spacing)), len(np.arange(spacing / 2, sy, spacing))
    i = np.rint((poses[:, 0] - spacing / 2) / spacing).astype(int)
    j = np.rint((poses[:, 1] - spacing / 2) / spacing).astype(int)
    k = np.rint(poses[:, 2] / (2 * math.pi / headings)).astype(int) % headings
    on = (
        (np.abs(poses[:, 0] - (spacing / 2 + i * spacing)) < 1e-6)
        & (np.abs(poses[:, 1] - (spacing / 2 + j * spacing)) < 1e-6)
        & (np.abs(((poses[:, 2] / (2 * math.pi / headings)) + 0.5) % 1 - 0.5) < 1e-6)
    )
    value = np.full((nx, ny, headings), np.inf)
    index = np.full((nx, ny, headings), -1)
    statistic = jdm.mean(axis=2).min(axis=1)  # min over views of the channel mean
    value[i[on], j[on], k[on]] = statistic[on]
    index[i[on], j[on], k[on]] = np.nonzero(on)[0]
    # Each grid pose's lowest neighbour (itself if none is lower): one step of descent.
    cells = np.argwhere(index >= 0)
    nxt = cells.copy()
    best = value[tuple(cells.T)]
    for d in np.argwhere(np.ones((3, 3, 3))) - 1:
        if not d.any():
            continue
        n = cells + d
        n[:, 2] %= headings
        inside = (n[:, 0] >= 0) & (n[:, 0] < nx) & (n[:, 1] >= 0) & (n[:, 1] < ny)
        v = np.full(len(cells), np.inf)
        v[inside] = value[tuple(n[inside].T)]
        lower = v < best
        best[lower], nxt[lower] = v[lower], n[lower]
    flat = np.ravel_multi_index(tuple(cells.T), value.shape)
    step = np.full(value.size, -1)
    step[flat] = np.ravel_multi_index(tuple(nxt.T), value.shape)
    end = flat.copy()
    for _ in range(nx * ny * headings):  # follow descent to its fixed points
        after = step[end]
        if np.array_equal(after, end):
            break
        end = after
    ends = poses[index.ravel()[end]]
    x0, y0, yaw0 = poses[index.ravel()[flat]].T
    tol = math.radians(heading_deg)
    home = near_any(views, *ends.T, radius, tol)
    minima = poses[index.ravel()[np.unique(end)]]
    away = ~near_any(views, x0, y0, yaw0, radius, math.pi)
    return {
        "grid_poses": int(flat.size),
        "poses": int(away.sum()),
        "share": float(home[away].mean()) if away.any() else math.nan,
        "share_all_poses": float(home.mean()),
        "local_minima_far": int((~near_any(views, *minima.T, radius, tol)).sum()),
    }
