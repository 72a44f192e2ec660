"""Damaged inputs other than logs, property-based (Hypothesis): checkpoints, stored views and
their PNGs, thresholds.json, run.json, train.json, episodes.tsv and params.yaml, each written
by the project's own code and then damaged the ways disks and copies damage files (flipped,
cut, zeroed, inserted, deleted and swapped bytes) and the ways a readable file is wrong (a key
or an array gone, a value of another type, another kind of file in its place).

The contract (tests/damaged_inputs.py): one HomingError line naming the file and a fix, or
exactly what the intact file gives (or other measured numbers, where no check can tell), no
traceback, no file changed. And through a stage's entry point: exit 2 with one stderr line
before any output exists. benchmarks/fuzz_inputs.py runs a larger campaign.
"""

from __future__ import annotations

import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests import damaged_inputs as di

OUTCOMES: Counter[str] = Counter()
"""Cases tried, per file and outcome; reported at the end of the module."""
EXAMPLES = 100
"""Hypothesis cases per kind of file (the campaign runs thousands)."""


class _Summary:
    def pytest_terminal_summary(self, terminalreporter) -> None:
        if OUTCOMES:
            total = sum(OUTCOMES.values())
            said = ", ".join(f"{k} {v}" for k, v in sorted(OUTCOMES.items()))
            terminalreporter.write_line(f"fuzz: damaged inputs tried: {total} ({said})")


@pytest.fixture(scope="module", autouse=True)
def report(request: pytest.FixtureRequest) -> None:
    name = "homing-fuzz-inputs-summary"
    if not request.config.pluginmanager.has_plugin(name):
        request.config.pluginmanager.register(_Summary(), name)


@pytest.fixture(scope="module")
def sources(tmp_path_factory, params) -> dict[str, di.Source]:
    return di.write_sources(tmp_path_factory.mktemp("sources"), params)


@pytest.fixture(scope="module")
def originals(sources) -> dict[str, object]:
    return {name: s.load(s.root) for name, s in sources.items()}


@pytest.fixture
def case(sources, originals, tmp_path):
    """``case(name, kind, seed, again)``: one damaged copy of a source, loaded; its outcome."""

    def run(name: str, kind: str, seed: int, again: str | None) -> str:
        source = sources[name]
        data = di.damage(source, kind, seed)
        if again is not None:  # a second damage on top of the first
            data = di.damage(source, again, seed + 1, data)
        return di.run_case(source, data, tmp_path / "case", originals[name])

    return run


def test_the_intact_files_load(sources, originals):
    assert set(sources) == {
        "checkpoint.npz",
        "episodes.tsv",
        "stored_views.json",
        "view PNG",
        "run.json",
        "thresholds.json",
        "train.json",
        "params.yaml",
    }
    state, rows, n = originals["checkpoint.npz"]
    assert n == di.EPISODES == len(rows) and state["agent/theta"].any()
    images, meta = originals["view PNG"]
    assert len(images) == len(meta["views"]) == 7 and images[0].shape == (24, 32, 3)


fuzz = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,  # the same cases every run
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)


@pytest.mark.parametrize(
    "name",
    [
        "checkpoint.npz",
        "episodes.tsv",
        "stored_views.json",
        "view PNG",
        "run.json",
        "thresholds.json",
        "train.json",
        "params.yaml",
    ],
)
@fuzz
@given(
    kind=st.sampled_from(di.BYTE_KINDS + di.SHAPE_KINDS),
    seed=st.integers(0, 2**32 - 1),
    again=st.none() | st.sampled_from(di.BYTE_KINDS),
)
def test_a_damaged_input_is_refused_in_one_line(name, kind, seed, again, case):
    outcome = case(name, kind, seed, again)
    OUTCOMES[f"{name} {outcome}"] += 1
    if name not in ("thresholds.json", "train.json", "params.yaml"):
        assert outcome in ("refused", "same")  # checked end to end: CRCs, or against params


def _stage_inputs(sources: dict[str, di.Source], root: Path) -> Path:
    """A directory a learning stage can read: params.yaml with the sources' camera,
    their stored views and thresholds."""
    params = yaml.safe_load((sources["params.yaml"].root / "params.yaml").read_text())
    params["world"]["camera"].update(width=32, height=24)
    deep = params["baselines"]["deep"]  # ppo_cnn's CNN needs 36 pixels a side
    deep["run"] = [k for k in deep["run"] if k != "ppo_cnn"]
    root.mkdir()
    (root / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    import shutil

    shutil.copytree(sources["stored_views.json"].root, root / "snapshots")
    shutil.copy(sources["thresholds.json"].root / "thresholds.json", root)
    return root


def train_stage(root: Path) -> subprocess.CompletedProcess:
    cmd = [sys.executable, str(di.ROOT / "pipeline/train.py"), "--params", "params.yaml"]
    cmd += ["--snapshots", "snapshots", "--thresholds", "thresholds.json", "--out", "out/train"]
    cmd += ["--metrics", "out/train.json", "--plots", "out/train.tsv"]
    env = {"PYTHONPATH": str(di.ROOT), "LP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"}
    return subprocess.run(cmd, cwd=root, capture_output=True, text=True, env=env, timeout=120)


@pytest.mark.parametrize(
    ("file", "name", "kind"),
    [
        ("params.yaml", "params.yaml", "truncate"),
        ("params.yaml", "params.yaml", "retype"),
        ("snapshots/stored_views.json", "stored_views.json", "flip"),
        ("snapshots/view_1.png", "view PNG", "zero"),
        ("thresholds.json", "thresholds.json", "drop"),
        ("thresholds.json", "thresholds.json", "other_file"),
    ],
)
def test_the_train_stage_stops_at_a_damaged_input_in_one_line(file, name, kind, sources, tmp_path):
    from homing.experiment.inputs import Inputs

    root = _stage_inputs(sources, tmp_path / "stage")
    Inputs.load(root / "params.yaml", root / "snapshots", root / "thresholds.json")  # intact
    (root / file).write_bytes(di.damage(sources[name], kind, seed=11))
    proc = train_stage(root)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error: "), proc.stderr
    assert file.split("/")[-1] in proc.stderr and "Traceback" not in proc.stderr
    assert not (root / "out").exists()  # stopped before any output
