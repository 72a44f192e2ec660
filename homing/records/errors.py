"""The one exception type of the records package."""

from __future__ import annotations

from homing.errors import HomingError


class RecordError(HomingError):
    """A log cannot be written or read: missing, not MCAP, torn, or no such episode.

    The message is one line that names the file and what to do about it.
    """
