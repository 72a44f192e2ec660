"""The report's yardstick tables say on which trials a run's catchment grid ran."""

from __future__ import annotations

from homing.analysis.report import _comparison


def _run(name: str, trials: int, grid_trials: list[int]) -> dict:
    share = {"mean": 0.8, "ci_low": 0.6, "ci_high": 0.9, "n": len(grid_trials)}
    return {
        "run": {"name": name, "trials": trials, "episodes": 500},
        "greedy": {"heldout": {"success": share, "spl": share}, "false_terminations": 0},
        "final": {"heldout": {"success": share}},
        "catchment": {"trials": grid_trials, "share": share},
        "stability": {"stable_trials": 1, "n_trials": trials},
    }


def test_a_catchment_on_some_trials_names_them_and_one_on_all_does_not() -> None:
    ours = _run("ours", 8, list(range(8)))
    other = _run("other", 8, [0, 1, 2, 3])
    rows = [r for r in _comparison({}, ours, {"other run": other}) if r.startswith("| ")]
    ours_row = next(r for r in rows if r.startswith("| ours"))
    other_row = next(r for r in rows if r.startswith("| other run"))
    assert "80% [60, 90] |" in ours_row and "(trials" not in ours_row
    assert "80% [60, 90] (trials 0, 1, 2, 3) |" in other_row


def test_the_home_share_target_names_each_trial_short_of_it() -> None:
    from homing.analysis.report import TARGETS, _home_last_row

    t = TARGETS["home_last"]
    trials = {
        "0": {"home_share": 1.0},
        "1": {"home_share": t},
        "2": {"home_share": t - 0.02},
        "3": {"home_share": None},
    }
    row = _home_last_row({"window": 50, "trials": trials}, 4)
    assert "2/4 (trial 2: 93%, trial 3: –)" in row and row.endswith("**no**: 2 of 4 short |")
    met = _home_last_row({"window": 50, "trials": {"0": {"home_share": 1.0}}}, 1)
    assert "| 1/1 | yes |" in met
