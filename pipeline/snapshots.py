"""Stage `snapshots`: render the m stored views of home (section IV-B) into data/snapshots/."""

import argparse
from pathlib import Path

from homing.errors import exit_on_error
from homing.experiment.config import Params
from homing.sim import snapshots
from homing.sim.world import World


@exit_on_error
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()

    p = Params.load(args.params)
    poses = snapshots.stored_view_poses(p.world, p.snapshots)
    images = snapshots.capture(World(p.world), poses)
    snapshots.save(args.out, p.world, poses, images)
    print(f"snapshots: {len(images)} stored views -> {args.out}")


if __name__ == "__main__":
    main()
