"""Write one episode to one MCAP file, crash-safely.

Per step three messages share ``sequence = step`` and ``log_time`` (simulated time, ns):
``/camera/image`` (foxglove.CompressedImage, JPEG), ``/robot/pose`` (foxglove.PoseInFrame)
and ``/step`` (homing.Step). The file is written as ``<name>.mcap.part`` and renamed to
``<name>.mcap`` only after a normal close, so a finished name always means a finished file.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import cv2
import numpy as np
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import register_schema

from homing.files import fsync_dir
from homing.records.errors import RecordError
from homing.records.meta import RunMeta, canonical_json, check_arena, project_version, seal
from homing.records.schema import (
    FRAME_CAMERA,
    FRAME_WORLD,
    META_ARENA,
    META_EPISODE,
    META_RUN,
    PHI_DTYPES,
    REWARD_PARTS,
    TOPIC_IMAGE,
    TOPIC_POSE,
    TOPIC_STEP,
    Step,
)
from homing.vision.reward import RewardParts

JPEG_QUALITY = 75
"""Default JPEG quality; chosen from benchmarks/bench_records.py (see docs/records.md)."""
PHI_DTYPE = "float16"
"""Default storage dtype of φ; chosen from the benchmark (see docs/records.md)."""
CHUNK_SIZE = 128 * 1024
"""Uncompressed bytes per zstd chunk: a SIGKILL loses at most this much (~30 steps)."""


@dataclass(slots=True)
class StepRecord:
    """One step as the training loop sees it: arrays and plain values only."""

    step: int
    phi: np.ndarray
    """Feature vector φ (n,), any float dtype; stored as the writer's ``phi_dtype``."""
    action: int
    reward: RewardParts | Mapping[str, float] | Any
    """The parts cost, delta_jdm, position, punishment, total (a RewardParts, dict or object)."""
    jdm: np.ndarray
    """JDM per stored view and channel, (m, 3)."""
    q: np.ndarray
    """Q value per action, (|A|,)."""
    epsilon: float
    alpha: float
    exploratory: bool
    pose: tuple[float, float, float] | np.ndarray
    """Ground truth (x, y, yaw) in the world frame, metres and radians."""
    image: np.ndarray | bytes | None = None
    """Camera view, RGB uint8 (H, W, 3) or (H, W); or JPEG bytes already encoded; or None."""
    terminated: bool = False
    truncated: bool = False
    jdm_mean: np.ndarray | None = None
    """Mean JDM per stored view (m,); computed from ``jdm`` when None (eq. 10)."""


def _reward(r: Any) -> RewardParts:
    """The reward's parts from a RewardParts, a mapping, or anything with the part attributes."""
    if isinstance(r, RewardParts):
        return r
    if isinstance(r, Mapping):
        return RewardParts(**{p: float(r[p]) for p in REWARD_PARTS})
    return RewardParts(**{p: float(getattr(r, p)) for p in REWARD_PARTS})


def episode_path(root: str | Path, trial: int, episode: int) -> Path:
    """``<root>/trial_KK/episode_EEEE.mcap``: the one place the layout is spelt out."""
    return Path(root) / f"trial_{trial:02d}" / f"episode_{episode:04d}.mcap"


def part_path(path: Path) -> Path:
    return path.with_name(path.name + ".part")


def encode_jpeg(image: np.ndarray, quality: int) -> bytes:
    """RGB (or grey) uint8 → JPEG bytes."""
    if image.dtype != np.uint8 or image.ndim not in (2, 3):
        raise RecordError(f"image must be uint8 (H, W[, 3]), got {image.dtype} {image.shape}")
    # cvtColor, not image[..., ::-1] + copy: 3 µs instead of 80 µs at 160×120.
    bgr = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
    ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise RecordError(f"JPEG encoding failed for an image of shape {image.shape}")
    return buf.tobytes()


class EpisodeWriter:
    """Context manager that writes the steps of one episode to ``path`` (a ``.mcap`` name).

    Leaving the ``with`` block normally closes the file and renames ``.part`` → ``.mcap``;
    leaving it by an exception still writes a valid, indexed file but keeps the ``.part``
    name and records ``complete=false`` with the reason. A SIGKILL leaves a torn ``.part``
    whose complete chunks ``read_episode(..., recover=True)`` reads.
    """

    def __init__(
        self,
        path: str | Path,
        meta: RunMeta,
        *,
        trial: int,
        episode: int,
        jpeg_quality: int = JPEG_QUALITY,
        phi_dtype: str = PHI_DTYPE,
        chunk_size: int = CHUNK_SIZE,
        overwrite: bool = False,
        fsync: bool = False,
    ) -> None:
        self.path = Path(path)
        if self.path.suffix != ".mcap":
            raise RecordError(f"{self.path}: episode files must end in .mcap")
        if self.path.exists() and not overwrite:
            raise RecordError(f"{self.path}: already exists; remove it or pass overwrite=True")
        dtypes = {v: k for k, v in PHI_DTYPES.items()}
        if phi_dtype not in dtypes:
            raise RecordError(f"phi_dtype must be one of {sorted(dtypes)}, got {phi_dtype!r}")
        if meta.arena is not None:
            check_arena(meta.arena)
        if not (math.isfinite(meta.step_period) and meta.step_period > 0):
            raise RecordError(
                f"step_period must be a positive number of seconds, got {meta.step_period!r}"
            )
        self.meta, self.trial, self.episode = meta, int(trial), int(episode)
        self.jpeg_quality = int(jpeg_quality)
        self._phi_np = np.dtype(phi_dtype).newbyteorder("<")
        self._phi_code = dtypes[phi_dtype]
        self._fsync = fsync
        self._actions = tuple(meta.actions)
        self._shapes: tuple[int, int, int] | None = None  # (n, m, |A|) fixed by the first step
        self.steps = 0
        self._return = 0.0
        self._last = (False, False)
        self._last_time = 0
        self._closed = False

        self.part = part_path(self.path)
        self.part.parent.mkdir(parents=True, exist_ok=True)
        self._file: BinaryIO = open(self.part, "wb")  # closed in _finish
        try:
            with self._naming():
                self._start(chunk_size)
        except BaseException:
            with contextlib.suppress(OSError):  # its flush fails on the same full disk
                self._file.close()
            raise

    # -- set-up --------------------------------------------------------------------------

    def _start(self, chunk_size: int) -> None:
        # Chunk and summary CRCs are on by default; the data section's CRC also covers the
        # metadata records outside chunks, so the reader can tell any changed byte.
        w = Writer(
            self._file,
            chunk_size=chunk_size,
            compression=CompressionType.ZSTD,
            enable_data_crcs=True,
        )
        w.start(profile="", library=f"homing.records/{project_version()}")
        run = self.meta.run_record(self.trial, self.episode)
        run.update(jpeg_quality=str(self.jpeg_quality), phi_dtype=self._phi_np.name)
        # Metadata goes straight to the file (not into a chunk), so even a torn file has it.
        w.add_metadata(META_RUN, seal(run))
        if self.meta.arena is not None:
            w.add_metadata(META_ARENA, seal({"layout": canonical_json(self.meta.arena)}))
        # Channel metadata carries trial/episode onto every message; sequence carries step.
        ids = {"trial": str(self.trial), "episode": str(self.episode)}
        self._ch_image = w.register_channel(
            TOPIC_IMAGE, "protobuf", register_schema(w, CompressedImage), ids
        )
        self._ch_pose = w.register_channel(
            TOPIC_POSE, "protobuf", register_schema(w, PoseInFrame), ids
        )
        self._ch_step = w.register_channel(TOPIC_STEP, "protobuf", register_schema(w, Step), ids)
        self._w = w
        self._file.flush()

    # -- per step ------------------------------------------------------------------------

    def write_step(self, record: StepRecord | None = None, /, **fields: Any) -> None:
        """Append one step: a StepRecord, or its fields as keyword arguments."""
        if self._closed:
            raise RecordError(f"{self.path}: write_step after close")
        rec = record if record is not None else StepRecord(**fields)
        phi = np.asarray(rec.phi).reshape(-1)
        jdm = np.asarray(rec.jdm, dtype=np.float64).reshape(-1, 3)
        q = np.asarray(rec.q, dtype=np.float64).reshape(-1)
        self._check_shapes(phi.size, jdm.shape[0], q.size)
        jdm_mean = jdm.mean(axis=1) if rec.jdm_mean is None else np.asarray(rec.jdm_mean)
        r = _reward(rec.reward)
        x, y, yaw = (float(v) for v in rec.pose)
        action = int(rec.action)
        if not 0 <= action < len(self._actions):
            raise RecordError(f"action {action} out of range for actions {self._actions}")

        msg = Step(
            trial=self.trial,
            episode=self.episode,
            step=int(rec.step),
            action=action,
            action_name=self._actions[action],
            reward_total=r.total,
            reward_cost=r.cost,
            reward_delta_jdm=r.delta_jdm,
            reward_position=r.position,
            reward_punishment=r.punishment,
            jdm=jdm.ravel().tolist(),
            jdm_mean=np.asarray(jdm_mean, dtype=np.float64).tolist(),
            q=q.tolist(),
            epsilon=float(rec.epsilon),
            alpha=float(rec.alpha),
            exploratory=bool(rec.exploratory),
            terminated=bool(rec.terminated),
            truncated=bool(rec.truncated),
            x=x,
            y=y,
            yaw=yaw,
            phi=phi.astype(self._phi_np, copy=False).tobytes(),
            phi_dtype=self._phi_code,
        )
        # Simulated time, so the same run writes the same bytes; never backwards: readers and
        # Rerun sort by log_time.
        t = max(round(int(rec.step) * self.meta.step_period * 1e9), self._last_time)
        self._last_time = t
        seq = int(rec.step)
        if rec.image is not None:
            jpeg = (
                rec.image
                if isinstance(rec.image, bytes)
                else encode_jpeg(rec.image, self.jpeg_quality)
            )
            img = CompressedImage(frame_id=FRAME_CAMERA, format="jpeg", data=jpeg)
            img.timestamp.seconds, img.timestamp.nanos = divmod(t, 1_000_000_000)
            with self._naming():
                self._w.add_message(self._ch_image, t, img.SerializeToString(), t, seq)
        pose = PoseInFrame(frame_id=FRAME_WORLD)
        pose.timestamp.seconds, pose.timestamp.nanos = divmod(t, 1_000_000_000)
        pose.pose.position.x, pose.pose.position.y = x, y
        pose.pose.orientation.z, pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        with self._naming():
            self._w.add_message(self._ch_pose, t, pose.SerializeToString(), t, seq)
            self._w.add_message(self._ch_step, t, msg.SerializeToString(), t, seq)
            # Hand finished chunks to the OS at once: a killed process then loses only the open
            # chunk (the OS still writes what it was given).
            self._file.flush()
        self.steps += 1
        self._return += r.total
        self._last = (bool(rec.terminated), bool(rec.truncated))

    def _check_shapes(self, n: int, m: int, a: int) -> None:
        if self._shapes is None:
            if a != len(self._actions):
                raise RecordError(f"q has {a} values but there are {len(self._actions)} actions")
            self._shapes = (n, m, a)
        elif self._shapes != (n, m, a):
            raise RecordError(
                f"step shapes (n, m, |A|) = {(n, m, a)} differ from the first step's {self._shapes}"
            )

    # -- closing -------------------------------------------------------------------------

    def close(self) -> Path:
        """Finish a complete episode and rename it to its final name; returns that path."""
        self._finish(complete=True, reason="")
        os.replace(self.part, self.path)
        if self._fsync:
            fsync_dir(self.path.parent)  # the new name survives a crash too
        return self.path

    def abort(self, reason: str) -> Path:
        """Finish the file as incomplete (kept as ``.part``); returns its path."""
        self._finish(complete=False, reason=reason)
        return self.part

    def _finish(self, complete: bool, reason: str) -> None:
        if self._closed:
            return
        self._closed = True
        with self._naming():
            try:
                summary = {
                    "complete": "true" if complete else "false",
                    "steps": str(self.steps),
                    "return": repr(self._return),
                    "terminated": "true" if self._last[0] else "false",
                    "truncated": "true" if self._last[1] else "false",
                }
                if reason:
                    summary["reason"] = reason.replace("\n", " ")[:500]
                self._w.add_metadata(META_EPISODE, seal(summary))
                self._w.finish()
                self._file.flush()
                if self._fsync:
                    os.fsync(self._file.fileno())
            finally:
                self._file.close()

    @contextlib.contextmanager
    def _naming(self) -> Iterator[None]:
        """An OSError of a write (a full disk) names the file: the OS does not."""
        try:
            yield
        except OSError as err:
            if err.filename is None:
                err.filename = str(self.part)
            raise

    def __enter__(self) -> EpisodeWriter:
        return self

    def __exit__(self, exc_type: type | None, exc: BaseException | None, tb: Any) -> None:
        if exc is None:
            self.close()
            return
        # A full disk that failed a step fails the summary too: the step's error (or the
        # signal) is the one to report; the file is closed either way, a torn .part.
        with contextlib.suppress(OSError):
            self.abort(f"{exc_type.__name__}: {exc}" if exc_type else "aborted")


class RunRecorder:
    """Opens one EpisodeWriter per episode under ``root`` with the run's shared metadata."""

    def __init__(self, root: str | Path, meta: RunMeta, **writer_options: Any) -> None:
        self.root = Path(root)
        self.meta = meta
        self.options = writer_options

    def episode(self, trial: int, episode: int) -> EpisodeWriter:
        path = episode_path(self.root, trial, episode)
        return EpisodeWriter(path, self.meta, trial=trial, episode=episode, **self.options)
