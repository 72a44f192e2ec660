"""Each configuration acts with its own action set (``actions``): ours may add a turn on the
spot while the paper keeps its three; the world holds every action's wheel speeds."""

from __future__ import annotations

import copy
import os

import numpy as np
import pytest

from homing.actions import ACTIONS
from homing.errors import ParamsError
from homing.experiment.config import Params
from homing.params import read_params, validate
from tests.conftest import PARAMS_FILE, ROOT

WITH_LEFT = [*ACTIONS, "Turn_Left"]


def params_data(actions: list[str], turns: bool = True) -> dict:
    data = copy.deepcopy(read_params(PARAMS_FILE))
    data["world"]["camera"] = {**data["world"]["camera"], "width": 80, "height": 60}
    data["baselines"]["deep"]["downsample"] = 1  # ppo_cnn's CNN needs 36 pixels a side
    if turns:
        speeds = data["world"]["actions"]["wheel_speeds"]
        speeds.update(Turn_Left=[-1.5, 1.5], Turn_Right=[1.5, -1.5])
    data["actions"] = actions
    data["paper"]["actions"] = list(ACTIONS)
    return data


def test_ours_adds_a_turn_the_paper_and_a_study_variant_choose_their_own():
    data = params_data(WITH_LEFT)
    data["study"]["variants"]["both_turns"] = {"actions": [*WITH_LEFT, "Turn_Right"]}
    p = validate(Params, data, "")
    assert p.variant("ours").actions == WITH_LEFT
    assert p.variant("paper").actions == list(ACTIONS)
    assert p.variant("both_turns").actions == [*WITH_LEFT, "Turn_Right"]
    assert p.variant("no_centring").actions == WITH_LEFT  # a variant of ours keeps ours' set
    assert p.variant("ours").recorded()["actions"] == WITH_LEFT  # in the run's fingerprint


def test_an_action_without_wheel_speeds_names_the_section_to_add_it_to():
    with pytest.raises(ParamsError, match=r"actions \['Turn_Left'\].*world.actions.wheel_speeds"):
        validate(Params, params_data(WITH_LEFT, turns=False), "")


@pytest.mark.parametrize(
    "actions, message",
    [
        (["Turn_Left", *ACTIONS], "index order"),
        (["Left_Forward", "Go_Forward"], "Right_Forward"),
        ([*ACTIONS, "Jump"], "each once"),
        ([*ACTIONS, "Turn_Left", "Turn_Left"], "each once"),
    ],
)
def test_a_bad_action_list_is_one_clear_error(actions, message):
    with pytest.raises(ParamsError, match=message):
        validate(Params, params_data(actions), "")


def test_the_built_experiment_acts_with_its_configurations_actions(tmp_path):
    from homing.experiment.build import build_experiment, load_thresholds, thresholds_for
    from homing.sim import snapshots
    from homing.sim.world import World

    os.environ.setdefault("LP_NUM_THREADS", "1")
    p = validate(Params, params_data(WITH_LEFT), "")
    poses = snapshots.stored_view_poses(p.world, p.snapshots)
    snapshots.save(tmp_path, p.world, poses, snapshots.capture(World(p.world), poses))
    calibrated = load_thresholds(ROOT / "data" / "calibration" / "thresholds.json")
    for name, n in (("ours", 4), ("paper", 3)):
        v = p.variant(name)
        x = build_experiment(p.world, v, thresholds_for(v, calibrated), tmp_path, 1, 0, False)
        try:
            assert x.world.actions.names == tuple(v.actions)
            assert x.env.action_space.n == n
            assert x.agent.theta.shape[0] == n  # one network per action
            x.env.reset(options={"pose": (0.5, 0.5, 0.0)})
            if name == "ours":
                *_, info = x.env.step(3)  # Turn_Left: on the spot
                assert info["moved"] < 1e-4 and info["pose"][2] > np.radians(5)
            else:
                with pytest.raises(ValueError, match="Turn_Left|action"):
                    x.env.step(3)
        finally:
            x.env.close()
