"""Seed sets pooled (analyze.pooled): one interval over every trial of a configuration's runs,
and paired differences by seed against the first configuration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from homing.experiment.pooled import pooled
from homing.experiment.stats import interval


def metrics(success, spl, catchment=None, catchment_trials=None, start=None, stable=None):
    """The parts of an evaluate metrics file pooling reads, for len(success) trials."""
    n = len(success)
    trials = list(range(n)) if catchment_trials is None else catchment_trials
    return {
        "run": {"name": "ours", "trials": n, "episodes": 500},
        "greedy": {
            "heldout": {"per_trial_success": success, "per_trial_spl": spl},
            "training_start": {"per_trial_success": start or [1.0] * n},
        },
        "catchment": None if catchment is None else {"trials": trials, "per_trial": catchment},
        "stability": {"trials": {str(k): {"stable": (stable or [True] * n)[k]} for k in range(n)}},
    }


RNG = np.random.default_rng(5)
A0, A1, B0, B1 = (RNG.uniform(0.2, 1.0, 8).round(2).tolist() for _ in range(4))


def test_two_seed_sets_are_one_sample_of_sixteen_trials():
    runs = {"ours": [metrics(A0, A0, A0), metrics(A1, A1, A1, start=[0.0] * 8)]}
    e = pooled(runs, 0.95, 2000, 7)["ours"]
    assert (e["runs"], e["trials"]) == (2, 16)
    assert e["success"] == interval(A0 + A1, 0.95, 2000, 7).as_dict()
    assert math.isclose(e["spl"]["mean"], np.mean(A0 + A1))
    assert e["training_start_successes"] == 8 and e["stable_trials"] == 16
    # sixteen trials give a narrower interval than either half
    half = interval(A0, 0.95, 2000, 7)
    assert e["success"]["ci_high"] - e["success"]["ci_low"] < half.high - half.low


def test_the_difference_is_paired_by_seed():
    runs = {
        "ours": [metrics(A0, A0, A0), metrics(A1, A1, A1)],
        "other": [metrics(B0, B0, B0), metrics(B1, B1, B1)],
    }
    out = pooled(runs, 0.95, 2000, 7)
    assert "difference" not in out["ours"]
    d = out["other"]["difference"]
    paired = np.subtract(B0 + B1, A0 + A1)
    assert d["reference"] == "ours"
    assert d["success"] == interval(paired, 0.95, 2000, 7).as_dict()
    # a constant shift of every trial is resolved, though the two samples overlap
    shifted = pooled(
        {"ours": [metrics(A0, A0, A0)], "plus": [metrics([a + 0.05 for a in A0], A0, A0)]},
        0.95,
        2000,
        7,
    )["plus"]
    assert shifted["difference"]["success"]["ci_low"] == pytest.approx(0.05)
    assert shifted["difference"]["spl"]["mean"] == 0.0


def test_runs_of_other_trial_counts_are_not_paired():
    runs = {"ours": [metrics(A0, A0, A0)], "fewer": [metrics(B0[:4], B0[:4], B0[:4])]}
    out = pooled(runs, 0.95, 2000, 7)
    assert "difference" not in out["fewer"] and out["fewer"]["trials"] == 4


def test_a_catchment_on_some_trials_stays_aligned_with_its_trials():
    some = metrics(B0, B0, [0.1, 0.2], catchment_trials=[0, 1])
    out = pooled({"ours": [metrics(A0, A0, A0)], "some": [some]}, 0.95, 2000, 7)["some"]
    assert out["catchment"]["n"] == 2 and math.isclose(out["catchment"]["mean"], 0.15)
    d = out["difference"]["catchment"]
    assert d["n"] == 2 and math.isclose(d["mean"], np.mean([0.1 - A0[0], 0.2 - A0[1]]))
    none = pooled({"none": [metrics(A0, A0)]}, 0.95, 2000, 7)["none"]
    assert none["catchment"]["mean"] is None and none["catchment"]["n"] == 0


def test_the_report_sets_each_configuration_against_the_first():
    runs = {
        "ours, seeds 0-15": [metrics(A0, A0, A0), metrics(A1, A1, A1)],
        "other, seeds 0-15": [metrics(B0, B0, B0), metrics(B1, B1, B1)],
    }
    from homing.analysis import report

    lines = report._pooled(pooled(runs, 0.95, 2000, 7))
    text = "\n".join(lines)
    assert "## Seed sets pooled" in text and "`ours, seeds 0-15`" in text
    ours, other = (row for row in lines if row.startswith("| ") and "seeds 0-15 |" in row)
    assert "the reference" in ours and " | 2 | 16 | " in ours
    assert "points [" in other and "the reference" not in other


def test_a_listed_file_that_is_missing_is_one_line(tmp_path, params):
    from homing.errors import HomingError
    from homing.experiment.analyze import pooled_runs

    gone = tmp_path / "gone.json"
    analyze = params.analyze.model_copy(update={"pooled": {"ours": [str(gone)]}})
    with pytest.raises(HomingError, match=r"gone\.json: listed in analyze\.pooled under 'ours'"):
        pooled_runs(params.model_copy(update={"analyze": analyze}))


def test_the_seed_sets_both_ran_are_paired():
    runs = {
        "ours": [metrics(A0, A0, A0), metrics(A1, A1, A1)],
        "first set only": [metrics(B0, B0, B0)],
        "second set only": [metrics(B1[:4], B1[:4], B1[:4])],
    }
    out = pooled(runs, 0.95, 2000, 7)
    d = out["first set only"]["difference"]
    assert d["trials"] == 8
    assert d["spl"] == interval(np.subtract(B0, A0), 0.95, 2000, 7).as_dict()
    assert "difference" not in out["second set only"]
    more = pooled({"ours": [metrics(A0, A0, A0)], "more": runs["ours"]}, 0.95, 2000, 7)["more"]
    assert more["trials"] == 16 and more["difference"]["trials"] == 8
    assert more["difference"]["spl"] == interval(np.subtract(A0, A0), 0.95, 2000, 7).as_dict()
