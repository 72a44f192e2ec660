"""The set-up's promises: one headless OpenCV, and the snapshots stage through real `dvc repro`."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from tests.conftest import ROOT


def test_only_the_headless_opencv_provides_cv2():
    shim_files = [str(f) for f in metadata.files("opencv-python") or []]
    assert not any(f.startswith("cv2") for f in shim_files), shim_files
    headless = [str(f) for f in metadata.files("opencv-python-headless") or []]
    assert any(f.startswith("cv2/") for f in headless)
    assert "GUI:                           NONE" in cv2.getBuildInformation()


def copy_project(dest: Path) -> None:
    """A throwaway copy of the project (code, params, pipeline) as its own git + DVC repo."""
    for name in ("dvc.yaml", "params.yaml", "pyproject.toml", ".dvcignore", ".gitignore"):
        shutil.copy(ROOT / name, dest / name)
    for name in ("homing", "pipeline", "tests"):
        shutil.copytree(ROOT / name, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
    (dest / ".dvc").mkdir()
    shutil.copy(ROOT / ".dvc" / "config", dest / ".dvc" / "config")
    subprocess.run(["git", "init", "-q"], cwd=dest, check=True)


def dvc(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    bindir = str(Path(sys.executable).parent)
    env = {**os.environ, "PATH": bindir + os.pathsep + os.environ["PATH"], "DVC_NO_ANALYTICS": "1"}
    return subprocess.run(
        [str(Path(bindir) / "dvc"), *args], cwd=cwd, env=env, capture_output=True, text=True
    )


@pytest.mark.slow
def test_dvc_repro_produces_the_stored_views(tmp_path):
    copy_project(tmp_path)
    proc = dvc("repro", "snapshots", cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    out = tmp_path / "data" / "snapshots"
    meta = json.loads((out / "stored_views.json").read_text())
    params = yaml.safe_load((tmp_path / "params.yaml").read_text())["snapshots"]
    assert len(meta["views"]) == params["m"] == len(params["angles_deg"])
    images = [cv2.imread(str(out / v["file"])) for v in meta["views"]]
    assert all(img.shape == (120, 160, 3) for img in images)
    assert np.abs(images[0].astype(int) - images[1].astype(int)).mean() > 10
    again = dvc("repro", "snapshots", cwd=tmp_path)
    assert "didn't change" in again.stdout or "up to date" in again.stdout
