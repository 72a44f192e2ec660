"""Build the arena of the paper's experiment (section V, Fig. 4) in a SAPIEN scene.

A textured floor, four walls each with a texture of its own, and near home a cone, a
ball and a TV whose screen shows a picture. Walls and objects are static colliders; the
floor has no collider (the robot's height is locked, see robot.py). Builders are small
functions, one per kind of thing, in the manner of ManiSkill's ``actors/common.py``.
"""

from __future__ import annotations

import math

import numpy as np
import sapien

from homing.sim.config import WorldConfig
from homing.sim.textures import pattern, tv_picture, two_tone


def _material(
    rgb: np.ndarray | None = None, colour: list[float] | None = None
) -> sapien.render.RenderMaterial:
    """A matte material with a texture (RGB uint8) or a flat colour."""
    mat = sapien.render.RenderMaterial(roughness=0.9, metallic=0.0, specular=0.1)
    if rgb is not None:
        rgba = np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], axis=-1)
        mat.base_color_texture = sapien.render.RenderTexture2D(
            np.ascontiguousarray(rgba), "R8G8B8A8Unorm", srgb=True, address_mode="edge"
        )
        mat.base_color = [1.0, 1.0, 1.0, 1.0]
    else:
        mat.base_color = [*(colour or [0.5, 0.5, 0.5]), 1.0]
    return mat


def _mesh_entity(scene: sapien.Scene, name: str, shape: sapien.render.RenderShape) -> sapien.Entity:
    body = sapien.render.RenderBodyComponent()
    body.attach(shape)
    entity = sapien.Entity()
    entity.name = name
    entity.add_component(body)
    scene.add_entity(entity)
    return entity


def _quad(corner: np.ndarray, du: np.ndarray, dv: np.ndarray, mat: sapien.render.RenderMaterial):
    """A textured rectangle from ``corner`` spanned by ``du`` (texture u) and ``dv`` (v, up)."""
    verts = np.array([corner, corner + du, corner + du + dv, corner + dv], dtype=np.float32)
    normal = np.cross(du, dv)
    normals = np.repeat((normal / np.linalg.norm(normal))[None].astype(np.float32), 4, axis=0)
    uvs = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], dtype=np.float32)  # image row 0 is the top
    tris = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32)
    return sapien.render.RenderShapeTriangleMesh(verts, tris, normals, uvs, mat)


def _cone_shape(
    radius: float, height: float, mat: sapien.render.RenderMaterial, segments: int = 32
):
    """A cone standing on the floor: apex up, texture v along its slant."""
    a = np.linspace(0, 2 * np.pi, segments + 1)
    rim = np.stack([radius * np.cos(a), radius * np.sin(a), np.zeros_like(a)], axis=1)
    apex = np.repeat([[0.0, 0.0, height]], segments + 1, axis=0)
    verts = np.concatenate([rim, apex]).astype(np.float32)
    slope = radius / height
    normals = np.stack([np.cos(a), np.sin(a), np.full_like(a, slope)], axis=1)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.concatenate([normals, normals]).astype(np.float32)
    uvs = np.concatenate(
        [
            np.stack([a / (2 * np.pi), np.ones_like(a)], 1),
            np.stack([a / (2 * np.pi), np.zeros_like(a)], 1),
        ]
    ).astype(np.float32)
    i = np.arange(segments)
    n = segments + 1
    tris = np.stack([i, i + 1, n + i], axis=1).astype(np.uint32)
    return sapien.render.RenderShapeTriangleMesh(verts, tris, normals, uvs, mat)


def contact_material(friction: float) -> sapien.physx.PhysxMaterial:
    """The PhysX material of every collider: static = dynamic friction, PhysX's default
    restitution (0.1)."""
    return sapien.physx.PhysxMaterial(friction, friction, 0.1)


def _static_box(
    scene: sapien.Scene,
    name: str,
    center,
    half,
    friction: float,
    yaw: float = 0.0,
    colour=None,
    visual=True,
):
    builder = scene.create_actor_builder()
    builder.add_box_collision(half_size=half, material=contact_material(friction))
    if visual:
        builder.add_box_visual(half_size=half, material=_material(colour=colour))
    actor = builder.build_static(name=name)
    actor.set_pose(sapien.Pose(center, _yaw_quat(yaw)))
    return actor


def _yaw_quat(yaw: float) -> list[float]:
    """Quaternion (w, x, y, z) of a rotation by ``yaw`` about +z."""
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def add_lights(scene: sapien.Scene, cfg: WorldConfig) -> None:
    scene.set_ambient_light(cfg.light.ambient)
    scene.add_directional_light(cfg.light.direction, cfg.light.colour, shadow=False)


def add_floor_and_walls(scene: sapien.Scene, cfg: WorldConfig) -> None:
    a = cfg.arena
    sx, sy = a.size
    h, t = a.wall_height, a.wall_thickness
    seed = a.texture_seed
    floor = pattern(a.floor, sx, sy, a.texture_px_per_m, seed)
    floor_quad = _quad(np.zeros(3), np.array([sx, 0, 0]), np.array([0, sy, 0]), _material(floor))
    _mesh_entity(scene, "floor", floor_quad)
    # Inner faces, each seen from inside the arena with texture u running left to right.
    faces = {
        "south": (np.array([sx, 0, 0]), np.array([-sx, 0, 0])),
        "east": (np.array([sx, sy, 0]), np.array([0, -sy, 0])),
        "north": (np.array([0, sy, 0]), np.array([sx, 0, 0])),
        "west": (np.array([0, 0, 0]), np.array([0, sy, 0])),
    }
    up = np.array([0.0, 0.0, h])
    for i, (name, (corner, du)) in enumerate(faces.items()):
        tex = pattern(a.walls[name], float(np.linalg.norm(du)), h, a.texture_px_per_m, seed + 1 + i)
        _mesh_entity(scene, f"wall_{name}", _quad(corner, du, up, _material(tex)))
    # Colliders just outside the inner faces; invisible, since from inside the arena the
    # camera (below the wall tops) only ever sees the textured inner faces.
    boxes = {
        "south": ([sx / 2, -t / 2, h / 2], [sx / 2 + t, t / 2, h / 2]),
        "north": ([sx / 2, sy + t / 2, h / 2], [sx / 2 + t, t / 2, h / 2]),
        "west": ([-t / 2, sy / 2, h / 2], [t / 2, sy / 2, h / 2]),
        "east": ([sx + t / 2, sy / 2, h / 2], [t / 2, sy / 2, h / 2]),
    }
    for name, (centre, half) in boxes.items():
        _static_box(scene, f"wall_{name}_body", centre, half, cfg.contact_friction, visual=False)


def add_cone(scene: sapien.Scene, cfg: WorldConfig) -> None:
    c = cfg.objects.cone
    mat = _material(two_tone(c.colours, bands=4))
    entity = _mesh_entity(scene, "cone", _cone_shape(c.radius, c.height, mat))
    entity.set_pose(sapien.Pose([c.x, c.y, 0.0]))
    builder = scene.create_actor_builder()
    # A cylinder collider as wide as the base: the robot touches the cone at its base only.
    builder.add_cylinder_collision(
        pose=sapien.Pose([0, 0, c.height / 2], [math.sqrt(0.5), 0, math.sqrt(0.5), 0]),
        radius=c.radius,
        half_length=c.height / 2,
        material=contact_material(cfg.contact_friction),
    )
    builder.build_static(name="cone_body").set_pose(sapien.Pose([c.x, c.y, 0.0]))


def add_ball(scene: sapien.Scene, cfg: WorldConfig) -> None:
    b = cfg.objects.ball
    builder = scene.create_actor_builder()
    builder.add_sphere_collision(radius=b.radius, material=contact_material(cfg.contact_friction))
    builder.add_sphere_visual(radius=b.radius, material=_material(two_tone(b.colours, bands=6)))
    builder.build_static(name="ball").set_pose(
        sapien.Pose([b.x, b.y, b.radius], [0.8, 0.3, 0.4, 0.3])
    )


def add_tv(scene: sapien.Scene, cfg: WorldConfig) -> None:
    tv = cfg.objects.tv
    yaw = math.radians(tv.yaw_deg)
    half = [tv.depth / 2, tv.width / 2, tv.height / 2]  # box x axis = the way the screen faces
    zc = tv.elevation + tv.height / 2
    _static_box(
        scene, "tv", [tv.x, tv.y, zc], half, cfg.contact_friction, yaw=yaw, colour=tv.colour
    )
    if tv.elevation > 0:  # a stand under the box
        stand = [tv.depth / 3, tv.width / 4, tv.elevation / 2]
        _static_box(
            scene,
            "tv_stand",
            [tv.x, tv.y, tv.elevation / 2],
            stand,
            cfg.contact_friction,
            yaw=yaw,
            colour=tv.colour,
        )
    # The screen: a picture just in front of the box's front face, with a bezel margin.
    fwd = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    left = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
    sw, sh = tv.width * 0.86, tv.height * 0.8
    centre = np.array([tv.x, tv.y, zc]) + fwd * (tv.depth / 2 + 1e-3)
    corner = centre - left * (sw / 2) - np.array([0, 0, sh / 2])
    pic = tv_picture(160, round(160 * sh / sw), tv.picture_seed)
    screen = _quad(corner, left * sw, np.array([0, 0, sh]), _material(pic))
    _mesh_entity(scene, "tv_screen", screen)


def build_arena(scene: sapien.Scene, cfg: WorldConfig) -> None:
    """Add lights, floor, walls and the objects near home to ``scene``."""
    add_lights(scene, cfg)
    add_floor_and_walls(scene, cfg)
    add_cone(scene, cfg)
    add_ball(scene, cfg)
    add_tv(scene, cfg)


def layout(cfg: WorldConfig) -> dict:
    """The arena as plain data (for maps in logs and figures; no SAPIEN needed to read it)."""
    return {
        "arena": {"size": list(cfg.arena.size)},
        "objects": [
            {
                "name": n,
                "x": x,
                "y": y,
                "radius": r,
                **({"corners": cfg.objects.tv.corners()} if n == "tv" else {}),
            }
            for n, x, y, r in cfg.obstacles()
        ],
        "home": {"x": cfg.home.x, "y": cfg.home.y, "yaw": cfg.home.yaw},
        "start": {"x": cfg.start.x, "y": cfg.start.y, "yaw": cfg.start.yaw},
        "robot_radius": cfg.robot.diameter / 2,
    }
