"""The simulated world: a SAPIEN scene with the arena and the Khepera, stepped and rendered.

It knows nothing of learning or of image features: wheel speeds in, ground-truth pose and
camera image out.
"""

from __future__ import annotations

import cv2
import numpy as np
import sapien

from homing.errors import SimError
from homing.sim.config import WorldConfig
from homing.sim.robot import Khepera
from homing.sim.scene import build_arena
from homing.sim.shaders import shader_dir

SETUP_HINT = "run 'make setup' (it installs Mesa's lavapipe >= 24.3 for CPU rendering)"


# SAPIEN frees its renderer's shared resources with the last scene that uses them, and the
# first picture after that rebuilds them: about 6.5 s of lavapipe work (benchmarks/bench_env.py,
# "first picture"). One idle RenderSystem held for the process keeps them, so only a process's
# first World pays, not every World of an evaluation, a study or a test run.
_RENDER_KEEPALIVE: list[sapien.render.RenderSystem] = []


def _new_scene(timestep: float) -> sapien.Scene:
    try:
        if not _RENDER_KEEPALIVE:
            _RENDER_KEEPALIVE.append(sapien.render.RenderSystem())
        scene = sapien.Scene()
    except RuntimeError as err:  # raised when no Vulkan device (or too old a lavapipe) is found
        raise SimError(
            f"SAPIEN found no usable Vulkan rendering device ({err}); {SETUP_HINT}"
        ) from None
    scene.set_timestep(timestep)
    return scene


class World:
    """Arena + robot + camera for one configuration."""

    def __init__(self, cfg: WorldConfig):
        self.cfg = cfg
        self.scene = _new_scene(cfg.actions.physics_timestep)
        build_arena(self.scene, cfg)
        # Both are read when a camera is made. 8-bit colour comes out of the renderer already
        # rounded as we would round it, and reading it back costs 0.6 ms less than floats.
        sapien.render.set_camera_shader_dir(shader_dir(cfg.camera.shader))
        sapien.render.set_picture_format("Color", "r8g8b8a8unorm")
        self.robot = Khepera.build(self.scene, cfg.robot, cfg.camera, cfg.contact_friction)
        # The default shader paints empty background as the ambient light, gamma-encoded
        # (2.2); the minimal shaders leave it black (alpha 0), so it is filled here.
        ambient = np.float32(cfg.light.ambient) ** np.float32(1 / 2.2)
        self._background = (ambient * 255.0 + 0.5).astype(np.uint8)
        shape = (cfg.camera.height, cfg.camera.width, 3)
        self._background_image = np.ascontiguousarray(np.broadcast_to(self._background, shape))
        self.place(cfg.start.x, cfg.start.y, cfg.start.yaw)

    def place(self, x: float, y: float, yaw: float) -> None:
        """Put the robot at rest at (x, y, yaw); raises SimError for an impossible pose."""
        problem = self.cfg.pose_problem(x, y)
        if problem:
            raise SimError(f"cannot place the robot: {problem}")
        self.robot.set_pose(x, y, yaw)

    def act(self, action: int) -> None:
        """Hold the action's wheel speeds for one control period of physics steps."""
        v, omega = self.robot.speeds(*self.cfg.actions.wheels(action))  # once per action
        for _ in range(self.cfg.actions.substeps):
            self.robot.drive(v, omega)  # the heading turns within the period
            self.scene.step()
        self.robot.stop()

    def render(self) -> np.ndarray:
        """The robot camera's current view as an RGB uint8 array (H, W, 3)."""
        self.scene.update_render()
        cam = self.robot.camera
        cam.take_picture()
        rgba = cam.get_picture("Color")  # uint8 (set_picture_format above)
        rgb = cv2.cvtColor(rgba, cv2.COLOR_RGBA2RGB)  # a contiguous copy, 2x numpy's speed
        if self.cfg.camera.shader != "default":  # OpenCV's masked copy: 10x numpy's mask
            empty = cv2.compare(rgba[..., 3], 0, cv2.CMP_EQ)
            cv2.copyTo(self._background_image, empty, rgb)
        return rgb

    def pose(self) -> tuple[float, float, float]:
        return self.robot.pose()

    def home_in_view(self, x: float, y: float, yaw: float) -> bool:
        """Whether the home point lies inside the camera's horizontal field of view."""
        return self.cfg.home_in_view(x, y, yaw)
