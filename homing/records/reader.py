"""Read episode logs back as numpy columns, for analysis and replay.

Every read is one linear pass over the file's records (the chunks interleave all topics,
so a seeking reader would decompress the same bytes). That one code path also serves
``recover=True``: on a torn file it stops at the first record it cannot read.
"""

from __future__ import annotations

import re
import struct
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import cv2
import numpy as np
import zstandard
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from google.protobuf.message import DecodeError
from mcap.data_stream import ReadDataStream
from mcap.exceptions import EndOfFile, InvalidMagic, McapError, RecordLengthLimitExceeded
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, DataEnd, Footer, Message, Metadata, Schema
from mcap.stream_reader import CRCValidationError, StreamReader

from homing.records.errors import RecordError
from homing.records.meta import EpisodeMeta, decode_meta, seal_holds, seal_required
from homing.records.schema import META_RUN, PHI_DTYPES, REWARD_PARTS, TOPIC_IMAGE, TOPIC_STEP, Step

MAGIC = b"\x89MCAP0\r\n"
_EPISODE_RE = re.compile(r"^episode_(\d+)\.mcap(\.part)?$")
_TRIAL_RE = re.compile(r"^trial_(\d+)$")


@dataclass
class Episode:
    """One episode as columns: row t is the t-th recorded step."""

    meta: EpisodeMeta
    step: np.ndarray  # (T,) int64
    action: np.ndarray  # (T,) int64, index into meta.actions
    reward: dict[str, np.ndarray]  # REWARD_PARTS → (T,) float64
    jdm: np.ndarray  # (T, m, 3) float64
    jdm_mean: np.ndarray  # (T, m) float64
    q: np.ndarray  # (T, |A|) float64
    epsilon: np.ndarray  # (T,) float64
    alpha: np.ndarray  # (T,) float64
    exploratory: np.ndarray  # (T,) bool
    terminated: np.ndarray  # (T,) bool
    truncated: np.ndarray  # (T,) bool
    pose: np.ndarray  # (T, 3) float64: x, y, yaw
    phi: np.ndarray  # (T, n) float32 (exact when stored as float32, else float16 rounding)
    recovered: bool = False
    """True when read with recover=True from a torn file (the tail may be missing)."""
    jpeg: list[bytes] | None = field(default=None, repr=False)
    """JPEG bytes per step (``jpeg=True``), aligned with ``step``."""
    images: np.ndarray | None = field(default=None, repr=False)
    """Decoded RGB frames (T, H, W, 3) uint8 (``images=True``)."""

    def __len__(self) -> int:
        return len(self.step)

    @property
    def action_names(self) -> list[str]:
        return [self.meta.actions[a] for a in self.action]

    @property
    def episode_return(self) -> float:
        return float(self.reward["total"].sum())


@dataclass(frozen=True)
class EpisodeRef:
    """An episode file found under a run root (not yet read)."""

    trial: int
    episode: int
    path: Path

    @property
    def finished(self) -> bool:
        """False for a ``.part`` file: the writer did not close it normally."""
        return not self.path.name.endswith(".part")


# -- opening and scanning ----------------------------------------------------------------

_FIX_DAMAGED = (
    "use --recover (recover=True) to read the steps before the damage, "
    "or re-run the stage that wrote it"
)
_FIX_TORN = "use --recover (recover=True) to read its complete chunks"
_EXPECTED_SCHEMA = {TOPIC_STEP: "homing.Step", TOPIC_IMAGE: "foxglove.CompressedImage"}

# What a parser raises on bytes that are not what the format says: the mcap reader's own
# errors, short reads, bad lengths and UTF-8, zstd frames, protobuf payloads, and lengths
# so large that their buffer cannot be had.
_PARSE_ERRORS = (
    McapError,
    EOFError,
    ValueError,
    struct.error,
    zstandard.ZstdError,
    DecodeError,
    KeyError,
    IndexError,
    OverflowError,
    MemoryError,
)


class _Damage(Exception):
    """A record of the file cannot be trusted: ``what`` says which, ``offset`` where."""

    def __init__(self, what: str, offset: int) -> None:
        super().__init__(what)
        self.what, self.offset = what, offset


def _what(err: BaseException) -> str:
    """The parser's failure in the file's terms (never the parser's own message)."""
    if isinstance(err, CRCValidationError):
        if isinstance(err.record, DataEnd):
            return "its data section fails its checksum"
        return "a chunk fails its checksum"
    if isinstance(err, zstandard.ZstdError):
        return "a compressed chunk cannot be decompressed"
    if isinstance(err, (RecordLengthLimitExceeded, MemoryError, OverflowError)):
        return "a record claims more bytes than the file has"
    if isinstance(err, (EOFError, EndOfFile)):
        return "a record runs past the end of the file"
    if isinstance(err, InvalidMagic):
        return "bad magic bytes after the footer"
    if isinstance(err, DecodeError):
        return "a step message cannot be decoded"
    return "a record cannot be parsed"


def _damaged(path: Path, damage: _Damage, size: int) -> RecordError:
    return RecordError(
        f"{path}: damaged MCAP file ({damage.what}, at byte {damage.offset} of {size}); "
        + _FIX_DAMAGED
    )


def check_file(path: Path, recover: bool = False) -> None:
    """Raise one clear RecordError for a missing, non-MCAP or torn file."""
    if not path.exists():
        raise RecordError(f"{path}: no such file")
    if path.is_dir():
        raise RecordError(f"{path}: is a directory, expected an episode .mcap file")
    size = path.stat().st_size
    with open(path, "rb") as f:
        head = f.read(len(MAGIC))
        if head != MAGIC:
            raise RecordError(
                f"{path}: not an MCAP file (bad magic bytes); if it is an episode log, its "
                "start is damaged: re-run the stage that wrote it"
            )
        f.seek(max(0, size - len(MAGIC)))
        tail = f.read(len(MAGIC))
    if tail != MAGIC and not recover:
        raise RecordError(
            f"{path}: torn MCAP file (no footer: the writer was killed, or the file was cut "
            f"short); {_FIX_TORN}"
        )


@dataclass
class _Scan:
    """What one linear pass found."""

    meta: dict[str, dict[str, str]] = field(default_factory=dict)
    messages: dict[str, list[Message]] = field(default_factory=dict)
    damage: _Damage | None = None
    """The first record that could not be trusted (only with recover=True; else raised)."""
    footer: Footer | None = None


def _scan(path: Path, topics: set[str], recover: bool) -> _Scan:
    """One linear pass over every record, with every CRC the file has checked.

    Without ``recover`` any damage raises one RecordError; with it, the pass stops at the
    first record it cannot trust and keeps what came before (a chunk is kept whole or not
    at all: its CRC covers all its messages).
    """
    size = path.stat().st_size
    out = _Scan(messages={t: [] for t in topics})
    schemas: dict[int, str] = {}
    channels: dict[int, str] = {}
    in_summary = False  # past DataEnd: repeated schemas and channels, checked by the CRC
    with open(path, "rb") as f:
        # No record can be longer than the file: a damaged length fails here, not in malloc.
        reader = StreamReader(f, validate_crcs=True, record_size_limit=size)
        try:
            try:
                for rec in reader.records:
                    if isinstance(rec, Message):
                        topic = channels.get(rec.channel_id)
                        if topic is None:
                            raise _Damage("a message on a channel never defined", f.tell())
                        if topic in out.messages:
                            out.messages[topic].append(rec)
                    elif isinstance(rec, Schema) and not in_summary:
                        schemas[rec.id] = rec.name
                    elif isinstance(rec, Channel) and not in_summary:
                        _check_channel(path, rec, schemas, f.tell())
                        channels[rec.id] = rec.topic
                    elif isinstance(rec, Metadata):
                        required = seal_required(rec.name, rec.metadata, out.meta.get(META_RUN))
                        if rec.name.startswith("homing.") and not seal_holds(
                            rec.metadata, required
                        ):
                            raise _Damage(f"its {rec.name!r} metadata fails its checksum", f.tell())
                        out.meta[rec.name] = rec.metadata
                    elif isinstance(rec, DataEnd):
                        in_summary = True
                    elif isinstance(rec, Footer):
                        out.footer = rec
            except _PARSE_ERRORS as err:
                raise _Damage(_what(err), f.tell()) from None
            if out.footer is not None:
                _check_summary_crc(f, out.footer, size)
        except _Damage as damage:
            if not recover:
                raise _damaged(path, damage, size) from None
            out.damage = damage
    return out


def _check_channel(path: Path, ch: Channel, schemas: dict[int, str], offset: int) -> None:
    """A topic we read must carry the message type we decode (else it is not our log)."""
    want = _EXPECTED_SCHEMA.get(ch.topic)
    if want is None:
        return
    got = schemas.get(ch.schema_id)
    if got is None:
        raise _Damage("a channel names a schema never defined", offset)
    if got != want or ch.message_encoding != "protobuf":
        raise RecordError(
            f"{path}: topic {ch.topic} carries {got!r} ({ch.message_encoding}) messages, "
            f"not {want!r} (protobuf): not an episode log this homing can read; re-run the "
            "stage that wrote it"
        )


def _check_summary_crc(f: BinaryIO, footer: Footer, size: int) -> None:
    """The footer's CRC over the summary section (the mcap reader does not check it)."""
    if not footer.summary_start or not footer.summary_crc:
        return
    # The CRC runs from the summary's start through the footer, up to its own 4 bytes.
    end = size - len(MAGIC) - 4
    if not 0 < footer.summary_start < end:
        raise _Damage("the footer points outside the file", size - len(MAGIC))
    f.seek(footer.summary_start)
    if zlib.crc32(f.read(end - footer.summary_start)) != footer.summary_crc:
        raise _Damage("its summary section fails its checksum", footer.summary_start)


def read_meta(path: str | Path, recover: bool = False) -> EpisodeMeta:
    """The metadata of one episode, from the summary section (fast: no chunk is
    decompressed). Checks the data section's and the summary's CRCs, so a damaged file is
    refused here as ``read_episode`` refuses it."""
    path = Path(path)
    check_file(path, recover)
    if recover:
        return _decode_scanned(path, _scan(path, set(), recover=True))
    size = path.stat().st_size
    try:
        with open(path, "rb") as f:
            try:
                footer = _footer(f, size)
                _check_summary_crc(f, footer, size)
                _check_data_crc(f, footer)
                f.seek(0)
                records = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
            except _PARSE_ERRORS as err:
                raise _Damage(_what(err), f.tell()) from None
    except _Damage as damage:
        raise _damaged(path, damage, size) from None
    return decode_meta(path, records)


def _check_data_crc(f: BinaryIO, footer: Footer) -> None:
    """The DataEnd record's CRC over everything before it (the data section, magic included)."""
    if not footer.summary_start:
        return
    start = footer.summary_start - _DATA_END_LEN  # DataEnd is the data section's last record
    if start < len(MAGIC):
        raise _Damage("the footer points outside the file", footer.summary_start)
    f.seek(start)
    stream = ReadDataStream(f)
    if stream.read1() != Opcode.DATA_END or stream.read8() != _DATA_END_LEN - 9:
        raise _Damage("no data end record where the footer says", start)
    expected = DataEnd.read(stream).data_section_crc
    if not expected:
        return  # written without a data CRC (before the writer recorded one)
    f.seek(0)
    crc = 0
    for block in iter(lambda: f.read(min(1 << 20, start - f.tell())), b""):
        crc = zlib.crc32(block, crc)
    if crc != expected:
        raise _Damage("its data section fails its checksum", start)


def _decode_scanned(path: Path, scan: _Scan) -> EpisodeMeta:
    if scan.damage is not None and META_RUN not in scan.meta:
        raise RecordError(
            f"{path}: damaged MCAP file ({scan.damage.what}, at byte {scan.damage.offset}) "
            "before its run metadata: nothing to recover; re-run the stage that wrote it"
        )
    return decode_meta(path, scan.meta)


def _footer(f: BinaryIO, size: int) -> Footer:
    """The footer record just before the closing magic."""
    f.seek(size - len(MAGIC) - _FOOTER_LEN)
    stream = ReadDataStream(f)
    if stream.read1() != Opcode.FOOTER or stream.read8() != _FOOTER_LEN - 9:
        raise _Damage("no footer record before the closing magic", size - len(MAGIC))
    return Footer.read(stream)


_DATA_END_LEN = 1 + 8 + 4
"""DataEnd record: opcode, length, data_section_crc."""
_FOOTER_LEN = 1 + 8 + 8 + 8 + 4
"""Footer record: opcode, length, summary_start, summary_offset_start, summary_crc."""


def read_episode(
    path: str | Path, *, images: bool = False, jpeg: bool = False, recover: bool = False
) -> Episode:
    """Read one episode file into columns; JPEGs are decoded only with ``images=True``.

    Any damage raises one RecordError that names the file; with ``recover=True`` the steps
    before the first damaged (or missing) chunk are returned, with ``recovered`` set.
    """
    path = Path(path)
    check_file(path, recover)
    want_img = images or jpeg
    topics = {TOPIC_STEP, TOPIC_IMAGE} if want_img else {TOPIC_STEP}
    scan = _scan(path, topics, recover)
    meta = _decode_scanned(path, scan)
    try:
        steps = [Step.FromString(m.data) for m in scan.messages[TOPIC_STEP]]
        frames_by_seq = {
            m.sequence: CompressedImage.FromString(m.data).data
            for m in scan.messages.get(TOPIC_IMAGE, [])
        }
    except DecodeError:
        # Chunks passed their CRCs, so these bytes are as written: not our message type.
        raise RecordError(
            f"{path}: a message does not decode as its schema says; re-run the stage that wrote it"
        ) from None
    recovered = scan.damage is not None or scan.footer is None  # damage met, or torn
    if recovered:
        steps = _unbroken(steps)
    ep = _columns(meta, steps)
    ep.recovered = recovered
    if want_img:
        frames = [frames_by_seq[s] for s in ep.step if s in frames_by_seq]
        if frames and len(frames) != len(ep):
            raise RecordError(f"{path}: {len(ep) - len(frames)} steps have no camera image")
        ep.jpeg = frames if jpeg and frames else None
        if images:
            ep.images = np.stack([decode_jpeg(b, path) for b in frames]) if frames else None
    return ep


def decode_jpeg(data: bytes, path: Path | None = None) -> np.ndarray:
    """JPEG bytes → RGB uint8 (H, W, 3)."""
    bgr = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if bgr is None:
        where = f"{path}: " if path is not None else ""
        raise RecordError(f"{where}a camera image is not a valid JPEG")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _unbroken(steps: list) -> list:
    """The steps up to the first one missing. Chunks out of order each pass their CRC, and a
    tear can then take a middle chunk: what follows the gap is not "the steps before the
    damage"."""
    steps = sorted(steps, key=lambda s: s.step)
    for i, s in enumerate(steps):
        if s.step != steps[0].step + i:
            return steps[:i]
    return steps


def _check_steps(meta: EpisodeMeta, steps: list) -> None:
    """Steps that passed every CRC can still be other than this reader expects."""

    def bad(what: str) -> RecordError:
        return RecordError(f"{meta.path}: {what}; re-run the stage that wrote it")

    if len({s.step for s in steps}) != len(steps):
        raise bad("a step is recorded twice")
    shapes = {(len(s.jdm), len(s.jdm_mean), len(s.q), len(s.phi), s.phi_dtype) for s in steps}
    if len(shapes) > 1:
        raise bad(
            f"steps of different shapes (jdm, jdm_mean, q, φ bytes, φ dtype): {sorted(shapes)[:2]}"
        )
    if not shapes:
        return
    n_jdm, m, n_q, n_phi, code = shapes.pop()
    if n_jdm != 3 * m:
        raise bad(f"{n_jdm} JDM values for {m} stored views (expected {3 * m})")
    if n_q != len(meta.actions):
        raise bad(f"{n_q} Q values for {len(meta.actions)} actions")
    if code not in PHI_DTYPES or n_phi % np.dtype(PHI_DTYPES[code]).itemsize:
        raise bad(f"φ stored as unknown dtype {code} or in {n_phi} bytes")
    if any(not 0 <= s.action < len(meta.actions) for s in steps):
        raise bad(f"an action index is outside the {len(meta.actions)} actions")


def _columns(meta: EpisodeMeta, steps: list) -> Episode:
    steps.sort(key=lambda s: s.step)  # already in order; cheap insurance for odd writers
    _check_steps(meta, steps)
    t = len(steps)

    def col(name: str, dtype: type) -> np.ndarray:
        return np.fromiter((getattr(s, name) for s in steps), dtype=dtype, count=t)

    def mat(name: str) -> np.ndarray:
        return np.array([list(getattr(s, name)) for s in steps], dtype=np.float64)

    if t:
        m = len(steps[0].jdm_mean)
        phi_dt = np.dtype(PHI_DTYPES[steps[0].phi_dtype]).newbyteorder("<")
        raw = b"".join(s.phi for s in steps)
        phi = np.frombuffer(raw, dtype=phi_dt).reshape(t, -1).astype(np.float32)
        jdm, jdm_mean, q = mat("jdm").reshape(t, m, 3), mat("jdm_mean"), mat("q")
    else:
        phi, jdm, jdm_mean = np.zeros((0, 0), np.float32), np.zeros((0, 0, 3)), np.zeros((0, 0))
        q = np.zeros((0, len(meta.actions)))
    return Episode(
        meta=meta,
        step=col("step", np.int64),
        action=col("action", np.int64),
        reward={p: col(f"reward_{p}", np.float64) for p in REWARD_PARTS},
        jdm=jdm,
        jdm_mean=jdm_mean,
        q=q,
        epsilon=col("epsilon", np.float64),
        alpha=col("alpha", np.float64),
        exploratory=col("exploratory", np.bool_),
        terminated=col("terminated", np.bool_),
        truncated=col("truncated", np.bool_),
        pose=np.stack([col("x", np.float64), col("y", np.float64), col("yaw", np.float64)], 1),
        phi=phi,
    )


# -- run roots -----------------------------------------------------------------------------


def list_episodes(root: str | Path, trial: int | None = None) -> list[EpisodeRef]:
    """Episode files under ``root`` (``trial_KK/episode_EEEE.mcap[.part]``), sorted."""
    root = Path(root)
    if not root.is_dir():
        raise RecordError(f"{root}: no such run directory")
    refs = []
    for tdir in root.iterdir():
        tm = _TRIAL_RE.match(tdir.name)
        if not tm or not tdir.is_dir() or (trial is not None and int(tm[1]) != trial):
            continue
        for f in tdir.iterdir():
            em = _EPISODE_RE.match(f.name)
            if em:
                refs.append(EpisodeRef(int(tm[1]), int(em[1]), f))
    # A finished file wins over a stale .part of the same episode.
    best: dict[tuple[int, int], EpisodeRef] = {}
    for r in sorted(refs, key=lambda r: r.finished):
        best[(r.trial, r.episode)] = r
    return sorted(best.values(), key=lambda r: (r.trial, r.episode))


def trials(root: str | Path) -> list[int]:
    """Trial numbers that have at least one episode file."""
    return sorted({r.trial for r in list_episodes(root)})


def find_episode(root: str | Path, trial: int, episode: int) -> EpisodeRef:
    """The file of one episode, or a RecordError listing what exists."""
    refs = list_episodes(root)
    for r in refs:
        if (r.trial, r.episode) == (trial, episode):
            return r
    in_trial = [r.episode for r in refs if r.trial == trial]
    if not in_trial:
        have = sorted({r.trial for r in refs})
        raise RecordError(f"{root}: no trial {trial}; trials present: {_ranges(have) or 'none'}")
    raise RecordError(
        f"{root}: no episode {episode} in trial {trial}; episodes present: {_ranges(in_trial)}"
    )


def iter_episodes(
    root: str | Path,
    *,
    trial: int | None = None,
    images: bool = False,
    include_partial: bool = False,
) -> Iterator[Episode]:
    """Read the finished episodes under ``root`` in (trial, episode) order.

    With ``include_partial`` the ``.part`` files are read too (with recovery).
    """
    for ref in list_episodes(root, trial):
        if ref.finished:
            yield read_episode(ref.path, images=images)
        elif include_partial:
            yield read_episode(ref.path, images=images, recover=True)


def _ranges(values: list[int]) -> str:
    """[0, 1, 2, 5, 7, 8] → '0-2, 5, 7-8' (so an error line stays one short line)."""
    values = sorted(set(values))
    out: list[str] = []
    start = prev = None
    for v in [*values, None]:
        if start is not None and (v is None or v != prev + 1):
            out.append(str(start) if start == prev else f"{start}-{prev}")
            start = None
        if v is not None and start is None:
            start = v
        prev = v
    return ", ".join(out)
