"""The features a configuration learns on: ``features.parts`` is its own (the paper's preset keeps
the whole image whatever ours uses); the bin size and σ's floor are calibrate's, one for all."""

from __future__ import annotations

import pytest

from homing.errors import ParamsError
from homing.experiment.config import Params
from homing.experiment.inputs import Inputs
from homing.params import read_params
from tests.conftest import PARAMS_FILE

PSI = {"min_view_mean": {"psi": 0.010}, "min_channel_view": {"psi": 0.012}}
CALIBRATED = {"psi": PSI, "psi_prime": 0.08, "subsets": {"1,3,5": {"psi": PSI, "psi_prime": 0.07}}}


def _params(tmp_path, edit) -> Params:
    import yaml

    data = read_params(PARAMS_FILE)
    edit(data)
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data, allow_unicode=True))
    return Params.load(path)


def _strips_for_ours(data: dict) -> None:
    data["features"]["parts"] = 3
    data["paper"]["features"] = {"parts": 1}
    data["study"]["variants"]["whole_image"] = {"features": {"parts": 1}}


def test_each_configuration_learns_on_its_own_parts(tmp_path):
    p = _params(tmp_path, _strips_for_ours)
    assert p.variant("ours").features.parts == 3
    assert p.variant("paper").features.parts == 1
    assert p.variant("whole_image").features.parts == 1
    assert p.variant("no_centring").features.parts == 3  # ours with one change: ours' strips


def test_runs_record_and_build_from_their_configurations_features(tmp_path, params):
    p = _params(tmp_path, _strips_for_ours)
    inputs = Inputs(p, CALIBRATED, [], tmp_path)
    ours, paper = p.variant("ours"), p.variant("paper")
    assert inputs.recorded(ours)["features"]["parts"] == 3
    # A whole-image run records no `parts`: its fingerprint is that of runs before strips existed.
    same = Inputs(params, CALIBRATED, [], tmp_path)
    assert inputs.recorded(paper)["features"] == same.recorded(params.variant("paper"))["features"]
    assert "parts" not in inputs.recorded(paper)["features"]
    assert inputs.run_fields(paper, tmp_path, {}, p.train.log, 10)["variant"].features.parts == 1
    assert inputs.run_fields(ours, tmp_path, {}, p.train.log, 10)["variant"].features.parts == 3


def test_a_configuration_may_not_change_the_calibrated_bin_size(tmp_path):
    def edit(data: dict) -> None:
        data["study"]["variants"]["coarse"] = {"features": {"bin_size": 4}}

    with pytest.raises(ParamsError, match=r"study.variants.coarse.features: only parts"):
        _params(tmp_path, edit)
