"""The output folder of a run: whose run it holds, whether it can be written, and run.json.

Every run has a run id (a random 128-bit hex string) chosen when it starts; run.json (written
when the run starts, with status "running", and again when it ends) and every checkpoint carry
it.  A restart appends to the folder's files only when the folder's run.json names the
checkpoint's run; a folder that holds another run's outputs (or outputs without a run id) is
refused unless ``--overwrite`` is given, and nothing in it is changed.  A folder without
outputs (a new ``--out``) receives a fresh set of files that start at the checkpoint's step.

Before the first step the folder is checked for writability (a byte is written to a temporary
file, which is removed, and every file that will be appended to is opened for writing), so a
read-only folder or a full disk is reported before any time is spent.
"""
from __future__ import annotations

import json
import os
import tempfile
import uuid

from .common import OUTPUTS, UserError

__all__ = ["RUN_JSON", "new_run_id", "present_outputs", "folder_run_id", "restart_appends",
           "check_writable", "write_json"]

RUN_JSON = "run.json"


def new_run_id() -> str:
    return uuid.uuid4().hex


def present_outputs(out) -> list:
    """The names of :data:`sdpd.cli.common.OUTPUTS` that ``out`` holds."""
    return [name for name in OUTPUTS if os.path.exists(os.path.join(out, name))]


def folder_run_id(out):
    """The run id recorded in ``out``/run.json, or None (no run.json, unreadable, no id)."""
    try:
        with open(os.path.join(out, RUN_JSON)) as f:
            rid = json.load(f).get("run_id")
    except (OSError, ValueError, AttributeError):
        return None
    return rid if isinstance(rid, str) else None


def restart_appends(out, run_id, overwrite: bool) -> bool:
    """True when a restart of run ``run_id`` continues the files in ``out`` (the folder holds
    that run); False when ``out`` receives a fresh set of files (no outputs there, or
    ``overwrite``).  Otherwise :class:`UserError`, with nothing changed."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise UserError(f"output folder {out!r} exists and is not a folder")
    present = present_outputs(out)
    if not present:
        return False
    owner = folder_run_id(out)
    if run_id is not None and owner == run_id:
        return True
    if overwrite:
        return False
    who = (f"run {owner}" if owner else "a run without a run id in run.json")
    raise UserError(f"output folder {out!r} holds the outputs of {who}, not of the checkpoint's "
                    f"run {run_id}; restart into another folder with --out DIR, or pass "
                    f"--overwrite to replace them")


def check_writable(out, append=()) -> None:
    """Create ``out`` if needed and check that a file can be written in it and that each
    existing file named in ``append`` can be opened for writing; :class:`UserError` otherwise."""
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot create the output folder {out!r}: {exc.strerror or exc}") from None
    try:
        fd, probe = tempfile.mkstemp(dir=out, prefix=".sdpd-write-test-")
    except OSError as exc:
        raise UserError(f"cannot write in the output folder {out!r}: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(b"\0")
            f.flush()
    except OSError as exc:
        raise UserError(f"cannot write in the output folder {out!r}: {exc.strerror or exc}") from None
    finally:
        if os.path.exists(probe):
            os.remove(probe)
    for name in append:
        path = os.path.join(out, name)
        if os.path.exists(path) and os.path.isfile(path):
            try:
                open(path, "r+b").close()
            except OSError as exc:
                raise UserError(f"cannot write {path}: {exc.strerror or exc}") from None


def write_json(path, obj) -> None:
    """Write ``obj`` as JSON to ``path`` atomically (temporary file, then rename)."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(path)}.tmp-")
    mask = os.umask(0)
    os.umask(mask)
    try:
        os.chmod(tmp, 0o666 & ~mask)  # as an ordinary file, not mkstemp's 0600
        with os.fdopen(fd, "w") as f:
            json.dump(obj, f, indent=2)
            f.write("\n")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
