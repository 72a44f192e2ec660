"""Which candidate Q a trial keeps (homing/experiment/keep.py): the rank among equals, and the
search that stops a candidate once it cannot be kept."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from homing.experiment import keep

SUCCESSES = {410: 24, 420: 24, 430: 20, 440: 24, 450: 23}
STEPS = {410: 1993, 420: 1852, 430: 1100, 440: 1852, 450: 1500}


def params(rank: str) -> keep.SelectParams:
    return keep.SelectParams(rule="validation", rank=rank, every=10, last=50, starts=24, seed=1)


def test_arrivals_keeps_the_latest_of_the_most_arrivals():
    assert keep.choose(SUCCESSES, STEPS, "arrivals") == 440


def test_steps_break_a_tie_of_arrivals_and_never_outrank_them():
    # 430 and 450 take fewer steps but arrive less often; 420 and 440 tie on steps: the latest.
    assert keep.choose(SUCCESSES, STEPS, "arrivals_then_steps") == 440
    assert keep.choose(SUCCESSES, {**STEPS, 420: 1851}, "arrivals_then_steps") == 420


def test_a_checkpoint_validated_under_another_rank_is_not_validated():
    arrivals = {keep.KEPT: np.array(440), keep.SUCCESSES: np.zeros((5, 2), np.int64)}
    assert keep.validated(arrivals, params("arrivals"))
    assert not keep.validated(arrivals, params("arrivals_then_steps"))
    ranked = arrivals | {
        keep.STEPS: np.zeros((5, 2), np.int64),
        keep.RANK: np.array("arrivals_then_steps"),
    }
    assert keep.validated(ranked, params("arrivals_then_steps"))
    assert not keep.validated(ranked, params("arrivals"))
    assert not keep.validated({}, params("arrivals"))
    q = {keep.key(410): np.ones(3)}
    assert keep.unvalidated(ranked | q) == q


@st.composite
def validations(draw) -> tuple[dict[int, list[tuple[int, int]]], str]:
    """Candidates' validation episodes, (arrived, steps) per start (a time-out takes the
    limit), and a rank: small tables, so that ties of arrivals and of steps are common."""
    n_starts = draw(st.integers(1, 5))
    episodes = draw(st.lists(st.integers(1, 500), min_size=1, max_size=6, unique=True))
    episode = st.one_of(st.just((0, 30)), st.tuples(st.just(1), st.integers(1, 30)))
    table = {e: draw(st.lists(episode, min_size=n_starts, max_size=n_starts)) for e in episodes}
    return table, draw(st.sampled_from(["arrivals", "arrivals_then_steps"]))


@settings(max_examples=400, deadline=None)
@given(validations())
def test_the_cut_search_keeps_what_every_episode_would_choose(case):
    table, rank = case
    n = len(next(iter(table.values())))
    ran, loaded = [], []

    def run(start: int) -> tuple[int, int]:
        ran.append((loaded[-1], start))
        return table[loaded[-1]][start]

    v = keep.search(list(table), n, loaded.append, run, rank)
    arrivals = {e: sum(a for a, _ in rows) for e, rows in table.items()}
    steps = {e: sum(t for _, t in rows) for e, rows in table.items()}
    assert v.kept == keep.choose(arrivals, steps, rank)
    assert len(ran) == len(set(ran)) == sum(v.runs.values())  # no episode twice
    assert sorted(loaded) == sorted(table)  # each candidate loaded once
    for e in table:
        done = [table[e][s] for c, s in ran if c == e]
        assert v.runs[e] == len(done) and 1 <= len(done) <= n
        assert (v.successes[e], v.steps[e]) == (sum(a for a, _ in done), sum(t for _, t in done))
    assert v.runs[v.kept] == n  # the kept one ran every start: its numbers are whole
    # A candidate cut short has fewer arrivals than the kept one: the recorded numbers rank
    # the same way as the whole ones.
    assert keep.choose(v.successes, v.steps, rank) == v.kept


def test_a_candidate_that_cannot_be_kept_stops_early():
    home, lost = (1, 20), (0, 300)
    table = {490: [home] * 4, 480: [home, lost, home, home], 470: [home] * 3 + [lost]}
    ran, loaded = [], []

    def run(start: int) -> tuple[int, int]:
        ran.append((loaded[-1], start))
        return table[loaded[-1]][start]

    v = keep.search(list(table), 4, loaded.append, run, "arrivals_then_steps")
    assert v.kept == 490
    assert v.runs == {490: 4, 480: 2, 470: 4}  # 480 stops at its first miss
    table[470] = [lost] + [home] * 3
    ran.clear()
    v = keep.search(list(table), 4, loaded.append, run, "arrivals_then_steps")
    assert v.runs == {490: 4, 480: 2, 470: 1}
