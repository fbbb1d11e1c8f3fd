"""Margins at the plant input, margin requirements, sensor models and the shipped designs' targets.

The margins reported by a design are checked against independent computations: the return difference
``1 - K G`` from the plant's and the controller's own frequency responses, the input sensitivity from a
closed loop formed by signal names with a disturbance added at the actuator, and ``control.disk_margins``.
"""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest

from activemount import synthesis as syn
from activemount.active.sensors import STATIC_STROKE_LIMIT_M_PER_KN, LoadCell, TorqueReference, static_figures
from activemount.errors import RequirementError, SystemFileError
from activemount.io.design import load_design, weight_from_spec
from activemount.synthesis.margins import MarginRequirements, input_loop, judge_margins, loop_margins

from helpers import REPO

FORCES = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]
POWERTRAIN = ["h2", "hinf", "lqg", "h2_2dof"]
#: 2 kHz sampling with one sample of computation delay: about 0.75 ms of effective delay with the hold.
DELAY_S = 0.75e-3


def _path(name):
    return REPO / "designs" / f"powertrain_{name}.toml"


@pytest.fixture(scope="module")
def shipped():
    """Each shipped powertrain design file and its result, synthesised once for the module."""
    designs = {name: load_design(_path(name)) for name in POWERTRAIN}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {name: (d, d.run()) for name, d in designs.items()}


def _return_difference(plant, res, f_hz):
    """``1 - sum_m K_m H_m G_mu`` from the raw frequency responses of the plant, the sensors and K."""
    s = 2j * np.pi * np.asarray(f_hz)
    P = np.asarray(plant(s))
    Kf = np.asarray(res.controller(s)).reshape(res.controller.noutputs, res.controller.ninputs, -1)[0]
    sensors = res.generalized_plant.sensors
    pout, iu = list(plant.output_labels), list(plant.input_labels).index("engine_u")
    loop = np.zeros(s.size, complex)
    for r, m in enumerate(res.controller.input_labels):
        if m in pout:
            H = np.asarray(sensors[m](s)).ravel() if m in sensors else 1.0
            loop += Kf[r] * H * P[pout.index(m), iu]
    return 1.0 - loop


@pytest.mark.parametrize("name", POWERTRAIN)
def test_modulus_margin_is_the_independent_return_difference(shipped, name):
    _, res = shipped[name]
    m = res.margins
    f = np.geomspace(0.05, 5000.0, 40001)
    rd = np.abs(_return_difference(res.generalized_plant.plant, res, f))
    k = int(np.argmin(rd))
    # the refined minimum is never above the dense grid's, and the grid (5800 points a decade) is within a
    # step of it: |1 - KG| is smooth, so within 1e-5 relative of its minimum a step away
    assert m["modulus_margin"] <= rd[k] * (1 + 1e-9)
    assert m["modulus_margin"] == pytest.approx(rd[k], rel=1e-5)
    # where max|S| is: within two grid steps (4e-4 relative)
    assert m["modulus_margin_hz"] == pytest.approx(f[k], rel=1e-3)


@pytest.mark.parametrize("name", ["h2", "h2_2dof"])
def test_sensitivity_from_the_closed_loop_by_names(shipped, name):
    # a disturbance d added at the actuator: the plant input is u + d = S d; the loop is closed by names
    _, res = shipped[name]
    plant = res.generalized_plant.plant
    A, B, C, D = (np.asarray(M, float) for M in (plant.A, plant.B, plant.C, plant.D))
    iu = list(plant.input_labels).index("engine_u")
    pd = control.ss(A, np.hstack([B, B[:, [iu]]]), C, np.hstack([D, D[:, [iu]]]),
                    inputs=list(plant.input_labels) + ["d"], outputs=list(plant.output_labels))
    cl = syn.close_loop(pd, res.controller, inputs=["d"], outputs=["engine_u"], sensors=res.generalized_plant.sensors)
    f = np.geomspace(0.05, 5000.0, 20001)
    S = 1.0 + np.asarray(cl(2j * np.pi * f)).ravel()
    # the same function two ways: round-off of two solves of (sI - A) x = b (cond <= 1e8)
    assert np.max(np.abs(np.abs(S) - 1 / np.abs(_return_difference(plant, res, f)))) < 1e-6 * np.max(np.abs(S))
    assert res.margins["modulus_margin"] == pytest.approx(1 / np.max(np.abs(S)), rel=1e-5)  # grid step, as above


@pytest.mark.parametrize("name", POWERTRAIN)
def test_disk_margin_is_python_controls(shipped, name):
    _, res = shipped[name]
    L = input_loop(res.generalized_plant, res.controller)
    w = 2 * np.pi * np.geomspace(0.05, 5000.0, 20001)
    dm, dgm, dpm = control.disk_margins(L, w)
    m = res.margins
    # control.disk_margins takes the grid's minimum: the refined value is below it, by less than a grid step
    assert m["disk_margin"] <= dm * (1 + 1e-9)
    assert m["disk_margin"] == pytest.approx(dm, rel=1e-5)
    # the gain and phase ranges of the balanced disk, from alpha (closed forms; the same grid step)
    assert m["disk_gain_margin_db"] == pytest.approx(dgm, rel=1e-4)
    assert m["disk_phase_margin_deg"] == pytest.approx(dpm, rel=1e-4)


def test_loop_margins_closed_form():
    # L = k / (s + 1): S = (s + 1) / (s + 1 + k), |S| rises to 1 at infinite frequency; S - 1/2 has its
    # largest magnitude at s = 0 or infinity: |1/(1+k) - 1/2| and 1/2.  With k = 3: 1/4 and 1/2, alpha = 2 - eps
    k = 3.0
    L = control.ss([[-1.0]], [[1.0]], [[k]], [[0.0]], inputs=["u"], outputs=["u"])
    m = loop_margins(L)
    # |S| -> 1 from below at infinite frequency: the modulus margin is 1 to the grid's top (100x the pole)
    assert m["modulus_margin"] == pytest.approx(1.0, rel=1e-3)
    assert m["disk_margin"] == pytest.approx(2.0, rel=1e-3)
    # a loop with a resonance: L = 4 / (s^2 + 0.2 s + 1); |1 + L| = |s^2 + 0.2 s + 5| / |s^2 + 0.2 s + 1|
    L2 = control.ss(control.tf([4.0], [1.0, 0.2, 1.0]))
    w = np.geomspace(1e-3, 1e3, 200001)
    rd = np.abs((-(w ** 2) + 0.2j * w + 5) / (-(w ** 2) + 0.2j * w + 1))
    # the dense grid of the closed form (27000 points a decade) is within 1e-6 of the minimum
    assert loop_margins(L2)["modulus_margin"] == pytest.approx(rd.min(), rel=1e-6)


@pytest.mark.parametrize("name", POWERTRAIN)
def test_every_shipped_design_meets_its_margin_with_the_sampling_delay(shipped, name):
    d, res = shipped[name]
    assert d.requirements.modulus_margin_min == 0.5
    assert res.margin_verdicts and all(v.met for v in res.margin_verdicts)
    num, den = control.pade(DELAY_S, 3)
    Ld = input_loop(res.generalized_plant, res.controller) * control.ss(control.tf(num, den))
    assert loop_margins(Ld)["modulus_margin"] >= 0.5
    text = res.summary()
    assert "modulus margin" in text and "(required >= 0.5): met" in text


@pytest.mark.parametrize("name", POWERTRAIN)
def test_high_pass_sensors_leave_no_dc_stroke(shipped, name):
    d, res = shipped[name]
    assert all(not s.passes_dc for s in d.sensors.values()) and set(d.sensors) == set(d.signals["y"])
    plant = res.generalized_plant.plant
    cl = syn.close_loop(plant, res.controller, inputs=["T"], outputs=["engine_x_A"],
                        sensors=res.generalized_plant.sensors)
    x0 = float(np.abs(np.asarray(cl(0.0))).ravel()[0]) * 150.0
    # zero to round-off: the high-pass's DC gain 1 - w_c / w_c is exactly 0; the rest is the DC solve's eps *
    # cond(A) of the plant with its delay approximation (cond about 1e4 in these units): 1e-10 m, a tenth of a nm
    assert x0 < 1e-10
    fig = res.static_figures
    assert all(v < 1e-12 for v in fig["static_stroke_m_per_kn"].values())  # the same round-off
    assert fig["torque_stroke_m"] < 1e-12  # the same round-off
    # the same controller on strain-gauge cells (DC passes) commands stroke for a static load: little (the
    # designs' command weight rises below 10 Hz), but far above the high-pass loop's round-off (1e-10 m)
    dc_sensors = {m: control.ss([], [], [], [[1.0]]) for m in res.generalized_plant.sensors}
    cl_dc = syn.close_loop(plant, res.controller, inputs=["T"], outputs=["engine_x_A"], sensors=dc_sensors)
    assert float(np.abs(np.asarray(cl_dc(0.0))).ravel()[0]) * 150.0 > 1e-9


def test_best_shipped_design_meets_the_targets(shipped):
    d, res = shipped["h2_2dof"]
    ev = res.evaluate(amplification_band_hz=(0.5, 1000.0))
    band = d.band_hz
    assert ev.band_reduction_db[band] >= 5.0
    assert ev.worst_amplification_db <= 3.0
    assert ev.bounds[band]["gap_own_db"] <= 1.5
    assert ev.bounds[band]["limit_db"] == pytest.approx(7.17, abs=0.01)  # the bound, to its printed digits
    assert res.static_figures["within"]
    plant = res.generalized_plant.plant
    f = np.linspace(*band, 801)
    s = 2j * np.pi * f
    ol = np.asarray(plant[[plant.output_labels.index(o) for o in FORCES], [0]](s))
    for gain in (0.75, 1.33):
        A, B, C, D = (np.asarray(M, float).copy() for M in (plant.A, plant.B, plant.C, plant.D))
        B[:, 1] *= gain
        D[:, 1] *= gain
        pg = control.ss(A, B, C, D, inputs=list(plant.input_labels), outputs=list(plant.output_labels))
        cl = syn.close_loop(pg, res.controller, inputs=["T"], outputs=FORCES, sensors=res.generalized_plant.sensors)
        assert syn.is_stable(cl)
        red = 10 * np.log10(np.sum(np.abs(ol) ** 2) / np.sum(np.abs(np.asarray(cl(s))) ** 2))
        assert red >= 4.0, f"actuator gain x{gain}: {red:.2f} dB"


def test_sensor_models():
    piezo, gauge, ref = LoadCell(), LoadCell(kind="strain_gauge"), TorqueReference(high_pass_hz=2.0)
    assert not piezo.passes_dc and gauge.passes_dc and not ref.passes_dc
    H = piezo.statespace("transmission_Fr")
    assert list(H.input_labels) == ["transmission_Fr"] == list(H.output_labels)
    # first-order high-pass: |H| = 1/sqrt(2) at the corner, 0 at DC, 1 far above (closed form, round-off)
    assert abs(np.asarray(H(2j * np.pi * piezo.high_pass_hz)).ravel()[0]) == pytest.approx(2 ** -0.5, rel=1e-12)
    assert abs(np.asarray(ref.statespace("T")(0.0)).ravel()[0]) == 0.0
    assert np.asarray(gauge.statespace("F")(0.0)).ravel()[0] == 1.0
    band = LoadCell(bandwidth_hz=1000.0).statespace("F")
    assert abs(np.asarray(band(2j * np.pi * 1000.0)).ravel()[0]) == pytest.approx(2 ** -0.5, rel=1e-3)  # HP: 5e-7


def test_static_figures_flag_a_dc_passing_design(shipped):
    # the H2 problem on strain-gauge cells: the loop answers a static sensed load with stroke
    d, _ = shipped["h2"]
    # with the command weight flat below 40 Hz (no low-frequency rise), as before the retune
    weights = dict(d.weights, **{"u:engine_u": weight_from_spec({"gain": 500.0, "zeros_hz": [40.0, 40.0],
                                                                 "poles_hz": [400.0, 400.0]})})
    gp = syn.generalized_plant(d.plant(), w=d.signals["w"], u=d.signals["u"], z=d.signals["z"], y=d.signals["y"],
                               weights=weights, noise=d.noise)
    res = syn.h2(gp, method="riccati")
    res.device = d.device()
    fig = static_figures(res)
    # the limit itself (0.05 mm per kN), not a tolerance
    assert fig["static_stroke_m_per_kn"]["transmission_Fr"] > STATIC_STROKE_LIMIT_M_PER_KN and not fig["within"]
    assert any("EXCEEDS" in line for line in fig["lines"])


def _design_file(tmp_path, name="h2", extra=""):
    text = _path(name).read_text().replace('system = "../systems/', f'system = "{REPO}/systems/')
    text = text.split("\n[requirements]")[0] + "\n" + extra
    p = tmp_path / "design.toml"
    p.write_text(text)
    return p


def test_a_requirement_no_design_meets_says_which_and_by_how_much(tmp_path):
    p = _design_file(tmp_path, extra="[requirements]\nmodulus_margin_min = 0.99\nmax_iterations = 1\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(RequirementError) as exc:
            load_design(p).run()
    msg = str(exc.value)
    assert str(p) in msg and "modulus_margin_min" in msg and "required >= 0.99" in msg and "short by" in msg
    assert "raising the weight of d:engine_u 1 times" in msg


@pytest.mark.parametrize("extra, match", [
    ("[requirements]\nmodulus_margin_min = 1.5\n", "modulus_margin_min"),
    ("[requirements]\nmodulus_margin = 0.5\n", "unknown key"),
    ("[requirements]\nmax_iterations = 1\n", "requires nothing"),
    ("[requirements]\nphase_margin_deg_min = 200.0\n", "phase_margin_deg_min"),
    ("[requirements]\nmodulus_margin_min = 0.5\nfactor = 1.0\n", "factor"),
    ('[sensors]\ntransmission_Fr = { kind = "capacitive" }\n', "kind"),
    ('[sensors]\nengine_Fr = { kind = "piezoelectric" }\n', "not a measurement"),
    ('[sensors]\ntransmission_Fr = { kind = "piezoelectric", high_pass_hz = -1.0 }\n', "high_pass_hz"),
    ('[sensors]\ntransmission_Fr = { kind = "strain_gauge", high_pass_hz = 1.0 }\n', "passes DC"),
    ('[sensors]\ntransmission_Fr = { kind = "reference" }\n', "does not fit"),
], ids=["modulus-above-one", "unknown-key", "nothing-required", "phase-above-180", "factor-one", "unknown-kind",
        "not-measured", "negative-corner", "strain-gauge-high-pass", "reference-on-a-force"])
def test_bad_requirements_and_sensors_name_the_file_and_key(tmp_path, extra, match):
    p = _design_file(tmp_path, extra=extra)
    text = p.read_text()
    if "[sensors]" in extra:  # the shipped file's own [sensors] table is replaced
        head, _, rest = text.partition("\n[sensors]\n")
        tail = rest.split("\n[", 1)
        text = head + "\n" + (("[" + tail[1]) if len(tail) > 1 else "")
        p.write_text(text.replace(extra, "") + "\n" + extra)
    with pytest.raises(SystemFileError, match=match) as exc:
        load_design(p)
    assert str(p) in str(exc.value)


def test_margin_requirements_validate_and_judge():
    with pytest.raises(ValueError, match="disk_margin_min"):
        MarginRequirements(disk_margin_min=2.5)
    v = judge_margins({"modulus_margin": 0.4, "modulus_margin_hz": 30.0}, {"modulus_margin_min": 0.5})[0]
    assert not v.met and v.shortfall == pytest.approx(0.1) and "NOT MET" in v.text()  # 0.5 - 0.4 in floats


def test_input_disturbance_channel_is_the_input_sensitivity(shipped):
    # "d:<u>" -> "s:<u>" of the generalized plant, closed with the design's controller, is S itself
    d, res = shipped["h2"]
    gp = syn.generalized_plant(res.generalized_plant.plant, w=["T", "d:engine_u"], u=["engine_u"],
                               z=FORCES + ["s:engine_u"], y=d.signals["y"], sensors=res.generalized_plant.sensors)
    cl = gp.closed_loop(res.controller)
    f = np.geomspace(1.0, 500.0, 301)
    S = np.asarray(cl[[cl.output_labels.index("s:engine_u")], [cl.input_labels.index("d:engine_u")]](2j * np.pi * f))
    # two realizations of one function: round-off only (cond <= 1e8)
    assert np.allclose(S.ravel(), 1 / _return_difference(res.generalized_plant.plant, res, f), rtol=1e-6, atol=0)
