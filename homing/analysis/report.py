"""``data/report.md``: the figures and the headline numbers beside the paper's claims."""

from __future__ import annotations

import math


def _pct(x: float | None) -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.0f}%"


def _yes(ok: bool) -> str:
    return "yes" if ok else "**no**"


def _num(x: float | None, fmt: str = ".0f") -> str:
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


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


def render(train: dict, evaluate: dict, thresholds: dict, sigma: dict, meta: dict) -> str:
    """The report as Markdown (figures are linked relative to data/)."""
    n = train["n_trials"]
    sp = train["shortest_path_steps"]
    g, f = evaluate.get("greedy", {}), evaluate.get("final", {})
    tr = train["trials"]
    first = sum(t["first_mean_steps"] for t in tr.values()) / n
    last = train["last_mean_steps"]
    w = next(iter(tr.values()))["window"]
    psi = thresholds["psi"][meta["rule"]]
    lines = [
        "# Reproduction report: visual homing with Sarsa(λ), JDM and RBF features",
        "",
        f"Configuration `{train['config']}`: {n} trials × {next(iter(tr.values()))['episodes']} episodes "
        f"(params hash `{meta['params_hash'][:12]}`). Built by `dvc repro` from the logs and metrics in "
        "`data/`; every number below comes from those files.",
        "",
        "## Headline numbers against the paper's claims",
        "",
        "| the paper says | measured here |",
        "|---|---|",
        f"| all 8 trials converged (section V-C) | {train['converged_trials']}/{n} trials converged "
        f"(mean steps of the last {w} episodes at most a third of the first {w}) |",
        f"| steps fall exponentially over episodes (Fig. 5b) | mean steps {first:.0f} in the first {w} "
        f"episodes → {last:.0f} in the last {w} ({last / sp:.2f}× the shortest path of {sp} steps) |",
        f"| the robot learns to reach home from the training start | final policy: "
        f"{f.get('training_start_successes', '–')}/{n} trials; greedy: {g.get('training_start_successes', '–')}/{n} |",
        f"| … from any location, home hidden or not (section V) | final policy {_pct(f.get('success_rate'))} of all "
        f"evaluation episodes, {_pct(f.get('success_home_out_of_view'))} where home starts out of view; "
        f"greedy {_pct(g.get('success_rate'))} |",
        f"| abduction is solved directly (section VI) | after displacement: final policy "
        f"{_pct(f.get('success_by_start', {}).get('abduction'))}, greedy {_pct(g.get('success_by_start', {}).get('abduction'))} |",
        f"| path efficiency (not reported) | SPL final {_num(f.get('spl'), '.2f')}, greedy {_num(g.get('spl'), '.2f')}; "
        f"path / shortest path on successes: final {_num(f.get('mean_path_ratio_success'), '.2f')}, "
        f"greedy {_num(g.get('mean_path_ratio_success'), '.2f')} |",
        f"| JDM ends the episode at home (section IV-E) | false terminations (JDM fired farther than "
        f"{evaluate['success_radius_m'] * 100:.0f} cm / {evaluate['success_heading_deg']:.0f}° from every stored view): "
        f"final {f.get('false_terminations', '–')}, greedy {g.get('false_terminations', '–')} |",
        f"| σ settles after about 10 episodes (section IV-K) | mean σ changed by {sigma['late_change']:.1%} "
        f"between episode 10 and the last episode (by {sigma['early_change']:.0%} over the first 10) |",
        "",
        "## The project's targets",
        "",
        "| target | measured | met |",
        "|---|---|---|",
        f"| every trial converges | {train['converged_trials']}/{n}{_possible(train, w)} | "
        f"{_yes(train['converged_trials'] == n)} |",
        f"| the final policy reaches home from the training start in at least 7 of 8 trials | "
        f"{f.get('training_start_successes', '–')}/{n} (greedy {g.get('training_start_successes', '–')}/{n}) | "
        f"{_yes(f.get('training_start_successes', 0) >= math.ceil(7 * n / 8))} |",
        f"| last {w} episodes at most 2× the shortest path | {last / sp:.2f}× | {_yes(last / sp <= 2)} |",
        "",
        "Where a target is missed: what was tried, run by run, is in "
        "[docs/notebook.md](../docs/notebook.md#2026-12-15--the-committed-run-against-the-targets).",
        "",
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
        "| trial | first mean steps | a third of it | last mean steps | converged | home rate, last episodes |",
        "|---|---|---|---|---|---|",
    ]
    for k, t in tr.items():
        lines.append(
            f"| {k} | {t['first_mean_steps']:.1f} | {t['first_mean_steps'] / 3:.1f} | "
            f"{t['last_mean_steps']:.1f} | {'yes' if t['converged'] else 'no'} | "
            f"{_pct(t['home_rate_last'])} |"
        )
    lines += [
        "",
        "## Evaluation (stage `evaluate`)",
        "",
        "![evaluation](figures/evaluation_map.png)",
        "",
    ]
    lines += [
        "| policy | success | training start | random starts | abductions | false terminations | SPL | steps on success |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, e in (("greedy", g), ("final", f)):
        if e:
            b = e["success_by_start"]
            lines.append(
                f"| {name} | {_pct(e['success_rate'])} | {_pct(b.get('training'))} | {_pct(b.get('random'))} | "
                f"{_pct(b.get('abduction'))} | {e['false_terminations']} | {_num(e['spl'], '.2f')} | "
                f"{_num(e['mean_steps_success'])} |"
            )
    lines += [
        "",
        "## Ablation (stage `ablation`)",
        "",
        "Ours, the paper as written, and ours with each change undone alone: [ablation.md](ablation.md).",
    ]
    return "\n".join(lines) + "\n"


def ablation_intro(ablation: dict) -> str:
    s = ablation["settings"]
    return (
        f"Each variant: {len(s['seeds'])} trials × {s['episodes']} episodes, at most {s['max_episode_steps']} "
        f"steps per episode (fewer than the full run, to keep `dvc repro` short); means over the last "
        f"{s['window']} episodes. ε and α follow the train stage's schedules in absolute episodes "
        f"(ε 0.5 falling to 0.05 by episode 90, α halved by episode 30), so a variant's first episodes "
        f"are those of the full run; arrivals count the episodes of all its trials that reached home."
    )


def ablation_markdown(ablation: dict, figure: str) -> str:
    """``data/ablation.md``: the ablation table and its figure."""
    lines = ["# Ablation", "", ablation_intro(ablation), "", f"![ablation]({figure})", ""]
    lines += [
        "| variant | what differs from ours | trials converged | arrivals | last mean steps | home rate, last | effect on last mean steps |",
        "|---|---|---|---|---|---|---|",
    ]
    ours = ablation["variants"].get("ours", {}).get("last_mean_steps")
    for name, v in ablation["variants"].items():
        effect = "–" if ours is None or name == "ours" else f"{v['last_mean_steps'] - ours:+.0f}"
        lines.append(
            f"| {name} | {v['description']} | {v['converged_trials']}/{v['n_trials']} | {v.get('arrivals', '–')} | "
            f"{v['last_mean_steps']:.0f} | "
            f"{_pct(v['home_rate_last'])} | {effect} |"
        )
    return "\n".join(lines) + "\n"
