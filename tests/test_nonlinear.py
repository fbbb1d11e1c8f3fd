"""Nonlinear fluid model of Mount D: laws, linear limit, harmonic limit, volume balance, vacuum."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.integrate
from hypothesis import given, settings
from hypothesis import strategies as st

from activemount.errors import ParameterError
from activemount.io import realistic_profile
from activemount.mounts import (
    MOUNT_D,
    MOUNT_D_FREE_PUBLISHED,
    MOUNT_D_NONLINEAR,
    P_ATM,
    ConstantCompliance,
    Decoupler,
    LTVHydraulicMount,
    MeanLoadBottomCompliance,
    StagedTopCompliance,
    TrackResistance,
    simulate,
    sinusoid,
    step_excitation,
)

FIXED = MOUNT_D_NONLINEAR.with_fixed_decoupler()
TOP = MOUNT_D_NONLINEAR.top


def maxrel(a, b):
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


# ------------------------------------------------------------------ C_1(p_1): unit decision
def test_vacuum_polynomial_in_kpa_is_the_published_formula():
    # [Review] Table 1(b) (the hydraulic-mount review, docs/references.md): C_1 = -7e-45 p_1^17 + 2.5e-11
    # below p_a, evaluated here with p_1 in kPa
    law = TOP.replace(gas_content=0.0)
    for p_kpa in (-10.0, -60.0, -93.0, -100.0):
        assert law.compliance(p_kpa * 1e3) == pytest.approx(-7e-45 * p_kpa**17 + 2.5e-11, rel=1e-12)


def test_softening_sets_in_only_near_full_vacuum_in_kpa():
    # physical consequence of the kPa reading: a linear band down to about half vacuum,
    # then softening to a few C_10 close to full vacuum, never negative or infinite above it.
    c = TOP.compliance(np.array([-1e3, -2e4, -5e4]))
    assert np.all(np.abs(c / TOP.C_10 - 1) < 0.03)
    assert 2 < TOP.compliance(-0.95e5) / TOP.C_10 < 10
    p = np.linspace(-0.999 * P_ATM, 0.0, 2001)
    c = TOP.compliance(p)
    assert np.all(np.isfinite(c)) and np.all(c >= TOP.C_10) and np.all(np.diff(c) <= 0)


def test_literal_pa_reading_would_blow_up_for_tiny_suctions():
    # the same polynomial read in Pa: 1 kPa of suction would give 1e17 C_10, i.e. no overshoot at all
    law = TOP.replace(polynomial_unit_pa=1.0, gas_content=0.0)
    assert law.compliance(-1e3) > 1e15 * law.C_10
    assert law.compliance(-94.1) == pytest.approx(2 * law.C_10, rel=0.01)  # doubling at -94 Pa


def test_cavitation_volume_diverges_so_absolute_pressure_stays_positive():
    assert TOP.compliance(-P_ATM) == np.inf
    v = TOP.volume(-P_ATM + np.array([1e3, 1e1, 1e-1]))
    assert np.all(np.diff(v) < 0) and v[-1] < -1e-2  # more than any piston stroke (A_r x ~ 1e-5 m^3)


@pytest.mark.parametrize("p", [-0.99 * P_ATM, -7e4, -1e3, 3e4, 6e4, 1.5e5, 4e5], ids=lambda p: f"{p / 1e3:g}kPa")
def test_volume_is_integral_of_compliance(p):
    quad, _ = scipy.integrate.quad(lambda q: TOP.compliance(q), 0.0, p, points=[TOP.p_lo, TOP.p_hi],
                                   epsabs=0, epsrel=1e-11, limit=200)
    # quad to epsrel 1e-11 with the kinks as break points; 1e-8 leaves margin for its error estimate near vacuum.
    assert TOP.volume(p) == pytest.approx(quad, rel=1e-8)


def test_stiffening_stage_is_continuous_and_reaches_c1s():
    # The law at its own break points (smoothstep ends): the closed form's round-off, a few ulp.
    assert TOP.compliance(TOP.p_lo) == pytest.approx(TOP.C_10, rel=1e-12)
    assert TOP.compliance(TOP.p_hi) == pytest.approx(TOP.C_1s, rel=1e-12)
    assert TOP.compliance(1e6) == pytest.approx(TOP.C_1s, rel=1e-12)
    c = TOP.compliance(np.linspace(0, 5e5, 501))
    assert np.all(np.diff(c) <= 0) and np.max(np.abs(np.diff(c))) < 0.02 * TOP.C_10


def test_bottom_compliance_reaches_the_published_fig5_ratio_at_full_load():
    b = MOUNT_D_NONLINEAR.bottom
    assert b.compliance(0.0) == b.C_20 == 2.4e-9
    assert b.compliance(-2e-3) == b.C_20  # extension does not stiffen
    assert b.compliance(3.7e-3) == pytest.approx(2.4e-9 / 1.8, rel=1e-12)  # [Review] Fig. 5: C_2e = C_20 / 1.8


def test_track_law_from_geometry():
    t = TrackResistance.from_geometry(3.45e7, I_i=2.81e6, l_i=0.236, rho=1000.0, loss_coefficient=1.0)
    area = 1000.0 * 0.236 / 2.81e6
    assert t.R_turb == pytest.approx(1000.0 / (2 * area**2))
    q = np.array([-2e-4, 0.0, 1e-4])
    # The same expression evaluated twice: a few ulp.
    np.testing.assert_allclose(t.pressure_drop(q), 3.45e7 * q + t.R_turb * np.abs(q) * q, rtol=1e-14)
    assert t.resistance(1e-4) > t.resistance(0.0) == 3.45e7


# ------------------------------------------------------------------ operating point
def test_static_load_gives_the_published_mean_displacement():
    # [Review] Table 1(b): x_m = -3.7 mm at F_m = -1200 N (its sign); the package's sign flips both
    x = MOUNT_D_NONLINEAR.mean_displacement_for_load(1200.0)
    assert x == pytest.approx(3.7e-3, rel=0.02)
    p = MOUNT_D_NONLINEAR.equilibrium_pressure(x)
    V1, V2 = MOUNT_D_NONLINEAR.volumes(p, p, x)
    # brentq solves the balance to rtol 1e-14 in p: the volumes balance to round-off.
    assert V1 + V2 == pytest.approx(MOUNT_D_NONLINEAR.A_r * x, rel=1e-12)


def test_linearized_parameters_are_mount_d():
    ql = FIXED.linearized().quasi_linear()
    for name in ("k_r", "b_r", "A_r", "C_1", "C_2", "I_i", "R_i"):
        # Copies of the linear parameters (or one product of them): a few ulp.
        assert getattr(ql, name) == pytest.approx(getattr(MOUNT_D, name), rel=1e-14)
    qf = MOUNT_D_NONLINEAR.quasi_linear()
    assert qf.I_d == pytest.approx(MOUNT_D_FREE_PUBLISHED.I_d) and qf.R_d == pytest.approx(MOUNT_D_FREE_PUBLISHED.R_d)


# ------------------------------------------------------------------ linear limit: three methods agree
@pytest.mark.timeout(120)
@pytest.mark.parametrize("nl, lin", [(FIXED, MOUNT_D), (MOUNT_D_NONLINEAR, MOUNT_D_FREE_PUBLISHED)],
                         ids=["fixed", "free"])
def test_all_nonlinearities_off_equals_ltv_one_stage_and_statespace(nl, lin):
    exc = step_excitation(0.5, 2.0, 0.02)
    dt, t_end = 2e-5, 0.25
    r_ss = simulate(lin, exc, t_end, dt=dt)
    # Integrator tolerances far below the comparison's: the reference's input interpolation dominates.
    r_nl = simulate(nl.linearized(), exc, t_end, dt=dt, rtol=1e-11, atol=1e-13)
    r_ltv = simulate(LTVHydraulicMount.single_stage(lin), exc, t_end, dt=dt)
    # The linear and LTV solutions take the input linear between samples: the raised cosine's
    # interpolation error is (pi dt / rise)^2 / 8 = 1.2e-6 of its peak; 10 times that for the response.
    tol = 10 * (np.pi * dt / 0.02) ** 2 / 8
    for name in ("F_T", "p_1", "p_2", "q_i"):
        ref = r_ss.signal(name)
        assert maxrel(r_nl.signal(name), ref) < tol, name
        assert maxrel(r_ltv.signal(name), ref) < tol, name


# ------------------------------------------------------------------ harmonic limit
def _first_harmonic(r, f_hz, cycles=4):
    # exactly `cycles` periods (the last sample closes the window, so it is left out): the
    # static part (F_m of several hundred N at a mean offset) must not leak into the harmonic.
    t = r.time
    n = round(cycles / (f_hz * (t[1] - t[0])))
    sel = slice(t.size - 1 - n, t.size - 1)
    e = np.exp(-2j * np.pi * f_hz * t[sel])
    F = 2 * np.mean(r.signal("F_T")[sel] * e)
    X = 2 * np.mean(r.signal("x")[sel] * e)
    return F / X


@pytest.mark.timeout(120)
@pytest.mark.parametrize("f_hz, mean_mm", [(4.0, 0.0), (12.0, 0.0), (19.0, 0.0), (45.0, 0.0), (150.0, 0.0),
                                           (19.0, 2.0)], ids=lambda v: f"{v:g}")
def test_small_amplitude_sinusoid_matches_dynamic_stiffness(f_hz, mean_mm):
    # Mount D with its free decoupler: 0.01 mm keeps the plate off its cage, the pressures in the
    # linear band and the track flow laminar, so the first harmonic must be the linear K(f) at x_m.
    exc = sinusoid(0.01, f_hz, mean_mm=mean_mm)
    t_end = np.ceil(1.6 * f_hz) / f_hz  # whole cycles; ~10 track decay times
    r = simulate(MOUNT_D_NONLINEAR, exc, t_end, dt=1 / (f_hz * 64), rtol=1e-8)
    K_ref = MOUNT_D_NONLINEAR.quasi_linear(x_m=mean_mm * 1e-3).dynamic_stiffness(f_hz)
    K = _first_harmonic(r, f_hz)
    assert abs(K - K_ref) / abs(K_ref) < 0.01
    assert np.max(np.abs(r.signal("x_d"))) < 0.5 * MOUNT_D_NONLINEAR.decoupler.gap


# ------------------------------------------------------------------ volume balance and vacuum
@pytest.mark.timeout(120)
@pytest.mark.parametrize("model", [FIXED, MOUNT_D_NONLINEAR], ids=["fixed", "free"])
@pytest.mark.parametrize("a, b, rise", [(3.7, 0.0, 0.01), (3.7, -3.0, 0.004), (0.0, 3.7, 0.01)],
                         ids=["unload", "hard-unload", "load"])
def test_volume_conserved_and_absolute_pressure_positive(model, a, b, rise):
    # The ODE conserves V_1(p_1) + V_2 - A_r x exactly; what remains is the integrator's
    # global error, which is its local tolerance accumulated over ~1e3 steps (~1e3 rtol) and amplified
    # by the large compliance near vacuum: 1e4 rtol bounds it.  It must shrink with rtol.
    exc = step_excitation(a, b, rise)
    stroke = model.A_r * max(abs(a), abs(b)) * 1e-3
    errors = {}
    for rtol in (1e-6, 1e-9):
        r = simulate(model, exc, 0.3, dt=2e-4, rtol=rtol)
        p1, p2, xm, x = (r.signal(n) for n in ("p_1", "p_2", "x_m", "x"))
        V1, V2 = model.volumes(p1, p2, xm)
        errors[rtol] = np.max(np.abs(V1 + V2 - model.A_r * x)) / stroke
        assert errors[rtol] < 1e4 * rtol
        assert np.min(P_ATM + p1) > 0.0
    # Global error proportional to rtol: 1000 times smaller rtol must give at least 100 times less.
    assert errors[1e-9] < errors[1e-6] / 100
    if b < a:  # unloading draws the upper chamber to (nearly) full vacuum
        assert np.min(P_ATM + p1) < 0.05 * P_ATM


@pytest.mark.timeout(60)
def test_decoupler_closes_at_large_amplitude():
    r = simulate(MOUNT_D_NONLINEAR, sinusoid(1.0, 5.0), 0.6, dt=2e-4)
    xd = r.signal("x_d")
    half = 0.5 * MOUNT_D_NONLINEAR.decoupler.gap
    assert np.max(np.abs(xd)) > half  # it reaches the cage ...
    assert np.max(np.abs(xd)) < 1.03 * half  # ... and stays there (penetration below 3 % of the gap)


# ------------------------------------------------------------------ C_2(x_m): mean pressure build-up
@pytest.mark.timeout(60)
def test_c2_of_xm_builds_up_mean_pressure_that_constant_c20_misses():
    prof = realistic_profile()
    varying = simulate(FIXED, prof, 10.0, rtol=1e-4)
    # Integrator tolerance 1e-4: far below the 3 % the mean pressure is compared at.
    constant = simulate(FIXED.replace(bottom=ConstantCompliance(2.4e-9)), prof, 10.0, rtol=1e-4)
    late = varying.time > 5.0
    x_bar = np.mean(varying.signal("x")[late])
    p_var, p_const = np.mean(varying.signal("p_2")[late]), np.mean(constant.signal("p_2")[late])
    # static balance, independent of the integration: mean p_2 = A_r x / (C_1 + C_2)
    assert p_const == pytest.approx(FIXED.A_r * x_bar / (2.5e-11 + 2.4e-9), rel=0.03)
    assert p_var / p_const > 1.4  # the mean pressure build-up of [Review] Fig. 5 (C_2e = C_20/1.8 at full load)
    assert x_bar > 2.5e-3


# ------------------------------------------------------------------ the NonlinearIOSystem
def test_iosystem_signals_and_same_rhs_as_simulate():
    sys = FIXED.iosystem(name="D")
    assert isinstance(sys, control.NonlinearIOSystem)
    assert sys.input_labels == ["x", "x_dot"]
    assert sys.output_labels == ["F_T", "p_1", "p_2", "q_i", "q_d", "x_d", "x_m"]
    exc = step_excitation(0.0, 1.0, 0.02)
    t = np.linspace(0, 0.1, 401)
    U = np.vstack([exc.x(t), exc.x_dot(t)])
    z0 = FIXED.equilibrium_state(0.0) / FIXED.state_units()
    # Both integrations at rtol 1e-9: their difference is the input interpolation bounded below.
    io = control.input_output_response(sys, t, U, z0, solve_ivp_method="LSODA",
                                       solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-12, max_step=2.5e-4))
    r = simulate(FIXED, exc, 0.1, dt=2.5e-4, rtol=1e-9)
    # input_output_response takes the input linear between the samples; simulate evaluates it exactly:
    # the raised cosine's interpolation error is (pi dt / rise)^2 / 8 = 1.9e-4 of its peak.
    assert maxrel(np.asarray(io.outputs)[0], r.signal("F_T")) < 2 * (np.pi * 2.5e-4 / 0.02) ** 2 / 8


# ------------------------------------------------------------------ analytic Jacobian
DEC = MOUNT_D_NONLINEAR.decoupler
HALF, D_S = 0.5 * DEC.gap, 0.01 * DEC.gap  # cage at +-HALF; contact damping ramps in over D_S
# Physical ranges of each law's branches, kept clear of its kinks (p_1 = 0, p_lo, p_hi; x_d = +-HALF,
# +-(HALF + D_S); x_m = 0) by far more than the finite-difference step.  |v_d| < 0.5 m/s keeps the
# contact force on the penetration side (the clip to zero sets in below -0.69 m/s).
P1_BRANCHES = {"vacuum": (-0.97 * P_ATM, -2e3), "linear": (2e3, 4.8e4), "stiffening": (5.2e4, 2.45e5),
               "stiff": (2.6e5, 6e5)}
XD_BRANCHES = {"free": (-0.98 * HALF, 0.98 * HALF), "ramp+": (HALF + 0.1 * D_S, HALF + 0.9 * D_S),
               "cage+": (HALF + 1.1 * D_S, HALF + 4 * D_S), "ramp-": (-HALF - 0.9 * D_S, -HALF - 0.1 * D_S),
               "cage-": (-HALF - 4 * D_S, -HALF - 1.1 * D_S)}


def _fd_jacobian(model, z, x, xd):
    """Central differences of the NonlinearIOSystem's own dynamics (not the analytic kernels)."""
    sys = model.iosystem()
    u = np.array([x, xd])
    J = np.empty((z.size, z.size))
    for j in range(z.size):
        h = 1e-6 * max(abs(z[j]), 1e-2)
        zp, zm = z.copy(), z.copy()
        zp[j] += h
        zm[j] -= h
        J[:, j] = (sys.dynamics(0.0, zp, u) - sys.dynamics(0.0, zm, u)) / (2 * h)
    return J


def _state(model, p1, V2, q, xd, v, xm):
    phys = [p1, V2, q] + ([xd, v] if model.decoupler is not None else []) + [xm]
    return np.array(phys) / model.state_units()


@settings(max_examples=40, deadline=None)
@given(p_branch=st.sampled_from(sorted(P1_BRANCHES)), xd_branch=st.sampled_from(sorted(XD_BRANCHES)),
       s_p=st.floats(0, 1), s_xd=st.floats(0, 1), V2=st.floats(-3e-5, 3e-5), q=st.floats(-3e-4, 3e-4),
       v=st.floats(-0.5, 0.5), xm=st.one_of(st.floats(-3e-3, -1e-4), st.floats(1e-4, 5e-3)),
       x=st.floats(-5e-3, 5e-3), x_dot=st.floats(-0.3, 0.3), free=st.booleans())
def test_analytic_jacobian_equals_finite_differences(p_branch, xd_branch, s_p, s_xd, V2, q, v, xm, x, x_dot, free):
    # every branch of every law: vacuum/gas, linear band, smoothstep stiffening, saturated C_1s;
    # plate free, in the damping ramp and fully on the cage at either side; C_2(x_m) with and
    # without mean load; the turbulent track term at any flow
    model = MOUNT_D_NONLINEAR if free else FIXED
    lo, hi = P1_BRANCHES[p_branch]
    a, b = XD_BRANCHES[xd_branch]
    z = _state(model, lo + s_p * (hi - lo), V2, q, a + s_xd * (b - a), v, xm)
    J = model.jacobian(z, x, x_dot)
    J_fd = _fd_jacobian(model, z, x, x_dot)
    scale = np.max(np.abs(J_fd), axis=1, keepdims=True)  # rows differ by 1e8 in magnitude
    assert np.max(np.abs(J - J_fd) / scale) < 1e-6


def test_jacobian_in_full_contact_has_the_contact_spring_and_mode():
    # plate resting on the upper cage beyond the damping ramp: dF_c/dx_d = -k_c exactly, and the
    # linearisation has the plate mode at the contact frequency with damping (b_d + c_c)/(2 sqrt(k_c m_d))
    # (the fluid adds A_d^2/C_1 = 1e4 N/m to k_c = 2.4e7 N/m: below 1e-3 of it).
    m = MOUNT_D_NONLINEAR
    u = m.state_units()
    J = m.jacobian(_state(m, 2e4, 1e-5, 0.0, HALF + 2 * D_S, 0.0, 3.7e-3), 3.7e-3, 0.0)
    assert J[4, 3] * m.decoupler.m_d * u[4] / u[3] == pytest.approx(-DEC.contact_stiffness, rel=1e-12)
    lam = np.linalg.eigvals(J)
    fast = lam[np.argmax(np.abs(lam))]
    zeta = (DEC.b_d + DEC.contact_damping) / (2 * np.sqrt(DEC.contact_stiffness * DEC.m_d))
    # The fluid adds 4e-4 of k_c (see above), so the mode moves by ~2e-4 (the square root): 2e-3 leaves margin.
    assert abs(fast) / (2 * np.pi) == pytest.approx(DEC.contact_frequency_hz, rel=2e-3)
    assert -fast.real / abs(fast) == pytest.approx(zeta, rel=2e-3)
    # in the free gap the plate has no spring at all
    J = m.jacobian(_state(m, 2e4, 1e-5, 0.0, 0.3 * HALF, 0.0, 3.7e-3), 3.7e-3, 0.0)
    assert J[4, 3] == 0.0


@pytest.mark.parametrize("nl, lin", [(FIXED, MOUNT_D), (MOUNT_D_NONLINEAR, MOUNT_D_FREE_PUBLISHED)],
                         ids=["fixed", "free"])
def test_jacobian_of_linearized_model_has_the_linear_poles(nl, lin):
    # all laws off: the Jacobian's eigenvalues are the poles of the linear state space, plus
    # -1/tau_m (mean filter), 0 (the conserved volume V_1 + V_2 - A_r x) and, with the plate,
    # 0 (its position, which feeds back only through the cage)
    L = nl.linearized()
    lam = np.linalg.eigvals(L.jacobian(np.zeros(len(L.state_names)), 0.0, 0.0))
    zeros = [0.0] * (2 if nl.decoupler is not None else 1)
    ref = np.concatenate([np.linalg.eigvals(np.asarray(lin.statespace().A)), [-1 / nl.mean_time_constant_s], zeros])
    # Eigenvalues of a non-normal J: error ~ eps |J| x eigenvector conditioning; zero ones need the atol.
    np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(ref), rtol=1e-9, atol=1e-9)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("make, match", [
    (lambda: Decoupler(gap=0.0), r"Decoupler: parameter 'gap' = 0 violates the rule: must be positive"),
    (lambda: Decoupler(gap=-1e-3), r"'gap' = -0.001 .*positive"),
    (lambda: StagedTopCompliance(vacuum_exponent=16), r"'vacuum_exponent' = 16 .*odd"),
    (lambda: StagedTopCompliance(p_lo=2e5, p_hi=1e5), r"'p_hi' = 100000 .*>="),
    (lambda: StagedTopCompliance(C_10=float("nan")), r"'C_10' = nan .*finite"),
    (lambda: MeanLoadBottomCompliance(stiffening_ratio=0.5), r"'stiffening_ratio' = 0.5 .*>= 1"),
    (lambda: MOUNT_D_NONLINEAR.replace(top=2.5e-11), r"'top' = 2.5e-11 .*StagedTopCompliance"),
    (lambda: MOUNT_D_NONLINEAR.replace(k_r=-1.0), r"'k_r' = -1 .*positive"),
    (lambda: MOUNT_D_NONLINEAR.jacobian(np.zeros(4), 0.0, 0.0), r"jacobian: parameter 'z' .*shape \(6\)"),
    (lambda: MOUNT_D_NONLINEAR.jacobian(np.zeros(6), float("inf"), 0.0), r"jacobian: parameter 'x' = inf"),
], ids=["gap-zero", "gap-negative", "even-exponent", "band", "nan", "ratio", "law-type", "k_r", "jac-shape",
        "jac-x"])
def test_bad_parameters_clear_errors(make, match):
    with pytest.raises(ParameterError, match=match):
        make()
