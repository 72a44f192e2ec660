"""A tiny end-to-end `dvc repro` of the whole pipeline in a throwaway copy of the project."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.conftest import ROOT
from tests.test_setup import copy_project, dvc

pytestmark = pytest.mark.slow  # a whole dvc repro, about a minute

TINY = {
    "world": {"camera": {"width": 64, "height": 48}, "max_episode_steps": 30},
    "calibrate": {
        "grid_spacing": 0.25,
        "grid_headings": 4,
        "local_radius": 0.05,
        "local_spacing": 0.05,
        "local_heading_deg": 15.0,
        "local_heading_step_deg": 15.0,
        "backoff_max": 0.1,
        "backoff_step": 0.05,
        "turn_step_deg": 45.0,
    },
    "train": {"seeds": [0, 1], "episodes": 3, "max_episode_steps": 15, "workers": 2},
    "heldout": {"starts": 2, "abductions": 1, "catchment_spacing": 0.4, "catchment_headings": 2},
    "evaluate": {"abduct_after": 3, "max_episode_steps": 8, "catchment_trials": 1},
    "study": {
        "design": "tiny",
        "designs": {
            "tiny": {
                "variants": ["ours", "paper"],
                "seeds": [5, 6],
                "episodes": 2,
                "window": 1,
                "heldout_starts": 2,
            }
        },
        "max_episode_steps": 8,
        "resamples": 100,
    },
    "baselines": {
        "seeds": [0, 1],
        "catchment": ["descent_jdm"],
        # ppo_cnn's CNN needs 36 pixels a side (tests/test_deep_baselines.py runs it)
        "deep": {
            "run": ["ppo_mlp"],
            "seeds": [0],
            "budget": 32,
            "saves": 1,
            "ppo_mlp": {"n_steps": 16, "batch_size": 8, "n_epochs": 1},
        },
    },
    "analyze": {"smooth": 1},
}


def merge(base: dict, over: dict) -> dict:
    for k, v in over.items():
        base[k] = merge(base.get(k, {}), v) if isinstance(v, dict) and k != "variants" else v
    return base


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("project")
    copy_project(root)
    params = yaml.safe_load((root / "params.yaml").read_text())
    tiny = merge(params, TINY)
    # The stage's own trials pooled with another run's eight (analyze.pooled), whichever runs
    # the project itself pools: the last seed set of its first pooled configuration.
    other = next(iter(params["analyze"]["pooled"].values()))[-1]
    tiny["analyze"]["pooled"] = {"ours with another run": ["data/metrics/evaluate.json", other]}
    (root / "params.yaml").write_text(yaml.safe_dump(tiny, sort_keys=False))
    listed = [
        *params["analyze"]["compare"].values(),
        *params["analyze"]["compare_baselines"].values(),
        *(name for names in params["analyze"]["pooled"].values() for name in names),
    ]
    for name in listed:  # other runs' metrics, in git beside the code
        if name != "data/metrics/evaluate.json":  # the evaluate stage's own
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_bytes((ROOT / name).read_bytes())
    proc = dvc("repro", cwd=root)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return root


def test_every_stage_writes_outputs_that_make_sense(project):
    d = project / "data"
    views = json.loads((d / "snapshots/stored_views.json").read_text())["views"]
    assert len(views) == 7
    th = json.loads((d / "calibration/thresholds.json").read_text())
    subsets = th["subsets"]  # all seven views; the paper's three; five
    for calibrated in (th, subsets["1,3,5"], subsets["1,2,3,4,5"]):
        psi = calibrated["psi"]["min_view_mean"]
        assert 0 < psi["psi"] < psi["far_min"] and psi["far_poses_terminating"] == 0
    assert th["psi_prime"] > 0
    train = json.loads((d / "metrics/train.json").read_text())
    assert train["n_trials"] == 2 and train["shortest_path_steps"] > 0
    assert 0 < train["fewest_steps_home"] <= train["shortest_path_steps"]
    logs = sorted((d / "train/logs").rglob("*.mcap"))
    assert len(logs) == 2 * 3
    from homing.records import read_episode

    ep = read_episode(logs[0], images=True)
    parts = yaml.safe_load((project / "params.yaml").read_text())["features"]["parts"]
    assert ep.images.shape[1:] == (48, 64, 3) and ep.phi.shape[1] == 7 * parts * 3 * 86
    paper_log = next((d / "study/paper/logs").rglob("*.mcap"))
    assert read_episode(paper_log).phi.shape[1] == 774  # m = 3: n = 774 as in section V-A
    assert 1 <= len(ep) <= 15
    evaluation = json.loads((d / "metrics/evaluate.json").read_text())
    for policy in ("greedy", "final"):
        assert evaluation[policy]["episodes"] == 2 * (1 + 2 + 1)
        assert 0 <= evaluation[policy]["spl"] <= 1
    study = json.loads((d / "metrics/study.json").read_text())
    assert set(study["variants"]) == {"ours", "paper"}
    assert set(study["rankings"]) == {
        "home_share",
        "steps_ratio",
        "total_steps",
        "heldout_success",
        "heldout_spl",
    }
    for r in study["rankings"].values():
        assert {row["variant"] for row in r["ranking"]} == {"ours", "paper"}
    held = sorted((d / "study/paper/heldout/logs/greedy").rglob("*.mcap"))
    assert len(held) == 2 * 2  # two trials, each from the same two held-out starts
    table = (d / "study.md").read_text()
    assert "| ours |" in table and "| paper |" in table and (d / "study.png").stat().st_size > 0
    figures = {p.name for p in (d / "figures").glob("*.png")}
    assert {
        "fig1_rotation.png",
        "fig5_learning.png",
        "fig6_internals.png",
        "fig6_routes.png",
        "evaluation_map.png",
        "catchment_map.png",
        "yardstick.png",
    } <= figures
    report = (d / "report.md").read_text()
    assert "trials converged" in report and "figures/fig5_learning.png" in report
    assert "## Study (stage `study`)" in report and "study.md" in report
    assert (
        "## Configurations on the same yardstick" in report
        and "figures/catchment_map.png" in report
    )
    # A deep baseline trained at its own budget is not set against ours as if matched.
    assert "`ppo_mlp`" in report and "at unequal budgets" in report
    # another run's deep baselines (analyze.compare_baselines) beside the stage's
    assert "| ppo_mlp, long run (85,221 env steps per run)" in report
    assert "| ppo_mlp, long run |" in report  # its sample-efficiency row
    # the stage's two trials pooled with another run's eight (analyze.pooled)
    pooled = json.loads((d / "metrics/pooled.json").read_text())
    first = pooled["ours with another run"]
    assert (first["runs"], first["trials"]) == (2, 2 + 8) and "## Seed sets pooled" in report
    # Reproducible: nothing changed, nothing reruns.
    again = dvc("status", cwd=project)
    assert "up to date" in again.stdout, again.stdout


def test_dvc_metrics_and_params_compare_without_a_remote(project):
    subprocess.run(["git", "add", "-A"], cwd=project, check=True, capture_output=True)
    subprocess.run(
        ["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "tiny"],
        cwd=project,
        check=True,
        capture_output=True,
    )
    shown = dvc("metrics", "show", cwd=project)
    assert shown.returncode == 0 and "data/metrics/train.json" in shown.stdout, shown.stderr
    plots = subprocess.run(
        [str(Path(sys.executable).parent / "homing"), "plots", "--out", str(project / "offline")],
        cwd=project,
        capture_output=True,
        text=True,
        env={
            **os.environ,
            "PATH": str(Path(sys.executable).parent) + os.pathsep + os.environ["PATH"],
        },
    )
    assert plots.returncode == 0, plots.stderr
    svgs = list((project / "offline").glob("*.svg"))
    assert svgs and all(b"cdn.jsdelivr" not in p.read_bytes() for p in svgs)


def train_cmd(out: str = "data/train", metrics: str = "data/metrics/train.json") -> list[str]:
    inputs = ["--params", "params.yaml", "--snapshots", "data/snapshots"]
    inputs += ["--thresholds", "data/calibration/thresholds.json"]
    outputs = ["--out", out, "--metrics", metrics, "--plots", f"{out}.tsv"]
    return [sys.executable, "pipeline/train.py", *inputs, *outputs]


def run_train(project: Path, out: str) -> subprocess.Popen:
    return subprocess.Popen(
        train_cmd(out, f"{out}.json"),
        cwd=project,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def test_a_killed_training_resumes_to_the_same_result(project):
    params = yaml.safe_load((project / "params.yaml").read_text())
    params["train"].update(seeds=[3], episodes=4, workers=1)
    (project / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    assert run_train(project, "data/straight").wait(timeout=300) == 0
    proc = run_train(project, "data/killed")
    ckpt = project / "data/killed/trials/trial_00/checkpoint.npz"
    deadline = time.time() + 240
    while time.time() < deadline:
        if ckpt.exists():
            with np.load(ckpt) as c:
                if int(c["next_episode"]) >= 2:
                    break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    with np.load(ckpt) as c:
        assert 2 <= int(c["next_episode"]) < 4  # really stopped part way
    assert run_train(project, "data/killed").wait(timeout=300) == 0
    a = (project / "data/straight/trials/trial_00/episodes.tsv").read_text()
    b = (project / "data/killed/trials/trial_00/episodes.tsv").read_text()
    assert a == b
    with np.load(project / "data/straight/trials/trial_00/checkpoint.npz") as x, np.load(ckpt) as y:
        assert np.array_equal(x["agent/theta"], y["agent/theta"])
    assert len(list((project / "data/killed/logs/trial_00").glob("*.mcap"))) == 4
    assert not list((project / "data/killed/logs/trial_00").glob("*.part"))


def test_bad_params_stop_the_stage_with_one_line_and_keep_results(project):
    params = yaml.safe_load((project / "params.yaml").read_text())
    before = (project / "data/metrics/train.json").read_text()
    params["agent"]["lambda"] = 1.5
    params["train"]["seeds"] = [1, 1]
    (project / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    proc = subprocess.run(train_cmd(), cwd=project, capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1
    assert "train.seeds" in proc.stderr
    params["train"]["seeds"] = [1, 2]
    (project / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    proc = subprocess.run(train_cmd(), cwd=project, capture_output=True, text=True)
    assert proc.returncode == 2 and "agent.lambda" in proc.stderr
    assert (project / "data/metrics/train.json").read_text() == before
    assert (project / "data/train/trials/trial_00/checkpoint.npz").exists()
