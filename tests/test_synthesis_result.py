"""Result objects: closed-loop evaluation, margins, reports (activemount.synthesis.result)."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from activemount.synthesis import generalized_plant, hinf, lqg
from activemount.synthesis.examples import mass_spring_damper

from helpers import RTOL_EXACT


@pytest.fixture(scope="module")
def msd_hinf():
    s = control.tf("s")
    gp = generalized_plant(mass_spring_damper(), w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=["x"],
                           weights={"F_d": 100.0, "F_T": 1e-2 / (s / 600.0 + 1), "u:F_a": 5e-3},
                           noise={"x": 1e-6})
    return hinf(gp, method="riccati", band_hz=(5.0, 50.0), name="msd")


def test_open_loop_spectrum_is_the_passive_transmissibility(msd_hinf):
    # Closed form: F_T / F_d = (k + j w c) / (k - m w^2 + j w c).
    m, k, c = 35.0, 200e3, 300.0
    f = np.geomspace(1.0, 200.0, 50)
    ev = msd_hinf.evaluate(f_hz=f, outputs=["F_T", "x"])
    w = 2 * np.pi * f
    T = (k + 1j * w * c) / (k - m * w**2 + 1j * w * c)
    # a 2-state FRF against its closed form: round-off ~eps cond(jwI - A) (5e4 here: 1e-11), x100; atol=0, since
    # np.allclose's default 1e-8 m/N would hide x / F_d (2e-8 to 4e-5 m/N)
    assert np.allclose(ev.open_loop[0, 0], T, rtol=RTOL_EXACT, atol=0)
    assert np.allclose(ev.open_loop[1, 0], 1 / (k - m * w**2 + 1j * w * c), rtol=RTOL_EXACT, atol=0)


def test_closed_loop_spectrum_matches_the_weighted_closed_loop(msd_hinf):
    # Two routes: the physical loop of evaluate() and the design's w -> z closed
    # loop with the weights divided out (z_F = W_F F_T, w = F_d / 100).
    f = np.geomspace(1.0, 200.0, 40)
    w = 2 * np.pi * f
    ev = msd_hinf.evaluate(f_hz=f, outputs=["F_T"])
    H = np.asarray(msd_hinf.closed_loop(1j * w))
    WF = 1e-2 / (1j * w / 600.0 + 1)
    # the physical loop's realization (unscaled msd and weight) has cond(jwI - A) up to 3e6: ~100 eps x 3e6 = 7e-8
    assert np.allclose(ev.closed_loop[0, 0], H[0, 0] / WF / 100.0, rtol=1e-7)
    assert np.allclose(ev.actuator[0, 0], H[1, 0] / 5e-3 / 100.0, rtol=1e-7)


def test_hinf_design_transmits_less_force_than_passive_in_the_band(msd_hinf):
    ev = msd_hinf.evaluate()
    band = (5.0, 50.0)
    assert ev.reduction_db["F_T"][band] > 3.0
    # The passive mount amplifies (|F_T / F_d| > 1) below sqrt(2) f_n = 17.0 Hz;
    # there the H-infinity design (which flattens the 18 dB resonance peak)
    # transmits less at every frequency.  Above it the flat force weight lets the
    # design give up the passive isolation (waterbed): not asserted.
    f_amp = np.sqrt(2) * np.sqrt(200e3 / 35.0) / (2 * np.pi)
    ev2 = msd_hinf.evaluate(bands_hz=[(5.0, 0.95 * f_amp)])
    assert ev2.worst_reduction_db["F_T"][(5.0, 0.95 * f_amp)] > 0.0
    assert ev.actuator_peak["F_a"][band] > 0


def test_margins_and_report(msd_hinf):
    mg = msd_hinf.margins
    assert 0 < mg["disk_margin"] <= 2 and mg["phase_margin_deg"] > 0
    d = msd_hinf.to_dict()
    json.dumps(d)  # JSON-ready
    assert d["achieved_norm"] == pytest.approx(msd_hinf.achieved_norm)
    assert "5-50 Hz" in d["evaluation"]["reduction_db"]["F_T"]
    assert "achieved norm" in msd_hinf.summary()


def test_plot_writes_a_png(msd_hinf, tmp_path):
    from activemount.plotting import save_figure

    path = tmp_path / "msd.png"
    save_figure(msd_hinf.plot(), path)
    assert path.stat().st_size > 10_000


def test_lqg_evaluation_uses_the_same_machinery():
    gp = generalized_plant(mass_spring_damper(), w=["F_d"], u=["F_a"], z=["x", "u:F_a"], y=["x"],
                           weights={"F_d": 100.0, "x": 1e4, "u:F_a": 5e-3}, noise={"x": 1e-6})
    res = lqg(gp)
    ev = res.evaluate(bands_hz=[(8.0, 20.0)])
    # A displacement-weighted LQG design damps the mount resonance.
    assert ev.reduction_db["x"][(8.0, 20.0)] > 3.0
