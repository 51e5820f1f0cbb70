"""The case-file schema: every key of every table, with its type, default, unit and allowed values.

Adding a key to a table is one edit here: a ``Key(...)`` entry in :data:`TOP`, :data:`SCHEMA`,
:data:`EOS_PARAMS` or :data:`ARRAY_TABLES` (the keys of each entry of an array of tables such
as ``[[walls.cylinder]]``); for the DPD family (``model.type`` dpd, mdpd, dpde) in
:data:`DPD_SYSTEM` ([system]), :data:`DPD_MODELS` ([model], per type) or :data:`PAIR_KEYS` (the
entries of ``[[model.pair]]``).  Validation (``validate.py``), the TOML output and ``sdpd run --help``
(``toml_io.py``) read these tables; a key that needs checks against other keys gets them in
``validate.py``, and a key that builds something is read in ``build.py`` (or ``sdpd.config.flows``
for [walls], [flow], [profile]).
"""
from __future__ import annotations

__all__ = ["CaseError", "Key", "TOP", "SCHEMA", "EOS_PARAMS", "ARRAY_TABLES", "MODEL_TYPES", "DPD_MODELS",
           "DPD_SYSTEM", "PAIR_KEYS", "SDPD_ONLY_TABLES"]


class CaseError(ValueError):
    """A problem with a case file; the message names the key path (e.g. ``model.eta``)."""


class Key:
    """One case-file key: kind in {"int", "float", "str", "bool", "ints", "floats", "strs"}, default,
    unit, doc ("floats": an array of numbers, e.g. a position; "strs": an array of names)."""

    def __init__(self, kind, default, doc, unit="", choices=None, minimum=None, exclusive=False,
                 maximum=None):
        self.kind, self.default, self.doc, self.unit = kind, default, doc, unit
        self.choices, self.minimum, self.exclusive, self.maximum = choices, minimum, exclusive, maximum

    def describe_type(self):
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        s = {"int": "an integer", "float": "a number", "str": "a string", "bool": "true or false",
             "ints": "an integer or a list of integers", "floats": "an array of numbers",
             "strs": "an array of names (letters, digits, _)"}[self.kind]
        lo, hi = self.minimum, self.maximum
        if lo is not None and hi is not None:
            s += f" in {'(' if self.exclusive else '['}{lo}, {hi}]"
        elif lo is not None:
            s += f" {'>' if self.exclusive else '>='} {lo}"
        return s


_LATTICE_DIM = {"sc": 3, "fcc": 3, "square": 2, "hexagonal": 2}
_KERNEL_NAMES = ("lucy", "cubic", "quintic", "wendland_c2", "wendland_c4", "wendland_c6")
_VISC = "mass/(length^(D-2) time)"

#: [system] keys of every model: start from a file instead of a lattice (docs/io.md, "Starting
#: from a file")
_FROM_KEYS = {
    "from": Key("str", None, "start from the particles of this file instead of a lattice: a GSD frame "
                "(.gsd), a LAMMPS data file (.data, .lmp, .lammps, data.<name>), sdpd's final_state.npz "
                "or a plain .npz (position, box, ...) or an sdpd checkpoint (.h5, its particles only); "
                "relative to the case file's folder. The box, N, the dimension and the types come from "
                "the file; the mean spacing is Delta = (V/N)^(1/D); masses and velocities from the file "
                "where it has them (else rho0 Delta^D, or system.mass, and Maxwell-Boltzmann at model.kT "
                "with the case seed); not with the lattice keys, nor with [walls] or [flow] (use "
                "sdpd run --restart to continue such a run)"),
    "frame": Key("int", -1, "with system.from a GSD file: the frame index (-1 = the last; negative "
                 "counts from the end)"),
    "atom_style": Key("str", None, "with system.from a LAMMPS data file: its atom style (columns of "
                      "the Atoms section); default the '# style' hint after 'Atoms'",
                      choices=("atomic", "sph")),
}

TOP = {
    "title": Key("str", "", "free text describing the case"),
    "seed": Key("int", 1, "seed of the pair noise and of the initial velocities", minimum=0,
                maximum=2 ** 63 - 1),
    "threads": Key("int", 0, "numba threads; 0 = all cores available", minimum=0),
}

SCHEMA = {
    "units": {
        "length": Key("str", None, "physical size of one internal length unit L0, e.g. \"1 um\"; with "
                      "mass and time it lets every numeric key with a unit be given as a quantity, "
                      "e.g. model.eta = \"0.85 mPa*s\" (docs/walls-and-flows.md, \"Physical units in case "
                      "files\"); a plain number stays in internal units", "length"),
        "mass": Key("str", None, "physical size of one internal mass unit M0, e.g. \"9.965e-16 kg\" "
                    "(rho0 Delta^D makes rho0 = 1)", "mass"),
        "time": Key("str", None, "physical size of one internal time unit T0, e.g. \"1 us\"; energy "
                    "E0 = M0 L0^2/T0^2, temperatures are k_B T in E0", "time"),
        "temperature": Key("str", None, "the physical temperature of the fluid, e.g. \"300 K\", for "
                           "the run's report (thermal velocity); it sets nothing (model.kT does)",
                           "temperature"),
        "thickness": Key("str", None, "2D only: the slab thickness h; a 3D quantity (kg/m^3, Pa*s, "
                         "Pa) given in a 2D case is multiplied by h", "length"),
    },
    "system": {
        "dimension": Key("int", None, "2 or 3; default: from the lattice (3 if no lattice given)",
                         choices=(2, 3)),
        "lattice": Key("str", None, "initial lattice; default sc (3D) or square (2D)",
                       choices=tuple(_LATTICE_DIM)),
        "n": Key("ints", 20, "unit cells per axis (one number, or one per axis)", minimum=1),
        "spacing": Key("float", 1.0, "mean particle spacing Delta; m = rho0 Delta^D", "length",
                       minimum=0, exclusive=True),
        "rho0": Key("float", 1.0, "reference mass density", "mass/length^D", minimum=0, exclusive=True),
        **_FROM_KEYS,
    },
    "eos": {
        "type": Key("str", "tait", "equation of state P(rho) (docs/model.md)",
                    choices=("tait", "linear", "ideal_gas")),
    },
    "kernel": {
        "name": Key("str", "wendland_c4", "smoothing kernel (docs/model.md; docs/io.md, \"Pairing\", "
                    "for which kernels and supports pair)", choices=_KERNEL_NAMES),
        "rc": Key("float", None, "support radius (give rc or rc_over_spacing)", "length",
                  minimum=0, exclusive=True),
        "rc_over_spacing": Key("float", 2.5, "support radius in units of the spacing Delta", "",
                               minimum=0, exclusive=True),
    },
    "model": {
        "type": Key("str", "sdpd", "the pair model: sdpd = isothermal SDPD (non-isothermal with "
                    "[thermal] enabled), dpd = Groot-Warren DPD, mdpd = Warren's many-body DPD, dpde = "
                    "energy-conserving DPD (docs/dpd.md); each type takes its own keys (below)",
                    choices=("sdpd", "dpd", "mdpd", "dpde")),
        "eta": Key("float", 1.0, "shear viscosity", _VISC, minimum=0),
        "zeta": Key("float", 0.0, "bulk viscosity", _VISC, minimum=0),
        "kT": Key("float", 0.01, "thermal energy k_B T (0 = no noise, deterministic SPH); "
                  "also the initial Maxwell-Boltzmann temperature", "energy", minimum=0),
        "noise": Key("str", "vector", "random-force construction: vector = (C), matrix = (A) "
                     "(docs/model.md)", choices=("vector", "matrix")),
        "distribution": Key("str", "uniform", "random numbers (docs/architecture.md)",
                            choices=("uniform", "gaussian")),
        "viscous": Key("str", "espanol_revenga", "viscous pair force: espanol_revenga = friction "
                       "a v_ij + b e_ij (e_ij . v_ij) (does not conserve angular momentum); central = "
                       "friction and noise along e_ij only (conserves angular momentum; bulk viscosity "
                       "fixed at (D+2) eta/D, so zeta must be 0 and noise does not apply); spin = the "
                       "Espanol-Revenga friction on the velocity at the pair midpoint, with a spin per "
                       "particle (conserves angular momentum; isothermal only; docs/model.md)",
                       choices=("espanol_revenga", "central", "spin")),
        "spin_inertia": Key("float", 0.5, "c of the moment of inertia I = c m Delta^2 of the spin "
                            "model (model.viscous = \"spin\" only)", minimum=0, exclusive=True),
    },
    "integrator": {
        "dt": Key("float", 0.01, "time step (checked against docs/model.md)", "time",
                  minimum=0, exclusive=True),
        "lam": Key("float", 0.5, "Groot-Warren lambda (0.5 = velocity Verlet; docs/model.md)",
                   minimum=0, maximum=1),
        "steps": Key("int", 1000, "number of time steps", minimum=0),
        "dt_policy": Key("str", "refuse", "when dt exceeds the time-step limits of docs/model.md",
                         choices=("refuse", "warn", "ignore")),
    },
    "neighbors": {
        "skin": Key("float", None, "Verlet skin; default 0.05 rc (DPD models: chosen from dt and the thermal speed)", "length", minimum=0),
    },
    "thermal": {
        "enabled": Key("bool", False, "non-isothermal SDPD (docs/thermal.md) instead "
                       "of isothermal; [model] eta, zeta, distribution apply, [model] kT sets the initial "
                       "velocities"),
        "form": Key("str", "energy", "evolved thermal variable: internal energy or entropy",
                    choices=("energy", "entropy")),
        "relation": Key("str", "tait_thermal", "fundamental relation of a particle (docs/thermal.md): "
                        "tait_thermal = the [eos] liquid + C T; ideal_gas ignores [eos]",
                        choices=("tait_thermal", "ideal_gas")),
        "cv": Key("float", 100.0, "tait_thermal: heat capacity per unit mass (C = cv m); ideal_gas: "
                  "per molecule in units of kB", "energy/(temperature mass) or kB", minimum=0,
                  exclusive=True),
        "molecular_mass": Key("float", 0.01, "ideal_gas: molecular mass m_mol (N_m = m/m_mol)", "mass",
                              minimum=0, exclusive=True),
        "kappa": Key("float", 1.0, "thermal conductivity", "energy/(length^(D-2) time temperature)",
                     minimum=0),
        "kB": Key("float", 1.0, "Boltzmann constant (temperatures in energy units when 1)",
                  "energy/temperature", minimum=0, exclusive=True),
        "kB_corrections": Key("bool", True, "include the O(kB/C) terms (docs/thermal.md)"),
        "kB_measure": Key("str", "ER", "equilibrium-measure convention (docs/thermal.md)",
                          choices=("ER", "energy")),
        "noise": Key("str", "vector", "random force: vector = construction (C) of docs/model.md, review = review "
                     "Eqs. (3)-(5)", choices=("vector", "review")),
        "fluctuations": Key("bool", True, "false: deterministic limit kB -> 0 (no noise, no kB terms)"),
        "T0": Key("float", None, "initial particle temperature; default model.kT / kB", "temperature",
                  minimum=0, exclusive=True),
        "T_hot": Key("float", None, "if set, particles with x < L_x/2 start at T_hot (a temperature "
                     "step; the rest at T0)", "temperature", minimum=0, exclusive=True),
        "profile_bins": Key("int", 0, "bins of the temperature profile along x written to "
                            "temperature_profile.csv at the end; 0 = none", minimum=0),
    },
    "walls": {
        "type": Key("str", "none", "frozen-particle walls (docs/walls-and-flows.md): channel "
                    "= two planar walls normal to y; system.n then counts the fluid cells and the wall "
                    "layers are added on both sides; curved = the cylinders and spheres of the "
                    "[[walls.cylinder]] / [[walls.sphere]] entries, cut from the lattice of [system]; "
                    "bodies = free rigid spheres (discs in 2D) of the [[walls.body]] entries that move "
                    "with the fluid (docs/colloids.md)",
                    choices=("none", "channel", "curved", "bodies")),
        "layers": Key("int", None, "channel: wall layers per wall; default ceil(rc/spacing) (thickness "
                      ">= rc)", minimum=1),
        "velocity_lo": Key("float", 0.0, "x velocity of the lower wall", "length/time"),
        "velocity_hi": Key("float", 0.0, "x velocity of the upper wall (Couette flow)", "length/time"),
        "beta_max": Key("float", 8.0, "cap of the Morris no-slip factor beta = 1 + d_wall/d_fluid",
                        minimum=1),
        "noise": Key("str", "fdt", "random force on fluid-wall pairs: fdt = scaled by sqrt(beta) "
                     "(fluctuation-dissipation with the wall as a reservoir), none = friction only",
                     choices=("fdt", "none")),
        "force_period": Key("int", 10, "steps between rows of wall_forces.csv (force of the fluid on "
                            "each wall; with bodies: bodies.csv, one row per body); 0 = none", minimum=0),
        "contact_stiffness": Key("float", 0.0, "bodies: contact repulsion k (range - gap) between bodies "
                                 "closer than walls.contact_range; 0 = none", "force/length", minimum=0),
        "contact_range": Key("float", None, "bodies: the surface gap below which the contact force acts; "
                             "default system.spacing", "length", minimum=0, exclusive=True),
        "balance_forces": Key("bool", True, "bodies: the fluid carries minus the bodies' total external "
                              "force as a uniform body force, so that the periodic system does not "
                              "accelerate (sedimentation)"),
    },
    "flow": {
        "body_force": Key("float", 0.0, "acceleration g along x on the fluid (force per unit mass; "
                          "docs/walls-and-flows.md)", "length/time^2"),
        "forcing": Key("str", "uniform", "uniform = g everywhere; reverse_poiseuille = +g for y < L_y/2, "
                       "-g above (docs/walls-and-flows.md, periodic box without walls)",
                       choices=("uniform", "reverse_poiseuille")),
        "shear_rate": Key("float", 0.0, "Lees-Edwards shear rate du_x/dy of the periodic box "
                          "(docs/walls-and-flows.md); 0 = ordinary periodic box", "1/time"),
        "initial_shear": Key("bool", True, "with shear_rate: start from u_x = shear_rate (y - L_y/2)"),
    },
    "chains": {
        "number": Key("int", 0, "polymer chains grown as self-avoiding walks over the fluid lattice; their "
                      "particles become the beads, bonded along the chain (docs/polymers.md); 0 = none",
                      minimum=0),
        "beads": Key("int", 16, "beads per chain", minimum=2),
        "bond": Key("str", "fene", "the spring between consecutive beads: fene = -(k/2) r_max^2 ln(1 - "
                    "(r/r_max)^2), harmonic = (k/2)(r - r0)^2, wormlike = Marko-Siggia with model.kT, "
                    "persistence_length and contour length r_max", choices=("fene", "harmonic", "wormlike")),
        "k": Key("float", 1.0, "spring constant (fene, harmonic)", "energy/length^2", minimum=0),
        "r_max": Key("float", 2.0, "maximum bond length: FENE R0, the worm-like contour length (must "
                     "exceed the lattice spacing)", "length", minimum=0, exclusive=True),
        "r0": Key("float", 0.0, "rest length of the harmonic spring", "length", minimum=0),
        "persistence_length": Key("float", 1.0, "persistence length p of the worm-like spring", "length",
                                  minimum=0, exclusive=True),
        "angle_k": Key("float", 0.0, "bending constant of the harmonic angle (k/2)(theta - theta0)^2 at "
                       "each inner bead; 0 = no angles", "energy", minimum=0),
        "theta0": Key("float", 3.141592653589793, "rest angle in radians (pi = straight)", minimum=0),
        "wca_epsilon": Key("float", 0.0, "excluded volume between beads: the WCA repulsion 4 eps [(sigma/r)^12 - "
                           "(sigma/r)^6] + eps for r < 2^(1/6) sigma, bead pairs only, thermo column P_ev "
                           "(docs/polymers.md); 0 = none (the SDPD pressure alone keeps beads apart)", "energy",
                           minimum=0),
        "wca_sigma": Key("float", 1.0, "sigma of the WCA repulsion between beads", "length", minimum=0,
                         exclusive=True),
        "log_period": Key("int", 100, "steps between rows of chains.csv (per chain: R_g^2, end-to-end "
                          "vector, longest bond, first Rouse mode); 0 = none", minimum=0),
    },
    "viscoelastic": {
        "relaxation_time": Key("float", 0.0, "lambda of the Oldroyd-B fluid (docs/viscoelastic.md): each particle "
                               "carries a conformation tensor and the polymer stress; model.eta is then the "
                               "solvent viscosity eta_s; 0 = a Newtonian fluid", "time", minimum=0),
        "eta_p": Key("float", None, "polymer viscosity of the deterministic Oldroyd-B fluid (no noise on the "
                     "conformation); give this or n_dumbbells", _VISC, minimum=0, exclusive=True),
        "n_dumbbells": Key("float", None, "N_p, dumbbells per particle, of the fluctuating fluid: the "
                           "conformation noise at model.kT, eta_p = N_p rho0/m kT lambda", minimum=0, exclusive=True),
    },
    "profile": {
        "bins": Key("int", 0, "slabs along y of the profile written to profile.csv at the end "
                    "(density, velocity, temperature, kinetic stress, errors; vx_exact where the "
                    "flow has an analytic profile); 0 = none", minimum=0),
        "period": Key("int", 10, "steps between profile samples", minimum=1),
        "start_fraction": Key("float", 0.5, "samples from this fraction of the run on (the "
                              "start-up transient is left out)", minimum=0, maximum=1),
        "blocks": Key("int", 10, "blocks of samples for the error bars", minimum=2),
    },
    "guards": {
        "enabled": Key("bool", True, "run guards (docs/io.md, Guards); false = only the stop at a "
                       "non-finite velocity or force"),
        "max_displacement": Key("float", 1.0, "stop when a particle moves more than this in one step: "
                                "max |v| dt / Delta; 0 = off", "Delta", minimum=0),
        "max_kick": Key("float", 1.0, "stop when one step's force moves a particle more than this: "
                        "max |a| dt^2 / Delta; 0 = off", "Delta", minimum=0),
        "max_energy_growth": Key("float", 10.0, "stop when the kinetic energy grows by more than "
                                 "this factor in one step (above a floor of 1e-3 Delta/dt per "
                                 "particle); 0 = off", minimum=0),
        "density": Key("bool", True, "stop when a density leaves the EOS's valid range, or "
                       "density_range when the EOS declares none"),
        "density_range": Key("floats", [0.2, 5.0], "allowed rho/rho0 [lo, hi] for an EOS without a "
                             "declared valid range", "rho0"),
        "timestep": Key("bool", True, "check dt against the stability limits every step, as "
                        "integrator.dt_policy says"),
        "stop_distance": Key("float", 1e-6, "stop when two particles are closer than this (the pair "
                             "direction is then lost to rounding); 0 = off", "Delta", minimum=0),
        "pair_distance": Key("float", 0.3, "a particle with a partner closer than this is paired",
                             "Delta", minimum=0, exclusive=True),
        "paired_fraction": Key("float", 0.01, "warn (run log, status lines) when more than this "
                               "fraction of the particles is paired (SPH kernels); 0 = never",
                               minimum=0, maximum=1),
        "pair_period": Key("int", 500, "steps between the pair-distance checks (stop distance, "
                           "pairing); they also run before every checkpoint", minimum=1),
    },
    "output": {
        "dir": Key("str", "sdpd-output", "output folder (the CLI's --out overrides it)"),
        "thermo_period": Key("int", 10, "steps between rows of thermo.csv; 0 = none", minimum=0),
        "trajectory_period": Key("int", 100, "steps between frames of trajectory.gsd; 0 = none",
                                 minimum=0),
        "final_state": Key("bool", True, "write final_state.npz and final_state.gsd"),
        "h5md_period": Key("int", 0, "steps between frames of trajectory.h5 (H5MD); 0 = none",
                           minimum=0),
        "vtk_period": Key("int", 0, "steps between particles_<step>.vtu frames (ParaView; index "
                          "particles.pvd); 0 = none", minimum=0),
        "checkpoint_period": Key("int", 0, "steps between checkpoints (checkpoint.h5; one is "
                                 "always written at the end and on SIGINT/SIGTERM); 0 = none",
                                 minimum=0),
    },
}

#: the pair models of [model] type
MODEL_TYPES = ("sdpd", "dpd", "mdpd", "dpde")
#: the tables of SDPD models only; a DPD-family case (model.type dpd, mdpd, dpde) has none of them
SDPD_ONLY_TABLES = ("eos", "kernel", "thermal", "walls", "flow", "chains", "viscoelastic", "profile")

_DPD_KT = Key("float", 1.0, "k_B T of the thermostat (0 = no random force); also the initial "
              "Maxwell-Boltzmann temperature", "energy", minimum=0)
_DPD_RC = Key("float", 1.0, "cut-off radius r_c of the pair forces (w = 1 - r/r_c)", "length",
              minimum=0, exclusive=True)
_DPD_GAMMA = Key("float", None, "friction gamma_ij of every type pair not set in [[model.pair]] "
                 "(required unless every pair is)", "mass/time", minimum=0)
_DIST = SCHEMA["model"]["distribution"]

#: [system] of the DPD-family models: a box at a number density instead of a lattice
DPD_SYSTEM = {
    "box": Key("floats", None, "box edge lengths, 2 or 3 numbers (the dimension); required", "length"),
    "density": Key("float", 3.0, "number density n of the fluid: N = round(n V) particles, V the "
                   "filled volume (the box, or the slab)", "1/length^D", minimum=0, exclusive=True),
    "start": Key("str", "random", "initial positions: random = uniform (the usual DPD start; soft forces "
                 "allow overlaps), lattice = a simple-cubic (2D: square) grid of about n^(-1/D) spacing",
                 choices=("random", "lattice")),
    "mass": Key("float", 1.0, "particle mass m", "mass", minimum=0, exclusive=True),
    "types": Key("strs", ["A"], "particle type names (letters, digits, _), in the order of the type "
                 "indices"),
    "fractions": Key("floats", None, "number fractions of the types, one per name (normalised; counts by "
                     "largest remainder, types assigned to particles at random from the seed); default "
                     "equal"),
    "slab": Key("floats", None, "[lo, hi]: the particles fill only lo <= x_D < hi along the last axis (a "
                "liquid slab with two free surfaces); default the whole box", "length"),
    **_FROM_KEYS,
}

#: [model] keys of each DPD-family model (model.type); SCHEMA["model"] holds those of "sdpd"
DPD_MODELS = {
    "dpd": {
        "type": SCHEMA["model"]["type"],
        "kT": _DPD_KT,
        "rc": _DPD_RC,
        "a": Key("float", None, "conservative amplitude a_ij of every type pair not set in "
                 "[[model.pair]] (required unless every pair is)", "energy/length"),
        "gamma": _DPD_GAMMA,
        "distribution": _DIST,
    },
    "mdpd": {
        "type": SCHEMA["model"]["type"],
        "kT": _DPD_KT,
        "rc": _DPD_RC,
        "A": Key("float", None, "attraction A_ij (< 0 attracts) of every type pair not set in "
                 "[[model.pair]] (required unless every pair is)", "energy/length"),
        "B": Key("float", 25.0, "density-dependent repulsion B, the same for every pair (else the force "
                 "is not conservative)", "energy length^(D-1)", minimum=0, exclusive=True),
        "r_d": Key("float", 0.75, "range r_d of the repulsion and of the density weight; r_d < rc",
                   "length", minimum=0, exclusive=True),
        "gamma": _DPD_GAMMA,
        "distribution": _DIST,
    },
    "dpde": {
        "type": SCHEMA["model"]["type"],
        "kT": Key("float", 1.0, "k_B T of the initial Maxwell-Boltzmann velocities and (over kB) the "
                  "initial particle temperature T0", "energy", minimum=0, exclusive=True),
        "rc": _DPD_RC,
        "a": Key("float", None, "conservative amplitude a (required)", "energy/length"),
        "gamma": Key("float", None, "friction gamma (required)", "mass/time", minimum=0),
        "kappa": Key("float", 1.0, "mesoscopic thermal conductivity kappa", "energy temperature/time",
                     minimum=0),
        "heat_capacity": Key("float", 100.0, "heat capacity C of a particle (u = C T)",
                             "energy/temperature", minimum=0, exclusive=True),
        "kB": Key("float", 1.0, "Boltzmann constant", "energy/temperature", minimum=0, exclusive=True),
        "fluctuations": Key("bool", True, "false: no random force and no random heat flux"),
        "kB_corrections": Key("bool", True, "the friction factor 1 + d'_ij that makes exp(S/k_B) du stationary "
                              "at any C (docs/dpd.md); false: exact only for C >> kB"),
        "distribution": _DIST,
    },
}

#: the keys of an entry of [[model.pair]] for each model with per-type-pair parameters
PAIR_KEYS = {
    "dpd": {
        "types": Key("strs", None, "the two type names of the pair, e.g. [\"W\", \"O\"] (symmetric; "
                     "required)"),
        "a": Key("float", None, "a_ij of the pair; default model.a", "energy/length"),
        "gamma": Key("float", None, "gamma_ij of the pair; default model.gamma", "mass/time", minimum=0),
    },
    "mdpd": {
        "types": Key("strs", None, "the two type names of the pair (symmetric; required)"),
        "A": Key("float", None, "A_ij of the pair; default model.A", "energy/length"),
        "gamma": Key("float", None, "gamma_ij of the pair; default model.gamma", "mass/time", minimum=0),
    },
}

_ROUND_WALL = {
    "center": Key("floats", None, "centre (sphere) or a point of the axis (cylinder), D numbers; "
                  "default the box centre", "length"),
    "radius": Key("float", None, "radius R (required)", "length", minimum=0, exclusive=True),
    "thickness": Key("float", None, "wall thickness (>= rc); default 2 rc with the fluid inside, a "
                     "solid body with the fluid outside", "length", minimum=0, exclusive=True),
    "velocity": Key("floats", None, "translation velocity U, D numbers (a cylinder with the fluid "
                    "inside only along its axis; a spherical cavity cannot translate); default 0",
                    "length/time"),
    "name": Key("str", None, "the wall's particle type name and its wall_forces.csv columns; default "
                "<shape>_channel / _obstacle / _cavity (numbered when repeated)"),
}

# array tables: each entry of [[table.name]] is checked against its own keys ([[model.pair]]:
# against PAIR_KEYS of the case's model.type; here the union, for the help and the TOML output)
ARRAY_TABLES = {
    "model": {"pair": {**PAIR_KEYS["dpd"], "A": PAIR_KEYS["mdpd"]["A"]}},
    "walls": {
        "cylinder": {
            **_ROUND_WALL,
            "axis": Key("int", 2, "axis direction 0, 1, 2 (x, y, z); 2 in 2D", choices=(0, 1, 2)),
            "fluid": Key("str", "inside", "inside = a cylindrical channel (pipe, circular domain), "
                         "outside = an obstacle (rod, disc)", choices=("inside", "outside")),
            "angular_velocity": Key("float", 0.0, "rotation rate omega about +axis (right-handed)",
                                    "1/time"),
        },
        "body": {
            "center": Key("floats", None, "initial centre, D numbers; default the box centre", "length"),
            "radius": Key("float", None, "radius a: the lattice sites within a of the centre become the "
                          "body (required)", "length", minimum=0, exclusive=True),
            "velocity": Key("floats", None, "initial velocity, D numbers; default 0", "length/time"),
            "angular_velocity": Key("floats", None, "initial angular velocity: 3 numbers in 3D, 1 (about z) "
                                    "in 2D; default 0", "1/time"),
            "force": Key("floats", None, "constant external force on the body, D numbers (its weight "
                         "minus buoyancy for sedimentation); default 0", "force"),
            "fixed": Key("bool", False, "held in place (a drag measurement): its loads are logged, it "
                         "does not move"),
            "name": Key("str", None, "the body's particle type name; default body1, body2, ..."),
        },
        "sphere": {
            **_ROUND_WALL,
            "fluid": Key("str", "outside", "outside = a spherical obstacle, inside = a spherical cavity "
                         "(3D only)", choices=("inside", "outside")),
            "angular_velocity": Key("floats", None, "angular velocity Omega, 3 numbers; default 0",
                                    "1/time"),
        },
    },
}

EOS_PARAMS = {
    "tait": {
        "c0": Key("float", 10.0, "sound speed at rho0", "length/time", minimum=0, exclusive=True),
        "gamma": Key("float", 7.0, "Tait exponent", minimum=0, exclusive=True),
        "background_pressure": Key("float", 0.0, "background pressure P_b", "pressure"),
    },
    "linear": {
        "c": Key("float", 10.0, "sound speed", "length/time", minimum=0, exclusive=True),
        "background_pressure": Key("float", 0.0, "background pressure P_b", "pressure"),
    },
    "ideal_gas": {
        "kT0": Key("float", 1.0, "k_B T0 of the isotherm P = (rho/m_mol) k_B T0", "energy",
                   minimum=0, exclusive=True),
        "molecular_mass": Key("float", 1.0, "molecular mass m_mol", "mass", minimum=0, exclusive=True),
    },
}
