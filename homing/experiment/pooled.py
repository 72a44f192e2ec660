"""Seed sets pooled: one configuration's trials, measured on the yardstick in several runs, as
one sample.

Eight trials give wide intervals; the same configuration trained on other seeds and measured on
the same yardstick adds trials. A trial is the unit that varies (``homing.experiment.stats``),
so pooling concatenates the runs' per-trial figures and bootstraps them together. A paired
difference against the reference configuration (the first one listed) subtracts trial by trial:
it needs every configuration's runs to list the reference's seed sets in the same order
(``analyze.pooled``). Where one of the two lists more seed sets than the other, the first k
both list are paired; a configuration whose runs hold other trial counts than the reference's
at the same positions is not paired.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from homing.experiment.stats import interval

MEASURES = ("success", "spl", "catchment")
"""The greedy policy's held-out success and SPL, and its catchment share, per trial."""


def per_trial(metrics: dict[str, Any]) -> dict[str, list[float]]:
    """One evaluate metrics file's per-trial figures; NaN for a trial a figure was not measured
    on (the catchment grid may run on the first k trials only), so trials stay aligned."""
    held = metrics["greedy"]["heldout"]
    n = metrics["run"]["trials"]
    catchment = [math.nan] * n
    c = metrics.get("catchment")
    for k, share in zip(c["trials"] if c else [], c["per_trial"] if c else [], strict=True):
        catchment[k] = share
    stability = metrics["stability"]["trials"]
    return {
        "success": list(held["per_trial_success"]),
        "spl": list(held["per_trial_spl"]),
        "catchment": catchment,
        "training_start": list(metrics["greedy"]["training_start"]["per_trial_success"]),
        "stable": [float(stability[str(k)]["stable"]) for k in range(n)],
    }


def pooled(
    runs: dict[str, list[dict[str, Any]]], level: float, resamples: int, seed: int
) -> dict[str, dict[str, Any]]:
    """Each configuration's runs (label → their evaluate metrics) pooled: the mean and interval
    of every measure over all trials, the trials home from the training start and stable, and,
    for every configuration but the first, the paired difference to the first, trial by trial."""

    def est(values) -> dict:
        return interval(values, level, resamples, seed).as_dict()

    def joined(files: list[dict[str, list[float]]]) -> dict[str, np.ndarray]:
        return {k: np.concatenate([f[k] for f in files]) for k in files[0]}

    per = {label: [per_trial(m) for m in files] for label, files in runs.items()}
    if not per:
        return {}
    reference = next(iter(per))
    counts = [len(f["success"]) for f in per[reference]]
    out: dict[str, dict[str, Any]] = {}
    for label, files in per.items():
        mine = joined(files)
        entry: dict[str, Any] = {
            "runs": len(files),
            "trials": int(len(mine["success"])),
            **{k: est(mine[k]) for k in MEASURES},
            "training_start_successes": int(np.nansum(mine["training_start"])),
            "stable_trials": int(np.nansum(mine["stable"])),
        }
        both = min(len(files), len(counts))  # the seed sets both ran
        if label != reference and [len(f["success"]) for f in files[:both]] == counts[:both]:
            ref, paired = joined(per[reference][:both]), joined(files[:both])
            entry["difference"] = {
                "reference": reference,
                "trials": int(len(paired["success"])),
                **{k: est(paired[k] - ref[k]) for k in MEASURES},
            }
        out[label] = entry
    return out
