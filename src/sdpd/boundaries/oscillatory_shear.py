"""Oscillatory Lees-Edwards shear, for small-amplitude oscillatory shear (SAOS) rheometry
(docs/walls-and-flows.md, "Oscillatory shear"; docs/viscoelastic.md).

The strain of the box follows

    gamma(t) = gamma_0 sin(omega t),   gamma-dot(t) = gamma_0 omega cos(omega t)

so the image above the box is shifted in x by delta(t) = gamma(t) L_y and moves at
gamma-dot(t) L_y (:class:`OscillatoryLeesEdwards`; everything else is :class:`LeesEdwards`'s).
A boundary alone drives the interior only by diffusion of momentum, over L_y^2/nu: at
frequencies above nu/L_y^2 the flow would not be homogeneous.  :class:`HomogeneousShearForce`
adds to each particle the body force that the acceleration of the imposed profile u_x =
gamma-dot(t)(y - y0) needs,

    f_i,x = m_i (d gamma-dot/dt)(t) (y_i - y0),     y0 = L_y / 2

(the inertial term of the SLLOD equations of motion; Evans & Morriss, *Statistical Mechanics of
Nonequilibrium Liquids*, 2008, Ch. 6), so that homogeneous oscillatory shear is an exact
solution at every frequency: the stress is then uniform and its divergence zero.  A particle
crossing the sheared boundary changes y by L_y and its velocity by gamma-dot L_y: the force is
continuous in the moving frame.  Use both together; the force refuses a simulation without an
oscillatory boundary.
"""
from __future__ import annotations

import math

import numpy as np

from ..forces.base import Force, register_force
from .lees_edwards import LeesEdwards

__all__ = ["OscillatoryLeesEdwards", "HomogeneousShearForce", "stress_amplitudes"]


class OscillatoryLeesEdwards(LeesEdwards):
    """Lees-Edwards images with the strain gamma_0 sin(omega t) (module docstring).

    Parameters
    ----------
    strain_amplitude : float
        gamma_0 (dimensionless), finite.
    angular_frequency : float
        omega [1/time], > 0.
    """

    def __init__(self, strain_amplitude: float, angular_frequency: float):
        g0, w = float(strain_amplitude), float(angular_frequency)
        if not math.isfinite(g0):
            raise ValueError(f"OscillatoryLeesEdwards: strain_amplitude must be finite, got {strain_amplitude!r}")
        if not (math.isfinite(w) and w > 0):
            raise ValueError(f"OscillatoryLeesEdwards: angular_frequency must be finite and > 0, got "
                             f"{angular_frequency!r}")
        super().__init__(g0 * w, active=True)
        self.strain_amplitude, self.angular_frequency = g0, w
        self.set_time(0.0)

    def set_time(self, t: float):
        """The time, and with it the current shear rate gamma-dot(t) [1/time]."""
        self.time = float(t)
        self.shear_rate = self.strain_amplitude * self.angular_frequency * math.cos(self.angular_frequency * self.time)

    def strain(self) -> float:
        """gamma(t) = gamma_0 sin(omega t)."""
        return self.strain_amplitude * math.sin(self.angular_frequency * self.time)

    def shear_acceleration(self) -> float:
        """d gamma-dot/dt = -gamma_0 omega^2 sin(omega t) [1/time^2]."""
        return -self.strain_amplitude * self.angular_frequency ** 2 * math.sin(self.angular_frequency * self.time)

    def offset(self, box) -> float:
        """delta(t) = gamma(t) L_y reduced to [-L_x/2, L_x/2) [length]."""
        Lx = box.L[0]
        d = math.fmod(self.strain() * box.L[1], Lx)
        if d >= 0.5 * Lx:
            d -= Lx
        elif d < -0.5 * Lx:
            d += Lx
        return d

    def to_dict(self):
        return {"type": "oscillatory_lees_edwards", "strain_amplitude": self.strain_amplitude,
                "angular_frequency": self.angular_frequency}

    def __repr__(self):
        return (f"OscillatoryLeesEdwards(strain_amplitude={self.strain_amplitude}, "
                f"angular_frequency={self.angular_frequency})")


@register_force("homogeneous_shear")
class HomogeneousShearForce(Force):
    """f_x = m (d gamma-dot/dt)(y - L_y/2) on every particle (module docstring); no energy, no virial."""

    name = "shear_frame"

    def attach(self, sim):
        if not isinstance(sim.lees_edwards, OscillatoryLeesEdwards):
            raise ValueError("HomogeneousShearForce: the simulation needs an OscillatoryLeesEdwards boundary "
                             "(lees_edwards=...)")

    def add_to(self, sim, f, want_virial):
        st = sim.state
        le = sim.lees_edwards
        le.set_time(sim.time)
        f[:, 0] += st.mass * le.shear_acceleration() * (st.x[:, 1] - 0.5 * st.box.L[1])
        self.energy = None
        self.virial = None

    def to_dict(self):
        return {"type": "homogeneous_shear"}

    def __repr__(self):
        return "HomogeneousShearForce()"


def stress_amplitudes(t, stress, strain_amplitude, angular_frequency):
    """(G', G'') [pressure] of a stress series sigma(t) = gamma_0 [G' sin(omega t) + G'' cos(omega t)]
    (+ a constant) by least squares over whole periods of the samples given."""
    t, s = np.asarray(t, dtype=float), np.asarray(stress, dtype=float)
    A = np.stack([np.sin(angular_frequency * t), np.cos(angular_frequency * t), np.ones_like(t)], axis=1)
    coef = np.linalg.lstsq(A, s, rcond=None)[0]
    return float(coef[0] / strain_amplitude), float(coef[1] / strain_amplitude)
