"""Every built-in case of `sdpd cases` (besides the two 3D liquids of test_default_case.py and
test_lammps_case.py, and the SI case water_microchannel of test_units.py) run to its end through the real command line, `sdpd run NAME --out DIR`,
with the case's own physical check.  All at full length: each takes seconds to a minute on one
core.

The flow cases are deterministic (kT = 0), so their checks are the documented profile errors
(docs/walls-and-flows.md, "Built-in flow cases") with a margin of about 2x; the liquids are
checked like the default case (test_default_case.py); the temperature step against the decay of
its Fourier modes; the DPD water against its temperature and Groot & Warren's pressure; the
many-body DPD slab against its liquid plateau and its vapour.
"""
import math

import numpy as np
import pytest

from sdpd.config.cases import CASES
from sdpd.config import loads_case
from _cases_cli import (T_QUANTILE, assert_momentum_conserved, assert_temperature, mean_and_error, run_builtin,
                        thermo_columns)

IN_OWN_FILES = ("liquid3d", "liquid3d_lammps",  # test_default_case.py, test_lammps_case.py
                "water_microchannel")  # test_units.py (its profile, its units in every output)


def _case(name):
    return loads_case(CASES[name])


def _run(name, tmp_path):
    out = tmp_path / name
    p, summary = run_builtin(name, out)
    assert p.returncode == 0, p.stderr[-3000:]
    assert summary["status"] == "completed"
    assert summary["steps"] == _case(name)["integrator"]["steps"]  # run to its end
    assert "warning" not in p.stderr, p.stderr[-2000:]  # no guard warning (no pairing)
    return out, summary


def check_liquid(name, tmp_path):
    out, summary = _run(name, tmp_path)
    case = _case(name)
    kT = case["model"]["kT"]
    cols = thermo_columns(out)
    assert_temperature(cols, kT, name)
    assert_momentum_conserved(cols, math.sqrt(summary["N"] * kT), name)
    assert summary["pairing"]["paired_fraction"] < 0.01


def check_thermal_step(name, tmp_path):
    """Energy form: total energy conserved to round-off (docs/thermal.md: < 1e-11 after 10^4
    steps); the hot-minus-cold difference of the half means of T_i decays as the Fourier
    series of the step, (8/pi^2) sum_odd n^-2 exp(-n^2 t/tau), tau = L^2/(4 pi^2 chi),
    chi = kappa/(rho c_v).  Tolerance 15% of the predicted difference: the statistical error of
    the half means (T_i fluctuates by sqrt(k_B/C) = 10% per particle; 2,304 particles per
    half) is 2.5% of it, the kernel's conduction error (decay rate 0.986 chi k^2 at k rc = 0.94,
    less here at k rc = 0.59) at most 2%."""
    out, summary = _run(name, tmp_path)
    case = _case(name)
    cols = thermo_columns(out)
    E = cols["energy"]
    assert np.abs(E - E[0]).max() < 1e-11 * abs(E[0])
    th = case["thermal"]
    prof = np.genfromtxt(out / "temperature_profile.csv", delimiter=",", names=True)
    L = case["system"]["n"][0] * case["system"]["spacing"]
    hot = prof["x"] < L / 2
    w = prof["count"]
    diff = (np.sum(prof["T"][hot] * w[hot]) / w[hot].sum() - np.sum(prof["T"][~hot] * w[~hot]) / w[~hot].sum())
    chi = th["kappa"] / (case["system"]["rho0"] * th["cv"])
    tau = L ** 2 / (4 * math.pi ** 2 * chi)
    t = case["integrator"]["steps"] * case["integrator"]["dt"]
    ratio = 8 / math.pi ** 2 * sum(math.exp(-n * n * t / tau) / n ** 2 for n in range(1, 40, 2))
    expected = ratio * (th["T_hot"] - th["T0"])
    assert diff == pytest.approx(expected, rel=0.15), (diff, expected)


def _flow(name, tmp_path, l2_max):
    out, summary = _run(name, tmp_path)
    assert summary["profile_l2"] < l2_max, summary["profile_l2"]
    return out, summary


def check_poiseuille(name, tmp_path):
    _flow(name, tmp_path, 0.01)  # documented 0.45%


def check_couette(name, tmp_path):
    out, summary = _flow(name, tmp_path, 0.01)  # documented 0.43%
    case = _case(name)
    eta, U, H = case["model"]["eta"], case["walls"]["velocity_hi"], case["system"]["n"][1]
    stress = -np.array(summary["wall_forces"]["hi"])[0] / case["system"]["n"][0]  # per wall length
    assert stress == pytest.approx(eta * U / H, rel=0.05), stress  # wall shear stress eta U/H


def check_reverse_poiseuille(name, tmp_path):
    _flow(name, tmp_path, 0.01)  # documented 0.54%


def check_shear(name, tmp_path):
    """Lees-Edwards shear from the steady profile: it stays (L2 < 1%), and -<Pyx>/shear rate over
    the second half is eta within 2% (documented 0.998 eta)."""
    out, summary = _flow(name, tmp_path, 0.01)
    case = _case(name)
    cols = thermo_columns(out)
    pyx = cols["Pyx"][len(cols["Pyx"]) // 2:]
    eta = -pyx.mean() / case["flow"]["shear_rate"]
    assert eta == pytest.approx(case["model"]["eta"], rel=0.02), eta


def check_taylor_couette(name, tmp_path):
    """u_theta within 4% (relative L2, 12 rings) of A r + B/r (documented 2.4%, a discretisation
    error at R1 = 8 Delta), the torque on the outer cylinder within 5% of 4 pi eta B (1.03)."""
    out, summary = _flow(name, tmp_path, 0.04)
    case = _case(name)
    inner, outer = case["walls"]["cylinder"]
    R1, R2, om1, eta = inner["radius"], outer["radius"], inner["angular_velocity"], case["model"]["eta"]
    B = om1 * R1 ** 2 * R2 ** 2 / (R2 ** 2 - R1 ** 2)
    assert summary["wall_torques"]["outer"] / (4 * math.pi * eta * B) == pytest.approx(1.0, abs=0.05)


#: Groot & Warren's lambda = 0.65 leaves a bias of k_B T_kin at dt = 0.04 of +0.10 +- 0.07% (4 runs;
#: docs/dpd.md); test_dpd.py bounds it by 0.5% (test_temperature_within_half_percent_groot_warren_lambda)
#: and test_equation_of_state_groot_warren allows 0.005 + 4 errors: the same 0.005 here
GW_LAMBDA_BIAS = 0.005
#: the measured DPD pressure at rho = 3, a = 25, k_B T = 1 (LAMMPS pair_style dpd, dt = 0.01,
#: 23.690 +- 0.005; tests/test_dpd.py), against which Groot & Warren's fit is 8.6% high
P_DPD_MEASURED = 23.69


def check_dpd_water(name, tmp_path):
    """Groot-Warren DPD water (rho = 3, a = 25, gamma = 4.5, k_B T = 1, r_c = 1, dt = 0.04,
    lambda = 0.65; 10,125 particles, 1,500 steps), second half of the run (30 time units):

    * k_B T_kin: |mean - kT| < GW_LAMBDA_BIAS + T_QUANTILE err.  err is the block error (5 blocks),
      but at least the error of uncorrelated samples of the canonical variance of T_kin,
      var = 2 kT^2/(3 (N - 1)) (N - 1 free momenta of a fixed total momentum): 0.0009 for 76 rows,
      the block error 0.0018 (measured; the rows are 0.4 time units apart, T_kin relaxes in ~0.5).
      The rows' variance itself within a factor 2 of the canonical one (its estimate from 76
      correlated rows scatters by ~20%).
    * P: Groot & Warren's fit p = rho kT + 0.101 a rho^2 = 25.725 (the model's P_eos_mean column)
      within 10%: their alpha = 0.101 is the large-density fit; at rho = 3 the measured alpha is
      0.092, the fit 8.6% high (measured here 23.745 +- 0.013); and the measured 23.69 within 1%
      (dt = 0.04 moves it by +0.2% at lambda = 0.65).  The dissipative and random virials average
      to ~0 (|P_D|, |P_R| < 0.1, as test_dpd.py).
    * The outputs of a model without an SPH density: thermo's rho_mean is N m/V, rho_std, rho_min,
      rho_max are nan; momentum at round-off; final_state.npz and the trajectory carry the type;
      the written case.toml resolves to the same model."""
    import gsd.hoomd
    from sdpd.io import read_state
    out, summary = _run(name, tmp_path)
    case = _case(name)
    kT, N = case["model"]["kT"], summary["N"]
    rho, a = case["system"]["density"], case["model"]["a"]
    assert N == round(rho * math.prod(case["system"]["box"]))
    cols = thermo_columns(out)
    half = len(cols["kT"]) // 2
    kt = cols["kT"][half:]
    mean, err = mean_and_error(kt)
    var_canonical = 2.0 * kT ** 2 / (3 * (N - 1))
    err = max(err, math.sqrt(var_canonical / len(kt)))
    assert abs(mean - kT) < GW_LAMBDA_BIAS + T_QUANTILE * err, (mean, err)
    assert 0.5 < np.var(kt, ddof=1) / var_canonical < 2.0, np.var(kt, ddof=1) / var_canonical
    P, _ = mean_and_error(cols["P_total"][half:])
    p_gw = rho * kT + 0.101 * a * rho ** 2
    assert np.allclose(cols["P_eos_mean"], p_gw)
    assert abs(P / p_gw - 1.0) < 0.10, (P, p_gw)
    assert abs(P / P_DPD_MEASURED - 1.0) < 0.01, P
    for part in ("P_dissipative", "P_random"):
        assert abs(cols[part][half:].mean()) < 0.1, part
    assert np.allclose(cols["rho_mean"], N * case["system"]["mass"] / math.prod(case["system"]["box"]))
    for col in ("rho_std", "rho_min", "rho_max"):
        assert np.isnan(cols[col]).all(), col
    assert_momentum_conserved(cols, math.sqrt(N * kT), name)
    st, _ = read_state(out / "final_state.npz")
    assert st.N == N and tuple(st.type_names) == ("W",)
    with gsd.hoomd.open(str(out / "trajectory.gsd"), "r") as traj:
        assert traj[-1].particles.types == ["W"] and traj[-1].particles.N == N
    assert loads_case((out / "case.toml").read_text())["model"] == case["model"]


def slab_profile(out, first_step, bins):
    """Number density along z averaged over the trajectory frames from ``first_step`` on, each
    centred on the slab's centre of mass (a circular mean: the box is periodic); returns the bin
    centres relative to the slab centre, the profile and the number of frames."""
    import gsd.hoomd
    with gsd.hoomd.open(str(out / "trajectory.gsd"), "r") as traj:
        frames = [f for f in traj if f.configuration.step >= first_step]
    Lx, Ly, Lz = (float(x) for x in frames[0].configuration.box[:3])
    edges = np.linspace(0.0, Lz, bins + 1)
    H = np.zeros(bins)
    for f in frames:
        z = f.particles.position[:, 2].astype(float) % Lz
        zc = (np.angle(np.exp(2j * np.pi * z / Lz).mean()) / (2 * np.pi) * Lz) % Lz
        H += np.histogram((z - zc + 0.5 * Lz) % Lz, edges)[0]
    prof = H / len(frames) / (Lx * Ly * Lz / bins)
    return 0.5 * (edges[1:] + edges[:-1]) - 0.5 * Lz, prof, len(frames)


def check_mdpd_slab(name, tmp_path):
    """Warren's many-body DPD liquid (A = -40, B = 25, r_d = 0.75, gamma = 4.5, k_B T = 1) as a slab
    of initial thickness 10 in a periodic 8.25 x 8.25 x 24 box, 3,000 steps of dt = 0.01: the
    density profile along z (0.5-wide bins, centred on the slab) over the 20 frames after the
    first 1,000 steps, checked as test_mdpd.py checks its slab: the liquid plateau, the 10 bins
    within 2.5 of the centre, each within 10% of their mean (one bin's statistical scatter is
    ~1% here), the mean in [5.5, 7] (Warren: rho_l ~ 6; measured 6.06); the vapour, the bins
    more than 8 from the centre (3 beyond the surfaces), below 0.05 rho_l (measured 0).  kT over
    the second half within the T_QUANTILE block errors plus GW_LAMBDA_BIAS (measured
    1.0035 +- 0.0022), momentum at round-off."""
    out, summary = _run(name, tmp_path)
    case = _case(name)
    centre, prof, frames = slab_profile(out, 1000, 48)
    assert frames >= 20
    liquid = prof[np.abs(centre) < 2.5]
    vapour = prof[np.abs(centre) > 8.0]
    rho_l = liquid.mean()
    assert 5.5 < rho_l < 7.0, rho_l
    assert np.all(np.abs(liquid / rho_l - 1.0) < 0.10), liquid
    assert vapour.mean() < 0.05 * rho_l, vapour
    cols = thermo_columns(out)
    kt = cols["kT"][len(cols["kT"]) // 2:]
    mean, err = mean_and_error(kt)
    assert abs(mean - case["model"]["kT"]) < GW_LAMBDA_BIAS + T_QUANTILE * err, (mean, err)
    assert_momentum_conserved(cols, math.sqrt(summary["N"] * case["model"]["kT"]), name)


def check_sedimentation(name, tmp_path):
    """Two rigid spheres (a = 2.5, weight 2 each along -z) one above the other in a periodic
    12 x 12 x 24 box, the fluid carrying minus their weight, 2,500 steps (t = 50): both fall
    (v_z < 0) and reach a steady speed (the last quarter's mean speed within 3% of the third
    quarter's; the start-up time M/(6 pi eta a K) is ~1), at the same speed within 2% (two equal
    spheres in line: Stokes flow is symmetric under the reversal that swaps them), they stay
    apart (smallest surface gap > 0, run.json), they hardly turn (the surface speed |omega| a of
    their rotation, zero by symmetry, below 2% of the fall speed: the lattice-cut fluid around
    them is not exactly symmetric; measured 1.5%), and the total momentum of fluid plus spheres
    stays at round-off (the external forces sum to zero)."""
    out, summary = _run(name, tmp_path)
    rows = np.genfromtxt(out / "bodies.csv", delimiter=",", names=True)
    steps = _case(name)["integrator"]["steps"]
    assert set(summary["bodies"]) == {"upper", "lower"}
    vz = {b: rows["vz"][rows["body"] == b] for b in (0, 1)}
    st = rows["step"][rows["body"] == 0]
    q3 = (st >= steps / 2) & (st < 3 * steps / 4)
    q4 = st >= 3 * steps / 4
    for b in (0, 1):
        assert np.all(vz[b][q4] < 0)
        assert abs(vz[b][q4].mean() / vz[b][q3].mean() - 1) < 0.03, (b, vz[b][q3].mean(), vz[b][q4].mean())
    assert abs(vz[0][q4].mean() / vz[1][q4].mean() - 1) < 0.02
    assert summary["bodies_min_gap"] > 0
    spin = np.sqrt(rows["wx"] ** 2 + rows["wy"] ** 2 + rows["wz"] ** 2)
    fall = np.abs(rows["vz"])
    late = rows["step"] >= steps / 2
    assert (2.5 * spin[late] / fall[late]).max() < 0.02
    cols = thermo_columns(out)
    # px.. are the fluid's (it rises as the spheres fall); px_all.. every particle's, the spheres'
    # rigid motion included
    p = np.sqrt(cols["px_all"] ** 2 + cols["py_all"] ** 2 + cols["pz_all"] ** 2)
    assert p.max() < 1e-10 * 2 * 81 * float(np.abs(vz[0]).max()), p.max()
    assert cols["pz"][-1] > 0


def check_suspension(name, tmp_path):
    """One free disc (a = 4, phi = 0.049) in Lees-Edwards shear 0.02, central-force fluid, 2,000
    steps (t = 40): over the second half the disc turns at -gamma-dot/2 within 3% (the torque-free
    rate of a circle in simple shear; measured -0.0101 against -0.0100), it does not migrate
    (|y - y_0| < 0.05 Delta: it starts on a symmetric site; measured 0.003), it moves with the
    fluid at its height (the fluid far from it in x, |dx| > 8, within one spacing of its y: the same
    x velocity within 10% of gamma-dot a; measured 1%), the suspension's effective viscosity
    -<Pyx>/gamma-dot, the disc's constraint stress included, lies above the fluid's eta and below
    eta (1 + 4 phi) (Einstein's 2D value is 1 + 2 phi; measured 1.07), and the momentum about
    the shear profile (px_all, which the Lees-Edwards wraps do not change) stays at round-off."""
    out, summary = _run(name, tmp_path)
    case = _case(name)
    gdot, eta = case["flow"]["shear_rate"], case["model"]["eta"]
    a = case["walls"]["body"][0]["radius"]
    y0 = case["walls"]["body"][0]["center"][1]
    rows = np.genfromtxt(out / "bodies.csv", delimiter=",", names=True)
    late = rows["step"] >= case["integrator"]["steps"] / 2
    wz = rows["wz"][late].mean()
    assert abs(wz / (-0.5 * gdot) - 1) < 0.03, wz
    assert np.abs(rows["y"] - y0).max() < 0.05
    final = np.load(out / "final_state.npz")
    x, v, t = final["x"], final["v"], final["type"]
    body = t != 0
    xb, yb, vb = x[body, 0].mean(), x[body, 1].mean(), v[body, 0].mean()
    L = float(final["box"][0])
    dx = (x[:, 0] - xb + L / 2) % L - L / 2
    far = (~body) & (np.abs(x[:, 1] - yb) < 1.0) & (np.abs(dx) > 8.0)
    assert far.sum() > 20
    assert abs(v[far, 0].mean() - vb) < 0.1 * gdot * a, (v[far, 0].mean(), vb)
    cols = thermo_columns(out)
    half = len(cols["Pyx"]) // 2
    ratio = -cols["Pyx"][half:].mean() / (gdot * eta)
    phi = math.pi * a * a / L ** 2
    assert 1.0 < ratio < 1.0 + 4 * phi, ratio
    drift = np.abs(cols["px_all"] - cols["px_all"][0]).max()
    assert drift < 1e-10 * summary["N"] * gdot * L, drift


def _chain_outputs(name, out, summary):
    """What every chain case must show: chains.csv has a row per chain per log period, no bond
    ever came near R0 (below 0.9 R0), the run summary names the chains, and the last GSD frame
    carries the bonds (OVITO draws them) with the beads typed "bead"."""
    import gsd.hoomd
    case = _case(name)
    c = case["chains"]
    rows = np.genfromtxt(out / "chains.csv", delimiter=",", names=True)
    frames = case["integrator"]["steps"] // c["log_period"] + 1
    assert rows.shape[0] == frames * c["number"]
    assert set(np.unique(rows["chain"])) == set(range(c["number"]))
    assert rows["bond_max"].max() < 0.9 * c["r_max"], rows["bond_max"].max()
    assert np.all(rows["Rg2"] > 0) and summary["chains"] == c["number"]
    assert summary["chain_bond_max"] == pytest.approx(rows["bond_max"].max())
    with gsd.hoomd.open(str(out / "trajectory.gsd")) as traj:
        frame = traj[-1]
    assert frame.bonds.N == c["number"] * (c["beads"] - 1)
    bead = frame.particles.types.index("bead")
    assert np.all(frame.particles.typeid[frame.bonds.group.ravel()] == bead)
    assert np.count_nonzero(frame.particles.typeid == bead) == c["number"] * c["beads"]
    return case, rows


def check_polymer(name, tmp_path):
    """One FENE chain of 32 beads in the 3D SDPD solvent, 2,000 steps: the liquid's checks (kT
    within its block error, momentum at round-off, no pairing), the chain outputs, and the chain
    neither collapses nor stretches: <R_g^2> over the second half lies between a compact
    globule's (3/5)(3N/(4 pi))^(2/3) (beads at the solvent's density; 2.3) and a straight rod's
    N^2/12 (85); measured 6.2."""
    out, summary = _run(name, tmp_path)
    case, rows = _chain_outputs(name, out, summary)
    kT = case["model"]["kT"]
    cols = thermo_columns(out)
    assert_temperature(cols, kT, name)
    assert_momentum_conserved(cols, math.sqrt(summary["N"] * kT), name)
    assert summary["pairing"]["paired_fraction"] < 0.01
    N = case["chains"]["beads"]
    assert 0.6 * (3 * N / (4 * math.pi)) ** (2 / 3) < summary["chain_Rg2"] < N ** 2 / 12.0


def check_polymer_shear(name, tmp_path):
    """Four FENE chains of 16 beads in the 2D solvent under Lees-Edwards shear 0.05, 1,500 steps
    (strain 1.5): the fluid's kT about the shear profile within its block error, no pairing, the
    chain outputs, the momentum changing only by the Lees-Edwards wraps (each crossing of the
    sheared boundary shifts a particle's v_x by gamma-dot L_y: the change of px_all is a whole
    multiple of gamma-dot L_y m, to 1e-9), and the chains' stress over the second half has the
    sign of a stretched, flow-aligned polymer: sigma_xy = -Pxy_bond > 0 and N1 = Pyy_bond -
    Pxx_bond > 0, each by more than 5 block errors (measured 18 and 6)."""
    out, summary = _run(name, tmp_path)
    case, rows = _chain_outputs(name, out, summary)
    cols = thermo_columns(out)
    assert_temperature(cols, case["model"]["kT"], name)
    assert summary["pairing"]["paired_fraction"] < 0.01
    gdot, Ly = case["flow"]["shear_rate"], case["system"]["n"][1] * case["system"]["spacing"]
    wraps = (cols["px_all"] - cols["px_all"][0]) / (gdot * Ly)
    assert np.abs(wraps - np.round(wraps)).max() < 1e-9
    half = len(cols["Pxy_bond"]) // 2
    for series in (-cols["Pxy_bond"][half:], cols["Pyy_bond"][half:] - cols["Pxx_bond"][half:]):
        mean, err = mean_and_error(series)
        assert mean > 5 * err, (mean, err)


def check_viscoelastic_shear(name, tmp_path):
    """Start-up of simple shear of the Oldroyd-B fluid at Wi = 1 (deterministic), 1,500 steps = 3
    lambda: thermo.csv's tau_xy and N1_p follow eta_p gamma-dot (1 - e^(-t/lambda)) and
    2 eta_p lambda gamma-dot^2 [1 - (1 + t/lambda) e^(-t/lambda)] within 3% at every row after
    lambda/10 (measured within 0.2%); the conformation in the last GSD frame is symmetric positive
    definite; no pairing; the momentum changes only by the Lees-Edwards wraps."""
    import gsd.hoomd
    out, summary = _run(name, tmp_path)
    case = _case(name)
    cols = thermo_columns(out)
    lam, eta_p, gdot = (case["viscoelastic"]["relaxation_time"], case["viscoelastic"]["eta_p"],
                        case["flow"]["shear_rate"])
    t = cols["time"]
    late = t > 0.1 * lam
    s = t[late] / lam
    assert np.abs(cols["tau_xy"][late] / (eta_p * gdot * (1 - np.exp(-s))) - 1).max() < 0.03
    assert np.abs(cols["N1_p"][late] / (2 * eta_p * lam * gdot ** 2 * (1 - (1 + s) * np.exp(-s))) - 1).max() < 0.03
    assert summary["pairing"]["paired_fraction"] < 0.01
    Ly = case["system"]["n"][1] * case["system"]["spacing"]
    wraps = (cols["px_all"] - cols["px_all"][0]) / (gdot * Ly)
    assert np.abs(wraps - np.round(wraps)).max() < 1e-9
    with gsd.hoomd.open(str(out / "trajectory.gsd")) as traj:
        c = traj[-1].log["particles/conformation"]
    assert np.all(c[:, 0] > 0) and np.all(c[:, 0] * c[:, 1] - c[:, 3] ** 2 > 0)


def check_viscoelastic_poiseuille(name, tmp_path):
    """Start-up of Poiseuille flow of the Oldroyd-B fluid between walls, 15,000 steps = 6 lambda:
    in every trajectory frame the mean velocity of the fluid within Delta of the centre line
    follows the Waters-King series (sdpd.analysis.reference_flows.oldroyd_b_poiseuille_transient,
    at the particles' mean y) within 5% of its peak (measured 1.7%), through the overshoot to
    1.94 times the steady value and the undershoot, and so does the velocity of every fluid layer
    (the whole profile's approach to the steady parabola); no pairing; the fluid stays between the
    walls, whose particles keep c = I."""
    import gsd.hoomd
    from sdpd.analysis.reference_flows import oldroyd_b_poiseuille_transient
    out, summary = _run(name, tmp_path)
    case = _case(name)
    ve, m, s = case["viscoelastic"], case["model"], case["system"]
    wall = math.ceil(case["kernel"]["rc_over_spacing"] - 1e-9) * s["spacing"]
    H = s["n"][1] * s["spacing"]
    t, u, y, layers = [], [], [], []
    edges = np.linspace(0.0, H, s["n"][1] + 1)
    with gsd.hoomd.open(str(out / "trajectory.gsd")) as traj:
        for frame in traj:
            fluid = frame.particles.typeid == 0
            yp = frame.particles.position[fluid, 1] + 0.5 * frame.configuration.box[1] - wall
            mid = np.abs(yp - 0.5 * H) < s["spacing"]
            t.append(frame.log["sdpd/time"][0])
            u.append(frame.particles.velocity[fluid, 0][mid].mean())
            y.append(yp[mid].mean())
            k = np.digitize(yp, edges) - 1
            layers.append([(yp[k == j].mean(), frame.particles.velocity[fluid, 0][k == j].mean())
                           for j in range(len(edges) - 1)])
            assert yp.min() > 0 and yp.max() < H
            walls = frame.log["particles/conformation"][~fluid]
            assert np.array_equal(walls, np.tile([1.0, 1.0, 1.0, 0.0, 0.0, 0.0], (walls.shape[0], 1)))
    ref = oldroyd_b_poiseuille_transient([np.mean(y)], t, case["flow"]["body_force"], s["rho0"], m["eta"],
                                         ve["eta_p"], ve["relaxation_time"], H)[:, 0]
    assert len(t) > 20 and ref.max() > 1.8 * ref[-1]
    assert np.abs(np.array(u) - ref).max() < 0.05 * ref.max(), np.abs(np.array(u) - ref).max() / ref.max()
    # the whole profile, layer by layer, in every frame: its approach to the steady parabola
    for ti, row in zip(t, layers):
        yl, ul = np.array(row).T
        series = oldroyd_b_poiseuille_transient(yl, [ti], case["flow"]["body_force"], s["rho0"], m["eta"],
                                                ve["eta_p"], ve["relaxation_time"], H, n_terms=100)[0]
        assert np.abs(ul - series).max() < 0.05 * ref.max(), (ti, np.abs(ul - series).max() / ref.max())
    assert summary["pairing"]["paired_fraction"] < 0.01


CHECKS = {"liquid2d": check_liquid, "smoke": check_liquid, "thermal_step3d": check_thermal_step,
          "poiseuille2d": check_poiseuille, "couette2d": check_couette,
          "reverse_poiseuille2d": check_reverse_poiseuille, "shear2d": check_shear,
          "taylor_couette2d": check_taylor_couette, "sedimentation3d": check_sedimentation,
          "suspension2d": check_suspension, "polymer3d": check_polymer, "polymer_shear2d": check_polymer_shear,
          "viscoelastic_shear2d": check_viscoelastic_shear,
          "viscoelastic_poiseuille2d": check_viscoelastic_poiseuille, "dpd_water": check_dpd_water,
          "mdpd_slab": check_mdpd_slab}


def test_every_built_in_case_has_a_check():
    assert set(CHECKS) | set(IN_OWN_FILES) == set(CASES)


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_built_in_case_runs_to_its_end_and_passes_its_check(name, tmp_path):
    CHECKS[name](name, tmp_path)
