"""Velocity autocorrelation of tagged particles and its hydrodynamic long-time tail
(docs/colloids.md, "Velocity autocorrelation").

The velocity autocorrelation of a particle, averaged over the components,

    C(t) = <v(t) . v(0)> / D,

starts at k_B T/m and decays; at long times momentum that the particle gave to the fluid
diffuses away as transverse (shear) waves and comes back, the tail of Alder & Wainwright (Phys.
Rev. A 1, 18, 1970) and Ernst, Hauge & van Leeuwen (Phys. Rev. Lett. 25, 1254, 1970).  In a
periodic box of volume V with mass density rho the transverse modes k = 2 pi n / L (n integer,
n != 0: the total momentum is fixed) give

    C_tail(t) = (k_B T / (rho V)) ((D - 1)/D) sum_(k != 0) exp(-(nu + D_s) k^2 t),

nu the kinematic viscosity and D_s the particle's self-diffusion.  For L -> infinity the sum
becomes the integral, in 3D

    C_tail(t) = (k_B T / (12 rho)) [pi (nu + D_s) t]^(-3/2),

and in 2D k_B T / (8 pi rho (nu + D_s) t).  The box sum holds the finite-size cut-off of the
tail (at t ~ L^2 / (4 pi^2 nu)) and the missing k = 0 mode, so it can be compared with a
simulation at every t beyond the collision times.

A sphere of mass M and radius R (:func:`sphere_vacf`, Hinch 1975) starts at k_B T/M; the sound
it sends out carries part of its momentum away within the sonic time R/c, leaving k_B T/(M +
M_f/2) (M_f the displaced fluid's mass, M_f/2 the added mass); then the Basset force and the
same t^(-3/2) tail follow, and the integral is the Stokes-Einstein D = k_B T/(6 pi eta R).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["VACFRecorder", "vacf_tail", "vacf_tail_periodic", "autocorrelation_of_series", "sphere_vacf"]


class VACFRecorder:
    """Logger (``.period``, ``.act(sim)``) accumulating the velocity autocorrelation of the
    particles of the chosen types, matched by global id (the engine re-sorts particles).

    Every ``period`` steps the velocities are stored in a ring of ``max_lag + 1`` samples and
    v(t) . v(t - k) is added for k = 0 … max_lag, over all tagged particles.  The sums are kept
    per block of ``block`` origins, so :meth:`result` gives a mean and a standard error from the
    scatter of the blocks (blocks longer than the correlation time are independent).
    Memory: (max_lag + 1) N D floats.
    """

    def __init__(self, period: int, max_lag: int, block: int = 200, types=(0,)):
        for name, v, lo in (("period", period, 1), ("max_lag", max_lag, 1), ("block", block, 1)):
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"VACFRecorder: {name} must be an integer >= {lo}, got {v!r}")
        self.period, self.max_lag, self.block = period, max_lag, block
        self.types = None if types is None else tuple(int(t) for t in types)
        self._ring = None
        self._n = 0  # samples taken
        self._sums: list = []  # per block: (max_lag + 1,) sums
        self._counts: list = []
        self._dt = None
        self._t_prev = None

    def act(self, sim):
        st = sim.state
        order = np.argsort(st.id, kind="stable")
        if self.types is not None:
            order = order[np.isin(st.type[order], self.types)]
        v = np.ascontiguousarray(st.v[order, : st.dim])
        if self._ring is None:
            self._ring = np.zeros((self.max_lag + 1,) + v.shape)
        elif v.shape != self._ring.shape[1:]:
            raise ValueError("VACFRecorder: the number of tagged particles changed")
        if self._t_prev is not None and self._dt is None:
            self._dt = sim.time - self._t_prev
        self._t_prev = sim.time
        slot = self._n % (self.max_lag + 1)
        self._ring[slot] = v
        if self._n % self.block == 0:
            self._sums.append(np.zeros(self.max_lag + 1))
            self._counts.append(np.zeros(self.max_lag + 1))
        nlag = min(self._n, self.max_lag)
        for k in range(nlag + 1):
            past = self._ring[(self._n - k) % (self.max_lag + 1)]
            self._sums[-1][k] += float(np.einsum("ij,ij->", v, past)) / v.size
            self._counts[-1][k] += 1
        self._n += 1

    def result(self):
        """(t, C, err): lags [time], C(t) = <v(t).v(0)>/D [length^2/time^2] averaged over the
        tagged particles and all origins, and its standard error over the blocks (NaN with fewer
        than two full blocks)."""
        if self._n < 2:
            raise ValueError("VACFRecorder: fewer than two samples")
        sums, counts = np.array(self._sums), np.array(self._counts)
        C = sums.sum(0) / np.maximum(counts.sum(0), 1)
        full = counts[:, -1] == self.block
        err = np.full_like(C, np.nan)
        if full.sum() >= 2:
            per = sums[full] / counts[full]
            err = per.std(0, ddof=1) / math.sqrt(full.sum())
        return np.arange(self.max_lag + 1) * self._dt, C, err


def autocorrelation_of_series(x, max_lag: int) -> np.ndarray:
    """<x(t + k) . x(t)> / D over all origins for k = 0 … max_lag of a series ``x`` (n, D)."""
    x = np.asarray(x, dtype=float)
    if not 0 < max_lag < len(x):
        raise ValueError(f"autocorrelation_of_series: max_lag must be in 1..{len(x) - 1}")
    D = x.shape[1]
    return np.array([np.mean(np.sum(x[k:] * x[: len(x) - k], axis=1)) / D for k in range(max_lag + 1)])


def vacf_tail(t, kT: float, rho: float, nu_plus_d: float, dim: int) -> np.ndarray:
    """The long-time tail of the VACF in an unbounded fluid (module docstring) [length^2/time^2]:
    kT/(12 rho) [pi (nu + D_s) t]^(-3/2) in 3D, kT/(8 pi rho (nu + D_s) t) in 2D."""
    t = np.asarray(t, dtype=float)
    if dim == 3:
        return kT / (12 * rho) * (math.pi * nu_plus_d * t) ** -1.5
    if dim == 2:
        return kT / (8 * math.pi * rho * nu_plus_d * t)
    raise ValueError(f"vacf_tail: dim must be 2 or 3, got {dim!r}")


def vacf_tail_periodic(t, kT: float, rho: float, nu_plus_d: float, box_lengths, n_max: int = None) -> np.ndarray:
    """The transverse-mode sum of the VACF tail in a periodic box (module docstring):
    (kT/(rho V)) ((D-1)/D) sum_(k != 0) exp(-(nu + D_s) k^2 t) [length^2/time^2].  ``n_max``
    (default: enough that the largest dropped term at the smallest t is below 1e-12 of the
    first) bounds the integers n along each axis."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    L = np.asarray(box_lengths, dtype=float)
    D = len(L)
    if np.any(t <= 0):
        raise ValueError("vacf_tail_periodic: t must be > 0")
    kmin = 2 * math.pi / L.max()
    if n_max is None:
        kcut = math.sqrt(28.0 / (nu_plus_d * t.min()))  # exp(-28) ~ 1e-12
        n_max = int(math.ceil(kcut / kmin))
    axes = [2 * math.pi * np.arange(-n_max, n_max + 1) / Li for Li in L]
    k2 = sum(np.meshgrid(*[a * a for a in axes], indexing="ij", sparse=True)).ravel()
    k2 = k2[k2 > 0]
    V = float(np.prod(L))
    return np.array([kT / (rho * V) * (D - 1) / D * np.exp(-nu_plus_d * k2 * ti).sum() for ti in t])


def sphere_vacf(t, kT: float, mass: float, radius: float, eta: float, rho: float) -> np.ndarray:
    """VACF of a sphere of mass M and radius R in an unbounded incompressible fluid (Hinch, J.
    Fluid Mech. 72, 499, 1975) [length^2/time^2], from the Laplace transform

        C(s) = kT / (m* s + zeta0 (1 + sqrt(s tau))),   m* = M + M_f/2,  zeta0 = 6 pi eta R,
        tau = R^2 rho/eta,  M_f = (4 pi/3) rho R^3

    (the added mass M_f/2 and the Basset force).  With (x + alpha)(x + beta) = x^2 +
    (zeta0 sqrt(tau)/m*) x + zeta0/m*,

        C(t) = kT/m* [beta w(beta) - alpha w(alpha)]/(beta - alpha),  w(a) = exp(a^2 t) erfc(a sqrt(t)).

    C(0+) = kT/m*: the sound waves of a compressible fluid carry the drop from kT/M within the
    sonic time R/c; at long times C -> kT/(12 rho) (pi nu t)^(-3/2)."""
    from scipy.special import wofz

    t = np.atleast_1d(np.asarray(t, dtype=float))
    m_star = mass + 0.5 * (4 * math.pi / 3) * rho * radius ** 3
    zeta0 = 6 * math.pi * eta * radius
    tau = radius ** 2 * rho / eta
    b, c = zeta0 * math.sqrt(tau) / m_star, zeta0 / m_star
    disc = np.sqrt(complex(b * b - 4 * c))
    alpha, beta = (b - disc) / 2, (b + disc) / 2
    rt = np.sqrt(t)

    def w(a):  # exp(a^2 t) erfc(a sqrt t) = wofz(i a sqrt t)
        return wofz(1j * a * rt)

    return np.real(kT / m_star * (beta * w(beta) - alpha * w(alpha)) / (beta - alpha))
