"""The pipeline's own files: written atomically, read back with one clear line when damaged.

Every file a stage reads back (stored views, thresholds, run stamps, metrics, checkpoints) is
written to ``<name>.tmp``, flushed to disk and renamed, so a kill or a full disk leaves the
previous file or none, never half of one. Reading checks the bytes (JSON, UTF-8, the PNG and
ZIP checksums) and the shape (a pydantic schema): any damage becomes a ``DamagedFile`` naming
the file, what is wrong and the stage that writes it again.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import warnings
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any, TypeVar

import numpy as np
import pydantic

from homing.errors import HomingError

M = TypeVar("M", bound=pydantic.BaseModel)


class DamagedFile(HomingError):
    """A file the pipeline wrote is missing, damaged or of another kind."""


class FileModel(pydantic.BaseModel):
    """Base of the schemas of the pipeline's files: exact types, no unknown keys, no NaN."""

    model_config = pydantic.ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)


def damaged(path: str | Path, what: str, stage: str, fix: str | None = None) -> DamagedFile:
    """``path``: what is wrong; and ``fix``, by default: re-run the stage that writes it."""
    fix = fix or f"re-run the stage that writes it: `dvc repro {stage}`"
    return DamagedFile(f"{path}: {what}; {fix}")


def _first_problems(err: pydantic.ValidationError, most: int = 2) -> str:
    problems = [
        f"{'.'.join(str(p) for p in e['loc']) or 'top level'}: {e['msg']}"
        for e in err.errors()[:most]
    ]
    more = err.error_count() - len(problems)
    return "; ".join(problems) + (f" (and {more} more)" if more > 0 else "")


def check(
    model: type[M], data: Any, path: str | Path, kind: str, stage: str, fix: str | None = None
) -> M:
    """``data`` validated as ``model``; a DamagedFile naming the first problems if it is not."""
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as err:
        raise damaged(path, f"not {kind} ({_first_problems(err)})", stage, fix) from None


def _missing(path: Path, stage: str) -> DamagedFile:
    return DamagedFile(f"{path}: missing; run `dvc repro {stage}` to write it")


def read_text(path: str | Path, stage: str, fix: str | None = None) -> str:
    path = Path(path)
    if not path.is_file():
        raise _missing(path, stage)
    try:
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as err:
        raise damaged(path, f"not UTF-8 text (byte {err.start})", stage, fix) from None


def read_json(
    path: str | Path,
    stage: str,
    model: type[pydantic.BaseModel] | None = None,
    fix: str | None = None,
) -> Any:
    """The parsed JSON of ``path``, checked against ``model`` if given (and returned as parsed:
    consumers index it as the stage wrote it)."""
    text = read_text(path, stage, fix)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        what = f"not valid JSON ({err.msg} at line {err.lineno})"
        raise damaged(path, what, stage, fix) from None
    except (ValueError, RecursionError) as err:  # a number of 5000 digits, deep nesting
        raise damaged(path, f"not valid JSON ({type(err).__name__})", stage, fix) from None
    if model is not None:
        check(model, data, path, f"a {model.__name__} file", stage, fix)
    return data


def read_png(path: str | Path, stage: str) -> np.ndarray:
    """An RGB image from a PNG, every chunk's CRC checked first (Pillow's ``verify``): a
    damaged PNG is refused, never decoded into other pixels or a libpng warning."""
    from PIL import Image

    path = Path(path)
    if not path.is_file():
        raise _missing(path, stage)
    data = path.read_bytes()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a decompression-bomb warning is damage too
            with Image.open(io.BytesIO(data), formats=["PNG"]) as im:
                im.verify()
            with Image.open(io.BytesIO(data), formats=["PNG"]) as im:
                im.load()
                if im.mode != "RGB":
                    raise ValueError(f"mode {im.mode}, expected RGB")
                return np.asarray(im).copy()
    except Exception as err:  # any decoder failure on untrusted bytes is damage
        raise damaged(path, f"not a readable PNG ({_brief(err)})", stage) from None


def read_npz(path: str | Path, stage: str, fix: str | None = None) -> dict[str, np.ndarray]:
    """Every array of an ``.npz``, each member's ZIP CRC checked (numpy reads an array's
    header and data, not always to the member's end, where the CRC is checked)."""
    path = Path(path)
    if not path.is_file():
        raise _missing(path, stage)
    try:
        with zipfile.ZipFile(path) as z:
            bad = z.testzip()
        if bad is not None:
            raise ValueError(f"bad CRC in member {bad}")
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except Exception as err:  # BadZipFile, ValueError, EOFError, zlib.error, ...
        raise damaged(path, f"not a readable .npz ({_brief(err)})", stage, fix) from None


def _brief(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return f"{type(err).__name__}: {text[:160]}" if text else type(err).__name__


# -- writing -----------------------------------------------------------------------------------


def fsync_dir(path: Path) -> None:
    """Make a rename in ``path`` durable (a crash after it keeps the new name)."""
    with contextlib.suppress(OSError):  # not every file system can open a directory
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def atomic_write(path: str | Path, mode: str = "w", **open_args: Any) -> Iterator[IO]:
    """Write ``path`` through ``<path>.tmp``: flushed, fsynced, then renamed over ``path``.

    On any failure (a full disk, a signal) the temporary file is removed and ``path`` is as
    it was; an OSError names the file it was writing."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, mode, **open_args) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as err:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(err, OSError) and err.filename is None:
            err.filename = str(path)  # the file the user knows, not its temporary name
        raise
    fsync_dir(path.parent)


def write_json(path: str | Path, data: Any) -> None:
    """Indented JSON with a final newline, written atomically."""
    text = json.dumps(data, indent=2) + "\n"
    with atomic_write(path) as f:
        f.write(text)


def write_text(path: str | Path, text: str) -> None:
    """``text`` written atomically (a report: the old one stays until the new one is whole)."""
    with atomic_write(path) as f:
        f.write(text)


def write_bytes(path: str | Path, data: bytes) -> None:
    with atomic_write(path, "wb") as f:
        f.write(data)
