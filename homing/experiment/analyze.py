"""The analyze stage: the paper's figures (Fig. 1, 5, 6), the evaluation and catchment maps,
the learning animation and data/report.md, from the logs and metrics the other stages wrote."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pydantic

from homing.analysis import figures, sample_efficiency
from homing.analysis.animation import learning_animation
from homing.analysis.calibration_figures import fig1_rotation, jdm_map
from homing.analysis.report import render
from homing.errors import HomingError
from homing.experiment import heldout
from homing.experiment.build import calibrated_for, load_thresholds
from homing.experiment.calibrate import check_calibrated
from homing.experiment.catchment import descent_catchment
from homing.experiment.config import Params
from homing.experiment.pooled import pooled
from homing.experiment.stats import interval
from homing.experiment.summary import TrainMetrics, from_training_start
from homing.experiment.train import (
    CHECKPOINT,
    EPISODES_TSV,
    read_checkpoint,
    read_tsv,
    trial_dir,
    tsv_text,
)
from homing.files import damaged, read_json, read_npz, read_text
from homing.records import find_episode, read_episode
from homing.sim.snapshots import check_params, view_poses
from homing.sim.snapshots import load as load_snapshots


class _Open(pydantic.BaseModel):
    """What analyze reads of another stage's file; the rest is that stage's."""

    model_config = pydantic.ConfigDict(extra="allow", allow_inf_nan=True)


class PolicyMetrics(_Open):
    success_rate: float | None
    success_by_start: dict[str, float | None]
    false_terminations: int
    spl: float | None
    mean_steps_success: float | None


class EvaluateMetrics(_Open):
    """What analyze reads of data/metrics/evaluate.json."""

    success_radius_m: float
    success_heading_deg: float
    greedy: PolicyMetrics | None = None
    final: PolicyMetrics | None = None


class StudyMetrics(_Open):
    """What analyze reads of data/metrics/study.json."""

    design: dict
    reference: str
    shortest_path_steps: int
    rankings: dict[str, dict]


class _HeldoutTrials(_Open):
    per_trial_success: list[float]
    per_trial_spl: list[float]


class _TrainingStartTrials(_Open):
    per_trial_success: list[float]


class _GreedyTrials(_Open):
    heldout: _HeldoutTrials
    training_start: _TrainingStartTrials


class _Run(_Open):
    trials: int


class PooledRunMetrics(_Open):
    """What analyze reads of a run's evaluate metrics to pool it (analyze.pooled)."""

    run: _Run
    greedy: _GreedyTrials
    stability: dict
    catchment: dict | None = None


def listed_file(name: str, where: str, writer: str) -> Path:
    """A metrics file that params lists (``where``), or one line naming it and its fix."""
    path = Path(name)
    if not path.is_file():
        raise HomingError(
            f"{path}: listed in {where}, but there is no such file; write it with {writer} "
            "or take it out of params.yaml"
        )
    return path


def pooled_runs(params: Params) -> dict[str, dict]:
    """Every configuration of ``analyze.pooled``, its runs pooled (homing/experiment/pooled.py)."""
    runs = {}
    for label, names in params.analyze.pooled.items():
        where = f"analyze.pooled under {label!r}"
        writer = 'pipeline/evaluate.py (README, "Measuring another run")'
        runs[label] = [
            read_json(listed_file(name, where, writer), "evaluate", PooledRunMetrics)
            for name in names
        ]
    p = params.evaluate
    return pooled(runs, p.confidence, p.resamples, p.seed)


class DeepRunMetrics(_Open):
    """What analyze reads of another run's baselines metrics (analyze.compare_baselines)."""

    deep: dict


def with_deep_runs(baselines: dict | None, runs: dict[str, str]) -> dict | None:
    """``baselines`` with every deep kind of each listed run added as ``"<kind>, <label>"``:
    the report's tables and the sample-efficiency figure then show them beside the stage's."""
    if not baselines or not runs:
        return baselines
    out = {**baselines, "deep": {**(baselines.get("deep") or {})}}
    kinds = out["deep"]["kinds"] = dict(out["deep"].get("kinds") or {})
    for label, name in runs.items():
        path = listed_file(
            name,
            f"analyze.compare_baselines as {label!r}",
            'pipeline/baselines.py (README, "Deep-RL baselines")',
        )
        other = read_json(path, "baselines", DeepRunMetrics)
        for kind, e in (other["deep"].get("kinds") or {}).items():
            kinds[f"{kind}, {label}"] = e
    return out


EVALUATION_COLUMNS = ("trial", "start", "steps", "success")


def read_train_metrics(path: Path, params: Params) -> dict:
    """data/metrics/train.json, checked against the train section it was trained with."""
    metrics = read_json(path, "train", TrainMetrics)
    n, t = len(params.train.seeds), metrics["trials"]
    if metrics["n_trials"] != n or list(t) != [str(k) for k in range(n)]:
        raise damaged(path, f"not the {n} trials of train.seeds", "train")
    if any(s["episodes"] != params.train.episodes for s in t.values()):
        raise damaged(path, f"not trials of {params.train.episodes} episodes", "train")
    if metrics["config"] != params.train.config:
        raise damaged(path, f"trained {metrics['config']!r}, not train.config", "train")
    return metrics


def read_trial_rows(data: Path, trial: int, episodes: int) -> list[dict]:
    """A trial's metrics rows, from its checkpoint (all ``episodes`` of them), and its
    episodes.tsv checked to be those rows: the TSV is what people and DVC plots read."""
    tdir = trial_dir(data / "train", trial)
    rows = json.loads(str(read_checkpoint(tdir / CHECKPOINT)["rows"]))
    if len(rows) != episodes:
        what = f"holds {len(rows)} episodes, not train.episodes = {episodes}"
        raise damaged(tdir / CHECKPOINT, what, "train")
    if read_text(tdir / EPISODES_TSV, "train") != tsv_text(rows):
        what = "differs from the checkpoint.npz beside it (re-running rewrites it from that)"
        raise damaged(tdir / EPISODES_TSV, what, "train")
    return rows


def _route(logs: Path, trial: int, episode: int) -> tuple[str, np.ndarray, bool]:
    ep = read_episode(find_episode(logs, trial, episode).path)
    start = ep.meta.arena["start"]
    poses = np.vstack([[start["x"], start["y"], start["yaw"]], ep.pose])
    return f"episode {episode + 1}", poses, bool(ep.terminated[-1])


@dataclass(frozen=True)
class Analysis:
    report: str
    """data/report.md's Markdown."""
    pooled: dict[str, dict]
    """``analyze.pooled``'s configurations, seed sets pooled (data/metrics/pooled.json)."""


def analyze(params: Params, params_sha256: str, data: Path, out: Path) -> Analysis:
    """Figures into ``out`` from the stages' outputs under ``data``; the report and the pooled
    seed sets."""
    train, variant = params.train, params.trained()
    train_metrics = read_train_metrics(data / "metrics/train.json", params)
    evaluate_metrics = read_json(data / "metrics/evaluate.json", "evaluate", EvaluateMetrics)
    stored = load_snapshots(data / "snapshots")[1]
    check_params(stored, params.world, params.snapshots, data / "snapshots")
    views = stored["views"]
    thresholds = load_thresholds(data / "calibration/thresholds.json")
    check_calibrated(thresholds, params.calibrate, len(views), data / "calibration/thresholds.json")
    per_trial = {k: read_trial_rows(data, k, train.episodes) for k in range(len(train.seeds))}
    arrays = read_npz(data / "calibration/jdm_map.npz", "calibrate")

    out.mkdir(parents=True, exist_ok=True)
    logs = data / "train/logs"
    layout = read_episode(find_episode(logs, 0, 0).path).meta.arena
    fig1_rotation(arrays, thresholds, out / "fig1_rotation.png")
    jdm_map(arrays, thresholds, layout, views, out / "jdm_map.png")
    shortest = train_metrics["shortest_path_steps"]
    from_start = {k: from_training_start(rows) for k, rows in per_trial.items()}
    figures.fig5(from_start, shortest, out / "fig5_learning.png", params.analyze.smooth)
    figures.fig6_internals(per_trial, out / "fig6_internals.png")
    n = train.episodes
    picks = sorted({0, n // 2 - 1 if n > 2 else 0, n - 1})
    figures.fig6_routes([_route(logs, 0, e) for e in picks], layout, views, out / "fig6_routes.png")
    shown = [e - 1 if e > 0 else n + e for e in params.analyze.animation_episodes]
    learning_animation(
        [find_episode(logs, 0, e).path for e in sorted(set(shown))],
        layout,
        out / "learning.gif",
        views=views,
        max_frames=params.analyze.animation_frames,
    )
    eval_rows = read_tsv(data / "evaluate/episodes.tsv", "evaluate", numeric=EVALUATION_COLUMNS)
    yardstick = heldout.load(
        data / "heldout/yardstick.json", params.world, view_poses(views), params.heldout
    )
    starts = [dict(s) for s in yardstick["starts"]]
    for s in starts:  # an abduction's homing starts where the robot was put down
        if s["displaced_to"]:
            s["pose"] = s["displaced_to"]
    figures.evaluation_map(eval_rows, starts, layout, views, out / "evaluation_map.png")
    figures.yardstick_figure(evaluate_metrics, out / "yardstick.png")
    catchment_rows = read_tsv(
        data / "evaluate/catchment.tsv", "evaluate", numeric=("trial", "pose", "success")
    )
    if catchment_rows:
        figures.catchment_map(
            catchment_rows, yardstick["catchment"], layout, views, out / "catchment_map.png"
        )
    h = params.heldout
    descent = descent_catchment(
        params.world,
        view_poses(views),
        arrays["grid_poses"],
        arrays["grid_jdm"],
        params.calibrate.grid_spacing,
        params.calibrate.grid_headings,
        h.success_radius,
        h.success_heading_deg,
    )
    compare = {
        label: read_json(Path(path), "evaluate", EvaluateMetrics) if Path(path).is_file() else None
        for label, path in params.analyze.compare.items()
    }
    pooled_seed_sets = pooled_runs(params)

    sigma = np.array([[r["sigma_mean"] for r in rows] for rows in per_trial.values()]).mean(axis=0)
    k = min(9, len(sigma) - 1)
    sigma_change = {
        "early_change": float(abs(sigma[k] - sigma[0]) / max(sigma[k], 1e-12)),
        "late_change": float(abs(sigma[-1] - sigma[k]) / max(sigma[k], 1e-12)),
    }
    p = params.evaluate
    over = [t["last_mean_steps"] / shortest for t in train_metrics["trials"].values()]
    meta = {
        "rule": variant.termination.rule,
        "params_hash": params_sha256,
        "descent": descent,
        "last_over_shortest": interval(over, p.confidence, p.resamples, p.seed).as_dict(),
    }
    used = calibrated_for(variant, thresholds)  # a subset of the stored views has its own ψ, ψ′
    base = data / "metrics/baselines.json"
    baselines = read_json(base, "baselines") if base.is_file() else None
    baselines = with_deep_runs(baselines, params.analyze.compare_baselines)
    study_json = data / "metrics/study.json"
    study = read_json(study_json, "study", StudyMetrics) if study_json.is_file() else None
    if baselines and (baselines.get("deep") or {}).get("kinds"):
        curves = sample_efficiency.curves(train_metrics, evaluate_metrics, baselines, study)
        sample_efficiency.figure(curves, out / "sample_efficiency.png")
    report = render(
        train_metrics,
        evaluate_metrics,
        used,
        sigma_change,
        meta,
        compare,
        baselines,
        study,
        pooled_seed_sets,
    )
    return Analysis(report, pooled_seed_sets)
