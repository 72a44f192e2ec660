"""Errors meant for the user: one line that names the problem and the fix."""

from __future__ import annotations

import errno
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


class Interrupted(HomingError):
    """A stage stopped part way: a signal, a full disk, a read-only output, a dead worker.

    ``what`` says what happened and ``fix`` what to do before running the stage again; the
    stage that catches it adds what it kept (see ``homing.experiment.train.train_trials``)."""

    def __init__(self, what: str, fix: str = "") -> None:
        super().__init__(what, fix)  # both in args: the error crosses process boundaries
        self.what, self.fix = what, fix

    def __str__(self) -> str:
        return f"{self.what}; {self.fix} and run the stage again" if self.fix else self.what


_FULL = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)
_LOCKED = (errno.EROFS, errno.EACCES, errno.EPERM)
ENVIRONMENT = (*_FULL, *_LOCKED, errno.EIO)
"""Errors of the machine, not of the code: a full disk, a read-only or locked output, a
failing device."""


def write_failure(err: OSError) -> Interrupted:
    """What an OSError of ``ENVIRONMENT`` tells the user: what happened, what to do first."""
    what = (err.strerror or str(err)).lower()
    name = err.filename
    if err.errno in _FULL:
        return Interrupted(f"{what} writing {name}" if name else what, "free space")
    if err.errno == errno.EROFS:
        place = os.path.dirname(name) if name else "the output directory"
        return Interrupted(f"{what} writing {name}" if name else what, f"make {place} writable")
    if err.errno in _LOCKED:
        return Interrupted(f"{what}: {name}" if name else what, "check its permissions")
    return Interrupted(f"{what}: {name}" if name else what, "check the disk")


def exit_on_error(main: F) -> F:
    """Run a command-line entry point; a HomingError (or a full disk, a read-only output)
    becomes one line on stderr and exit 2."""

    @functools.wraps(main)
    def wrapper(*args, **kwargs):
        try:
            try:
                return main(*args, **kwargs)
            except OSError as err:
                if err.errno not in ENVIRONMENT:
                    raise
                raise write_failure(err) from None
        except HomingError as err:
            line = " ".join(str(err).split())  # one line, whatever a library put in it
            print(f"error: {line}", file=sys.stderr)
            sys.stdout.flush()
            sys.stderr.flush()
            if "multiprocessing" in sys.modules:
                # What interpreter exit would do first: release the semaphores of a process
                # pool the error left behind, or multiprocessing's resource tracker warns of
                # them on stderr after the one line.
                import multiprocessing.util

                multiprocessing.util._run_finalizers(0)
            # Exit at once: a native library left half-initialised by the failure (SAPIEN with
            # no Vulkan device) can crash in interpreter teardown, turning exit 2 into SIGSEGV.
            # Files were closed by the `with` blocks the error unwound through.
            os._exit(2)

    return wrapper  # type: ignore[return-value]
