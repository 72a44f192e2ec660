"""Stage `heldout`: the yardstick every run is measured on (start poses and catchment grid)."""

import argparse
from pathlib import Path

from tqdm import tqdm

from homing.errors import exit_on_error
from homing.experiment import heldout
from homing.experiment.config import Params
from homing.sim.snapshots import load, view_poses


@exit_on_error
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, required=True)
    parser.add_argument("--snapshots", type=Path, required=True, help="the snapshots stage's")
    parser.add_argument("--out", type=Path, required=True, help="the yardstick's JSON file")
    args = parser.parse_args()

    params = Params.load(args.params)
    _, meta = load(args.snapshots)
    views = view_poses(meta["views"])
    with tqdm(desc="shortest paths", unit="plan", leave=False) as bar:
        yardstick = heldout.build(params.world, views, params.heldout, lambda _: bar.update(1))
    heldout.write(args.out, yardstick)
    starts = yardstick["starts"]
    kinds = {k: sum(s["kind"] == k for s in starts) for k in heldout.KINDS}
    print(
        f"heldout: {kinds['heldout']} held-out starts, {kinds['abduction']} abductions, "
        f"{len(yardstick['catchment']['poses'])} catchment poses in {args.out}"
    )


if __name__ == "__main__":
    main()
