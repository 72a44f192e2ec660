"""Invalid world params stop with one error that names the key."""

from __future__ import annotations

import copy
import subprocess
import sys

import pytest
import yaml

from homing.errors import ParamsError
from homing.experiment.config import Params
from homing.params import validate
from homing.sim.config import WorldConfig
from homing.sim.snapshots import SnapshotsConfig
from tests.conftest import PARAMS_FILE, ROOT, world_params


def invalid(change) -> str:
    data = copy.deepcopy(world_params())
    change(data)
    with pytest.raises(ParamsError) as err:
        validate(WorldConfig, data, "world")
    return str(err.value)


def test_the_project_params_are_valid():
    Params.load(ROOT / "params.yaml")  # the live file: what `dvc repro` runs must validate


def test_negative_size_names_the_key():
    msg = invalid(lambda d: d["arena"].update(size=[-1.0, 1.0]))
    assert "world.arena.size.0" in msg and "greater than 0" in msg


def test_unknown_action_names_the_key():
    msg = invalid(lambda d: d["actions"]["wheel_speeds"].update(Jump=[1.0, 1.0]))
    assert "world.actions.wheel_speeds" in msg and "Jump" in msg


def test_home_outside_the_arena_names_the_key():
    msg = invalid(lambda d: d["home"].update(x=2.0))
    assert "world.home:" in msg and "outside the arena" in msg


def test_start_inside_an_object_names_the_key():
    def into_cone(d):
        d["start"].update(x=d["objects"]["cone"]["x"] + 0.03, y=d["objects"]["cone"]["y"])

    msg = invalid(into_cone)
    assert "world.start:" in msg and "overlaps the cone" in msg


def test_misspelt_key_is_rejected():
    msg = invalid(lambda d: d["robot"].update(diamter=0.07))
    assert "world.robot.diamter" in msg


def test_snapshot_angles_must_match_m():
    with pytest.raises(ParamsError, match="snapshots"):
        validate(SnapshotsConfig, {"m": 4, "distance": 0.1, "angles_deg": [0.0, 10.0]}, "snapshots")


def test_stage_prints_one_line_and_keeps_earlier_results(tmp_path):
    params = yaml.safe_load(PARAMS_FILE.read_text())
    params["world"]["camera"]["width"] = "wide"
    bad = tmp_path / "params.yaml"
    bad.write_text(yaml.safe_dump(params))
    out = tmp_path / "snapshots"
    out.mkdir()
    (out / "earlier.txt").write_text("keep me")
    proc = subprocess.run(
        [sys.executable, "pipeline/snapshots.py", "--params", str(bad), "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "world.camera.width" in proc.stderr
    assert (out / "earlier.txt").read_text() == "keep me"
