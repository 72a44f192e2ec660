"""What the learning stages share: their command line and their validated inputs."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from homing.experiment.build import load_thresholds
from homing.experiment.calibrate import FeaturesConfig
from homing.params import read_params, validate
from homing.sim.config import Pose2D, WorldConfig
from homing.sim.snapshots import load as load_snapshots


def stage_parser(description: str) -> argparse.ArgumentParser:
    """--params, --snapshots and --thresholds, with the pipeline's paths as defaults."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--snapshots", type=Path, default=Path("data/snapshots"))
    parser.add_argument("--thresholds", type=Path, default=Path("data/calibration/thresholds.json"))
    return parser


@dataclass(frozen=True)
class Inputs:
    params: dict
    world: WorldConfig
    features: FeaturesConfig
    thresholds: dict
    views: list[dict]
    """The stored views' poses (stored_views.json)."""
    snapshots: Path

    @property
    def view_poses(self) -> list[Pose2D]:
        return [Pose2D(x=v["x"], y=v["y"], yaw_deg=v["yaw_deg"]) for v in self.views]

    def recorded(self, variant: dict, **sections: Any) -> dict:
        """What a run's results depend on: its fingerprint and the logs' params record."""
        return {
            "world": self.world.model_dump(),
            "features": self.features.model_dump(),
            "variant": variant,
            **sections,
            "thresholds": self.thresholds,
            "stored_views": self.views,
        }


def load_inputs(args: argparse.Namespace) -> Inputs:
    """Read and validate params (world, features), thresholds and stored views."""
    params = read_params(args.params)
    world = validate(WorldConfig, params.get("world"), "world")
    features = validate(FeaturesConfig, params.get("features"), "features")
    thresholds = load_thresholds(args.thresholds)
    _, meta = load_snapshots(args.snapshots)
    return Inputs(params, world, features, thresholds, meta["views"], args.snapshots)
