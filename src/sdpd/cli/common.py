"""What the subcommands share: the output-folder file list, ``UserError``, loading a case
(file or built-in name, with the command-line overrides), the numba thread count, and the checks
on the output folder.
"""
from __future__ import annotations

import os

from ..config.cases import CASES, DEFAULT_CASE
from ..config import CaseError, set_override, validate_case

__all__ = ["OUTPUTS", "UserError", "load_raw", "resolve_case", "set_threads", "check_out", "prepare_out"]


OUTPUTS = {
    "case.toml": "the resolved case (every default filled in): `sdpd run DIR/case.toml` repeats the run",
    "thermo.csv": "thermo table every output.thermo_period steps: step, time, kT, kinetic_energy, "
                  "px/py/pz, the angular momentum Lz (Lx/Ly/Lz in 3D), P_total and its "
                  "kinetic/conservative/dissipative/random parts, Pxy, Pyx, "
                  "P_eos_mean, rho_mean/std/min/max; in a flow (walls, reverse Poiseuille forcing, "
                  "Lees-Edwards) kT, kinetic_energy and px/py/pz are the fluid's, kT about the local "
                  "mean flow, and kT_all, kinetic_energy_all, px_all/py_all/pz_all cover every particle",
    "trajectory.gsd": "HOOMD-schema GSD frames every output.trajectory_period steps (sorted by id; "
                      "log/particles/id, log/particles/density, log/sdpd/<thermo>)",
    "final_state.npz": "exact final state with its per-particle fields (float64, sorted by id; sdpd.io.read_state)",
    "final_state.gsd": "the final state as a one-frame double-precision GSD file",
    "run.json": "the run id and status (written at the start, status running, and at the end); "
                "performance and summary: N, steps, compile_seconds, build_seconds and run_seconds "
                "(the last two without compilation), steps/s and us per particle-step of the run "
                "time, final thermo, mean kT over the second half, the resume command after a signal",
    "run.log": "human-readable log: resolved parameters, derived quantities, progress, "
               "checkpoints, restarts, errors",
    "checkpoint.h5": "checkpoint (HDF5) every output.checkpoint_period steps, at the end and on "
                     "SIGINT/SIGTERM: `sdpd run --restart DIR/checkpoint.h5` continues bit-identically",
    "trajectory.h5": "H5MD trajectory every output.h5md_period steps (h5py; /particles/all/..., "
                     "/observables/...)",
    "particles.pvd": "ParaView time index of particles_<step>.vtu, every output.vtk_period steps",
    "last_frame.gsd": "only after a guard stopped the run: the offending state",
    "profile.csv": "with [profile] bins > 0: time-averaged slab profile along y (rho, vx, vy, kT, "
                   "kinetic sxy, each with a block-average error; vx_exact = the analytic profile)",
    "wall_forces.csv": "with [walls]: force of the fluid on each wall every walls.force_period steps "
                       "(columns Fx_<wall>, Fy_<wall>, Fz_<wall> per wall)",
    "wall_torques.csv": "with curved [walls]: torque of the fluid on each wall about its centre "
                        "(columns Tx_<wall>, Ty_<wall>, Tz_<wall>)",
    "radial_profile.csv": "with curved [walls] and [profile] bins > 0: time-averaged u_r, u_theta, "
                          "u_axis in rings about the first cylinder's axis, with block-average errors; "
                          "u_theta_exact = the Taylor-Couette profile where it applies",
    "temperature_profile.csv": "with [thermal] profile_bins > 0: particle temperature T_i and kinetic "
                               "temperature per slab along x at the end of the run",
    "bodies.csv": "with free rigid bodies: one row per body every walls.force_period steps (position, "
                  "velocity, orientation, angular velocity, force, torque)",
    "chains.csv": "with [chains]: one row per chain every chains.log_period steps (R_g^2, end-to-end "
                  "vector, longest bond, first Rouse mode)",
}


class UserError(Exception):
    pass


def load_raw(arg):
    import tomllib
    if arg is None:
        return tomllib.loads(CASES[DEFAULT_CASE]), f"built-in case {DEFAULT_CASE!r}"
    if os.path.isfile(arg):
        try:
            with open(arg, "rb") as f:
                data = tomllib.load(f)
        except tomllib.TOMLDecodeError as exc:
            raise CaseError(f"{arg}: not valid TOML: {exc}") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise CaseError(f"{arg}: cannot read the case file ({exc})") from None
        from ..config.toml_io import file_relative_paths, refuse_empty
        refuse_empty(data, arg)
        file_relative_paths(data, os.path.dirname(arg))  # system.from: relative to the case file
        return data, arg
    if arg in CASES:
        return tomllib.loads(CASES[arg]), f"built-in case {arg!r}"
    raise UserError(f"{arg}: no such case file, and not a built-in case ({', '.join(CASES)})")


def resolve_case(args):
    data, source = load_raw(args.case)
    overrides = list(args.set)
    for flag, key in (("steps", "integrator.steps"), ("threads", "threads"), ("seed", "seed"),
                      ("dt", "integrator.dt"), ("checkpoint_period", "output.checkpoint_period")):
        value = getattr(args, flag)
        if value is not None:
            overrides.append(f"{key}={value!r}")
    for item in overrides:
        set_override(data, item)
    case = validate_case(data, source)  # the file's own output.dir is checked too
    if args.out is not None:
        case["output"]["dir"] = args.out
    return case, source


def set_threads(n, source=None):
    """Set numba's thread count to ``n`` (0: all) with :func:`sdpd.set_num_threads` and return
    it; a count numba cannot use is a :class:`CaseError` naming ``source`` (the case file, or
    the flag that set the count)."""
    from ..simulation import set_num_threads
    try:
        return set_num_threads(n)
    except (TypeError, ValueError) as exc:
        where = f"{source}: " if source else ""
        raise CaseError(f"{where}threads: {str(exc).removeprefix('set_num_threads: ')}") from None


def check_out(out, overwrite):
    """The earlier outputs in ``out`` (UserError if there are some and not ``overwrite``)."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise UserError(f"output folder {out!r} exists and is not a folder")
    present = [name for name in OUTPUTS if os.path.exists(os.path.join(out, name))]
    if present and not overwrite:
        raise UserError(f"output folder {out!r} already holds a run ({', '.join(present)}); "
                        f"pass --overwrite, or choose another folder with --out DIR")
    return present


def prepare_out(out, overwrite):
    present = check_out(out, overwrite)
    os.makedirs(out, exist_ok=True)
    for name in present:
        os.remove(os.path.join(out, name))
    if "particles.pvd" in present:
        import glob
        for path in glob.glob(os.path.join(glob.escape(out), "particles_*.vtu")):
            os.remove(path)
