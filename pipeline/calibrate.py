"""Stage `calibrate`: JDM around home -> thresholds ψ, ψ′, the JDM map and Fig. 1."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from homing.analysis.calibration_figures import fig1_rotation, jdm_map
from homing.errors import exit_on_error
from homing.experiment import calibrate as cal
from homing.params import load_section
from homing.sim import snapshots
from homing.sim.config import WorldConfig
from homing.sim.scene import layout
from homing.sim.world import World
from homing.vision import HistogramBinner


@exit_on_error
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--snapshots", type=Path, default=Path("data/snapshots"))
    parser.add_argument("--out", type=Path, default=Path("data/calibration"))
    args = parser.parse_args()

    world_cfg = load_section(WorldConfig, "world", args.params)
    cfg = load_section(cal.CalibrateConfig, "calibrate", args.params)
    bin_size = load_section(cal.FeaturesConfig, "features", args.params).bin_size
    images, meta = snapshots.load(args.snapshots)
    views = snapshots.view_poses(meta["views"])

    world = World(world_cfg)
    binner = HistogramBinner(bin_size, images[0].shape)
    stored = np.stack([binner(img) for img in images])
    grid = cal.measure(world, binner, stored, cal.arena_grid(world, cfg), "arena grid")
    local = cal.measure(world, binner, stored, cal.local_grid(world, views, cfg), "near home")
    ray_poses, distances = cal.backoff_rays(world, views, cfg)
    rays = cal.measure(world, binner, stored, ray_poses.reshape(-1, 3), "back-off rays")
    turn_poses, angles = cal.full_turns(views, cfg)
    turns = cal.measure(world, binner, stored, turn_poses.reshape(-1, 3), "full turns")
    thresholds = cal.choose_thresholds(
        grid, local, rays, ray_poses.shape[:2], distances, views, cfg
    )
    thresholds["subsets"] = {
        cal.subset_key(sub): cal.choose_thresholds(
            grid.of_views(sub),
            local.of_views(sub),
            rays.of_views(sub),
            ray_poses.shape[:2],
            distances,
            [views[j] for j in sub],
            cfg,
            rays_of=sub,
        )
        for sub in cal.checked_subsets(cfg.view_subsets, len(views))
    }

    args.out.mkdir(parents=True, exist_ok=True)
    arrays = {
        "grid_poses": np.concatenate([grid.poses, local.poses]),
        "grid_jdm": np.concatenate([grid.jdm, local.jdm]),
        "ray_distances": distances,
        "ray_jdm": rays.jdm.reshape(*ray_poses.shape[:2], *rays.jdm.shape[1:]),
        "turn_angles": angles,
        "turn_jdm": turns.jdm.reshape(*turn_poses.shape[:2], *turns.jdm.shape[1:]),
    }
    np.savez_compressed(args.out / "jdm_map.npz", **arrays)
    (args.out / "thresholds.json").write_text(json.dumps(thresholds, indent=2) + "\n")
    fig1_rotation(arrays, thresholds, args.out / "fig1_rotation.png")
    jdm_map(arrays, thresholds, layout(world_cfg), meta["views"], args.out / "jdm_map.png")
    p = thresholds["psi"]
    print(
        f"calibrate: psi (sec. IV-E) {p['min_channel_view']['psi']:.4f}, "
        f"psi (Fig. 3) {p['min_view_mean']['psi']:.4f}, psi' {thresholds['psi_prime']:.4f}"
    )


if __name__ == "__main__":
    main()
