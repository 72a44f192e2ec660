"""The analyze section's run labels stay short enough for DVC to read its own dvc.lock back."""

from __future__ import annotations

import subprocess

import pytest

from homing.errors import ParamsError
from homing.experiment.config import LABEL_MAX, Params
from homing.params import read_params
from tests.conftest import PARAMS_FILE
from tests.test_setup import dvc


def with_label(label: str) -> dict:
    data = read_params(PARAMS_FILE)
    data["analyze"]["compare"] = {label: "data/metrics/other.json"}
    return data


def label(n: int) -> str:
    """A label of ``n`` characters with spaces in it, as a run's description has."""
    words = (
        "ours on the episodes clock with eps at its floor after ninety arrivals seeds zero to seven"
    )
    return (words * 2)[:n]


def test_a_long_label_is_refused_in_one_line(tmp_path):
    from homing.params import validate

    with pytest.raises(ParamsError, match=rf"analyze\.compare: label .* at most {LABEL_MAX}"):
        validate(Params, with_label(label(LABEL_MAX + 1)), "")
    assert validate(Params, with_label(label(LABEL_MAX)), "").analyze.compare


@pytest.mark.parametrize(("n", "readable"), [(LABEL_MAX, True), (90, False)])
def test_dvc_reads_back_a_lock_file_with_a_label_of_this_length(tmp_path, n, readable):
    """Why the limit: DVC records the section in dvc.lock at the depth the analyze stage does,
    wraps a longer key over two lines, and then cannot parse the file."""
    (tmp_path / "params.yaml").write_text(
        f"analyze:\n  compare:\n    {label(n)}: data/metrics/other.json\n", encoding="utf-8"
    )
    (tmp_path / "dvc.yaml").write_text(
        "stages:\n  analyze:\n    cmd: echo ok\n    params:\n      - analyze\n", encoding="utf-8"
    )
    subprocess.run(["git", "init", "-q"], cwd=tmp_path, check=True)
    assert dvc("init", "-q", cwd=tmp_path).returncode == 0
    assert dvc("repro", cwd=tmp_path).returncode == 0
    status = dvc("status", cwd=tmp_path)
    assert (status.returncode == 0) is readable, status.stdout + status.stderr
