"""The learning GIF, rendered from real MCAP episode logs written by the project's recorder."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from homing.analysis import animation
from homing.analysis.animation import learning_animation, load_clip
from homing.errors import HomingError
from homing.params import read_params
from homing.records import RunMeta, RunRecorder, read_episode, synthetic
from homing.sim.config import WorldConfig
from homing.sim.scene import layout as scene_layout

ROOT = Path(__file__).resolve().parents[1]
EPISODES = 500
LENGTHS = (40, 25)  # an early, long episode and a late, short one that reaches home


@pytest.fixture(scope="module")
def arena() -> dict:
    world = WorldConfig.model_validate(read_params(ROOT / "params.yaml")["world"])
    return {
        **scene_layout(world),
        "stored_views": synthetic.ARENA_LAYOUT["stored_views"],
        "thresholds": synthetic.ARENA_LAYOUT["thresholds"],
    }


def write_run(root: Path, arena: dict, lengths=LENGTHS, images: bool = True) -> list[Path]:
    meta = RunMeta(params={"train": {"episodes": EPISODES}}, seed=0, arena=arena)
    recorder = RunRecorder(root, meta)
    paths = []
    for k, n in enumerate(lengths):
        steps = list(synthetic.steps(n, height=48, width=64, seed=k))
        if k == len(lengths) - 1:  # the late episode ends at home
            steps[-1] = dataclasses.replace(steps[-1], terminated=True, truncated=False)
        if not images:
            steps = [dataclasses.replace(s, image=None) for s in steps]
        episode = 0 if k == 0 else EPISODES - 1
        with recorder.episode(0, episode) as w:
            for s in steps:
                w.write_step(s)
        paths.append(w.path)
    return paths


@pytest.fixture(scope="module")
def logs(tmp_path_factory, arena) -> list[Path]:
    return write_run(tmp_path_factory.mktemp("logs"), arena)


@pytest.fixture(scope="module")
def gif(tmp_path_factory, logs, arena) -> Path:
    out = tmp_path_factory.mktemp("fig") / "figures" / "learning.gif"
    return learning_animation(logs, arena, out, fps=10, max_frames=20, hold=1.5)


def test_frames_follow_the_common_stride(gif: Path) -> None:
    # 65 steps in about 20 frames: stride 4. Rows 0, 4, ..., 36 and the last, 39 (11 frames);
    # then 0, 4, ..., 24 (7 frames; 24 is the last).
    frames = iio.imread(gif, index=None)
    assert frames.shape == (18, 360, 760, 3)
    durations = [iio.immeta(gif, index=i)["duration"] for i in range(len(frames))]
    held = {i for i, d in enumerate(durations) if d == 1500}
    assert held == {10, 17}
    assert all(d == 100 for i, d in enumerate(durations) if i not in held)


def test_frame_size_is_asked_for(tmp_path: Path, logs, arena) -> None:
    out = learning_animation(logs[1:], arena, tmp_path / "a.gif", max_frames=3, size=(380, 180))
    frames = iio.imread(out, index=None)
    assert frames.shape == (4, 180, 380, 3)  # rows 0, 9, 18 and the last, 24


def test_same_logs_same_bytes(tmp_path: Path, gif: Path, logs, arena) -> None:
    again = learning_animation(logs, arena, tmp_path / "again.gif", fps=10, max_frames=20, hold=1.5)
    assert again.read_bytes() == gif.read_bytes()


def test_camera_panel_shows_the_logged_view(gif: Path, logs) -> None:
    frames = iio.imread(gif, index=None)
    left, top, w, h = animation.CAMERA_BOX
    views = [read_episode(p, images=True).images for p in logs]  # two different panoramas
    inner = np.s_[top + 4 : top + h - 4, left + 4 : left + w - 4]  # no border pixels

    def logged(episode: int, row: int) -> np.ndarray:  # the logged view upscaled to the panel
        v = views[episode][row]
        ys = ((np.arange(top + 4, top + h - 4) - top + 0.5) * v.shape[0] / h).astype(int)
        xs = ((np.arange(left + 4, left + w - 4) - left + 0.5) * v.shape[1] / w).astype(int)
        return v[ys][:, xs].astype(float)

    for frame, episode, row in ((0, 0, 0), (5, 0, 20), (11, 1, 0), (17, 1, 24)):
        panel = frames[frame][inner].astype(float)
        own = np.abs(panel - logged(episode, row)).mean()
        other = np.abs(panel - logged(1 - episode, row)).mean()
        assert own < 12 < other


def test_captions_count_steps_and_tell_the_outcome(logs) -> None:
    early, late = load_clip(logs[0]), load_clip(logs[1])
    assert early.poses.shape == (41, 3) and late.steps == 25
    assert animation.caption(early, 36).startswith("episode 1 of 500: step 37, min JDM-bar ")
    assert f"{early.jdm_min[36]:.3f}" in animation.caption(early, 36)
    assert "did not reach home after 40 steps" in animation.caption(early, 39)
    assert animation.caption(late, 24).startswith("episode 500 of 500: reached home after 25 steps")


def test_frame_rows_always_end_on_the_last_step() -> None:
    np.testing.assert_array_equal(animation.frame_rows(10, 4), [0, 4, 8, 9])
    np.testing.assert_array_equal(animation.frame_rows(9, 4), [0, 4, 8])
    np.testing.assert_array_equal(animation.frame_rows(3, 1), [0, 1, 2])
    assert animation.stride_for([300, 80], 64) == 6
    assert animation.stride_for([10], 64) == 1


def test_a_log_without_images_is_one_clear_error(tmp_path: Path, gif: Path, arena) -> None:
    paths = write_run(tmp_path, arena, lengths=(5,), images=False)
    with pytest.raises(HomingError, match=r"episode_0000\.mcap: no camera images"):
        learning_animation(paths, arena, tmp_path / "x.gif")
    assert not (tmp_path / "x.gif").exists()
    earlier = gif.read_bytes()  # and an earlier GIF stays as it was
    with pytest.raises(HomingError, match="no camera images"):
        learning_animation(paths, arena, gif)
    assert gif.read_bytes() == earlier
    with pytest.raises(HomingError, match="no episode logs"):
        learning_animation([], arena, tmp_path / "x.gif")
