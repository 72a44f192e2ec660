"""Bad input gives one clear RecordError (API) or one stderr line and exit code 2 (CLI)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from homing.records import (
    RecordError,
    RunMeta,
    RunRecorder,
    find_episode,
    read_episode,
    synthetic,
)

# The installed console script when there is one (it is what users run), else the module.
_SCRIPT = Path(sys.executable).with_name("homing")
HOMING = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "homing.cli"]


@pytest.fixture(scope="module")
def run_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("run")
    rec = RunRecorder(root, RunMeta(params={}, seed=0, arena=synthetic.ARENA_LAYOUT))
    steps = list(synthetic.steps(200, height=24, width=32))  # 200: several zstd chunks
    for episode in (0, 1, 2, 7):
        with rec.episode(3, episode) as w:
            for s in steps if episode == 0 else steps[:5]:
                w.write_step(s)
    return root


@pytest.fixture()
def torn_file(run_root: Path, tmp_path: Path) -> Path:
    data = (run_root / "trial_03" / "episode_0000.mcap").read_bytes()
    torn = tmp_path / "torn.mcap"
    torn.write_bytes(data[: len(data) // 2])
    return torn


def homing(*args: str | Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "DISPLAY": "", "WAYLAND_DISPLAY": ""}
    return subprocess.run(
        [*HOMING, *map(str, args)], capture_output=True, text=True, timeout=60, env=env
    )


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(RecordError, match="no such file"):
        read_episode(tmp_path / "nope.mcap")


def test_not_mcap(tmp_path: Path) -> None:
    bad = tmp_path / "notes.mcap"
    bad.write_text("hello, not a log\n")
    with pytest.raises(RecordError, match="not an MCAP file"):
        read_episode(bad)


def test_torn_file(torn_file: Path) -> None:
    with pytest.raises(RecordError, match="torn MCAP file"):
        read_episode(torn_file)
    ep = read_episode(torn_file, recover=True)  # stops at the torn tail
    assert ep.recovered and 0 < len(ep) < 200


def test_missing_episode_lists_the_existing_ones(run_root: Path) -> None:
    with pytest.raises(RecordError, match=r"no episode 4 in trial 3; episodes present: 0-2, 7"):
        find_episode(run_root, 3, 4)
    with pytest.raises(RecordError, match=r"no trial 1; trials present: 3"):
        find_episode(run_root, 1, 0)


@pytest.mark.parametrize(
    "case, expected",
    [
        ("missing", "no such file or directory"),
        ("not_mcap", "not an MCAP file"),
        ("torn", "torn MCAP file"),
        ("no_episode", "no episode 9 in trial 3; episodes present: 0-2, 7"),
        ("no_display", "no display"),
    ],
)
def test_cli_prints_one_line_and_exits_2(
    case: str, expected: str, run_root: Path, torn_file: Path, tmp_path: Path
) -> None:
    not_mcap = tmp_path / "x.mcap"
    not_mcap.write_bytes(b"\x00" * 64)
    args = {
        "missing": [tmp_path / "nope.mcap", "--save", tmp_path / "o.rrd"],
        "not_mcap": [not_mcap, "--save", tmp_path / "o.rrd"],
        "torn": [torn_file, "--save", tmp_path / "o.rrd"],
        "no_episode": [run_root, "--trial", "3", "--episode", "9", "--save", tmp_path / "o.rrd"],
        "no_display": [run_root],
    }[case]
    proc = homing("replay", *args)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert lines[0].startswith("homing replay: error: ") and expected in lines[0]


def test_cli_recover_reads_a_torn_file(torn_file: Path, tmp_path: Path) -> None:
    proc = homing("replay", torn_file, "--recover", "--save", tmp_path / "t.rrd")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "t.rrd").stat().st_size > 0
