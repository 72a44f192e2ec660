"""Run identity written into every log: params and their hash, seed, version, arena layout.

MCAP metadata values are strings, so nested values (params, arena, action names) are
stored as canonical JSON; the hash is taken over exactly that text.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import math
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from homing.records.errors import RecordError
from homing.records.schema import (
    ACTIONS,
    META_ARENA,
    META_EPISODE,
    META_RUN,
    READABLE_VERSIONS,
    SCHEMA_VERSION,
)


def _plain(obj: Any) -> Any:
    """JSON fallback for the numpy scalars/arrays and paths that params tend to contain."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, (set, frozenset, tuple)):
        return list(obj)
    if hasattr(obj, "model_dump"):  # pydantic models
        return obj.model_dump(mode="json")
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def canonical_json(obj: Any) -> str:
    """Sorted keys, no whitespace, no NaN: equal values give equal text (and hash)."""
    try:
        return json.dumps(
            obj,
            sort_keys=True,
            separators=(",", ":"),
            ensure_ascii=False,
            allow_nan=False,
            default=_plain,
        )
    except (TypeError, ValueError) as err:
        raise RecordError(f"cannot record metadata as JSON: {err}") from None


def params_hash(params: Mapping[str, Any]) -> str:
    """sha256 hex digest of the canonical JSON of ``params``."""
    return hashlib.sha256(canonical_json(params).encode()).hexdigest()


SEAL = "crc32"
"""Key of a metadata record's own CRC: metadata records sit outside the CRC'd chunks, and a
reader recovering a damaged file stops before the data section's CRC can speak for them."""


def _record_crc(record: Mapping[str, str]) -> str:
    body = {k: v for k, v in record.items() if k != SEAL}
    return f"{zlib.crc32(canonical_json(body).encode()):08x}"


def seal(record: Mapping[str, str]) -> dict[str, str]:
    """``record`` with its CRC added (what the writer stores)."""
    return {**record, SEAL: _record_crc(record)}


def seal_holds(record: Mapping[str, str], required: bool) -> bool:
    """False when a record's bytes changed since it was sealed, or (``required``: a log of
    schema version 2 on) when it has no seal."""
    if SEAL not in record:
        return not required
    return record[SEAL] == _record_crc(record)


def seal_required(name: str, record: Mapping[str, str], run: Mapping[str, str] | None) -> bool:
    """Whether a record must be sealed: all but those of schema version 1 logs."""
    if name == META_RUN:
        return record.get("schema_version") != "1"
    return run is None or run.get("schema_version") != "1"


def project_version() -> str:
    try:
        return importlib.metadata.version("homing")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def check_arena(arena: Mapping[str, Any]) -> None:
    """Fail early on a layout replay could not draw; extra keys are allowed."""
    size = arena.get("arena", {}).get("size")
    if size is not None and (len(size) != 2 or not all(math.isfinite(float(s)) for s in size)):
        raise RecordError(f"arena.size must be [x, y], got {size!r}")
    for key in ("objects", "stored_views"):
        if not isinstance(arena.get(key, []), Sequence):
            raise RecordError(f"arena.{key} must be a list")


@dataclass(frozen=True)
class RunMeta:
    """What produced a run; the same for every episode file of the run."""

    params: Mapping[str, Any]
    """The run's parameters (e.g. the params.yaml sections the stage read)."""
    seed: int
    arena: Mapping[str, Any] | None = None
    """Layout for replay: keys arena.size, objects, home, stored_views, thresholds."""
    actions: Sequence[str] = ACTIONS
    step_period: float = 1.0
    """Simulated seconds per step (the control period). A step's ``log_time`` is its simulated
    time, step × step_period, not the wall clock, so a re-run writes the same bytes."""

    def run_record(self, trial: int, episode: int) -> dict[str, str]:
        """The ``homing.run`` metadata record (string → string)."""
        return {
            "schema_version": SCHEMA_VERSION,
            "version": project_version(),
            "seed": str(int(self.seed)),
            "params": canonical_json(self.params),
            "params_sha256": params_hash(self.params),
            "actions": canonical_json(list(self.actions)),
            "trial": str(trial),
            "episode": str(episode),
            "step_period": repr(float(self.step_period)),
        }


@dataclass(frozen=True)
class EpisodeMeta:
    """Everything a log says about itself, decoded from its metadata records."""

    path: Path
    trial: int
    episode: int
    seed: int
    version: str
    params: dict[str, Any]
    params_sha256: str
    actions: tuple[str, ...]
    step_period: float
    """Simulated seconds per step: log_time = step × step_period (1.0 in logs without it)."""
    arena: dict[str, Any] | None
    complete: bool
    """True when the writer closed the episode normally (and renamed the ``.part`` file)."""
    steps: int | None = None
    """From the closing summary; None when the writer never wrote one (killed)."""
    episode_return: float | None = None
    terminated: bool | None = None
    truncated: bool | None = None
    reason: str = ""
    """Why an episode is incomplete (the exception, or "no summary: writer killed")."""
    raw: dict[str, dict[str, str]] = field(default_factory=dict, repr=False)


def decode_meta(path: Path, records: Mapping[str, Mapping[str, str]]) -> EpisodeMeta:
    """Build EpisodeMeta from ``{record name: data}``; a missing, damaged or newer record
    raises one RecordError."""
    run = records.get(META_RUN)
    if run is None:
        raise RecordError(
            f"{path}: MCAP file without a '{META_RUN}' record: not a homing episode log "
            "(if it is one, its metadata is damaged: re-run the stage that wrote it)"
        )
    version = run.get("schema_version")
    if version not in READABLE_VERSIONS:
        raise RecordError(
            f"{path}: log schema version {version!r}, but this homing reads versions "
            f"{', '.join(READABLE_VERSIONS)} (the log was written by homing "
            f"{run.get('version', 'unknown')}); replay it with that version, or re-run the "
            "stage that wrote it"
        )
    try:
        return _decode(path, run, records)
    except (KeyError, ValueError, TypeError, AttributeError) as err:
        # The file's CRCs passed (or recovery skipped them): the writer's record is not ours.
        field_name = err.args[0] if isinstance(err, KeyError) else type(err).__name__
        raise RecordError(
            f"{path}: its '{META_RUN}' metadata is malformed ({field_name}); re-run the stage "
            "that wrote it"
        ) from None


def _decode(
    path: Path, run: Mapping[str, str], records: Mapping[str, Mapping[str, str]]
) -> EpisodeMeta:
    params_text = run.get("params", "{}")
    stored_hash = run.get("params_sha256", "")
    if stored_hash and hashlib.sha256(params_text.encode()).hexdigest() != stored_hash:
        raise RecordError(
            f"{path}: its params do not match their recorded sha256 (damaged metadata); "
            "re-run the stage that wrote it"
        )
    params = json.loads(params_text)
    actions = tuple(json.loads(run.get("actions", json.dumps(ACTIONS))))
    arena_text = records.get(META_ARENA, {}).get("layout")
    arena = json.loads(arena_text) if arena_text else None
    if not isinstance(params, dict) or not all(isinstance(a, str) for a in actions):
        raise ValueError("params or actions")
    if arena is not None and not isinstance(arena, dict):
        raise ValueError("arena")
    ep = records.get(META_EPISODE)

    def opt(key: str, conv: Any) -> Any:
        return conv(ep[key]) if ep is not None and key in ep else None

    complete = ep is not None and ep.get("complete") == "true" and not path.name.endswith(".part")
    reason = "" if complete else (ep or {}).get("reason", "no summary: writer killed or torn file")
    return EpisodeMeta(
        path=path,
        trial=int(run["trial"]),
        episode=int(run["episode"]),
        seed=int(run["seed"]),
        version=run.get("version", "unknown"),
        params=params,
        params_sha256=stored_hash,
        actions=actions,
        step_period=float(run.get("step_period", 1.0)),
        arena=arena,
        complete=complete,
        steps=opt("steps", int),
        episode_return=opt("return", float),
        terminated=opt("terminated", lambda s: s == "true"),
        truncated=opt("truncated", lambda s: s == "true"),
        reason=reason,
        raw={k: {f: v for f, v in r.items() if f != SEAL} for k, r in records.items()},
    )
