"""Trials on Ray against the process pool, on a real two-node Ray cluster on this machine
(ray.cluster_utils.Cluster): the same bytes in every file of the run directory, also when a
node is removed or a worker killed mid-episode; a task that fails for good names its trial,
keeps its finished episodes, and a rerun resumes to the same bytes."""

from __future__ import annotations

import functools
import hashlib
import os
import signal
import threading
import time
from pathlib import Path

import pytest

from homing.errors import HomingError
from homing.experiment.build import load_thresholds
from homing.experiment.config import ExecutorParams, Params
from homing.experiment.inputs import Inputs
from homing.experiment.parallel import run_parallel
from homing.experiment.train import (
    CHECKPOINT,
    Budget,
    episodes_done,
    prepare_trials,
    run_trial,
    trial_dir,
)
from homing.params import read_params, validate
from tests.conftest import PARAMS_FILE, ROOT

pytestmark = pytest.mark.slow  # Ray start-up and a few tiny trials, about two minutes

SEEDS, EPISODES, STEPS = [0, 1], 3, 60
"""Two trials of three episodes; 60 steps, so an episode is still running at its step-50
report (the shortest path takes more than 50)."""
HOLD_AT = ("step", 1, 50)
"""(kind, episode, steps) of the report at which a held attempt waits to be killed: in the
middle of episode 1, with episode 0 checkpointed."""


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Inputs:
    """The test params at 64 × 48, stored views rendered at that size, and the committed
    thresholds (what the trials' bytes depend on is the same under every executor)."""
    from homing.sim import snapshots
    from homing.sim.world import World

    os.environ.setdefault("LP_NUM_THREADS", "1")
    data = read_params(PARAMS_FILE)
    data["world"]["camera"].update(width=64, height=48)
    data["baselines"]["deep"]["run"] = ["ppo_mlp", "dqn_mlp"]  # ppo_cnn needs 36 pixels a side
    params = validate(Params, data, "")
    out = tmp_path_factory.mktemp("snapshots")
    poses = snapshots.stored_view_poses(params.world, params.snapshots)
    snapshots.save(out, params.world, poses, snapshots.capture(World(params.world), poses))
    _, meta = snapshots.load(out)
    thresholds = load_thresholds(ROOT / "data" / "calibration" / "thresholds.json")
    return Inputs(params, thresholds, meta["views"], out)


def trial_specs(inputs: Inputs, out: Path):
    budget = Budget(SEEDS, EPISODES, STEPS)
    specs, _ = prepare_trials(
        inputs,
        inputs.params.trained(),
        budget,
        out,
        inputs.params.train.log,
        stage="train",
        train=vars(budget),
    )
    return specs


def hashes(out: Path) -> dict[str, str]:
    """sha256 of every file under ``out``: logs, checkpoints, episodes.tsv, run.json."""
    return {
        p.relative_to(out).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(out.rglob("*"))
        if p.is_file()
    }


def on_ray(address: str | None, max_retries: int = 3) -> ExecutorParams:
    return ExecutorParams(backend="ray", address=address, max_retries=max_retries, dashboard=False)


def run(fn, specs, executor: ExecutorParams | None) -> list:
    total = len(specs) * EPISODES
    return run_parallel(fn, specs, 2, "test", total, executor=executor)


@pytest.fixture(scope="module")
def reference(inputs, tmp_path_factory) -> tuple[dict[str, str], list]:
    """The trials under the default executor: two spawned processes, no Ray."""
    out = tmp_path_factory.mktemp("processes") / "run"
    results = run(run_trial, trial_specs(inputs, out), None)
    files = hashes(out)
    assert len([f for f in files if f.endswith(".mcap")]) == len(SEEDS) * EPISODES
    assert not any(f.endswith(".part") for f in files)
    return files, results


@pytest.fixture(scope="module")
def cluster():
    """A head and one more node, one CPU each: two trials run on two nodes."""
    from ray.cluster_utils import Cluster

    c = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
    c.add_node(num_cpus=1)
    c.wait_for_nodes()
    yield c
    c.shutdown()


# ---- a trial that notes its attempts and can be held for a kill ---------------------------


def watched_trial(marks: str, hold_trial: int | None, spare_node: str | None, spec, progress):
    """``run_trial``, noting each attempt as 'node pid first-episode' in ``marks``. The first
    attempt of trial ``hold_trial`` (or of any trial not on node ``spare_node``) waits at
    HOLD_AT to be killed; the hold is in the progress report, so it changes no file."""
    import ray

    node = ray.get_runtime_context().get_node_id()
    note = Path(marks) / f"trial_{spec.trial}.txt"
    start = episodes_done(trial_dir(spec.out, spec.trial) / CHECKPOINT)
    with open(note, "a") as f:
        f.write(f"{node} {os.getpid()} {start}\n")
    first = len(note.read_text().splitlines()) == 1
    held = first and (spec.trial == hold_trial or (spare_node is not None and node != spare_node))

    def report(kind: str, trial: int, episode: int, steps: int) -> None:
        progress(kind, trial, episode, steps)
        if held and (kind, episode, steps) == HOLD_AT:
            (Path(marks) / f"held_{trial}").touch()
            time.sleep(300)  # killed here

    return run_trial(spec, report)


def attempts(marks: Path, trial: int) -> list[tuple[str, int, int]]:
    lines = (marks / f"trial_{trial}.txt").read_text().split("\n")
    return [(n, int(pid), int(start)) for n, pid, start in (s.split() for s in lines if s)]


class Killer(threading.Thread):
    """Waits until a trial is held, notes the torn episode file, then ``kill(trial, node,
    pid)``; its error, if any, is kept for the test to raise."""

    def __init__(self, marks: Path, out: Path, kill) -> None:
        super().__init__(daemon=True)
        self.marks, self.out, self.kill = marks, out, kill
        self.held: tuple[int, str, int] | None = None
        self.parts: list[str] = []
        self.error: BaseException | None = None

    def run(self) -> None:
        try:
            for _ in range(1200):
                found = sorted(self.marks.glob("held_*"))
                if found:
                    break
                time.sleep(0.1)
            else:
                raise TimeoutError("no trial was held within 120 s")
            trial = int(found[0].name.removeprefix("held_"))
            node, pid, _ = attempts(self.marks, trial)[0]
            self.parts = [p.relative_to(self.out).as_posix() for p in self.out.rglob("*.part")]
            self.held = (trial, node, pid)
            self.kill(trial, node, pid)
        except BaseException as err:
            self.error = err

    def result(self) -> tuple[int, str, int]:
        self.join(timeout=60)
        if self.error is not None:
            raise self.error
        assert self.held is not None
        return self.held


def torn(trial: int) -> str:
    """The held attempt's unfinished log, relative to the run directory."""
    return f"logs/trial_{trial:02d}/episode_{HOLD_AT[1]:04d}.mcap.part"


def sigkill(trial: int, node: str, pid: int) -> None:
    os.kill(pid, signal.SIGKILL)


# ---- the tests ----------------------------------------------------------------------------


# First: in one process, a Ray started here and shut down before the cluster exists leaves
# joining the cluster working; in the other order Ray 2.60 fails to create the progress actor.
# A stage's process calls run_parallel once, so only tests meet the two in one process.
def test_a_killed_worker_is_retried_on_a_ray_started_here(inputs, reference, tmp_path):
    out, marks = tmp_path / "run", tmp_path / "marks"
    marks.mkdir()
    killer = Killer(marks, out, sigkill)
    killer.start()
    fn = functools.partial(watched_trial, str(marks), 1, None)
    results = run(fn, trial_specs(inputs, out), on_ray(None))
    trial, _, pid = killer.result()
    assert torn(trial) in killer.parts
    tries = attempts(marks, trial)
    assert trial == 1 and len(tries) == 2 and tries[1][1] != pid and tries[1][2] == HOLD_AT[1]
    assert results == reference[1]
    assert hashes(out) == reference[0]


def test_two_nodes_give_the_bytes_of_the_process_pool(inputs, reference, cluster, tmp_path, capsys):
    out, marks = tmp_path / "run", tmp_path / "marks"
    marks.mkdir()
    fn = functools.partial(watched_trial, str(marks), None, None)
    results = run(fn, trial_specs(inputs, out), on_ray(cluster.address))
    bars = capsys.readouterr().err  # the driver's bars saw every episode of both trials
    assert f"{len(SEEDS) * EPISODES}/{len(SEEDS) * EPISODES}" in bars
    assert all(f"trial {k}, episode {EPISODES}, done in" in bars for k in range(len(SEEDS)))
    assert results == reference[1]
    assert hashes(out) == reference[0]
    nodes = {attempts(marks, k)[0][0] for k in range(len(SEEDS))}
    assert len(nodes) == 2  # one trial on each node, each run once
    assert all(len(attempts(marks, k)) == 1 for k in range(len(SEEDS)))


def test_a_node_removed_mid_episode_and_the_run_still_ends_identical(
    inputs, reference, cluster, tmp_path
):
    import ray

    out, marks = tmp_path / "run", tmp_path / "marks"
    marks.mkdir()
    if not cluster.worker_nodes:
        cluster.add_node(num_cpus=1)
        cluster.wait_for_nodes()
    head = cluster.head_node.node_id

    def remove(trial: int, node: str, pid: int) -> None:
        (victim,) = [n for n in cluster.worker_nodes if n.node_id == node]
        cluster.remove_node(victim, allow_graceful=False)

    killer = Killer(marks, out, remove)
    killer.start()
    fn = functools.partial(watched_trial, str(marks), None, head)
    results = run(fn, trial_specs(inputs, out), on_ray(cluster.address))
    trial, node, _ = killer.result()
    assert node != head and not ray.is_initialized()
    assert torn(trial) in killer.parts  # killed mid-episode
    tries = attempts(marks, trial)
    assert len(tries) == 2 and tries[1][0] == head  # retried on the node that is left
    assert tries[1][2] == HOLD_AT[1]  # and resumed from its checkpoint, not from scratch
    assert results == reference[1]
    assert hashes(out) == reference[0]
    cluster.add_node(num_cpus=1)  # as the other tests expect it
    cluster.wait_for_nodes()


def test_a_task_that_fails_for_good_names_its_trial_and_a_rerun_resumes(
    inputs, reference, cluster, tmp_path
):
    out, marks = tmp_path / "run", tmp_path / "marks"
    marks.mkdir()
    killer = Killer(marks, out, sigkill)
    killer.start()
    fn = functools.partial(watched_trial, str(marks), 1, None)
    with pytest.raises(HomingError) as failed:
        run(fn, trial_specs(inputs, out), on_ray(cluster.address, max_retries=0))
    killer.result()
    message = str(failed.value)
    assert "\n" not in message
    assert message.startswith(f"trial 1 of {out} failed on Ray after 0 retries")
    assert len(attempts(marks, 1)) == 1  # no retry
    kept = episodes_done(trial_dir(out, 1) / CHECKPOINT)
    assert kept == HOLD_AT[1]  # its finished episode is kept
    # A rerun (here under the process pool) resumes and ends as an uninterrupted run.
    results = run(run_trial, trial_specs(inputs, out), None)
    assert results == reference[1]
    assert hashes(out) == reference[0]


def test_the_train_stage_writes_the_same_bytes_with_any_number_of_workers(inputs, tmp_path):
    # How many processes run the trials is not part of the run: not of its logs' params
    # record, nor of its fingerprint.
    from homing.experiment.train import train

    p = inputs.params
    runs = {}
    for workers in (1, 2):
        t = p.train.model_copy(
            update={"seeds": SEEDS, "episodes": 2, "max_episode_steps": 15, "workers": workers}
        )
        moved = Inputs(
            p.model_copy(update={"train": t}), inputs.thresholds, inputs.views, inputs.snapshots
        )
        train(moved, tmp_path / f"workers_{workers}")
        runs[workers] = hashes(tmp_path / f"workers_{workers}")
    assert len([f for f in runs[1] if f.endswith(".mcap")]) == len(SEEDS) * 2
    assert runs[1] == runs[2]
