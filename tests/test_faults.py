"""Faults during training, survived: a full disk (during a log, a checkpoint, the metrics), the
stage stopped (SIGTERM) or killed (SIGKILL) part way, a read-only output, a worker process
killed, a damaged checkpoint. In each the stage ends with one line saying what happened, what is
kept and how to go on; the finished episodes and the last checkpoints stay readable; and the
re-run ends with every file byte for byte as an uninterrupted run's.

A tiny real project (64x48 camera, 2 trials x 20 episodes of at most 15 steps, 2 workers) runs
the real pipeline scripts in subprocesses. Full disks are small tmpfs mounts and read-only
outputs read-only bind mounts: tests that need them are skipped where mounting is not allowed.
"""

from __future__ import annotations

import contextlib
import errno
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.conftest import PARAMS_FILE, ROOT
from tests.test_pipeline_e2e import TINY, merge

HIT: Counter[str] = Counter()
"""Which write a full disk stopped, per case (reported at the end of the module)."""


class _Summary:
    def pytest_terminal_summary(self, terminalreporter) -> None:
        if HIT:
            said = ", ".join(f"{n}x {what}" for what, n in HIT.most_common())
            terminalreporter.write_line(f"faults: a full disk stopped the run writing {said}")


@pytest.fixture(scope="module", autouse=True)
def report(request: pytest.FixtureRequest) -> None:
    name = "homing-faults-summary"
    if not request.config.pluginmanager.has_plugin(name):
        request.config.pluginmanager.register(_Summary(), name)


# -- mounts ------------------------------------------------------------------------------------


def _mount(*args: str) -> None:
    proc = subprocess.run(["mount", *args], capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"mounting is not permitted here ({proc.stderr.strip()[:120]})")


@contextlib.contextmanager
def tmpfs(path: Path, size: str):
    """A small tmpfs at ``path``: a disk that fills up."""
    path.mkdir(parents=True, exist_ok=True)
    _mount("-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path))
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=False)


@contextlib.contextmanager
def read_only(path: Path):
    """``path`` seen read-only (a read-only bind mount over itself); writable again after."""
    _mount("--bind", str(path), str(path))
    try:
        proc = subprocess.run(["mount", "-o", "remount,bind,ro", str(path)], capture_output=True)
        if proc.returncode != 0:
            pytest.skip("a read-only remount is not permitted here")
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=False)


def fill(path: Path) -> None:
    """Write ``path/filler`` until the file system is full."""
    with contextlib.suppress(OSError), open(path / "filler", "wb") as f:
        while True:
            f.write(b"\0" * 4096)
            f.flush()


# -- the tiny project --------------------------------------------------------------------------

ENV = {**os.environ, "PYTHONPATH": str(ROOT), "LP_NUM_THREADS": "1"}


def script(name: str, *args: str) -> list[str]:
    return [sys.executable, str(ROOT / "pipeline" / name), "--params", "params.yaml", *args]


def train_cmd(out: Path, metrics: Path | None = None) -> list[str]:
    metrics = metrics or out.with_name(out.name + ".json")
    inputs = ["--snapshots", "data/snapshots", "--thresholds", "data/calibration/thresholds.json"]
    outputs = ["--out", str(out), "--metrics", str(metrics), "--plots", str(metrics) + ".tsv"]
    return script("train.py", *inputs, *outputs)


def start(project: Path, out: Path, metrics: Path | None = None) -> subprocess.Popen:
    return subprocess.Popen(
        train_cmd(out, metrics),
        cwd=project,
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def run(project: Path, out: Path, metrics: Path | None = None) -> tuple[int, str]:
    """The train stage to its end: exit code and the last line of stderr."""
    proc = start(project, out, metrics)
    _, err = proc.communicate(timeout=600)
    return proc.returncode, last_line(err)


def last_line(stderr: str) -> str:
    """What the user reads last (tqdm's bars come before it, on the same stream)."""
    assert "Traceback" not in stderr and "Warning" not in stderr, stderr[-3000:]
    lines = [line for line in re.split(r"[\r\n]", stderr) if line.strip()]
    errors = [line for line in lines if line.startswith("error:")]
    assert len(errors) <= 1, errors
    return lines[-1] if lines else ""


EPISODES = 20
"""Per trial of the tiny project."""


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    """Stored views, thresholds and an uninterrupted run (data/reference) of the tiny project."""
    root = tmp_path_factory.mktemp("faults")
    params = merge(yaml.safe_load(PARAMS_FILE.read_text()), TINY)
    # Enough episodes that a fault sent a moment into episode 1 lands before the end on an idle
    # machine too (at 3 per trial the run could finish first).
    params["train"].update(seeds=[0, 1], episodes=EPISODES, workers=2)
    (root / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    for cmd in (
        script("snapshots.py", "--out", "data/snapshots"),
        script("calibrate.py", "--snapshots", "data/snapshots", "--out", "data/calibration"),
    ):
        proc = subprocess.run(cmd, cwd=root, env=ENV, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr[-3000:]
    code, line = run(root, root / "data/reference")
    assert code == 0, line
    return root


# -- what every fault must leave ---------------------------------------------------------------


def files(out: Path) -> dict[str, bytes]:
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}


def assert_as_uninterrupted(project: Path, out: Path, metrics: Path | None = None) -> None:
    """Every file the run wrote is byte for byte the uninterrupted run's."""
    ref = project / "data/reference"
    assert files(out) == files(ref)
    metrics = metrics or out.with_name(out.name + ".json")
    assert metrics.read_bytes() == ref.with_name("reference.json").read_bytes()
    assert Path(f"{metrics}.tsv").read_bytes() == Path(f"{ref}.json.tsv").read_bytes()


def kept(line: str, out: Path) -> dict[int, int]:
    """The episodes the line says are kept, per trial; checked against what is on disk: each
    checkpoint readable and holding that many, each of those episodes' logs complete."""
    from homing.experiment.train import episodes_done
    from homing.records import read_episode

    said = {}
    for trial, what in re.findall(r"trial (\d+) (none|episode 0|episodes 0-\d+)", line):
        said[int(trial)] = 0 if what == "none" else int(what.split("-")[-1].split()[-1]) + 1
    assert sorted(said) == [0, 1], line
    for trial, n in said.items():
        ckpt = out / "trials" / f"trial_{trial:02d}" / "checkpoint.npz"
        assert episodes_done(ckpt) == n, (trial, line)
        for e in range(n):
            ep = read_episode(out / "logs" / f"trial_{trial:02d}" / f"episode_{e:04d}.mcap")
            assert not ep.recovered and len(ep) >= 1
    assert not list(out.rglob("*.tmp"))  # no checkpoint or TSV left half-written
    return said


def wait_for_episode(out: Path, trial: int, episode: int, proc: subprocess.Popen) -> None:
    """Until ``trial`` is writing ``episode`` (the ones before it finished and checkpointed)."""
    part = out / "logs" / f"trial_{trial:02d}" / f"episode_{episode:04d}.mcap.part"
    end = time.time() + 300
    while not part.exists():
        assert proc.poll() is None and time.time() < end, "the run ended before that episode"
        time.sleep(0.02)


# -- the faults --------------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("size", ["16k", "320k"])
def test_a_full_disk_stops_the_run_in_one_line_and_it_resumes(project, size):
    out = project / "data" / f"full_{size}"
    with tmpfs(out.parent / f"disk_{size}", size) as disk:
        run_dir = disk / "train"
        code, line = run(project, run_dir, out.with_name(out.name + ".json"))
        assert code == 2, line
        hit = re.match(
            rf"error: no space left on device writing {re.escape(str(disk))}/(\S+):", line
        )
        assert hit, line
        HIT[re.sub(r"\d+", "N", hit.group(1))] += 1
        assert line.endswith("free space and run `dvc repro train` to resume"), line
        kept(line, run_dir)
        subprocess.run(["mount", "-o", "remount,size=8m", str(disk)], check=True)  # space freed
        code, line = run(project, run_dir, out.with_name(out.name + ".json"))
        assert code == 0, line
        assert_as_uninterrupted(project, run_dir, out.with_name(out.name + ".json"))


@pytest.mark.slow
def test_a_full_disk_at_the_metrics_keeps_every_trial(project):
    out = project / "data/metrics_full"
    shutil.copytree(project / "data/reference", out)  # every trial finished
    with tmpfs(project / "data/metrics_disk", "16k") as disk:
        fill(disk)
        code, line = run(project, out, disk / "train.json")
        assert code == 2, line
        assert line.startswith(f"error: no space left on device writing {disk}/train.json"), line
        assert "every trial is finished and kept; free space and run `dvc repro train`" in line
        assert sorted(p.name for p in disk.iterdir()) == ["filler"]  # no half-written metrics
        (disk / "filler").unlink()
        code, line = run(project, out, disk / "train.json")
        assert code == 0, line
        assert_as_uninterrupted(project, out, disk / "train.json")


@pytest.mark.slow
def test_sigterm_at_a_random_step_stops_in_one_line_and_it_resumes(project):
    out = project / "data/sigterm"
    proc = start(project, out)
    wait_for_episode(out, 0, 1, proc)
    time.sleep(random.Random(2026).uniform(0, 0.5))  # at some step of trial 0's episode 1
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    line = last_line(err)
    assert proc.returncode == 2, err[-2000:]
    assert line.startswith("error: stopped by SIGTERM: the finished episodes"), line
    assert line.endswith("run `dvc repro train` to resume"), line
    assert sum(kept(line, out).values()) < 2 * EPISODES  # really stopped part way
    code, line = run(project, out)
    assert code == 0, line
    assert_as_uninterrupted(project, out)


@pytest.mark.slow
def test_a_killed_run_meets_a_read_only_output_then_resumes(project):
    out = project / "data/killed"
    proc = start(project, out)
    wait_for_episode(out, 1, 1, proc)
    time.sleep(random.Random(2027).uniform(0, 0.5))
    proc.send_signal(signal.SIGKILL)  # no line: the workers die with it (PR_SET_PDEATHSIG)
    proc.communicate(timeout=120)
    before = files(out)
    with read_only(out):
        code, line = run(project, out)
        assert code == 2, line
        assert re.match(rf"error: read-only file system writing {re.escape(str(out))}/", line)
        assert line.endswith("writable and run `dvc repro train` to resume"), line
        kept(line, out)
    assert files(out) == before  # nothing touched
    code, line = run(project, out)
    assert code == 0, line
    assert_as_uninterrupted(project, out)


@pytest.mark.slow
def test_a_killed_worker_stops_the_stage_naming_its_trial_and_it_resumes(project):
    import psutil

    out = project / "data/worker"
    proc = start(project, out)
    wait_for_episode(out, 0, 1, proc)
    end, victim = time.time() + 120, None
    while victim is None and time.time() < end and proc.poll() is None:
        for child in psutil.Process(proc.pid).children():
            with contextlib.suppress(psutil.Error):
                logs = [f.path for f in child.open_files() if f.path.endswith(".mcap.part")]
                if logs:  # a worker in the middle of an episode
                    victim = (child, int(re.search(r"trial_(\d+)", logs[0]).group(1)))
                    break
    assert victim is not None, "no worker was seen writing an episode"
    child, trial = victim
    child.kill()
    _, err = proc.communicate(timeout=120)
    line = last_line(err)
    assert proc.returncode == 2, err[-2000:]
    prefix = f"error: trial {trial} of {out} stopped: its worker process died (killed by SIGKILL)"
    assert line.startswith(prefix), line
    assert line.endswith("run `dvc repro train` to resume"), line
    kept(line, out)
    code, line = run(project, out)
    assert code == 0, line
    assert_as_uninterrupted(project, out)


@pytest.mark.slow
def test_a_damaged_checkpoint_stops_the_resume_and_nothing_is_lost(project):
    out = project / "data/damaged"
    shutil.copytree(project / "data/reference", out)
    ckpt = out / "trials/trial_01/checkpoint.npz"
    ckpt.write_bytes(ckpt.read_bytes()[:-100])  # cut short
    before = files(out)
    proc = subprocess.run(train_cmd(out), cwd=project, env=ENV, capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert proc.stderr.startswith(f"error: {ckpt}: not a readable .npz"), proc.stderr
    assert f"delete {ckpt.parent} and {out}/logs/trial_01" in proc.stderr
    assert files(out) == before  # never a silent restart over the logs
    shutil.rmtree(ckpt.parent)  # what the line says to do: trial 1 trains again
    shutil.rmtree(out / "logs/trial_01")
    code, line = run(project, out)
    assert code == 0, line
    assert_as_uninterrupted(project, out)


# -- the writes themselves ---------------------------------------------------------------------


def test_a_checkpoint_on_a_full_disk_leaves_the_last_one_and_no_temp(tmp_path, params, monkeypatch):
    from homing.experiment.train import read_checkpoint, save_checkpoint
    from tests.damaged_inputs import _learner

    rng = np.random.default_rng(0)
    images = [rng.integers(0, 255, (24, 32, 3), dtype=np.uint8) for _ in range(7)]
    vision, agent = _learner(params, images)
    synced = []
    real_fsync = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: synced.append(fd) or real_fsync(fd))
    with tmpfs(tmp_path / "disk", "200k") as disk:
        path = disk / "checkpoint.npz"
        save_checkpoint(path, agent, vision, [{"episode": 1}], 1)
        assert synced  # flushed to disk before the rename
        first = path.read_bytes()
        (disk / "filler").write_bytes(b"\0" * (200 * 1024 - 2 * len(first)))
        agent.theta += 1.0
        with pytest.raises(OSError) as full:
            save_checkpoint(path, agent, vision, [{"episode": 1}, {"episode": 2}], 2)
        assert full.value.errno == errno.ENOSPC and full.value.filename == str(path)
        assert path.read_bytes() == first and int(read_checkpoint(path)["next_episode"]) == 1
        assert sorted(p.name for p in disk.iterdir()) == ["checkpoint.npz", "filler"]


def test_a_log_on_a_full_disk_names_its_file_and_closes(tmp_path):
    from homing.records import EpisodeWriter, RunMeta, synthetic

    steps = list(synthetic.steps(60, height=48, width=64, seed=1))
    with tmpfs(tmp_path / "disk", "64k") as disk:
        path = disk / "episode_0000.mcap"
        with pytest.raises(OSError) as full:  # the step's error, not a second one from closing
            with EpisodeWriter(path, RunMeta(params={}, seed=0), trial=0, episode=0) as w:
                for s in steps:
                    w.write_step(s)
        assert full.value.errno == errno.ENOSPC
        assert full.value.filename == str(path) + ".part"
        assert w._file.closed and not path.exists()  # a torn .part, never a finished name


def test_a_log_opened_on_a_full_disk_names_its_file(tmp_path):
    from homing.records import EpisodeWriter, RunMeta

    with tmpfs(tmp_path / "disk", "16k") as disk:
        fill(disk)
        path = disk / "episode_0000.mcap"
        with pytest.raises(OSError) as full:  # the header's flush, not the close after it
            EpisodeWriter(path, RunMeta(params={}, seed=0), trial=0, episode=0)
        assert full.value.errno == errno.ENOSPC
        assert full.value.filename == str(path) + ".part"
        assert not path.exists()
