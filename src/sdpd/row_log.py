"""A logger of table rows: what the body log and the chain log share.

A :class:`RowLogger` keeps every row it has logged (``rows``) and, with a ``filename``, writes
them as CSV (header ``COLUMNS``; the columns listed in ``INT_COLUMNS`` as integers, every other
value as the repr of a float, which is exact).  :meth:`saved_arrays` is what a checkpoint keeps;
:meth:`restore_arrays` takes the rows back and rewrites the file with them, so that a restarted
run's file ends as the uninterrupted run's.  Subclasses set ``COLUMNS`` and ``INT_COLUMNS``, and
call :meth:`_log` with the new rows in their ``act``.
"""
from __future__ import annotations

import numpy as np

__all__ = ["RowLogger"]


class RowLogger:
    """Rows of ``COLUMNS`` kept in memory and, with ``filename``, written as CSV (module docstring)."""

    COLUMNS: tuple = ()
    INT_COLUMNS: tuple = (0,)
    period: int = 1
    filename = None
    _file = None

    def _init_rows(self, filename):
        self.filename = filename
        self.rows: list = []
        self._file = None

    def _log(self, new) -> None:
        """Keep the rows ``new`` (a sequence of rows of len(COLUMNS)) and write them."""
        new = [list(r) for r in new]
        self.rows += new
        if self.filename is not None:
            if self._file is None:
                self._open()
            for row in new:
                self._write(row)
            self._file.flush()

    def array(self) -> np.ndarray:
        """(n_rows, len(COLUMNS)) float array of the rows."""
        return np.array(self.rows, dtype=float).reshape(-1, len(self.COLUMNS))

    def saved_arrays(self) -> dict:
        """The rows so far (a checkpoint keeps them)."""
        return {"rows": self.array()}

    def restore_arrays(self, arrays: dict, sim=None) -> None:
        """Continue from :meth:`saved_arrays`: the rows are taken back and, with a ``filename``,
        the file is rewritten with them, so later rows follow on."""
        rows = np.asarray(arrays["rows"], dtype=np.float64).reshape(-1, len(self.COLUMNS))
        self.rows = [list(r) for r in rows]
        if self.filename is not None:
            self.close()
            self._open()
            for row in self.rows:
                self._write(row)
            self._file.flush()

    def _open(self):
        self._file = open(self.filename, "w")
        self._file.write(",".join(self.COLUMNS) + "\n")

    def _write(self, row):
        ints = self.INT_COLUMNS
        self._file.write(",".join(str(int(v)) if c in ints else repr(float(v)) for c, v in enumerate(row)) + "\n")

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None
