"""Excluded volume as a pair model: the Weeks-Chandler-Andersen repulsion (docs/polymers.md).

The Lennard-Jones potential cut at its minimum r_m = 2^(1/6) sigma and shifted to zero there
(Weeks, Chandler & Andersen, J. Chem. Phys. 54, 5237, 1971); with FENE bonds it is the
Kremer-Grest bead-spring chain (J. Chem. Phys. 92, 5057, 1990)::

    U(r) = 4 eps [(sigma/r)^12 - (sigma/r)^6] + eps            r < 2^(1/6) sigma, else 0
    F_ij = 24 eps [2 (sigma/r)^12 - (sigma/r)^6] / r  e_ij      (force on i from j, e_ij = r_ij/r)

Purely conservative: no friction and no noise (pair it with a thermostat, e.g.
:class:`sdpd.forces.LangevinForce`, or run it beside an SDPD solvent as a
:class:`sdpd.forces.PairForce`).  Per-type-pair ``epsilon`` [energy] and ``sigma`` [length], HOOMD
style; a pair with epsilon = 0 does not interact::

    params = DPDParameters(("A", "bead"), keys=("epsilon", "sigma"), nonnegative=("epsilon", "sigma"))
    params[("bead", "bead")] = dict(epsilon=1.0, sigma=1.0)
    params[("A", "A")] = params[("A", "bead")] = dict(epsilon=0.0, sigma=1.0)
    wca = WCARepulsion(params)

or ``WCARepulsion(epsilon=1, sigma=1)`` for one type.  The model's cut-off (the neighbour-list
radius) is the largest 2^(1/6) sigma_ij of an interacting pair; each pair is cut at its own.

``intermolecular=False`` drops the pairs of particles in different molecules (the ``molecule``
field that :meth:`sdpd.builders.Chains.apply` sets; particles without one, molecule -1, then
interact with nobody), as LAMMPS's ``neigh_modify exclude molecule/inter``: chains that do not
see one another, so a box of M chains samples M independent single-chain (infinitely dilute)
systems.

Engine contract (:mod:`sdpd.models.base`): ``uses_density = False``; the pair table row
t_i * n_types + t_j holds (epsilon, sigma^2, r_m^2, active) with active = 1 where epsilon > 0;
``aux[:, 0]`` the type index, ``aux[:, 1]`` the molecule index.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..physics import FASTMATH
from .base import PairModel
from .dpd import DPDParameters, PairWeight, _check_scalar

__all__ = ["WCARepulsion", "wca_pair", "wca_energy", "WCA_CUT"]

#: r_m / sigma = 2^(1/6): where the Lennard-Jones potential has its minimum and WCA is cut
WCA_CUT = 2.0 ** (1.0 / 6.0)
_NT, _INTER = 0, 1                     # parameter tuple: n_types, 1 = intermolecular pairs interact
_TE, _TS2, _TRC2, _TON = 0, 1, 2, 3    # pair-table columns


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def wca_pair(p, aux, tab, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """WCA force on i from j (contract: sdpd.models.base); all of it conservative."""
    k = int(aux[i, 0]) * int(p[_NT]) + int(aux[j, 0])
    r2 = r * r
    c = 0.0
    if tab[k, _TON] > 0.0 and r2 < tab[k, _TRC2] and (p[_INTER] > 0.0 or aux[i, 1] == aux[j, 1]):
        s6 = tab[k, _TS2] / r2
        s6 = s6 * s6 * s6
        c = 24.0 * tab[k, _TE] * s6 * (2.0 * s6 - 1.0) / r2
    return c * dx, c * dy, c * dz, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


def wca_energy(r, epsilon=1.0, sigma=1.0):
    """U(r) = 4 eps [(sigma/r)^12 - (sigma/r)^6] + eps for r < 2^(1/6) sigma, else 0 [energy]."""
    r = np.asarray(r, dtype=np.float64)
    s6 = (sigma / r) ** 6
    return np.where(r < WCA_CUT * sigma, 4.0 * epsilon * (s6 * s6 - s6) + epsilon, 0.0)


class WCARepulsion(PairModel):
    """The WCA repulsion between particles (module docstring) on the shared pair engine.

    Parameters
    ----------
    params : DPDParameters, optional
        Keys ``("epsilon", "sigma")`` per type pair, epsilon [energy] and sigma [length] >= 0;
        or give ``epsilon`` and ``sigma`` for a single type.
    dim : int
        2 or 3.
    intermolecular : bool
        False: only particles of the same molecule interact (module docstring).
    """

    uses_density = False
    uses_pair_table = True
    pair_function = wca_pair
    param_keys = ("epsilon", "sigma")

    def __init__(self, params=None, dim=3, epsilon=None, sigma=None, intermolecular=True):
        name = type(self).__name__
        if params is None:
            if epsilon is None or sigma is None:
                raise ValueError(f"{name}: give either params or both epsilon and sigma")
            params = DPDParameters(("A",), keys=self.param_keys, nonnegative=self.param_keys)
            params[("A", "A")] = dict(epsilon=epsilon, sigma=sigma)
        elif epsilon is not None or sigma is not None:
            raise ValueError(f"{name}: give either params or epsilon/sigma, not both")
        if not isinstance(params, DPDParameters):
            raise TypeError(f"{name}: params must be a DPDParameters, got {type(params).__name__}")
        if params.keys != self.param_keys:
            raise ValueError(f"{name}: params must have the keys {self.param_keys}, got {params.keys}")
        params.check_complete()
        eps, sig = params.table("epsilon"), params.table("sigma")
        if (eps < 0).any() or (sig < 0).any():
            raise ValueError(f"{name}: epsilon and sigma must be >= 0")
        on = eps > 0
        if on.any() and (sig[on] == 0).any():
            raise ValueError(f"{name}: a pair with epsilon > 0 needs sigma > 0")
        if not on.any():
            raise ValueError(f"{name}: no type pair has epsilon > 0 (the model would exert no force)")
        if not isinstance(intermolecular, bool):
            raise TypeError(f"{name}: intermolecular must be True or False, got {intermolecular!r}")
        self.params, self.intermolecular = params, intermolecular
        self.n_types = len(params.type_names)
        rc = _check_scalar(name, "cut-off", WCA_CUT * float(sig[on].max()), positive=True)
        self.kernel = PairWeight(rc, int(dim))
        n = self.n_types
        self._table = np.zeros((n * n, 4))
        self._table[:, _TE] = eps.reshape(-1)
        self._table[:, _TS2] = (sig ** 2).reshape(-1)
        self._table[:, _TRC2] = ((WCA_CUT * sig) ** 2).reshape(-1)
        self._table[:, _TON] = on.reshape(-1)

    def parameters(self, dt: float) -> np.ndarray:
        p = np.zeros(16)
        p[_NT] = self.n_types
        p[_INTER] = 1.0 if self.intermolecular else 0.0
        return p

    def pair_table(self, dt: float) -> np.ndarray:
        """(n_types^2, 4): epsilon, sigma^2, (2^(1/6) sigma)^2, active (module docstring)."""
        return self._table

    def particle_fields(self, state, d, out=None):
        """aux[:, 0] = type index, aux[:, 1] = molecule index (-1 without a molecule field)."""
        names = tuple(state.type_names)
        if names != self.params.type_names:
            raise ValueError(f"{type(self).__name__}: the state's types {names} differ from the model's "
                             f"{self.params.type_names}")
        if out is None or out.shape != (state.N, 2):
            out = np.empty((state.N, 2))
        out[:, 0] = state.type
        mol = state.extra.get("molecule")
        if mol is None and not self.intermolecular:
            raise ValueError(f"{type(self).__name__}(intermolecular=False) needs the 'molecule' field "
                             f"(sdpd.builders.Chains.apply sets it)")
        out[:, 1] = -1.0 if mol is None else mol
        return out

    def pressures(self, state, d):
        """No equation of state: nan."""
        return np.full(state.N, np.nan)

    def timestep_limits(self, state, forces=None, d=None, vmax=None, amax=None) -> dict:
        """dt <= 0.01 tau, tau = sigma_min sqrt(m_min/eps_max) [time] (``acoustic``): Kremer and Grest
        integrate their chains at dt = 0.006-0.013 tau.  No viscous or force limit."""
        on = self._table[:, _TON] > 0
        sig = float(np.sqrt(self._table[on, _TS2].min()))
        tau = sig * math.sqrt(float(state.mass.min()) / float(self._table[on, _TE].max()))
        out = {"acoustic": 0.01 * tau, "viscous": math.inf, "force": math.inf, "thermal": math.inf}
        out["limit"] = out["acoustic"]
        return out

    def energy(self, state) -> float:
        """Total WCA energy of the state [energy] (O(N^2) in numpy; for tests and small systems)."""
        x = state.x
        t = state.type
        mol = state.extra.get("molecule")
        total = 0.0
        for i in range(state.N - 1):
            dx = state.box.minimum_image(x[i] - x[i + 1:])
            r = np.sqrt((dx ** 2).sum(1))
            k = t[i] * self.n_types + t[i + 1:]
            e = wca_energy(r, self._table[k, _TE], np.sqrt(self._table[k, _TS2]))
            if not self.intermolecular:
                e = np.where(mol[i + 1:] == mol[i], e, 0.0)
            total += float(e.sum())
        return total

    def to_dict(self) -> dict:
        return {"type": "wca", "params": self.params.to_dict(), "dim": self.dim,
                "intermolecular": self.intermolecular}

    def __repr__(self):
        return f"WCARepulsion(types={self.params.type_names}, dim={self.dim}, intermolecular={self.intermolecular})"
