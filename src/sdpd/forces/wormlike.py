"""The worm-like-chain spring of Marko and Siggia: a bond potential of :class:`sdpd.forces.BondForce`.

Marko & Siggia's interpolation of the force-extension curve of a worm-like chain (Macromolecules
28, 8759 (1995), Eq. 7), with k_BT [energy], persistence length p [length] and contour length
L_c = ``r_max`` [length] of the segment a bond stands for, x = r / L_c:

    F(r) = (k_BT / p) [ 1 / (4 (1 - x)^2) - 1/4 + x ]             (the tension, > 0 for r > 0)
    U(r) = (k_BT L_c / p) [ 1 / (4 (1 - x)) - 1/4 - x/4 + x^2/2 ]   (U(0) = 0, dU/dr = F)
    f_ab = -F(r) r_ab / r

For small extension F = (3/2)(k_BT/p) x: the Gaussian spring of a segment with mean squared
length 2 p L_c (Kuhn length 2p).  It diverges as L_c is approached; a bond with r >= L_c stops
the run with :class:`sdpd.forces.bond_potentials.BondOverstretched`, as for FENE.  It is the
spring of the DNA and red-cell-membrane models in DPD (e.g. Fedosov, Caswell & Karniadakis,
Biophys. J. 98, 2215 (2010)).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..physics import FASTMATH
from .bond_potentials import _BY_NAME, BondedPotential, _add_central, _per_type, _require, _separation

__all__ = ["WormLikeBond"]


class WormLikeBond(BondedPotential):
    """Marko-Siggia worm-like-chain spring per bond type (module docstring for the equations).

    Parameters
    ----------
    kT : float or sequence
        The thermal energy k_BT that sets the entropic stiffness [energy], > 0.
    persistence_length : float or sequence
        p [length], > 0.
    r_max : float or sequence
        The contour length L_c of the segment [length], > 0; a bond must stay shorter.
    """

    arity = 2
    kind = "worm-like"

    def __init__(self, kT, persistence_length, r_max):
        self.kT, self.persistence_length, self.r_max = _per_type(
            "WormLikeBond", kT=kT, persistence_length=persistence_length, r_max=r_max)
        _require("WormLikeBond", "kT", self.kT, self.kT > 0.0, "> 0")
        _require("WormLikeBond", "persistence_length", self.persistence_length,
                 self.persistence_length > 0.0, "> 0")
        _require("WormLikeBond", "r_max", self.r_max, self.r_max > 0.0, "> 0")
        self.n_types = int(self.kT.size)

    def _loop(self, x, L, rows, types, f):
        return _wormlike_bonds(x, L, rows, types, self.kT / self.persistence_length, self.r_max, f)

    def to_dict(self) -> dict:
        return {"type": "wormlike", "kT": self.kT.tolist(),
                "persistence_length": self.persistence_length.tolist(), "r_max": self.r_max.tolist()}

    def __repr__(self):
        return (f"WormLikeBond(kT={self.kT.tolist()}, persistence_length={self.persistence_length.tolist()}, "
                f"r_max={self.r_max.tolist()})")


_BY_NAME["wormlike"] = WormLikeBond


@nb.njit(cache=True, fastmath=FASTMATH)
def _wormlike_bonds(x, L, rows, btype, stiff, r_max, f):
    """Worm-like bonds: adds f_ab = -(kT/p) [1/(4(1-x)^2) - 1/4 + x] r_ab / r, x = r/L_c, in list
    order.  Returns (energy, virial W (3, 3), bad): bad = the first bond with r >= L_c, in which
    case nothing was added to f, else -1."""
    W = np.zeros((3, 3))
    for q in range(rows.shape[0]):  # check first: no force at all when a bond is overstretched
        dx, dy, dz = _separation(x, L, rows[q, 0], rows[q, 1])
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        if not (r < r_max[btype[q]]):
            return 0.0, W, q
    e = 0.0
    for q in range(rows.shape[0]):
        a = rows[q, 0]
        b = rows[q, 1]
        t = btype[q]
        dx, dy, dz = _separation(x, L, a, b)
        r = math.sqrt(dx * dx + dy * dy + dz * dz)   # the same expression as above: < L_c
        lc = r_max[t]
        s = stiff[t]
        u = r / lc
        om = 1.0 - u
        e += s * lc * (0.25 / om - 0.25 - 0.25 * u + 0.5 * u * u)
        if r > 0.0:
            c = -s * (0.25 / (om * om) - 0.25 + u) / r
            _add_central(f, W, a, b, c, dx, dy, dz)
    return e, W, -1
