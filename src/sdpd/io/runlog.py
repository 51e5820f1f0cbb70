"""RunLog: a human-readable log of a run (``run.log`` in the output folder).

    log = RunLog("out/run.log")
    log.section("resolved case", case_toml_text)
    log.event("started at step 0")
    log.close()

Every line is prefixed with the UTC wall time; the file is opened in append mode and flushed
after every line, so a restarted run continues the same log and a killed one keeps everything
written before.  The CLI writes the resolved parameters (the case as TOML), the derived
quantities (N, particle mass, rc, dt limits), the units mapping when the case has one, progress
status lines, checkpoints, guard trips and the final summary.
"""
from __future__ import annotations

import datetime
import os

from .base import OwnsFile

__all__ = ["RunLog"]


class RunLog(OwnsFile):
    def __init__(self, filename, mode: str = "a"):
        if mode not in ("a", "w"):
            raise ValueError(f"RunLog: mode must be 'a' or 'w', got {mode!r}")
        self.filename = os.fspath(filename)
        self._file = open(self.filename, mode)

    @staticmethod
    def _stamp():
        return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S")

    def event(self, text: str):
        """One timestamped line per line of ``text``."""
        if self._file is None:
            return
        for line in str(text).splitlines() or [""]:
            self._file.write(f"{self._stamp()}  {line}\n")
        self._file.flush()

    def section(self, title: str, body: str):
        """A titled block (e.g. the resolved case), written verbatim and indented."""
        if self._file is None:
            return
        self._file.write(f"{self._stamp()}  --- {title} ---\n")
        for line in body.rstrip("\n").splitlines():
            self._file.write(f"    {line}\n")
        self._file.flush()
