"""How the shipped active-control designs are judged (docs/theory.md#judging), checked independently.

Every closed loop here is formed again from the raw plant's and the raw controller's frequency
responses (python-control's own evaluation, no state space of the loop), and compared with what
``DesignResult.evaluate`` reports: the amplification over 0.5-500 Hz, the stroke and chamber pressure
against the actuator's limits, the least-squares bound.  The two-degree-of-freedom design is compared
with the pure feedback design of the same weights.
"""

from __future__ import annotations

import json
import warnings

import control
import numpy as np
import pytest

from activemount import synthesis as syn
from activemount.active import actuator_limits
from activemount.io.design import load_design, run_design
from activemount.synthesis import lqg
from activemount.synthesis.loop import close_loop

from helpers import REPO, RTOL_EXACT, resolvent_condition

POWERTRAIN = ["lqg", "h2", "hinf", "h2_2dof"]
FORCES = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]
T0 = 100.0  # N m, the judging torque
F_WIDE = np.geomspace(0.5, 500.0, 3001)
#: F_WIDE's relative step (1000 points a decade): a smooth peak lies between the grid maximum's neighbours.
F_STEP = F_WIDE[1] / F_WIDE[0] - 1
#: The same band figure from two routes to the closed-loop FRFs (the loop's state space; the plant's and K's):
#: round-off up to eps cond(sI - A) ~ 2e-8 relative (cond <= 1.1e8, the loops' fastest against slowest
#: states); 1e-6 dB is 2.3e-7 relative, and a wrong definition (amplitude for power, another band) is > 0.1 dB.
ATOL_DB = 1e-6
#: ACTIVE_MOUNT_D's 1 mm stroke limit: a parameter read back (approx's default rel 1e-6), not a tolerance.
STROKE_LIMIT_M = 1e-3


def _design_path(name):
    return REPO / "designs" / f"powertrain_{name}.toml"


@pytest.fixture(scope="module")
def shipped():
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name in POWERTRAIN:
            res = run_design(_design_path(name))
            # the continuous controller on the plant it was designed for (with the implementation's delay
            # approximation); the sampled loop is tested in test_synthesis_implementation.py
            out[name] = (res, res.evaluate(loop="continuous"))
    return out


def _loop_by_frequency_response(plant, K, f_hz, outputs, sensors=None):
    """``outputs`` per unit torque with ``u = K m``, from the frequency responses of the plant and K alone.

    ``m`` is what the controller measures: plant outputs named like its inputs, or the torque itself
    when an input is named ``T``.  Returns the open- and closed-loop responses ``(len(outputs), f)``.
    """
    s = 2j * np.pi * np.asarray(f_hz)
    P = np.asarray(plant(s))  # (out, in, f)
    Kf = np.asarray(K(s)).reshape(K.noutputs, K.ninputs, -1)
    pin, pout = list(plant.input_labels), list(plant.output_labels)
    iT, iu = pin.index("T"), pin.index("engine_u")
    Gm_T = np.array([np.ones_like(s) if m == "T" else P[pout.index(m), iT] for m in K.input_labels])
    Gm_u = np.array([np.zeros_like(s) if m == "T" else P[pout.index(m), iu] for m in K.input_labels])
    # each measurement through its sensor model (the design's own, in series with the signal)
    H = np.array([np.asarray(sensors[m](s)).ravel() if sensors and m in sensors else np.ones_like(s)
                  for m in K.input_labels])
    Gm_T, Gm_u = Gm_T * H, Gm_u * H
    k = Kf[0]  # (m, f): one actuator
    u = np.sum(k * Gm_T, axis=0) / (1.0 - np.sum(k * Gm_u, axis=0))
    io = [pout.index(o) for o in outputs]
    ol = P[io, iT]
    return ol, ol + P[io, iu] * u[None, :]


@pytest.mark.slow
@pytest.mark.timeout(600)
@pytest.mark.parametrize("name", POWERTRAIN)
def test_reported_amplification_is_the_independent_closed_loop(shipped, name):
    res, ev = shipped[name]
    plant = shipped[name][0].generalized_plant.plant  # the design's plant, with its delay approximation
    ol, cl = _loop_by_frequency_response(plant, res.controller, F_WIDE, FORCES, res.generalized_plant.sensors)
    ratio_db = 10 * np.log10(np.sum(np.abs(cl) ** 2, axis=0) / np.sum(np.abs(ol) ** 2, axis=0))
    # the reported worst value is the dense grid's maximum (refined: never below it, barely above)
    assert ev.amplification_band_hz == (0.5, 500.0)
    assert ratio_db.max() - ATOL_DB <= ev.worst_amplification_db <= ratio_db.max() + 0.05, \
        f"{name}: reported {ev.worst_amplification_db:.4f} dB, independent grid {ratio_db.max():.4f} dB"
    k = int(np.argmax(ratio_db))
    assert ev.worst_amplification_hz == pytest.approx(F_WIDE[k], rel=F_STEP)  # the refined peak is within a step
    # and the reported curve is the same function at its own frequencies
    ol2, cl2 = _loop_by_frequency_response(plant, res.controller, ev.amplification_f_hz, FORCES,
                                            res.generalized_plant.sensors)
    indep = 10 * np.log10(np.sum(np.abs(cl2) ** 2, axis=0) / np.sum(np.abs(ol2) ** 2, axis=0))
    assert np.max(np.abs(indep - ev.amplification_db)) < ATOL_DB


@pytest.mark.timeout(600)
@pytest.mark.parametrize("name", POWERTRAIN)
def test_shipped_designs_meet_the_actuator_limits_from_half_a_hertz_to_500(shipped, name):
    # physics, not a speed test: stroke within the actuator's limit and the upper chamber above the
    # vapour pressure at every frequency, per 100 N m of torque, from the closed loop formed here
    res, ev = shipped[name]
    design = load_design(_design_path(name))
    lim = actuator_limits(design.system())[0]
    assert lim.stroke_limit_m == pytest.approx(STROKE_LIMIT_M)
    _, cl = _loop_by_frequency_response(res.generalized_plant.plant, res.controller, F_WIDE, [lim.stroke_output,
                                                                                 lim.pressure_output],
                                        res.generalized_plant.sensors)
    stroke, pressure = np.abs(cl[0]) * T0, np.abs(cl[1]) * T0
    assert stroke.max() <= lim.stroke_limit_m, \
        f"{name}: {stroke.max() * 1e3:.3f} mm at {F_WIDE[stroke.argmax()]:.3g} Hz"
    assert pressure.max() <= lim.pressure_amplitude_limit_pa, f"{name}: {pressure.max() / 1e3:.1f} kPa swing"
    # the evaluation says the same
    assert ev.violations == [] and ev.actuator_check.ok.all()
    assert ev.peak_stroke_m["engine_u"] == pytest.approx(stroke.max(), rel=0.02)


@pytest.mark.timeout(600)
@pytest.mark.parametrize("name", POWERTRAIN)
def test_band_reduction_and_bounds_are_the_judging_definitions(shipped, name):
    res, ev = shipped[name]
    band = (15.0, 50.0)
    assert ev.bands_hz == [band] and ev.objective == FORCES and ev.torque_nm == T0
    plant = shipped[name][0].generalized_plant.plant  # the design's plant, with its delay approximation
    f = np.linspace(*band, 801)
    ol, cl = _loop_by_frequency_response(plant, res.controller, f, FORCES, res.generalized_plant.sensors)
    red = 10 * np.log10(np.sum(np.abs(ol) ** 2) / np.sum(np.abs(cl) ** 2))
    assert ev.band_reduction_db[band] == pytest.approx(red, abs=ATOL_DB)
    # the least-squares bound with a stroke cap: u* = -(Gu^H GT)/(Gu^H Gu) T0, radially projected
    s = 2j * np.pi * f
    P = np.asarray(plant(s))
    pin, pout = list(plant.input_labels), list(plant.output_labels)
    io = [pout.index(o) for o in FORCES]
    GT, Gu = P[io, pin.index("T")] * T0, P[io, pin.index("engine_u")]
    u = -np.sum(np.conj(Gu) * GT, axis=0) / np.sum(np.abs(Gu) ** 2, axis=0)

    def bound(cap):
        uc = u if cap is None else np.where(np.abs(u) > cap, u * cap / np.abs(u), u)
        return 10 * np.log10(np.sum(np.abs(GT) ** 2) / np.sum(np.abs(GT + Gu * uc) ** 2))

    bd = ev.bounds[band]
    own = bd["own_stroke_m"]["engine_u"]
    assert own == pytest.approx(ev.peak_stroke_m["engine_u"])
    assert bd["own_stroke_db"] == pytest.approx(bound(own), abs=ATOL_DB)
    assert bd["limit_db"] == pytest.approx(bound(STROKE_LIMIT_M), abs=ATOL_DB)
    assert bd["unconstrained_db"] == pytest.approx(bound(None), abs=ATOL_DB)
    assert bd["gap_own_db"] == pytest.approx(bd["own_stroke_db"] - red, abs=ATOL_DB)
    # a controller cannot beat the per-frequency optimum with the same stroke
    assert red < bd["own_stroke_db"]


def test_evaluation_follows_the_result_protocol(shipped):
    res, ev = shipped["h2_2dof"]
    d = json.loads(json.dumps(ev.to_dict(), allow_nan=False))
    assert d["amplification"]["band_hz"] == [0.5, 500.0] and d["violations"] == []
    assert d["actuators"]["engine_u"]["stroke_limit_m"] == pytest.approx(STROKE_LIMIT_M)
    assert d["actuators"]["engine_u"]["cavitation_margin_pa"] > 0
    assert set(d["bounds"]["15-50 Hz"]) >= {"own_stroke_db", "limit_db", "gap_own_db", "gap_limit_db"}
    text = str(ev)
    assert "least-squares bound" in text and "worst amplification" in text and "every actuator limit holds" in text
    json.dumps(res.to_dict(evaluation=False), allow_nan=False)
    assert ev.open_loop.shape == (len(ev.outputs), len(ev.inputs), ev.f_hz.size)


@pytest.mark.parametrize("name", POWERTRAIN)
def test_controllers_are_named_after_the_signals_they_measure_and_drive(shipped, name):
    res, _ = shipped[name]
    K = res.controller
    y = load_design(_design_path(name)).signals["y"]
    assert list(K.input_labels) == y and list(K.output_labels) == ["engine_u"]
    # control.interconnect closes the loop by those names (T drives the plant and, if measured, K)
    plant = shipped[name][0].generalized_plant.plant  # the design's plant, with its delay approximation
    if np.any(np.asarray(K.D)):
        pytest.skip("a feedthrough controller on a sensor with feedthrough: interconnect's algebraic loop")
    ic = control.interconnect([plant, K], inplist=["T"], outlist=FORCES, inputs=["T"], outputs=FORCES,
                              check_unused=False)
    ours = close_loop(plant, K, inputs=["T"], outputs=FORCES)
    s = 2j * np.pi * np.array([3.0, 17.0, 35.0, 120.0])
    # two realizations of one loop, each solving (sI - A) x = B: round-off up to ~eps cond(sI - A) (~1e8)
    cond = np.max(resolvent_condition(ours.A, s.imag))
    assert np.allclose(np.asarray(ic(s)), np.asarray(ours(s)), rtol=100 * np.finfo(float).eps * cond, atol=0)


@pytest.mark.timeout(600)
def test_two_degrees_of_freedom_beat_pure_feedback_on_the_same_weights():
    # The 2-DOF design measures the torque T and the active mount's own force engine_Fr.  Pure feedback:
    # the same problem (weights, noise on engine_Fr, stroke cost) without the reference.  Feedback around
    # a sensor that sees the actuator directly is bound by the waterbed; the feedforward part is not.
    d = load_design(_design_path("h2_2dof"))
    plant = d.plant()
    common = dict(w=d.signals["w"], u=d.signals["u"], z=d.signals["z"], weights=d.weights)
    gp_2dof = syn.generalized_plant(plant, y=["T", "engine_Fr"], noise=d.noise, **common)
    gp_fb = syn.generalized_plant(plant, y=["engine_Fr"], noise={"engine_Fr": d.noise["engine_Fr"]}, **common)
    device = d.device()
    ev = {}
    for key, gp in (("2dof", gp_2dof), ("fb", gp_fb)):
        res = syn.h2(gp, method="riccati", band_hz=d.band_hz)
        ev[key] = res.evaluate(device=device)
    band = d.band_hz
    r2, rf = ev["2dof"].band_reduction_db[band], ev["fb"].band_reduction_db[band]
    assert r2 > rf + 0.2, f"2-DOF {r2:.2f} dB, feedback {rf:.2f} dB"
    # with about the same stroke (the same stroke cost; measured 0.75 against 0.71 mm: the claim is "not bought
    # with stroke", so a tenth more at most) ...
    assert ev["2dof"].peak_stroke_m["engine_u"] <= 1.1 * ev["fb"].peak_stroke_m["engine_u"]
    # ... closer to the bound at its own stroke, and without the waterbed's amplification
    assert ev["2dof"].bounds[band]["gap_own_db"] < ev["fb"].bounds[band]["gap_own_db"]
    # (the 2-DOF design: +1.3 dB with its low-frequency command weight, under the +3 dB target; pure feedback
    # above it)
    assert ev["2dof"].worst_amplification_db < 3.0 < ev["fb"].worst_amplification_db


@pytest.mark.timeout(600)
def test_lqg_is_the_h2_optimum_of_the_same_problem():
    # LQG and H2 of the same weights and sensors are one controller (Doyle et al. 1989); the shipped LQG
    # differs from the shipped H2 design in its stroke cost only, and so does its controller
    gp = load_design(_design_path("h2")).generalized_plant()
    a, b = lqg(gp).achieved_norm, syn.h2(gp, method="riccati").achieved_norm
    # one optimum by two routes: the norm is stationary there, so as accurate as the Lyapunov solve that
    # evaluates it (~eps cond, cond <= 1e8 here); another controller is > 1e-3 off
    assert abs(a - b) <= 1e-6 * b
    d_lqg, d_h2 = load_design(_design_path("lqg")), load_design(_design_path("h2"))
    assert d_lqg.signals == d_h2.signals and d_lqg.noise.keys() == d_h2.noise.keys()
    s = 2j * np.pi * np.array([0.0, 7.0, 20.0, 60.0, 500.0])

    def response(w):
        return np.asarray(w(s)).ravel() if isinstance(w, control.LTI) else np.full(s.size, w)

    differ = [k for k in d_h2.weights if not np.allclose(response(d_h2.weights[k]), response(d_lqg.weights[k]))]
    assert differ == ["u:engine_u"]


def test_the_study_does_not_show_identical_designs(shipped):
    # distinct controllers: different inputs or different closed loops
    curves = {n: 10 * np.log10(np.sum(np.abs(ev.closed_loop[:, 0]) ** 2, axis=0)) for n, (_, ev) in shipped.items()}
    names = list(curves)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            same_inputs = list(shipped[a][0].controller.input_labels) == list(shipped[b][0].controller.input_labels)
            if same_inputs:
                assert np.max(np.abs(curves[a] - curves[b])) > 0.5, f"{a} and {b} give the same closed loop"


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_the_waterbed_of_pure_feedback_is_bodes_sensitivity_integral():
    # Pure feedback from the active mount's own force sensor (the 2-DOF design's weights without its
    # reference): the loop L = -K G_yu is stable in open loop and of relative degree one (the sensor
    # sees the actuator through a 110 kN/m feedthrough, K is strictly proper), so
    # int_0^inf ln|S(jw)| dw = -(pi/2) lim_{s->inf} s L(s) = (pi/2) (C_k B_k) D_yu (Bode; Skogestad and
    # Postlethwaite 2005, ch. 5): the net amplification the in-band reduction is paid with.
    d = load_design(_design_path("h2_2dof"))
    plant = d.plant()
    gp = syn.generalized_plant(plant, w=d.signals["w"], u=d.signals["u"], z=d.signals["z"], y=["engine_Fr"],
                               weights=d.weights, noise={"engine_Fr": d.noise["engine_Fr"]})
    K = syn.h2(gp, method="riccati").controller
    assert not np.any(np.asarray(K.D))
    G = plant[plant.output_labels.index("engine_Fr"), plant.input_labels.index("engine_u")]
    assert syn.is_stable(G)
    D_yu = float(np.asarray(G.D)[0, 0])
    # the actuator's direct push on the sensor, A_r A_A / C_1 = 109561 N/m: a closed form, round-off only
    assert D_yu == pytest.approx(109561.0, rel=RTOL_EXACT)
    w = np.concatenate([[0.0], np.geomspace(1e-2, 1e7, 200001)])
    S = 1.0 / (1.0 - np.asarray(K(1j * w)).ravel() * np.asarray(G(1j * w)).ravel())
    integral = np.trapezoid(np.log(np.abs(S)), w)
    expected = np.pi / 2 * float((np.asarray(K.C) @ np.asarray(K.B))[0, 0]) * D_yu
    assert expected > 0  # net amplification: the waterbed
    # the trapezoid on 22000 points a decade is exact to <1e-8; the tail above 1e7 rad/s (ln|S| ~ c/w^2) is
    # 1.4e-4 of the integral
    assert integral == pytest.approx(expected, rel=2e-3), f"{integral:.5g} against {expected:.5g} rad/s"
