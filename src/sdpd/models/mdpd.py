"""Many-body DPD (Warren, Phys. Rev. E 68, 066702 (2003); review Sec. 3 "MDPD").

Conservative force on i from j (e_ij = r_ij / r_ij, r_ij = r_i - r_j):

    F^C_ij = A_ij w^C(r_ij) e_ij + B (rhobar_i + rhobar_j) w_d(r_ij) e_ij
    w^C = 1 - r/r_c (r < r_c),   w_d = 1 - r/r_d (r < r_d),   r_d < r_c

with A_ij < 0 (attraction, long range) and B > 0 (density-dependent repulsion, short range).
The local density excludes the particle itself,

    rhobar_i = sum_{j != i} w_rho(r_ij),
    w_rho = 15/(2 pi r_d^3) (1 - r/r_d)^2  (3D),   6/(pi r_d^2) (1 - r/r_d)^2  (2D),

normalised so that int w_rho d^D r = 1 (3D: 4 pi r_d^3 int_0^1 u^2 (1-u)^2 du = 2 pi r_d^3/15).
The B term is the force of the one-body self energies psi_i = (pi r_d^4/30) B rhobar_i^2 in 3D
(Warren 2003, Eq. (5)): -d/dr_i sum_k psi_k = B sum_j (rhobar_i + rhobar_j) w_d e_ij since
w_rho'(r) = -(15/(pi r_d^4)) w_d; the same conventions are used by HOOMD-blue's
``SquareDensity`` and LAMMPS's ``pair_style mdpd``.  B must be the same for every type pair,
otherwise the force is not conservative (Warren, PRE 87, 045303 (2013)).  Dissipative and
random forces are those of DPD (:mod:`sdpd.models.dpd`) with w^R = w^C.

Warren's liquid: A = -40, B = 25, r_d = 0.75, r_c = 1, k_B T = 1, gamma = 4.5 coexists with an
almost empty vapour at a liquid density of about 6.

Engine plumbing: the model's ``kernel`` is a :class:`~sdpd.models.dpd.PairWeight` with support
h = r_d for the density pass (shape (1-u)^2, W0 = 0: no self term) and rc = r_c for the force pass;
its F(r) = w_d(r) is handed to the pair function as ``fk``, which computes w^C itself.
``aux[:, 0]`` = rhobar_i, ``aux[:, 1]`` = type index.  Up to three types :func:`mdpd_pair` with
the pair parameters in the parameter tuple; more types (up to ``sdpd.models.dpd.MAX_TYPES``):
:func:`mdpd_pair_table` with the (A_ij, gamma_ij, sigma_ij) pair table of
:meth:`~sdpd.models.dpd.DPD.pair_table` (row t_i * n_types + t_j), as DPD.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from .dpd import (_CODE, _INV_RC, _NT, _TA, _TG, _TS, DPD, PairWeight, _check_scalar, _single_type_params,
                  dpd_thermostat, dpd_thermostat_table, dpd_weight)
from ..physics import FASTMATH

__all__ = ["ManyBodyDPD", "mdpd_pair", "mdpd_pair_table", "mdpd_density_shape", "mdpd_density_norm"]

_B = 14  # slot of B in the parameter tuple (the other slots: sdpd.models.dpd)


@nb.njit(cache=True, inline="always", fastmath=False)
def mdpd_density_shape(u):
    """(1 - u)^2 for u < 1, u = r / r_d: the shape of Warren's density weight w_rho."""
    t = max(1.0 - u, 0.0)
    return t * t


def mdpd_density_norm(r_d: float, dim: int) -> float:
    """Prefactor of w_rho: 15/(2 pi r_d^3) in 3D, 6/(pi r_d^2) in 2D (int w_rho d^D r = 1)."""
    return 15.0 / (2.0 * math.pi * r_d ** 3) if dim == 3 else 6.0 / (math.pi * r_d ** 2)


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def mdpd_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Many-body DPD pair force on i from j, up to three types, the pair parameters in the
    parameter tuple (contract: sdpd.models.base; layout: sdpd.models.dpd); fk = w_d(r)."""
    ka = 0
    code = p[_CODE]
    ntypes = code - 8.0 if code >= 8.0 else code
    if ntypes != 1.0:
        ti = int(aux[i, 1])
        tj = int(aux[j, 1])
        lo = min(ti, tj)
        hi = max(ti, tj)
        ka = 2 * ((lo * (5 - lo)) // 2 + hi)
    wc = 1.0 - r * p[_INV_RC]  # r < r_c in the force pass
    ex, ey, ez, fdx, fdy, fdz, frx, fry, frz = dpd_thermostat(p, ka, wc, dx, dy, dz, r, vx, vy, vz, key)
    c = p[ka] * wc + p[_B] * (aux[i, 0] + aux[j, 0]) * fk
    return c * ex, c * ey, c * ez, fdx, fdy, fdz, frx, fry, frz


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def mdpd_pair_table(p, aux, tab, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Many-body DPD pair force on i from j, any number of types: A_ij, gamma_ij, sigma_ij from
    row t_i * n_types + t_j of the pair table (types in aux[:, 1]); fk = w_d(r)."""
    k = int(aux[i, 1]) * int(p[_NT]) + int(aux[j, 1])
    dist = 0 if p[_CODE] < 8.0 else 1
    wc = 1.0 - r * p[_INV_RC]  # r < r_c in the force pass
    ex, ey, ez, fdx, fdy, fdz, frx, fry, frz = dpd_thermostat_table(tab[k, _TG], tab[k, _TS], dist, wc,
                                                                    dx, dy, dz, r, vx, vy, vz, key)
    c = tab[k, _TA] * wc + p[_B] * (aux[i, 0] + aux[j, 0]) * fk
    return c * ex, c * ey, c * ez, fdx, fdy, fdz, frx, fry, frz


class ManyBodyDPD(DPD):
    """Many-body DPD of Warren (2003) on the shared pair engine.

    Parameters
    ----------
    params : DPDParameters, optional
        Per-type-pair ``A`` [energy/length] (attractive for A < 0) and ``gamma`` [mass/time], keys
        ("A", "gamma"); or give ``A`` and ``gamma`` for a single type.
    B : float
        Density-dependent repulsion [energy length^(D-1)], > 0, the same for every pair.
    r_d : float
        Range of the repulsion and of the density weight [length], 0 < r_d < rc (Warren: 0.75).
    kT, rc, dim, distribution, table : as :class:`~sdpd.models.dpd.DPD`.
    """

    pair_functions = (mdpd_pair, mdpd_pair_table)
    uses_density = True
    param_keys = ("A", "gamma")

    def __init__(self, params=None, B=25.0, r_d=0.75, kT=1.0, rc=1.0, dim=3, A=None, gamma=None,
                 distribution="uniform", table=None):
        name = type(self).__name__
        if params is None:
            params = _single_type_params(self.param_keys, {"A": A, "gamma": gamma}, name)
        elif A is not None or gamma is not None:
            raise ValueError(f"{name}: give either params or A/gamma, not both")
        super().__init__(params, kT=kT, rc=rc, dim=dim, distribution=distribution, table=table)
        self.B = _check_scalar(name, "B", B, positive=True)
        r_d = _check_scalar(name, "r_d", r_d, positive=True)
        if not r_d < self.rc:
            raise ValueError(f"{name}: r_d must be smaller than rc = {self.rc}, got {r_d}")
        self.r_d = r_d
        self.kernel = PairWeight(self.rc, dim, h=r_d, shape_w=mdpd_density_shape, shape_f=dpd_weight,
                                 w_norm=mdpd_density_norm(r_d, dim), f_norm=1.0, w0=0.0)

    def parameters(self, dt: float) -> np.ndarray:
        p = super().parameters(dt)
        p[_B] = self.B
        return p

    def particle_fields(self, state, d, out=None):
        """aux[:, 0] = rhobar_i (the density pass, no self term), aux[:, 1] = type index."""
        n = state.N
        if out is None or out.shape != (n, 2):
            self._check_types(state)
            out = np.empty((n, 2))
        out[:, 0] = d
        if self.n_types > 1:
            out[:, 1] = state.type
        return out

    def pressures(self, state, d):
        """Warren's fitted EOS (3D, single type): p = rho kT + alpha A rho^2
        + 2 alpha B r_d^4 (rho^3 - c rho^2 + d), alpha = 0.101, c = 4.16, d = 18, at rho = rhobar_i
        (an estimate; nan otherwise)."""
        if self.n_types != 1 or state.dim != 3:
            return np.full(state.N, np.nan)
        A = self.params.table("A")[0, 0]
        rho = np.asarray(d, dtype=np.float64)
        al = 0.101
        return rho * self.kT + al * A * rho ** 2 + 2 * al * self.B * self.r_d ** 4 * (rho ** 3 - 4.16 * rho ** 2 + 18.0)

    def timestep_limits(self, state, forces=None, d=None, vmax=None, amax=None) -> dict:
        """As :meth:`DPD.timestep_limits`, with the B repulsion's stiffness added to ``|A|``: a particle
        at density rhobar feels 2 B rhobar / r_d per neighbour inside r_d.  The density is the box
        mean or Warren's liquid density 6, whichever is larger (a slab's box mean is too low)."""
        D = state.dim
        n = max(state.number_density, 6.0)
        vol = (4.0 / 3.0 * math.pi if D == 3 else math.pi)
        nc, nd = n * vol * self.rc ** D, n * vol * self.r_d ** D
        m = float(state.mass.min())
        amax = abs(self.params.table("A")).max()
        stiff = amax / self.rc * nc + 2.0 * self.B * n / self.r_d * nd
        omega = math.sqrt(max(stiff, 1e-300) / D / m)
        gmax = max(self.params.table("gamma").max(), 1e-300)
        friction = gmax * 2.0 / ((D + 1) * (D + 2)) * nc / (D * m)
        out = {"acoustic": 0.6 / omega, "viscous": 0.5 / friction, "force": math.inf}
        out["limit"] = min(out["acoustic"], out["viscous"])
        return out

    def to_dict(self) -> dict:
        d = super().to_dict()
        d.update({"type": "mdpd", "B": self.B, "r_d": self.r_d})
        return d

    def __repr__(self):
        return (f"ManyBodyDPD(types={self.params.type_names}, B={self.B}, r_d={self.r_d}, kT={self.kT}, "
                f"rc={self.rc}, dim={self.dim})")
