import numpy as np
import pytest

from activemount import ActiveSDOF
from activemount.errors import ParameterError
from activemount.mounts import ACTIVE_MOUNT_D, MOUNT_D, PIEZO_MOUNT, Actuator

from helpers import RTOL_EXACT, assert_rel_close

F_BAND = np.geomspace(0.1, 500.0, 200)
M = 35.0  # kg, a quarter of a 140 kg powertrain on one mount
ACTUATOR = Actuator(f_a_hz=80.0, zeta=0.4)
#: One closed form evaluated two algebraically equal ways in float64: round-off ~10-100 eps (2.2e-16).
RTOL_FORM = 1e-12

SYSTEMS = {
    "hydraulic": ActiveSDOF(m=M, mount=ACTIVE_MOUNT_D),
    "hydraulic_2nd_order": ActiveSDOF(m=M, mount=ACTIVE_MOUNT_D.with_actuator(ACTUATOR)),
    "piezo": ActiveSDOF(m=M, mount=PIEZO_MOUNT),
}


def plant_frf(P, f_hz, excitation):
    """(H_excitation, H_u) per output from the interconnected plant; x_b and its rate combined."""
    w = 2 * np.pi * np.asarray(f_hz)
    H = np.asarray(P(1j * w))
    if excitation == "force":
        return H[:, 0], H[:, 1]
    return H[:, 0] + 1j * w * H[:, 1], H[:, 2]


@pytest.mark.parametrize("excitation", ["force", "base"])
@pytest.mark.parametrize("name", list(SYSTEMS), ids=list(SYSTEMS))
def test_plant_agrees_with_direct_formulas(name, excitation):
    sdof = SYSTEMS[name]
    P = sdof.plant(excitation)
    assert P.output_labels == ["x", "d", "F_T", "x_A"]
    assert P.input_labels == (["F", "u"] if excitation == "force" else ["x_b", "x_b_dot", "u"])
    He, Hu = plant_frf(P, F_BAND, excitation)
    R = sdof.frf(F_BAND, excitation).frdata
    for i, out in enumerate(P.output_labels):
        if out != "x_A":
            assert_rel_close(He[i], R[i, 0], RTOL_EXACT, f"{out} / excitation")
        if out != "F_T":
            assert_rel_close(Hu[i], R[i, 1], RTOL_EXACT, f"{out} / u")
    # F_T / u = m s^2 K_TA T / Delta vanishes like s^2 at low frequency while the state
    # space sums K_TP x and K_TA x_A: judge its error against those summands.
    KTU = sdof.mount.K_TU(F_BAND)
    err = np.abs(Hu[2] - R[2, 1]) / np.abs(KTU)
    assert err.max() <= RTOL_EXACT, f"F_T / u: error {err.max():.3g} of |K_TU|"
    assert P.nstates == 2 + sdof.mount.statespace().nstates


def test_static_limits():
    sdof = SYSTEMS["hydraulic"]
    R = sdof.frf([1e-7], "force").frdata[:, :, 0]
    assert R[2, 0] == pytest.approx(1.0, rel=1e-6)              # static equilibrium: F_T = F
    assert R[0, 0] == pytest.approx(1 / MOUNT_D.static_stiffness, rel=1e-6)
    # a static actuator stroke moves the mass by -K_TA/K_TP of it and transmits nothing
    assert R[2, 1] == pytest.approx(0.0, abs=1e-6 * ACTIVE_MOUNT_D.static_active_stiffness)
    assert R[0, 1].real == pytest.approx(-ACTIVE_MOUNT_D.static_active_stiffness / MOUNT_D.static_stiffness,
                                         rel=1e-6)
    Rb = sdof.frf([1e-7], "base").frdata[:, :, 0]
    assert Rb[0, 0] == pytest.approx(1.0, rel=1e-6)              # the mass follows the base


def test_static_deflection_hand_derived():
    # m g / (k_r + A_r^2 / (C_1 + C_2)) with Mount D's published values ([Review] section 3): the rubber
    # carries the load
    expected = 35.0 * 9.80665 / (320e3 + 3.31e-3**2 / (2.5e-11 + 2.4e-9))
    assert SYSTEMS["hydraulic"].static_deflection_m == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("excitation", ["force", "base"])
@pytest.mark.parametrize("name", list(SYSTEMS), ids=list(SYSTEMS))
def test_optimum_cancels_force_and_matches_closed_form(name, excitation):
    sdof = SYSTEMS[name]
    f = np.array([2.0, 8.0, 16.0, 19.1, 30.0, 60.0, 200.0])
    amp = 150.0 if excitation == "force" else 0.2e-3
    opt = sdof.optimal_sinusoidal_input(f, amplitude=amp, excitation=excitation, limits=None)
    assert opt.X_A.shape == (1, f.size) and opt.forces_active.shape == (1, f.size)
    assert not opt.limited.any() and opt.stroke_limit_m is None
    assert opt.excitation == ("F" if excitation == "force" else "x_b")
    assert opt.excitation_unit == ("N" if excitation == "force" else "m")
    FT, FT0 = opt.forces_active[0], opt.forces_passive[0]
    # Cancellation of two terms of size |F_T0| in float64: ~10 eps of |F_T0|.
    assert np.all(np.abs(FT) <= 1e-9 * np.abs(FT0))
    # Closed form: force excitation, the mass moves freely, X = F0 / (m s^2), and
    # X_A = -K_TP X / K_TA; base excitation, the mass stands still, X_A = K_TP X_b / K_TA.
    w = 2 * np.pi * f
    KTP, KTA = sdof.mount.K_TP(f), sdof.mount.K_TA(f)
    z = KTP * amp / (sdof.m * w**2 * KTA) if excitation == "force" else KTP * amp / KTA
    assert_rel_close(opt.X_A[0], np.abs(z), 1e-12, "X_A")
    # Phases in rad: round-off of angle(), ~eps pi.
    assert np.allclose(np.angle(np.exp(1j * (opt.phi_A[0] - np.angle(z)))), 0.0, atol=1e-12)
    # Applying it to the interconnected plant (command U with its phase) gives F_T ~ 0
    He, Hu = plant_frf(sdof.plant(excitation), f, excitation)
    U = opt.command[0]
    assert np.all(np.abs(He[2] * amp + Hu[2] * U) <= 1e-7 * np.abs(He[2] * amp))
    x_free, scale = (amp / (-sdof.m * w**2), amp / (sdof.m * w**2)) if excitation == "force" else (0 * w, amp)
    # State-space FRF of the plant vs closed form: eps x cond(sI - A) x the band's dynamic range, far below 1e-7.
    assert np.all(np.abs(He[0] * amp + Hu[0] * U - x_free) <= 1e-7 * scale)
    assert_rel_close(U, opt.x_A[0] / sdof.mount.actuator.transfer(f), RTOL_FORM, "command")
    # the fluid pressure of the check is the interconnected plant's p (internal outputs)
    P = sdof.plant(excitation, internal=True)
    sig = sdof.mount.pressure_signal
    Hei, Hui = plant_frf(P, f, excitation)
    k = P.output_labels.index(sig)
    # The same state-space FRF as above: far below 1e-7.
    assert_rel_close(opt.check.pressure_pa[0], np.abs(Hei[k] * amp + Hui[k] * U), 1e-7, "pressure")


def test_stroke_limit_active_respected_and_optimal():
    sdof = SYSTEMS["hydraulic"]
    f = np.array([3.0, 10.0, 19.1, 40.0])
    free = sdof.optimal_sinusoidal_input(f, amplitude=200.0, limits=None)
    limit = 0.5 * np.median(free.X_A)
    opt = sdof.optimal_sinusoidal_input(f, amplitude=200.0, stroke_limit_m=limit, limits=None)
    lim = opt.limited[0]
    assert lim.any() and not lim.all() and np.array_equal(lim, opt.stroke_limited[0])
    # Radial projection onto the stroke circle: on it, and the optimum below any grid point, to round-off.
    assert np.all(opt.X_A <= limit * (1 + RTOL_FORM))
    assert np.allclose(opt.X_A[0, lim], limit, rtol=RTOL_FORM)
    assert np.allclose(opt.phi_A, free.phi_A, atol=1e-12)                    # phase kept
    FT, FT0 = opt.forces_active[0], opt.forces_passive[0]
    assert_rel_close(np.abs(FT[lim]), np.abs(FT0[lim]) * (1 - limit / free.X_A[0, lim]), 1e-9,
                     "residual |a| (1 - L / |z*|)")
    # brute force over the disc |z| <= L
    r = np.linspace(0, limit, 401)[:, None]
    th = np.linspace(-np.pi, np.pi, 1441)[None, :]
    Z = (r * np.exp(1j * th)).ravel()
    H = sdof.frf(f).frdata
    for i in np.flatnonzero(lim):
        grid = np.abs(H[2, 0, i] * 200.0 + H[2, 1, i] * Z)
        assert np.abs(FT[i]) <= grid.min() * (1 + RTOL_FORM)
        k = np.argmin(grid)
        assert abs(Z[k] - opt.x_A[0, i]) <= 2 * (limit / 400 + limit * 2 * np.pi / 1440)


def test_stroke_limit_from_the_actuator_and_command_dynamics():
    mount = ACTIVE_MOUNT_D.with_actuator(Actuator(f_a_hz=80.0, zeta=0.4, stroke_limit_m=1e-5))
    sdof = ActiveSDOF(m=M, mount=mount)
    opt = sdof.optimal_sinusoidal_input([5.0, 50.0, 80.0], amplitude=100.0)
    assert opt.stroke_limit_m == 1e-5 and opt.stroke_limited.all()
    assert np.allclose(opt.X_A, 1e-5, rtol=RTOL_FORM)  # on the 1e-5 m stroke circle (a radial projection)
    # the command carries the inverse actuator: |U| = |X_A| / |T| (T(f_a) = 1 / (2 zeta) at -90 deg)
    assert opt.U[0, 2] == pytest.approx(1e-5 * 2 * 0.4, rel=1e-12)
    assert np.degrees(opt.phi_U[0, 2] - opt.phi_A[0, 2]) % 360 == pytest.approx(90.0, abs=1e-9)


def test_device_limits_by_default_static_pressure_and_cavitation():
    from activemount.active import P_VAPOUR_PA
    from activemount.mounts import P_ATM

    sdof = SYSTEMS["hydraulic"]
    lim = sdof.actuator_limits()[0]
    e = ACTIVE_MOUNT_D
    # the weight compresses the mount (the SDOF's sign): p_static = A_r x_s / (C_1 + C_2) > 0
    assert lim.static_pressure_pa == pytest.approx(e.A_r * sdof.static_deflection_m / (e.C_1 + e.C_2), rel=1e-12)
    assert lim.static_pressure_pa > 0 and lim.min_pressure_limit_pa == P_VAPOUR_PA
    f = np.linspace(1.0, 50.0, 50)
    opt = sdof.optimal_sinusoidal_input(f, amplitude=100.0)
    # project_onto_discs accepts a point within its own feasibility tolerance, rtol 1e-9 of the radius.
    assert opt.check.ok.all() and np.all(opt.X_A <= 1e-3 * (1 + 1e-9))
    free = sdof.optimal_sinusoidal_input(f, amplitude=100.0, limits=None)
    v = free.check.violations
    assert any("exceeds the 1 mm limit" in t for t in v) and any("upper chamber cavitates" in t for t in v)
    # the cavitation margin is the closed form P_ATM + p_static - |p| - p_v
    np.testing.assert_allclose(free.check.cavitation_margin_pa[0],
                               P_ATM + lim.static_pressure_pa - free.check.pressure_pa[0] - P_VAPOUR_PA)


def test_one_result_class_and_deprecated_names():
    import warnings

    import activemount.active.sdof as sdof_module
    from activemount.active import SinusoidalInputResult
    from activemount.errors import ActiveMountDeprecationWarning

    with pytest.warns(ActiveMountDeprecationWarning, match="SinusoidalOptimum"):
        assert sdof_module.SinusoidalOptimum is SinusoidalInputResult
    opt = SYSTEMS["hydraulic"].optimal_sinusoidal_input([10.0, 20.0], amplitude=10.0)
    with pytest.warns(ActiveMountDeprecationWarning, match="'F_T' is deprecated"):
        np.testing.assert_array_equal(opt.F_T, opt.forces_active[0])
    with pytest.warns(ActiveMountDeprecationWarning, match="'frequency_hz' is deprecated"):
        np.testing.assert_array_equal(opt.frequency_hz, opt.f_hz)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert opt.torque_nm is None and opt.amplitude == 10.0


@pytest.mark.parametrize("kwargs, match", [
    (dict(f_hz=0.0), r"'f_hz' = 0 .*must be positive"),
    (dict(f_hz=10.0, stroke_limit_m=0.0), r"'stroke_limit_m' = 0 .*must be positive"),
    (dict(f_hz=10.0, stroke_limit_m=-1e-3), r"'stroke_limit_m' = -0.001 .*must be positive"),
    (dict(f_hz=10.0, amplitude=-1.0), r"'amplitude' = -1 .*must be positive"),
    (dict(f_hz=10.0, excitation="torque"), r"'excitation' = 'torque' .*one of 'force', 'base'"),
], ids=["f_zero", "stroke_zero", "stroke_negative", "amplitude_negative", "excitation_unknown"])
def test_optimum_bad_input(kwargs, match):
    with pytest.raises(ParameterError, match=rf"ActiveSDOF.optimal_sinusoidal_input: .*{match}"):
        SYSTEMS["hydraulic"].optimal_sinusoidal_input(**kwargs)


def test_bad_systems():
    with pytest.raises(ParameterError, match=r"ActiveSDOF: parameter 'm' = 0 .*must be positive"):
        ActiveSDOF(m=0.0, mount=ACTIVE_MOUNT_D)
    with pytest.raises(ParameterError, match=r"ActiveSDOF: parameter 'mount' = .*must be an active mount"):
        ActiveSDOF(m=M, mount=MOUNT_D)
    with pytest.raises(ParameterError, match="no actuator authority"):
        ActiveSDOF(m=M, mount=ACTIVE_MOUNT_D.replace(A_A=0.0)).optimal_sinusoidal_input(10.0)
    with pytest.raises(ParameterError, match=r"'excitation' = 'torque'"):
        SYSTEMS["hydraulic"].plant("torque")


def test_internal_outputs_and_plot(tmp_path):
    P = SYSTEMS["hydraulic"].plant("base", internal=True)
    assert P.output_labels == ["x", "d", "F_T", "x_A", "p_1", "p_2", "q_i"]
    opt = SYSTEMS["hydraulic"].optimal_sinusoidal_input(np.linspace(1, 50, 50), amplitude=100.0,
                                                        stroke_limit_m=2e-5)
    fig = opt.plot()
    assert len(fig.axes) == 3
    # u = 0 is feasible: the reduction is >= 0 up to round-off (8.7 dB per unit relative error, ~1e-14 dB).
    assert np.all(np.isfinite(opt.reduction_db)) and np.all(opt.reduction_db >= -1e-9)
