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
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from homing.experiment.parallel import run_parallel
from homing.experiment.spec import RunSpec

if TYPE_CHECKING:
    from homing.experiment.inputs import Inputs

CHECKPOINT = "checkpoint.npz"
EPISODES_TSV = "episodes.tsv"


@dataclass(frozen=True, kw_only=True)
class TrialSpec(RunSpec):
    """One trial: logs/trial_KK/*.mcap and trials/trial_KK/{checkpoint.npz,episodes.tsv}."""

    seed: int
    episodes: int
    max_episode_steps: int | None = None


def trial_specs(
    inputs: Inputs,
    variant: dict,
    seeds: list[int],
    episodes: int,
    out: Path,
    recorded: dict,
    log: dict,
    max_episode_steps: int,
) -> list[TrialSpec]:
    """One TrialSpec per seed, sharing the stage's inputs."""
    return [
        TrialSpec(
            trial=k,
            seed=seed,
            episodes=episodes,
            max_episode_steps=max_episode_steps,
            **inputs.run_fields(variant, out, recorded, log),
        )
        for k, seed in enumerate(seeds)
    ]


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


def read_tsv(path: Path) -> list[dict[str, float]]:
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f, delimiter="\t")]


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
    trial: int, stats, sigma: dict, first: np.ndarray, last: np.ndarray, path: float, home: float
) -> dict:
    """One line of per-episode metrics (Fig. 5, Fig. 6 a–c), with ground-truth outcome."""
    s = stats.as_dict()
    row = {
        "trial": trial,
        "episode": stats.episode,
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
    from homing.experiment.build import record_step
    from homing.records import RunMeta, RunRecorder

    # ---- set-up: world, stored views, vision, reward, learner --------------------------
    x = spec.experiment(spec.episodes, spec.seed, spec.max_episode_steps, learn_sigma=True)
    world, views, vision, agent, env = x.world, x.views, x.vision, x.agent, x.env
    run_meta = RunMeta(
        params=spec.params,
        seed=spec.seed,
        arena=x.arena,
        step_period=world.actions.control_period,
    )
    recorder = RunRecorder(Path(spec.out) / "logs", run_meta, **spec.log)

    # ---- resume from the last finished episode -----------------------------------------
    tdir = trial_dir(spec.out, spec.trial)
    tdir.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    start = 0
    if (tdir / CHECKPOINT).exists():
        rows, start = load_checkpoint(tdir / CHECKPOINT, agent, vision)
    logs = Path(spec.out) / "logs" / f"trial_{spec.trial:02d}"
    for stale in logs.glob("*.part"):  # the episode a kill interrupted is run again
        stale.unlink()

    # ---- the Sarsa(λ) loop of Fig. 3 -----------------------------------------------------
    for episode in range(start, spec.episodes):
        obs, info = env.reset(seed=spec.seed)
        m = info["measures"]
        out = agent.begin_episode(m.phi)
        alpha, epsilon = agent.alpha, agent.epsilon
        poses = [info["pose"]]
        episode_path = (
            Path(spec.out) / "logs" / f"trial_{spec.trial:02d}" / f"episode_{episode:04d}.mcap"
        )
        if episode_path.exists():  # finished before a kill, but its checkpoint was not written
            episode_path.unlink()
        with recorder.episode(spec.trial, episode) as log:
            for t in range(1, world.max_episode_steps + 1):
                q, action, exploratory = out.q_values, out.action, out.exploratory
                obs, r, terminated, truncated, info = env.step(action)
                m = info["measures"]
                out = agent.step(r, m.phi, terminated)  # CRUCIAL: learns, then picks a_{t+1}
                poses.append(info["pose"])
                record_step(
                    log, t, obs, info, action, q, exploratory, epsilon, alpha, terminated, truncated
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
        rows.append(episode_row(spec.trial, stats, vision.sigma_stats(), xy[0], last, length, d))
        save_checkpoint(tdir / CHECKPOINT, agent, vision, rows, episode + 1)
        write_tsv(tdir / EPISODES_TSV, rows)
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


def run_trials(specs: list[TrialSpec], workers: int, desc: str = "train") -> dict[int, list[dict]]:
    """Run trials in ``workers`` processes (in this process if 1), with progress bars."""
    total = sum(s.episodes for s in specs)
    done = sum(episodes_done(trial_dir(s.out, s.trial) / CHECKPOINT) for s in specs)
    results = run_parallel(run_trial, specs, workers, desc, total, done)
    return {s.trial: r for s, r in zip(specs, results, strict=True)}
