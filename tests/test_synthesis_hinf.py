"""H-infinity synthesis, Riccati and LMI (activemount.synthesis.hinf)."""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest
from _synthesis_problems import PROBLEMS, bar_problem, dgkf_scalar, hydraulic_problem, mixsyn_gamma, skogestad_plant

from activemount.errors import NormMismatchWarning
from activemount.synthesis import generalized_plant, grid_hinf_norm, hinf, lower_lft
from activemount.synthesis.result import make_result

from helpers import ss_response_roundoff

METHODS = ["riccati", "lmi"]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("a", [0.5, 1.0, 2.0], ids=lambda a: f"a={a}")
def test_dgkf_scalar_reaches_the_closed_form_gamma(a, method):
    # gamma_opt = a + sqrt(a^2 + 2): derivation in _synthesis_problems.dgkf_scalar
    # (Zhou, Doyle & Glover 1996, Ch. 14; Doyle, Glover, Khargonekar & Francis 1989).
    P, gamma_opt, _ = dgkf_scalar(a)
    res = hinf(P, nmeas=1, ncon=1, method=method)
    assert res.stable
    assert gamma_opt * (1 - 1e-6) <= res.achieved_norm <= gamma_opt * 1.01


@pytest.mark.parametrize("method", METHODS)
def test_skogestad_postlethwaite_mixed_sensitivity(method):
    # S/KS example of Skogestad & Postlethwaite (1st ed., Example 2.11); gamma_min = 1.37 is an
    # unverified value quoted from memory (see _synthesis_problems.skogestad_plant), so the design
    # is also compared with an independent solver: control.mixsyn (augw + sb10ad) on the same weights.
    phys, Wp, gamma_book = skogestad_plant()
    gp = generalized_plant(phys, w=["r"], u=["u"], z=["e", "u:u"], y=["e"], weights={"e": Wp, "u:u": 1.0})
    assert gp.z == ["z:e", "u:u"] and gp.y == ["e"]
    res = hinf(gp, method=method)
    assert res.stable
    assert abs(res.achieved_norm / gamma_book - 1) < 0.01
    # mixsyn's sb10ad iterates gamma to sqrt(eps).  The Riccati design's level is within its bisection's
    # rel_tol 1e-3 of the optimum: 2e-3.  The LMI's optimum is an interior-point solution of a degenerate SDP,
    # accurate to about sqrt(1e-8) times the solution's scale relative to gamma (tens here: ~2e-3, Sturm
    # 2000), and its controller sits at the 1e-3 backoff above it: 1e-2.  A wrong weight or channel is O(1).
    bound = {"riccati": 2e-3, "lmi": 1e-2}[method]
    assert abs(res.achieved_norm / mixsyn_gamma() - 1) < bound


@pytest.fixture(scope="module", params=list(PROBLEMS), ids=list(PROBLEMS))
def designs(request):
    gp = PROBLEMS[request.param]()
    return request.param, gp, {m: hinf(gp, method=m) for m in METHODS}


@pytest.mark.slow
def test_riccati_and_lmi_agree(designs):
    _, _, res = designs
    a, b = res["riccati"].achieved_norm, res["lmi"].achieved_norm
    assert abs(a - b) <= 0.02 * min(a, b)


@pytest.mark.parametrize("method", METHODS)
def test_achieved_norm_equals_dense_grid_norm_and_loop_is_stable(designs, method):
    _, gp, res = designs
    r = res[method]
    assert r.stable and np.all(np.linalg.eigvals(r.closed_loop.A).real < 0)
    # Independent route: the physical (unscaled) plant closed with the physical
    # controller, evaluated on a plain dense grid (no refinement).
    A, B, C, D = lower_lft(gp.physical, r.controller, gp.nmeas, gp.ncon)
    w = np.concatenate([[0.0], np.geomspace(1e-2, 1e5, 20000)])
    H = control.ss(A, B, C, D)(1j * w)
    H = H.reshape(len(gp.z), len(gp.w), -1) if H.ndim == 3 else H.reshape(1, 1, -1)
    dense = np.max(np.linalg.norm(np.moveaxis(H, -1, 0), ord=2, axis=(1, 2)))
    assert abs(r.achieved_norm - dense) <= 0.005 * dense
    # And the grid-refined value stored with the result.
    assert abs(r.norm_details["grid"] - r.norm_details["hamiltonian"]) <= 1e-6 * r.achieved_norm


def test_claim_is_kept_but_never_reported_as_the_result(designs):
    _, _, res = designs
    for r in res.values():
        assert r.claimed_norm is not None
        # Each method certifies its gamma: the achieved norm does not exceed it.
        assert r.achieved_norm <= r.claimed_norm * (1 + 1e-5)


def test_scaling_does_not_change_the_answer():
    raw, phys = hydraulic_problem(True), hydraulic_problem(False)
    c = raw.condition_numbers()
    assert c["physical"] > 1e15 and c["scaled"] < 1e3  # docs/theory.md#numerics, item 1: ~1e17 raw
    a = hinf(raw, method="riccati", rel_tol=1e-4).achieved_norm
    b = hinf(phys, method="riccati", rel_tol=1e-4).achieved_norm
    assert abs(a - b) <= 2e-4 * b


def test_controller_signals_and_units():
    gp = bar_problem()
    r = hinf(gp, method="riccati")
    K = r.controller
    assert list(K.input_labels) == ["front_F", "rear_F"] and list(K.output_labels) == ["front_u", "rear_u"]
    assert list(r.closed_loop.input_labels) == gp.w and list(r.closed_loop.output_labels) == gp.z
    assert list(r.physical_generalized_plant.input_labels) == gp.w + gp.u
    # Closing the physical plant with the physical controller gives the stored closed loop.
    A, B, C, D = lower_lft(r.physical_generalized_plant, K, r.nmeas, r.ncon)
    w = np.geomspace(1.0, 3000.0, 50)
    H1 = control.ss(A, B, C, D)(1j * w)
    H2 = r.closed_loop(1j * w)
    # Equal up to the round-off of evaluating the worse-conditioned realization (the physical closed
    # loop's j w I - A has a condition number up to about 1e8 over this band).
    tol = np.maximum(ss_response_roundoff(A, w), ss_response_roundoff(r.closed_loop.A, w))
    err = np.max(np.abs(H1 - H2), axis=(0, 1))
    assert np.all(err <= tol * np.max(np.abs(H2))), np.max(err / (tol * np.max(np.abs(H2))))


def test_mismatch_between_claim_and_achieved_warns():
    P, _gamma_opt, _ = dgkf_scalar(1.0)
    r = hinf(P, 1, 1, method="riccati")
    Ks = r.generalized_plant.scale_controller(r.controller)
    with pytest.warns(NormMismatchWarning, match=r"the solver claims 2.2 but the closed loop achieves 2.73"):
        make_result(r.generalized_plant, Ks, norm="hinf", method="riccati", claimed=2.2, solve_time_s=0.0,
                    info={})
    with warnings.catch_warnings():
        warnings.simplefilter("error", NormMismatchWarning)
        make_result(r.generalized_plant, Ks, norm="hinf", method="riccati", claimed=r.achieved_norm * 1.005,
                    solve_time_s=0.0, info={})


def test_grid_norm_of_a_resonance():
    # |1/(s^2 + 2 zeta w s + w^2)| peaks at 1/(2 zeta sqrt(1 - zeta^2) w^2) (closed form).
    w0, z = 30.0, 0.01
    sys = control.ss(control.tf([1.0], [1.0, 2 * z * w0, w0**2]))
    g, f_pk = grid_hinf_norm(sys)
    assert g == pytest.approx(1 / (2 * z * np.sqrt(1 - z * z) * w0**2), rel=1e-9)
    # the peak's frequency is fixed only to sqrt(eps) = 1.5e-8 relative (the value is flat at a maximum): 1e-6
    assert f_pk * 2 * np.pi == pytest.approx(w0 * np.sqrt(1 - 2 * z * z), rel=1e-6)
