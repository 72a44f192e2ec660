"""Load ``params.yaml`` and validate one section of it against a pydantic model.

Every stage validates its params before doing any work, so a wrong type, a missing key
or an impossible value stops it with one message that names the key.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TypeVar

import pydantic
import yaml

from homing.errors import ParamsError

M = TypeVar("M", bound=pydantic.BaseModel)


class Strict(pydantic.BaseModel):
    """Base of every params model: unknown keys are errors (they are usually typos)."""

    model_config = pydantic.ConfigDict(extra="forbid", frozen=True)


def read_params(path: str | Path = "params.yaml") -> dict:
    """Read the whole params file as a plain dict."""
    path = Path(path)
    if not path.is_file():
        raise ParamsError(
            f"{path}: no such params file; run from the project root or pass --params"
        )
    fix = f"fix it (`git diff {path}` shows what changed)"
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as err:
        raise ParamsError(f"{path}: not UTF-8 text (byte {err.start}); {fix}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = err.problem or err.context or "unreadable"
        raise ParamsError(f"{path}: not valid YAML{where} ({problem}); {fix}") from None
    except (yaml.YAMLError, ValueError, TypeError, RecursionError) as err:
        # The YAML is well formed but a value cannot be built: a date such as 2026-13-45,
        # an unhashable key, nesting too deep.
        what = " ".join(str(err).split())[:160]
        raise ParamsError(f"{path}: not valid YAML ({type(err).__name__}: {what}); {fix}") from None
    if not isinstance(data, dict):
        raise ParamsError(f"{path}: expected a mapping of sections at the top level; {fix}")
    return data


def validate(model: type[M], data: object, section: str) -> M:
    """Validate ``data`` as ``model``; on failure raise one ParamsError naming every bad key."""
    try:
        return model.model_validate(data)
    except pydantic.ValidationError as err:
        problems = []
        for e in err.errors():
            loc = [str(p) for p in (section, *e["loc"]) if p != ""]
            msg = e["msg"].removeprefix("Value error, ")
            # Cross-field checks say which key they are about as "key: why".
            sub = re.match(r"^([A-Za-z_][\w.\[\]]*): (.*)$", msg)
            if sub:
                loc.append(sub.group(1))
                msg = sub.group(2)
            problems.append(f"{'.'.join(loc)}: {msg}")
        raise ParamsError("invalid params: " + "; ".join(problems)) from None


def load_section(model: type[M], section: str, path: str | Path = "params.yaml") -> M:
    """Read ``params.yaml`` and validate its ``section`` as ``model``."""
    data = read_params(path)
    if section not in data:
        raise ParamsError(f"{path}: missing section '{section}'")
    return validate(model, data[section], section)
