"""Which candidate Q a trial keeps (homing/experiment/keep.py): the rank among equals."""

import numpy as np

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
