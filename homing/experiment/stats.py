"""Intervals over trials: the one helper behind every multi-seed figure of the metrics and report.

A trial (one training seed) is what varies when the experiment is re-run; the yardstick's
starts are fixed. So a multi-seed figure is the mean of per-trial values (a trial's success
rate over the starts, its SPL, its share of the last training episodes home), and its interval
comes from resampling whole trials (all of a trial's episodes go together): scipy's bootstrap,
bias-corrected and accelerated (BCa), which at 8 trials is wider than the plain percentile
interval, which under-covers there. rliable's stratified bootstrap resamples runs within each
task; the yardstick is one task, so it is this.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Estimate:
    """A mean over trials and its interval (None where one trial, or none, was measured)."""

    mean: float | None
    low: float | None
    high: float | None
    n: int
    """Trials measured (one without the value, e.g. no success to take a ratio of, is left out)."""
    level: float

    def as_dict(self) -> dict[str, float | int | None]:
        return {"mean": self.mean, "ci_low": self.low, "ci_high": self.high, "n": self.n}


def interval(
    values: Sequence[float] | np.ndarray,
    level: float = 0.95,
    resamples: int = 10_000,
    seed: int = 0,
) -> Estimate:
    """The mean of per-trial ``values`` (NaN: not measured) with its BCa bootstrap interval."""
    from scipy.stats import bootstrap

    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return Estimate(None, None, None, 0, level)
    mean = float(v.mean())
    if v.size == 1:
        return Estimate(mean, None, None, 1, level)
    if np.ptp(v) == 0:  # every trial alike: nothing to resample (BCa is undefined)
        return Estimate(mean, mean, mean, int(v.size), level)
    ci = bootstrap(
        (v,),
        np.mean,
        confidence_level=level,
        n_resamples=resamples,
        method="BCa",
        rng=np.random.default_rng(seed),
    ).confidence_interval
    low, high = float(ci.low), float(ci.high)
    if not (math.isfinite(low) and math.isfinite(high)):  # a degenerate resample set
        low, high = float(v.min()), float(v.max())
    return Estimate(mean, low, high, int(v.size), level)


def shown(e: dict) -> str:
    """An estimate as the metrics hold it (``mean``, ``ci_low``, ``ci_high``), for a stage's
    summary line: 'mean [low, high]', the mean alone without an interval, '–' without a mean."""
    if e["mean"] is None:
        return "–"
    if e["ci_low"] is None:
        return f"{e['mean']:.2f}"
    return f"{e['mean']:.2f} [{e['ci_low']:.2f}, {e['ci_high']:.2f}]"
