"""``data/report.md``: the figures and the headline numbers beside the paper's claims."""

from __future__ import annotations

import math


def _pct(x: float | None) -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.0f}%"


def _yes(ok: bool) -> str:
    return "yes" if ok else "**no**"


def _num(x: float | None, fmt: str = ".0f") -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


TARGETS = {
    "heldout_success": 0.90,
    "heldout_success_low": 0.80,
    "heldout_spl": 0.60,
    "catchment": 0.85,
    "home_last": 0.95,
    "train_steps_factor": 1.5,
    "train_steps_base": 590_861,
    "make_run_minutes": 35,
}
"""The project's targets: on the yardstick (greedy policy, held-out starts and catchment grid),
each trial's share home in its last training episodes from the training start, the env steps
of training (a factor of a base), and the wall time of a fresh clone's ``make run``."""


def _ci(e: dict | None, pct: bool = True, fmt: str = ".2f") -> str:
    """'58 % [49, 66]' (pct) or '0.34 [0.28, 0.41]': a mean over trials and its interval."""
    if not e or e.get("mean") is None:
        return "–"
    show = (lambda v: f"{100 * v:.0f}") if pct else (lambda v: format(v, fmt))
    unit = "%" if pct else ""
    if e.get("ci_low") is None:
        return f"{show(e['mean'])}{unit}"
    return f"{show(e['mean'])}{unit} [{show(e['ci_low'])}, {show(e['ci_high'])}]"


def _points(e: dict | None, pct: bool = True) -> str:
    """A difference of two means over trials: of shares, '+29 points [+13, +48]' (pct), else
    '+0.07 [+0.00, +0.14]'."""
    if not e or e.get("mean") is None:
        return "–"
    show = (lambda v: f"{100 * v:+.0f}") if pct else (lambda v: f"{v:+.2f}")
    lo, hi = e.get("ci_low"), e.get("ci_high")
    band = f" [{show(lo)}, {show(hi)}]" if lo is not None else ""
    return f"{show(e['mean'])}{' points' if pct else ''}{band}"


def _times(x: float | None) -> str:
    return "– (none home)" if x is None else f"{x:.2f}×"


def _short(value: float | None, target: float, pct: bool = True) -> str:
    """'yes', or by how much ``value`` falls short of ``target``."""
    if value is None:
        return "**not measured**"
    gap = target - value
    if gap <= 1e-12:
        return "yes"
    # One decimal: a share just under its target must not read "short by 0 points".
    return f"**no**: short by {100 * gap:.1f} points" if pct else f"**no**: short by {gap:.2f}"


def _possible(train: dict, w: int) -> str:
    """Why some trials cannot pass the convergence test at all (when it is so)."""
    fewest, n = train.get("fewest_steps_home"), train["n_trials"]
    possible = train.get("convergence_possible_trials", n)
    if fewest is None or possible == n:
        return ""
    return (
        f" (possible at all in {possible}/{n}: no route from the training start gets within "
        f"the calibrated reach of the termination in fewer than {fewest} actions, so a trial "
        f"whose first {w} episodes averaged under {3 * fewest} steps cannot pass)"
    )


def render(
    train: dict,
    evaluate: dict,
    thresholds: dict,
    sigma: dict,
    meta: dict,
    compare: dict[str, dict | None] | None = None,
    baselines: dict | None = None,
    study: dict | None = None,
    pooled: dict[str, dict] | None = None,
) -> str:
    """The report as Markdown (figures are linked relative to data/). ``compare``: other runs'
    yardstick metrics by label (None: listed in analyze.compare, but missing); ``baselines``:
    data/metrics/baselines.json (None: not measured); ``study``: data/metrics/study.json (None:
    not run); ``pooled``: configurations with their seed sets pooled (homing/experiment/pooled.py)."""
    n = train["n_trials"]
    sp = train["shortest_path_steps"]
    g, f = evaluate.get("greedy", {}), evaluate.get("final", {})
    gh, fh = g.get("heldout", {}), f.get("heldout", {})
    catch, stab = evaluate.get("catchment"), evaluate["stability"]
    descent = meta.get("descent")
    tr = train["trials"]
    first = sum(t["first_mean_steps"] for t in tr.values()) / n
    last = train["last_mean_steps"]
    w = next(iter(tr.values()))["window"]
    sw = stab["window"]
    psi = thresholds["psi"][meta["rule"]]
    level = f"{100 * evaluate['confidence']:.0f} %"
    held_n = gh.get("starts", 0)
    lines = [
        "# Reproduction report: visual homing with Sarsa(λ), JDM and RBF features",
        "",
        f"Configuration `{train['config']}`: {n} trials × {next(iter(tr.values()))['episodes']} episodes "
        f"(params hash `{meta['params_hash'][:12]}`). Built by `dvc repro` from the logs and metrics in "
        f"`data/`; every number below comes from those files. A figure over trials is their mean with "
        f"its {level} interval in brackets (a bootstrap over trials: `homing/experiment/stats.py`).",
        "",
        "## Headline numbers against the paper's claims",
        "",
        "| the paper says | measured here |",
        "|---|---|",
        f"| all 8 trials converged (section V-C) | {train['converged_trials']}/{n} trials converged "
        f"(mean steps of the last {w} episodes at most a third of the first {w}); "
        f"{stab['stable_trials']}/{n} stable (at least {_pct(stab['home_share_target'])} of the last {sw} "
        f"episodes from the training start home, in at most {stab['steps_ratio_target']:g}× the shortest path) |",
        f"| steps fall exponentially over episodes (Fig. 5b) | mean steps {first:.0f} in the first {w} "
        f"episodes → {last:.0f} in the last {w} ({_ci(meta.get('last_over_shortest'), False)}× the shortest "
        f"path of {sp} steps) |",
        f"| the robot learns to reach home from the training start | final policy: "
        f"{f.get('training_start_successes', '–')}/{n} trials; greedy: {g.get('training_start_successes', '–')}/{n} |",
        f"| … from any location, home hidden or not (section V) | from {held_n} held-out starts: final policy "
        f"{_ci(fh.get('success'))}, greedy {_ci(gh.get('success'))}; where home starts out of view: final "
        f"{_ci(fh.get('success_home_out_of_view'))}, greedy {_ci(gh.get('success_home_out_of_view'))} |",
        f"| abduction is solved directly (section VI) | after displacement: final policy "
        f"{_ci(f.get('abduction', {}).get('success'))}, greedy {_ci(g.get('abduction', {}).get('success'))} |",
        f"| path efficiency (not reported) | SPL from the held-out starts: final {_ci(fh.get('spl'), False)}, "
        f"greedy {_ci(gh.get('spl'), False)}; path / shortest path on successes: final "
        f"{_ci(fh.get('path_ratio_success'), False)}, greedy {_ci(gh.get('path_ratio_success'), False)} |",
        f"| JDM ends the episode at home (section IV-E) | false terminations (JDM fired farther than "
        f"{evaluate['success_radius_m'] * 100:.0f} cm / {evaluate['success_heading_deg']:.0f}° from every stored view): "
        f"final {f.get('false_terminations', '–')}, greedy {g.get('false_terminations', '–')} of "
        f"{g.get('episodes', '–')} episodes each |",
        f"| σ settles after about 10 episodes (section IV-K) | mean σ changed by {sigma['late_change']:.1%} "
        f"between episode 10 and the last episode (by {sigma['early_change']:.0%} over the first 10) |",
        "",
        "## The project's targets",
        "",
        "| target | measured | met |",
        "|---|---|---|",
        f"| every trial converges | {train['converged_trials']}/{n}{_possible(train, w)} | "
        f"{_yes(train['converged_trials'] == n)} |",
        f"| the final policy reaches home from the training start in every trial | "
        f"{f.get('training_start_successes', '–')}/{n} (greedy {g.get('training_start_successes', '–')}/{n}) | "
        f"{_yes(f.get('training_start_successes', 0) == n)} |",
        _train_steps_row(train, next(iter(tr.values()))["episodes"]),
        f"| last {w} episodes at most 2× the shortest path | {_ci(meta.get('last_over_shortest'), False)}× | "
        f"{_yes(last / sp <= 2)} |",
    ]
    lines += _yardstick_targets(g, catch, descent, stab, n)
    lines += [
        _wall_time_row(),
        "",
        "Where a target is missed: what was tried, run by run, is in "
        "[docs/notebook.md](../docs/notebook.md#2026-12-15--the-committed-run-against-the-targets); "
        "the yardstick, its intervals and the stability measure, and what they cost, in "
        "[its entry](../docs/notebook.md#2026-12-16--a-held-out-yardstick-the-catchment-map-and-a-stability-measure); "
        "where the last training episodes fail, in "
        "[another](../docs/notebook.md#2026-12-23--where-the-last-training-episodes-fail-at-the-door-a-few-per-cent-above-ψ).",
        "",
    ]
    lines += _comparison(train, evaluate, compare or {})
    lines += _pooled(pooled or {})
    lines += _baselines(evaluate, baselines, train, study)
    lines += [
        "## Thresholds (stage `calibrate`)",
        "",
        f"ψ = {psi['psi']:.4f} for the `{meta['rule']}` termination rule: it fires only within "
        f"{psi['implied_radius_m'] * 100:.1f} cm and {psi['implied_heading_deg']:.1f}° of a stored view "
        f"({psi['poses_terminating']} of {thresholds['poses_measured']} measured poses, none far). "
        f"ψ′ = {thresholds['psi_prime']:.4f}. The paper's ψ = 1.7 and ψ′ = 2 are on its own histogram scale; "
        "see README.",
        "",
        "![Fig. 1](figures/fig1_rotation.png)",
        "",
        "![JDM map](figures/jdm_map.png)",
        "",
        "## Learning (stage `train`)",
        "",
        "![Fig. 5](figures/fig5_learning.png)",
        "",
        "![Fig. 6 a-c](figures/fig6_internals.png)",
        "",
        "![Fig. 6 d-f](figures/fig6_routes.png)",
        "",
        f"Per trial: the old convergence test (the first {w} episodes' mean steps against the last {w}'s), "
        f"and the stability measure: of the last {sw} episodes from the training start, the share home and their mean steps "
        f"against the shortest path of {stab['shortest_path_steps']} steps (stable: at least "
        f"{_pct(stab['home_share_target'])}, at most {stab['steps_ratio_target']:g}×).",
        "",
        "| trial | first mean steps | a third of it | last mean steps | converged (old test) | home, last episodes | their steps / shortest path | stable |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for k, t in tr.items():
        st = stab["trials"].get(k, {})
        lines.append(
            f"| {k} | {t['first_mean_steps']:.1f} | {t['first_mean_steps'] / 3:.1f} | "
            f"{t['last_mean_steps']:.1f} | {'yes' if t['converged'] else 'no'} | "
            f"{_pct(st.get('home_share'))} | {_times(st.get('steps_ratio'))} | "
            f"{'yes' if st.get('stable') else '**no**'} |"
        )
    lines.append(
        f"| all | | | | {train['converged_trials']}/{n} | {_ci(stab['home_share'])} | "
        f"{_ci(stab['steps_ratio'], False)}× | {stab['stable_trials']}/{n} |"
    )
    lines += _evaluation(evaluate, g, f, catch, descent)
    lines += study_section(study)
    return "\n".join(lines) + "\n"


def _yardstick_targets(
    g: dict, catch: dict | None, descent: dict | None, stab: dict, n: int
) -> list[str]:
    """The targets on the held-out yardstick, each with by how much it is missed."""
    gh = g.get("heldout", {})
    success, spl = gh.get("success", {}), gh.get("spl", {})
    t = TARGETS
    missed = []
    for what, value, target in (
        ("mean", success.get("mean"), t["heldout_success"]),
        ("lower bound", success.get("ci_low"), t["heldout_success_low"]),
    ):
        if value is None:
            missed.append(f"{what} not measured")
        elif value < target:
            missed.append(f"{what} short by {100 * (target - value):.1f} points")
    both = "yes" if not missed else "**no**: " + ", ".join(missed)
    bar = (
        f" (the JDM-bar's steepest descent on calibrate's map: {_pct(descent['share'])} of its poses "
        f"as far from home, {_pct(descent['share_all_poses'])} of all)"
        if descent
        else ""
    )
    share = catch["share"] if catch else None
    rows = [
        f"| greedy policy from the held-out starts: success at least {_pct(t['heldout_success'])}, "
        f"its lower bound at least {_pct(t['heldout_success_low'])} | {_ci(success)} | {both} |",
        f"| … SPL at least {t['heldout_spl']:.1f} | {_ci(spl, False)} | "
        f"{_short(spl.get('mean'), t['heldout_spl'], pct=False)} |",
        f"| … no false termination | {gh.get('false_terminations', '–')} | "
        f"{_yes(gh.get('false_terminations', 1) == 0)} |",
        f"| catchment: greedy gets home from at least {_pct(t['catchment'])} of the grid's poses{bar} | "
        f"{_catchment_cell(catch, n)} | {_short(share['mean'] if share else None, t['catchment'])} |",
        _home_last_row(stab, n),
    ]
    return rows


def _train_steps_row(train: dict, episodes: int) -> str:
    """Training within its budget of env steps."""
    factor, base = TARGETS["train_steps_factor"], TARGETS["train_steps_base"]
    steps = train["total_steps"]
    return (
        f"| training: {episodes} episodes a trial, in at most {factor:g} × {base:,} env steps | "
        f"{steps:,} ({steps / base:.2f} × {base:,}) | "
        f"{_yes(steps <= factor * base)} |"
    )


def _wall_time_row() -> str:
    """The wall-time target, which the pipeline cannot measure without giving up its bytes."""
    return (
        f"| `make run` as a whole under {TARGETS['make_run_minutes']} minutes on the 2-core "
        "machine | not measured by the pipeline: its outputs hold no wall times, so that the "
        "same seeds give the same bytes; each fresh clone's `make run` is timed in the "
        "README's [Speed](../README.md#speed) table | see there |"
    )


def _home_last_row(stab: dict, n: int) -> str:
    """Every trial home in at least TARGETS["home_last"] of its last training episodes."""
    target = TARGETS["home_last"]
    shares = {k: t.get("home_share") for k, t in stab["trials"].items()}
    short = {k: v for k, v in shares.items() if v is None or v < target}
    met = f"{n - len(short)}/{n}"
    if short:
        met += " (" + ", ".join(f"trial {k}: {_pct(v)}" for k, v in short.items()) + ")"
    return (
        f"| every trial home in at least {_pct(target)} of its last {stab['window']} training "
        f"episodes from the training start | {met} | "
        f"{'yes' if not short else f'**no**: {len(short)} of {n} short'} |"
    )


def _comparison(train: dict, evaluate: dict, compare: dict[str, dict | None]) -> list[str]:
    """Ours and every other run measured on the yardstick, side by side."""
    runs = {f"{evaluate['run']['name']} (stage `train`)": evaluate, **compare}
    lines = [
        "## Configurations on the same yardstick",
        "",
        "| run | trials × episodes | greedy: success from the held-out starts | greedy: SPL | final policy: success | "
        "catchment | false terminations | stable trials |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, e in runs.items():
        if e is None:
            lines.append(f"| {label} | metrics file missing | | | | | | |")
            continue
        g, f = e.get("greedy", {}), e.get("final", {})
        c, st = e.get("catchment"), e["stability"]
        lines.append(
            f"| {label} | {e['run']['trials']} × {e['run']['episodes']} | "
            f"{_ci(g.get('heldout', {}).get('success'))} | {_ci(g.get('heldout', {}).get('spl'), False)} | "
            f"{_ci(f.get('heldout', {}).get('success'))} | {_catchment_cell(c, e['run']['trials'])} | "
            f"{g.get('false_terminations', '–')} | {st['stable_trials']}/{st['n_trials']} |"
        )
    if not any("paper" in label for label in compare):
        lines += [
            "",
            "The paper's configuration is not measured here: the pipeline trains it only in the "
            "study's short runs, and a paper-scale run of it does not fit the pipeline's time budget. "
            'Train one and measure it on this yardstick as README, "Measuring another run", shows; '
            "listed in `analyze.compare`, it appears in this table.",
        ]
    return lines + [""]


def _pooled(pooled: dict[str, dict]) -> list[str]:
    """Configurations with their seed sets pooled, each set against the first, trial by trial."""
    if not pooled:
        return []
    reference = next(iter(pooled))
    lines = [
        "## Seed sets pooled",
        "",
        "Each configuration's runs on several seed sets, measured on the same yardstick, as one "
        "sample of trials (`analyze.pooled`). Δ: the difference to the first row, "
        f"`{reference}`, paired by seed (trial by trial, on the seed sets both ran; where those "
        "are not all of either row's, the paired trials' count is in brackets); an "
        "interval that excludes 0 is a resolved difference.",
        "",
        "| configuration | runs | trials | greedy: success from the held-out starts | greedy: SPL | "
        "catchment | training start reached (greedy) | stable trials | Δ success | Δ SPL | "
        "Δ catchment |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, e in pooled.items():
        d = e.get("difference")
        if d:
            paired = d["trials"]
            whole = paired == e["trials"] == pooled[reference]["trials"]
            fewer = "" if whole else f" ({paired} trials)"
            cells = (_points(d["success"]), _points(d["spl"], False), _points(d["catchment"]))
            against = " | ".join(c + fewer for c in cells)
        else:
            against = ("the reference" if label == reference else "not paired") + " | | "
        lines.append(
            f"| {label} | {e['runs']} | {e['trials']} | {_ci(e['success'])} | "
            f"{_ci(e['spl'], False)} | {_ci(e['catchment'])} | "
            f"{e['training_start_successes']}/{e['trials']} | {e['stable_trials']}/{e['trials']} | "
            f"{against} |"
        )
    return lines + [""]


def _catchment_cell(c: dict | None, n_trials: int) -> str:
    """A run's catchment share, naming its trials when the grid ran on only some of them."""
    if not c:
        return "not run"
    some = "" if len(c["trials"]) == n_trials else f" (trials {', '.join(map(str, c['trials']))})"
    return _ci(c["share"]) + some


def _bounds(e: dict) -> tuple[float, float]:
    """An estimate's interval, or its value twice where it has none (one run)."""
    lo, hi = e.get("ci_low"), e.get("ci_high")
    return (e["mean"], e["mean"]) if lo is None else (lo, hi)


def _stands(ours: dict | None, theirs: dict | None, pct: bool = True) -> str:
    """Where ours stands against a baseline on one figure, from the two intervals."""
    if not ours or not theirs or ours.get("mean") is None or theirs.get("mean") is None:
        return "not comparable (not measured)"
    (olo, ohi), (tlo, thi) = _bounds(ours), _bounds(theirs)
    gap = ours["mean"] - theirs["mean"]
    size = f"{100 * gap:+.0f} points" if pct else f"{gap:+.2f}"
    if olo > thi:
        return f"above ({size}; the intervals do not overlap)"
    if ohi < tlo:
        return f"below ({size}; the intervals do not overlap)"
    return f"not distinguishable ({size}; the intervals overlap)"


def _baselines(
    evaluate: dict, baselines: dict | None, train: dict, study: dict | None
) -> list[str]:
    """Ours (greedy and final) and every baseline on the held-out starts, and where ours stands."""
    lines = ["## Ours against the baselines on the held-out yardstick", ""]
    if not baselines:
        return lines + ["The baselines were not measured (stage `baselines`).", ""]
    names = [k for k in baselines if k not in ("settings", "deep")]
    deep = (baselines.get("deep") or {}).get("kinds", {})
    s = baselines["settings"]
    lines += [
        f"Every policy from the same {evaluate.get('greedy', {}).get('heldout', {}).get('starts', '–')} "
        f"held-out starts, at most {s['max_episode_steps']} steps, judged by one rule (the JDM of "
        f"configuration `{s['configuration']}` ended the episode within {s['success_radius_m'] * 100:.0f} cm / "
        f"{s['success_heading_deg']:.0f}° of a stored view). Ours: intervals over trained trials; a "
        "stochastic baseline: over its seeds; a deterministic one runs once and has no interval.",
        "",
        "| policy | runs | success from the held-out starts | SPL | path / shortest on successes | "
        "false terminations | catchment |",
        "|---|---|---|---|---|---|---|",
    ]
    rows = {f"ours, {q}": evaluate.get(q) for q in ("greedy", "final")}
    rows |= {n: baselines[n] for n in names}
    rows |= {f"{k} ({e['budget']:,} env steps per run)": e for k, e in deep.items()}
    for label, e in rows.items():
        if not e:
            continue
        h = e["heldout"]
        runs = e["trials"] if label.startswith("ours") else len(e["seeds"])
        kind = "trials" if label.startswith("ours") else ("seeds" if e["stochastic"] else "run")
        catch = (
            e.get("catchment")
            if not label.startswith("ours")
            else (evaluate.get("catchment") if label == "ours, greedy" else None)
        )
        what = "" if label.startswith("ours") else f": {e['what']}"
        lines.append(
            f"| {label}{what} | {runs} {kind} | {_ci(h['success'])} | {_ci(h['spl'], False)} | "
            f"{_ci(h['path_ratio_success'], False)} | {h['false_terminations']} | "
            f"{_ci(catch['share']) if catch else 'not run'} |"
        )
    g = evaluate.get("greedy", {}).get("heldout")
    lines += ["", "Where ours (greedy) stands, from the numbers above:", ""]
    ours_steps = train["total_steps"] / train["n_trials"]
    for n in [*names, *deep]:
        h = (baselines[n] if n in names else deep[n])["heldout"]
        # A learned baseline at another budget: the gap says where each stands at its own
        # budget, not which learns more from the same steps (the sample-efficiency table).
        budgets = ""
        if n in deep and deep[n]["budget"] != round(ours_steps):
            budgets = (
                f"; at unequal budgets: ours {ours_steps:,.0f} env steps of training per trial, "
                f"`{n}` {deep[n]['budget']:,} per run (the table below compares by steps)"
            )
        elif n in deep:
            budgets = f"; at the same budget, {ours_steps:,.0f} env steps of training per run"
        lines.append(
            f"- against `{n}`: held-out success {_stands(g and g['success'], h['success'])}; "
            f"SPL {_stands(g and g['spl'], h['spl'], pct=False)}{budgets}."
        )
    return lines + [""] + _sample_efficiency(train, evaluate, baselines, study)


def _sample_efficiency(
    train: dict, evaluate: dict, baselines: dict, study: dict | None
) -> list[str]:
    """The figure, and per learner the env steps it took to reach the goal's success."""
    from homing.analysis.sample_efficiency import GOAL, curves, steps_to

    c = curves(train, evaluate, baselines, study)
    if not (baselines.get("deep") or {}).get("kinds"):
        return []
    lines = [
        "### Sample efficiency",
        "",
        "![sample efficiency](figures/sample_efficiency.png)",
        "",
        "Greedy success from the held-out starts against the env steps of training per run: ours "
        "at the study's budget (its held-out subset) and at the train stage's (every held-out "
        "start); each deep baseline at each of its saves (the subset; the last save every "
        "held-out start). Trained on the same env, reward, termination, step limit and training "
        "starts. Resolution: a learner's steps to the goal are only known to the nearest "
        "measured point.",
        "",
        f"| learner | points measured (env steps per run) | success at the most steps | "
        f"env steps to {100 * GOAL:.0f} % held-out success |",
        "|---|---|---|---|",
    ]
    reached = {}
    for label, points in c.items():
        reached[label] = steps_to(points)
        last = points[-1]
        got = reached[label]
        steps = ", ".join(f"{p['env_steps']:,.0f}" for p in points)
        lines.append(
            f"| {label} | {steps} | "
            f"{_ci(last['success'])} (of {last['starts']} starts) | "
            f"{f'{got:,.0f}' if got is not None else 'not within budget'} |"
        )
    ours = next((k for k in c if k.startswith("ours")), None)
    lines += ["", "Where ours stands on sample efficiency, from the table:", ""]
    for label, points in c.items():
        if label == ours:
            continue
        if ours is None:
            lines.append(f"- against `{label}`: not comparable (ours not measured).")
            continue
        mine, theirs = reached[ours], reached[label]
        top, their_top = c[ours][-1], points[-1]
        if mine is not None and mine == theirs:
            verdict = f"both reached {100 * GOAL:.0f} % first at {mine:,.0f} env steps"
        elif mine is not None and theirs is not None:
            verdict = f"ours reached {100 * GOAL:.0f} % in {theirs / mine:.2g}× fewer env steps"
            if mine > theirs:
                verdict = (
                    f"`{label}` reached {100 * GOAL:.0f} % in {mine / theirs:.2g}× fewer env steps"
                )
        elif mine is not None:
            verdict = (
                f"ours reached {100 * GOAL:.0f} % at {mine:,.0f} env steps; `{label}` did not within its "
                f"{their_top['env_steps']:,.0f}"
            )
        elif theirs is not None:
            verdict = (
                f"`{label}` reached {100 * GOAL:.0f} % at {theirs:,.0f} env steps; ours did not within "
                f"its {top['env_steps']:,.0f}"
            )
        else:
            verdict = (
                f"neither reached {100 * GOAL:.0f} %; ours at {top['env_steps']:,.0f} env steps per run "
                f"against `{label}` at {their_top['env_steps']:,.0f}: held-out success "
                f"{_stands(top['success'], their_top['success'])}"
            )
        lines.append(f"- against `{label}`: {verdict}.")
    return lines + [""]


def _evaluation(
    evaluate: dict, g: dict, f: dict, catch: dict | None, descent: dict | None
) -> list[str]:
    held_n = g.get("heldout", {}).get("starts", 0)
    lines = [
        "",
        "## Evaluation on the held-out yardstick (stages `heldout`, `evaluate`)",
        "",
        f"{held_n} held-out starts (`data/heldout/yardstick.json`: stratified over the free floor and "
        "over headings, seeded apart from training, none within the success radius of a stored view), "
        "the training start, and abductions from it; both policies, no learning.",
        "",
        "![evaluation](figures/evaluation_map.png)",
        "",
        "![yardstick](figures/yardstick.png)",
        "",
        "| policy | held-out success | SPL | path / shortest on successes | false terminations | training start | abductions | training start minus held-out |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, e in (("greedy", g), ("final", f)):
        if e:
            h = e["heldout"]
            lines.append(
                f"| {name} | {_ci(h['success'])} | {_ci(h['spl'], False)} | {_ci(h['path_ratio_success'], False)} | "
                f"{e['false_terminations']} | {_ci(e['training_start']['success'])} | "
                f"{_ci(e['abduction']['success'])} | {_points(e['gap_training_minus_heldout'])} |"
            )
    lines += ["", "Success against the start's distance to the home point:", ""]
    bins = g.get("heldout", {}).get("success_by_distance", [])
    fbins = {b["from_m"]: b for b in f.get("heldout", {}).get("success_by_distance", [])}
    lines += ["| distance (m) | held-out starts | greedy | final |", "|---|---|---|---|"]
    for b in bins:
        to = f"{b['to_m']:.1f}" if b["to_m"] is not None else "…"
        lines.append(
            f"| {b['from_m']:.1f}–{to} | {b['starts']} | {_ci(b['success'])} | "
            f"{_ci(fbins.get(b['from_m'], {}).get('success'))} |"
        )
    if catch:
        trials = ", ".join(map(str, catch["trials"]))
        lines += [
            "",
            f"**Catchment** (greedy policy of trials {trials}): every free pose of a "
            f"{catch['spacing_m'] * 100:.0f} cm grid × {catch['headings']} headings ({catch['poses']} poses, "
            f"none within the success radius): home from {_ci(catch['share'])} of them, an area of "
            f"{_ci(catch['area_m2'], False)} m² of the {catch['free_area_m2']:.2f} m² free floor; "
            f"{catch['false_terminations']} false terminations. Per trial: "
            + ", ".join(_pct(v) for v in catch["per_trial"])
            + ".",
        ]
        if descent:
            lines[-1] += (
                f" The JDM-bar's steepest descent (no learning) ends home from {_pct(descent['share'])} "
                f"of calibrate's {descent['poses']} grid poses as far out ({_pct(descent['share_all_poses'])} "
                f"of all its poses; {descent['local_minima_far']} local minima far from home)."
            )
        lines += [
            "",
            "![catchment](figures/catchment_map.png)",
            "",
            "A weak cell can be watched: `homing probe data/train --trial K --pose X Y YAW_DEG --save probe.rrd` "
            "runs the trial's learner from that pose and saves the episode for Rerun.",
        ]
    return lines


STUDY_FORMAT = {"home_share": "pct", "heldout_success": "pct"}


def _value(measure: str, v: float | None) -> str:
    if v is None:
        return "–"
    if STUDY_FORMAT.get(measure) == "pct":
        return f"{100 * v:.0f} %"
    return f"{v:,.0f}" if abs(v) >= 100 else f"{v:.2f}"


def study_intro(study: dict) -> str:
    d = study["design"]
    held = len(d["heldout_starts"])
    return (
        f"Design `{d['name']}`: {d['variants']} variants × {len(d['seeds'])} seeds "
        f"({', '.join(map(str, d['seeds']))}) × {d['episodes']} episodes, at most "
        f"{d['max_episode_steps']} steps each; learning measures over each trial's last {d['window']} "
        f"episodes from the training start (shortest path: {study['shortest_path_steps']} steps); "
        + (
            f"the greedy policy of every trial from the same {held} held-out starts (stratified over "
            "heading sectors and distance to home). "
            if held
            else "no held-out episodes. "
        )
        + f"Each variant's score is the interquartile mean (IQM) over its trials with a "
        f"{d['confidence']:.0%} stratified-bootstrap interval ({d['resamples']} resamples, rliable). "
        f"A variant's difference from `{study['reference']}` counts as resolved when the interval of "
        f"the probability that it improves on `{study['reference']}` excludes 1/2; otherwise the "
        "design cannot tell the two apart on that measure, whatever their IQMs say. ε and α follow "
        "the train stage's schedules in absolute episodes."
    )


def study_resolution(study: dict) -> list[str]:
    """In plain words: which differences from the reference the intervals resolve."""
    ref, lines = study["reference"], []
    for measure, r in study["rankings"].items():
        rows = [x for x in r["ranking"] if x["verdict"] in ("better", "worse", "not resolved")]
        better = [x["variant"] for x in rows if x["verdict"] == "better"]
        worse = [x["variant"] for x in rows if x["verdict"] == "worse"]
        loose = len(rows) - len(better) - len(worse)
        said = []
        if better:
            said.append(f"better than {ref}: {', '.join(better)}")
        if worse:
            said.append(f"worse than {ref}: {', '.join(worse)}")
        said.append(
            f"{loose} of {len(rows)} not resolved" if loose else "every difference resolved"
        )
        lines.append(f"- **{measure}** ({r['label']}): " + "; ".join(said) + ".")
    return lines


def study_markdown(study: dict, figure: str) -> str:
    """``data/study.md``: per measure the ranking with intervals and what they resolve."""
    lines = ["# Study", "", study_intro(study), "", f"![study]({figure})", ""]
    lines += ["What the intervals resolve:", "", *study_resolution(study), ""]
    for measure, r in study["rankings"].items():
        better = "higher" if r["higher_is_better"] else "lower"
        lines += [
            f"## {measure}: {r['label']} ({better} is better)",
            "",
            "| rank | variant | what differs from ours | trials | IQM [95 % interval] | P(improves on "
            f"{study['reference']}) [interval] | difference |",
            "|---|---|---|---|---|---|---|",
        ]
        for i, row in enumerate(r["ranking"], start=1):
            v = study["variants"][row["variant"]]
            iqm = (
                "–"
                if row["iqm"] is None
                else f"{_value(measure, row['iqm'])} [{_value(measure, row['ci_low'])}, "
                f"{_value(measure, row['ci_high'])}]"
            )
            p = row["p_improves"]
            poi = "–" if p is None else f"{p['p']:.2f} [{p['ci_low']:.2f}, {p['ci_high']:.2f}]"
            verdict = {"better": "**better**", "worse": "**worse**"}.get(
                row["verdict"], row["verdict"]
            )
            lines.append(
                f"| {i} | {row['variant']} | {v['description']} | {row['trials']} | {iqm} | {poi} | {verdict} |"
            )
        lines.append("")
    if study["not_run"]:
        lines += ["Declared, not run:", ""]
        lines += [f"- **{k}**: {why}" for k, why in study["not_run"].items()]
        lines.append("")
    return "\n".join(lines)


def study_section(study: dict | None) -> list[str]:
    """The study in data/report.md: its design and what its intervals resolve."""
    lines = ["", "## Study (stage `study`)", ""]
    if study is None:
        return lines + ["Not run: data/metrics/study.json is missing (`dvc repro study`)."]
    return lines + [
        study_intro(study),
        "",
        *study_resolution(study),
        "",
        "The rankings with their intervals: [study.md](study.md).",
    ]
