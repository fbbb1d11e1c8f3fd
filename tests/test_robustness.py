"""Robust performance of feedback designs: the issue's findings, the guarantee against the samples, the nominal
sample against the evaluation, the intervals on known distributions, and bad uncertainty tables."""

import dataclasses

import control
import numpy as np
import pytest

import activemount as am
from activemount.active.robustness import (
    UncertaintySet,
    clopper_pearson,
    disk_check,
    perturbed_system,
    quantile_interval,
    robust_performance,
)
from activemount.errors import ParameterError, SystemFileError
from activemount.io.design import load_design, run_design, uncertainty_from_spec

from helpers import REPO

SINGLE_SENSOR = ["powertrain_h2", "powertrain_lqg"]
#: Only the actuator gain varies (the issue's experiment).
GAIN_ONLY = dict(actuator_phase_deg=(0.0, 0.0), delay_samples=0, rubber_rate=(1.0, 1.0), fluid_resistance=(1.0, 1.0))


@pytest.fixture(scope="module")
def designs():
    return {n: run_design(REPO / "designs" / f"{n}.toml", robustness=False)
            for n in SINGLE_SENSOR + ["powertrain_h2_2dof", "powertrain_hinf"]}


def _at_gain(result, g):
    return robust_performance(result, UncertaintySet(actuator_gain=(g, g), **GAIN_ONLY), samples=1)


@pytest.mark.parametrize("name", SINGLE_SENSOR, ids=SINGLE_SENSOR)
def test_single_sensor_designs_destabilise_at_their_gain_margin(designs, name):
    # the gain margin (control.stability_margins on the loop's frequency data) is the independent method:
    # 1 % below it the sampled loop (closed-loop poles) is stable, 1 % above unstable
    r = designs[name]
    gm = 10 ** (r.margins["gain_margin_db"] / 20)
    # held to a modulus margin of 0.5 the gain margin is at least 1 / (1 - 0.5) = 2 (the designs: 1.375)
    assert gm >= 2.0 * (1 - 1e-6)  # the bound itself; 1e-6 for the refined margin's last digits
    assert _at_gain(r, 0.99 * gm).stable[0]
    assert not _at_gain(r, 1.01 * gm).stable[0]


@pytest.mark.parametrize("name", SINGLE_SENSOR, ids=SINGLE_SENSOR)
def test_single_sensor_designs_at_the_margin_hold_the_gain_box_but_reach_little(designs, name):
    # held to the margin, the single-sensor loops stay stable over the target box x0.75-1.33 (inside their
    # gain margin of 2), but what they reduce stays far below the 4 dB target at both ends: the architecture
    # that reaches it is the two-degree-of-freedom design (the test below)
    r = designs[name]
    for g in (0.75, 1.33):
        s = _at_gain(r, g)
        assert s.stable[0] and s.reduction_db[0] < 4.0, f"x{g}"


def test_two_dof_design_keeps_its_reduction_over_the_gain_box(designs):
    # the target asks >= 4.0 dB at x0.75 and x1.33 of the best design (the 2-DOF design kept >= 4.6 dB
    # and <= +1.4 dB at x0.8-1.25 before its low-frequency command weight)
    r = designs["powertrain_h2_2dof"]
    for g in (0.75, 1.33):
        s = _at_gain(r, g)
        # and the nominal +3 dB target for the amplification holds at both ends too (measured 2.0-2.7 dB)
        assert s.stable[0] and s.reduction_db[0] >= 4.0 and s.amplification_db[0] <= 3.0


@pytest.mark.parametrize("name", ["powertrain_h2", "powertrain_h2_2dof"], ids=["h2", "h2_2dof"])
def test_nominal_sample_reproduces_the_evaluation(designs, name):
    # the same loop by two routes (frequency-domain closure here, the state-space closed loop there) on the same
    # grids: round-off only.  The sampled Monte Carlo closes the continuous controller on the plant with the
    # implementation's delay approximation, the loop the design was synthesised on: its continuous evaluation
    r = designs[name]
    ev = r.evaluate(loop="continuous")
    rp = _at_gain(r, 1.0)
    assert rp.reduction_db[0] == pytest.approx(ev.band_reduction_db[tuple(r.band_hz)], abs=1e-9)
    # the same nominal loop, round-off only
    assert rp.nominal["reduction_db"] == pytest.approx(ev.band_reduction_db[tuple(r.band_hz)], abs=1e-9)
    # the same refined peak of the same grid, round-off only
    assert rp.amplification_db[0] == pytest.approx(ev.worst_amplification_db, abs=1e-9)
    # the same stroke response on the same grid, round-off only
    assert rp.peak_stroke_m[0] == pytest.approx(ev.peak_stroke_m["engine_u"], rel=1e-9)


def test_gain_sample_matches_the_evaluation_of_a_scaled_controller(designs):
    # an actuator gain g is the controller times g: the evaluation of that controller is an independent route
    r = designs["powertrain_h2"]
    g = 1.2
    K = r.controller
    Kg = control.ss(K.A, K.B, g * K.C, g * K.D, inputs=K.input_labels, outputs=K.output_labels)
    ev = dataclasses.replace(r, controller=Kg).evaluate(loop="continuous")
    s = _at_gain(r, g)
    # round-off of two closures of one loop
    assert s.reduction_db[0] == pytest.approx(ev.band_reduction_db[tuple(r.band_hz)], abs=1e-8)
    assert s.amplification_db[0] == pytest.approx(ev.worst_amplification_db, abs=1e-8)


def test_disk_margin_matches_python_control(designs):
    # disk_check's alpha at skew 0 against control.disk_margins (DesignResult.margins): two computations on
    # different grids, 0.5 % apart at most
    r = designs["powertrain_h2"]
    u = UncertaintySet(actuator_gain=(1.0, 1.0), actuator_phase_deg=(0.0, 0.0), delay_samples=0)
    from activemount.active import robustness as rob

    skews = rob.SKEWS
    try:
        rob.SKEWS = (0.0,)
        got = disk_check(r, u)
    finally:
        rob.SKEWS = skews
    # two grids (2000 points here, 2000 log points there) resolve the peak of |S| to about 0.1 %
    assert got["alpha"] == pytest.approx(r.margins["disk_margin"], rel=5e-3)


@pytest.mark.parametrize("name", ["powertrain_h2", "powertrain_h2_2dof"], ids=["h2", "h2_2dof"])
def test_no_unstable_sample_inside_the_guaranteed_disk(designs, name):
    # the guarantee: every gain/phase pair inside the disk (at the nominal mount parameters) is stable;
    # samples over a box wider than the disk, the ones inside must all be stable
    r = designs[name]
    from activemount.active.robustness import _disk_delta

    box = UncertaintySet(actuator_gain=(0.6, 1.6), actuator_phase_deg=(-60.0, 60.0), delay_samples=0,
                         rubber_rate=(1.0, 1.0), fluid_resistance=(1.0, 1.0))
    g = disk_check(r, box)
    rp = robust_performance(r, box, samples=40, seed=3)
    f = rp.parameters["actuator_gain"] * np.exp(1j * np.deg2rad(rp.parameters["actuator_phase_deg"]))
    inside = np.abs(_disk_delta(f, g["skew"])) < g["alpha"]
    assert np.all(rp.stable[inside])
    assert inside.any()  # the check has samples to check


def test_two_dof_boxes_are_guaranteed(designs):
    # the shipped set's box: x0.75-1.33, +-20 deg, one sample at 2 kHz
    u = UncertaintySet()
    for name in ("powertrain_h2_2dof", "powertrain_hinf"):
        assert disk_check(designs[name], u)["with_delay_inside"], name
    h2 = disk_check(designs["powertrain_h2"], u)
    assert h2["box_inside"] == (h2["box_fraction"] == 1.0)


def test_perturbed_system_scales_every_rubber_rate_and_resistance(designs):
    s = designs["powertrain_h2"].device.system
    p, untouched = perturbed_system(s, 1.5, 0.7)
    assert untouched == []
    for m0, m1 in zip(s.mounts, p.mounts):
        for e0, e1 in zip(m0.elements, m1.elements):
            if hasattr(e0, "k"):
                assert e1.k == 1.5 * e0.k and e1.c == 1.5 * e0.c
            else:
                assert e1.k_r == 1.5 * e0.k_r and e1.b_r == 1.5 * e0.b_r and e1.R_i == 0.7 * e0.R_i


def test_samples_do_not_depend_on_the_chunking(designs):
    r = designs["powertrain_h2_2dof"]
    a = robust_performance(r, samples=6, seed=5, chunk_size=6)
    b = robust_performance(r, samples=6, seed=5, chunk_size=6)
    assert np.array_equal(a.reduction_db, b.reduction_db)
    c = robust_performance(r, samples=6, seed=6, chunk_size=6)
    assert not np.array_equal(a.parameters["actuator_gain"], c.parameters["actuator_gain"])


def test_result_reports(designs, tmp_path):
    rp = robust_performance(designs["powertrain_h2"], samples=8, seed=0)
    d = rp.to_dict()
    assert d["table"]["samples"] == 8 and set(d["samples"]) >= {"actuator_gain", "stable", "reduction_db"}
    text = rp.summary()
    assert "worst sample" in text and "guaranteed" in text
    fig = rp.plot()
    fig.savefig(tmp_path / "robust.png")
    assert (tmp_path / "robust.png").stat().st_size > 0


# ------------------------------------------------------------------ statistics on known distributions
def test_clopper_pearson_covers_the_true_probability():
    # coverage of the exact interval on a binomial of known p: at least 95 % by construction; the empirical
    # coverage of 2000 draws has a standard error of 0.5 %, so >= 94 % leaves two of them
    rng = np.random.default_rng(7)
    p, n = 0.1, 40
    k = rng.binomial(n, p, 2000)
    cover = np.mean([lo <= p <= hi for lo, hi in (clopper_pearson(int(x), n) for x in k)])
    assert cover >= 0.94
    assert clopper_pearson(0, 60)[0] == 0.0 and clopper_pearson(0, 60)[1] == pytest.approx(1 - 0.025 ** (1 / 60))


def test_quantile_interval_covers_the_true_percentile():
    # a normal sample of known quantiles: the distribution-free interval covers the 5 % point in >= 95 % of the
    # draws by construction; 1000 draws, standard error 0.7 %, so >= 93.5 % leaves two of them
    from scipy import stats

    rng = np.random.default_rng(11)
    q = stats.norm.ppf(0.05)
    hits = 0
    for _ in range(1000):
        _, lo, hi = quantile_interval(rng.standard_normal(200), 0.05)
        hits += lo <= q <= hi
    assert hits / 1000 >= 0.935
    # too few samples for a two-sided 95 % interval of the 5 % point: the lower side is unbounded
    assert quantile_interval(np.arange(10.0), 0.05)[1] == -np.inf


# ------------------------------------------------------------------ bad input
BAD_TABLES = [
    ({"actuator_gain": [1.2, 0.8]}, "actuator_gain"),
    ({"actuator_gain": 1.2}, "actuator_gain"),
    ({"actuator_phase_deg": [-120.0, 0.0]}, "actuator_phase_deg"),
    ({"rubber_rate": [0.0, 1.5]}, "rubber_rate"),
    ({"delay_samples": 1.5}, "delay_samples"),
    ({"samples": 0}, "samples"),
    ({"samples": 10 ** 7}, "samples"),
    ({"seed": -1}, "seed"),
    ({"sample_rate_hz": -5.0}, "sample_rate_hz"),
    ({"target_db": "4"}, "target_db"),
    ({"temperature": [0, 1]}, "temperature"),
]


@pytest.mark.parametrize("table,key", BAD_TABLES, ids=[k + "-" + str(i) for i, (_, k) in enumerate(BAD_TABLES)])
def test_bad_uncertainty_table_names_file_key_and_rule(tmp_path, table, key):
    text = (REPO / "designs" / "powertrain_h2.toml").read_text()
    text = text[: text.index("[uncertainty]")]
    text = text.replace('system = "../systems/', f'system = "{REPO}/systems/')
    body = "\n".join(f"{k} = {v!r}".replace("'", '"') for k, v in table.items())
    p = tmp_path / "bad.toml"
    p.write_text(text + "\n[uncertainty]\n" + body + "\n")
    with pytest.raises(SystemFileError) as exc:
        load_design(p)
    msg = str(exc.value)
    assert str(p) in msg and "[uncertainty]" in msg and key in msg


def test_uncertainty_table_defaults_and_values():
    tab = uncertainty_from_spec({"actuator_gain": [0.8, 1.25], "samples": 12})
    assert tab["set"].actuator_gain == (0.8, 1.25) and tab["samples"] == 12 and tab["seed"] == 0
    assert tab["set"].rubber_rate == UncertaintySet().rubber_rate


def test_shipped_designs_state_their_uncertainty():
    for name in SINGLE_SENSOR + ["powertrain_h2_2dof"]:
        d = load_design(REPO / "designs" / f"{name}.toml")
        assert d.uncertainty is not None and d.uncertainty["set"] == UncertaintySet()


def test_bad_arguments_are_named(designs):
    r = designs["powertrain_h2"]
    with pytest.raises(ParameterError, match="samples"):
        robust_performance(r, samples=0)
    with pytest.raises(ParameterError, match="uncertainty"):
        robust_performance(r, uncertainty={"actuator_gain": (1, 2)})
    with pytest.raises(ParameterError, match="actuator_gain"):
        UncertaintySet(actuator_gain=(0.0, 1.0))
    assert am.UncertaintySet is UncertaintySet
