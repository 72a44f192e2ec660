"""``homing plots [REV ...]``: DVC's plots (and their comparison across revisions) rendered
offline to SVG and PNG.

``dvc plots show/diff`` writes HTML that loads Vega from a CDN, which fails without internet.
This asks DVC for the Vega-Lite specs (``dvc plots diff --json``, data inlined) and renders
each with vl-convert, which bundles Vega in the wheel: no network, no browser.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
from pathlib import Path

from homing.errors import HomingError


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "plots",
        help="render DVC plots offline (SVG + PNG), optionally comparing revisions",
        description="Render `dvc plots diff REV...` offline. With no REV: the workspace "
        "against HEAD, as `dvc plots diff` does. Experiments' names work as revisions.",
    )
    p.add_argument("revisions", nargs="*", help="git revisions or experiment names")
    p.add_argument("--out", type=Path, default=Path("dvc_plots/offline"), help="output directory")
    p.add_argument("--targets", nargs="*", help="only these plot ids")
    p.set_defaults(func=run)


def specs(revisions: list[str], targets: list[str] | None) -> dict[str, list[dict]]:
    dvc = shutil.which("dvc")
    if dvc is None:
        raise HomingError("dvc not found on PATH; activate the venv (. .venv/bin/activate)")
    cmd = [dvc, "plots", "diff", *revisions, "--json"]
    if targets:
        cmd += ["--targets", *targets]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        raise HomingError(f"'dvc plots diff' failed: {last}")
    data = json.loads(proc.stdout)
    return data.get("data", data)


def run(args: argparse.Namespace) -> int:
    import vl_convert as vlc

    found = specs(list(args.revisions), args.targets)
    args.out.mkdir(parents=True, exist_ok=True)
    written = 0
    for plot_id, items in found.items():
        for i, item in enumerate(items):
            if item.get("type") != "vega":
                continue
            spec = item["content"]
            name = re.sub(r"[^A-Za-z0-9_.-]+", "_", plot_id).strip("_") + (f"_{i}" if i else "")
            (args.out / f"{name}.svg").write_text(vlc.vegalite_to_svg(spec))
            (args.out / f"{name}.png").write_bytes(vlc.vegalite_to_png(spec, scale=2))
            written += 1
    if not written:
        raise HomingError("no plots to render; run 'dvc repro' first (data/plots/*.tsv)")
    print(f"homing plots: {written} plots -> {args.out}/")
    return 0
