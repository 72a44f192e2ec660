"""Check that SAPIEN finds a Vulkan device and renders a frame: ``python -m homing.sim.doctor``."""

from __future__ import annotations

import time

import numpy as np
import sapien

from homing.errors import exit_on_error
from homing.sim.world import _new_scene


@exit_on_error
def main() -> None:
    t0 = time.perf_counter()
    scene = _new_scene(0.01)
    scene.set_ambient_light([1.0, 1.0, 1.0])
    builder = scene.create_actor_builder()
    builder.add_box_visual(
        half_size=[0.1, 0.1, 0.1], material=sapien.render.RenderMaterial(base_color=[1, 0, 0, 1])
    )
    builder.build_static(name="box").set_pose(sapien.Pose([0.5, 0, 0]))
    cam = scene.add_camera("probe", 16, 12, 1.0, 0.01, 10.0)
    scene.update_render()
    cam.take_picture()
    rgb = cam.get_picture("Color")[..., :3]
    if not np.isfinite(rgb).all() or rgb[..., 0].max() <= 0:
        raise SystemExit("doctor: SAPIEN rendered an empty frame")
    print(
        f"doctor: SAPIEN {sapien.__version__} renders on the CPU ({time.perf_counter() - t0:.1f} s)"
    )


if __name__ == "__main__":
    main()
