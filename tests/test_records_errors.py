"""Bad input gives one clear RecordError (API) or one stderr line and exit code 2 (CLI)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from homing.records import (
    EpisodeWriter,
    RecordError,
    RunMeta,
    RunRecorder,
    find_episode,
    read_episode,
    read_meta,
    synthetic,
)

# The installed console script when there is one (it is what users run), else the module.
_SCRIPT = Path(sys.executable).with_name("homing")
HOMING = [str(_SCRIPT)] if _SCRIPT.exists() else [sys.executable, "-m", "homing.cli"]


@pytest.fixture(scope="module")
def run_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("run")
    rec = RunRecorder(root, RunMeta(params={}, seed=0, arena=synthetic.ARENA_LAYOUT))
    steps = list(synthetic.steps(200, height=24, width=32))  # 200: several zstd chunks
    for episode in (0, 1, 2, 7):
        with rec.episode(3, episode) as w:
            for s in steps if episode == 0 else steps[:5]:
                w.write_step(s)
    return root


@pytest.fixture()
def torn_file(run_root: Path, tmp_path: Path) -> Path:
    data = (run_root / "trial_03" / "episode_0000.mcap").read_bytes()
    torn = tmp_path / "torn.mcap"
    torn.write_bytes(data[: len(data) // 2])
    return torn


def homing(*args: str | Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "DISPLAY": "", "WAYLAND_DISPLAY": ""}
    return subprocess.run(
        [*HOMING, *map(str, args)], capture_output=True, text=True, timeout=60, env=env
    )


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(RecordError, match="no such file"):
        read_episode(tmp_path / "nope.mcap")


def test_not_mcap(tmp_path: Path) -> None:
    bad = tmp_path / "notes.mcap"
    bad.write_text("hello, not a log\n")
    with pytest.raises(RecordError, match="not an MCAP file"):
        read_episode(bad)


def test_torn_file(torn_file: Path) -> None:
    with pytest.raises(RecordError, match="torn MCAP file"):
        read_episode(torn_file)
    ep = read_episode(torn_file, recover=True)  # stops at the torn tail
    assert ep.recovered and 0 < len(ep) < 200


def test_missing_episode_lists_the_existing_ones(run_root: Path) -> None:
    with pytest.raises(RecordError, match=r"no episode 4 in trial 3; episodes present: 0-2, 7"):
        find_episode(run_root, 3, 4)
    with pytest.raises(RecordError, match=r"no trial 1; trials present: 3"):
        find_episode(run_root, 1, 0)


@pytest.mark.parametrize(
    "case, expected",
    [
        ("missing", "no such file or directory"),
        ("not_mcap", "not an MCAP file"),
        ("torn", "torn MCAP file"),
        ("no_episode", "no episode 9 in trial 3; episodes present: 0-2, 7"),
        ("no_display", "no display"),
    ],
)
def test_cli_prints_one_line_and_exits_2(
    case: str, expected: str, run_root: Path, torn_file: Path, tmp_path: Path
) -> None:
    not_mcap = tmp_path / "x.mcap"
    not_mcap.write_bytes(b"\x00" * 64)
    args = {
        "missing": [tmp_path / "nope.mcap", "--save", tmp_path / "o.rrd"],
        "not_mcap": [not_mcap, "--save", tmp_path / "o.rrd"],
        "torn": [torn_file, "--save", tmp_path / "o.rrd"],
        "no_episode": [run_root, "--trial", "3", "--episode", "9", "--save", tmp_path / "o.rrd"],
        "no_display": [run_root],
    }[case]
    proc = homing("replay", *args)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert lines[0].startswith("homing replay: error: ") and expected in lines[0]


def test_cli_recover_reads_a_torn_file(torn_file: Path, tmp_path: Path) -> None:
    proc = homing("replay", torn_file, "--recover", "--save", tmp_path / "t.rrd")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "t.rrd").stat().st_size > 0


# -- damage that the fuzz tests meet by chance, each made on purpose --------------------------


def test_a_changed_byte_in_the_metadata_is_refused(run_root: Path, tmp_path: Path) -> None:
    data = (run_root / "trial_03" / "episode_0000.mcap").read_bytes()
    at = data.index(b'"arena"')  # in the homing.arena record, outside every chunk
    bad = tmp_path / "meta.mcap"
    bad.write_bytes(data[:at] + b"'" + data[at + 1 :])
    with pytest.raises(RecordError, match=r"damaged MCAP file \(its '[a-z.]+' metadata fails"):
        read_episode(bad)
    with pytest.raises(RecordError, match="damaged MCAP file"):
        read_meta(bad)


def test_swapped_chunks_are_refused_and_recovered_in_order(run_root: Path, tmp_path: Path) -> None:
    from homing.records import damage

    src = run_root / "trial_03" / "episode_0000.mcap"
    data = src.read_bytes()
    spans = damage.chunk_spans(data)
    assert len(spans) >= 3
    bad = tmp_path / "swapped.mcap"
    bad.write_bytes(damage.swap(data, spans[1], spans[2]))  # each chunk still passes its CRC
    with pytest.raises(RecordError, match=r"its data section fails its checksum"):
        read_episode(bad)
    ep = read_episode(bad, recover=True)
    assert ep.recovered and len(ep) == 200
    np.testing.assert_array_equal(ep.step, np.arange(200))
    # Torn after the swap: the chunk that belongs in the middle is lost, so recovery stops
    # at the gap instead of returning steps around a hole.
    cut = spans[2][0] + spans[1][1]  # the end of the moved-up later chunk
    bad.write_bytes(damage.swap(data, spans[1], spans[2])[:cut])
    ep = read_episode(bad, recover=True)
    np.testing.assert_array_equal(ep.step, np.arange(len(ep)))
    assert len(ep) < 200


def test_a_log_of_another_schema_version_says_which(
    run_root: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import homing.records.meta as meta

    monkeypatch.setattr(meta, "SCHEMA_VERSION", "9")
    path = tmp_path / "v9.mcap"
    with EpisodeWriter(path, RunMeta(params={}, seed=0), trial=0, episode=0) as w:
        w.write_step(next(synthetic.steps(1, height=24, width=32)))
    with pytest.raises(
        RecordError, match=r"log schema version '9', but this homing reads versions 1, 2"
    ):
        read_episode(path)
    proc = homing("replay", path, "--save", tmp_path / "o.rrd")
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "re-run the stage that wrote it" in proc.stderr


def test_a_version_1_log_without_metadata_seals_is_still_read(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import homing.records.meta as meta
    import homing.records.writer as writer

    monkeypatch.setattr(meta, "SCHEMA_VERSION", "1")
    monkeypatch.setattr(writer, "seal", dict)  # as version 1 wrote them: no crc32 key
    path = tmp_path / "v1.mcap"
    with EpisodeWriter(path, RunMeta(params={"a": 1}, seed=4), trial=0, episode=0) as w:
        for s in synthetic.steps(3, height=24, width=32):
            w.write_step(s)
    monkeypatch.undo()
    ep = read_episode(path)
    assert len(ep) == 3 and ep.meta.seed == 4 and ep.meta.params == {"a": 1}
    assert read_meta(path).complete


def test_a_topic_with_another_message_type_is_refused(tmp_path: Path) -> None:
    """An MCAP whose /step carries foxglove poses: CRCs pass, the type does not."""
    from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
    from mcap.writer import Writer
    from mcap_protobuf.schema import register_schema

    from homing.records.meta import seal

    path = tmp_path / "other.mcap"
    run = RunMeta(params={}, seed=0).run_record(0, 0)
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        w.add_metadata("homing.run", seal(run))
        ch = w.register_channel("/step", "protobuf", register_schema(w, PoseInFrame))
        w.add_message(ch, 0, PoseInFrame(frame_id="world").SerializeToString(), 0)
        w.finish()
    with pytest.raises(RecordError, match=r"topic /step carries 'foxglove.PoseInFrame'"):
        read_episode(path)


def test_a_failed_save_leaves_an_existing_recording_as_it_was(
    run_root: Path, torn_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "good.rrd"
    out.write_bytes(b"an earlier, good recording")
    proc = homing("replay", torn_file, "--save", out)
    assert proc.returncode == 2
    assert out.read_bytes() == b"an earlier, good recording"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.rrd", "torn.mcap"]
