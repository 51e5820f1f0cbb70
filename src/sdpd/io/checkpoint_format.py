"""The checkpoint file format: its name and version, its errors, and its integrity.

Every array of a checkpoint has a sha256 (name, dtype, shape, bytes) in the root attribute
``checksums``, with one for all attributes and one for the set of group and dataset names.
Before HDF5 reads the file, its first 4096 bytes (an HDF5 user block, which the library skips)
are checked: they hold a sha256 of every byte after them and each array's byte range with its
own sha256, so damage never reaches the HDF5 library and damage inside an array is named
("checkpoint.h5: damaged (checksum of state/mass does not match); use an earlier
checkpoint").  :mod:`sdpd.io.checkpoint` writes and reads checkpoints with these functions.
"""
from __future__ import annotations

import hashlib
import io
import json
import os

import numpy as np

from ..errors import StateError

__all__ = ["FORMAT", "FORMAT_VERSION", "CheckpointError", "CheckpointStateError", "CheckpointWriteError"]

FORMAT = "sdpd-checkpoint"
FORMAT_VERSION = 2

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


class CheckpointError(ValueError):
    """A file that is not a readable sdpd checkpoint (damaged, another format or version), or
    one that cannot be rebuilt.  The message is one line and starts with the file name."""


class CheckpointStateError(CheckpointError, StateError):
    """A checkpoint whose particle data are invalid (:func:`sdpd.state.validate_state`): both a
    :class:`CheckpointError` and a :class:`sdpd.errors.StateError`."""


class CheckpointWriteError(OSError):
    """A checkpoint could not be written (no space left, file too large, no permission, a
    read-only file system): the temporary file is removed and the previous checkpoint, if any,
    is untouched.  ``str()`` is one line naming the file and the cause ("cannot write
    checkpoint out/checkpoint.h5: No space left on device"); ``errno`` and ``strerror`` are
    those of the failed operation, ``filename`` the checkpoint's path."""

    def __init__(self, message, errno=None, strerror=None, filename=None):
        super().__init__(message)
        self.message = message
        self.errno, self.strerror, self.filename = errno, strerror, filename

    def __str__(self):
        return self.message


# ----------------------------------------------------------------------------- checksums
def _value_bytes(v) -> bytes:
    """A canonical byte string of an attribute value as h5py reads it back."""
    if isinstance(v, str):
        return b"str\0" + v.encode("utf-8", "surrogatepass")
    if isinstance(v, bytes):
        return b"bytes\0" + v
    a = np.asarray(v)
    if a.dtype.kind == "O":
        return b"obj\0" + repr(a.tolist()).encode()
    return f"{a.dtype.str}\0{a.shape}\0".encode() + np.ascontiguousarray(a).tobytes()


def _dataset_digest(name: str, a: np.ndarray) -> str:
    a = np.ascontiguousarray(a)
    h = hashlib.sha256(f"{name}\0{a.dtype.str}\0{a.shape}\0".encode())
    h.update(a.tobytes())
    return h.hexdigest()


def _attributes_digest(attrs: dict) -> str:
    """sha256 over every attribute of every object ({path: {name: value}}), sorted, without
    the root's ``checksums``."""
    h = hashlib.sha256()
    for path in sorted(attrs):
        for name in sorted(attrs[path]):
            if path == "" and name == "checksums":
                continue
            h.update(f"{path}\0{name}\0".encode())
            b = _value_bytes(attrs[path][name])
            h.update(len(b).to_bytes(8, "little") + b)
    return h.hexdigest()


def _layout_digest(groups, datasets) -> str:
    """sha256 over the set of group and dataset names: a removed or added object changes it."""
    names = sorted([f"g\0{g}" for g in groups] + [f"d\0{d}" for d in datasets])
    return hashlib.sha256("\n".join(names).encode()).hexdigest()


def _checksums(groups, datasets: dict, attrs: dict) -> dict:
    return {"algorithm": "sha256",
            "datasets": {name: _dataset_digest(name, a) for name, a in sorted(datasets.items())},
            "attributes": _attributes_digest(attrs),
            "layout": _layout_digest(groups, datasets)}


def _walk(f):
    """(group paths, {dataset path: array}, {object path: {attr: value}}) of an open h5py file;
    the root is the path ""."""
    import h5py
    def names(obj):  # (an attribute name HDF5 cannot decode comes back as bytes)
        return {(k if isinstance(k, str) else repr(k)): v for k, v in obj.attrs.items()}

    groups, datasets, attrs = [""], {}, {"": names(f)}

    def visit(name, obj):
        attrs[name] = names(obj)
        if isinstance(obj, h5py.Dataset):
            datasets[name] = np.asarray(obj[()])
        else:
            groups.append(name)

    f.visititems(visit)
    return groups, datasets, attrs


def _regions(image) -> list:
    """[(dataset, offset, size)] of the raw data of every allocated dataset of the sound HDF5
    image ``image`` (bytes), sorted by name: the map of the seal."""
    import h5py
    out = []
    with h5py.File(io.BytesIO(image), "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                off, size = obj.id.get_offset(), obj.id.get_storage_size()
                if off is not None and size:
                    out.append((name, int(off), int(size)))
        f.visititems(visit)
    return sorted(out)


def _seal_text(block: int, regions, body) -> bytes:
    """The text of the user block: the format line, the block size, one line per dataset
    ("data <offset> <size> <sha256 of its raw bytes> <name as JSON>") and last the sha256 of all the
    lines before it and of ``body`` (every byte after the block)."""
    body = memoryview(body)
    lines = [f"{FORMAT} {FORMAT_VERSION}", f"block {block}"]
    for name, off, size in regions:
        raw = body[off - block:off - block + size]
        lines.append(f"data {off} {size} {hashlib.sha256(raw).hexdigest()} {json.dumps(name)}")
    text = ("\n".join(lines) + "\n").encode()
    h = hashlib.sha256(text)
    h.update(body)
    return text + f"sha256 {h.hexdigest()}\n".encode()


def _with_block(text: bytes, block: int, body) -> bytes:
    return text + b"\0" * (block - len(text)) + bytes(body)


def _seal(image: bytes) -> bytes:
    """The file bytes of ``image`` with its seal recomputed over the bytes after the block,
    keeping the block size and the dataset map of its present seal.  Tests use it to re-seal
    files they damaged on purpose (only the checksums inside the file can then catch it)."""
    block, regions = _parse_seal(image)[:2]
    body = memoryview(image)[block:]
    return _with_block(_seal_text(block, regions, body), block, body)


def _parse_seal(data):
    """(block size, [(name, offset, size)], the text of the block, its final digest,
    [(name, offset, size, digest)]) of the seal at the start of ``data``; ValueError (or
    IndexError, UnicodeDecodeError) if it cannot be parsed."""
    head = bytes(data[:64]).split(b"\n")
    if len(head) < 2 or not head[1].startswith(b"block "):
        raise ValueError("no block line")
    block = int(head[1][6:])
    if block < 512 or block & (block - 1) or block > len(data):
        raise ValueError(f"bad block size {block}")
    text = bytes(data[:block]).split(b"\0", 1)[0]
    lines = text.decode("ascii").split("\n")
    if lines[-1] != "" or not lines[-2].startswith("sha256 "):
        raise ValueError("no sha256 line")
    regions = []
    for line in lines[2:-2]:
        kind, off, size, digest, name = line.split(" ", 4)
        if kind != "data":
            raise ValueError(f"bad line {line!r}")
        regions.append((json.loads(name), int(off), int(size), digest))
    return block, [r[:3] for r in regions], text, lines[-2][7:], regions


def _check_seal(path, data):
    """Verify the seal of the file bytes ``data`` before HDF5 reads any of them; returns
    nothing, or raises a one-line CheckpointError naming what is damaged."""
    first = bytes(data[:64]).split(b"\n", 1)[0]
    version = first[len(FORMAT) + 1:].decode("ascii", "replace")
    try:
        block, _, text, digest, regions = _parse_seal(data)
    except (ValueError, IndexError, UnicodeDecodeError):
        raise _damaged(path, "its checksum header is not readable") from None
    body = memoryview(data)[block:]
    h = hashlib.sha256(text[: len(text) - len(digest) - len("sha256 \n")])
    h.update(body)
    if h.hexdigest() == digest and data[len(text):block] == b"\0" * (block - len(text)):
        if version != str(FORMAT_VERSION):
            raise CheckpointError(f"{path}: checkpoint format version {version}, this sdpd reads "
                                  f"version {FORMAT_VERSION}")
        return
    if version != str(FORMAT_VERSION):
        raise CheckpointError(f"{path}: checkpoint format version {version!r}, this sdpd reads "
                              f"version {FORMAT_VERSION} (or the file is damaged)")
    for name, off, size, sha in regions:  # which array, if the damage is in one
        raw = bytes(data[off:off + size])
        if len(raw) == size and hashlib.sha256(raw).hexdigest() != sha:
            raise _damaged(path, f"checksum of {name} does not match")
    raise _damaged(path, "the checksum of the file does not match its contents: the HDF5 "
                         "structure or the header")


def _reseal(path) -> None:
    """Recompute every checksum of the checkpoint ``path`` after a deliberate edit with h5py
    (tests that doctor a file so that only the state validation can catch it)."""
    import h5py
    with h5py.File(path, "r+") as f:
        if "checksums" in f.attrs:
            del f.attrs["checksums"]
        f.attrs["checksums"] = json.dumps(_checksums(*_walk(f)), sort_keys=True)
    with open(path, "rb") as fh:
        data = fh.read()
    block = _parse_seal(data)[0]
    body = memoryview(data)[block:]
    with open(path, "wb") as fh:
        fh.write(_with_block(_seal_text(block, _regions(data), body), block, body))


class _Contents:
    """A verified checkpoint read into memory: ``groups`` (paths), ``data`` ({path: array}),
    ``attrs`` ({path: {name: value}}; the root is "")."""

    def __init__(self, path, groups, data, attrs):
        self.path, self.groups, self.data, self.attrs = path, set(groups), data, attrs

    def children(self, group):
        """The names of the datasets directly under ``group``."""
        pre = group + "/"
        return [k[len(pre):] for k in self.data if k.startswith(pre) and "/" not in k[len(pre):]]

    def subgroups(self, group):
        pre = group + "/"
        return sorted(g[len(pre):] for g in self.groups if g.startswith(pre) and "/" not in g[len(pre):])


def _damaged(path, what):
    return CheckpointError(f"{path}: damaged ({what}); use an earlier checkpoint")


def _h5_read(path, data: bytes):
    """Open the bytes ``data`` with h5py and read every group, dataset and attribute; any
    failure of HDF5 (a damaged header, B-tree, heap) is a CheckpointError."""
    import h5py
    try:
        with h5py.File(io.BytesIO(data), "r") as f:
            return _walk(f)
    except (OSError, KeyError, ValueError, RuntimeError, TypeError, IndexError,
            UnicodeDecodeError, OverflowError, MemoryError) as exc:
        msg = " ".join(str(exc).split()) or type(exc).__name__
        raise _damaged(path, f"unreadable HDF5 structure: {msg[:200]}") from None


def _read(path) -> _Contents:
    """Read and verify the checkpoint ``path`` (see the module docstring): the seal of the whole
    file first, before HDF5 parses a byte of it, then the checksums of every dataset, of the
    attributes and of the layout.  Any problem is a one-line CheckpointError."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read the checkpoint ({exc.strerror or exc})") from None
    if data.startswith(FORMAT.encode() + b" "):
        _check_seal(path, data)
    elif data[:8] == _HDF5_SIGNATURE:  # an HDF5 file without the seal: another file, or version 1
        _, _, attrs = _h5_read(path, data)
        root = attrs[""]
        if root.get("format") != FORMAT:
            raise CheckpointError(f"{path}: not an sdpd checkpoint (no format = {FORMAT!r})")
        version = root.get("format_version", "?")
        if str(version) != str(FORMAT_VERSION):
            raise CheckpointError(f"{path}: checkpoint format version {version}, written without "
                                  f"checksums; this sdpd reads version {FORMAT_VERSION} only: "
                                  f"start the run again from its case")
        raise _damaged(path, "its checksum header is missing")
    elif _HDF5_SIGNATURE in data[512:1 << 16]:
        raise _damaged(path, "its checksum header is not readable")
    else:
        raise CheckpointError(f"{path}: cannot open as an sdpd checkpoint (not an HDF5 file)")
    groups, datasets, attrs = _h5_read(path, data)
    root = attrs[""]
    if root.get("format") != FORMAT or str(root.get("format_version")) != str(FORMAT_VERSION):
        raise _damaged(path, "its format attributes do not match its header")
    try:
        sums = json.loads(root["checksums"])
        stored, sum_attrs, sum_layout = sums["datasets"], sums["attributes"], sums["layout"]
    except (KeyError, TypeError, ValueError):
        raise _damaged(path, "no readable checksums attribute") from None
    if _layout_digest(groups, datasets) != sum_layout:
        missing = sorted(set(stored) - set(datasets))
        added = sorted(set(datasets) - set(stored))
        detail = (f"dataset {missing[0]} is missing" if missing else
                  f"dataset {added[0]} is not in the checksums" if added else
                  "its groups do not match the checksum of the layout")
        raise _damaged(path, detail)
    for name in sorted(datasets):
        if stored.get(name) != _dataset_digest(name, datasets[name]):
            raise _damaged(path, f"checksum of {name} does not match")
    if _attributes_digest(attrs) != sum_attrs:
        raise _damaged(path, "checksum of the metadata attributes does not match")
    return _Contents(path, groups, datasets, attrs)
