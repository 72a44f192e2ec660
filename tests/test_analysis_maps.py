"""The arena map draws the TV as its footprint rectangle; the evaluation map has a colour bar."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as mpatches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from homing.analysis.arena_map import draw_arena  # noqa: E402
from homing.analysis.figures import evaluation_figure  # noqa: E402
from homing.params import read_params  # noqa: E402
from homing.sim.config import WorldConfig  # noqa: E402
from homing.sim.scene import layout as scene_layout  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def world() -> WorldConfig:
    return WorldConfig.model_validate(read_params(ROOT / "params.yaml")["world"])


def patch_of(ax, name: str) -> mpatches.Patch:
    (patch,) = [p for p in ax.patches if p.get_gid() == name]
    return patch


def test_tv_is_its_rectangle_where_params_put_it(world: WorldConfig) -> None:
    fig, ax = plt.subplots()
    draw_arena(ax, scene_layout(world), [])
    tv = patch_of(ax, "tv")
    assert isinstance(tv, mpatches.Polygon)
    corners = tv.get_xy()[:4]
    # params.yaml: the TV faces south (yaw -90 deg), so its width runs along x and depth along y.
    t = world.objects.tv
    assert t.yaw_deg == -90.0
    np.testing.assert_allclose(corners.min(axis=0), [t.x - t.width / 2, t.y - t.depth / 2])
    np.testing.assert_allclose(corners.max(axis=0), [t.x + t.width / 2, t.y + t.depth / 2])
    np.testing.assert_allclose(corners, t.corners())

    # Rendered: the pixels just inside the corners are the TV's colour, and a point in front of
    # the screen, inside the circle the map used to draw but outside the box, is not.
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)
    colour = (np.array(matplotlib.colors.to_rgb(tv.get_facecolor())) * 255).astype(int)

    def pixel(x: float, y: float) -> np.ndarray:
        px, py = ax.transData.transform((x, y))
        return img[img.shape[0] - int(round(py)) - 1, int(round(px))]

    for cx, cy in corners:
        inside = (cx + 0.2 * (t.x - cx), cy + 0.2 * (t.y - cy))
        assert np.abs(pixel(*inside) - colour).max() <= 2
    in_front = (t.x, t.y - t.depth / 2 - 0.03)
    assert np.hypot(in_front[0] - t.x, in_front[1] - t.y) < t.radius
    assert np.abs(pixel(*in_front) - colour).max() > 60
    plt.close(fig)


def test_tv_from_width_depth_and_yaw(world: WorldConfig) -> None:
    # A layout that gives the box by size and heading (no corners) is drawn the sim's way.
    t = world.objects.tv.model_copy(update={"yaw_deg": 30.0})
    layout = scene_layout(world)
    layout["objects"] = [
        {"name": "tv", "x": t.x, "y": t.y, "width": t.width, "depth": t.depth, "yaw_deg": 30.0}
    ]
    fig, ax = plt.subplots()
    draw_arena(ax, layout, [])
    np.testing.assert_allclose(patch_of(ax, "tv").get_xy()[:4], t.corners())
    plt.close(fig)


def test_round_objects_stay_circles(world: WorldConfig) -> None:
    fig, ax = plt.subplots()
    draw_arena(ax, scene_layout(world), [])
    for name in ("cone", "ball"):
        circle = patch_of(ax, name)
        o = getattr(world.objects, name)
        assert isinstance(circle, mpatches.Circle)
        assert circle.center == (o.x, o.y) and circle.radius == o.radius
    plt.close(fig)


def test_evaluation_map_has_one_colour_bar_for_the_success_share(world: WorldConfig) -> None:
    starts = [
        {"index": 0, "kind": "training", "pose": [0.2, 0.25, -2.36]},
        {"index": 1, "kind": "heldout", "pose": [0.5, 0.5, 0.0]},
        {"index": 2, "kind": "abduction", "pose": [0.7, 0.3, 1.0]},
    ]
    success = {0: [True, True], 1: [True, False], 2: [False, False]}
    rows = [
        {"policy": p, "start": i, "success": s}
        for p in ("final", "greedy")
        for i, ss in success.items()
        for s in ss
    ]
    fig = evaluation_figure(rows, starts, scene_layout(world), [])
    fig.canvas.draw()  # mapped colours are set at draw time
    bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert len(bars) == 1
    cbar = bars[0]._colorbar
    assert (cbar.norm.vmin, cbar.norm.vmax) == (0, 1) and cbar.cmap.name == "RdYlGn"
    assert "reached home" in cbar.ax.get_ylabel()
    maps = [ax for ax in fig.axes if ax is not cbar.ax]
    assert len(maps) == 2
    for ax in maps:  # each start's marker has its success share's colour on that bar
        dots = [c for c in ax.collections if c.get_array() is not None]
        shares = [float(c.get_array()[0]) for c in dots]
        assert shares == [1.0, 0.5, 0.0]
        for c, share in zip(dots, shares, strict=True):
            np.testing.assert_allclose(c.get_facecolor()[0], cbar.cmap(cbar.norm(share)))
    plt.close(fig)
