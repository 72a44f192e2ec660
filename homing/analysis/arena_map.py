"""Draw the arena from its plain-data layout (``homing.sim.scene.layout``) on a matplotlib axis."""

from __future__ import annotations

import math

import matplotlib.patches as mpatches
from matplotlib.axes import Axes


def draw_arena(ax: Axes, layout: dict, views: list[dict] | None = None) -> None:
    """Walls, objects, home and (optionally) the stored-view poses, in metres, top-down."""
    sx, sy = layout["arena"]["size"]
    ax.add_patch(mpatches.Rectangle((0, 0), sx, sy, fill=False, lw=2, color="0.2"))
    colours = {"cone": "tab:orange", "ball": "tab:blue", "tv": "0.3"}
    for o in layout["objects"]:
        ax.add_patch(object_patch(o, colours.get(o["name"], "0.5")))
        ax.annotate(
            o["name"], (o["x"], o["y"]), xytext=(4, 4), textcoords="offset points", fontsize=7
        )
    h = layout["home"]
    ax.plot(
        h["x"], h["y"], marker="*", ms=12, color="gold", mec="k", zorder=5, ls="none", label="home"
    )
    if "start" in layout:
        s = layout["start"]
        ax.plot(
            s["x"],
            s["y"],
            marker="s",
            ms=7,
            color="tab:green",
            mec="k",
            zorder=5,
            ls="none",
            label="start",
        )
        _arrow(ax, s["x"], s["y"], s["yaw"], "tab:green")
    for v in views or []:
        yaw = v["yaw"] if "yaw" in v else math.radians(v["yaw_deg"])
        ax.plot(v["x"], v["y"], marker="o", ms=5, color="tab:red", zorder=5, ls="none")
        _arrow(ax, v["x"], v["y"], yaw, "tab:red")
    ax.set_xlim(-0.03, sx + 0.03)
    ax.set_ylim(-0.03, sy + 0.03)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def object_patch(o: dict, colour: str) -> mpatches.Patch:
    """A box (the TV) as its footprint rectangle, anything else as its bounding circle."""
    corners = footprint(o)
    if corners is None:
        return mpatches.Circle((o["x"], o["y"]), o["radius"], color=colour, gid=o["name"])
    return mpatches.Polygon(corners, closed=True, color=colour, gid=o["name"])


def footprint(o: dict) -> list[tuple[float, float]] | None:
    """The four floor corners of a box object: given (``corners``, as ``scene.layout`` writes
    them) or from its centre, ``width``, ``depth`` and ``yaw``/``yaw_deg`` (the box's depth runs
    along its yaw, as in ``homing.sim.config.TVConfig``). None for an object with no box."""
    if "corners" in o:
        return [(float(x), float(y)) for x, y in o["corners"]]
    if not {"width", "depth"} <= set(o) or not {"yaw", "yaw_deg"} & set(o):
        return None
    yaw = o["yaw"] if "yaw" in o else math.radians(o["yaw_deg"])
    c, s = math.cos(yaw), math.sin(yaw)
    hd, hw = o["depth"] / 2, o["width"] / 2
    return [
        (o["x"] + c * dx - s * dy, o["y"] + s * dx + c * dy)
        for dx, dy in ((hd, hw), (hd, -hw), (-hd, -hw), (-hd, hw))
    ]


def _arrow(ax: Axes, x: float, y: float, yaw: float, colour: str, length: float = 0.06) -> None:
    ax.annotate(
        "",
        xy=(x + length * math.cos(yaw), y + length * math.sin(yaw)),
        xytext=(x, y),
        arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.5},
        zorder=6,
    )
