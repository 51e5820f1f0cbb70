"""Shared behaviour of the file-backed operations (writers and loggers)."""
from __future__ import annotations


def check_period(period, cls):
    """A period must be an integer >= 1 (steps)."""
    if isinstance(period, bool) or not isinstance(period, int) or period < 1:
        raise ValueError(f"{cls}: period must be an integer >= 1 (steps), got {period!r}")
    return period


class FileOperation:
    """An operation that acts every ``period`` steps on an open file ``self._file``.

    Subclasses open the file lazily in ``act`` and set ``filename`` and ``period``; this base
    closes it (also as a context manager)."""

    filename: str
    period: int
    _file = None

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return f"{type(self).__name__}({self.filename!r}, period={self.period})"
