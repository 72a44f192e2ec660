"""Damaged episode logs, property-based (Hypothesis): real MCAP files the project's writer
wrote, damaged the ways disks, copies and killed writers damage them.

For every damaged copy: the reader refuses it with one RecordError line that names the file
and what to do (never another exception), ``recover=True`` returns either that line or the
steps before the damage exactly as written, and ``homing replay FILE --save OUT.rrd`` exits
2 with one stderr line, leaving an existing OUT.rrd and the damaged file as they were.
benchmarks/fuzz_logs.py runs the same checks on a larger campaign, each read under a timeout.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import random
import subprocess
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from homing.cli import main
from homing.records import (
    Episode,
    EpisodeWriter,
    RecordError,
    RunMeta,
    read_episode,
    read_meta,
    synthetic,
)
from homing.records import damage as dmg
from homing.records.writer import StepRecord
from homing.vision import histograms, jdm_to_views, rbf_features

FIXES = ("--recover", "re-run the stage that wrote it")
COUNTS: Counter[str] = Counter()
"""Damaged files tried, per check; reported at the end of the module."""
REFUSALS: Counter[str] = Counter()
"""What the reader said of them (the words before the details)."""

_SCRIPT = Path(sys.executable).with_name("homing")
HOMING = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "homing.cli"]


def fuzz_settings(n: int) -> settings:
    # derandomize: CI tries the same cases every run; no database: nothing left in the tree;
    # deadline=None: a case's time is no assertion here (the benchmark times each read out).
    return settings(
        max_examples=n,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


@dataclass(frozen=True)
class Log:
    path: Path
    data: bytes
    episode: Episode  # as written, with JPEG bytes
    spans: list[tuple[int, int]]  # the chunk records


def write_log(path: Path, steps: list[StepRecord], arena: dict | None) -> Log:
    meta = RunMeta(params={"train": {"alpha0": 0.05}, "seed": 3}, seed=3, arena=arena)
    # 32 KiB chunks (a quarter of the default): more chunk boundaries in a small file.
    with EpisodeWriter(path, meta, trial=1, episode=4, chunk_size=32 * 1024) as w:
        for s in steps:
            w.write_step(s)
    data = path.read_bytes()
    return Log(path, data, read_episode(path, jpeg=True), dmg.chunk_spans(data))


class _Summary:
    """A pytest plugin, registered by this module, that prints the counts in the summary."""

    def pytest_terminal_summary(self, terminalreporter) -> None:
        if COUNTS:
            tried = ", ".join(f"{k} {v}" for k, v in sorted(COUNTS.items()))
            said = "; ".join(f"{v}x {k}" for k, v in REFUSALS.most_common())
            terminalreporter.write_line(f"fuzz: damaged logs tried: {tried}. Refusals: {said}")


@pytest.fixture(scope="module", autouse=True)
def report(request: pytest.FixtureRequest) -> None:
    name = "homing-fuzz-summary"
    if not request.config.pluginmanager.has_plugin(name):
        request.config.pluginmanager.register(_Summary(), name)


@pytest.fixture(scope="module")
def log(tmp_path_factory: pytest.TempPathFactory) -> Log:
    """90 steps of 24×32 frames: a few chunks, small enough to read hundreds of times."""
    steps = list(synthetic.steps(90, height=24, width=32, seed=5))
    out = write_log(
        tmp_path_factory.mktemp("log") / "episode_0004.mcap", steps, synthetic.ARENA_LAYOUT
    )
    assert len(out.spans) >= 3  # swapping chunks needs several
    return out


# -- damage as Hypothesis draws --------------------------------------------------------------


@st.composite
def damaged(draw: st.DrawFn, log: Log) -> tuple[str, bytes]:
    """One or two damages in a row, each of any kind; never a no-op.

    Hypothesis picks the kinds, counts and sizes; offsets come from a Random seeded by one draw, so
    they spread over the file as a failing disk's do (Hypothesis' own integers favour the
    ends, and the first 8 bytes would take most of the flips).
    """
    data, kinds = log.data, []
    rnd = random.Random(draw(st.integers(0, 2**32 - 1)))
    for _ in range(draw(st.integers(1, 2))):
        kind = draw(st.sampled_from(dmg.KINDS))
        n = len(data)
        if n < 2:
            break
        if kind == "flip":
            k = draw(st.integers(1, 20))
            masks = draw(st.lists(st.integers(1, 255), min_size=k, max_size=k))
            data = dmg.flip(data, [rnd.randrange(n) for _ in range(k)], masks)
        elif kind == "truncate":
            data = dmg.truncate(data, rnd.randrange(n))
        elif kind == "zero":
            size = draw(st.sampled_from([dmg.BLOCK, 512, 8, 1]))
            data = dmg.zero(data, rnd.randrange(n), size)
        elif kind == "insert":
            extra = draw(st.binary(min_size=1, max_size=64))
            data = dmg.insert(data, rnd.randrange(n + 1), extra)
        elif kind == "delete":
            data = dmg.delete(data, rnd.randrange(n), draw(st.integers(1, 64)))
        elif kind == "swap_chunks" and data == log.data:  # spans are the intact file's
            i, j = rnd.sample(range(len(log.spans)), 2)
            data = dmg.swap(data, log.spans[i], log.spans[j])
        else:
            size = draw(st.integers(1, min(dmg.BLOCK, n // 2)))
            a = rnd.randrange(n - 2 * size + 1)
            b = rnd.randrange(a + size, n - size + 1)
            data = dmg.swap(data, (a, size), (b, size))
            kind = "swap_blocks"
        kinds.append(kind)
    if data == log.data:  # e.g. two swapped blocks that were equal: nothing to refuse
        data = dmg.flip(data, [len(data) // 2], [0xFF])
        kinds.append("flip")
    return "+".join(kinds), data


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def assert_one_line(message: str, path: Path) -> None:
    assert "\n" not in message and "Traceback" not in message, message
    assert str(path) in message, message
    assert any(fix in message for fix in FIXES), message


def assert_prefix(ep: Episode, ref: Episode) -> None:
    """What recovery returns is the first steps exactly as written, never other values."""
    t = len(ep)
    assert ep.recovered and t <= len(ref)
    assert (ep.meta.trial, ep.meta.episode, ep.meta.seed) == (ref.meta.trial, ref.meta.episode, 3)
    assert ep.meta.params == ref.meta.params and ep.meta.actions == ref.meta.actions
    assert ep.meta.arena in (ref.meta.arena, None)  # its record may lie past the damage
    if not t:
        return
    for name in ("step", "action", "q", "jdm", "jdm_mean", "pose", "phi", "epsilon", "terminated"):
        np.testing.assert_array_equal(getattr(ep, name), getattr(ref, name)[:t], err_msg=name)
    for part, col in ep.reward.items():
        np.testing.assert_array_equal(col, ref.reward[part][:t], err_msg=part)
    assert (ep.jpeg or []) == ref.jpeg[:t]


def check_reader(path: Path, data: bytes, ref: Episode) -> str:
    """The reader's contract on one damaged file; returns the refusal's first words."""
    path.write_bytes(data)
    before = digest(path)
    with pytest.raises(RecordError) as refused:
        read_episode(path, jpeg=True)
    assert_one_line(str(refused.value), path)
    with pytest.raises(RecordError) as meta_refused:
        read_meta(path)
    assert_one_line(str(meta_refused.value), path)
    try:
        ep = read_episode(path, jpeg=True, recover=True)
    except RecordError as err:
        assert_one_line(str(err), path)
    else:
        assert_prefix(ep, ref)
    assert digest(path) == before  # reading never writes
    return str(refused.value)[len(str(path)) + 2 :].split(" (")[0].split(";")[0]


@given(data=st.data())
@fuzz_settings(350)
def reader_property(log: Log, base: Path, data: st.DataObject) -> None:
    _, bad = data.draw(damaged(log), label="damage")
    REFUSALS[check_reader(base / "episode_0004.mcap", bad, log.episode)] += 1
    COUNTS["reader"] += 1


def test_every_damaged_log_is_refused_in_one_line(log: Log, tmp_path: Path) -> None:
    before = COUNTS["reader"]
    reader_property(log=log, base=tmp_path)
    assert COUNTS["reader"] - before == 350


@pytest.fixture(scope="module")
def existing_rrd(log: Log, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A good OUT.rrd from the intact log, which no failed replay may touch."""
    out = tmp_path_factory.mktemp("rrd") / "out.rrd"
    assert main(["replay", str(log.path), "--save", str(out)]) == 0
    return out


def replay_in_process(*args: str) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(["replay", *args])
    return code, err.getvalue()


@given(data=st.data())
@fuzz_settings(150)
def replay_property(log: Log, out: Path, base: Path, data: st.DataObject) -> None:
    _, bad = data.draw(damaged(log), label="damage")
    path = base / "episode_0004.mcap"
    path.write_bytes(bad)
    before, out_before = digest(path), digest(out)
    code, err = replay_in_process(str(path), "--save", str(out))
    assert code == 2, err
    (line,) = err.strip().splitlines()
    assert line.startswith("homing replay: error: ")
    assert_one_line(line, path)
    assert digest(path) == before and digest(out) == out_before
    assert sorted(p.name for p in out.parent.iterdir()) == [out.name]  # no temporary left
    COUNTS["cli"] += 1


def test_replay_of_a_damaged_log_is_one_line_and_exit_2(
    log: Log, existing_rrd: Path, tmp_path: Path
) -> None:
    before = COUNTS["cli"]
    replay_property(log=log, out=existing_rrd, base=tmp_path)
    assert COUNTS["cli"] - before == 150


# Flipped bytes, a cut, a zeroed block and reordered chunks through the installed command: exit
# code 2 and one stderr line (Rerun's native logging, which writes to fd 2, included).
@pytest.mark.parametrize("kind", ["flip", "truncate", "zero", "swap_chunks"])
def test_command_line_exit_2_and_one_stderr_line(log: Log, existing_rrd: Path, kind: str) -> None:
    rng = np.random.default_rng(list(dmg.KINDS).index(kind))
    _, bad = dmg.random_damage(rng, log.data, kind)
    path = existing_rrd.parent.parent / f"cmd_{kind}.mcap"
    path.write_bytes(bad)
    out_before = digest(existing_rrd)
    env = {**os.environ, "DISPLAY": "", "WAYLAND_DISPLAY": ""}
    proc = subprocess.run(
        [*HOMING, "replay", str(path), "--save", str(existing_rrd)],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("homing replay: error: "), proc.stderr
    assert_one_line(lines[0], path)
    assert digest(existing_rrd) == out_before
    path.unlink()


# -- one episode of real SAPIEN frames -------------------------------------------------------


@pytest.fixture(scope="module")
def rendered_log(env, tmp_path_factory: pytest.TempPathFactory) -> Log:
    """Frames rendered in the arena along a short path; φ and JDM from homing.vision."""
    env.reset(seed=0)
    cfg = env.cfg
    start = cfg.start
    stored = np.stack(
        [histograms(env.place(start.x, start.y, start.yaw + d), 3) for d in (-0.3, 0.0, 0.3)]
    )
    steps = []
    for t in range(40):
        yaw = start.yaw + 0.05 * t
        img = env.place(start.x, start.y, yaw)
        hist = histograms(img, 3)
        jdm = jdm_to_views(hist, stored)
        steps.append(
            StepRecord(
                step=t,
                image=img,
                phi=rbf_features(hist[None] - stored, synthetic.SIGMA).ravel(),
                action=t % 3,
                reward={
                    "cost": -1.0,
                    "delta_jdm": 0.0,
                    "position": 0.0,
                    "punishment": 0.0,
                    "total": -1.0,
                },
                jdm=jdm,
                q=np.full(3, -1.0 + t / 100),
                epsilon=0.5,
                alpha=0.05,
                exploratory=t % 2 == 0,
                pose=(start.x, start.y, yaw),
                truncated=t == 39,
            )
        )
    frames = np.stack([s.image for s in steps]).astype(float)
    assert frames.std(axis=(1, 2, 3)).min() > 5  # real pictures, not a blank render
    assert np.abs(np.diff(frames, axis=0)).mean() > 1  # and the view turns
    return write_log(tmp_path_factory.mktemp("rendered") / "episode_0004.mcap", steps, None)


@given(data=st.data())
@fuzz_settings(60)
def rendered_property(log: Log, base: Path, data: st.DataObject) -> None:
    _, bad = data.draw(damaged(log), label="damage")
    REFUSALS[check_reader(base / "episode_0004.mcap", bad, log.episode)] += 1
    COUNTS["rendered"] += 1


@pytest.mark.slow
def test_a_damaged_rendered_episode_is_refused_in_one_line(
    rendered_log: Log, tmp_path: Path
) -> None:
    before = COUNTS["rendered"]
    rendered_property(log=rendered_log, base=tmp_path)
    assert COUNTS["rendered"] - before == 60
