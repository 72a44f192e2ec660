"""The Khepera II: a 70 mm × 30 mm cylinder with differential drive and a camera on top.

The body is one dynamic PhysX rigid body whose height and tilt are locked (it can only
slide on the floor and turn about z), with gravity off and no floor collider. Before every
physics step its planar velocity is set from the two wheel speeds by differential-drive
kinematics; PhysX contacts then stop it at walls and objects instead of letting it pass
through, be teleported or tip over; contact friction (``world.contact_friction``) slows its
sliding along them, and, unless ``robot.free_turning``, its turning too. A wheeled
articulation would add wheel-floor friction, which the paper's discrete actions do not need.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sapien

from homing.sim.config import CameraConfig, RobotConfig
from homing.sim.scene import contact_material


def yaw_of(q: np.ndarray) -> float:
    """Heading of a quaternion (w, x, y, z) that rotates about z only."""
    w, x, y, z = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


@dataclass
class Khepera:
    """The robot's body, its PhysX component and its mounted camera."""

    cfg: RobotConfig
    entity: sapien.Entity
    body: sapien.physx.PhysxRigidDynamicComponent
    camera: sapien.render.RenderCameraComponent

    @classmethod
    def build(
        cls, scene: sapien.Scene, cfg: RobotConfig, cam: CameraConfig, friction: float
    ) -> Khepera:
        r, h = cfg.diameter / 2, cfg.height
        builder = scene.create_actor_builder()
        builder.set_physx_body_type("dynamic")
        upright = sapien.Pose(
            [0, 0, 0], [math.sqrt(0.5), 0, math.sqrt(0.5), 0]
        )  # cylinder axis x -> z
        builder.add_cylinder_collision(
            pose=upright, radius=r, half_length=h / 2, material=contact_material(friction)
        )
        builder.add_cylinder_visual(
            pose=upright,
            radius=r,
            half_length=h / 2,
            material=sapien.render.RenderMaterial(base_color=[*cfg.colour, 1.0]),
        )
        entity = builder.build(name="khepera")
        body = entity.find_component_by_type(sapien.physx.PhysxRigidDynamicComponent)
        body.set_locked_motion_axes([False, False, True, True, True, False])
        body.set_disable_gravity(True)
        body.set_linear_damping(0.0)
        body.set_angular_damping(0.0)
        body.set_sleep_threshold(0.0)  # a sleeping body ignores the velocities we set
        if cfg.free_turning:
            # Contact friction acts on the body's spin through its z inertia; made huge, the
            # friction can no longer slow the turn the wheels command (velocities are set
            # before every physics step, so inertia matters only for how contacts push).
            ixx, iyy, izz = body.inertia
            body.set_inertia(np.array([ixx, iyy, izz * 1e6], dtype=np.float32))
        mount = sapien.Pose([cam.mount_forward, 0.0, cam.mount_height - h / 2])
        camera = scene.add_mounted_camera(
            "camera", entity, mount, cam.width, cam.height, cam.fovy, cam.near, cam.far
        )
        return cls(cfg, entity, body, camera)

    @property
    def z(self) -> float:
        return self.cfg.height / 2 + 1e-3

    def set_pose(self, x: float, y: float, yaw: float) -> None:
        """Place the robot (at rest) at a planar pose."""
        self.entity.set_pose(
            sapien.Pose([x, y, self.z], [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
        )
        self.body.set_linear_velocity([0.0, 0.0, 0.0])
        self.body.set_angular_velocity([0.0, 0.0, 0.0])

    def pose(self) -> tuple[float, float, float]:
        """Ground-truth (x, y, yaw) of the body centre."""
        p = self.entity.pose
        return float(p.p[0]), float(p.p[1]), yaw_of(p.q)

    def speeds(self, left: float, right: float) -> tuple[float, float]:
        """Forward speed (m/s) and turn rate (rad/s) of wheel speeds (rad/s): differential drive."""
        v = self.cfg.wheel_radius * (left + right) / 2
        omega = self.cfg.wheel_radius * (right - left) / self.cfg.axle
        return v, omega

    def drive(self, v: float, omega: float) -> None:
        """Set the body's velocity for the next physics step: ``v`` along its heading now."""
        yaw = yaw_of(self.entity.pose.q)
        self.body.set_linear_velocity([v * math.cos(yaw), v * math.sin(yaw), 0.0])
        self.body.set_angular_velocity([0.0, 0.0, omega])

    def stop(self) -> None:
        self.body.set_linear_velocity([0.0, 0.0, 0.0])
        self.body.set_angular_velocity([0.0, 0.0, 0.0])
