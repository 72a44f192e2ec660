"""What the learning stages share: their command line and their validated inputs."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from homing.experiment.build import load_thresholds, used_views
from homing.experiment.calibrate import FeaturesConfig
from homing.experiment.config import Variant
from homing.params import read_params, validate
from homing.sim.config import Pose2D, WorldConfig
from homing.sim.snapshots import load as load_snapshots
from homing.sim.snapshots import view_poses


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

    def view_poses(self, variant: Variant) -> list[Pose2D]:
        """The poses of the stored views the variant uses (``termination.views``)."""
        return used_views(variant, view_poses(self.views))

    def run_fields(self, variant: dict, out: Path, recorded: dict, log: dict) -> dict:
        """The RunSpec fields (bar ``trial``) every trial or evaluation of a stage shares."""
        return {
            "out": str(out),
            "world": self.world.model_dump(),
            "variant": variant,
            "features": self.features.model_dump(),
            "thresholds": self.thresholds,
            "snapshots": str(self.snapshots),
            "params": recorded,
            "log": log,
        }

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
