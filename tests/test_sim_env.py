"""The Gymnasium environment: its API, stored views, determinism across processes."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from homing.sim import ENV_ID
from homing.sim.snapshots import capture, stored_view_poses
from tests.conftest import PARAMS_FILE, ROOT


@pytest.mark.slow
def test_gymnasium_make_builds_it_from_params_and_passes_check_env():
    env = gym.make(ENV_ID, params=PARAMS_FILE)
    check_env(env.unwrapped, skip_render_check=False)
    obs, info = env.reset(seed=0)
    cam = env.unwrapped.cfg.camera
    assert obs.shape == (cam.height, cam.width, 3) and obs.dtype == np.uint8
    assert set(info) >= {"pose", "step"}
    _, reward, terminated, truncated, _ = env.step(2)
    assert (reward, terminated, truncated) == (0.0, False, False)  # NoTask until JDM plugs in
    env.close()


def test_the_step_limit_is_the_registered_time_limit(world_cfg):
    from homing.sim import make_env

    env = make_env(world_cfg.model_copy(update={"max_episode_steps": 3}))
    assert env.spec.max_episode_steps == 3
    for _ in range(2):  # the limit counts from each reset, not from the env's creation
        env.reset()
        flags = [env.step(0)[3] for _ in range(3)]
        assert flags == [False, False, True]
    env.close()


def test_stored_views_differ_from_each_other_and_from_the_start(env, world_cfg, params):
    env.reset()
    poses = stored_view_poses(world_cfg, params.snapshots)
    views = capture(env.world, poses)
    start, _ = env.reset()
    images = [*views, start]
    for i in range(len(images)):
        for j in range(i + 1, len(images)):
            diff = np.abs(images[i].astype(int) - images[j].astype(int)).mean()
            assert diff > 10, (i, j, diff)
    s = world_cfg.start
    assert not env.world.home_in_view(s.x, s.y, s.yaw)
    assert all(env.world.home_in_view(p.x, p.y, p.yaw) for p in poses)


ROLLOUT = """
import hashlib, sys
import numpy as np
from homing.sim import HomingEnv
from tests.conftest import world_params
env = HomingEnv(config=world_params(width=64, height=48))
h = hashlib.sha256()
obs, info = env.reset(seed=11)
actions = np.random.default_rng(11).integers(0, 3, 25)
for a in actions:
    obs, _, _, _, info = env.step(int(a))
    h.update(obs.tobytes()); h.update(np.asarray(info["pose"]).tobytes())
print(h.hexdigest())
"""


@pytest.mark.slow
def test_same_seed_same_images_and_poses_in_fresh_processes():
    run = lambda: subprocess.run(  # noqa: E731
        [sys.executable, "-c", ROLLOUT], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.strip()
    first, second = run(), run()
    assert len(first) == 64 and first == second


def test_no_vulkan_device_gives_one_clear_error(tmp_path):
    env = {**os.environ, "VK_ICD_FILENAMES": str(tmp_path / "none.json")}
    proc = subprocess.run(
        [
            sys.executable,
            "pipeline/snapshots.py",
            "--params",
            str(PARAMS_FILE),
            "--out",
            str(tmp_path / "out"),
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert "Vulkan" in lines[0] and "make setup" in lines[0]
    assert not (tmp_path / "out").exists()


def test_image_hash_is_not_trivial(env):
    # Guards the determinism test: different poses must give different images.
    a, _ = env.reset(options={"pose": (0.3, 0.3, 0.0)})
    b, _ = env.reset(options={"pose": (0.3, 0.3, 1.0)})
    assert hashlib.sha256(a.tobytes()).digest() != hashlib.sha256(b.tobytes()).digest()


def shaded(world_cfg, shader: str):
    return world_cfg.model_copy(
        update={"camera": world_cfg.camera.model_copy(update={"shader": shader})}
    )


def test_minimal_shader_renders_the_default_shaders_images(world_cfg):
    """The faster shader must not change what the robot sees (up to a few edge pixels)."""
    from homing.sim.world import World

    worlds = World(shaded(world_cfg, "default")), World(shaded(world_cfg, "minimal"))
    poses = [(0.2, 0.25, -2.36), (0.85, 0.6, 0.79), (0.3, 0.8, -0.5), (1.0, 0.3, 2.0)]
    frames = []
    for w in worlds:
        frames.append(np.stack([(w.place(*p), w.render())[1] for p in poses]))
    default, fast = frames
    grey = round(255 * world_cfg.light.ambient[0] ** (1 / 2.2))  # the default's empty background
    assert (default == grey).all(axis=-1).mean() > 0.01  # these views show some of it...
    differing = (default != fast).any(axis=-1).mean()
    assert differing < 1e-3  # ...and the minimal shader's frames fill it alike


def test_the_one_pass_shader_renders_the_minimal_shaders_frames_bit_for_bit(world_cfg):
    """Dropping the composite pass is a speed change only: every pixel, background too."""
    from homing.sim.world import World

    worlds = World(shaded(world_cfg, "minimal")), World(shaded(world_cfg, "minimal_one_pass"))
    rng = np.random.default_rng(5)
    poses = [(0.2, 0.25, -2.36), (0.85, 0.6, 0.79), (0.3, 0.8, -0.5), (0.6, 0.5, 3.1)]
    poses += [(rng.uniform(0.1, 0.7), rng.uniform(0.1, 0.6), rng.uniform(-3, 3)) for _ in range(8)]
    two, one = (np.stack([(w.place(*p), w.render())[1] for p in poses]) for w in worlds)
    background = (two == worlds[0]._background).all(axis=-1)
    assert 0.01 < background.mean() < 0.5  # the views show both the scene and empty background
    assert np.array_equal(one, two)


def test_the_one_pass_shader_refuses_a_minimal_shader_it_was_not_written_for():
    import sapien

    from homing.errors import SimError
    from homing.sim.shaders import one_pass_gbuffer

    minimal = (Path(sapien.__file__).parent / "vulkan_shader/minimal/gbuffer.frag").read_text()
    one_pass = one_pass_gbuffer(minimal)
    assert "outColorRaw" not in one_pass and "outPositionSegmentation" not in one_pass
    assert one_pass.count("outColor") == 2  # declared and written
    assert "samplerBRDFLUT" not in one_pass and "IBL(diffuseAlbedo" not in one_pass
    with pytest.raises(SimError, match="world.camera.shader: minimal"):
        one_pass_gbuffer(minimal.replace("outColorRaw", "outColour"))
    with pytest.raises(SimError, match="world.camera.shader: minimal"):
        one_pass_gbuffer(minimal.replace("color += diffuseIBL", "color -= diffuseIBL"))
