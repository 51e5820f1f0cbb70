"""Code generation of the pair passes with plug-ins (kernels, model pair forces).

Why generate code: numba cannot cache a function that closes over, or receives as an argument,
another compiled function (checked: every new process recompiled).  A module written to a file
and imported by name is cached like any other, and its calls to the plug-ins are inlined.

Generated files live in :func:`cache_dir` (``$SDPD_CACHE_DIR``, else ``$XDG_CACHE_HOME/sdpd``,
else ``~/.cache/sdpd``), named by a hash of the rendered source, the package version, every
source file of the package and the modules defining the plug-ins, so editing a model or
anything it calls produces a new module instead of a stale cache.
Files are written atomically (temporary file + rename), so concurrent processes are safe.
"""
from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
import tempfile

from . import templates

__all__ = ["cache_dir", "compile_passes", "load_generated"]

_loaded: dict[str, object] = {}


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


def _source_of(func) -> str:
    """Source of the whole module defining ``func`` (it may call helpers in that module)."""
    f = getattr(func, "py_func", func)
    try:
        return inspect.getsource(inspect.getmodule(f))
    except (OSError, TypeError):
        return repr(f)


_package_digest = None


def _package_source_digest() -> bytes:
    """Digest of every source file of the sdpd package.

    A generated pass inlines plug-ins that call other compiled functions (noise, kernels); numba
    does not notice when those change, so the generated module's name must change instead."""
    global _package_digest
    if _package_digest is None:
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        h = hashlib.sha1()
        for dirpath, dirnames, filenames in sorted(os.walk(root)):
            dirnames.sort()
            for fn in sorted(filenames):
                if fn.endswith(".py"):
                    with open(os.path.join(dirpath, fn), "rb") as fh:
                        h.update(fn.encode())
                        h.update(fh.read())
        _package_digest = h.digest()
    return _package_digest


def load_generated(src: str, funcs=()) -> object:
    """Write the module source ``src`` to the cache directory and import it.

    ``funcs``: the plug-ins it imports; their source enters the file name's hash."""
    from .. import __version__
    h = hashlib.sha1()
    h.update(src.encode())
    h.update(__version__.encode())
    h.update(_package_source_digest())
    for fn in funcs:
        h.update(_source_of(fn).encode())
    modname = "sdpd_generated_" + h.hexdigest()[:16]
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


def _split(func):
    f = getattr(func, "py_func", func)
    return f.__module__, f.__name__


def compile_passes(kernel_w, kernel_f, pair, dim=3, n_scalar=0, split=False, lees_edwards=False,
                   slab_virial=False, cell_walk=False):
    """Return (density_pass, force_pass, force_pass_virial) with the given compiled plug-ins inlined.

    ``kernel_w`` and ``kernel_f`` are module-level numba functions of the scaled radius u = r/h
    (see :mod:`sdpd.kernels`); ``pair`` is a model's pair function (contract in
    :mod:`sdpd.engine.templates`).  All three must be importable by module and name.  ``dim`` = 2
    generates passes with the z terms removed (positions and velocities must then have z = 0).
    ``n_scalar`` and ``split``: the model's force-pass extensions (see :mod:`sdpd.engine.templates`).
    ``lees_edwards``: generate the sheared-boundary variant (``templates.specialise_lees_edwards``;
    the passes then take L as the 5-vector (L_x, L_y, L_z, delta, gamma-dot L_y)).
    ``slab_virial``: also return the fourth function, ``force_pass_slab_virial`` (the pair
    virial shared among slabs, :mod:`sdpd.engine.slab_virial`), from the same module.
    ``cell_walk``: passes that walk the cell grid instead of reading a neighbour list
    (``templates.specialise_cell_walk``; not with ``lees_edwards``).
    """
    kw_mod, kw = _split(kernel_w)
    kf_mod, kf = _split(kernel_f)
    pm, pn = _split(pair)
    if lees_edwards and cell_walk:
        raise ValueError("compile_passes: the cell-walk passes have no Lees-Edwards variant")
    if lees_edwards:
        def spec(src, d):
            return templates.specialise_dimension(templates.specialise_lees_edwards(src), d)
    elif cell_walk:
        def spec(src, d):
            return templates.specialise_dimension(templates.specialise_cell_walk(src), d)
    else:
        spec = templates.specialise_dimension
    dyn = templates.dynamic_slabs  # last: the slabs of a phase handed out as threads come free
    dens = load_generated(dyn(spec(templates.DENSITY_TEMPLATE.format(KW_MOD=kw_mod, KW=kw), dim)), (kernel_w,))
    force = load_generated(dyn(spec(templates.render_force_module(
        {"KF_MOD": kf_mod, "KF": kf, "PAIR_MOD": pm, "PAIR": pn}, n_scalar, split), dim)), (kernel_f, pair))
    if slab_virial:
        return dens.density_pass, force.force_pass, force.force_pass_virial, force.force_pass_slab_virial
    return dens.density_pass, force.force_pass, force.force_pass_virial
