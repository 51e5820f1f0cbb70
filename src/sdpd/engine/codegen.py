"""Code generation of the pair passes: Mako templates rendered with explicit flags, plug-ins inlined.

Why generate code: numba cannot cache a function that closes over, or receives as an argument,
another compiled function (checked: every new process recompiled).  A module written to a file
and imported by name is cached like any other, and its calls to the plug-ins are inlined.

The passes are the templates of ``sdpd/engine/passes/`` (``density.mako``, ``force.mako`` and
their shared pieces ``common.mako``), rendered by Mako with the flags of a :class:`PassVariant`
(dimension, list or cell walk, Lees-Edwards images, scalar channels, split forces); an unknown
flag value raises :class:`ValueError` and a name the templates use but were not given raises
``NameError`` (Mako's strict mode), in every Python mode.

Generated files live in :func:`cache_dir` (``$SDPD_CACHE_DIR``, else ``$XDG_CACHE_HOME/sdpd``,
else ``~/.cache/sdpd``).  A file's name is a hash of its rendered source, the package version
and the source of every module of the package the generated module reaches by import (the
plug-ins, what they call, the noise, the cell walk): exactly the code that can be inlined into
the pass, so editing a model recompiles its passes and editing the command line does not.
Files are written atomically (temporary file + rename), so concurrent processes are safe.
"""
from __future__ import annotations

import ast
import dataclasses
import hashlib
import importlib.util
import os
import sys
import tempfile

__all__ = ["PassVariant", "cache_dir", "compile_passes", "render_passes", "load_generated",
           "reachable_modules"]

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


def cache_dir() -> str:
    d = os.environ.get("SDPD_CACHE_DIR")
    if not d:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        d = os.path.join(base, "sdpd")
    d = os.path.join(d, "generated")
    try:
        os.makedirs(d, exist_ok=True)
        if not os.access(d, os.W_OK):
            raise PermissionError(d)
    except OSError:
        d = os.path.join(tempfile.gettempdir(), f"sdpd-generated-{os.getuid()}")
        os.makedirs(d, exist_ok=True)
    return d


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


def load_generated(src: str) -> object:
    """Write the module source ``src`` to the cache directory and import it (named by
    :func:`_key`: the source, the version and every package module it reaches)."""
    modname = "sdpd_generated_" + _key(src)
    if modname in _loaded:
        return _loaded[modname]
    d = cache_dir()
    path = os.path.join(d, modname + ".py")
    if not os.path.exists(path):
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(src)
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
