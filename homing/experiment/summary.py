"""Headline numbers of a training run, from its per-episode metrics rows."""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import Field

from homing.files import FileModel

WINDOW = 50
"""Episodes averaged at the start and end of a trial; the convergence test asks the last
window's mean steps to be at most a third of the first's."""


def from_training_start(rows: list[dict]) -> list[dict]:
    """The episodes that began at the training start (all of them under the paper's protocol):
    the ones whose steps compare with the training start's shortest path."""
    return [r for r in rows if r.get("from_training_start", 1)]


Count = Annotated[int, Field(ge=0)]
Number = Annotated[float, Field(ge=0)]
Measured = Annotated[float, Field(ge=0, allow_inf_nan=True)]
"""NaN where a trial had no episode from the training start (exploring starts)."""


class TrialSummary(FileModel):
    episodes: Count
    episodes_from_training_start: Count
    window: Count
    first_mean_steps: Measured
    last_mean_steps: Measured
    converged: bool
    home_rate_last: Annotated[float, Field(ge=0, le=1, allow_inf_nan=True)]
    total_steps: Count
    convergence_possible: bool


class TrainMetrics(FileModel):
    """The schema of data/metrics/train.json (``run_summary`` and the train stage's config)."""

    trials: Annotated[
        dict[Annotated[str, Field(pattern="^[0-9]+$")], TrialSummary], Field(min_length=1)
    ]
    converged_trials: Count
    convergence_possible_trials: Count
    n_trials: Count
    last_mean_steps: Measured
    last_mean_over_shortest: Measured
    shortest_path_steps: Annotated[int, Field(ge=1)]
    fewest_steps_home: Count
    total_steps: Count
    config: str


def trial_summary(rows: list[dict], window: int = WINDOW) -> dict:
    """The first and last ``window`` episodes from the training start, and the trial's total."""
    total, episodes = int(sum(r["steps"] for r in rows)), len(rows)
    rows = from_training_start(rows)
    steps = np.array([r["steps"] for r in rows], dtype=float)
    home = np.array([r["reached_home"] for r in rows], dtype=float)
    w = min(window, max(len(rows) // 2, 1))
    if not rows:  # exploring starts: no episode began at the training start
        first = last = float("nan")
    else:
        first, last = float(steps[:w].mean()), float(steps[-w:].mean())
    return {
        "episodes": episodes,
        "episodes_from_training_start": len(rows),
        "window": w,
        "first_mean_steps": first,
        "last_mean_steps": last,
        "converged": bool(last <= first / 3),
        "home_rate_last": float(home[-w:].mean()) if rows else float("nan"),
        "total_steps": total,
    }


def run_summary(per_trial: dict[int, list[dict]], shortest_path: int, fewest_home: int) -> dict:
    """Headline numbers. ``fewest_home``: the fewest actions from the training start into the
    region where the JDM may end an episode (calibrate's ``near`` radius and heading of a
    stored view; ``shortest_path`` ends closer, within the planner's 3 cm and 15°). No episode
    reaches home in fewer, so a trial whose first-window mean is under 3 × ``fewest_home``
    cannot pass the convergence test, whatever it learns."""
    trials = {str(k): trial_summary(v) for k, v in sorted(per_trial.items())}
    for t in trials.values():
        t["convergence_possible"] = bool(t["first_mean_steps"] / 3 >= fewest_home)
    last = np.array([t["last_mean_steps"] for t in trials.values()])
    return {
        "trials": trials,
        "converged_trials": int(sum(t["converged"] for t in trials.values())),
        "convergence_possible_trials": int(sum(t["convergence_possible"] for t in trials.values())),
        "n_trials": len(trials),
        "last_mean_steps": float(last.mean()),
        "last_mean_over_shortest": float(last.mean() / shortest_path),
        "shortest_path_steps": shortest_path,
        "fewest_steps_home": fewest_home,
        "total_steps": int(sum(t["total_steps"] for t in trials.values())),
    }


def curves(per_trial: dict[int, list[dict]], columns: tuple[str, ...]) -> list[dict]:
    """Per episode: each column's mean and std over trials, plus each trial's steps (DVC plots)."""
    trials = sorted(per_trial)
    n = min(len(per_trial[t]) for t in trials)
    out = []
    for e in range(n):
        row: dict = {"episode": e + 1}
        for c in columns:
            vals = np.array([per_trial[t][e][c] for t in trials], dtype=float)
            row[f"{c}_mean"] = float(vals.mean())
            row[f"{c}_std"] = float(vals.std())
        for t in trials:
            row[f"steps_trial{t}"] = per_trial[t][e]["steps"]
        out.append(row)
    return out
