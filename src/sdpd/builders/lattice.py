"""Set-up helpers: lattices, Maxwell-Boltzmann velocities, masses from rho0 and Delta."""
from __future__ import annotations

import math

import numpy as np

from ..state import Box, State

__all__ = ["lattice", "maxwell_boltzmann", "fluid_state", "LATTICES"]

LATTICES = {"square": 2, "hexagonal": 2, "sc": 3, "fcc": 3}


def lattice(kind: str, n, spacing: float = 1.0):
    """Positions and box of a lattice with ``n`` unit cells per axis and mean spacing Delta.

    ``kind``: ``square``/``hexagonal`` (2D) or ``sc``/``fcc`` (3D).  The lattice constant is set
    so that the number density is 1/Delta^D.  The hexagonal lattice uses a rectangular cell of 2
    sites, so its box is (n_x a, n_y a sqrt 3); fcc has 4 sites per cubic cell.
    Returns (positions (N, D), Box).
    """
    if kind not in LATTICES:
        raise ValueError(f"lattice: kind must be one of {sorted(LATTICES)}, got {kind!r}")
    D = LATTICES[kind]
    n = (int(n),) * D if np.isscalar(n) else tuple(int(k) for k in n)
    if len(n) != D or min(n) < 1:
        raise ValueError(f"lattice: {kind} needs {D} positive cell counts, got {n}")
    if not spacing > 0:
        raise ValueError(f"lattice: spacing must be positive, got {spacing!r}")
    if kind in ("square", "sc"):
        basis, cell = np.zeros((1, D)), np.ones(D)
        a = spacing
    elif kind == "hexagonal":
        # area per site a^2 sqrt(3)/2 = Delta^2
        a = spacing * math.sqrt(2.0 / math.sqrt(3.0))
        basis = np.array([[0.0, 0.0], [0.5, 0.5]])
        cell = np.array([1.0, math.sqrt(3.0)])
    else:  # fcc, 4 sites per a^3
        a = spacing * 4.0 ** (1.0 / 3.0)
        basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]], float)
        cell = np.ones(3)
    grids = np.meshgrid(*[np.arange(k) for k in n], indexing="ij")
    origins = np.stack(grids, -1).reshape(-1, D).astype(float)
    pts = (origins[:, None, :] + basis[None, :, :]).reshape(-1, D) * cell * a
    pts += 0.25 * a * cell / max(1, len(basis)) ** (1.0 / D)  # keep sites off the box faces
    box = Box(np.array(n) * cell * a)
    return pts, box


def maxwell_boltzmann(mass, kT: float, dim: int, seed: int):
    """Velocities with <v_a^2> = kT/m, zero total momentum, rescaled to exactly T_kin = kT."""
    rng = np.random.default_rng(seed)
    mass = np.asarray(mass, dtype=np.float64)
    n = mass.shape[0]
    v = np.zeros((n, 3))
    if kT <= 0:
        return v
    v[:, :dim] = rng.standard_normal((n, dim)) * np.sqrt(kT / mass)[:, None]
    v[:, :dim] -= (mass[:, None] * v[:, :dim]).sum(0) / mass.sum()
    t = np.sum(mass[:, None] * v[:, :dim] ** 2) / (dim * (n - 1))
    v *= math.sqrt(kT / t)
    return v


def fluid_state(kind: str, n, spacing: float, rho0: float, kT: float = 0.0, seed: int = 0) -> State:
    """A lattice fluid: m = rho0 Delta^D per particle, Maxwell-Boltzmann velocities at kT."""
    x, box = lattice(kind, n, spacing)
    m = rho0 * spacing ** box.dim
    mass = np.full(x.shape[0], m)
    return State(box, x, v=maxwell_boltzmann(mass, kT, box.dim, seed), mass=mass)
