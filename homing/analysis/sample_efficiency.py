"""Sample efficiency: held-out success against env steps per run, ours and each deep baseline.

Ours has two points: the study's ``ours`` trials at the study's short budget (greedy, from the
study's held-out subset; env steps per trial as measured) and the train stage's full budget
(greedy, every held-out start; env steps per trial = train.json's total over its trials). A
deep baseline has one point per save (``baselines.deep.saves``): the intermediate ones from
the same subset, the last from every held-out start. Intervals are over seeds (trials).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

GOAL = 0.8
"""The held-out success the table asks for (homing.experiment.deep_baselines.GOAL)."""


def curves(
    train: dict, evaluate: dict, baselines: dict | None, study: dict | None
) -> dict[str, list[dict[str, Any]]]:
    """label → points, fewest env steps first: ``env_steps``, ``success`` (mean, ci_low,
    ci_high, n over trials), ``starts`` (how many held-out starts the point is measured on)."""
    from homing.experiment.stats import interval

    ours: list[dict[str, Any]] = []
    trials = (study or {}).get("variants", {}).get("ours", {}).get("trials", {})
    measured = [t for t in trials.values() if t.get("heldout_success") is not None]
    if measured:
        success = interval([t["heldout_success"] for t in measured], evaluate["confidence"])
        ours.append(
            {
                "env_steps": float(np.mean([t["total_steps"] for t in measured])),
                "success": success.as_dict(),
                "starts": len(study["design"]["heldout_starts"]),
            }
        )
    greedy = evaluate.get("greedy", {}).get("heldout")
    if greedy and greedy.get("success", {}).get("mean") is not None:
        ours.append(
            {
                "env_steps": train["total_steps"] / train["n_trials"],
                "success": greedy["success"],
                "starts": greedy["starts"],
            }
        )
    out = {"ours (Sarsa(λ), greedy)": ours} if ours else {}
    for kind, e in ((baselines or {}).get("deep") or {}).get("kinds", {}).items():
        out[kind] = [
            {"env_steps": c["env_steps"], "success": c["success"], "starts": c["starts"]}
            for c in e["curve"]
        ]
    return out


def steps_to(points: list[dict], goal: float = GOAL) -> float | None:
    """The fewest env steps per run at a point whose mean held-out success reached ``goal``."""
    return next((p["env_steps"] for p in points if (p["success"]["mean"] or 0) >= goal), None)


def figure(curves: dict[str, list[dict]], out: Path, goal: float = GOAL) -> None:
    """Held-out success against env steps per run (symlog x: the untrained saves are at 0)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.6), layout="constrained")
    colours = plt.get_cmap("tab10")
    right = 100.0
    for i, (label, points) in enumerate(curves.items()):
        x = np.array([p["env_steps"] for p in points], dtype=float)
        s = [p["success"] for p in points]
        mean = np.array([e["mean"] for e in s], dtype=float)
        low = np.array([np.nan if e["ci_low"] is None else e["ci_low"] for e in s])
        high = np.array([np.nan if e["ci_high"] is None else e["ci_high"] for e in s])
        c = colours(i)
        ax.plot(x, mean, "o-", color=c, label=label, lw=1.6, ms=4)
        if np.isfinite(low).any():  # a band between points, a bar at each (one point: a bar)
            ax.fill_between(x, low, high, color=c, alpha=0.18, lw=0)
            err = np.nan_to_num(np.vstack([mean - low, high - mean]))
            ax.errorbar(x, mean, yerr=err, fmt="none", ecolor=c, elinewidth=1, capsize=3)
        right = max(right, float(x.max()))
    ax.axhline(goal, color="0.4", ls=":", lw=1)
    ax.set_xscale("symlog", linthresh=100)
    ax.set_xlim(0, right * 2)
    ax.text(0, goal, f" {100 * goal:.0f} %", va="bottom", color="0.4", fontsize=8)
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel("env steps of training per run (symlog: linear below 100)")
    ax.set_ylabel("greedy success from the held-out starts")
    ax.set_title("Sample efficiency (bands and bars: intervals over seeds or trials)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left")
    fig.savefig(out, dpi=120)
    plt.close(fig)
