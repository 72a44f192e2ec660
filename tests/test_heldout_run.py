"""The yardstick on a tiny trained run: catchment, stability, another run directory, the probe.

Real `dvc repro` of the stages up to `evaluate` in a throwaway copy of the project, at the
end-to-end test's tiny sizes (64 × 48 camera, a few episodes), then the probe command on it.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from homing.experiment.train import read_tsv
from tests.test_pipeline_e2e import TINY, merge
from tests.test_setup import copy_project, dvc

pytestmark = pytest.mark.slow  # a dvc repro of five stages, about a minute

SMALL = {
    "heldout": {"starts": 3, "abductions": 1, "catchment_spacing": 0.35, "catchment_headings": 2},
    "evaluate": {"catchment_trials": 1, "resamples": 500},
}


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("yard")
    copy_project(root)
    params = yaml.safe_load((root / "params.yaml").read_text())
    params = merge(merge(params, json.loads(json.dumps(TINY))), SMALL)
    (root / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    proc = dvc("repro", "evaluate", cwd=root)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return root


def evaluate_cmd(train: str, out: str, metrics: str) -> list[str]:
    return [
        sys.executable,
        "pipeline/evaluate.py",
        *("--params", "params.yaml", "--snapshots", "data/snapshots"),
        *("--thresholds", "data/calibration/thresholds.json"),
        *("--heldout", "data/heldout/yardstick.json", "--train", train),
        *("--out", out, "--metrics", metrics),
    ]


def evaluated(project: Path, train: str, out: str) -> None:
    """``pipeline/evaluate.py`` of the run in ``train`` into ``out`` (and ``out``.json)."""
    proc = subprocess.run(
        evaluate_cmd(train, out, f"{out}.json"), cwd=project, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr[-2000:]


def homing(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    exe = Path(sys.executable).with_name("homing")
    return subprocess.run([str(exe), *args], cwd=cwd, capture_output=True, text=True)


def test_the_catchment_counts_every_grid_pose_of_the_chosen_trials(project):
    d = project / "data"
    yardstick = json.loads((d / "heldout/yardstick.json").read_text())
    grid = yardstick["catchment"]["poses"]
    assert grid and len(grid) % 2 == 0
    rows = read_tsv(d / "evaluate/catchment.tsv")
    assert len(rows) == len(grid) and {r["trial"] for r in rows} == {0}  # the first trial only
    assert [r["pose"] for r in rows] == list(range(len(grid)))
    c = json.loads((d / "metrics/evaluate.json").read_text())["catchment"]
    share = sum(r["success"] for r in rows) / len(rows)
    assert c["trials"] == [0] and c["poses"] == len(grid)
    assert c["per_trial"] == [share] and c["share"]["mean"] == share
    assert c["share"]["ci_low"] is None  # one trial: no interval
    assert c["area_m2"]["mean"] == pytest.approx(share * yardstick["free_area_m2"])
    assert 0.3 < yardstick["free_area_m2"] < 1.15 * 1.0


def test_the_metrics_carry_intervals_and_the_stability_of_each_trial(project):
    e = json.loads((project / "data/metrics/evaluate.json").read_text())
    for policy in ("greedy", "final"):
        h = e[policy]["heldout"]
        assert h["starts"] == 3 and h["success"]["n"] == 2
        lo, hi = h["success"]["ci_low"], h["success"]["ci_high"]
        assert lo <= h["success"]["mean"] <= hi
        assert len(h["per_trial_success"]) == 2
        assert e[policy]["episodes"] == 2 * (1 + 3 + 1)
    s = e["stability"]
    assert set(s["trials"]) == {"0", "1"} and s["window"] == 50
    for k, t in s["trials"].items():
        rows = read_tsv(project / f"data/train/trials/trial_{int(k):02d}/episodes.tsv")
        from_start = [r for r in rows if r["from_training_start"]]
        assert t["window"] == len(from_start) <= 3  # its episodes from the training start
        if not from_start:
            assert t["home_share"] is None and not t["stable"]
            continue
        assert t["home_share"] == sum(r["reached_home"] for r in from_start) / len(from_start)
        assert t["stable"] == (
            t["home_share"] >= 0.9 and t["steps_ratio"] is not None and t["steps_ratio"] <= 2
        )
    assert e["run"] == {"name": "ours", "trials": 2, "episodes": 3}


def test_any_run_directory_can_be_measured_and_the_same_run_gives_the_same_rows(project):
    evaluated(project, "data/train", "data/again")
    d = project / "data"
    assert (d / "again/episodes.tsv").read_text() == (d / "evaluate/episodes.tsv").read_text()
    assert (d / "again/catchment.tsv").read_text() == (d / "evaluate/catchment.tsv").read_text()
    # A run still training, and a folder that holds no run: one line each, exit 2.
    partial = d / "partial"
    shutil.copytree(d / "train", partial)
    ckpt = partial / "trials/trial_01/checkpoint.npz"
    ckpt.unlink()
    for run, says in (("data/partial", "checkpoint.npz: missing"), ("data/none", "no trained")):
        proc = subprocess.run(
            evaluate_cmd(run, "data/bad", "data/bad.json"),
            cwd=project,
            capture_output=True,
            text=True,
        )
        assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
        assert says in proc.stderr and "Traceback" not in proc.stderr
    assert not (d / "bad").exists()


def test_probe_names_a_pose_inside_an_object_and_exits_2(project):
    proc = homing(
        "probe",
        "data/train",
        "--trial",
        "0",
        "--pose",
        "1.02",
        "0.80",
        "0",
        "--save",
        "x.rrd",
        cwd=project,
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "--pose" in proc.stderr and "cone" in proc.stderr
    assert not (project / "x.rrd").exists()


def test_probe_runs_the_learner_from_a_pose_and_saves_the_episode(project, tmp_path):
    out = tmp_path / "probe.rrd"
    logs = tmp_path / "logs"
    proc = homing(
        "probe",
        "data/train",
        "--trial",
        "1",
        "--pose",
        "0.5",
        "0.4",
        "90",
        "--save",
        str(out),
        "--log",
        str(logs),
        cwd=project,
    )
    assert proc.returncode == 0, proc.stderr
    assert "probe: trial 1, greedy policy from (0.500, 0.400, 90°)" in proc.stderr
    assert out.stat().st_size > 1000
    from homing.records import read_episode

    ep = read_episode(logs / "trial_01/episode_0000.mcap")
    assert 1 <= len(ep) <= 8  # evaluate.max_episode_steps of the tiny params
    start = ep.meta.arena["start"]
    assert (start["x"], start["y"]) == (0.5, 0.4)
    assert ep.meta.params["probe"]["policy"] == "greedy"


def test_a_run_keeps_the_policy_that_validates_best_and_trains_the_same(project):
    """train.select rule 'validation': the same training (episodes and final θ as the plain
    run's), Q saved after the candidate episodes, each one's greedy policy run from the
    validation starts, the best kept; evaluate measures the kept Q; a trial killed after its
    last episode but before its validation validates again, to the same result."""
    import numpy as np

    params = yaml.safe_load((project / "params.yaml").read_text())
    params["train"]["select"] = {
        "rule": "validation",
        "rank": "arrivals",
        "every": 1,
        "last": 2,
        "starts": 2,
        "seed": 5,
    }
    (project / "params_keep.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    cmd = [
        sys.executable,
        "pipeline/train.py",
        *("--params", "params_keep.yaml", "--snapshots", "data/snapshots"),
        *("--thresholds", "data/calibration/thresholds.json", "--out", "data/keep"),
        *("--metrics", "data/keep.json", "--plots", "data/keep.tsv"),
    ]
    proc = subprocess.run(cmd, cwd=project, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    d = project / "data"
    kept = {}
    for k in (0, 1):
        tdir = f"trials/trial_{k:02d}"
        assert (d / "keep" / tdir / "episodes.tsv").read_bytes() == (
            d / "train" / tdir / "episodes.tsv"
        ).read_bytes()
        with (
            np.load(d / "keep" / tdir / "checkpoint.npz") as z,
            np.load(d / "train" / tdir / "checkpoint.npz") as plain,
        ):
            assert np.array_equal(z["agent/theta"], plain["agent/theta"])
            assert sorted(f for f in z.files if f.startswith("select/q/")) == [
                "select/q/0002",
                "select/q/0003",
            ]
            successes = z["select/successes"]
            assert successes[:, 0].tolist() == [2, 3] and set(successes[:, 1]) <= {0, 1, 2}
            best = successes[:, 1].max()
            assert int(z["select/kept"]) == max(e for e, n in successes if n == best)
            assert z["select/steps"][:, 0].tolist() == [2, 3] and "select/rank" not in z.files
            assert z["select/runs"][:, 0].tolist() == [2, 3]
            assert dict(z["select/runs"].tolist())[int(z["select/kept"])] == 2  # every start
            kept[k] = (int(z["select/kept"]), successes.copy(), dict(z["select/runs"].tolist()))

    evaluated(project, "data/keep", "data/keep_ev")
    plain_rows = read_tsv(d / "evaluate/episodes.tsv")
    kept_rows = read_tsv(d / "keep_ev/episodes.tsv")
    for k, (episode, *_) in kept.items():  # a trial that kept its last Q is measured as before
        if episode == 3:
            mine = [r for r in kept_rows if r["trial"] == k]
            assert mine == [r for r in plain_rows if r["trial"] == k]

    ckpt = d / "keep/trials/trial_01/checkpoint.npz"
    with np.load(ckpt) as z:
        state = {f: z[f] for f in z.files if f not in ("select/kept", "select/successes")}
    with open(ckpt, "wb") as f:
        np.savez(f, **state)
    proc = subprocess.run(cmd, cwd=project, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    with np.load(ckpt) as z:
        assert int(z["select/kept"]) == kept[1][0]
        assert np.array_equal(z["select/successes"], kept[1][1])

    # Another rank validates the trained trials again and trains nothing: no log is rewritten.
    logs = sorted((d / "keep/logs").rglob("*.mcap"))
    written = {f: f.stat().st_mtime_ns for f in logs}
    params["train"]["select"]["rank"] = "arrivals_then_steps"
    (project / "params_keep.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    proc = subprocess.run(cmd, cwd=project, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert {f: f.stat().st_mtime_ns for f in sorted((d / "keep/logs").rglob("*.mcap"))} == written
    for k in (0, 1):
        with np.load(d / f"keep/trials/trial_{k:02d}/checkpoint.npz") as z:
            assert str(z["select/rank"]) == "arrivals_then_steps"
            runs = dict(z["select/runs"].tolist())
            arrivals = dict(z["select/successes"].tolist())
            before = dict(kept[k][1].tolist())
            # A candidate that ran every start under both ranks arrived as often under each.
            whole = [e for e in runs if runs[e] == kept[k][2][e] == 2]
            assert all(arrivals[e] == before[e] for e in whole)
            steps = dict(z["select/steps"].tolist())
            best = max(arrivals.values())
            fewest = min(steps[e] for e, n in arrivals.items() if n == best)
            ranked = max(e for e, n in arrivals.items() if n == best and steps[e] == fewest)
            assert int(z["select/kept"]) == ranked
