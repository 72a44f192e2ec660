"""Stored views (section IV-B): m snapshots of home, same distance, different angles.

Each stored view is taken from ``distance`` metres before the home point, on a ray at
``home.yaw + angle``, with the robot facing the home point.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import cv2
import numpy as np
from pydantic import Field, model_validator

from homing.errors import HomingError
from homing.params import Strict
from homing.sim.config import Pose2D, WorldConfig
from homing.sim.world import World


class SnapshotsConfig(Strict):
    """Section ``snapshots`` of params.yaml."""

    m: Annotated[int, Field(ge=1, le=16)] = 3
    """Number of stored views (section V: m = 3)."""
    distance: Annotated[float, Field(gt=0)]
    """Distance of each stored view from the home point (not in the paper)."""
    angles_deg: list[float]
    """Directions of the views around the home heading (not in the paper)."""

    @model_validator(mode="after")
    def _one_angle_per_view(self) -> SnapshotsConfig:
        if len(self.angles_deg) != self.m:
            raise ValueError(f"angles_deg has {len(self.angles_deg)} angles but m = {self.m}")
        return self


def stored_view_poses(world: WorldConfig, snaps: SnapshotsConfig) -> list[Pose2D]:
    """The poses of the stored views, each facing the home point; checked to be reachable."""
    home = world.home
    poses = []
    for j, angle in enumerate(snaps.angles_deg):
        yaw = home.yaw + math.radians(angle)
        x, y = home.x - snaps.distance * math.cos(yaw), home.y - snaps.distance * math.sin(yaw)
        problem = world.pose_problem(x, y)
        if problem:
            raise HomingError(
                f"stored view {j} (snapshots.angles_deg[{j}] = {angle}): {problem}; "
                "change snapshots.distance or angles_deg"
            )
        poses.append(Pose2D(x=x, y=y, yaw_deg=math.degrees(yaw)))
    return poses


def capture(world: World, poses: list[Pose2D]) -> list[np.ndarray]:
    """Render the camera image (RGB uint8) at each pose."""
    images = []
    for p in poses:
        world.place(p.x, p.y, p.yaw)
        images.append(world.render())
    return images


def save(out: Path, world: WorldConfig, poses: list[Pose2D], images: list[np.ndarray]) -> None:
    """Write ``view_J.png`` per stored view and ``stored_views.json`` with poses and camera."""
    out.mkdir(parents=True, exist_ok=True)
    files = []
    for j, img in enumerate(images):
        name = f"view_{j}.png"
        if not cv2.imwrite(str(out / name), cv2.cvtColor(img, cv2.COLOR_RGB2BGR)):
            raise HomingError(f"could not write {out / name}")
        files.append(name)
    cam = world.camera
    meta = {
        "home": world.home.model_dump(),
        "views": [
            {"file": f, "x": p.x, "y": p.y, "yaw_deg": p.yaw_deg}
            for f, p in zip(files, poses, strict=True)
        ],
        "camera": {**cam.model_dump(), "fovy_deg": math.degrees(cam.fovy)},
    }
    (out / "stored_views.json").write_text(json.dumps(meta, indent=2) + "\n")


def view_poses(views: list[dict]) -> list[Pose2D]:
    """The stored views' poses from ``stored_views.json``'s ``views`` records."""
    return [Pose2D(x=v["x"], y=v["y"], yaw_deg=v["yaw_deg"]) for v in views]


def load(out: Path) -> tuple[list[np.ndarray], dict]:
    """Read the stored views back: RGB images and the JSON metadata."""
    meta_path = Path(out) / "stored_views.json"
    if not meta_path.is_file():
        raise HomingError(f"{meta_path}: no stored views; run 'dvc repro snapshots' first")
    meta = json.loads(meta_path.read_text())
    images = []
    for v in meta["views"]:
        img = cv2.imread(str(Path(out) / v["file"]), cv2.IMREAD_COLOR)
        if img is None:
            raise HomingError(
                f"{Path(out) / v['file']}: missing or unreadable; run 'dvc repro snapshots'"
            )
        images.append(cv2.cvtColor(img, cv2.COLOR_BGR2RGB))
    return images, meta
