"""Training (section V): trials of Sarsa(λ) episodes from the training start, every step logged.

Reads top to bottom like a CleanRL script, but is importable: ``run_trial`` is one trial's
loop; ``run_trials`` runs several in worker processes with progress bars. After every episode
a trial saves a checkpoint (learner, σ statistics, metrics so far), so a killed run resumes
from its last finished episode and ends exactly as an uninterrupted run would.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from homing.experiment.config import ExecutorParams, LogParams, Variant
from homing.experiment.parallel import run_parallel
from homing.experiment.spec import RunSpec
from homing.records.meta import params_hash

if TYPE_CHECKING:
    from homing.experiment.inputs import Inputs

CHECKPOINT = "checkpoint.npz"
EPISODES_TSV = "episodes.tsv"


@dataclass(frozen=True, kw_only=True)
class TrialSpec(RunSpec):
    """One trial: logs/trial_KK/*.mcap and trials/trial_KK/{checkpoint.npz,episodes.tsv}."""

    seed: int
    episodes: int
    near: tuple[float, float]
    """The termination region (calibrate's near radius, heading): no start is drawn inside."""


@dataclass(frozen=True)
class Budget:
    """Trials × episodes × steps of one configuration's run."""

    seeds: list[int]
    episodes: int
    max_episode_steps: int


def prepare_trials(
    inputs: Inputs, variant: Variant, budget: Budget, out: Path, log: LogParams, **record: Any
) -> tuple[list[TrialSpec], bool]:
    """One TrialSpec per seed of ``budget``, and whether ``out`` holds this run already.

    ``record`` names the stage's sections that shape the result; with the inputs they make
    the run's fingerprint: a run directory with another fingerprint is emptied, one with the
    same is resumed from its checkpoints."""
    recorded = inputs.recorded(variant, **record)
    resumed = prepare_run_dir(out, params_hash(recorded))
    fields = inputs.run_fields(variant, out, recorded, log, budget.max_episode_steps)
    near = inputs.thresholds["near"]
    specs = [
        TrialSpec(
            trial=k,
            seed=seed,
            episodes=budget.episodes,
            near=(near["radius_m"], near["heading_deg"]),
            **fields,
        )
        for k, seed in enumerate(budget.seeds)
    ]
    return specs, resumed


def trial_dir(out: str | Path, trial: int) -> Path:
    return Path(out) / "trials" / f"trial_{trial:02d}"


def _atomic_write(path: Path, write: Callable[[Path], None]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    write(tmp)
    os.replace(tmp, path)


def write_tsv(path: Path, rows: list[dict[str, Any]]) -> None:
    def write(tmp: Path) -> None:
        with open(tmp, "w", newline="") as f:
            if rows:
                w = csv.DictWriter(f, fieldnames=list(rows[0]), delimiter="\t")
                w.writeheader()
                w.writerows(rows)

    _atomic_write(path, write)


def read_tsv(path: Path) -> list[dict[str, Any]]:
    """Rows of a TSV that ``write_tsv`` wrote: numbers as int or float, True/False as bool,
    anything else as text."""
    with open(path, newline="") as f:
        return [{k: _value(v) for k, v in row.items()} for row in csv.DictReader(f, delimiter="\t")]


def _value(v: str) -> Any:
    if v in ("True", "False"):
        return v == "True"
    for kind in (int, float):
        try:
            return kind(v)
        except ValueError:
            pass
    return v


def save_checkpoint(path: Path, agent, vision, rows: list[dict], next_episode: int) -> None:
    state = {f"agent/{k}": v for k, v in agent.state_dict().items()}
    state.update({f"vision/{k}": v for k, v in vision.state_dict().items()})
    state["next_episode"] = np.array(next_episode)
    state["rows"] = np.array(json.dumps(rows))

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, **state)

    _atomic_write(path, write)


def episodes_done(path: Path) -> int:
    """Episodes a checkpoint holds (0 if there is none): where a resumed trial starts."""
    if not path.exists():
        return 0
    with np.load(path) as data:
        return int(data["next_episode"])


def load_checkpoint(path: Path, agent, vision) -> tuple[list[dict], int]:
    with np.load(path, allow_pickle=False) as data:
        state = {k: data[k] for k in data.files}
    agent.load_state_dict({k[6:]: v for k, v in state.items() if k.startswith("agent/")})
    vision.load_state_dict({k[7:]: v for k, v in state.items() if k.startswith("vision/")})
    return json.loads(str(state["rows"])), int(state["next_episode"])


def episode_row(
    trial: int,
    stats,
    sigma: dict,
    first: np.ndarray,
    last: np.ndarray,
    path: float,
    home: float,
    from_training_start: bool,
) -> dict:
    """One line of per-episode metrics (Fig. 5, Fig. 6 a–c), with ground-truth outcome."""
    s = stats.as_dict()
    row = {
        "trial": trial,
        "episode": stats.episode,
        "from_training_start": int(from_training_start),
        "start_x": float(first[0]),
        "start_y": float(first[1]),
        "steps": stats.steps,
        "return": stats.episode_return,
        "reached_home": int(stats.terminated),
        "epsilon": stats.epsilon,
        "alpha": stats.alpha,
        "explore_share": stats.exploratory_actions / max(stats.actions_chosen, 1),
        "mean_abs_delta": stats.mean_abs_delta,
        "path_length": path,
        "final_distance_to_view": home,
        "final_x": float(last[0]),
        "final_y": float(last[1]),
    }
    row.update({k: v for k, v in s.items() if k.startswith("theta")})
    row.update(sigma)
    return row


def run_trial(
    spec: TrialSpec, progress: Callable[[str, int, int, int], None] | None = None
) -> list[dict]:
    """Train one trial (resuming from its checkpoint if there is one); returns its metrics rows."""
    # Imports here: worker processes import SAPIEN only after their environment is set.
    from homing.experiment.starts import StartSampler
    from homing.experiment.task import step_record
    from homing.records import RunMeta, RunRecorder, episode_path

    # ---- set-up: world, stored views, vision, reward, learner --------------------------
    x = spec.experiment(spec.episodes, spec.seed, learn_sigma=True)
    world, views, vision, agent, env = x.world, x.views, x.vision, x.agent, x.env
    run_meta = RunMeta(
        params=spec.params,
        seed=spec.seed,
        arena=x.arena,
        step_period=world.actions.control_period,
    )
    logs = Path(spec.out) / "logs"
    fixed_recorder = RunRecorder(logs, run_meta, **spec.log.model_dump())
    starts = StartSampler(spec.variant.starts, world, views, spec.near, spec.seed)

    # ---- resume from the last finished episode -----------------------------------------
    tdir = trial_dir(spec.out, spec.trial)
    tdir.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    start = 0
    if (tdir / CHECKPOINT).exists():
        rows, start = load_checkpoint(tdir / CHECKPOINT, agent, vision)
    for stale in episode_path(logs, spec.trial, 0).parent.glob("*.part"):
        stale.unlink()  # the episode a kill interrupted is run again

    # ---- the Sarsa(λ) loop of Fig. 3 -----------------------------------------------------
    for episode in range(start, spec.episodes):
        # Gymnasium's contract: seed once, at the first reset (the start is fixed, so a
        # resumed trial's first reset draws nothing the uninterrupted one would not).
        pose = starts.pose(episode, agent.arrivals)
        fixed = pose == starts.fixed
        if not fixed:  # the episode's log draws its own start on the map
            arena = {**x.arena, "start": dict(zip(("x", "y", "yaw"), pose, strict=True))}
            recorder = RunRecorder(logs, replace(run_meta, arena=arena), **spec.log.model_dump())
        else:
            recorder = fixed_recorder
        seed = spec.seed if episode == start else None
        obs, info = env.reset(seed=seed, options={"pose": pose})
        m = info["measures"]
        out = agent.begin_episode(m.phi)
        alpha, epsilon = agent.alpha, agent.epsilon
        poses = [info["pose"]]
        path = episode_path(logs, spec.trial, episode)
        if path.exists():  # finished before a kill, but its checkpoint was not written
            path.unlink()
        with recorder.episode(spec.trial, episode) as log:
            t = 0
            while True:
                t += 1
                q, action, exploratory = out.q_values, out.action, out.exploratory
                obs, r, terminated, truncated, info = env.step(action)
                truncated = truncated and not terminated  # home on the last step is home
                m = info["measures"]
                out = agent.step(r, m.phi, terminated)  # CRUCIAL: learns, then picks a_{t+1}
                poses.append(info["pose"])
                choice = dict(action=action, q=q, exploratory=exploratory, epsilon=epsilon)
                log.write_step(
                    step_record(t, obs, info, terminated, truncated, alpha=alpha, **choice)
                )
                if progress and t % 50 == 0:
                    progress("step", spec.trial, episode, t)
                if terminated or truncated:
                    break
        stats = agent.end_episode()
        xy = np.asarray(poses)
        length = float(np.hypot(*np.diff(xy[:, :2], axis=0).T).sum())
        last = xy[-1]
        d = min(math.hypot(last[0] - v.x, last[1] - v.y) for v in views)
        sigma = vision.sigma_stats()
        rows.append(episode_row(spec.trial, stats, sigma, xy[0], last, length, d, fixed))
        # The table first: a kill between the two repeats this episode from the checkpoint
        # before it, and both files agree again; the other order left the table a row short.
        write_tsv(tdir / EPISODES_TSV, rows)
        save_checkpoint(tdir / CHECKPOINT, agent, vision, rows, episode + 1)
        if progress:
            progress("episode", spec.trial, episode, stats.steps)
    env.close()
    return rows


# ---- running several trials ------------------------------------------------------------


def prepare_run_dir(out: Path, fingerprint: str) -> bool:
    """Keep ``out`` if it holds a run with the same fingerprint (resume), else empty it.

    Returns True when resuming. The fingerprint covers everything that shapes the result."""
    stamp = out / "run.json"
    if stamp.exists():
        try:
            if json.loads(stamp.read_text()).get("fingerprint") == fingerprint:
                return True
        except json.JSONDecodeError:
            pass
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    stamp.write_text(json.dumps({"fingerprint": fingerprint}) + "\n")
    return False


def remove_stale_runs(root: Path, keep: list[str]) -> list[Path]:
    """Delete the run directories under ``root`` not named in ``keep`` (a renamed or dropped
    variant); returns them. A persisted output then holds only what its stage writes now."""
    if not root.is_dir():
        return []
    stale = [d for d in sorted(root.iterdir()) if d.is_dir() and d.name not in keep]
    for d in stale:
        shutil.rmtree(d)
    return stale


def run_trials(
    specs: list[TrialSpec],
    workers: int,
    desc: str = "train",
    executor: ExecutorParams | None = None,
) -> dict[int, list[dict]]:
    """Run trials in ``workers`` processes (in this process if 1) or on Ray, with progress bars."""
    total = sum(s.episodes for s in specs)
    done = sum(episodes_done(trial_dir(s.out, s.trial) / CHECKPOINT) for s in specs)
    results = run_parallel(run_trial, specs, workers, desc, total, done, executor)
    return {s.trial: r for s, r in zip(specs, results, strict=True)}


# ---- the train stage ------------------------------------------------------------------

CURVE_COLUMNS = ("steps", "return", "epsilon", "alpha", "explore_share", "reached_home")


@dataclass(frozen=True)
class TrainResult:
    metrics: dict[str, Any]
    """data/metrics/train.json: headline numbers per trial and over trials."""
    curves: list[dict[str, Any]]
    """data/plots/train.tsv: per episode, each column's mean and spread over trials."""
    resumed: bool


def train(inputs: Inputs, out: Path) -> TrainResult:
    """Section V: ``train.config`` trained for ``train.seeds`` × ``train.episodes`` into ``out``,
    resuming a run of the same fingerprint; its headline numbers against the planner."""
    from homing.experiment import summary
    from homing.sim.planner import shortest_path

    p = inputs.params.train
    variant = inputs.params.trained()
    budget = Budget(p.seeds, p.episodes, p.max_episode_steps)
    specs, resumed = prepare_trials(inputs, variant, budget, out, p.log, train=p.model_dump())
    per_trial = run_trials(specs, p.workers, f"train[{p.config}]", inputs.params.executor)

    world, near = inputs.params.world, inputs.thresholds["near"]
    start, views = (world.start.x, world.start.y, world.start.yaw), inputs.view_poses(variant)
    best = shortest_path(world, start, views)
    fewest = shortest_path(world, start, views, near["radius_m"], near["heading_deg"])
    metrics = summary.run_summary(per_trial, best.steps, fewest.steps)
    metrics["config"] = p.config
    return TrainResult(metrics, summary.curves(per_trial, CURVE_COLUMNS), resumed)
