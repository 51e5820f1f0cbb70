"""Case text in and out: parse and load TOML case files, ``--set`` overrides, the resolved case
written back as TOML, and the key table of ``sdpd run --help``.
"""
from __future__ import annotations

import tomllib

from .schema import EOS_PARAMS, SCHEMA, TOP, CaseError, Key
from .validate import validate_case

__all__ = ["loads_case", "load_case", "to_plain", "set_override", "case_to_toml", "schema_help"]


def loads_case(text: str, source: str = "case") -> dict:
    """Parse and validate case text (TOML)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{source}: not valid TOML: {exc}") from None
    return validate_case(data, source)


def load_case(path) -> dict:
    """Read and validate a TOML case file (``CaseError`` on any problem)."""
    import os
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as exc:
        raise CaseError(f"{path}: cannot read the case file ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise CaseError(f"{path}: not a UTF-8 text file") from None
    return loads_case(text, source=path)


def to_plain(case: dict) -> dict:
    """The case without 'auto' (None) entries: what a TOML file can hold."""
    out = {}
    for k, v in case.items():
        if isinstance(v, dict):
            out[k] = {kk: vv for kk, vv in v.items() if vv is not None}
        elif v is not None:
            out[k] = v
    return out


def set_override(data: dict, assignment: str) -> None:
    """Apply ``table.key=value`` (value parsed as TOML, else taken as a string) to raw case data."""
    if "=" not in assignment:
        raise CaseError(f"--set {assignment!r}: expected KEY=VALUE, e.g. model.eta=2.0")
    path, text = assignment.split("=", 1)
    path = path.strip()
    parts = path.split(".")
    if not all(parts) or len(parts) > 2:
        raise CaseError(f"--set {assignment!r}: KEY must be 'key' or 'table.key', e.g. model.eta")
    try:
        value = tomllib.loads(f"v = {text.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = text.strip()
    if len(parts) == 1:
        data[parts[0]] = value
    else:
        table = data.setdefault(parts[0], {})
        if not isinstance(table, dict):
            raise CaseError(f"--set {assignment!r}: {parts[0]} is not a table")
        table[parts[1]] = value


_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _toml_char(c):
    """One character of a TOML basic string (control characters as \\uXXXX)."""
    if c in _ESCAPES:
        return _ESCAPES[c]
    if ord(c) < 0x20 or ord(c) == 0x7F:
        return f"\\u{ord(c):04X}"
    return c


def _comment(text):
    return "".join(c if c == "\t" or not (ord(c) < 0x20 or ord(c) == 0x7F) else f"\\x{ord(c):02x}"
                   for c in text)


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + "".join(_toml_char(c) for c in v) + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def case_to_toml(case: dict, header: str = "") -> str:
    """The resolved case as TOML text; ``loads_case`` of it gives the same case back."""
    plain = to_plain(case)
    lines = [f"# {_comment(h)}" for h in header.splitlines()] if header else []
    for name in TOP:
        if name in plain:
            lines.append(f"{name} = {_toml_value(plain[name])}")
    for table in SCHEMA:
        lines.append("")
        lines.append(f"[{table}]")
        for key, value in plain.get(table, {}).items():
            lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


def schema_help() -> str:
    """A table of every key: path, type/allowed values, default, unit, meaning."""
    rows = []

    def add(path, key: Key):
        default = "auto" if key.default is None else _toml_value(key.default)
        unit = f" [{key.unit}]" if key.unit else ""
        rows.append(f"  {path:<28} {key.doc}{unit}\n  {'':<28} {key.describe_type()}; default {default}")

    for name, key in TOP.items():
        add(name, key)
    for table, keys in SCHEMA.items():
        for name, key in keys.items():
            add(f"{table}.{name}", key)
        if table == "eos":
            for etype, params in EOS_PARAMS.items():
                for name, key in params.items():
                    add(f"eos.{name} ({etype})", key)
    return "\n".join(rows)
