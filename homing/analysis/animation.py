"""A picture of learning: episodes of one trial replayed side by side as an animated GIF.

Each frame shows what the robot saw (the logged camera JPEG), the min_j JDM-bar so far against
ψ, and the top-down map with the route so far; earlier episodes' routes stay on the map in grey,
so the last frame sets the early route beside the late one. All episodes share one step stride,
so a long early episode also plays longer than a short late one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import imageio.v3 as iio  # noqa: E402
import matplotlib.patches as mpatches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from homing.analysis.arena_map import draw_arena  # noqa: E402
from homing.errors import HomingError  # noqa: E402
from homing.records import read_episode  # noqa: E402
from homing.records.reader import decode_jpeg  # noqa: E402

DPI = 100
PATH_COLOUR = "tab:purple"
# The frame's plan, in pixels of a 760 x 360 frame (left, top, width, height); other sizes
# scale it. The camera keeps the logged 4:3 (1.6x the 160 x 120 log) and the map the arena's
# aspect. The camera costs most of a frame's bytes (a GIF frame is palette + LZW).
DESIGN = (760, 360)
CAMERA_BOX = (16, 44, 256, 192)
JDM_BOX = (58, 262, 214, 62)
MAP_BOX = (316, 44, 436, 300)


def _box(box: tuple[int, int, int, int]) -> list[float]:
    """Pixel box (left, top, width, height) of DESIGN → matplotlib's figure fractions."""
    (w, h), (left, top, bw, bh) = DESIGN, box
    return [left / w, 1 - (top + bh) / h, bw / w, bh / h]


@dataclass(frozen=True)
class Clip:
    """What the animation needs of one logged episode."""

    episode: int  # 0-based, as in the log's name
    poses: np.ndarray  # (T + 1, 3): the start pose, then the pose after each step
    jdm_min: np.ndarray  # (T,) min over stored views of JDM-bar, after each step
    jpeg: list[bytes]  # (T,) the camera image after each step
    home: bool  # terminated: the run's JDM termination test said home
    of: int | None  # episodes in the run, when the log's params say

    @property
    def steps(self) -> int:
        return len(self.jdm_min)


def load_clip(path: Path) -> Clip:
    """Read one episode log (poses, JDM-bar, JPEG bytes; the images stay undecoded)."""
    ep = read_episode(path, jpeg=True)
    if not len(ep):
        raise HomingError(f"{path}: episode has no steps; nothing to animate")
    if ep.jpeg is None:
        raise HomingError(
            f"{path}: no camera images in this log; record the run with images to animate it"
        )
    arena = ep.meta.arena or {}
    start = arena.get("start")
    first = [start["x"], start["y"], start["yaw"]] if start else ep.pose[0]
    of = (ep.meta.params.get("train") or {}).get("episodes")
    return Clip(
        episode=ep.meta.episode,
        poses=np.vstack([first, ep.pose]),
        jdm_min=ep.jdm_mean.min(axis=1),
        jpeg=ep.jpeg,
        home=bool(ep.terminated[-1]),
        of=int(of) if of is not None else None,
    )


def frame_rows(steps: int, stride: int) -> np.ndarray:
    """The step rows drawn as frames: every ``stride``-th from the first, and always the last."""
    return np.unique(np.r_[np.arange(0, steps, stride), steps - 1])


def stride_for(lengths: list[int], max_frames: int) -> int:
    """The smallest common stride that keeps the frames of all episodes near ``max_frames``."""
    return max(1, math.ceil(sum(lengths) / max(max_frames, 1)))


def learning_animation(
    episodes: list[Path],
    layout: dict,
    out: Path,
    *,
    views: list[dict] | None = None,
    fps: int = 8,
    max_frames: int = 64,
    hold: float = 2.0,
    size: tuple[int, int] = DESIGN,
) -> Path:
    """Render ``episodes`` (episode logs of one trial, in order) into the GIF ``out``.

    ``layout``: the arena (``EpisodeMeta.arena``); ``views``: the stored-view poses drawn on the
    map (default: the layout's). About ``max_frames`` frames at ``fps``; the last frame of each
    episode, captioned with its outcome, is held ``hold`` seconds. ``size``: (width, height) px.
    The same logs give the same bytes.
    """
    if not episodes:
        raise HomingError("learning_animation: no episode logs given")
    if fps < 1:
        raise HomingError(f"learning_animation: fps must be >= 1, got {fps}")
    clips = [load_clip(Path(p)) for p in episodes]
    stride = stride_for([c.steps for c in clips], max_frames)
    frames, durations = [], []
    views = layout.get("stored_views") if views is None else views
    with _Canvas(layout, views, size, clips) as canvas:
        for k, clip in enumerate(clips):
            canvas.start(clip, clips[:k])
            rows = frame_rows(clip.steps, stride)
            for row in rows:
                frames.append(canvas.draw(clip, int(row)))
                durations.append(1000 * (hold if row == rows[-1] else 1 / fps))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")  # an earlier GIF survives a failed write
    # loop=0: play forever. Pillow stores durations in 10 ms units; it writes no timestamp.
    iio.imwrite(part, np.stack(frames), extension=".gif", duration=durations, loop=0)
    part.replace(out)
    return out


def caption(clip: Clip, row: int) -> str:
    """'episode 1 of 500: step 37, min JDM-bar 0.214'; on the last step, the outcome."""
    name = f"episode {clip.episode + 1}" + (f" of {clip.of}" if clip.of else "")
    if row < clip.steps - 1:
        return f"{name}: step {row + 1}, min JDM-bar {clip.jdm_min[row]:.3f}"
    end = "reached home" if clip.home else "did not reach home"
    return f"{name}: {end} after {clip.steps} steps, min JDM-bar {clip.jdm_min[row]:.3f}"


class _Canvas:
    """One matplotlib figure, redrawn per frame: camera, JDM-bar strip below it, arena map."""

    def __init__(
        self, layout: dict, views: list[dict] | None, size: tuple[int, int], clips: list[Clip]
    ) -> None:
        w, h = size
        self.size = size
        self.fig = plt.figure(figsize=(w / DPI, h / DPI), dpi=DPI)
        self.title = self.fig.text(0.5, 1 - 16 / DESIGN[1], "", ha="center", va="center")
        self.title.set_fontsize(10)

        self.cam = self.fig.add_axes(_box(CAMERA_BOX))
        self.cam.set_axis_off()
        self.cam.set_title("camera", fontsize=8, pad=3)
        self.image = None

        # One scale for every episode, so a short late episode looks short beside an early one.
        self.jdm = ax = self.fig.add_axes(_box(JDM_BOX))
        psi = (layout.get("thresholds") or {}).get("psi")
        values = np.concatenate([c.jdm_min for c in clips] + ([[psi]] if psi else []))
        values = np.clip(values, 1e-4, None)  # a log axis: JDM is 0 only on the stored view itself
        lo, hi = float(values.min()) / 1.5, float(values.max()) * 1.5
        ax.set_yscale("log")
        ax.set_ylim(lo, max(hi, lo * 10))
        ax.set_xlim(0, max(max(c.steps for c in clips), 2))
        if psi:
            ax.axhline(psi, color="tab:red", ls="--", lw=0.9)
            ax.annotate("ψ (home)", (0, psi), xytext=(2, 2), textcoords="offset points", fontsize=6)
        (self.trace,) = ax.plot([], [], color=PATH_COLOUR, lw=1.2, zorder=3)
        ax.tick_params(labelsize=6, pad=1)
        ax.set_xlabel("step", fontsize=7, labelpad=1)
        ax.set_ylabel("min JDM-bar", fontsize=7, labelpad=1)
        ax.grid(alpha=0.3, which="both", lw=0.4)

        self.map = self.fig.add_axes(_box(MAP_BOX))
        draw_arena(self.map, layout, views)
        self.map.set_xlabel("")
        self.map.set_ylabel("")
        self.map.tick_params(labelsize=6, pad=1)
        self.map.set_title("top-down map (m): ★ home, red: stored views", fontsize=8, pad=3)
        (self.path,) = self.map.plot([], [], color=PATH_COLOUR, lw=1.4, zorder=7)
        self.radius = r = float(layout.get("robot_radius", 0.035))
        self.robot = mpatches.Circle((0, 0), r, fc=(1, 1, 1, 0.5), ec=PATH_COLOUR, lw=1.5, zorder=9)
        self.map.add_patch(self.robot)
        (self.heading,) = self.map.plot([], [], color=PATH_COLOUR, lw=1.5, zorder=10)
        self.ghosts: list = []

    def __enter__(self) -> _Canvas:
        return self

    def __exit__(self, *exc) -> None:
        plt.close(self.fig)

    def start(self, clip: Clip, earlier: list[Clip]) -> None:
        """A new episode: the earlier episodes' routes and JDM-bar traces stay, in grey."""
        for g in self.ghosts:
            g.remove()
        grey = {"color": "0.55", "lw": 0.9, "alpha": 0.7}
        self.ghosts = [self.map.plot(*c.poses[:, :2].T, zorder=6, **grey)[0] for c in earlier]
        self.ghosts += [
            self.jdm.plot(np.arange(1, c.steps + 1), c.jdm_min, zorder=2, **grey)[0]
            for c in earlier
        ]
        if earlier:
            names = ", ".join(f"episode {c.episode + 1}" for c in earlier)
            self.ghosts.append(
                self.map.legend(
                    [self.path, self.ghosts[0]],
                    [f"episode {clip.episode + 1}", names],
                    loc="lower right",
                    fontsize=6,
                    framealpha=0.85,
                )
            )

    def draw(self, clip: Clip, row: int) -> np.ndarray:
        """The frame after step ``row``: (H, W, 3) uint8."""
        img = decode_jpeg(clip.jpeg[row])
        if self.image is None:
            self.image = self.cam.imshow(img, interpolation="nearest")
        else:
            self.image.set_data(img)
        self.trace.set_data(np.arange(1, row + 2), clip.jdm_min[: row + 1])
        xy = clip.poses[: row + 2, :2]
        self.path.set_data(xy[:, 0], xy[:, 1])
        x, y, yaw = clip.poses[row + 1]
        self.robot.center = (x, y)
        tip = 1.6 * self.radius
        self.heading.set_data([x, x + tip * math.cos(yaw)], [y, y + tip * math.sin(yaw)])
        self.title.set_text(caption(clip, row))
        self.fig.canvas.draw()
        frame = np.asarray(self.fig.canvas.buffer_rgba())[..., :3]
        if frame.shape[:2] != self.size[::-1]:
            raise HomingError(f"learning_animation: size {self.size} is not whole pixels at {DPI}")
        return frame.copy()
