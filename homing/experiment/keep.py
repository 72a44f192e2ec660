"""The policy a trial keeps: its last θ (the paper), or the best of its late θs on validation
starts (ours, ``train.select``).

A trial's greedy policy churns: ten episodes apart, its share of held-out starts moves by 11
points on average (docs/notebook.md, 2026-12-17: the final policy churns). With ``rule:
validation`` the trial saves Q as it stands after each of its last episodes (every ``every``-th
of the last ``last``), then runs each one's greedy policy, frozen, from ``starts`` poses of its
own seed, drawn apart from the yardstick's, and keeps the one that gets home most often (the
latest of equals). The training itself is untouched: its episodes, logs and final θ are the
same bytes whichever rule is set.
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
``q_weights``), per candidate; once validated, ``select/kept`` and ``select/successes``."""
KEPT = PREFIX + "kept"
SUCCESSES = PREFIX + "successes"
"""(episode, arrivals home) per candidate, in the order of the episodes."""


class SelectParams(Strict):
    """Section ``train.select``: which θ a trial keeps for evaluation."""

    rule: Literal["last", "validation"]
    """'last': θ after the last episode (the paper). 'validation': the candidate whose greedy
    policy gets home from most validation starts."""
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
    return f"{PREFIX}q/{episode:04d}"


def validate(
    x: Experiment,
    weights: dict[int, np.ndarray],
    starts: list[tuple[float, float, float]],
    views: list[Pose2D],
    near: tuple[float, float],
    progress: Callable[[int], None] = lambda done: None,
) -> tuple[int, dict[int, int]]:
    """Each candidate's greedy policy from every start, frozen (centring and σ stay); returns
    the kept episode and every candidate's arrivals home (terminated inside the home region:
    within ``near``'s radius and heading of a stored view)."""
    from homing.experiment.evaluate import Greedy, at_home, run_episode

    successes, done = {}, 0
    for episode, w in sorted(weights.items()):
        x.agent.set_q_weights(w)
        successes[episode] = 0
        for pose in starts:
            o = run_episode(x, pose, Greedy(x.agent))
            successes[episode] += int(o.terminated and at_home(views, o.poses[-1], *near))
            done += 1
            progress(done)
    best = max(successes.values())
    return max(e for e, n in successes.items() if n == best), successes
