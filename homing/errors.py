"""Errors meant for the user: one line that names the problem and the fix."""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable[..., object])


class HomingError(Exception):
    """A failure the user can fix (bad params, missing files, no render device).

    Command-line entry points print ``str(error)`` on one line and exit with code 2
    instead of showing a traceback.
    """


class ParamsError(HomingError):
    """A parameter in params.yaml (or given on the command line) is invalid."""


class SimError(HomingError):
    """The simulator cannot start or was asked for something impossible."""


class ServeError(HomingError):
    """A viewer cannot be served or reached: a port taken, an address not of this machine."""


def exit_on_error(main: F) -> F:
    """Run a command-line entry point; a HomingError becomes one line on stderr and exit 2."""

    @functools.wraps(main)
    def wrapper(*args, **kwargs):
        try:
            return main(*args, **kwargs)
        except HomingError as err:
            print(f"error: {err}", file=sys.stderr)
            sys.stdout.flush()
            sys.stderr.flush()
            # Exit at once: a native library left half-initialised by the failure (SAPIEN with
            # no Vulkan device) can crash in interpreter teardown, turning exit 2 into SIGSEGV.
            # Files were closed by the `with` blocks the error unwound through.
            os._exit(2)

    return wrapper  # type: ignore[return-value]
