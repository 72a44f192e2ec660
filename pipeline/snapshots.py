"""Stage `snapshots`: render the m stored views of home (section IV-B) into data/snapshots/."""

from __future__ import annotations

import argparse
from pathlib import Path

from homing.errors import exit_on_error
from homing.params import load_section
from homing.sim import snapshots
from homing.sim.config import WorldConfig
from homing.sim.world import World


@exit_on_error
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--out", type=Path, default=Path("data/snapshots"))
    args = parser.parse_args()

    world_cfg = load_section(WorldConfig, "world", args.params)
    snaps_cfg = load_section(snapshots.SnapshotsConfig, "snapshots", args.params)
    poses = snapshots.stored_view_poses(world_cfg, snaps_cfg)
    images = snapshots.capture(World(world_cfg), poses)
    snapshots.save(args.out, world_cfg, poses, images)
    print(f"snapshots: {len(images)} stored views -> {args.out}")


if __name__ == "__main__":
    main()
