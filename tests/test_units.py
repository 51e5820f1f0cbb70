"""Physical units at the input boundary (review Secs. 4, 11)."""
import warnings

import numpy as np
import pytest

from sdpd.config.units import K_B, UnitSystem, UnitsWarning, flow_report, si_case


def test_si_case_round_trip():
    si = {"spacing": "1 um", "rho0": "1000 kg/m^3", "eta": "1e-3 Pa*s", "c0": "10 m/s",
          "temperature": "298 K", "dt": "2 ns", "acceleration": "3 m/s^2"}
    internal, us = si_case(si)
    assert internal["spacing"] == pytest.approx(1.0) and internal["rho0"] == pytest.approx(1.0)
    assert internal["c0"] == pytest.approx(1.0)
    back = {"spacing": us.to_si(internal["spacing"], "um"), "rho0": us.to_si(internal["rho0"], "kg/m^3"),
            "eta": us.to_si(internal["eta"], "Pa*s"), "c0": us.to_si(internal["c0"], "m/s"),
            "temperature": us.to_si(internal["kT"], "K"), "dt": us.to_si(internal["dt"], "ns"),
            "acceleration": us.to_si(internal["acceleration"], "m/s^2")}
    for k, q in back.items():
        expect = float(si[k].split()[0])
        assert q.magnitude == pytest.approx(expect, rel=1e-12), k
    d = us.to_dict()
    assert d["length_m"] == pytest.approx(1e-6) and d["mass_kg"] == pytest.approx(1e-15)
    assert d["time_s"] == pytest.approx(1e-7)


def test_unit_system_rejects_unmapped_dimensions():
    us = UnitSystem("1 m", "1 kg", "1 s")
    with pytest.raises(ValueError):
        us.to_internal("1 A")
    with pytest.raises(ValueError):
        us.to_internal("nonsense units here")


def test_review_water_thermal_velocities():
    """Review Sec. 4: water, rho0 = 1000 kg/m^3, T = 298 K: V = 1e-3 m^3 -> 6.4e-11 m/s and
    V = 1e-24 m^3 -> 2.03 m/s per component (docs/model.md)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnitsWarning)
        big = flow_report(1000.0, 1e-3, 1500.0, 1.0, 1e-3, temperature=298.0, particle_volume=1e-3)
        small = flow_report(1000.0, 1e-3, 1500.0, 1e-7, 1e-3, temperature=298.0, particle_volume=1e-24)
    assert big["thermal_velocity"] == pytest.approx(6.41e-11, rel=2e-3)
    assert small["thermal_velocity"] == pytest.approx(2.028, rel=2e-3)
    assert small["thermal_speed_rms"] == pytest.approx(np.sqrt(3) * 2.028, rel=2e-3)
    assert np.sqrt(K_B * 298 / 1e-21) == pytest.approx(small["thermal_velocity"])


def test_dimensionless_numbers_and_warnings():
    r = flow_report(1000.0, 1e-3, 1500.0, 1e-6, 1e-6, spacing=1e-7, diffusivity=2e-13, warn=False)
    nu = 1e-6
    assert r["Ma"] == pytest.approx(1e-6 / 1500) and r["Re"] == pytest.approx(1e-12 / nu)
    assert r["Sc"] == pytest.approx(nu / 2e-13) and r["Pe"] == pytest.approx(1e-12 / 2e-13)
    assert r["t_sonic"] == pytest.approx(1e-6 / 1500) and r["t_viscous"] == pytest.approx(1e-12 / nu)
    assert r["dt_viscous"] == pytest.approx(0.125 * 1e-14 / nu)
    with pytest.warns(UnitsWarning, match="Mach"):
        flow_report(1.0, 1.0, 1.0, 1.0, 0.2)
    with pytest.warns(UnitsWarning, match="exceeds"):
        flow_report(1.0, 1.0, 10.0, 1.0, 0.01, spacing=1.0, dt=1.0)
