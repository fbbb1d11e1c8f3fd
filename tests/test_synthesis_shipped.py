"""The shipped designs on the shipped active powertrain ([Review] Fig. 6) and the SDOF system ([Review] Fig. 7).

How they are judged (amplification, stroke and pressure against the limits, the bound, two degrees of
freedom against pure feedback) is tested in test_synthesis_judging.py."""

import warnings

import numpy as np
import pytest

from activemount import synthesis as syn
from activemount.io.design import load_design, run_design

from helpers import REPO

DESIGNS = sorted((REPO / "designs").glob("*.toml"))
SYNTH_DESIGNS = [p for p in DESIGNS if "signals" in __import__("tomllib").loads(p.read_text())]  # not sweep specs


@pytest.fixture(scope="module")
def hinf_problem():
    return load_design(REPO / "designs" / "powertrain_hinf.toml").generalized_plant()


@pytest.fixture(scope="module")
def hinf_both(hinf_problem):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {m: syn.hinf(hinf_problem, method=m, timeout_s=900.0) for m in ("riccati", "lmi")}


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_riccati_and_lmi_agree(hinf_both):
    a, b = hinf_both["riccati"].achieved_norm, hinf_both["lmi"].achieved_norm
    assert abs(a - b) <= 0.02 * min(a, b), f"riccati {a:.6g} vs lmi {b:.6g}"


@pytest.mark.timeout(900)
@pytest.mark.parametrize("method", ["riccati", "lmi"])
def test_achieved_norm_is_the_dense_grid_norm_and_stable(hinf_both, method):
    r = hinf_both[method]
    assert r.stable and np.all(r.closed_loop_poles.real < 0)
    grid, _ = syn.grid_hinf_norm(r.closed_loop, points=20000)
    assert abs(r.achieved_norm - grid) <= 0.005 * grid, f"{method}: achieved {r.achieved_norm:.6g}, grid {grid:.6g}"
    # the claim is only compared, never reported as the result
    assert r.achieved_norm <= r.claimed_norm * (1 + 1e-6)


@pytest.mark.timeout(900)
def test_hinf_transmits_less_force_than_passive_in_band(hinf_both):
    r = hinf_both["riccati"]
    band = load_design(REPO / "designs" / "powertrain_hinf.toml").band_hz
    forces = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]
    ev = r.evaluate(f_hz=np.linspace(*band, 400), outputs=forces, inputs=["T"], bands_hz=[band],
                    input_amplitude={"T": 100.0})
    e_ol = np.sum(np.abs(ev.open_loop) ** 2)
    e_cl = np.sum(np.abs(ev.closed_loop) ** 2)
    db = 10 * np.log10(e_ol / e_cl)
    assert db > 0, f"H-infinity: {db:.2f} dB of force reduction over {band} Hz (must be > 0)"
    # Held to a modulus margin of 0.5, a single-sensor design amplifies some frequencies (8.7 dB at 50 Hz
    # here): no per-frequency rule holds for it any more; the best design's per-frequency rule (at most
    # +3 dB up to 1 kHz) is tested in test_synthesis_margins.py.  What holds: the margin it was held to.
    assert r.margins["modulus_margin"] >= 0.5


@pytest.mark.timeout(300)
@pytest.mark.parametrize("path", SYNTH_DESIGNS, ids=[p.stem for p in SYNTH_DESIGNS])
def test_shipped_design_runs_stable(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = run_design(path)
    assert r.stable and np.isfinite(r.achieved_norm) and r.achieved_norm > 0
    gp = r.generalized_plant
    assert r.controller.ninputs == len(gp.y) and r.controller.noutputs == len(gp.u)

