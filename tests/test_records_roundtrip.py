"""Write real MCAP episode files and read them back: every field, metadata, layout."""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.metadata
import json
from pathlib import Path

import numpy as np
import pytest

from homing.records import (
    REWARD_PARTS,
    EpisodeWriter,
    RecordError,
    RunMeta,
    RunRecorder,
    episode_path,
    iter_episodes,
    list_episodes,
    read_episode,
    read_meta,
    synthetic,
    trials,
)
from homing.vision.reward import RewardParts

PARAMS = {"train": {"alpha0": 0.05, "lambda": 0.8, "episodes": 500}, "seed": 7}
META = RunMeta(params=PARAMS, seed=7, arena=synthetic.ARENA_LAYOUT)


def small_steps(n: int = 40, seed: int = 0) -> list:
    return list(synthetic.steps(n, height=24, width=32, seed=seed))


def write(path: Path, steps: list, **opts) -> Path:
    with EpisodeWriter(path, META, trial=2, episode=5, **opts) as w:
        for s in steps:
            w.write_step(s)
    return path


@pytest.mark.parametrize("phi_dtype, atol", [("float32", 0.0), ("float16", 2.0**-12)])
def test_every_field_reads_back(tmp_path: Path, phi_dtype: str, atol: float) -> None:
    steps = small_steps()
    ep = read_episode(write(tmp_path / "e.mcap", steps, phi_dtype=phi_dtype), images=True)

    assert len(ep) == len(steps)
    np.testing.assert_array_equal(ep.step, [s.step for s in steps])
    np.testing.assert_array_equal(ep.action, [s.action for s in steps])
    assert ep.action_names == [synthetic_name(s.action) for s in steps]
    for part in REWARD_PARTS:
        np.testing.assert_array_equal(ep.reward[part], [getattr(s.reward, part) for s in steps])
    np.testing.assert_array_equal(ep.jdm, np.stack([s.jdm for s in steps]))
    assert ep.jdm.shape == (len(steps), 3, 3)
    np.testing.assert_array_equal(ep.jdm_mean, np.stack([s.jdm_mean for s in steps]))
    np.testing.assert_array_equal(ep.q, np.stack([s.q for s in steps]))
    np.testing.assert_array_equal(ep.pose, np.array([s.pose for s in steps]))
    for name in ("epsilon", "alpha", "exploratory", "terminated", "truncated"):
        np.testing.assert_array_equal(getattr(ep, name), [getattr(s, name) for s in steps])
    assert ep.truncated[-1] and not ep.truncated[:-1].any()

    phi = np.stack([s.phi for s in steps])
    assert ep.phi.dtype == np.float32 and ep.phi.shape == phi.shape == (len(steps), 774)
    if atol == 0.0:
        np.testing.assert_array_equal(ep.phi, phi.astype(np.float32))
    else:  # φ in (0, 1]: float16 keeps 11 significant bits, so half a ulp below 1
        np.testing.assert_allclose(ep.phi, phi, rtol=0, atol=atol)

    originals = np.stack([s.image for s in steps])
    assert ep.images is not None and ep.images.shape == originals.shape == (len(steps), 24, 32, 3)
    # JPEG is lossy, but each frame keeps its colours, in RGB order (a swap would show here).
    got, want = ep.images.mean(axis=(1, 2)), originals.mean(axis=(1, 2))
    assert np.abs(got - want).max() < 4 < np.abs(got[:, ::-1] - want).max()


def synthetic_name(a: int) -> str:
    return ("Left_Forward", "Right_Forward", "Go_Forward")[a]


def test_images_are_not_decoded_unless_asked(tmp_path: Path) -> None:
    ep = read_episode(write(tmp_path / "e.mcap", small_steps(5)))
    assert ep.images is None and ep.jpeg is None
    ep = read_episode(tmp_path / "e.mcap", jpeg=True)
    assert ep.images is None and ep.jpeg is not None and ep.jpeg[0][:2] == b"\xff\xd8"


def test_metadata_says_what_produced_the_log(tmp_path: Path) -> None:
    path = write(tmp_path / "e.mcap", small_steps(10))
    for meta in (read_meta(path), read_episode(path).meta):
        assert meta.params == PARAMS
        canonical = json.dumps(PARAMS, sort_keys=True, separators=(",", ":"))
        assert meta.params_sha256 == hashlib.sha256(canonical.encode()).hexdigest()
        assert meta.seed == 7
        assert meta.version == importlib.metadata.version("homing")
        assert meta.arena == synthetic.ARENA_LAYOUT
        assert (meta.trial, meta.episode) == (2, 5)
        assert meta.complete and meta.steps == 10 and meta.truncated and not meta.terminated
        assert meta.episode_return == pytest.approx(read_episode(path).episode_return)


def test_keyword_steps_and_reward_objects(tmp_path: Path) -> None:
    @dataclasses.dataclass
    class Parts:  # e.g. homing.vision's RewardParts: any object with the part attributes
        cost: float = -1.0
        delta_jdm: float = 0.25
        position: float = 0.5
        punishment: float = 0.0
        total: float = -0.25

    path = tmp_path / "kw.mcap"
    with EpisodeWriter(path, RunMeta(params={}, seed=0), trial=0, episode=0) as w:
        common = dict(phi=np.ones(6), jdm=np.ones((2, 3)), q=np.zeros(3), epsilon=0.1, alpha=0.2)
        w.write_step(step=0, action=2, reward=Parts(), exploratory=True, pose=(1, 2, 3), **common)
        w.write_step(step=1, action=0, reward=RewardParts(-1, 0, 0, -5, -6), exploratory=False,
                     pose=(1, 2, 3.5), terminated=True, **common)  # fmt: skip
    ep = read_episode(path)
    assert ep.action_names == ["Go_Forward", "Left_Forward"]
    np.testing.assert_array_equal(ep.reward["delta_jdm"], [0.25, 0.0])
    np.testing.assert_array_equal(ep.reward["punishment"], [0.0, -5.0])
    np.testing.assert_array_equal(ep.jdm_mean, np.ones((2, 2)))  # computed from jdm (eq. 10)
    assert ep.phi.shape == (2, 6) and ep.meta.arena is None and ep.meta.terminated


def test_exception_in_with_block_keeps_a_marked_part_file(tmp_path: Path) -> None:
    path = episode_path(tmp_path, 0, 3)
    with pytest.raises(ZeroDivisionError):
        with EpisodeWriter(path, META, trial=0, episode=3) as w:
            for s in small_steps(4):
                w.write_step(s)
            1 / 0  # noqa: B018
    part = path.with_name(path.name + ".part")
    assert not path.exists() and part.exists()
    ep = read_episode(part)  # finished properly, so readable without recovery
    assert len(ep) == 4 and not ep.meta.complete and "ZeroDivisionError" in ep.meta.reason
    (ref,) = list_episodes(tmp_path)
    assert not ref.finished
    assert list(iter_episodes(tmp_path)) == []
    assert [len(e) for e in iter_episodes(tmp_path, include_partial=True)] == [4]


def test_inconsistent_shapes_are_refused(tmp_path: Path) -> None:
    a, b = small_steps(2)
    b = dataclasses.replace(b, phi=b.phi[:10])
    with pytest.raises(RecordError, match="differ from the first step"):
        with EpisodeWriter(tmp_path / "e.mcap", META, trial=0, episode=0) as w:
            w.write_step(a)
            w.write_step(b)


def test_existing_file_is_not_overwritten_by_default(tmp_path: Path) -> None:
    path = write(tmp_path / "e.mcap", small_steps(2))
    with pytest.raises(RecordError, match="already exists"):
        EpisodeWriter(path, META, trial=0, episode=0)


def test_run_layout_one_file_per_episode(tmp_path: Path) -> None:
    rec = RunRecorder(tmp_path, META)
    for trial in (0, 1):
        for episode in (0, 1, 2):
            with rec.episode(trial, episode) as w:
                for s in small_steps(3, seed=episode):
                    w.write_step(s)
    assert (tmp_path / "trial_01" / "episode_0002.mcap").is_file()
    assert trials(tmp_path) == [0, 1]
    refs = list_episodes(tmp_path, trial=1)
    assert [(r.trial, r.episode) for r in refs] == [(1, 0), (1, 1), (1, 2)]
    eps = list(iter_episodes(tmp_path))
    assert [(e.meta.trial, e.meta.episode) for e in eps] == [
        (t, e) for t in (0, 1) for e in (0, 1, 2)
    ]
    assert all(len(e) == 3 for e in eps)


def test_log_time_is_simulated_so_a_rerun_writes_the_same_bytes(tmp_path: Path) -> None:
    """Same steps, same file: log_time is step × step_period, and no wall-clock metadata."""
    from mcap.reader import make_reader

    meta = dataclasses.replace(META, step_period=0.5)
    steps = small_steps(12)
    paths = []
    for name in ("a", "b"):
        with EpisodeWriter(tmp_path / f"{name}.mcap", meta, trial=2, episode=5) as w:
            for s in steps:
                w.write_step(s)
        paths.append(tmp_path / f"{name}.mcap")
    a, b = (p.read_bytes() for p in paths)
    assert a == b
    with open(paths[0], "rb") as f:
        times = {
            (m.sequence, m.log_time, m.publish_time) for _, _, m in make_reader(f).iter_messages()
        }
    assert times == {(s.step, s.step * 500_000_000, s.step * 500_000_000) for s in steps}
    assert read_meta(paths[0]).step_period == 0.5


def test_a_step_period_that_is_not_positive_is_refused(tmp_path: Path) -> None:
    with pytest.raises(RecordError, match="step_period"):
        EpisodeWriter(
            tmp_path / "z.mcap", dataclasses.replace(META, step_period=0.0), trial=0, episode=0
        )
    assert not list(tmp_path.iterdir())  # nothing left behind
