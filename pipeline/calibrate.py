"""Stage `calibrate`: JDM around home -> thresholds ψ, ψ′, the JDM map and Fig. 1."""

import argparse
from pathlib import Path

import numpy as np

from homing.analysis.calibration_figures import fig1_rotation, jdm_map
from homing.errors import exit_on_error
from homing.experiment.calibrate import calibrate
from homing.experiment.config import Params
from homing.files import atomic_write, write_json
from homing.sim.scene import layout
from homing.sim.snapshots import check_params, load


@exit_on_error
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, required=True)
    parser.add_argument("--snapshots", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()

    p = Params.load(args.params)
    check_params(load(args.snapshots)[1], p.world, p.snapshots, args.snapshots)
    thresholds, arrays = calibrate(p.world, p.features.bin_size, p.calibrate, args.snapshots)

    args.out.mkdir(parents=True, exist_ok=True)
    with atomic_write(args.out / "jdm_map.npz", "wb") as f:
        np.savez_compressed(f, **arrays)
    write_json(args.out / "thresholds.json", thresholds)
    fig1_rotation(arrays, thresholds, args.out / "fig1_rotation.png")
    views = load(args.snapshots)[1]["views"]
    jdm_map(arrays, thresholds, layout(p.world), views, args.out / "jdm_map.png")
    psi = thresholds["psi"]
    print(
        f"calibrate: psi (sec. IV-E) {psi['min_channel_view']['psi']:.4f}, "
        f"psi (Fig. 3) {psi['min_view_mean']['psi']:.4f}, psi' {thresholds['psi_prime']:.4f}"
    )


if __name__ == "__main__":
    main()
