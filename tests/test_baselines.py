"""The non-learning baselines: each one end to end on a tiny yardstick, the run-down's descent,
the planner's upper bound, and the policy contract they share with the learner."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

from homing.baselines import BASELINES
from homing.baselines.descent import Descent, rms_difference
from homing.baselines.policy import Policy
from homing.baselines.random_walk import RandomWalk
from homing.errors import ParamsError
from homing.experiment.build import load_thresholds
from homing.experiment.config import Params
from homing.params import read_params, validate
from tests.conftest import PARAMS_FILE, ROOT

TINY = {
    "heldout": {"starts": 2, "abductions": 1, "catchment_spacing": 0.45, "catchment_headings": 1},
    "evaluate": {"abduct_after": 3, "max_episode_steps": 12, "resamples": 200},
    "baselines": {"seeds": [0, 1], "catchment": ["descent_jdm"], "workers": 1},
}
DEEP = {  # tiny runs: each PPO update and the first DQN update within the budget
    "run": [],  # the non-learning baselines' test; the deep one sets its kinds
    "seeds": [0, 1],
    "budget": 48,
    "saves": 2,
    "ppo_cnn": {"n_steps": 16, "batch_size": 8, "n_epochs": 1},
    "ppo_mlp": {"n_steps": 16, "batch_size": 8, "n_epochs": 2},
    "dqn_mlp": {"buffer_size": 100, "learning_starts": 8, "target_update_interval": 16},
}


class Measures:
    def __init__(self, jdm_bar):
        self.jdm_bar = np.asarray(jdm_bar, dtype=float)


def test_every_baseline_keeps_the_policy_contract():
    from homing.experiment.evaluate import Final, Greedy

    assert {"random_walk", "descent_jdm", "descent_rms", "planner"} <= set(BASELINES)
    assert isinstance(RandomWalk(0), Policy) and isinstance(Descent("jdm", "left"), Policy)
    assert issubclass(Greedy, Policy) and issubclass(Final, Policy)


def test_the_random_walk_is_uniform_and_the_same_for_the_same_seed():
    draws = [RandomWalk(3).act(None, {}) for _ in range(1)]
    a, b, c = RandomWalk(3), RandomWalk(3), RandomWalk(4)
    seq = [a.act(None, {}) for _ in range(3000)]
    assert seq == [b.act(None, {}) for _ in range(3000)] and draws[0] == seq[0]
    assert seq[:50] != [c.act(None, {}) for _ in range(50)]
    assert np.allclose(np.bincount(seq, minlength=3) / 3000, 1 / 3, atol=0.03)


def test_the_run_down_goes_forward_while_the_difference_falls_and_turns_when_it_rises():
    d = Descent("jdm", "alternate")
    acts = [
        d.act(None, {"measures": Measures([v, 1.0])}) for v in (0.5, 0.4, 0.45, 0.46, 0.3, 0.35)
    ]
    # first step runs; 0.4 fell; 0.45 rose: a bout on the left; 0.46 rose: same bout;
    # 0.3 fell: forward; 0.35 rose: the next bout on the other side
    assert acts == [2, 2, 0, 0, 2, 1]
    right = Descent("jdm", "right", tolerance=0.2)
    assert [right.act(None, {"measures": Measures([v])}) for v in (0.5, 0.4)] == [2, 1]
    d.reset()
    assert d.act(None, {"measures": Measures([9.0])}) == 2  # a new episode starts afresh


def test_the_rms_difference_is_zero_on_the_stored_view_and_grows_with_the_change():
    rng = np.random.default_rng(0)
    view = rng.integers(0, 256, (6, 8, 3)).astype(np.uint8)
    stored = np.stack([view, np.zeros_like(view)]).astype(np.float32)
    d = rms_difference(view, stored)
    assert d[0] == 0 and d[1] == pytest.approx(np.sqrt(np.mean(view.astype(float) ** 2)))
    assert rms_difference(np.clip(view.astype(int) + 10, 0, 255), stored)[0] > 0
    with pytest.raises(ValueError):
        Descent("rms", "left")


def test_an_unknown_baseline_is_one_params_error():
    data = read_params(PARAMS_FILE)
    data["baselines"]["run"] = ["random_walk", "oracle"]
    with pytest.raises(ParamsError, match="baselines.run.*oracle"):
        validate(Params, data, "")
    data["baselines"]["run"], data["baselines"]["catchment"] = ["planner"], ["descent_rms"]
    with pytest.raises(ParamsError, match="catchment"):
        validate(Params, data, "")


# ---- in the simulator -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """The test params at a tiny budget, stored views rendered for them, the committed
    thresholds (calibrated for this world) and a tiny yardstick."""
    root = tmp_path_factory.mktemp("baselines")
    from homing.experiment import heldout
    from homing.experiment.inputs import Inputs
    from homing.sim import snapshots
    from homing.sim.world import World

    os.environ.setdefault("LP_NUM_THREADS", "1")
    data = read_params(PARAMS_FILE)
    for section, over in TINY.items():
        data[section] = {**data[section], **over}
    deep = data["baselines"]["deep"]
    data["baselines"]["deep"] = {
        **deep,
        **{k: {**deep[k], **v} if isinstance(v, dict) else v for k, v in DEEP.items()},
    }
    params = validate(Params, data, "")
    poses = snapshots.stored_view_poses(params.world, params.snapshots)
    snapshots.save(
        root / "snapshots", params.world, poses, snapshots.capture(World(params.world), poses)
    )
    _, meta = snapshots.load(root / "snapshots")
    thresholds = load_thresholds(ROOT / "data" / "calibration" / "thresholds.json")
    inputs = Inputs(params, thresholds, meta["views"], root / "snapshots")
    views = snapshots.view_poses(meta["views"])
    heldout.write(root / "yardstick.json", heldout.build(params.world, views, params.heldout))
    return inputs


def experiment(inputs, steps: int):
    from homing.experiment.build import build_experiment, thresholds_for

    p = inputs.params
    v = p.trained()
    world = p.world.model_copy(update={"max_episode_steps": steps})
    return build_experiment(
        world, v, thresholds_for(v, inputs.thresholds), inputs.snapshots, 1, 0, False
    )


def behind_view(inputs, j: int, back: float) -> tuple[tuple[float, float, float], object]:
    """A pose ``back`` metres behind stored view ``j``, facing it: the difference falls ahead."""
    from homing.sim.snapshots import view_poses

    w = view_poses(inputs.views)[j]
    return (w.x - back * math.cos(w.yaw), w.y - back * math.sin(w.yaw), w.yaw), w


@pytest.mark.slow
@pytest.mark.parametrize("difference", ["jdm", "rms"])
def test_the_descent_runs_down_the_difference_to_home(inputs, difference):
    from homing.experiment.evaluate import run_episode
    from homing.sim import snapshots

    x = experiment(inputs, 20)
    pose, view = behind_view(inputs, 3, 0.15)
    stored = snapshots.load(inputs.snapshots)[0]
    o = run_episode(x, pose, Descent(difference, "alternate", 0.0, stored))
    x.env.close()
    dist = np.hypot(o.poses[:, 0] - view.x, o.poses[:, 1] - view.y)
    assert dist[-1] < dist[0] - 0.1  # 15 cm away, it ends within 5 cm
    assert o.terminated and np.all(np.diff(dist) < 0)  # every step brought it closer


@pytest.mark.slow
def test_the_planner_gets_home_on_its_shortest_path(inputs):
    from homing.baselines.planner import Planner
    from homing.experiment.evaluate import at_home, path_length, run_episode, spl
    from homing.sim.planner import shortest_path
    from homing.sim.snapshots import view_poses

    h = inputs.params.heldout
    views = view_poses(inputs.views)
    x = experiment(inputs, 200)
    pose = (0.45, 0.35, 1.0)
    best = shortest_path(x.world, pose, views, h.planner_radius, h.planner_heading_deg)
    planner = Planner(x.world, views, h.planner_radius, h.planner_heading_deg, 3, 0.02)
    o = run_episode(x, pose, planner)
    x.env.close()
    home = at_home(views, o.poses[-1], h.success_radius, h.success_heading_deg)
    assert o.terminated and home
    shortest = path_length(best.path)
    assert spl(np.array([1.0]), np.array([shortest]), np.array([path_length(o.poses)])) > 0.9
    assert o.steps <= best.steps + 10 and planner.plans >= 1


@pytest.mark.slow
def test_every_baseline_runs_end_to_end_on_the_yardstick(inputs):
    import json

    from homing.experiment.baselines import baselines

    root = inputs.snapshots.parent
    result = baselines(inputs, root / "yardstick.json", root / "out")
    yardstick = json.loads((root / "yardstick.json").read_text())
    n_starts, n_grid = len(yardstick["starts"]), len(yardstick["catchment"]["poses"])
    s = result.summary
    for name in inputs.params.baselines.run:
        runs = 2 if BASELINES[name].stochastic else 1
        rows = [r for r in result.rows if r["policy"] == name]
        assert len(rows) == runs * n_starts and s[name]["episodes"] == len(rows)
        assert s[name]["seeds"] == [0, 1][:runs]
        assert all(r["steps"] <= 12 for r in rows)
        assert s[name]["heldout"]["success"]["n"] == runs
        assert s[name]["heldout"]["starts"] == 2
    walks = [r for r in result.rows if r["policy"] == "random_walk"]
    assert [r["path_m"] for r in walks[:n_starts]] != [r["path_m"] for r in walks[n_starts:]]
    grid = [r for r in result.catchment if r["policy"] == "descent_jdm"]
    assert len(grid) == n_grid == s["descent_jdm"]["catchment"]["poses"]
    assert s["planner"]["catchment"] is None
    # Same seeds, same episodes; and no baseline reads ours' learner settings, so dvc.yaml
    # leaves the `agent` section out of the stage's params: another one changes nothing.
    again = baselines(another_agent(inputs), root / "yardstick.json", root / "again")
    assert again.rows == result.rows and again.catchment == result.catchment
    assert again.summary == result.summary


def another_agent(inputs):
    """``inputs`` with another ``agent`` section (ours' learner; a baseline never asks it)."""
    p = inputs.params
    agent = p.agent.model_copy(
        update={
            "lam": 0.3,
            "gamma": 1.0,
            "alpha0": 0.01,
            "epsilon0": 0.2,
            "epsilon_decay_fraction": 0.5,
            "temperature": 1.0,
            "traces": "accumulating",
            "centring": False,
            "schedule_clock": "episodes",
        }
    )
    params = p.model_copy(update={"agent": agent})
    assert params.trained().agent != p.trained().agent
    return type(inputs)(params, inputs.thresholds, inputs.views, inputs.snapshots)


@pytest.mark.slow
def test_the_deep_baselines_train_and_run_on_the_yardstick_as_a_stage(inputs):
    import json

    from homing.analysis import sample_efficiency
    from homing.analysis.report import _sample_efficiency
    from homing.experiment.baselines import baselines
    from homing.experiment.study import heldout_subset
    from homing.experiment.train import tsv_text

    root = inputs.snapshots.parent
    p = inputs.params
    deep = p.baselines.deep.model_copy(update={"run": ["ppo_mlp", "dqn_mlp", "ppo_cnn"]})
    b = p.baselines.model_copy(update={"run": ["random_walk"], "catchment": [], "deep": deep})
    inputs = type(inputs)(
        p.model_copy(update={"baselines": b}), inputs.thresholds, inputs.views, inputs.snapshots
    )
    result = baselines(inputs, root / "yardstick.json", root / "deep")
    yardstick = json.loads((root / "yardstick.json").read_text())
    held = [s for s in yardstick["starts"] if s["kind"] == "heldout"]
    subset = heldout_subset(yardstick["starts"], p.study.chosen.heldout_starts)
    final = [s for s in yardstick["starts"] if s["kind"] != "abduction"]
    kinds = result.summary["deep"]["kinds"]
    assert list(kinds) == ["ppo_mlp", "dqn_mlp", "ppo_cnn"]
    for kind, e in kinds.items():
        for seed in (0, 1):  # every save of every run on disk, a DVC out
            run = root / "deep" / "deep" / kind / f"seed_{seed}"
            assert sorted(f.name for f in run.glob("model_*.zip")) == [
                "model_00000000.zip",
                "model_00000024.zip",
                "model_00000048.zip",
            ]
        assert [c["env_steps"] for c in e["curve"]] == [0, 24, 48]
        assert [c["starts"] for c in e["curve"]] == [len(subset), len(subset), len(held)]
        assert all(c["success"]["n"] == 2 for c in e["curve"])  # over the two seeds
        assert e["heldout"]["starts"] == len(held) and e["seeds"] == [0, 1]
        rows = [r for r in result.rows if r["policy"] == kind]
        assert len(rows) == 2 * len(final)
        assert all(r["steps"] <= 12 for r in rows)
        reached = e["steps_to_goal"]
        assert reached is None or reached in (0, 24, 48)
    mine = [r for r in result.rows if r["policy"] == "ppo_mlp"]
    assert [r["path_m"] for r in mine[: len(final)]] != [r["path_m"] for r in mine[len(final) :]]
    assert tsv_text(result.rows).count("\n") == 1 + len(result.rows)  # one episodes.tsv
    # same seeds, same weights, same episodes, whatever ours' learner settings
    again = baselines(another_agent(inputs), root / "yardstick.json", root / "again")
    assert again.rows == result.rows and again.summary == result.summary
    for model in sorted((root / "deep" / "deep").rglob("model_*.zip")):
        twin = root / "again" / "deep" / model.relative_to(root / "deep" / "deep")
        assert twin.read_bytes() == model.read_bytes(), model

    # the report's sample-efficiency section reads the stage's metrics as written
    summary = json.loads(json.dumps(result.summary))
    train = {"total_steps": 8 * 5000, "n_trials": 8}
    evaluate = {
        "confidence": 0.95,
        "greedy": {
            "heldout": {
                "starts": len(held),
                "success": {"mean": 0.85, "ci_low": 0.7, "ci_high": 0.95, "n": 8},
            }
        },
    }
    text = "\n".join(_sample_efficiency(train, evaluate, summary, None))
    assert "![sample efficiency](figures/sample_efficiency.png)" in text
    for kind in kinds:
        assert f"| {kind} | 0, 24, 48 |" in text
    assert "| ours (Sarsa(λ), greedy) | 5,000 |" in text and "| 5,000 |" in text
    assert "ours reached 80 % at 5,000 env steps" in text or "fewer env steps" in text
    figure = root / "sample_efficiency.png"
    sample_efficiency.figure(sample_efficiency.curves(train, evaluate, summary, None), figure)
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_another_runs_deep_baselines_join_the_report_at_their_own_budget(tmp_path):
    import copy
    import json

    from homing.analysis import sample_efficiency
    from homing.analysis.report import _baselines
    from homing.errors import HomingError
    from homing.experiment.analyze import with_deep_runs

    metrics = ROOT / "data" / "metrics"
    baselines, evaluate, train = (
        json.loads((metrics / f"{name}.json").read_text())
        for name in ("baselines", "evaluate", "train")
    )
    ours = round(train["total_steps"] / train["n_trials"])
    other = copy.deepcopy(baselines)  # the same kinds, re-labelled as measured at ours' budget
    for e in other["deep"]["kinds"].values():
        e["budget"] = e["curve"][-1]["env_steps"] = ours
    (tmp_path / "matched.json").write_text(json.dumps(other))
    kinds = list(baselines["deep"]["kinds"])

    merged = with_deep_runs(baselines, {"matched": str(tmp_path / "matched.json")})
    assert list(merged["deep"]["kinds"]) == kinds + [f"{k}, matched" for k in kinds]
    assert list(baselines["deep"]["kinds"]) == kinds  # the stage's own metrics untouched
    text = "\n".join(_baselines(evaluate, merged, train, None))
    for k in kinds:
        stands = [line for line in text.splitlines() if line.startswith(f"- against `{k}")]
        assert "at unequal budgets" in stands[0]
        assert f"at the same budget, {ours:,} env steps" in stands[1]
        assert f"| {k}, matched ({ours:,} env steps per run)" in text
    assert set(sample_efficiency.curves(train, evaluate, merged, None)) >= {
        f"{k}, matched" for k in kinds
    }
    with pytest.raises(HomingError, match="listed in analyze.compare_baselines as 'gone'"):
        with_deep_runs(baselines, {"gone": str(tmp_path / "gone.json")})
