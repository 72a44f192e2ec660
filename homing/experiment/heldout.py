"""The held-out yardstick: start poses no run was trained from, and a grid for the catchment map.

Every comparison (ours, the paper's configuration, a baseline) is measured from the same
poses, ``data/heldout/yardstick.json``, which the ``heldout`` stage makes from the world, the
stored views and the ``heldout`` section alone, with its own seed: no training or evaluation
setting moves a start.

The held-out starts are stratified twice. Over the free space, the floor where the robot fits
with ``start_clearance`` to spare and farther than ``success_radius`` from every stored view:
the arena is cut into square cells of ``cell_size``, each cell gets starts in proportion to its
free area (largest remainders), and a start is uniform over its cell's free part. Over headings:
``heading_strata`` equal sectors, dealt out cell by cell, the least used first, so every
sector holds n / H starts (± 1) and a cell's starts face different ways; within its sector a
heading is uniform. No start is within ``success_radius`` of a stored view, whatever its
heading, so none is inside the success region (which also asks for the heading) or a turn
away from it.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import pydantic

from homing.actions import TURNS
from homing.errors import HomingError
from homing.experiment.config import HeldoutParams
from homing.files import atomic_write, damaged, read_json
from homing.records.meta import params_hash
from homing.sim.config import Pose2D, WorldConfig

LATTICE = 0.005
"""Spacing (m) of the points that measure each cell's free area (the planner's cell size)."""

KINDS = ("training", "heldout", "abduction")


def free(world: WorldConfig, views: list[Pose2D], p: HeldoutParams, x, y) -> np.ndarray:
    """Whether the robot can start at each (x, y): room to spare, and away from every view."""
    from homing.sim.planner import clearance

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = clearance(world, x, y) >= world.robot.diameter / 2 + p.start_clearance
    for v in views:
        ok &= np.hypot(x - v.x, y - v.y) > p.success_radius
    return ok


def cells(world: WorldConfig, cell_size: float) -> tuple[int, int]:
    """Columns and rows of the spatial strata (the last ones may be narrower)."""
    sx, sy = world.arena.size
    return math.ceil(sx / cell_size - 1e-9), math.ceil(sy / cell_size - 1e-9)


def free_share(world: WorldConfig, views: list[Pose2D], p: HeldoutParams) -> np.ndarray:
    """(rows, cols) free area of each cell in m², measured on a LATTICE-spaced grid."""
    sx, sy = world.arena.size
    cols, rows = cells(world, p.cell_size)
    xs = np.arange(LATTICE / 2, sx, LATTICE)
    ys = np.arange(LATTICE / 2, sy, LATTICE)
    gx, gy = np.meshgrid(xs, ys)
    ok = free(world, views, p, gx, gy)
    i = np.minimum((gx / p.cell_size).astype(int), cols - 1)
    j = np.minimum((gy / p.cell_size).astype(int), rows - 1)
    area = np.zeros((rows, cols))
    np.add.at(area, (j[ok], i[ok]), LATTICE**2)
    return area


def allocate(weights: np.ndarray, n: int) -> np.ndarray:
    """``n`` split in proportion to ``weights`` by largest remainders (ties: lower index)."""
    w = weights.ravel() / weights.sum()
    quota = w * n
    counts = np.floor(quota).astype(int)
    rest = n - counts.sum()
    order = np.lexsort((np.arange(w.size), -(quota - counts)))  # largest remainder first
    counts[order[:rest]] += 1
    return counts.reshape(weights.shape)


def _uniform_in(
    rng: np.random.Generator, box: tuple[float, float, float, float], ok: Callable
) -> tuple[float, float]:
    """A point uniform over the part of ``box`` (x0, x1, y0, y1) where ``ok`` holds."""
    x0, x1, y0, y1 = box
    for _ in range(10_000):
        x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        if ok(x, y):
            return float(x), float(y)
    raise HomingError(f"heldout: no free point found in the cell {box}; raise heldout.cell_size")


def heading_strata(rng: np.random.Generator, per_cell: list[int], h: int) -> list[list[int]]:
    """Sector indices for each cell's starts: distinct within a cell (up to ``h``), the least
    used sectors so far first (ties at random), so every sector ends with n/h ± 1 starts."""
    used = np.zeros(h, dtype=int)
    out = []
    for k in per_cell:
        chosen: list[int] = []
        while k > 0:
            m = min(k, h)
            pick = np.lexsort((rng.permutation(h), used))[:m]  # least used, random ties
            used[pick] += 1
            chosen += [int(v) for v in rng.permutation(pick)]
            k -= m
        out.append(chosen)
    return out


Plan = Callable[[tuple[float, float, float]], tuple[int, float]]
"""(actions, metres) of the planner's shortest path from a pose to a stored-view pose
(actions -1: none found)."""

TRIES = 50
"""Draws per start before giving up on finding one the planner can solve."""


def heldout_starts(
    world: WorldConfig, views: list[Pose2D], p: HeldoutParams, plan: Plan
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The stratified held-out starts (pose, cell, sector, shortest path) and the abductions'
    poses. A draw the planner finds no path from (wedged between objects, say: the planner
    allows no contact) is drawn again in its cell and sector, so every start has an SPL."""
    rng = np.random.default_rng(p.seed)
    area = free_share(world, views, p)
    counts = allocate(area, p.starts)
    sx, sy = world.arena.size

    def ok(x: float, y: float) -> bool:
        return bool(free(world, views, p, x, y))

    def solvable(box, yaw_range) -> dict[str, Any]:
        for _ in range(TRIES):
            x, y = _uniform_in(rng, box, ok)
            yaw = float(rng.uniform(*yaw_range))
            steps, metres = plan((x, y, yaw))
            if steps >= 0:
                return {"pose": (x, y, yaw), "shortest_steps": steps, "shortest_m": metres}
        raise HomingError(
            f"heldout: no pose in {box} the planner can solve; raise heldout.cell_size"
        )

    cells = [(int(i), int(j)) for (j, i), k in np.ndenumerate(counts) if k]  # row by row
    sectors = heading_strata(rng, [int(counts[j, i]) for i, j in cells], p.heading_strata)
    width = 2 * math.pi / p.heading_strata
    starts = []
    for (i, j), in_cell in zip(cells, sectors, strict=True):
        box = (
            i * p.cell_size,
            min((i + 1) * p.cell_size, sx),
            j * p.cell_size,
            min((j + 1) * p.cell_size, sy),
        )
        for h in in_cell:
            drawn = solvable(box, (-math.pi + h * width, -math.pi + (h + 1) * width))
            starts.append({**drawn, "cell": (i, j), "sector": h})
    abductions = [solvable((0.0, sx, 0.0, sy), (-math.pi, math.pi)) for _ in range(p.abductions)]
    return starts, abductions


def catchment_grid(
    world: WorldConfig, views: list[Pose2D], p: HeldoutParams
) -> list[tuple[float, float, float]]:
    """Every free pose of the catchment grid: positions ``catchment_spacing`` apart, centred in
    the arena, each at ``catchment_headings`` headings from 0 (+x); row by row, then heading."""
    sx, sy = world.arena.size
    s = p.catchment_spacing
    nx, ny = max(int(sx / s + 1e-9), 1), max(int(sy / s + 1e-9), 1)
    xs = (sx - (nx - 1) * s) / 2 + s * np.arange(nx)
    ys = (sy - (ny - 1) * s) / 2 + s * np.arange(ny)
    gx, gy = np.meshgrid(xs, ys)
    ok = free(world, views, p, gx, gy)
    yaws = [2 * math.pi * k / p.catchment_headings for k in range(p.catchment_headings)]
    yaws = [math.atan2(math.sin(a), math.cos(a)) for a in yaws]  # in (-pi, pi]
    return [
        (float(x), float(y), float(a)) for x, y in zip(gx[ok], gy[ok], strict=True) for a in yaws
    ]


def definition(world: WorldConfig, views: list[Pose2D], p: HeldoutParams) -> dict[str, Any]:
    """What the yardstick depends on: a yardstick with another definition is another one. Not
    the turns on the spot: its shortest paths are of the paper's three actions (the planner),
    so runs that learn with and without turns are measured from the same starts and paths."""
    dumped = world.model_dump(exclude={"max_episode_steps"})
    for turn in TURNS:
        dumped["actions"]["wheel_speeds"].pop(turn, None)
    return {
        "heldout": p.model_dump(),
        "world_sha256": params_hash(dumped),
        "stored_views": [v.model_dump() for v in views],
    }


def build(world: WorldConfig, views: list[Pose2D], p: HeldoutParams, progress=None) -> dict:
    """The yardstick: training start, held-out starts and abductions, each with the planner's
    shortest path to a stored-view pose, and the catchment grid. ``views``: every stored view
    (the success region is the same for every configuration, whichever views it compares with)."""
    from homing.sim.planner import shortest_path

    done = 0

    def plan(pose: tuple[float, float, float]) -> tuple[int, float]:
        nonlocal done
        found = shortest_path(world, pose, views, p.planner_radius, p.planner_heading_deg)
        done += 1
        if progress:
            progress(done)
        if found.steps < 0:
            return -1, math.nan
        return found.steps, float(np.hypot(*np.diff(found.path[:, :2], axis=0).T).sum())

    held, abducted = heldout_starts(world, views, p, plan)
    s = world.start
    training = (s.x, s.y, s.yaw)
    steps, metres = plan(training)
    rows: list[dict[str, Any]] = [
        {"kind": "training", "pose": training, "shortest_steps": steps, "shortest_m": metres}
    ]
    rows += [{"kind": "heldout", **h} for h in held]
    rows += [
        {**a, "kind": "abduction", "pose": training, "displaced_to": a["pose"]} for a in abducted
    ]
    for index, r in enumerate(rows):
        at = r.get("displaced_to") or r["pose"]
        r.update(
            index=index,
            displaced_to=r.get("displaced_to"),
            home_distance_m=float(math.hypot(at[0] - world.home.x, at[1] - world.home.y)),
            home_in_view=world.home_in_view(*at),
        )
        if not math.isfinite(r["shortest_m"]):
            r["shortest_m"] = None  # the training start may have none: JSON has no NaN
    grid = catchment_grid(world, views, p)
    return {
        "definition": definition(world, views, p),
        "free_area_m2": float(free_share(world, views, p).sum()),
        "starts": rows,
        "catchment": {
            "spacing": p.catchment_spacing,
            "headings": p.catchment_headings,
            "poses": grid,
        },
    }


Triple = Annotated[list[float], pydantic.Field(min_length=3, max_length=3)]


class _Checked(pydantic.BaseModel):
    model_config = pydantic.ConfigDict(extra="forbid")


class YardstickStart(_Checked):
    index: int
    kind: str
    pose: Triple
    displaced_to: Triple | None
    shortest_steps: int | None
    shortest_m: float | None
    home_distance_m: float
    home_in_view: bool
    cell: Annotated[list[int], pydantic.Field(min_length=2, max_length=2)] | None = None
    sector: int | None = None
    """Held-out starts: their spatial cell and heading sector."""


class Catchment(_Checked):
    spacing: float
    headings: int
    poses: list[Triple]


class Yardstick(_Checked):
    """The schema of data/heldout/yardstick.json."""

    definition: dict[str, Any]
    free_area_m2: float
    starts: Annotated[list[YardstickStart], pydantic.Field(min_length=1)]
    catchment: Catchment


def write(path: Path, yardstick: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path) as f:
        f.write(json.dumps(yardstick, indent=1) + "\n")


def load(path: Path, world: WorldConfig, views: list[Pose2D], p: HeldoutParams) -> dict:
    """The yardstick at ``path``, checked against the world, the views and ``heldout``."""
    yardstick = read_json(path, "heldout", Yardstick)
    if yardstick["definition"] != json.loads(json.dumps(definition(world, views, p))):
        raise damaged(path, "made for another world, stored views or heldout section", "heldout")
    return yardstick
