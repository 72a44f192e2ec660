"""The paper's Fig. 5 a–c and Fig. 6 a–f, rebuilt from the per-episode metrics and the logs.

Curves are the mean over trials with a band of ± one standard deviation; per-trial curves
are drawn thin behind them, so a single diverging trial cannot hide in the mean.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.cm import ScalarMappable  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Wedge  # noqa: E402

from homing.actions import ACTIONS  # noqa: E402
from homing.analysis.arena_map import draw_arena  # noqa: E402

ACTION_COLOURS = ("tab:blue", "tab:orange", "tab:green")


def _matrix(per_trial: dict[int, list[dict]], column: str) -> np.ndarray:
    """(trials, episodes) array of one metric, cut to the shortest trial."""
    n = min(len(rows) for rows in per_trial.values())
    return np.array(
        [[r[column] for r in rows[:n]] for _, rows in sorted(per_trial.items())], dtype=float
    )


def _band(ax, values: np.ndarray, colour: str, label: str, per_trial: bool = True) -> None:
    ep = np.arange(1, values.shape[1] + 1)
    if per_trial:
        for row in values:
            ax.plot(ep, row, color=colour, lw=0.4, alpha=0.25)
    mean, std = values.mean(axis=0), values.std(axis=0)
    ax.fill_between(ep, mean - std, mean + std, color=colour, alpha=0.2, lw=0)
    ax.plot(ep, mean, color=colour, lw=1.8, label=label)


def _smooth(values: np.ndarray, window: int) -> np.ndarray:
    if window <= 1 or values.shape[-1] < window:
        return values
    kernel = np.ones(window) / window
    pad = np.concatenate([np.repeat(values[..., :1], window - 1, axis=-1), values], axis=-1)
    return np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="valid"), -1, pad)


def fig5(per_trial: dict[int, list[dict]], shortest: int, out: Path, smooth: int = 1) -> None:
    """Fig. 5: (a) return, (b) steps, (c) θ components, per episode, over the trials."""
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.3))
    n = len(per_trial)
    _band(
        axes[0], _smooth(_matrix(per_trial, "return"), smooth), "tab:purple", f"mean of {n} trials"
    )
    axes[0].set_title("(a) return per episode")
    axes[0].set_ylabel("return")
    _band(axes[1], _smooth(_matrix(per_trial, "steps"), smooth), "tab:blue", f"mean of {n} trials")
    axes[1].axhline(shortest, color="k", ls="--", lw=1, label=f"shortest path ({shortest})")
    axes[1].axhline(2 * shortest, color="k", ls=":", lw=1, label="2x shortest path")
    axes[1].set_title("(b) steps per episode")
    axes[1].set_ylabel("steps")
    axes[1].set_yscale("log")
    rows0 = next(iter(per_trial.values()))
    comps = sorted({k.split("/")[2] for k in rows0[0] if k.startswith("theta/a0/")})
    for a, colour in enumerate(ACTION_COLOURS):
        for k, comp in enumerate(comps):
            vals = _matrix(per_trial, f"theta/a{a}/{comp}").mean(axis=0)
            label = f"θ_{comp[1:]} {ACTIONS[a]}" if k < 2 else None
            axes[2].plot(
                np.arange(1, vals.size + 1),
                vals,
                color=colour,
                lw=1,
                alpha=0.4 + 0.6 * (k + 1) / len(comps),
                label=label,
            )
        if f"theta_bias/a{a}" in rows0[0]:
            bias = _matrix(per_trial, f"theta_bias/a{a}").mean(axis=0)
            axes[2].plot(
                np.arange(1, bias.size + 1),
                bias,
                color=colour,
                lw=2,
                ls="--",
                label=f"bias {ACTIONS[a]}",
            )
    axes[2].set_title("(c) learning parameters θ_i (mean of trials)")
    axes[2].set_ylabel("θ")
    for ax in axes:
        ax.set_xlabel("episode")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(
        "Fig. 5: learning curves" + (f" (moving mean over {smooth} episodes)" if smooth > 1 else "")
    )
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def fig6_internals(per_trial: dict[int, list[dict]], out: Path) -> None:
    """Fig. 6 a–c: learning rate α, exploration rate ε, share of explorative actions."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 3.8))
    alpha = _matrix(per_trial, "alpha")
    axes[0].plot(np.arange(1, alpha.shape[1] + 1), alpha[0], color="tab:red")
    axes[0].set_title("(a) learning rate α (eq. 14)")
    eps = _matrix(per_trial, "epsilon")
    axes[1].plot(np.arange(1, eps.shape[1] + 1), eps[0], color="tab:blue")
    axes[1].set_title("(b) exploration rate ε")
    share = _matrix(per_trial, "explore_share")
    _band(axes[2], share, "tab:orange", "explorative", per_trial=False)
    _band(axes[2], 1 - share, "tab:green", "exploitative", per_trial=False)
    axes[2].set_title("(c) share of explorative / exploitative actions")
    axes[2].set_ylim(0, 1)
    axes[2].legend(fontsize=8)
    for ax in axes:
        ax.set_xlabel("episode")
        ax.grid(alpha=0.3)
    fig.suptitle("Fig. 6 a–c: learning performance")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def fig6_routes(
    routes: list[tuple[str, np.ndarray, bool]], layout: dict, views: list[dict], out: Path
) -> None:
    """Fig. 6 d–f: routes of an early, a middle and the final episode on the arena map.

    ``routes``: (title, poses (T, 3), reached home) per panel. Colour runs from start to end."""
    fig, axes = plt.subplots(1, len(routes), figsize=(5.2 * len(routes), 4.8), squeeze=False)
    for ax, (title, poses, home) in zip(axes[0], routes, strict=True):
        draw_arena(ax, layout, views)
        xy = poses[:, :2]
        segments = np.stack([xy[:-1], xy[1:]], axis=1)
        lc = LineCollection(segments, cmap="plasma", lw=1.6)
        lc.set_array(np.linspace(0, 1, len(segments)))
        ax.add_collection(lc)
        ax.plot(*xy[-1], marker="X", ms=9, color="k" if home else "tab:red", zorder=7)
        ax.set_title(f"{title}: {len(poses) - 1} steps, {'home' if home else 'not home'}")
    fig.suptitle("Fig. 6 d–f: routes of one trial (colour: time; X: end)")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def study_intervals(study: dict, out: Path) -> None:
    """Per measure, each variant's IQM over its trials with its 95 % interval, best on top;
    the reference's interval shaded across, so a bar clear of the band reads at a glance."""
    rankings = study["rankings"]
    n = max(len(r["ranking"]) for r in rankings.values())
    fig, axes = plt.subplots(
        1, len(rankings), figsize=(3.6 * len(rankings), 0.36 * n + 1.6), squeeze=False
    )
    colours = {"better": "tab:green", "worse": "tab:red", "reference": "tab:blue"}
    for ax, (measure, r) in zip(axes[0], rankings.items(), strict=True):
        rows = [row for row in r["ranking"] if row["iqm"] is not None]
        for i, row in enumerate(rows):
            c = colours.get(row["verdict"], "0.45")
            err = [[row["iqm"] - row["ci_low"]], [row["ci_high"] - row["iqm"]]]
            ax.errorbar(row["iqm"], i, xerr=err, fmt="o", color=c, ms=4, capsize=2, lw=1.2)
            if row["variant"] == study["reference"]:
                ax.axvspan(row["ci_low"], row["ci_high"], color="tab:blue", alpha=0.12, lw=0)
        ax.set_yticks(range(len(rows)), [row["variant"] for row in rows], fontsize=8)
        ax.invert_yaxis()
        better = "higher" if r["higher_is_better"] else "lower"
        ax.set_title(f"{measure}\n({better} is better)", fontsize=9)
        ax.tick_params(axis="x", labelsize=8)
        ax.grid(axis="x", alpha=0.3)
    d = study["design"]
    fig.suptitle(
        f"Study ({d['name']} design: {d['variants']} variants × {len(d['seeds'])} seeds × "
        f"{d['episodes']} episodes): IQM and {d['confidence']:.0%} stratified-bootstrap interval; "
        "green/red: the probability of improving on ours excludes 1/2",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


START_MARKERS = {"training": "s", "heldout": "o", "abduction": "^"}


def evaluation_map(
    rows: list[dict], starts: list[dict], layout: dict, views: list[dict], out: Path
) -> None:
    """Where each policy succeeds: every evaluation start, coloured by its success share."""
    fig = evaluation_figure(rows, starts, layout, views)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def evaluation_figure(
    rows: list[dict], starts: list[dict], layout: dict, views: list[dict]
) -> Figure:
    """The figure of ``evaluation_map``: one map per policy and one colour bar for all."""
    policies = sorted({r["policy"] for r in rows})
    fig, axes = plt.subplots(
        1,
        len(policies),
        figsize=(5.6 * len(policies) + 1.6, 4.8),
        squeeze=False,
        layout="constrained",
    )
    norm, cmap = Normalize(0, 1), plt.get_cmap("RdYlGn")
    for ax, policy in zip(axes[0], policies, strict=True):
        draw_arena(ax, layout, views)
        for s in starts:
            rs = [r for r in rows if r["policy"] == policy and r["start"] == s["index"]]
            rate = np.mean([r["success"] for r in rs]) if rs else np.nan
            x, y, yaw = s["pose"]
            ax.scatter(
                [x],
                [y],
                c=[rate],
                cmap=cmap,
                norm=norm,
                marker=START_MARKERS[s["kind"]],
                s=60,
                edgecolors="k",
                zorder=8,
            )
            ax.annotate(
                "",
                xy=(x + 0.04 * np.cos(yaw), y + 0.04 * np.sin(yaw)),
                xytext=(x, y),
                arrowprops={"arrowstyle": "->", "lw": 0.8},
            )
        ax.set_title(f"{policy} policy: share of trials home from each start", fontsize=10)
    kinds = [k for k in START_MARKERS if any(s["kind"] == k for s in starts)]
    handles = [
        Line2D([], [], marker=START_MARKERS[k], ls="none", mfc="0.85", mec="k", ms=7, label=k)
        for k in kinds
    ]
    axes[0][0].legend(
        handles=handles, title="start", fontsize=7, title_fontsize=7, loc="lower right"
    )
    fig.colorbar(
        ScalarMappable(norm=norm, cmap=cmap),
        ax=axes[0].tolist(),
        label="share of trials that reached home",
        shrink=0.9,
    )
    return fig


def catchment_map(
    rows: list[dict], catchment: dict, layout: dict, views: list[dict], out: Path
) -> None:
    """The greedy policy's catchment: every grid pose as a wedge pointing its way, coloured by
    the share of trials that got home from it; grid positions not drawn are blocked or within
    the success radius of a stored view."""
    fig, ax = plt.subplots(figsize=(7.4, 5.6), layout="constrained")
    draw_arena(ax, layout, views)
    norm, cmap = Normalize(0, 1), plt.get_cmap("RdYlGn")
    poses = catchment["poses"]
    share = np.zeros(len(poses))
    count = np.zeros(len(poses))
    for r in rows:
        share[r["pose"]] += r["success"]
        count[r["pose"]] += 1
    share = np.divide(share, count, out=np.full(len(poses), np.nan), where=count > 0)
    half = 180 / catchment["headings"]
    radius = 0.47 * catchment["spacing"]
    for (x, y, yaw), v in zip(poses, share, strict=True):
        deg = np.degrees(yaw)
        colour = "0.85" if np.isnan(v) else cmap(norm(v))
        ax.add_patch(
            Wedge((x, y), radius, deg - half, deg + half, fc=colour, ec="k", lw=0.4, zorder=4)
        )
    trials = sorted({r["trial"] for r in rows})
    home = np.nanmean(share) if rows else np.nan
    ax.set_title(
        f"greedy policy, trials {', '.join(map(str, trials))}: home from {home:.0%} of "
        f"{len(poses)} grid poses\n(each wedge: one heading; colour: share of trials home)",
        fontsize=10,
    )
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, label="share of trials home")
    fig.savefig(out, dpi=120)
    plt.close(fig)


def yardstick_figure(summary: dict, out: Path) -> None:
    """(a) success against the start's distance to home, per policy, with intervals over
    trials; (b) each trial's success from the training start and from the held-out starts."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 4.3), layout="constrained")
    colours = {"greedy": "tab:blue", "final": "tab:orange"}
    for k, policy in enumerate(p for p in ("greedy", "final") if p in summary):
        bins = summary[policy]["heldout"]["success_by_distance"]
        mid = [
            (b["from_m"] + (b["to_m"] if b["to_m"] is not None else b["from_m"] + 0.2)) / 2
            for b in bins
        ]
        mid = np.array(mid) + (k - 0.5) * 0.012  # side by side
        mean = np.array([b["success"]["mean"] for b in bins], dtype=float)
        lo = np.array([_or_nan(b["success"]["ci_low"]) for b in bins])
        hi = np.array([_or_nan(b["success"]["ci_high"]) for b in bins])
        ax.errorbar(
            mid,
            mean,
            yerr=[mean - lo, hi - mean],
            marker="o",
            capsize=3,
            color=colours[policy],
            label=policy,
        )
        held = summary[policy]["heldout"]
        per = held["per_trial_success"]
        train = summary[policy]["training_start"]["per_trial_success"]
        xs = np.arange(len(per))
        ax2.plot(
            xs + (k - 0.5) * 0.25,
            per,
            "o",
            color=colours[policy],
            label=f"{policy}: held-out starts",
        )
        ax2.plot(
            xs + (k - 0.5) * 0.25,
            train,
            "x",
            color=colours[policy],
            ms=8,
            label=f"{policy}: training start",
        )
    ax.set_xlabel("distance from the start to the home point (m)")
    ax.set_ylabel("share of episodes home (mean over trials)")
    ax.set_title(
        "(a) success against distance to home (bars: 95 % interval over trials)", fontsize=10
    )
    ax.set_ylim(-0.02, 1.02)
    ax2.set_xlabel("trial")
    ax2.set_ylabel("share home")
    ax2.set_title("(b) each trial: the training start against the held-out starts", fontsize=10)
    ax2.set_ylim(-0.05, 1.05)
    for a in (ax, ax2):
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.savefig(out, dpi=120)
    plt.close(fig)


def _or_nan(v: float | None) -> float:
    return np.nan if v is None else float(v)
