"""Headline numbers of a run: the convergence test, and whether a trial could pass it at all."""

from __future__ import annotations

from homing.analysis.report import _possible
from homing.experiment.summary import run_summary


def rows(first: float, last: float, n: int = 100) -> list[dict]:
    """n episodes: the first half take ``first`` steps, the second half ``last``."""
    return [
        {"steps": first if e < n // 2 else last, "reached_home": int(e >= n // 2)} for e in range(n)
    ]


def test_a_trial_that_started_fast_cannot_pass_the_convergence_test_whatever_it_learns():
    # Trial 0 started slowly; trial 1 found home at once, so a third of its first 50 (40) is
    # below the 50 actions any route into the termination's reach needs.
    result = run_summary({0: rows(300, 60), 1: rows(120, 50)}, shortest_path=58, fewest_home=50)
    t0, t1 = result["trials"]["0"], result["trials"]["1"]
    assert t0["converged"] and t0["convergence_possible"]
    assert not t1["converged"] and not t1["convergence_possible"]
    assert result["convergence_possible_trials"] == 1 and result["fewest_steps_home"] == 50
    assert result["last_mean_steps"] == 55 and result["last_mean_over_shortest"] == 55 / 58


def test_the_report_says_why_when_a_trial_could_not_converge():
    result = run_summary({0: rows(300, 60), 1: rows(120, 50)}, shortest_path=58, fewest_home=50)
    why = _possible(result, 50)
    assert "possible at all in 1/2" in why and "under 150 steps" in why
    every = run_summary({0: rows(300, 60)}, shortest_path=58, fewest_home=50)
    assert _possible(every, 50) == ""  # nothing to explain
    old = {"n_trials": 8, "converged_trials": 1}  # metrics written before the measure existed
    assert _possible(old, 50) == ""
