"""The interface of a pair model: every hook the engine, the integrators, the guards and the
thermo call, declared here (an abstract base class; nothing is found by probing attributes).

A model supplies, for the engine (:mod:`sdpd.engine.pairs`):

* ``kernel`` -- the :class:`~sdpd.physics.kernels.Kernel` whose W is summed for the number
  density and whose F(r) = -W'(r)/r is handed to the pair function;
* ``pair_function`` -- a module-level numba function with the contract below;
* :meth:`parameters` -- the float64 parameter vector for the current time step (noise
  prefactors depend on dt), at most 16 entries;
* :meth:`particle_fields` -- the per-particle array ``aux`` read by the pair function,
  computed from the number densities after the density pass;
* ``uses_density`` (False: no density pass, ``d`` is None), ``scalar_channels`` (per-particle
  scalar sums returned by the pair function, e.g. energy increments) and ``split_forces``
  (conservative part apart from dissipative + random).

Contract of the pair function (compiled with ``inline='always'``)::

    pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn)
        -> (cx, cy, cz, dx_, dy_, dz_, rx, ry, rz[, s0_i, s0_j, s1_i, s1_j, ...])

With ``uses_pair_table`` the pair function takes a third argument ``tab``, the 2D float64
array of :meth:`pair_table` (per-type-pair parameters for any number of types):
``pair(p, aux, tab, i, j, ...)``.

``p``: the model's parameters as a 16-tuple of floats (``parameters(dt)`` padded with zeros,
unpacked once per pass so the values live in registers); ``aux``: (N, k) per-particle fields;
``dx..`` = r_i - r_j (minimum image) [length], ``r`` its length; ``v..`` = v_i - v_j
[length/time]; ``fk`` = F(r_ij) of the kernel [1/length^(D+2)]; ``key`` the pair's 64-bit noise
key (:mod:`sdpd.physics.noise`) and ``sgn`` = +1 if id_i < id_j else -1.  It returns the force on
i from j [force] split into conservative, dissipative and random parts (the engine applies minus
that to j), then, for ``scalar_channels = n`` > 0, n pairs (s_i, s_j) of contributions to
per-particle scalars accumulated into ``sc[i, k]`` and ``sc[j, k]``.  With ``split_forces`` the
conservative part goes to ``f`` and the dissipative + random part to ``f2``.

For the time step, the guards and the thermo it supplies :meth:`pressures`,
:meth:`timestep_limits` (the SPH limits by default), :meth:`thermo` (extra columns),
:meth:`default_skin`, :meth:`fields` (the per-particle fields it evolves or reads,
:class:`sdpd.fields.Field`) and, for models with particle spins, :meth:`spin_angular_momenta`
and :meth:`particle_torques`.  Thermal models (an energy or entropy variable integrated by
:class:`sdpd.integrators.ThermalSplitting`) derive from :class:`ThermalModel`.
"""
from __future__ import annotations

import abc
import math

import numpy as np

__all__ = ["PairModel", "ThermalModel"]


class PairModel(abc.ABC):
    kernel = None
    pair_function = None
    uses_density = True
    scalar_channels = 0
    split_forces = False
    #: the equation of state P(rho) of SPH models (sdpd.physics.eos), None for the DPD family and
    #: for thermal models (their pressure comes from a fundamental relation)
    eos = None
    #: shear and bulk viscosity eta, zeta [mass/(length^(D-2) time)] of SPH models (for the
    #: viscous dt limits)
    eta = 0.0
    zeta = 0.0
    #: True: the pair function takes the per-type-pair table of :meth:`pair_table` as its third
    #: argument, ``pair(p, aux, tab, i, j, ...)`` (models with many particle types)
    uses_pair_table = False

    @property
    def rc(self) -> float:
        """Cut-off radius [length]: the kernel's support."""
        return self.kernel.rc

    @property
    def dim(self) -> int:
        return self.kernel.dim

    @abc.abstractmethod
    def parameters(self, dt: float) -> np.ndarray:
        """The pair function's parameters at time step ``dt`` [time] (<= 16 float64)."""

    @abc.abstractmethod
    def particle_fields(self, state, d, out=None) -> np.ndarray:
        """The (N, k) array ``aux`` the pair function reads, from the number densities ``d``
        [1/length^D] (None when ``uses_density`` is False); ``out`` is the last call's array,
        to be reused when its shape fits."""

    @abc.abstractmethod
    def pressures(self, state, d) -> np.ndarray:
        """Per-particle pressure [force/length^(D-1)] (its equation of state), nan where the
        model has none."""

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """Parameters with ``"type"``: enough to rebuild the model (checkpoints)."""

    def pair_table(self, dt: float) -> np.ndarray:
        """The per-type-pair table (rows, k) float64 the pair function reads when
        ``uses_pair_table`` (e.g. row t_i * n_types + t_j: a_ij, gamma_ij, sigma_ij at ``dt``)."""
        raise NotImplementedError(f"{type(self).__name__} declares no pair table")

    def fields(self) -> tuple:
        """Per-particle fields the model evolves or reads (:class:`sdpd.fields.Field`)."""
        return ()

    def thermo(self, state, d) -> dict:
        """Extra thermo columns of the model (e.g. total energy); default none."""
        return {}

    def particle_stresses(self, state, d):
        """(N, 6) stresses [pressure] carried by a per-particle variable rather than by the pair
        forces' virial alone (xx, yy, zz, xy, xz, yz; the polymer stress of a viscoelastic model),
        for the slab profiles; None for a model without (default)."""
        return None

    def spin_angular_momenta(self, state):
        """The particles' own angular momenta I_i omega_i [mass length^2/time] of a model with
        particle spins ((N, 3); 2D: the (N,) z components), None for a model without (default)."""
        return None

    def particle_torques(self, state, sc):
        """(N, 3) torques on the particles' spins [force length] from the scalar channels ``sc``
        of the last pair pass, None for a model without spins (default)."""
        return None

    def default_skin(self, dt=None, v_rms=None):
        """The Verlet skin [length] the model suggests for time step ``dt`` and rms speed
        ``v_rms``, or None for the engine's default (0.05 rc)."""
        return None

    def sound_speed(self, state, d) -> float:
        """Speed of sound [length/time] for the acoustic time-step limit."""
        if self.eos is None:
            raise NotImplementedError(f"{type(self).__name__} has no equation of state; it must "
                                      f"define sound_speed or timestep_limits")
        return self.eos.sound_speed()

    def reference_density(self, state, d) -> float:
        """Mass density [mass/length^D] of the viscous time-step limit nu = eta/rho."""
        return self.eos.rho0 if self.eos is not None else float(np.mean(state.mass * d))

    def thermal_diffusivity(self, state, d):
        """Largest thermal diffusivity chi [length^2/time] of the particles, or None."""
        return None

    def pair_friction_coefficient(self, dim: int) -> float:
        """c [mass/(length^(D-2) time)]: the largest eigenvalue of a pair's friction matrix is
        c F_ij/(d_i d_j).  Espanol-Revenga friction (a I + b e e^T, docs/model.md):
        c = max(a, a + b) = (D+2)(D-1) eta/D + (D+1) zeta."""
        D = dim
        return (D + 2) * (D - 1) * self.eta / D + (D + 1) * self.zeta

    def timestep_limits(self, state, forces=None, d=None, vmax=None, amax=None) -> dict:
        """{'acoustic', 'viscous', 'force', 'thermal', 'friction', 'limit'} [time], Delta the
        spacing, n the number density, c = :meth:`pair_friction_coefficient`::

            acoustic   dt <= 0.25 Delta / (c_s + |v|_max)
            viscous    dt <= 0.125 Delta^2 / nu_L,  nu_L = D c / ((D+2)(D-1) rho)
            force      dt <= 0.25 sqrt(Delta / |a|_max)
            thermal    dt <= 0.125 Delta^2 / chi
            friction   dt <= mu n^2 / (c F_max),  mu = m_min/2, n = rho/m_min

        nu_L is the kinematic viscosity eta/rho of Morris et al.'s limit for the ER friction at
        zeta = 0, and grows with the pair's largest friction eigenvalue: with zeta (up to 3 x in 3D,
        4 x in 2D at the largest zeta) and for the other frictions.  ``friction`` keeps the
        relaxation rate lambda = c F(r)/(n^2 mu) of a pair below 1/dt even for the closest
        possible pair (r -> 0, F = F_max), a factor 2 from the explicit friction's instability at
        lambda dt = 2; pairs at the nearest-neighbour distance relax several times slower
        (F(Delta) ~ F_max/4 at rc = 2.5-3 Delta).  A small support makes it the tightest limit
        (F_max grows as rc^-(D+2)).  ``vmax``, ``amax``: the largest speed and acceleration when already known (else
        from ``state`` and ``forces``)."""
        delta = state.spacing
        if vmax is None:
            vmax = float(np.sqrt((state.v ** 2).sum(1)).max())
        if self.eos is None and d is None:
            raise ValueError("timestep_limits: this model needs the number densities d")
        c, rho0 = self.sound_speed(state, d), self.reference_density(state, d)
        out = {"acoustic": 0.25 * delta / (c + vmax)}
        D = state.dim
        cf = self.pair_friction_coefficient(D)
        nu = D * cf / ((D + 2) * (D - 1) * rho0)
        out["viscous"] = 0.125 * delta ** 2 / nu if nu > 0 else math.inf
        if amax is None and forces is not None:
            amax = float(np.sqrt((forces ** 2).sum(1) / state.mass ** 2).max())
        if amax is not None:
            out["force"] = 0.25 * math.sqrt(delta / amax) if amax > 0 else math.inf
        else:
            out["force"] = math.inf
        out["thermal"] = math.inf
        chi = self.thermal_diffusivity(state, d) if d is not None else None
        if chi is not None and chi > 0:
            out["thermal"] = 0.125 * delta ** 2 / chi
        out["friction"] = math.inf
        if cf > 0 and self.kernel is not None:  # n = rho/m: the liquid's density, not the box mean
            m = float(state.mass.min())
            n = rho0 / m
            out["friction"] = 0.5 * m * n * n / (cf * self.kernel.F_max)
        out["limit"] = min(out.values())
        return out


class ThermalModel(PairModel):
    """A model with a per-particle thermal variable (``field``: "U", the internal energy
    [energy], or "S", the entropy [energy/temperature]) integrated by ThermalSplitting.

    The pair function has ``split_forces`` and at least two scalar channels (the dissipative
    and the heat-conduction energy rates, as ThermalSDPD's)."""

    split_forces = True
    scalar_channels = 2
    field = "U"
    #: True: the conservative force is the compression of the particles' own energy (its work
    #: is booked on U); False: a potential that the half kicks conserve reversibly
    books_compression_work = True

    @abc.abstractmethod
    def internal_energy(self, state, d) -> np.ndarray:
        """U_i [energy] at V_i = 1/d_i."""

    @abc.abstractmethod
    def check_domain(self, state, d, U=None) -> None:
        """Raise ThermalDomainError naming the particles whose U is outside the model's domain."""

    def set_internal_energy(self, state, d, U) -> None:
        """Store the thermal variable that gives internal energies ``U`` (default: U itself)."""
        state.extra["U"] = U
