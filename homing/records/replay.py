"""Replay an episode log in Rerun: whole columns per entity (``rr.send_columns``) + a blueprint.

Entity tree (all indexed by the ``step`` sequence timeline):
``camera/image``; ``map/world/...`` (walls, objects, home, stored views: static; trail and
robot: per step); ``jdm/{mean,min,psi,psi_prime}``; ``reward``; ``q``; ``action``;
``policy/{epsilon,alpha,exploratory}``; ``features/phi``.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb
from rerun.components import TensorDataBatch

from homing.records.reader import Episode
from homing.records.schema import REWARD_PARTS

APP_ID = "homing"
TIMELINE = "step"
HEADING = 0.05  # arrow length on the map, metres

# Colours (RGB): one per role, reused wherever that role appears.
C_WALL, C_OBJECT, C_HOME, C_VIEW = (90, 90, 90), (200, 120, 40), (40, 170, 80), (60, 120, 220)
C_ROBOT, C_TRAIL, C_PSI, C_PSI2 = (220, 50, 50), (230, 130, 130), (200, 0, 0), (240, 160, 0)
C_PARTS = [(150, 150, 150), (60, 120, 220), (40, 170, 80), (200, 80, 200), (20, 20, 20)]
C_ACTIONS = [(60, 120, 220), (230, 120, 30), (40, 170, 80), (150, 80, 200), (200, 60, 120)]


def blueprint(n_actions: int = 3) -> rrb.Blueprint:
    """Camera and map on the left; JDM, reward, Q/action and φ on the right; step timeline."""
    trail_range = rrb.VisibleTimeRanges(
        timeline=TIMELINE,
        start=rrb.TimeRangeBoundary.infinite(),
        end=rrb.TimeRangeBoundary.cursor_relative(),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(name="camera", origin="/camera"),
                rrb.Spatial2DView(
                    name="map (top-down)",
                    origin="/map",
                    overrides={"/map/world/trail": trail_range},  # path so far, not all of it
                ),
                row_shares=[1, 2],
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(name="JDM per stored view (ψ, ψ')", origin="/jdm"),
                rrb.TimeSeriesView(name="reward and its parts", origin="/reward"),
                rrb.Horizontal(
                    rrb.TimeSeriesView(name="Q values", origin="/q"),
                    rrb.TimeSeriesView(
                        name="action, ε, α, exploratory",
                        contents=["/action", "/policy/**"],
                    ),
                ),
                rrb.BarChartView(name="features φ", origin="/features"),
            ),
            column_shares=[2, 3],
        ),
        rrb.TimePanel(timeline=TIMELINE, expanded=True),
        collapse_panels=False,
    )


class _ArrowBatch:
    """A prebuilt Arrow array posing as a component batch (``ComponentBatchLike``)."""

    def __init__(self, descriptor: Any, array: pa.Array) -> None:
        self._descriptor, self._array = descriptor, array

    def as_arrow_array(self) -> pa.Array:
        return self._array

    def component_descriptor(self) -> Any:
        return self._descriptor


def bar_chart_column(values: np.ndarray) -> rr.ComponentColumn:
    """(T, n) → a column of T bar charts.

    ``rr.BarChart.columns`` takes a single tensor (the Python TensorData batch refuses
    batches), so build the TensorData Arrow struct for all rows at once: no per-row objects.
    """
    values = np.ascontiguousarray(values, dtype=np.float32)
    t, n = values.shape
    ttype = TensorDataBatch(np.zeros(1, np.float32)).as_arrow_array().type
    descriptor = next(iter(rr.BarChart.columns(values=np.zeros(1, np.float32))))
    descriptor = descriptor.component_descriptor()
    shape = pa.ListArray.from_arrays(
        pa.array(np.arange(t + 1, dtype=np.int32)),
        pa.array(np.full(t, n, np.uint64)),
        type=ttype.field("shape").type,
    )
    union = ttype.field("buffer").type
    children = []
    for f in union:
        if f.name == "F32":
            offsets = pa.array(np.arange(0, (t + 1) * n, n, dtype=np.int32))
            children.append(
                pa.ListArray.from_arrays(offsets, pa.array(values.ravel()), type=f.type)
            )
        else:
            children.append(pa.array([], type=f.type))
    f32 = union.type_codes[[f.name for f in union].index("F32")]
    buffer = pa.UnionArray.from_buffers(
        union,
        t,
        [
            None,
            pa.py_buffer(np.full(t, f32, np.int8)),
            pa.py_buffer(np.arange(t, dtype=np.int32)),
        ],
        children=children,
    )
    names = pa.nulls(t, ttype.field("names").type)
    array = pa.StructArray.from_arrays([shape, names, buffer], fields=list(ttype))
    return rr.ComponentColumn(descriptor, _ArrowBatch(descriptor, array))


def _circle(x: float, y: float, r: float, k: int = 32) -> np.ndarray:
    a = np.linspace(0, 2 * np.pi, k + 1)
    return np.stack([x + r * np.cos(a), y + r * np.sin(a)], axis=1)


def _poses(items: list[Mapping[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    xyz = np.array([[p["x"], p["y"], p.get("yaw", 0.0)] for p in items], dtype=float)
    vec = HEADING * np.stack([np.cos(xyz[:, 2]), np.sin(xyz[:, 2])], axis=1)
    return xyz[:, :2], vec


def log_arena(rec: rr.RecordingStream, layout: Mapping[str, Any] | None) -> None:
    """Static map: walls, objects, home and stored views, in world metres (y up)."""
    # The 2D view draws y down; flip once here so everything below keeps world coordinates.
    rec.log("map/world", rr.Transform3D(scale=[1.0, -1.0, 1.0]), static=True)
    if not layout:
        return
    sx, sy = (layout.get("arena") or {}).get("size", [1.15, 1.0])
    walls = np.array([[0, 0], [sx, 0], [sx, sy], [0, sy], [0, 0]], dtype=float)
    rec.log("map/world/walls", rr.LineStrips2D([walls], colors=C_WALL, radii=0.004), static=True)
    objects = [o for o in layout.get("objects", []) if {"x", "y", "radius"} <= set(o)]
    if objects:
        rec.log(
            "map/world/objects",
            rr.LineStrips2D(
                [_circle(o["x"], o["y"], o["radius"]) for o in objects],
                labels=[str(o.get("name", "")) for o in objects],
                colors=C_OBJECT,
                radii=0.003,
            ),
            static=True,
        )
    if "home" in layout:
        pos, vec = _poses([layout["home"]])
        rec.log(
            "map/world/home",
            rr.Arrows2D(origins=pos, vectors=vec, colors=C_HOME, labels=["home"], radii=0.004),
            static=True,
        )
    views = layout.get("stored_views", [])
    if views:
        pos, vec = _poses(views)
        rec.log(
            "map/world/stored_views",
            rr.Arrows2D(
                origins=pos,
                vectors=vec,
                colors=C_VIEW,
                radii=0.003,
                labels=[f"view {j}" for j in range(len(views))],
            ),
            static=True,
        )


def _action_legend(names: list[str]) -> str:
    return "action (" + ", ".join(f"{i} {n}" for i, n in enumerate(names)) + ")"


def _send(rec: rr.RecordingStream, path: str, index: list, columns: Any) -> None:
    # strict: a malformed column raises here instead of becoming a warning and a gap.
    rec.send_columns(path, index, columns, strict=True)


def send_episode(rec: rr.RecordingStream, ep: Episode) -> None:
    """Every per-step column of ``ep`` in a handful of ``send_columns`` calls."""
    idx = [rr.TimeColumn(TIMELINE, sequence=ep.step)]
    t, names = len(ep), list(ep.meta.actions)

    if ep.jpeg:
        _send(
            rec,
            "camera/image",
            idx,
            rr.EncodedImage.columns(blob=ep.jpeg, media_type=["image/jpeg"] * t),
        )

    xy = ep.pose[:, :2]
    heading = HEADING * np.stack([np.cos(ep.pose[:, 2]), np.sin(ep.pose[:, 2])], axis=1)
    _send(rec, "map/world/trail", idx, rr.Points2D.columns(positions=xy))
    _send(rec, "map/world/robot", idx, rr.Arrows2D.columns(origins=xy, vectors=heading))
    rec.log("map/world/trail", rr.Points2D.from_fields(colors=C_TRAIL, radii=0.004), static=True)
    rec.log("map/world/robot", rr.Arrows2D.from_fields(colors=C_ROBOT, radii=0.006), static=True)

    m = ep.jdm_mean.shape[1] if ep.jdm_mean.ndim == 2 else 0
    rec.log("jdm/mean", rr.SeriesLines(names=[f"view {j}" for j in range(m)]), static=True)
    _send(rec, "jdm/mean", idx, rr.Scalars.columns(scalars=ep.jdm_mean))
    if t and m:
        rec.log(
            "jdm/min",
            rr.SeriesLines(names="min over views×channels", colors=(0, 0, 0), widths=0.5),
            static=True,
        )
        _send(rec, "jdm/min", idx, rr.Scalars.columns(scalars=ep.jdm.min(axis=(1, 2))))
    thresholds = (ep.meta.arena or {}).get("thresholds") or {}
    for key, label, colour in (("psi", "ψ (home)", C_PSI), ("psi_prime", "ψ'", C_PSI2)):
        if key in thresholds:
            rec.log(f"jdm/{key}", rr.SeriesLines(names=label, colors=colour), static=True)
            _send(
                rec,
                f"jdm/{key}",
                idx,
                rr.Scalars.columns(scalars=np.full(t, float(thresholds[key]))),
            )

    rec.log("reward", rr.SeriesLines(names=list(REWARD_PARTS), colors=C_PARTS), static=True)
    parts = np.stack([ep.reward[p] for p in REWARD_PARTS], axis=1)
    _send(rec, "reward", idx, rr.Scalars.columns(scalars=parts))

    rec.log("q", rr.SeriesLines(names=names, colors=C_ACTIONS[: len(names)]), static=True)
    _send(rec, "q", idx, rr.Scalars.columns(scalars=ep.q))
    rec.log("action", rr.SeriesPoints(names=_action_legend(names)), static=True)
    _send(rec, "action", idx, rr.Scalars.columns(scalars=ep.action.astype(float)))
    for key in ("epsilon", "alpha", "exploratory"):
        _send(rec, f"policy/{key}", idx, rr.Scalars.columns(scalars=getattr(ep, key).astype(float)))
    rec.log(
        "policy/exploratory", rr.SeriesPoints(names="exploratory", marker_sizes=2.0), static=True
    )

    if ep.phi.size:
        _send(rec, "features/phi", idx, [bar_chart_column(ep.phi)])


def episode_recording(ep: Episode) -> rr.RecordingStream:
    """A fresh recording (not yet bound to a sink) for one episode."""
    return rr.RecordingStream(APP_ID, recording_id=recording_id(ep))


def recording_id(ep: Episode) -> str:
    return f"trial_{ep.meta.trial:02d}_episode_{ep.meta.episode:04d}"


def send(rec: rr.RecordingStream, ep: Episode) -> None:
    """The arena and every column of ``ep``, flushed to the recording's sink."""
    log_arena(rec, ep.meta.arena)
    send_episode(rec, ep)
    rec.flush()


@contextmanager
def atomic_rrd(out: str | Path) -> Iterator[Path]:
    """A temporary name beside ``out`` to save to; renamed over ``out`` only on success.

    A failed or interrupted save leaves an existing ``out`` as it was and no stray file.
    """
    out = Path(out)
    fd, name = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".part")
    os.close(fd)
    tmp = Path(name)
    umask = os.umask(0o022)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would carry over to OUT.rrd
    try:
        yield tmp
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)


def replay(ep: Episode, *, save: str | Path | None = None) -> rr.RecordingStream:
    """Send ``ep`` to an .rrd file (``save``, written atomically) or else to a native
    viewer on 127.0.0.1 (started if none is there). Returns the recording, flushed (and,
    with ``save``, closed)."""
    rec = episode_recording(ep)
    bp = blueprint(len(ep.meta.actions))
    if save is None:
        from homing.records.serve import spawn_viewer

        rec.connect_grpc(spawn_viewer(), default_blueprint=bp)
        send(rec, ep)
        return rec
    with atomic_rrd(save) as tmp:
        rec.save(str(tmp), default_blueprint=bp)
        send(rec, ep)
        rec.disconnect()  # closes the file (footer written) before it is renamed
    return rec
