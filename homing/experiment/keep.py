"""The policy a trial keeps: its last θ (the paper), or the best of its late θs on validation
starts (ours, ``train.select``).

A trial's greedy policy churns: ten episodes apart, its share of held-out starts moves by 11
points on average (docs/notebook.md, 2026-12-17: the final policy churns). With ``rule:
validation`` the trial saves Q as it stands after each of its last episodes (every ``every``-th
of the last ``last``), then runs each one's greedy policy, frozen, from ``starts`` poses of its
own seed, drawn apart from the yardstick's, and keeps the one that gets home most often;
among equals, the latest (``rank: arrivals``) or the one that took fewest steps over the
validation episodes (``rank: arrivals_then_steps``). The training itself is untouched: its
episodes, logs and final θ are the same bytes whichever rule is set, and a trial validated
under another rank is validated again, not trained again.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Annotated, Literal

import numpy as np
from pydantic import Field

from homing.params import Strict

if TYPE_CHECKING:
    from homing.experiment.build import Experiment
    from homing.sim.config import Pose2D

PREFIX = "select/"
"""Checkpoint keys of the kept policy: ``select/q/EEEE``, Q after episode EEEE (the agent's
``q_weights``), per candidate; once validated, ``select/kept``, ``select/successes``,
``select/steps`` and, unless 'arrivals', ``select/rank``."""
CANDIDATE = PREFIX + "q/"
KEPT = PREFIX + "kept"
SUCCESSES = PREFIX + "successes"
"""(episode, arrivals home) per candidate, in the order of the episodes."""
STEPS = PREFIX + "steps"
"""(episode, steps over every validation episode) per candidate; a time-out counts its limit."""
RANK = PREFIX + "rank"
"""The rank the kept policy was chosen by (absent: 'arrivals', which came first)."""

Rank = Literal["arrivals", "arrivals_then_steps"]


class SelectParams(Strict):
    """Section ``train.select``: which θ a trial keeps for evaluation."""

    rule: Literal["last", "validation"]
    """'last': θ after the last episode (the paper). 'validation': the candidate whose greedy
    policy gets home from most validation starts."""
    rank: Rank
    """Which of the candidates with most arrivals: the latest ('arrivals'), or the one with
    fewest steps over the validation episodes ('arrivals_then_steps': shorter paths home)."""
    every: Annotated[int, Field(ge=1)]
    """Candidates: Q after every ``every``-th episode of the last ``last``, the last among them."""
    last: Annotated[int, Field(ge=1)]
    starts: Annotated[int, Field(ge=1)]
    """Validation starts: free poses away from home, as the exploring starts draw them."""
    seed: int
    """The validation starts' seed: the same starts for every trial, none of the yardstick's."""


def candidates(episodes: int, p: SelectParams) -> list[int]:
    """The episodes (counted from 1) after which a trial saves its Q: the last, and every
    ``every``-th before it within the last ``last``; none under the rule 'last'."""
    if p.rule == "last":
        return []
    return sorted(e for e in range(episodes, max(episodes - p.last, 0), -p.every))


def key(episode: int) -> str:
    return f"{CANDIDATE}{episode:04d}"


def choose(successes: dict[int, int], steps: dict[int, int], rank: Rank) -> int:
    """The kept candidate: most arrivals home; among equals, by ``rank``, the latest
    ('arrivals') or the fewest steps, then the latest ('arrivals_then_steps')."""
    if rank == "arrivals":
        return max(successes, key=lambda e: (successes[e], e))
    return max(successes, key=lambda e: (successes[e], -steps[e], e))


def validated(state: dict[str, np.ndarray], p: SelectParams) -> bool:
    """Whether a checkpoint's kept policy was chosen as ``p`` asks (its rank too)."""
    return KEPT in state and str(state.get(RANK, "arrivals")) == p.rank


def unvalidated(state: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A checkpoint's candidates alone, without the outcome of an earlier validation."""
    return {k: v for k, v in state.items() if k.startswith(CANDIDATE)}


def validate(
    x: Experiment,
    weights: dict[int, np.ndarray],
    starts: list[tuple[float, float, float]],
    views: list[Pose2D],
    near: tuple[float, float],
    progress: Callable[[int], None] = lambda done: None,
) -> tuple[dict[int, int], dict[int, int]]:
    """Each candidate's greedy policy from every start, frozen (centring and σ stay); returns
    every candidate's arrivals home (terminated inside the home region: within ``near``'s
    radius and heading of a stored view) and its steps over all the starts."""
    from homing.experiment.evaluate import Greedy, at_home, run_episode

    successes, steps, done = {}, {}, 0
    for episode, w in sorted(weights.items()):
        x.agent.set_q_weights(w)
        successes[episode] = steps[episode] = 0
        for pose in starts:
            o = run_episode(x, pose, Greedy(x.agent))
            successes[episode] += int(o.terminated and at_home(views, o.poses[-1], *near))
            steps[episode] += o.steps
            done += 1
            progress(done)
    return successes, steps
