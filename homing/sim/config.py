"""Typed configuration of the simulated world: arena, objects, robot, camera, actions.

The values live in ``params.yaml`` (section ``world``); these models validate them and
check the geometry (home, start and objects inside the arena and clear of each other).
Lengths in metres, angles in degrees, wheel speeds in rad/s.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

import pydantic
from pydantic import Field

from homing.actions import action_set, misnamed
from homing.params import Strict

Positive = Annotated[float, Field(gt=0)]
Colour = Annotated[list[Annotated[float, Field(ge=0, le=1)]], Field(min_length=3, max_length=3)]


class Pose2D(Strict):
    """A planar pose: position on the floor and heading (0° = +x, counter-clockwise)."""

    x: float
    y: float
    yaw_deg: float = 0.0

    @property
    def yaw(self) -> float:
        return math.radians(self.yaw_deg)


class WallTexture(Strict):
    """A procedural pattern on one wall: a named pattern drawn in two colours."""

    pattern: str = Field(pattern="^(stripes|checker|waves|blobs|tiles|dots)$")
    colours: Annotated[list[Colour], Field(min_length=2, max_length=2)]
    scale: Positive = 1.0
    """Pattern repeats per 10 cm of wall."""


class ArenaConfig(Strict):
    size: Annotated[list[Positive], Field(min_length=2, max_length=2)] = [1.15, 1.0]
    """Inner floor size x, y (paper section V: 1.15 × 1 m)."""
    wall_height: Positive = 0.2
    wall_thickness: Positive = 0.02
    texture_px_per_m: Annotated[int, Field(ge=16, le=4096)] = 512
    texture_seed: int = 7
    floor: WallTexture
    walls: dict[str, WallTexture]
    """One texture per wall: keys south (y=0), east (x=max), north (y=max), west (x=0)."""

    @pydantic.field_validator("walls")
    @classmethod
    def _four_walls(cls, v: dict[str, WallTexture]) -> dict[str, WallTexture]:
        if sorted(v) != ["east", "north", "south", "west"]:
            raise ValueError("needs exactly the keys south, east, north, west")
        return v


class ConeConfig(Strict):
    x: float
    y: float
    radius: Positive = 0.035
    height: Positive = 0.10
    colours: Annotated[list[Colour], Field(min_length=2, max_length=2)]


class BallConfig(Strict):
    x: float
    y: float
    radius: Positive = 0.03
    colours: Annotated[list[Colour], Field(min_length=2, max_length=2)]


class TVConfig(Strict):
    x: float
    y: float
    yaw_deg: float = -90.0
    """Direction the screen faces."""
    width: Positive = 0.16
    depth: Positive = 0.04
    height: Positive = 0.11
    elevation: float = Field(0.02, ge=0)
    """Height of the box's bottom above the floor (on feet)."""
    colour: Colour = [0.15, 0.15, 0.17]
    picture_seed: int = 3

    @property
    def radius(self) -> float:
        """Radius of the circle that bounds the box's footprint."""
        return 0.5 * math.hypot(self.width, self.depth)

    def corners(self) -> list[tuple[float, float]]:
        """The four corners of the box's footprint on the floor."""
        c, s = math.cos(math.radians(self.yaw_deg)), math.sin(math.radians(self.yaw_deg))
        hd, hw = self.depth / 2, self.width / 2
        return [
            (self.x + c * dx - s * dy, self.y + s * dx + c * dy)
            for dx, dy in ((hd, hw), (hd, -hw), (-hd, -hw), (-hd, hw))
        ]

    def distance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the box's footprint (0 inside)."""
        c, s = math.cos(math.radians(self.yaw_deg)), math.sin(math.radians(self.yaw_deg))
        dx, dy = x - self.x, y - self.y
        u, v = c * dx + s * dy, -s * dx + c * dy  # in the box's frame
        return math.hypot(max(abs(u) - self.depth / 2, 0.0), max(abs(v) - self.width / 2, 0.0))


class ObjectsConfig(Strict):
    """The textured objects near home (section V, Fig. 4)."""

    cone: ConeConfig
    ball: BallConfig
    tv: TVConfig


class LightConfig(Strict):
    ambient: Colour = [0.45, 0.45, 0.45]
    direction: Annotated[list[float], Field(min_length=3, max_length=3)] = [0.3, 0.4, -1.0]
    colour: Colour = [0.6, 0.6, 0.6]


class RobotConfig(Strict):
    """Khepera II body and drive geometry."""

    diameter: Positive = 0.070
    height: Positive = 0.030
    wheel_radius: Positive = 0.0075
    axle: Positive = 0.052
    colour: Colour = [0.2, 0.2, 0.22]
    free_turning: bool = True
    """The wheels set the heading: a wall or object stops and slows the body's sliding but not
    its turning. False leaves the turn to PhysX's contact friction too, which pressed against
    a wall lets 6 turning actions turn 17 deg instead of 74, and 6 deg in a corner."""


class CameraConfig(Strict):
    """The forward-facing colour camera on top (size and field of view: our assumption)."""

    width: Annotated[int, Field(ge=8, le=1920)] = 160
    height: Annotated[int, Field(ge=8, le=1080)] = 120
    hfov_deg: Annotated[float, Field(gt=5, lt=170)] = 60.0
    mount_height: Positive = 0.04
    """Height of the optical centre above the floor."""
    mount_forward: float = 0.02
    """Offset of the optical centre ahead of the robot's centre."""
    near: Positive = 0.005
    far: Positive = 5.0
    shader: Literal["default", "minimal", "minimal_one_pass"] = "minimal_one_pass"
    """SAPIEN's camera shader. 'minimal' (no image-based lighting) renders about 2x faster than
    'default'; with its empty background filled as the default shader fills it, its images
    match the default's except for a few edge pixels. 'minimal_one_pass' renders the minimal
    shader's frames bit for bit without its composite pass (homing.sim.shaders; README, Speed)."""

    @property
    def fovy(self) -> float:
        """Vertical field of view in radians, from the horizontal one and the aspect ratio."""
        return 2 * math.atan(math.tan(math.radians(self.hfov_deg) / 2) * self.height / self.width)


class ActionsConfig(Strict):
    """Wheel speeds (left, right) in rad/s per action, each held for one control period: the
    paper's three, and the turns on the spot (``homing.actions.TURNS``) if given."""

    wheel_speeds: dict[str, Annotated[list[float], Field(min_length=2, max_length=2)]]
    control_period: Positive = 0.5
    physics_timestep: Positive = 0.05

    @pydantic.field_validator("wheel_speeds")
    @classmethod
    def _paper_actions(cls, v: dict[str, list[float]]) -> dict[str, list[float]]:
        if problem := misnamed(v):
            raise ValueError(problem)
        return v

    @pydantic.model_validator(mode="after")
    def _whole_substeps(self) -> ActionsConfig:
        n = self.control_period / self.physics_timestep
        if abs(n - round(n)) > 1e-6 or round(n) < 1:
            raise ValueError("control_period must be a whole multiple of physics_timestep")
        return self

    @property
    def substeps(self) -> int:
        return round(self.control_period / self.physics_timestep)

    @property
    def names(self) -> tuple[str, ...]:
        """The robot's actions in index order (``homing.actions.action_set``)."""
        return action_set(self.wheel_speeds)

    def only(self, names: list[str]) -> ActionsConfig:
        """These actions with only ``names`` of them: the set one configuration acts with."""
        speeds = {a: self.wheel_speeds[a] for a in names}
        return self.model_copy(update={"wheel_speeds": speeds})

    def wheels(self, action: int) -> tuple[float, float]:
        left, right = self.wheel_speeds[self.names[action]]
        return left, right


class WorldConfig(Strict):
    """Everything the simulator needs: section ``world`` of params.yaml."""

    arena: ArenaConfig
    objects: ObjectsConfig
    light: LightConfig = LightConfig()
    robot: RobotConfig = RobotConfig()
    camera: CameraConfig = CameraConfig()
    actions: ActionsConfig
    home: Pose2D
    """The home point; the stored views face it (section IV-B)."""
    start: Pose2D
    """The training start, from which home is not in view (section V)."""
    max_episode_steps: Annotated[int, Field(ge=1)]
    """Step limit that truncates an episode (the paper gives none): the env's ``TimeLimit``."""
    contact_friction: Annotated[float, Field(ge=0.0, le=2.0)] = 0.3
    """Friction between the robot and walls or objects (PhysX's default, 0.3). A turn pressed
    into a corner is then mostly pinned; 0 lets the robot slide and turn free, but learned
    worse (docs/notebook.md, 2026-12-12, five stored views and the stall cost)."""

    def obstacles(self) -> list[tuple[str, float, float, float]]:
        """(name, x, y, radius) of each object's footprint."""
        o = self.objects
        return [
            ("cone", o.cone.x, o.cone.y, o.cone.radius),
            ("ball", o.ball.x, o.ball.y, o.ball.radius),
            ("tv", o.tv.x, o.tv.y, o.tv.radius),
        ]

    def home_in_view(self, x: float, y: float, yaw: float) -> bool:
        """Whether the home point is inside the camera's horizontal field of view at the pose."""
        bearing = math.atan2(self.home.y - y, self.home.x - x) - yaw
        bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
        return abs(bearing) <= math.radians(self.camera.hfov_deg) / 2

    def pose_problem(self, x: float, y: float) -> str | None:
        """Why the robot cannot stand at (x, y), or None if it can."""
        r = self.robot.diameter / 2
        sx, sy = self.arena.size
        if not (r <= x <= sx - r and r <= y <= sy - r):
            return (
                f"({x:.3f}, {y:.3f}) is outside the arena "
                f"(0..{sx} × 0..{sy} less the robot radius {r})"
            )
        for name, ox, oy, gap in self._clearances(x, y):
            if gap < r:
                return f"({x:.3f}, {y:.3f}) overlaps the {name} at ({ox:.3f}, {oy:.3f})"
        return None

    def _clearances(self, x: float, y: float) -> list[tuple[str, float, float, float]]:
        """(name, x, y, distance from (x, y) to the object's footprint) for each object."""
        o = self.objects
        return [
            ("cone", o.cone.x, o.cone.y, math.hypot(x - o.cone.x, y - o.cone.y) - o.cone.radius),
            ("ball", o.ball.x, o.ball.y, math.hypot(x - o.ball.x, y - o.ball.y) - o.ball.radius),
            ("tv", o.tv.x, o.tv.y, o.tv.distance(x, y)),
        ]

    def clearance(self, x: float, y: float) -> float:
        """Distance from (x, y) to the nearest wall or object footprint."""
        sx, sy = self.arena.size
        walls = min(x, y, sx - x, sy - y)
        return min(walls, *(gap for *_, gap in self._clearances(x, y)))

    @pydantic.model_validator(mode="after")
    def _geometry(self) -> WorldConfig:
        sx, sy = self.arena.size
        o = self.objects
        footprints = {
            "cone": [
                (o.cone.x + dx, o.cone.y + dy)
                for dx, dy in (
                    (o.cone.radius, 0),
                    (-o.cone.radius, 0),
                    (0, o.cone.radius),
                    (0, -o.cone.radius),
                )
            ],
            "ball": [
                (o.ball.x + dx, o.ball.y + dy)
                for dx, dy in (
                    (o.ball.radius, 0),
                    (-o.ball.radius, 0),
                    (0, o.ball.radius),
                    (0, -o.ball.radius),
                )
            ],
            "tv": o.tv.corners(),
        }
        for name, points in footprints.items():
            if not all(-1e-9 <= px <= sx + 1e-9 and -1e-9 <= py <= sy + 1e-9 for px, py in points):
                raise ValueError(
                    f"objects.{name} does not fit inside the arena (0..{sx} × 0..{sy})"
                )
        for key in ("home", "start"):
            pose: Pose2D = getattr(self, key)
            problem = self.pose_problem(pose.x, pose.y)
            if problem:
                raise ValueError(f"{key}: {problem}")
        return self
