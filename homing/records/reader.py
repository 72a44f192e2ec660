"""Read episode logs back as numpy columns, for analysis and replay.

Every read is one linear pass over the file's records (the chunks interleave all topics,
so a seeking reader would decompress the same bytes). That one code path also serves
``recover=True``: on a torn file it stops at the first record it cannot read.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata
from mcap.stream_reader import StreamReader

from homing.records.errors import RecordError
from homing.records.meta import EpisodeMeta, decode_meta
from homing.records.schema import PHI_DTYPES, REWARD_PARTS, TOPIC_IMAGE, TOPIC_STEP, Step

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
            raise RecordError(f"{path}: not an MCAP file (bad magic bytes)")
        f.seek(max(0, size - len(MAGIC)))
        tail = f.read(len(MAGIC))
    if tail != MAGIC and not recover:
        raise RecordError(
            f"{path}: torn MCAP file (no footer; the writer was probably killed); "
            "use --recover / recover=True to read its complete chunks"
        )


def _scan(
    path: Path, topics: set[str], recover: bool
) -> tuple[dict[str, dict[str, str]], dict[str, list[Message]], bool]:
    """One linear pass: metadata records, messages by topic, and whether it was torn."""
    meta: dict[str, dict[str, str]] = {}
    channels: dict[int, str] = {}
    messages: dict[str, list[Message]] = {t: [] for t in topics}
    torn = False
    with open(path, "rb") as f:
        try:
            for rec in StreamReader(f, record_size_limit=1 << 30).records:
                if isinstance(rec, Message):
                    topic = channels.get(rec.channel_id)
                    if topic in messages:
                        messages[topic].append(rec)
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec.topic
                elif isinstance(rec, Metadata):
                    meta[rec.name] = rec.metadata
        except (McapError, EOFError, ValueError, MemoryError) as err:
            if not recover:
                raise RecordError(f"{path}: corrupt MCAP file ({err}); try --recover") from None
            torn = True
    return meta, messages, torn


def read_meta(path: str | Path, recover: bool = False) -> EpisodeMeta:
    """The metadata of one episode, from the summary section (fast: no chunk is read)."""
    path = Path(path)
    check_file(path, recover)
    if recover:
        records, _, _ = _scan(path, set(), recover=True)
        return decode_meta(path, records)
    try:
        with open(path, "rb") as f:
            records = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    except McapError as err:
        raise RecordError(f"{path}: corrupt MCAP summary ({err}); try --recover") from None
    return decode_meta(path, records)


def read_episode(
    path: str | Path, *, images: bool = False, jpeg: bool = False, recover: bool = False
) -> Episode:
    """Read one episode file into columns; JPEGs are decoded only with ``images=True``."""
    path = Path(path)
    check_file(path, recover)
    want_img = images or jpeg
    topics = {TOPIC_STEP, TOPIC_IMAGE} if want_img else {TOPIC_STEP}
    records, messages, torn = _scan(path, topics, recover)
    meta = decode_meta(path, records)

    ep = _columns(meta, [Step.FromString(m.data) for m in messages[TOPIC_STEP]])
    ep.recovered = torn
    if want_img:
        by_seq = {m.sequence: m.data for m in messages[TOPIC_IMAGE]}
        frames = [CompressedImage.FromString(by_seq[s]).data for s in ep.step if s in by_seq]
        if frames and len(frames) != len(ep):
            raise RecordError(f"{path}: {len(ep) - len(frames)} steps have no camera image")
        ep.jpeg = frames if jpeg and frames else None
        if images:
            ep.images = np.stack([decode_jpeg(b) for b in frames]) if frames else None
    return ep


def decode_jpeg(data: bytes) -> np.ndarray:
    """JPEG bytes → RGB uint8 (H, W, 3)."""
    bgr = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if bgr is None:
        raise RecordError("a camera image is not a valid JPEG")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _columns(meta: EpisodeMeta, steps: list) -> Episode:
    steps.sort(key=lambda s: s.step)  # already in order; cheap insurance for odd writers
    t = len(steps)

    def col(name: str, dtype: type) -> np.ndarray:
        return np.fromiter((getattr(s, name) for s in steps), dtype=dtype, count=t)

    def mat(name: str) -> np.ndarray:
        return np.array([list(getattr(s, name)) for s in steps], dtype=np.float64)

    if t:
        m = len(steps[0].jdm_mean)
        dtypes = {s.phi_dtype for s in steps}
        if len(dtypes) != 1:
            raise RecordError(f"{meta.path}: φ stored with mixed dtypes {sorted(dtypes)}")
        phi_dt = np.dtype(PHI_DTYPES[dtypes.pop()]).newbyteorder("<")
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
