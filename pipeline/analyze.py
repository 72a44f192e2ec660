"""Stage `analyze`: the paper's figures (Fig. 1, 5, 6) and data/report.md, from logs and metrics."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from homing.analysis import figures
from homing.analysis.calibration_figures import fig1_rotation, jdm_map
from homing.analysis.report import render
from homing.errors import HomingError, exit_on_error
from homing.experiment.build import calibrated_for
from homing.experiment.config import TrainParams, named_variant
from homing.experiment.train import EPISODES_TSV, read_tsv, trial_dir
from homing.params import read_params, validate
from homing.records import find_episode, read_episode
from homing.records.meta import params_hash


def load_json(path: Path) -> dict:
    if not path.is_file():
        raise HomingError(f"{path}: missing; run 'dvc repro' for the stage that writes it")
    return json.loads(path.read_text())


def route(logs: Path, trial: int, episode: int) -> tuple[str, np.ndarray, bool]:
    ep = read_episode(find_episode(logs, trial, episode).path)
    start = ep.meta.arena["start"]
    poses = np.vstack([[start["x"], start["y"], start["yaw"]], ep.pose])
    return f"episode {episode + 1}", poses, bool(ep.terminated[-1])


@exit_on_error
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--data", type=Path, default=Path("data"))
    parser.add_argument(
        "--smooth", type=int, default=None, help="moving mean window (default: params)"
    )
    args = parser.parse_args()
    d = args.data
    params = read_params(args.params)
    train = validate(TrainParams, params.get("train"), "train")
    smooth = args.smooth or int(params.get("analyze", {}).get("smooth", 1))
    variant = named_variant(params, train.config)

    train_metrics = load_json(d / "metrics/train.json")
    evaluate_metrics = load_json(d / "metrics/evaluate.json")
    thresholds = load_json(d / "calibration/thresholds.json")
    views = load_json(d / "snapshots/stored_views.json")["views"]
    per_trial = {
        k: read_tsv(trial_dir(d / "train", k) / EPISODES_TSV) for k in range(len(train.seeds))
    }

    out = d / "figures"
    out.mkdir(parents=True, exist_ok=True)
    with np.load(d / "calibration/jdm_map.npz") as npz:
        arrays = {k: npz[k] for k in npz.files}
    first = read_episode(find_episode(d / "train/logs", 0, 0).path)
    layout = first.meta.arena
    fig1_rotation(arrays, thresholds, out / "fig1_rotation.png")
    jdm_map(arrays, thresholds, layout, views, out / "jdm_map.png")
    shortest = train_metrics["shortest_path_steps"]
    figures.fig5(per_trial, shortest, out / "fig5_learning.png", smooth)
    figures.fig6_internals(per_trial, out / "fig6_internals.png")
    n = train.episodes
    picks = sorted({0, n // 2 - 1 if n > 2 else 0, n - 1})
    routes = [route(d / "train/logs", 0, e) for e in picks]
    figures.fig6_routes(routes, layout, views, out / "fig6_routes.png")
    eval_rows = read_tsv_rows(d / "evaluate/episodes.tsv")
    starts = load_json(d / "evaluate/starts.json")
    for s in starts:  # an abduction's homing starts where the robot was put down
        if s["displaced_to"]:
            s["pose"] = s["displaced_to"]
    figures.evaluation_map(eval_rows, starts, layout, views, out / "evaluation_map.png")

    sigma = np.array([[r["sigma_mean"] for r in rows] for rows in per_trial.values()]).mean(axis=0)
    k = min(9, len(sigma) - 1)
    sigma_change = {
        "early_change": float(abs(sigma[k] - sigma[0]) / max(sigma[k], 1e-12)),
        "late_change": float(abs(sigma[-1] - sigma[k]) / max(sigma[k], 1e-12)),
    }
    meta = {"rule": variant.termination.rule, "params_hash": params_hash(params)}
    used = calibrated_for(variant, thresholds)  # a subset of the stored views has its own ψ, ψ′
    report = render(train_metrics, evaluate_metrics, used, sigma_change, meta)
    (d / "report.md").write_text(report)
    print(f"analyze: figures in {out}, report in {d / 'report.md'}")


def read_tsv_rows(path: Path) -> list[dict]:
    """Evaluation rows keep their strings (policy, kind) and booleans."""
    import csv

    if not path.is_file():
        raise HomingError(f"{path}: missing; run 'dvc repro evaluate'")
    rows = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f, delimiter="\t"):
            rows.append({k: _value(v) for k, v in row.items()})
    return rows


def _value(v: str):
    if v in ("True", "False"):
        return v == "True"
    try:
        return int(v)
    except ValueError:
        try:
            return float(v)
        except ValueError:
            return v


if __name__ == "__main__":
    main()
