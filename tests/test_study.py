"""The study: its design expands to the declared variants × seeds, and rliable's IQM and
probability-of-improvement intervals resolve what they should and nothing more."""

from __future__ import annotations

import json

import numpy as np
import pytest

from homing.errors import ParamsError
from homing.experiment.config import Params
from homing.experiment.study import expand, heldout_subset, rank
from homing.params import read_params, validate

PARAMS_FILE = "tests/data/params.yaml"


def with_study(**changes) -> Params:
    data = read_params(PARAMS_FILE)
    data["study"] = {**data["study"], **changes}
    return validate(Params, data, "")


def test_the_reduced_design_expands_to_its_variants_times_its_seeds(params):
    st = params.study
    d = st.designs["reduced"]
    trials = expand(st)
    assert len(trials) == len(d.variants) * len(d.seeds)
    assert [v for v, _, _ in trials[:: len(d.seeds)]] == d.variants
    assert {(v, s) for v, _, s in trials} == {(v, s) for v in d.variants for s in d.seeds}


def test_the_full_design_runs_every_declared_and_swept_variant(params):
    full = with_study(design="full").study
    names = [v for v, _, _ in expand(full)][:: len(full.chosen.seeds)]
    assert len(full.chosen.seeds) >= 8 and full.chosen.episodes == 500
    assert names[: len(full.variants)] == list(full.variants)
    for sweep, s in full.sweeps.items():  # every value of every sweep is a variant
        values = s.values.values() if isinstance(s.values, dict) else s.values
        made = [n for n in names if n.startswith(f"{sweep}_")]
        section, key = s.key.split(".")
        got = [
            getattr(getattr(params.variant(n), section), key.replace("lambda", "lam")) for n in made
        ]
        assert got == list(values)
    assert params.variant("lambda_0.5").agent.lam == 0.5
    assert params.variant("spread_45").termination.views == [0, 3, 6]


def test_a_design_naming_an_unknown_variant_is_refused():
    with pytest.raises(ParamsError, match="'m_9' is no variant"):
        with_study(
            designs={
                "reduced": {
                    **read_params(PARAMS_FILE)["study"]["designs"]["reduced"],
                    "variants": ["ours", "m_9"],
                }
            }
        )


def test_a_swept_view_subset_must_be_calibrated():
    data = read_params(PARAMS_FILE)
    data["study"]["sweeps"]["spread"]["values"]["10"] = [0, 3, 5]
    with pytest.raises(ParamsError, match=r"\[0, 3, 5\] is not calibrated"):
        validate(Params, data, "")


def test_the_heldout_subset_is_stratified_over_sectors_and_the_same_every_time():
    starts = json.loads(open("data/heldout/yardstick.json").read())["starts"]
    sub = heldout_subset(starts, 8)
    assert len(sub) == 8 and all(s["kind"] == "heldout" for s in sub)
    assert sorted(s["sector"] for s in sub) == [0, 0, 1, 1, 2, 2, 3, 3]
    for sector in range(4):  # one nearer home, one farther, within each sector
        d = sorted(s["home_distance_m"] for s in sub if s["sector"] == sector)
        assert d[0] < d[1]
    assert heldout_subset(starts, 8) == sub
    assert len(heldout_subset(starts, 1000)) == 100


def test_rliable_resolves_a_clear_difference_and_not_a_null_one(params):
    st = params.study
    rng = np.random.default_rng(0)
    ours = rng.normal(0.5, 0.05, 8)
    scores = {
        "ours": ours,
        "clearly_better": rng.normal(0.9, 0.05, 8),
        "clearly_worse": rng.normal(0.1, 0.05, 8),
        "same": rng.permutation(ours),  # the same scores: no difference to find
    }
    rows = {r["variant"]: r for r in rank(scores, "ours", True, st)}
    assert [r["variant"] for r in rank(scores, "ours", True, st)] == [
        "clearly_better",
        *sorted(["ours", "same"], key=lambda k: -rows[k]["iqm"]),
        "clearly_worse",
    ]
    assert rows["clearly_better"]["verdict"] == "better"
    assert rows["clearly_worse"]["verdict"] == "worse"
    assert rows["same"]["verdict"] == "not resolved"
    lo, hi = rows["same"]["p_improves"]["ci_low"], rows["same"]["p_improves"]["ci_high"]
    assert lo <= 0.5 <= hi  # the interval holds 1/2: not resolved
    # The IQM: the mean of the middle half (8 trials: the 3rd..6th values).
    assert rows["ours"]["iqm"] == pytest.approx(np.sort(ours)[2:6].mean())
    assert rows["ours"]["ci_low"] < rows["ours"]["iqm"] < rows["ours"]["ci_high"]
    # Lower is better: the order and the verdicts turn round.
    low = {r["variant"]: r for r in rank(scores, "ours", False, st)}
    assert (
        low["clearly_better"]["verdict"] == "worse" and low["clearly_worse"]["verdict"] == "better"
    )
    # Same data, same seed: the same intervals.
    assert rank(scores, "ours", True, st) == rank(scores, "ours", True, st)


def test_three_trials_cannot_resolve_a_moderate_difference(params):
    """The reduced design's problem in small: a difference of one spread apart is not resolved
    by three trials each, and is by thirty."""
    st = params.study
    rng = np.random.default_rng(1)
    few = {"ours": rng.normal(0, 1, 3), "other": rng.normal(1, 1, 3)}
    many = {"ours": rng.normal(0, 1, 30), "other": rng.normal(1, 1, 30)}
    assert {r["variant"]: r for r in rank(few, "ours", True, st)}["other"][
        "verdict"
    ] == "not resolved"
    assert {r["variant"]: r for r in rank(many, "ours", True, st)}["other"]["verdict"] == "better"
