"""Deep-RL baselines (homing/baselines): the training loop learns on a tiny problem, a seed
gives the same bytes, and a saved model drives the real env through reset / act."""

from __future__ import annotations

import math
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from homing.experiment.config import Params
from homing.experiment.inputs import Inputs
from tests.conftest import PARAMS_FILE, world_params

pytest.importorskip("stable_baselines3")

from homing.baselines import deep  # noqa: E402
from homing.params import validate  # noqa: E402
from homing.sim.config import Pose2D, WorldConfig  # noqa: E402
from homing.sim.snapshots import view_poses  # noqa: E402

PSI = (0.0099, 0.066)
"""(ψ, ψ′) of the project's calibration (min_view_mean, all views) at 160 × 120."""
NEAR = (0.15, 30.0)


def behind(view, back: float, turn_deg: float) -> tuple[float, float, float]:
    """A pose ``back`` metres behind a stored view along its line of sight, turned."""
    return (
        view.x - back * math.cos(view.yaw),
        view.y - back * math.sin(view.yaw),
        view.yaw + math.radians(turn_deg),
    )


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> Inputs:
    """The test params at 80 × 60 with their stored views captured into a snapshots dir."""
    from homing.sim import snapshots as snaps
    from homing.sim.world import World

    params = Params.load(PARAMS_FILE)
    world = validate(WorldConfig, world_params(width=80, height=60), "world")
    poses = snaps.stored_view_poses(world, params.snapshots)
    w = World(world)
    images = snaps.capture(w, poses)
    out = tmp_path_factory.mktemp("snapshots")
    snaps.save(out, world, poses, images)
    params = params.model_copy(update={"world": world})
    _, meta = snaps.load(out)
    return Inputs(
        params, {"near": {"radius_m": NEAR[0], "heading_deg": NEAR[1]}}, meta["views"], out
    )


def spec_for(inputs: Inputs, out: Path, kind: str, algo, budget: int, start, steps: int, **kw):
    v = inputs.params.trained()
    world = inputs.params.world.model_copy(
        update={
            "max_episode_steps": steps,
            "start": Pose2D(x=start[0], y=start[1], yaw_deg=math.degrees(start[2])),
        }
    )
    v = v.model_copy(update={"starts": v.starts.model_copy(update={"rule": "fixed"})})
    return deep.DeepSpec(
        trial=0,
        out=out,
        world=world,
        variant=v,
        thresholds=PSI,
        snapshots=inputs.snapshots,
        params={},
        log=inputs.params.train.log,
        kind=kind,
        algo=algo,
        seed=3,
        budget=budget,
        saves=2,
        near=NEAR,
        **kw,
    )


def greedy_episode(inputs: Inputs, spec: deep.DeepSpec, steps: int) -> tuple[bool, float]:
    """One episode of the model saved at ``steps`` from the spec's start, through the policy
    contract on a fresh evaluation env (σ fixed): (reached home, return)."""
    x = spec.experiment(1, 0, learn_sigma=False)
    policy = deep.load_policy(spec.out, steps, x.vision, deep.stored_images(spec))
    policy.reset()
    s = spec.world.start
    obs, info = x.env.reset(seed=0, options={"pose": (s.x, s.y, s.yaw)})
    total, terminated, truncated = 0.0, False, False
    while not (terminated or truncated):
        action = policy.act(obs, info)
        assert action in (0, 1, 2)
        obs, r, terminated, truncated, info = x.env.step(action)
        total += r
    x.env.close()
    return terminated, total


@pytest.mark.slow
def test_ppo_on_features_learns_to_get_home_from_a_start_near_it(small, tmp_path):
    # 8 cm behind the 0° stored view, turned 30° off it, 40 steps: of the constant actions
    # only Left_Forward gets home, random actions seldom do (1 in 5); the trained greedy
    # policy must, and the untrained one does not.
    start = behind(view_poses(small.views)[3], 0.08, 30.0)
    algo = deep.PPOConfig(n_steps=256, batch_size=64, n_epochs=10, learning_rate=1e-3)
    spec = spec_for(small, tmp_path / "ppo", "ppo_mlp", algo, 3072, start, 40)
    paths = deep.train(spec)
    assert [p.name for p in paths] == [
        "model_00000000.zip",
        "model_00001536.zip",
        "model_00003072.zip",
    ]
    home0, ret0 = greedy_episode(small, spec, 0)
    home1, ret1 = greedy_episode(small, spec, 3072)
    print(f"untrained: home={home0} return={ret0:.1f}; trained: home={home1} return={ret1:.1f}")
    assert not home0
    assert home1 and ret1 > ret0


def weights(path: Path) -> dict[str, bytes]:
    """The tensors an SB3 save holds (its zip's .pth members), as bytes."""
    import zipfile

    with zipfile.ZipFile(path) as z:
        return {n: z.read(n) for n in z.namelist() if n.endswith(".pth")}


@pytest.mark.slow
@pytest.mark.parametrize(
    "kind, algo",
    [
        ("ppo_mlp", deep.PPOConfig(n_steps=64, batch_size=32, n_epochs=2)),
        ("dqn_mlp", deep.DQNConfig(learning_starts=32, target_update_interval=50)),
        ("ppo_cnn", deep.PPOConfig(n_steps=32, batch_size=16, n_epochs=1)),
    ],
)
def test_a_seed_gives_the_same_files_byte_for_byte(small, tmp_path, kind, algo, monkeypatch):
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    start = behind(view_poses(small.views)[3], 0.10, 40.0)
    a = spec_for(small, tmp_path / "a", kind, algo, 192, start, 30, downsample=1)
    b = replace(a, out=tmp_path / "b")
    other = replace(a, out=tmp_path / "c", seed=a.seed + 1)
    runs = [deep.train(s) for s in (a, b, other)]
    final = [r[-1] for r in runs]
    assert weights(final[0]) and weights(final[0]) == weights(final[1])
    assert weights(final[0]) != weights(final[2])  # the seed reaches the weights
    # every file of the run, SB3's metadata too (it held wall-clock times and addresses)
    assert sorted(p.name for p in a.out.iterdir()) == sorted(p.name for p in b.out.iterdir())
    for path in a.out.iterdir():
        assert path.read_bytes() == (b.out / path.name).read_bytes(), path.name
    # nothing left in the temporary directory (SB3's default logger makes a folder per learn)
    assert not list(scratch.glob("SB3-*"))


@pytest.mark.slow
def test_the_cnn_policy_drives_the_real_env_through_reset_and_act(small, tmp_path):
    from stable_baselines3.common.env_checker import check_env

    start = behind(view_poses(small.views)[3], 0.10, 40.0)
    algo = deep.PPOConfig(n_steps=32, batch_size=16, n_epochs=1)
    spec = spec_for(small, tmp_path / "cnn", "ppo_cnn", algo, 64, start, 20, downsample=1)
    env, _ = deep.make_training_env(spec)
    assert env.observation_space.shape == (3 + 3 * 7, 60, 80)
    check_env(env, skip_render_check=True)
    env.close()
    deep.train(spec)
    assert deep.saved_steps(spec.out) == [0, 32, 64]
    home, ret = greedy_episode(small, spec, 64)
    assert np.isfinite(ret)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["ppo_mlp", "dqn_mlp", "ppo_cnn"])
def test_the_policy_acts_as_sb3s_greedy_predict(small, tmp_path, kind):
    # DeepPolicy.act skips predict's conversions; on 64 observations of the kind's own space
    # it must return predict's action every time.
    algo = deep.DQNConfig() if kind == "dqn_mlp" else deep.PPOConfig()
    start = behind(view_poses(small.views)[3], 0.10, 40.0)
    spec = spec_for(small, tmp_path / kind, kind, algo, 64, start, 20)
    env, _ = deep.make_training_env(spec)
    model = deep._model(spec, env)
    env.observation_space.seed(0)
    obs = [env.observation_space.sample() for _ in range(64)]
    expected = [int(model.predict(o, deterministic=True)[0]) for o in obs]
    policy = deep.DeepPolicy(model, kind, lambda o, info: o)
    assert [policy.act(o, {}) for o in obs] == expected
    env.close()


# ---- params: one line naming the key -------------------------------------------------------


@pytest.mark.parametrize(
    "change, message",
    [
        ({"saves": 5000}, r"baselines\.deep\.saves: at most budget \(2048\)"),
        ({"run": ["ppo_mlp", "a2c"]}, r"baselines\.deep\.run\.1: .*'ppo_cnn', 'ppo_mlp'"),
        ({"run": ["dqn_mlp", "dqn_mlp"]}, r"run: each kind once"),
        ({"downsample": 4}, r"baselines\.deep\.downsample: 4 shrinks the 160 x 120 camera"),
        ({"ppo_mlp": {"n_steps": 32, "batch_size": 64}}, r"ppo_mlp\.batch_size: at most"),
        ({"dqn_mlp": {"buffer": 10}}, r"baselines\.deep\.dqn_mlp\.buffer"),
    ],
)
def test_a_bad_deep_setting_is_one_params_error(change, message):
    from homing.errors import ParamsError
    from homing.params import read_params

    data = read_params(PARAMS_FILE)
    deep = data["baselines"]["deep"]
    data["baselines"]["deep"] = {**deep, **change}
    with pytest.raises(ParamsError, match=message) as err:
        validate(Params, data, "")
    assert "\n" not in str(err.value)


def test_a_bad_deep_setting_stops_the_stage_with_one_line_and_exit_2(tmp_path):
    import subprocess
    import sys

    from homing.params import read_params
    from tests.conftest import ROOT

    data = read_params(PARAMS_FILE)
    data["baselines"]["deep"]["saves"] = 0
    bad = tmp_path / "params.yaml"
    import yaml

    bad.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    out.mkdir()
    (out / "kept").write_text("earlier results")
    args = ["--params", bad, "--snapshots", tmp_path, "--thresholds", tmp_path / "t.json"]
    args += ["--heldout", tmp_path / "y.json", "--out", out, "--metrics", tmp_path / "m.json"]
    run = subprocess.run(
        [sys.executable, ROOT / "pipeline" / "baselines.py", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
    )
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "baselines.deep.saves" in lines[0]
    assert (out / "kept").read_text() == "earlier results"
