"""Filtered-x LMS: the time-domain run, its harmonic fixed point, the least-squares bound, safeguards, bad inputs."""

import json
import math
import warnings

import control
import numpy as np
import pytest

import activemount as am
from activemount.active import least_squares_bound
from activemount.active.engine import SpeedProfile, inline_four, order_track
from activemount.active.feedforward import (
    FxLMSDivergenceError,
    FxLMSDivergenceWarning,
    convergence_cycles,
    harmonic_convergence_cycles,
    harmonic_fxlms,
    order_amplitudes,
    order_sweep,
    sample_rate_rule,
    simulate_fxlms,
)
from activemount.active.feedforward.common import _discrete, _simulate_open
from activemount.errors import ParameterError

from helpers import REPO

FOUR = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]
pytestmark = pytest.mark.timeout(300)


@pytest.fixture(scope="module")
def system():
    return am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml")


def _td_cost(resp, names=FOUR):
    amps = order_amplitudes(resp, names)
    return sum(abs(amps[n]) ** 2 for n in names), amps


def _db(a, b):
    return 10 * math.log10(a / b)


def test_discretisation_is_exact_for_piecewise_linear_inputs(system):
    # first-order hold: the sampled response equals the continuous one to a piecewise-linear input (scipy's lsim,
    # which integrates the linear interpolation with matrix exponentials, an independent code path)
    import scipy.signal

    rows = ["engine_Fr", "engine_x_A", "engine_p_1"]
    fs = 2000.0
    P = system.plant()
    io = [P.output_labels.index(r) for r in rows]
    iu = [P.input_labels.index(n) for n in ("T", "engine_u")]
    cont = (P.A, P.B[:, iu], P.C[io], P.D[np.ix_(io, iu)])
    Ad, Bd, Cd, Dd, G2 = _discrete(system, rows, ["T", "engine_u"], fs)
    ref = scipy.signal.cont2discrete(cont, 1 / fs, method="foh")          # the same matrices as scipy's hold
    for mine, theirs in zip((Ad, Bd, Cd, Dd), ref[:4]):
        np.testing.assert_allclose(mine, theirs, rtol=1e-9, atol=1e-12 * np.abs(theirs).max())
    rng = np.random.default_rng(1)
    u = np.column_stack([100 * rng.normal(size=600), 1e-4 * rng.normal(size=600)])
    y = _simulate_open(Ad, Bd, Cd, Dd, u, x0=-G2 @ u[0])                  # from rest: xi_0 = -G2 u_0
    _, yc, _ = scipy.signal.lsim(cont, u, np.arange(600) / fs)
    assert np.max(np.abs(y.T - yc) / np.max(np.abs(yc), axis=0)) < 1e-8


@pytest.mark.parametrize("rpm", [900.0, 1500.0])
def test_converges_to_the_harmonic_fixed_point_which_is_the_bound(system, rpm):
    h = harmonic_fxlms(system, rpm, outputs=FOUR)
    b = least_squares_bound(system, h.f_hz, outputs=FOUR, torque_nm=100.0, limits=None)
    # exact model, stroke not binding (device limits): the fixed point is the unconstrained least-squares optimum
    assert h.bound.active_limit[0, 0] == "" and h.stable.all()
    np.testing.assert_allclose(h.command, b.command, rtol=1e-9)
    np.testing.assert_allclose(h.cost_active, b.cost_active, rtol=1e-9)
    r = simulate_fxlms(system, rpm, outputs=FOUR, t_end_s=3.0)
    cost, amps = _td_cost(r, FOUR + ["engine_x_A"])
    assert abs(_db(cost, h.cost_active[0])) < 0.05
    for k, n in enumerate(FOUR):
        assert abs(amps[n] - h.forces_active[k, 0]) < 0.02 * math.sqrt(h.cost_active[0])
    # The run's weights keep a ripple at twice the order (step 1/10 per cycle) that the fixed point averages out: 1 %.
    assert abs(amps["engine_x_A"]) == pytest.approx(abs(h.x_A[0, 0]), rel=0.01)
    # convergence within the stated rate: time constant 10 cycles for the weights, 5 for the excess cost;
    # the excess starts at passive / optimum and must fall to 10^(0.05) - 1 (0.5 dB)
    excess0 = h.cost_passive[0] / h.cost_active[0] - 1
    predicted = 5.0 * math.log(excess0 / (10**0.05 - 1))
    assert convergence_cycles(r) == pytest.approx(predicted, abs=3.0)


def test_stroke_limited_fixed_point_is_the_stroke_limited_bound(system):
    lim = {"stroke_limit_m": 0.1e-3}
    h = harmonic_fxlms(system, 900.0, outputs=FOUR, limits=lim)
    assert h.bound.active_limit[0, 0] == "stroke"
    # exact model: the projected fixed point is the radial projection, the stroke-limited bound
    np.testing.assert_allclose(h.command, h.bound.command, rtol=1e-9)
    assert abs(h.x_A[0, 0]) == pytest.approx(1e-4, rel=1e-12)
    r = simulate_fxlms(system, 900.0, outputs=FOUR, t_end_s=4.0, limits=lim)
    cost, amps = _td_cost(r, FOUR + ["engine_x_A"])
    assert abs(_db(cost, h.bound.cost_active[0])) < 0.05
    assert abs(amps["engine_x_A"]) <= 1e-4 * 1.005               # the projection holds the stroke
    assert np.max(np.abs(r.outputs[list(r.output_labels).index("engine_x_A")])) <= 1e-4 * 1.01


def test_phase_error_below_90_degrees_still_converges(system):
    h0 = harmonic_fxlms(system, 900.0, outputs=FOUR)
    h60 = harmonic_fxlms(system, 900.0, outputs=FOUR, secondary_path_error_deg=60.0)
    # a uniformly rotated model: the same fixed point; the stability margin is cos(60 deg)
    np.testing.assert_allclose(h60.command, h0.command, rtol=1e-9)
    assert h60.stability_margin[0] == pytest.approx(0.5, rel=1e-9)
    r0 = simulate_fxlms(system, 900.0, outputs=FOUR, t_end_s=4.0)
    r60 = simulate_fxlms(system, 900.0, outputs=FOUR, t_end_s=4.0, secondary_path_error_deg=60.0)
    assert abs(_db(_td_cost(r60)[0], h60.cost_active[0])) < 0.05
    # the rate falls with cos(theta): twice the cycles at 60 degrees
    assert convergence_cycles(r60) == pytest.approx(2 * convergence_cycles(r0), rel=0.15)


def test_phase_error_with_a_binding_stroke_gives_the_biased_fixed_point(system):
    lim = {"stroke_limit_m": 0.1e-3}
    h = harmonic_fxlms(system, 900.0, outputs=FOUR, limits=lim, secondary_path_error_deg=60.0)
    # independent: iterate the averaged projected algorithm itself to its fixed point
    H = np.asarray(system.frf([30.0], outputs=FOUR, inputs=["T", "engine_u"], method="direct").frdata)[:, :, 0]
    G, D = H[:, 1], 100.0 * H[:, 0]
    Gh = G * np.exp(1j * np.radians(60.0))
    W = 0j
    mu = 0.2 / np.vdot(Gh, Gh).real
    for _ in range(20000):
        W = W - mu * np.vdot(Gh, D + G * W)
        W = W * min(1.0, 1e-4 / abs(W))
    # Iteration contracts by |1 - 0.2 e^(j 60 deg)| = 0.92 a step: after 20000 steps the closed form to round-off.
    assert h.command[0, 0] == pytest.approx(W, rel=1e-8)
    assert h.gap_to_bound_db[0] > 0.1                          # worse than the bound: the bias is real
    r = simulate_fxlms(system, 900.0, outputs=FOUR, t_end_s=6.0, limits=lim, secondary_path_error_deg=60.0)
    assert abs(_db(_td_cost(r)[0], h.cost_active[0])) < 0.05


@pytest.mark.parametrize("theta", [100.0, -120.0])
def test_phase_error_beyond_90_degrees_diverges_and_the_safeguard_says_so(system, theta):
    h = harmonic_fxlms(system, 900.0, outputs=FOUR, secondary_path_error_deg=theta)
    assert not h.stable[0] and np.isnan(h.cost_active[0])
    # cos of the rotated scalar model, round-off ~eps / |cos theta| (|cos theta| >= 0.17).
    assert h.stability_margin[0] == pytest.approx(math.cos(math.radians(theta)), rel=1e-9)
    assert "UNSTABLE" in h.summary()
    with pytest.raises(FxLMSDivergenceError, match=r"diverged: the error power rose to .* phase error .* 90 deg"):
        simulate_fxlms(system, 900.0, outputs=FOUR, t_end_s=4.0, secondary_path_error_deg=theta)
    with pytest.warns(FxLMSDivergenceWarning, match="switched off"):
        r = simulate_fxlms(system, 900.0, outputs=FOUR, t_end_s=4.0, secondary_path_error_deg=theta,
                           on_divergence="stop")
    info = r.fxlms
    assert info.diverged and 0 < info.divergence_time_s < 4.0 and "DIVERGED" in info.summary()
    # after the switch-off the command is zero and the errors return to the passive level
    iu = list(r.output_labels).index("engine_u")
    late = r.time > info.divergence_time_s + 0.01
    assert np.all(r.outputs[iu, late] == 0.0)


def test_leakage_biases_the_fixed_point_as_stated(system):
    beta = 0.2
    h = harmonic_fxlms(system, 900.0, outputs=FOUR, leakage=beta)
    H = np.asarray(system.frf([30.0], outputs=FOUR, inputs=["T", "engine_u"], method="direct").frdata)[:, :, 0]
    G, D = H[:, 1], 100.0 * H[:, 0]
    lam = np.vdot(G, G).real
    # Closed form of a scalar fixed point: round-off, ~1e2 eps.
    assert h.command[0, 0] == pytest.approx(-np.vdot(G, D) / (lam * (1 + beta)), rel=1e-9)
    assert h.gap_to_bound_db[0] > 0
    r = simulate_fxlms(system, 900.0, outputs=FOUR, t_end_s=3.0, leakage=beta)
    assert abs(_db(_td_cost(r)[0], h.cost_active[0])) < 0.05


def test_response_signals_weights_and_json(system):
    r = simulate_fxlms(system, 1200.0, outputs=["engine_Fr", "rear_Fq"], t_end_s=1.0)
    assert list(r.output_labels) == ["engine_Fr", "rear_Fq", "engine_u", "engine_x_A", "engine_p_1"]
    assert list(r.state_labels) == ["engine_u_w_cos", "engine_u_w_sin"] and list(r.input_labels) == ["T"]
    out = dict(zip(r.output_labels, r.outputs))
    st = dict(zip(r.state_labels, r.states))
    phi = r.fxlms.crank_angle_rad
    # u = w_cos cos(n phi) + w_sin sin(n phi); an ideal actuator: x_A = u
    np.testing.assert_allclose(out["engine_u"], st["engine_u_w_cos"] * np.cos(2 * phi)
                               + st["engine_u_w_sin"] * np.sin(2 * phi), atol=1e-15)
    np.testing.assert_allclose(out["engine_x_A"], out["engine_u"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r.inputs[0], 100.0 * np.cos(2 * phi), rtol=1e-12)
    info = r.fxlms
    assert info.sample_rate_hz == sample_rate_rule(40.0) == 1300.0 and info.time_constant_cycles == 10.0
    d = json.loads(json.dumps(info.to_dict(), allow_nan=False))
    assert d["inputs"] == ["engine_u"] and d["diverged"] is False


def test_run_up_with_the_engine_table_tracks_the_harmonic_curve(system):
    e = inline_four()
    prof = SpeedProfile.run_up(600.0, 6000.0, 10.0)
    r = simulate_fxlms(system, prof, outputs=FOUR, torque_nm=e)
    info = r.fxlms
    assert not info.diverged and info.sample_rate_hz == 6400.0
    t = np.asarray(r.time)
    rows = [list(r.output_labels).index(n) for n in FOUR]
    tm, A = order_track(t, r.outputs[rows], info.crank_angle_rad, 2.0, cycles=10)
    rpm = np.interp(tm, t, info.rpm)
    h = harmonic_fxlms(system, rpm, outputs=FOUR, torque_nm=e)
    late = rpm > 3000.0  # above 3000 rpm (100 Hz) ten cycles are short against the speed's change
    gap = 10 * np.log10(np.sum(np.abs(A[:, late]) ** 2, axis=0) / h.cost_active[late])
    assert np.max(np.abs(gap)) < 0.5
    ix = list(r.output_labels).index("engine_x_A")
    assert np.max(np.abs(r.outputs[ix])) <= 1e-3


def test_two_actuators_converge_to_the_complex_least_squares_optimum(system):
    from activemount.io import system_from_dict

    data = am.io.read_toml(REPO / "systems" / "powertrain_1active_3passive.toml")
    data["mounts"][1]["axes"] = {"r": {"model": "active-hydraulic", "preset": "active_mount_D"}}
    for key in ("stiffness", "damping"):  # the active element sets axis r: Voigt rates for p and q only
        data["mounts"][1][key] = dict(zip("pq", data["mounts"][1][key][:2]))
    two = system_from_dict(data)
    h = harmonic_fxlms(two, 1500.0, outputs=FOUR)
    b = least_squares_bound(two, h.f_hz, outputs=FOUR, limits=None)
    # Normal equations (the averaged map) vs lstsq (the bound): round-off x cond(G_u)^2, two near-parallel actuators.
    np.testing.assert_allclose(h.command, b.command, rtol=1e-8)
    r = simulate_fxlms(two, 1500.0, outputs=FOUR, t_end_s=8.0)
    assert abs(_db(_td_cost(r)[0], h.cost_active[0])) < 0.05
    assert [n for n in r.output_labels if n.endswith("_u")] == ["engine_u", "transmission_u"]


def test_order_sweep_with_a_feedback_controller_against_an_independent_closed_loop(system, tmp_path):

    from activemount.plotting import save_figure

    # a low-passed force feedback u = K y (the synthesis convention, lower LFT), small enough to be stable
    w = 2 * np.pi * 200.0
    K = control.ss([[-w]], [[1.0]], [[-2e-7 * w]], [[0.0]], inputs=["engine_Fr"], outputs=["engine_u"], name="K")
    rpm = np.linspace(800.0, 3000.0, 12)
    sw = order_sweep(system, inline_four(), rpm, outputs=FOUR, controller=K)
    P = system.plant()
    # independent: interconnect by signal names and evaluate the state space
    loop = control.interconnect([P, K], inplist=["T"], outlist=FOUR + ["engine_u"], inputs=["T"],
                                outputs=FOUR + ["engine_u"], check_unused=False)
    f = 2.0 * rpm / 60
    H = np.asarray(loop(2j * np.pi * f)).reshape(len(FOUR) + 1, 1, f.size)[:, 0]
    A = inline_four().amplitude_nm(2.0, rpm)
    F, U = sw.feedback[0]
    # Two realizations of one closed loop evaluated: eps x cond(sI - A) (~3e5 for this plant) ~ 1e-10.
    np.testing.assert_allclose(F, H[:4] * A, rtol=1e-7)
    np.testing.assert_allclose(U[0], H[4] * A, rtol=1e-7)
    c = sw.costs(0)
    assert set(c) == {"passive", "bound (stroke)", "bound (device)", "FxLMS", "feedback"}
    assert np.all(c["bound (stroke)"] <= c["feedback"] * (1 + 1e-9))  # nothing beats the bound
    json.dumps(sw.to_dict(), allow_nan=False)
    assert "order 2" in sw.summary() and "order 4" in sw.summary()
    save_figure(sw.plot(), tmp_path / "o.png")
    assert (tmp_path / "o.png").stat().st_size > 10_000


def test_plots_of_a_run(system, tmp_path):
    from activemount.plotting import save_figure
    from activemount.plotting.feedforward import plot_fxlms, plot_fxlms_run_up

    r = simulate_fxlms(system, SpeedProfile.run_up(900.0, 1800.0, 2.0), outputs=FOUR)
    sw = order_sweep(system, 100.0, np.linspace(900, 1800, 10), outputs=FOUR)
    for fig, name in ((plot_fxlms(r), "c.png"), (plot_fxlms_run_up(r, sw), "r.png"),
                      (harmonic_fxlms(system, [900.0, 1200.0], outputs=FOUR).plot(), "h.png")):
        save_figure(fig, tmp_path / name)
        assert (tmp_path / name).stat().st_size > 10_000


@pytest.mark.parametrize("kwargs, match", [
    (dict(rpm=-900.0), r"'rpm' = -900 .*positive"),
    (dict(order=0.0), r"'order' = 0 .*positive"),
    (dict(order=-2.0), r"'order' = -2 .*positive"),
    (dict(rpm=([0.0, 1.0, 0.5], [900.0, 1000.0, 1100.0])), r"cannot go back in time"),
    (dict(outputs=["engine_Fz"]), r"unknown output 'engine_Fz'"),
    (dict(step_size=1.5), r"'step_size' = 1.5 .*at most 1 .*diverges"),
    (dict(step_size=0.0), r"'step_size' = 0 .*positive"),
    (dict(sample_rate_hz=100.0), r"'sample_rate_hz' = 100 .*at least 8 samples per cycle"),
    (dict(on_divergence="ignore"), r"'on_divergence' = 'ignore' .*'raise', 'stop'"),
    (dict(leakage=-0.1), r"'leakage' = -0.1 .*non-negative"),
    (dict(torque_nm=([600.0, 800.0], [100.0, 100.0])), r"speed 900 rpm is outside the table"),
    (dict(t_end_s=-1.0), r"'t_end_s' = -1 .*positive"),
    (dict(limits={"stroke": 1e-3}), r"limits: unknown key 'stroke'"),
], ids=["negative-speed", "zero-order", "negative-order", "back-in-time", "unknown-output", "step-too-large",
        "step-zero", "slow-sampling", "divergence-mode", "negative-leakage", "torque-table-range", "negative-end",
        "limits-key"])
def test_bad_inputs_give_clear_errors(system, kwargs, match):
    args = dict(rpm=900.0, outputs=FOUR, t_end_s=0.5)
    args.update(kwargs)
    with pytest.raises(ParameterError, match=match):
        simulate_fxlms(system, args.pop("rpm"), **args)


def test_bad_inputs_of_the_harmonic_version_and_passive_systems(system):
    with pytest.raises(ParameterError, match=r"'rpm' .*positive"):
        harmonic_fxlms(system, [900.0, -1.0])
    with pytest.raises(ParameterError, match=r"'secondary_path_error_deg' = 'x'"):
        harmonic_fxlms(system, 900.0, secondary_path_error_deg="x")
    passive = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    with pytest.raises(ParameterError, match="no active mount"):
        simulate_fxlms(passive, 900.0)
    with pytest.raises(ParameterError, match="no active mount"):
        harmonic_fxlms(passive, 900.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ParameterError, match="not a result of simulate_fxlms"):
            order_amplitudes(object())


def test_feedback_closed_loop_of_a_shipped_design_is_the_loop_as_built(system):
    # the order sweep judges a design as it is built and judged everywhere: its discrete implementation, through
    # its sensor models, on the sampled-data loop (validated against a time-domain simulation of the continuous
    # plant under the held controller in tests/test_synthesis_implementation.py); not the continuous controller
    design = am.run_design(REPO / "designs" / "powertrain_hinf.toml", robustness=False)
    rpm = np.array([900.0, 1500.0, 3000.0])
    sw = order_sweep(system, 100.0, rpm, outputs=FOUR, controller=design)
    f = 2.0 * rpm / 60
    F, U = sw.feedback[0]
    ev = design.evaluate(f_hz=f, outputs=FOUR, inputs=["T"], input_amplitude={"T": 100.0}, device=None)
    assert ev.sample_rate_hz == 2000.0
    # the same loop on the same frequencies; the sweep's torque amplitude scales it: round-off
    np.testing.assert_allclose(F, ev.closed_loop[:, 0, :], rtol=1e-12)
    np.testing.assert_allclose(U, ev.actuator[:, 0, :], rtol=1e-12)
    # and it is not the continuous controller's loop: the implementation's difference is visible at 100 Hz
    cont = design.evaluate(f_hz=f, outputs=FOUR, inputs=["T"], input_amplitude={"T": 100.0}, device=None,
                           loop="continuous")
    assert not np.allclose(F, cont.closed_loop[:, 0, :], rtol=1e-3)


def test_two_degree_of_freedom_design_in_the_order_sweep_agrees_with_its_own_evaluation(system):
    # the controller measures the torque T itself (a measured reference) as well as engine_Fr
    design = am.run_design(REPO / "designs" / "powertrain_h2_2dof.toml")
    assert "T" in design.controller.input_labels
    rpm = np.array([900.0, 1500.0, 3000.0])
    sw = order_sweep(system, 100.0, rpm, outputs=FOUR, controller=design)
    ev = design.evaluate(f_hz=2.0 * rpm / 60, outputs=FOUR, inputs=["T"], input_amplitude={"T": 100.0})
    F, U = sw.feedback[0]
    # As above: two realizations of one closed loop, eps x cond(sI - A_cl).
    np.testing.assert_allclose(F, ev.closed_loop[:, 0, :], rtol=1e-6)
    np.testing.assert_allclose(U, ev.actuator[:, 0, :], rtol=1e-6)


@pytest.mark.parametrize("theta", [0.0, 60.0])
def test_harmonic_convergence_agrees_with_the_time_domain_run(system, theta):
    # two methods: the averaged map cycle by cycle, and the simulated run demodulated window by window
    n_h = harmonic_convergence_cycles(system, 900.0, outputs=FOUR, secondary_path_error_deg=theta)[0]
    r = simulate_fxlms(system, 900.0, outputs=FOUR, t_end_s=4.0, secondary_path_error_deg=theta)
    assert n_h == pytest.approx(convergence_cycles(r), abs=3.0)


def test_harmonic_convergence_closed_form_and_limits(system):
    # exact model, one actuator, stroke not binding: n = ln((R - 1) / (10^(tol/10) - 1)) / (2 alpha)
    h = harmonic_fxlms(system, 900.0, outputs=FOUR, limits=None)
    R = float(h.cost_passive[0] / h.cost_active[0])
    for alpha, tol in ((0.1, 0.5), (0.05, 0.2)):
        n = harmonic_convergence_cycles(system, 900.0, outputs=FOUR, limits=None, step_size=alpha, tol_db=tol)[0]
        # the averaged map decays by (1 - alpha) per cycle: the closed form with -ln(1 - alpha) for alpha
        exact = math.log((R - 1) / (10 ** (tol / 10) - 1)) / (-2 * math.log(1 - alpha))
        assert math.ceil(exact - 1e-9) == n
    # beyond 90 degrees of model error it never converges
    assert harmonic_convergence_cycles(system, 900.0, outputs=FOUR, secondary_path_error_deg=100.0)[0] == math.inf
    with pytest.raises(ParameterError, match=r"'step_size' = 1.5"):
        harmonic_convergence_cycles(system, 900.0, step_size=1.5)
    with pytest.raises(ParameterError, match=r"'tol_db' = 0"):
        # An invalid value: the error it raises is what is tested.
        harmonic_convergence_cycles(system, 900.0, tol_db=0.0)
