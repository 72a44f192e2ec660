"""Stored views (section IV-B): m snapshots of home, same distance, different angles.

Each stored view is taken from ``distance`` metres before the home point, on a ray at
``home.yaw + angle``, with the robot facing the home point.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import cv2
import numpy as np
from pydantic import ConfigDict, Field, model_validator

from homing.errors import HomingError
from homing.files import damaged, read_json, read_png, write_bytes, write_json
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


class _Record(Strict):
    # Every key required (a file is complete or damaged), exact types.
    model_config = ConfigDict(strict=True, allow_inf_nan=False)


class _PoseRecord(_Record):
    x: float
    y: float
    yaw_deg: float


class _ViewRecord(_PoseRecord):
    file: Annotated[str, Field(pattern=r"^view_[0-9]+\.png$")]


class _CameraRecord(_Record):
    width: Annotated[int, Field(ge=8, le=1920)]
    height: Annotated[int, Field(ge=8, le=1080)]
    hfov_deg: float
    mount_height: float
    mount_forward: float
    near: float
    far: float
    shader: str
    fovy_deg: float


class StoredViewsFile(Strict):
    """The schema of ``stored_views.json``."""

    model_config = ConfigDict(strict=True)
    home: _PoseRecord
    views: Annotated[list[_ViewRecord], Field(min_length=1, max_length=16)]
    camera: _CameraRecord


def save(out: Path, world: WorldConfig, poses: list[Pose2D], images: list[np.ndarray]) -> None:
    """Write ``view_J.png`` per stored view, then ``stored_views.json`` with poses and camera
    (each file atomically: a finished stored_views.json means every view is there)."""
    out.mkdir(parents=True, exist_ok=True)
    for j, img in enumerate(images):
        name = f"view_{j}.png"
        ok, png = cv2.imencode(".png", cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
        if not ok:
            raise HomingError(f"could not encode {out / name}")
        write_bytes(out / name, png.tobytes())
    write_json(out / "stored_views.json", describe(world, poses))


def describe(world: WorldConfig, poses: list[Pose2D]) -> dict:
    """``stored_views.json`` of the views at ``poses``: home, each view's file and pose, camera."""
    cam = world.camera
    return {
        "home": world.home.model_dump(),
        "views": [
            {"file": f"view_{j}.png", "x": p.x, "y": p.y, "yaw_deg": p.yaw_deg}
            for j, p in enumerate(poses)
        ],
        "camera": {**cam.model_dump(), "fovy_deg": math.degrees(cam.fovy)},
    }


def check_params(meta: dict, world: WorldConfig, snaps: SnapshotsConfig, out: Path) -> None:
    """Stored views rendered for these params' world and snapshots sections: else one line
    (damaged, or rendered before params.yaml changed): re-run the snapshots stage."""
    expected = describe(world, stored_view_poses(world, snaps))
    if meta != expected:
        diff = next(k for k in expected if meta.get(k) != expected[k])
        raise damaged(
            Path(out) / "stored_views.json",
            f"its {diff} differ from what params.yaml's world and snapshots sections give",
            "snapshots",
        )


def view_poses(views: list[dict]) -> list[Pose2D]:
    """The stored views' poses from ``stored_views.json``'s ``views`` records."""
    return [Pose2D(x=v["x"], y=v["y"], yaw_deg=v["yaw_deg"]) for v in views]


def load(out: Path) -> tuple[list[np.ndarray], dict]:
    """Read the stored views back: RGB images and the JSON metadata, every file checked
    (one line naming a damaged one: re-run the snapshots stage)."""
    meta_path = Path(out) / "stored_views.json"
    if not meta_path.is_file():
        raise HomingError(f"{meta_path}: no stored views; run `dvc repro snapshots` first")
    meta = read_json(meta_path, "snapshots", StoredViewsFile)
    names = [v["file"] for v in meta["views"]]
    if names != [f"view_{j}.png" for j in range(len(names))]:
        raise damaged(meta_path, f"views name the files {names}, not view_0.png, ...", "snapshots")
    shape = (meta["camera"]["height"], meta["camera"]["width"], 3)
    images = []
    for v in meta["views"]:
        path = Path(out) / v["file"]
        img = read_png(path, "snapshots")
        if img.shape != shape:
            raise damaged(
                path,
                f"{img.shape[1]}x{img.shape[0]} pixels, but {meta_path} "
                f"says the camera is {shape[1]}x{shape[0]}",
                "snapshots",
            )
        images.append(img)
    return images, meta
