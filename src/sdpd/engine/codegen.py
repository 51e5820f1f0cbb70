"""Code generation of the pair passes: Mako templates rendered with explicit flags, plug-ins inlined.

Why generate code: numba cannot cache a function that closes over, or receives as an argument,
another compiled function (checked: every new process recompiled).  A module written to a file
and imported by name is cached like any other, and its calls to the plug-ins are inlined.

The passes are the templates of ``sdpd/engine/passes/`` (``density.mako``, ``force.mako`` and
their shared pieces ``common.mako``), rendered by Mako with the flags of a :class:`PassVariant`
(dimension, list or cell walk, Lees-Edwards images, scalar channels, split forces); an unknown
flag value raises :class:`ValueError` and a name the templates use but were not given raises
``NameError`` (Mako's strict mode), in every Python mode.

Generated files live in :func:`cache_dir`: ``$SDPD_CACHE_DIR/generated``, else
``$XDG_CACHE_HOME/sdpd/generated``, else ``~/.cache/sdpd/generated``; numba caches their machine
code in the ``__pycache__`` beside them.  Deleting the folder clears the cache (the next run
compiles again).  A file's name is a hash of its rendered source, the package version and the
source of every module of the package the generated module reaches by import (the plug-ins,
what they call, the noise, the cell walk): exactly the code that can be inlined into the pass,
so editing a model recompiles its passes and editing the command line does not.  Files are
written atomically (temporary file + rename), so concurrent processes are safe.

The cache holds code that sdpd runs, so it must be private (else :class:`CacheError`): a real
directory (no symbolic link) of the user, not writable by group or others, in a folder that
others cannot write (or sticky, as ``/tmp``); sdpd creates its folders with mode 0700.  The
``__pycache__`` lies inside it, so the same check covers it.  A file is imported only if it is
a regular file of the user holding exactly the rendered source; one that differs is rewritten.
"""
from __future__ import annotations

import ast
import atexit
import dataclasses
import hashlib
import importlib.util
import os
import shutil
import stat
import sys
import tempfile
import warnings

__all__ = ["CacheError", "PassVariant", "cache_dir", "compile_passes", "render_passes",
           "load_generated", "reachable_modules"]

_loaded: dict[str, object] = {}
_rendered: dict[tuple, tuple[str, str]] = {}  # (plug-in names, variant) -> (density, force) sources
_PASSES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "passes")
_lookup = None


@dataclasses.dataclass(frozen=True)
class PassVariant:
    """The flags a pair pass is rendered with.

    dim : 2 or 3 (2: the z separation and z relative velocity are the literal 0.0, so the
        compiler folds every z term of the inlined kernel and pair function away)
    walk : "list" (read the stored half list ``start, nbr``) or "cell" (walk the cell grid,
        ``grid, cap``: no stored list; the force pass in two stages)
    lees_edwards : images across the y boundary shifted by ``L[3]`` in x and ``L[4]`` in v_x
        (the passes then take L as the 5-vector (L_x, L_y, L_z, delta, gamma-dot L_y))
    n_scalar : the model's per-particle scalar channels (``PairModel.scalar_channels``)
    split : the conservative force to ``f``, the dissipative + random force to ``f2``
    table : the force pass takes the model's per-type-pair table ``tab`` (2D float64, after
        ``aux``) and hands it to the pair function (``PairModel.uses_pair_table``)
    """

    dim: int = 3
    walk: str = "list"
    lees_edwards: bool = False
    n_scalar: int = 0
    split: bool = False
    table: bool = False

    def __post_init__(self):
        if self.dim not in (2, 3):
            raise ValueError(f"PassVariant: dim must be 2 or 3, got {self.dim!r}")
        if self.walk not in ("list", "cell"):
            raise ValueError(f"PassVariant: walk must be 'list' or 'cell', got {self.walk!r}")
        if self.walk == "cell" and self.lees_edwards:
            raise ValueError("PassVariant: the cell-walk passes have no Lees-Edwards variant")
        if isinstance(self.n_scalar, bool) or not isinstance(self.n_scalar, int) or self.n_scalar < 0:
            raise ValueError(f"PassVariant: n_scalar must be an integer >= 0, got {self.n_scalar!r}")
        if not all(isinstance(b, bool) for b in (self.lees_edwards, self.split, self.table)):
            raise ValueError("PassVariant: lees_edwards, split and table must be booleans")

    def flags(self) -> dict:
        return {"dim": self.dim, "walk": self.walk, "le": self.lees_edwards, "n_scalar": self.n_scalar,
                "split": self.split, "table": self.table}


class CacheError(RuntimeError):
    """The folder of generated code, or a file in it, is not private to the user (the message
    names it, the problem and the fix)."""


_FIX = "set SDPD_CACHE_DIR to a folder of your own"
_fallback: dict[str, str] = {}  # preferred folder -> this process's private temporary folder


def _uid() -> int:
    return os.getuid()


def _refuse(path, problem, fix=_FIX):
    raise CacheError(f"sdpd cache {path} {problem}: another user could plant code that sdpd runs; {fix}")


def _check_private(d, parent=False):
    """Refuse ``d`` unless it is a real directory of the user, not writable by group or others;
    ``parent``: also refuse a folder above it where others could rename it away (not sticky)."""
    st = os.lstat(d)
    if not stat.S_ISDIR(st.st_mode):
        _refuse(d, "is a symbolic link" if stat.S_ISLNK(st.st_mode) else "is not a folder",
                f"remove it or {_FIX}")
    if st.st_uid != _uid():
        _refuse(d, f"is owned by uid {st.st_uid}, not by you (uid {_uid()})")
    if st.st_mode & 0o022:
        _refuse_writable(d, st.st_mode)
    up = os.path.dirname(d)
    mode = os.stat(up).st_mode if parent else 0
    if mode & 0o022 and not mode & stat.S_ISVTX:
        _refuse_writable(up, mode)


def _refuse_writable(path, mode):
    _refuse(path, f"is writable by group or others (mode {mode & 0o777:o})",
            f"run chmod go-w {path} or {_FIX}")


def cache_dir() -> str:
    """The private folder of generated modules (rules: the module docstring).  One that exists
    but is not private raises :class:`CacheError`, never passed over: the user must learn that
    someone could have planted code there.  One that cannot be created or written (read-only
    home, container) does not stop the run, which should not fail for want of a cache: the code
    goes to a fresh ``tempfile.mkdtemp`` folder (mode 0700, a name nobody can take first),
    removed at exit, and a warning says so once."""
    base = os.environ.get("SDPD_CACHE_DIR")
    if not base:
        home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(home, "sdpd")
    base = os.path.abspath(base)
    d = os.path.join(base, "generated")
    if d in _fallback:
        return _fallback[d]
    created = [p for p in (base, d) if not os.path.lexists(p)]
    try:
        os.makedirs(d, mode=0o700, exist_ok=True)
        for p in created:
            os.chmod(p, 0o700)  # makedirs' mode is masked by the umask, an intermediate's ignored
    except OSError as exc:
        if not os.path.lexists(d):
            return _private_temporary(d, exc.strerror or str(exc))
    for p in created:
        _check_private(p)
    _check_private(d, parent=True)
    if not os.access(d, os.W_OK | os.X_OK):
        return _private_temporary(d, "not writable")
    return d


def _private_temporary(d, why):
    tmp = _fallback[d] = tempfile.mkdtemp(prefix="sdpd-generated-")
    atexit.register(shutil.rmtree, tmp, ignore_errors=True)
    warnings.warn(f"sdpd: cannot use the cache folder {d} ({why}); generated code goes to the private "
                  f"folder {tmp} for this process only, so the pair passes are compiled again in every "
                  f"run ({_FIX} to keep them)", RuntimeWarning, stacklevel=3)
    return tmp


def _template(name):
    global _lookup
    if _lookup is None:
        from mako.lookup import TemplateLookup
        _lookup = TemplateLookup(directories=[_PASSES], strict_undefined=True)
    return _lookup.get_template(name)


def _split(func):
    f = getattr(func, "py_func", func)
    return f.__module__, f.__name__


def render_passes(kernel_w, kernel_f, pair, variant: PassVariant) -> tuple[str, str]:
    """Sources (density module, force module) of the passes of ``variant`` with the plug-ins:
    ``kernel_w`` (kernel shape, density), ``kernel_f`` (kernel function F, forces) and ``pair``
    (the model's pair function, contract in :mod:`sdpd.models.base`)."""
    if not isinstance(variant, PassVariant):
        raise TypeError(f"render_passes: variant must be a PassVariant, got {type(variant).__name__}")
    kw_mod, kw = _split(kernel_w)
    kf_mod, kf = _split(kernel_f)
    pm, pn = _split(pair)
    memo = (kw_mod, kw, kf_mod, kf, pm, pn, variant)
    if memo not in _rendered:
        flags = variant.flags()
        dens = _template("density.mako").render(kw_mod=kw_mod, kw=kw, **flags)
        force = _template("force.mako").render(kf_mod=kf_mod, kf=kf, pair_mod=pm, pair=pn, **flags)
        _rendered[memo] = (dens, force)
    return _rendered[memo]


# ------------------------------------------------------------------ the cache key
def _module_file(name):
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):  # "from module import function": not a module
        return None
    return spec.origin if spec is not None and spec.origin and spec.origin.endswith(".py") else None


def _imports_of(tree, modname, is_package):
    """Absolute names of the modules a module's source imports (at any depth of the source)."""
    out = set()
    base = modname.split(".") if is_package else modname.split(".")[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                root = base[: len(base) - (node.level - 1)]
                mod = ".".join(root + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)  # "from pkg import module"
    return out


def reachable_modules(source: str) -> list[str]:
    """The modules of the sdpd package that ``source`` reaches by import, transitively (sorted)."""
    seen, todo = set(), set()
    todo |= {m for m in _imports_of(ast.parse(source), "", False) if m.split(".")[0] == "sdpd"}
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        path = _module_file(name) if name.split(".")[0] == "sdpd" else None
        if path is None:
            continue
        seen.add(name)
        with open(path, encoding="utf-8") as fh:
            tree = ast.parse(fh.read())
        found = _imports_of(tree, name, path.endswith("__init__.py"))
        todo |= {m for m in found if m.split(".")[0] == "sdpd" and m not in seen}
    return sorted(seen)


_keys: dict[str, str] = {}


def _key(src: str) -> str:
    """The cache key of a rendered module (computed once per source and process)."""
    if src in _keys:
        return _keys[src]
    from .._version import __version__
    h = hashlib.sha1()
    h.update(src.encode())
    h.update(__version__.encode())
    for name in reachable_modules(src):
        h.update(name.encode())
        with open(_module_file(name), "rb") as fh:
            h.update(fh.read())
    _keys[src] = h.hexdigest()[:16]
    return _keys[src]


def _verified(path, data) -> bool:
    """Whether the file ``path`` holds exactly ``data`` (False if absent); a file that is not a
    regular file of the user (a link, someone else's) raises :class:`CacheError`."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return False
    if not stat.S_ISREG(st.st_mode):
        _refuse(path, "is not a regular file", f"remove it or {_FIX}")
    if st.st_uid != _uid():
        _refuse(path, f"is owned by uid {st.st_uid}, not by you (uid {_uid()})", f"remove it or {_FIX}")
    with open(path, "rb") as fh:
        return fh.read() == data


def load_generated(src: str) -> object:
    """Write the module source ``src`` to the cache directory and import it (named by
    :func:`_key`: the source, the version and every package module it reaches).

    An existing file is imported only if its bytes are exactly ``src``; one that differs
    (planted or corrupted) is rewritten atomically first.  One owned by someone else, or not a
    regular file, raises :class:`CacheError`."""
    modname = "sdpd_generated_" + _key(src)
    if modname in _loaded:
        return _loaded[modname]
    d = cache_dir()
    path = os.path.join(d, modname + ".py")
    data = src.encode("utf-8")
    if not _verified(path, data):
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(modname, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[modname] = mod
    spec.loader.exec_module(mod)
    _loaded[modname] = mod
    return mod


def compile_passes(kernel_w, kernel_f, pair, variant: PassVariant, slab_virial=False):
    """Return (density_pass, force_pass, force_pass_virial) of ``variant`` with the plug-ins inlined.

    ``kernel_w`` and ``kernel_f`` are module-level numba functions of the scaled radius u = r/h
    (see :mod:`sdpd.physics.kernels`); ``pair`` is a model's pair function (contract in
    :mod:`sdpd.models.base`).  All three must be importable by module and name.
    ``slab_virial``: also return the fourth function, ``force_pass_slab_virial`` (the pair
    virial shared among slabs, :mod:`sdpd.engine.slab_virial`), from the same module.
    """
    dens_src, force_src = render_passes(kernel_w, kernel_f, pair, variant)
    dens = load_generated(dens_src)
    force = load_generated(force_src)
    if slab_virial:
        return dens.density_pass, force.force_pass, force.force_pass_virial, force.force_pass_slab_virial
    return dens.density_pass, force.force_pass, force.force_pass_virial
