"""Replay into Rerun with the real ``rerun`` CLI checking the results (no mocks)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from homing.records import RunMeta, RunRecorder, read_episode, synthetic
from homing.records.replay import replay

_BIN = Path(sys.executable).parent
RERUN = str(_BIN / "rerun") if (_BIN / "rerun").exists() else shutil.which("rerun")
HOMING = str(_BIN / "homing") if (_BIN / "homing").exists() else None

pytestmark = pytest.mark.skipif(RERUN is None, reason="the rerun CLI is not installed")


def rerun(*args: str | Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "RUST_LOG": "warn"}
    return subprocess.run(
        [RERUN, *map(str, args)], capture_output=True, text=True, timeout=120, env=env
    )


@pytest.fixture(scope="module")
def run_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("run")
    rec = RunRecorder(root, RunMeta(params={"x": 1}, seed=0, arena=synthetic.ARENA_LAYOUT))
    for episode in (0, 1):
        with rec.episode(0, episode) as w:
            for s in synthetic.steps(30, height=48, width=64, seed=episode):
                w.write_step(s)
    return root


def entities(rrd: Path) -> str:
    proc = rerun("rrd", "print", rrd)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_saved_recording_verifies_and_has_every_panel(run_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "ep.rrd"
    replay(read_episode(run_root / "trial_00" / "episode_0001.mcap", jpeg=True), save=out)
    proc = rerun("rrd", "verify", out)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    printed = entities(out)
    for line in (
        "30 rows", "/camera/image - data columns: [EncodedImage:blob",
        "/map/world/trail", "/map/world/robot", "/map/world/walls", "/map/world/objects",
        "/map/world/home", "/map/world/stored_views", "/jdm/mean", "/jdm/psi ",
        "/reward", "/q", "/action", "/policy/epsilon", "/features/phi - data columns: [BarChart",
    ):  # fmt: skip
        assert line in printed, line


@pytest.mark.skipif(HOMING is None, reason="the homing console script is not installed")
def test_cli_replays_a_run_root_by_trial_and_episode(run_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "cli.rrd"
    proc = subprocess.run(
        [HOMING, "replay", str(run_root), "--trial", "0", "--episode", "0", "--save", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "trial 0 episode 0: 30 steps" in proc.stderr
    assert rerun("rrd", "verify", out).returncode == 0


def test_rerun_importer_decodes_our_mcap(run_root: Path, tmp_path: Path) -> None:
    """Rerun's own MCAP importer: the camera is an image, our Step a typed message."""
    out = tmp_path / "convert.rrd"
    proc = rerun("mcap", "convert", run_root / "trial_00" / "episode_0000.mcap", "-o", out)
    assert proc.returncode == 0, proc.stderr
    printed = entities(out)
    image_rows = [ln for ln in printed.splitlines() if " - /camera/image - " in ln]
    assert any("EncodedImage:blob" in ln and "EncodedImage:media_type" in ln for ln in image_rows)
    assert "homing.Step:message" in printed
    assert "InstancePoses3D:translations" in printed  # foxglove.PoseInFrame


def test_serve_keeps_a_grpc_server_up_and_prints_the_link_that_opens_it(run_root):
    import socket
    import time

    proc = subprocess.Popen(
        [HOMING, "replay", str(run_root), "--episode", "1", "--serve", "--web-port", "9197"],
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        lines = [proc.stderr.readline() for _ in range(2)]
        link = next(line for line in lines if "web viewer: open" in line)
        assert "http://localhost:9197/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A" in link
        port = int(link.split("%3A")[-1].split("%2F")[0])
        time.sleep(1.0)  # the recording is sent and the process sleeps: the server must live on
        with socket.create_connection(("127.0.0.1", port), timeout=5):
            pass
        assert proc.poll() is None
    finally:
        proc.terminate()
        proc.wait(timeout=10)
