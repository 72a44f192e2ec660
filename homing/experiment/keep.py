"""The policy a trial keeps: its last θ (the paper), or the best of its late θs on validation
starts (ours, ``train.select``).

A trial's greedy policy churns: ten episodes apart, its share of held-out starts moves by 11
points on average (docs/notebook.md, 2026-12-17: the final policy churns). With ``rule:
validation`` the trial saves Q as it stands after each of its last episodes (every ``every``-th
of the last ``last``), then runs each one's greedy policy, frozen, from ``starts`` poses of its
own seed, drawn apart from the yardstick's, and keeps the one that gets home most often;
among equals, the latest (``rank: arrivals``) or the one that took fewest steps over the
validation episodes (``rank: arrivals_then_steps``). A candidate stops its validation once it
can no longer be kept (``search``): the same one is kept as if every candidate ran every
start, in fewer episodes. The training itself is untouched: its
episodes, logs and final θ are the same bytes whichever rule is set, and a trial validated
under another rank is validated again, not trained again.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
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
"""(episode, arrivals home over its validation episodes) per candidate, in episode order."""
STEPS = PREFIX + "steps"
"""(episode, steps over its validation episodes) per candidate; a time-out counts its limit."""
RUNS = PREFIX + "runs"
"""(episode, validation episodes it ran) per candidate: every start, or fewer for one that
could no longer be kept (``search``); absent: every candidate ran every start."""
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
    return max(successes, key=lambda e: rank_key(successes[e], steps[e], e, rank))


def rank_key(arrivals: int, steps: int, episode: int, rank: Rank) -> tuple[int, ...]:
    """What ``choose`` maximises: arrivals, then (``arrivals_then_steps``) fewest steps, then
    the latest episode."""
    return (arrivals, episode) if rank == "arrivals" else (arrivals, -steps, episode)


def validated(state: dict[str, np.ndarray], p: SelectParams) -> bool:
    """Whether a checkpoint's kept policy was chosen as ``p`` asks (its rank too)."""
    return KEPT in state and str(state.get(RANK, "arrivals")) == p.rank


def unvalidated(state: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """A checkpoint's candidates alone, without the outcome of an earlier validation."""
    return {k: v for k, v in state.items() if k.startswith(CANDIDATE)}


Outcome = tuple[int, int]
"""One validation episode: (1 if it arrived home else 0, its steps)."""


@dataclass
class Validation:
    """Each candidate's arrivals home and steps over the validation starts it ran (``runs``):
    every start for the candidates that could still be kept, fewer for those cut short."""

    successes: dict[int, int]
    steps: dict[int, int]
    runs: dict[int, int]
    kept: int


def can_win(
    arrivals: int, steps: int, left: int, episode: int, best: tuple[int, ...], rank: Rank
) -> bool:
    """Whether a candidate with ``arrivals`` and ``steps`` so far and ``left`` starts to go can
    still rank above ``best`` (its ``rank_key``): its best outcome, every start left home in
    one step, ranks at least as high as any other it can have."""
    return rank_key(arrivals + left, steps + left, episode, rank) > best


def search(
    candidates: list[int],
    n_starts: int,
    load: Callable[[int], None],
    run: Callable[[int], Outcome],
    rank: Rank,
    progress: Callable[[int], None] = lambda done: None,
) -> Validation:
    """The kept candidate, as ``choose`` would pick it from every candidate's every start,
    found by branch and bound: a candidate stops at the first episode after which it can no
    longer beat the best one so far (``can_win``). ``load(candidate)`` makes it the policy,
    ``run(start)`` runs one greedy episode of it. The latest candidate goes first (it wins
    ties), and each candidate runs the starts the best one so far found hardest (most steps)
    first, so that a worse one shows it soonest. Candidates and starts are independent
    episodes, so the order changes which episodes run, not their outcomes."""
    successes: dict[int, int] = {}
    steps: dict[int, int] = {}
    runs: dict[int, int] = {}
    best: tuple[int, ...] | None = None
    kept: int | None = None
    order = list(range(n_starts))
    done = 0
    for episode in sorted(candidates, reverse=True):
        load(episode)
        a = s = k = 0
        per_start: dict[int, int] = {}
        for k, start in enumerate(order, start=1):
            arrived, t = run(start)
            a, s, per_start[start] = a + arrived, s + t, t
            done += 1
            if best is not None and not can_win(a, s, n_starts - k, episode, best, rank):
                break
        successes[episode], steps[episode], runs[episode] = a, s, k
        done += n_starts - k
        progress(done)
        if k == n_starts and (best is None or can_win(a, s, 0, episode, best, rank)):
            best, kept = rank_key(a, s, episode, rank), episode
            order = sorted(order, key=lambda i: -per_start[i])  # stable: ties keep their order
    assert kept is not None, "no candidates"
    return Validation(successes, steps, runs, kept)


def validate(
    x: Experiment,
    weights: dict[int, np.ndarray],
    starts: list[tuple[float, float, float]],
    views: list[Pose2D],
    near: tuple[float, float],
    rank: Rank,
    progress: Callable[[int], None] = lambda done: None,
) -> Validation:
    """The candidates' greedy policies from the validation starts, frozen (centring and σ
    stay), each arrival counted when the episode ends inside the home region (within
    ``near``'s radius and heading of a stored view): the kept one and what each ran."""
    from homing.experiment.evaluate import Greedy, at_home, run_episode

    def load(episode: int) -> None:
        x.agent.set_q_weights(weights[episode])

    def run(start: int) -> Outcome:
        o = run_episode(x, starts[start], Greedy(x.agent))
        return int(o.terminated and at_home(views, o.poses[-1], *near)), o.steps

    return search(list(weights), len(starts), load, run, rank, progress)
