"""What the learning stages share: the validated params, thresholds and stored views."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from homing.experiment.build import load_thresholds, thresholds_for, used_views
from homing.experiment.calibrate import check_calibrated
from homing.experiment.config import LogParams, Params, Variant
from homing.sim.config import Pose2D
from homing.sim.snapshots import check_params, view_poses
from homing.sim.snapshots import load as load_snapshots


def stage_parser(description: str | None) -> argparse.ArgumentParser:
    """The learning stages' command line: the three inputs every one of them reads."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--params", type=Path, required=True)
    parser.add_argument("--snapshots", type=Path, required=True, help="the snapshots stage's")
    parser.add_argument("--thresholds", type=Path, required=True, help="calibrate's thresholds")
    return parser


@dataclass(frozen=True)
class Inputs:
    """A learning stage's inputs, read and validated before any output is touched."""

    params: Params
    thresholds: dict
    """thresholds.json as calibrate wrote it."""
    views: list[dict]
    """The stored views' poses (stored_views.json)."""
    snapshots: Path

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> Inputs:
        return cls.load(args.params, args.snapshots, args.thresholds)

    @classmethod
    def load(cls, params: Path, snapshots: Path, thresholds: Path) -> Inputs:
        """Every input read and checked, against each other too: the stored views are those
        of params.yaml's world, the thresholds those of its calibrate section."""
        p = Params.load(params)
        _, meta = load_snapshots(snapshots)
        check_params(meta, p.world, p.snapshots, snapshots)
        calibrated = load_thresholds(thresholds)
        check_calibrated(calibrated, p.calibrate, len(meta["views"]), thresholds)
        return cls(p, calibrated, meta["views"], snapshots)

    def view_poses(self, variant: Variant) -> list[Pose2D]:
        """The poses of the stored views the variant uses (``termination.views``)."""
        return used_views(variant, view_poses(self.views))

    def recorded(self, variant: Variant, **sections: Any) -> dict[str, Any]:
        """What a run's results depend on: its fingerprint and the logs' params record."""
        return {
            "world": self.params.world.model_dump(),
            "features": variant.features.recorded(),
            "variant": variant.recorded(),
            **sections,
            "thresholds": self.thresholds,
            "stored_views": self.views,
        }

    def run_fields(
        self, variant: Variant, out: Path, recorded: dict, log: LogParams, max_episode_steps: int
    ) -> dict[str, Any]:
        """The RunSpec fields (bar ``trial``) every trial or evaluation of a stage shares."""
        world = self.params.world.model_copy(update={"max_episode_steps": max_episode_steps})
        return {
            "out": out,
            "world": world,
            "variant": variant,
            "thresholds": thresholds_for(variant, self.thresholds),
            "snapshots": self.snapshots,
            "params": recorded,
            "log": log,
        }
