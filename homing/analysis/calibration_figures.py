"""Fig. 1 (JDM against rotation at home) and the JDM map over the arena."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from homing.analysis.arena_map import draw_arena  # noqa: E402


def fig1_rotation(npz: dict, thresholds: dict, out: Path) -> None:
    """JDM-bar(j) of each stored view while the robot turns on the spot at that view."""
    angles, turn = npz["turn_angles"], npz["turn_jdm"]  # turn: (m, K, m, C)
    m = turn.shape[0]
    fig, axes = plt.subplots(1, m, figsize=(4.2 * m, 3.4), sharey=True, squeeze=False)
    for j, ax in enumerate(axes[0]):
        bar = turn[j].mean(axis=-1)  # (K, m): JDM-bar to every view
        ax.plot(angles, bar[:, j], lw=2, label=f"JDM-bar to view {j}")
        ax.plot(angles, turn[j, :, j].min(axis=-1), lw=1, ls="--", label="min over channels")
        ax.axhline(
            thresholds["psi"]["min_channel_view"]["psi"],
            color="tab:red",
            lw=1,
            label="ψ (sec. IV-E rule)",
        )
        ax.axhline(thresholds["psi_prime"], color="tab:green", lw=1, ls=":", label="ψ′")
        ax.set_title(f"turning on the spot at stored view {j}")
        ax.set_xlabel("rotation from the stored heading (°)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("JDM (fraction histograms)")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Fig. 1: JDM against rotation")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def jdm_map(npz: dict, thresholds: dict, layout: dict, views: list[dict], out: Path) -> None:
    """Top-down map: per position, the lowest min_j JDM-bar over headings; and the back-off rays."""
    poses, jdm = npz["grid_poses"], npz["grid_jdm"]
    stat = jdm.mean(axis=-1).min(axis=-1)
    xy, inverse = np.unique(np.round(poses[:, :2], 4), axis=0, return_inverse=True)
    best = np.full(len(xy), np.inf)
    np.minimum.at(best, inverse.ravel(), stat)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.6), gridspec_kw={"width_ratios": [1.25, 1]})
    sc = ax.scatter(xy[:, 0], xy[:, 1], c=best, s=40, marker="s", cmap="viridis_r")
    fig.colorbar(sc, ax=ax, label="min over headings of min_j JDM-bar")
    draw_arena(ax, layout, views)
    ax.set_title("JDM map over the arena")
    d, rays = npz["ray_distances"], npz["ray_jdm"].mean(axis=-1).min(axis=-1)
    for j, profile in enumerate(rays):
        ax2.plot(d * 100, profile, label=f"backing away from view {j}")
    ax2.axhline(thresholds["psi_prime"], color="tab:green", ls=":", label="ψ′")
    ax2.axhline(
        thresholds["psi"]["min_view_mean"]["psi"], color="tab:red", lw=1, label="ψ (Fig. 3 rule)"
    )
    ax2.set_xlabel("distance behind the stored view (cm)")
    ax2.set_ylabel("min_j JDM-bar")
    ax2.set_title("JDM falls towards home")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
