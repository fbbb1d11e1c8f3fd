"""The combined time-domain check in the car (activemount.active.transients): DC, superposition, an independent
continuous-time simulation, clipping at the stroke and force limits, anti-windup and its recovery, bad input."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from activemount.active import transients as tr
from activemount.assessment import static_deflection
from activemount.errors import ParameterError, ShapeError, SizeLimitError
from activemount.io.design import run_design

from helpers import REPO, first_order_high_pass, single_sensor_design_as_before

DESIGNS = ("h2", "hinf", "lqg")
#: The piezoelectric load cell of these tests: a first-order high-pass at 0.5 Hz (the sensors of the retuned
#: designs take its place when they exist).
HP_HZ = 0.5


@pytest.fixture(scope="module")
def designs():
    # the designs as they were shipped before the margin and sensor requirements (DC-passing): the issue's
    # findings and the saturation; the shipped designs: test_shipped_designs_stay_within_the_limits
    return {n: single_sensor_design_as_before(n) for n in DESIGNS}


@pytest.fixture(scope="module")
def system(designs):
    return designs["h2"].device.system


@pytest.fixture(scope="module")
def high_pass():
    return first_order_high_pass(HP_HZ)


# ----------------------------------------------------------------------------- DC
def test_high_pass_cell_takes_the_static_weight_out(designs, system, high_pass):
    # The static weight alone through a 0.5 Hz high-pass cell: the controller reads the cell's DC gain times the
    # static force; the independent figure is K(0) * H_s(0) * F_static, and H_s(0) = 0.
    sc = tr.LoadScenario(t_end_s=2.0).only("static")
    res = tr.simulate_loads(system, designs["h2"], sc, sensors=high_pass, clip=False)
    F = next(m["force_n"][2] for m in static_deflection(system, sc.static_torque_nm).cases[1]["per_mount"]
             if m["mount"] == "transmission")
    figure = control.dcgain(designs["h2"].controller) * control.dcgain(high_pass) * F
    stroke = res._signal("engine_x_A")
    # Round-off: the cell's DC gain is 1 - 1 (a few eps), times 500 N and 1.3e-5 m/N; 1e-12 m leaves 1e4 of it.
    assert abs(figure) < 1e-12
    assert np.max(np.abs(stroke)) < 1e-12
    assert res.within_limits


@pytest.mark.parametrize("norm", DESIGNS, ids=lambda n: f"design={n}")
def test_dc_passing_cell_commands_the_static_weight(designs, system, norm):
    # An ideal (DC-passing) cell: the steady stroke is the closed loop's DC gain times the static force read,
    # u = K0 F / (1 - K0 G0) with G0 the plant's DC gain from the command to the measured force; F from the
    # element rates and the static deflection (activemount.assessment), not the plant.
    d = designs[norm]
    sc = tr.LoadScenario(t_end_s=14.0).only("static")
    # the continuous controller, sampled here at 500 Hz (a design's own implementation has its own rate)
    res = tr.simulate_loads(system, d.controller, sc, clip=False, sample_rate_hz=500.0)
    F = next(m["force_n"][2] for m in static_deflection(system, sc.static_torque_nm).cases[1]["per_mount"]
             if m["mount"] == "transmission")
    P = system.plant()
    G0 = control.dcgain(P[list(P.output_labels).index("transmission_Fr"), list(P.input_labels).index("engine_u")])
    K0 = float(control.dcgain(d.controller))
    expected = K0 * F / (1 - K0 * G0)
    steady = res._signal("engine_x_A")[-1]
    # The controller's slowest pole has Re = -1.16 rad/s: after 14 s its transient is e^-16 = 1e-7 of the step;
    # Tustin's rule and the exact plant keep the DC gain, so 1e-5 is the settling and round-off.
    assert steady == pytest.approx(expected, rel=1e-5)
    # the measurement on these designs: several millimetres against the 1 mm limit, and flagged
    assert 4e-3 < abs(steady) < 8e-3
    assert not res.within_limits and any("exceeds the 1 mm limit" in v for v in res.violations)
    clipped = tr.simulate_loads(system, d, tr.LoadScenario(t_end_s=2.0).only("static"))
    assert abs(clipped._signal("engine_x_A")[-1]) == pytest.approx(1e-3, rel=1e-12)  # held at the limit: exact
    assert any("commands up to" in v and "clipped" in v for v in clipped.violations)


# ----------------------------------------------------------------------------- linearity
def test_superposition_of_the_parts(designs, system, high_pass):
    # Without clipping the loop is linear: the combined scenario is the sum of its four parts, sample by sample.
    sc = tr.LoadScenario()
    whole = tr.simulate_loads(system, designs["hinf"], sc, clip=False)
    parts = [tr.simulate_loads(system, designs["hinf"], sc.only(p), clip=False) for p in tr.PARTS]
    Y = np.asarray(whole.response.outputs)
    S = sum(np.asarray(p.response.outputs) for p in parts)
    rows = [i for i, n in enumerate(whole.response.output_labels) if not n.endswith("_F_A")]  # F_A has an offset
    scale = np.max(np.abs(Y[rows]), axis=1, keepdims=True)
    # The same linear recursion run five times: round-off over 2400 samples, far below 1e-9 of each signal's peak.
    assert np.max(np.abs(Y[rows] - S[rows]) / scale) < 1e-9


# ----------------------------------------------------------------------------- an independent method
def _continuous_closed_loop(system, controller, sensor):
    P = system.plant(wrench_inputs=True)
    cell = control.ss(sensor)
    cell = control.ss(cell.A, cell.B, cell.C, cell.D, inputs=["transmission_Fr"], outputs=["y_meas"], name="cell")
    K = controller
    K = control.ss(K.A, K.B, K.C, K.D, inputs=["y_meas"], outputs=list(K.output_labels), name="K")
    return control.interconnect([P, cell, K], inplist=["T", "f_z"], outlist=["engine_x_A", "engine_Fr",
                                                                             "transmission_Fr"],
                                check_unused=False)


def test_sampled_loop_converges_to_the_continuous_loop(designs, system, high_pass):
    # control.forced_response of the continuous closed loop on a 40 kHz grid against the sampled loop (no
    # computation delay) at 2 and 8 kHz, for the smooth parts (bump and order).  The zero-order hold on the
    # command is a half-sample delay, so the error is first order in the sample period.
    d = designs["h2"]
    sc = tr.LoadScenario(t_end_s=0.5, t_bump_s=0.2).only("bump", "order")
    cl = _continuous_closed_loop(system, d.controller, high_pass)
    t = np.arange(int(0.5 * 40000) + 1) / 40000.0
    u = np.vstack([sc.torque_nm(t), -system.powertrain.mass * sc.bump_acceleration_m_s2(t)])
    ref = control.forced_response(cl, t, u)
    errs = {}
    for fs in (2000.0, 8000.0):
        res = tr.simulate_loads(system, d.controller, sc, sensors=high_pass, sample_rate_hz=fs, delay_samples=0,
                                clip=False)
        k = np.round(res.time_s * 40000).astype(int)
        errs[fs] = max(float(np.max(np.abs(res._signal(n) - np.asarray(ref.outputs)[i, k])) /
                             np.max(np.abs(np.asarray(ref.outputs)[i])))
                       for i, n in enumerate(["engine_x_A", "engine_Fr", "transmission_Fr"]))
    # First order: four times the rate, a quarter of the error (2.5 leaves room for the higher-order terms); at
    # 8 kHz the half-sample delay (62 us) is 1.4 % of a 35 Hz cycle, so 3 % of the peak bounds it.
    assert errs[8000.0] < errs[2000.0] / 2.5
    assert errs[8000.0] < 0.03


# ----------------------------------------------------------------------------- clipping and anti-windup
@pytest.fixture(scope="module")
def saturating(designs, system, high_pass):
    # A 1 g bump (twice the default) with the piezoelectric cell: the H2 design asks for 5.6 mm against 1 mm.
    sc = tr.LoadScenario(bump_peak_g=1.0, t_bump_s=0.2, t_end_s=2.0).only("bump")
    run = dict(linear=tr.simulate_loads(system, designs["h2"], sc, sensors=high_pass, clip=False))
    for aw in (True, False):
        run[aw] = tr.simulate_loads(system, designs["h2"], sc, sensors=high_pass, anti_windup=aw)
    return sc, run


def test_clipped_stroke_never_exceeds_the_limit(saturating):
    _, run = saturating
    # the unclipped loop asks for several times the 1 mm stroke (5.6 mm measured), so the case saturates
    assert run["linear"].peak_stroke_m["engine_u"] > 3e-3
    for aw in (True, False):
        x = np.abs(run[aw]._signal("engine_x_A"))
        # The ideal actuator: x_A = u between samples, and u is clipped to 1 mm; round-off only.
        assert np.max(x) <= 1e-3 * (1 + 1e-12)
        assert run[aw].saturated_time_s["engine_u"] > 0.05
        assert any("clipped" in v for v in run[aw].violations)


def test_anti_windup_recovers_faster(saturating):
    # Recovery: from the end of the bump until every transmitted force stays within 5 % of the unclipped loop's
    # peak.  Measured on the H2 design: 0.24 s with anti-windup, 0.58 s without; the time at the limit 0.24 s
    # against 0.58 s.  Without it the controller keeps computing the unclipped command and the actuator stays
    # pinned at the limit while the controller's lightly damped 5.3 Hz mode rings out.
    sc, run = saturating
    end = sc.t_bump_s + sc.bump_duration_s
    rec = {aw: run[aw].recovery_time_s(run["linear"], after_s=end) for aw in (True, False)}
    assert rec[True] < 0.35
    assert rec[False] > 1.5 * rec[True]
    assert run[True].saturated_time_s["engine_u"] < 0.6 * run[False].saturated_time_s["engine_u"]
    # well-behaved: with anti-windup the command computed stays near what the actuator can do
    assert run[True].peak_commanded_stroke_m["engine_u"] < run[False].peak_commanded_stroke_m["engine_u"]
    assert math.isfinite(rec[False])


def test_force_limit_is_clipped_through_the_pressure(designs, system, high_pass):
    # A 20 N actuator force (A_A p_1 with the static part) clipped sample by sample through the pressure's
    # feedthrough from the command; exact at the samples.
    sc = tr.LoadScenario().only("bump", "torque_step")
    res = tr.simulate_loads(system, designs["h2"], sc, sensors=high_pass, limits={"force_limit_n": 20.0})
    free = tr.simulate_loads(system, designs["h2"], sc, sensors=high_pass, limits={"force_limit_n": 20.0},
                             clip=False)
    assert free.peak_actuator_force_n["engine_u"] > 30.0
    F = np.abs(res._signal("engine_u_F_A"))
    at_stroke = np.abs(res._signal("engine_u")) >= 1e-3 * (1 - 1e-12)  # on the stroke limit, round-off
    # Where the stroke allows it the force is clipped onto the 20 N bound (round-off of the interval arithmetic);
    # where both cannot hold the stroke limit is kept and the force is beyond 20 N.
    assert np.max(F[~at_stroke]) <= 20.0 * (1 + 1e-9)
    assert np.count_nonzero(np.abs(F - 20.0) < 1e-6 * 20.0) > 10
    assert np.all(at_stroke[F > 20.0 * (1 + 1e-9)])
    assert any("actuator force" in v for v in res.violations)


def test_anti_windup_gain_is_hanus_conditioning_in_the_limit():
    # For an invertible D and ratio -> 0 the gain is B D^-1 (Hanus, Kinnaert and Henrotte 1987), and A - L C is
    # stable even for an unstable controller.
    K = control.ss([[1.02, 0.1], [0.0, 0.5]], [[1.0], [0.5]], [[0.3, 1.0]], [[2.0]], 1e-3)
    L = tr.anti_windup_gain(K, ratio=1e-7)
    B, D = np.asarray(K.B), np.asarray(K.D)
    # the limit is approached as ratio^2: 1e-14 of the gain, plus the 1e-9 regularisation of Q
    np.testing.assert_allclose(L, B @ np.linalg.inv(D), rtol=1e-6)
    for ratio in (1e-3, 0.1, 10.0):
        L = tr.anti_windup_gain(K, ratio=ratio)
        assert np.max(np.abs(np.linalg.eigvals(np.asarray(K.A) - L @ np.asarray(K.C)))) < 1.0


def test_discrete_controller_keeps_dc_and_delays(designs):
    K = designs["lqg"].controller
    Kd = tr.discrete_controller(K, 2000.0, delay_samples=2)
    assert Kd.dt == 1 / 2000.0 and list(Kd.input_labels) == list(K.input_labels)
    # Tustin's rule maps s = 0 to z = 1: the DC gain is kept to round-off of the 26-state solve
    assert control.dcgain(Kd) == pytest.approx(control.dcgain(K), rel=1e-8)
    # two unit delays: the impulse response starts two samples late
    h = control.impulse_response(Kd, T=np.arange(5) / 2000.0).outputs
    assert np.all(np.asarray(h).ravel()[:2] == 0.0) and np.asarray(h).ravel()[2] != 0.0


# ----------------------------------------------------------------------------- the hook, the result, the plot
def test_load_check_of_a_design_flags_the_dc_cell(designs, tmp_path):
    res = tr.load_check(designs["h2"])
    assert isinstance(res, tr.LoadResponse)
    assert "LIMIT IS REACHED" in res.verdict and "clipped with anti-windup" in res.verdict
    d = res.to_dict()
    assert d["peak_stroke_m"]["engine_u"] <= 1e-3 * (1 + 1e-12)  # clipped: round-off only
    assert d["sensors"]["transmission_Fr"]["passes_dc"] is True
    assert "load cell transmission_Fr" in res.summary()
    fig = res.plot()
    fig.savefig(tmp_path / "load_check.png", dpi=60)
    assert (tmp_path / "load_check.png").stat().st_size > 1000
    assert len(fig.axes) == 3


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs, match", [
    (dict(t_end_s=-1.0), "t_end_s"),
    (dict(bump_peak_g=-0.5), "bump_peak_g"),
    (dict(bump_peak_g=20.0), "at most 10 g"),
    (dict(t_bump_s=1.19), "must end by t_end_s"),
    (dict(static_weight="yes"), "static_weight"),
    (dict(rpm=0.0), "rpm"),
], ids=["negative-duration", "negative-bump", "crash-bump", "bump-past-end", "static-not-bool", "zero-rpm"])
def test_bad_scenarios(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        tr.LoadScenario(**kwargs)


def test_bad_simulation_input(designs, system):
    d = designs["h2"]
    with pytest.raises(SizeLimitError, match="MAX_LOAD_SAMPLES"):
        tr.simulate_loads(system, d, tr.LoadScenario(t_end_s=200.0), sample_rate_hz=2000.0)
    with pytest.raises(ParameterError, match="not measured by the controller"):
        tr.simulate_loads(system, d, sensors={"front_Fq": None})
    wrong = control.ss([], [], [], [[1.0]], inputs=["nowhere"], outputs=["engine_u"])
    with pytest.raises(ParameterError, match="'nowhere' is not a plant output"):
        tr.simulate_loads(system, wrong)
    Kd = tr.discrete_controller(d.controller, 1000.0)
    with pytest.raises(ParameterError, match="own rate"):
        tr.simulate_loads(system, Kd, sample_rate_hz=2000.0)
    with pytest.raises(ParameterError, match="LoadScenario.only"):
        tr.LoadScenario().only("earthquake")
    with pytest.raises(ShapeError, match="one coefficient per output"):
        tr.CommandLimit(input="engine_u", kind="stroke", limit=1e-3, unit="m", outputs=("a",), coefficients=())
    unstable = control.tf([1.0], [1.0, -1.0])
    with pytest.raises(ParameterError, match="poles must be stable"):
        tr.simulate_loads(system, d, sensors=unstable)


@pytest.mark.parametrize("name", ["powertrain_h2", "powertrain_hinf", "powertrain_lqg", "powertrain_h2_2dof"])
def test_shipped_designs_stay_within_the_limits(name):
    # the shipped designs, as built (their piezoelectric cells, their discrete implementation): the combined
    # case with the study's 150 N m static torque keeps every limit; where a limit is reached the command is
    # clipped (the stroke never beyond it, by construction) and the loop recovers
    d = run_design(REPO / "designs" / f"{name}.toml", robustness=False)
    r = tr.load_check(d, scenario=tr.LoadScenario(static_torque_nm=150.0))
    assert r.within_limits, r.verdict
    S = r.stroke_limit_m("engine_u")
    # the clipped stroke: at most the limit, to the round-off of the clipping (a few ulp of 1 mm)
    assert r.peak_stroke_m["engine_u"] <= S * (1 + 1e-12)
