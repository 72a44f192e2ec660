"""Plausible fake episodes for tests, benchmarks and demos (no simulator needed).

Images are crops of a textured panorama (stripes + smooth noise, like the arena's walls),
so JPEG sizes are realistic; φ is an RBF of histogram differences to a few stored crops,
so it lies in (0, 1] with most values near 1, as in the real run.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from homing.records.writer import StepRecord
from homing.vision import histograms, jdm_to_views, rbf_features
from homing.vision.reward import RewardParts

BIN_SIZE = 3
"""b of the synthetic views' histograms (the paper's)."""
SIGMA = 0.01
"""One RBF width for every feature: the synthetic log needs plausible φ, not eq. 19's."""

ARENA_LAYOUT = {
    "arena": {"size": [1.15, 1.0]},
    "objects": [
        {"name": "cone", "x": 0.95, "y": 0.85, "radius": 0.035},
        {"name": "ball", "x": 1.02, "y": 0.7, "radius": 0.03},
        {"name": "tv", "x": 0.85, "y": 0.93, "radius": 0.085},
    ],
    "home": {"x": 0.85, "y": 0.72, "yaw": 0.785},
    "stored_views": [
        {"x": 0.73, "y": 0.66, "yaw": 0.52},
        {"x": 0.77, "y": 0.64, "yaw": 0.785},
        {"x": 0.80, "y": 0.61, "yaw": 1.05},
    ],
    "thresholds": {"psi": 0.035, "psi_prime": 0.05},
}
"""A layout in the shape RunMeta.arena expects (numbers like params.yaml's world)."""


def _smooth(rng: np.random.Generator, h: int, w: int, cells: int) -> np.ndarray:
    """Value noise in [0, 1]: a coarse grid upsampled bilinearly."""
    grid = rng.random((cells + 2, cells * w // h + 2))
    yi, xi = np.linspace(0, cells, h), np.linspace(0, cells * w // h, w)
    y0, x0 = yi.astype(int), xi.astype(int)
    fy, fx = (yi - y0)[:, None], (xi - x0)[None, :]
    top = grid[y0][:, x0] * (1 - fx) + grid[y0][:, x0 + 1] * fx
    bot = grid[y0 + 1][:, x0] * (1 - fx) + grid[y0 + 1][:, x0 + 1] * fx
    return top * (1 - fy) + bot * fy


def panorama(h: int = 120, w: int = 1920, seed: int = 0) -> np.ndarray:
    """A 360° strip of walls: four stripe patterns in two hues, shaded, with a little grain."""
    rng = np.random.default_rng(seed)
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    wall = (u * 4 // w).astype(int)
    period = np.array([28.0, 45.0, 20.0, 60.0])[wall]  # px; the arena's are wide
    mix = 0.5 + 0.5 * np.sign(np.sin(2 * np.pi * (u + 0.6 * v) / period))
    hues = rng.uniform(0.15, 0.9, (4, 2, 3))
    c0, c1 = hues[wall, 0], hues[wall, 1]
    img = c0 * (1 - mix[..., None]) + c1 * mix[..., None]
    floor = v > 0.62 * h  # the floor: a smooth, duller texture
    img[floor] = 0.35 + 0.3 * _smooth(rng, h, w, 8)[floor][:, None] * np.array([0.9, 0.8, 0.6])
    img *= (0.75 + 0.5 * _smooth(rng, h, w, 6))[..., None]
    img += rng.normal(0, 0.02, img.shape)
    return (np.clip(img, 0, 1) * 255).astype(np.uint8)


def view(pano: np.ndarray, yaw: float, width: int = 160) -> np.ndarray:
    """The crop of the panorama a camera with heading ``yaw`` sees (wraps around)."""
    w = pano.shape[1]
    start = int((yaw % (2 * np.pi)) / (2 * np.pi) * w)
    return np.take(pano, np.arange(start, start + width) % w, axis=1)


def steps(
    n_steps: int, *, m: int = 3, height: int = 120, width: int = 160, seed: int = 0
) -> Iterator[StepRecord]:
    """A wandering robot's episode; the last step is truncated."""
    rng = np.random.default_rng(seed)
    pano = panorama(height, width * 12, seed)
    stored_yaws = np.pi / 4 + np.linspace(-0.5, 0.5, m)
    stored = np.stack([histograms(view(pano, y, width), BIN_SIZE) for y in stored_yaws])
    x, y, yaw = 0.2, 0.25, -2.36
    prev = None
    for t in range(n_steps):
        a = int(rng.integers(3))
        yaw += (0.2, -0.2, 0.0)[a]
        x = float(np.clip(x + 0.015 * np.cos(yaw), 0.05, 1.1))
        y = float(np.clip(y + 0.015 * np.sin(yaw), 0.05, 0.95))
        # Sensor grain per frame: real frames never repeat exactly, and zstd would dedupe them.
        grain = rng.normal(0, 2.0, (height, width, 3))
        img = np.clip(view(pano, yaw, width) + grain, 0, 255).astype(np.uint8)
        hist = histograms(img, BIN_SIZE)
        j = jdm_to_views(hist, stored)
        mean = j.mean(axis=1)
        delta = 0.0 if prev is None else float(np.max(prev - mean))
        prev = mean
        q = rng.normal(-1.0, 0.3, 3)
        yield StepRecord(
            step=t,
            image=img,
            phi=rbf_features(hist[None] - stored, SIGMA).ravel(),
            action=a,
            reward=RewardParts(
                cost=-1.0, delta_jdm=delta, position=0.0, punishment=0.0, total=-1.0 + delta
            ),
            jdm=j,
            jdm_mean=mean,
            q=q,
            epsilon=0.5,
            alpha=0.05,
            exploratory=bool(rng.random() < 0.5),
            pose=(x, y, yaw),
            terminated=False,
            truncated=t == n_steps - 1,
        )
