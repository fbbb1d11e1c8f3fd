"""The H-infinity LMI route: elimination form, central reconstruction and its fallback.

Two independent LMI formulations of the same problem must reach the same
optimum: the elimination (projection) form that ``hinf_lmi`` solves, and the
change-of-variables form with the controller variables as unknowns (solved
here directly in cvxpy).  Whichever reconstruction produces the controller,
its closed-loop norm must not exceed the level it claims, and that level is
within the backoff of the optimum.
"""

from __future__ import annotations

import control
import cvxpy as cp
import numpy as np
import pytest
from _synthesis_problems import PROBLEMS, dgkf_scalar

from activemount.synthesis import hinf, hinf_norm, lmi, lower_lft, run_bounded
from activemount.synthesis.synthesize import prepare

#: A controller reconstructed from an LMI solution meets its level up to the solution's feasibility residual
#: (Clarabel's default tolerances, 1e-8), and the closed-loop norm is measured to 1e-10 (ab13dd's tolerance):
#: 1e-6 leaves 100x.  The backoff it must stay within is 1e-3.
LEVEL_RTOL = 1e-6


def _change_of_variables_optimum(A, B, C, D, nmeas, ncon):
    alpha = lmi._frequency_scale(A)
    A, B, C = A / alpha, B / np.sqrt(alpha), C / np.sqrt(alpha)
    v, cons, _ = lmi._hinf_problem(A, B, C, D, nmeas, ncon)
    n = A.shape[0]
    coupling = lmi._sym(cp.bmat([[v["X"], np.eye(n)], [np.eye(n), v["Y"]]])) >> 0
    cp.Problem(cp.Minimize(v["g"]), cons + [coupling]).solve(solver="CLARABEL")
    return float(v["g"].value)


@pytest.mark.parametrize("name", ["msd_position", "hydraulic_raw_si", "bar_two_active_order2"])
def test_elimination_optimum_equals_change_of_variables_optimum(name):
    gp, P0, _ = prepare(PROBLEMS[name](), None, None, "hinf")
    out = lmi.hinf_lmi(P0, gp.nmeas, gp.ncon)
    # In a child process like every solve of the package: Clarabel's thread pool in this process would not
    # survive the forks of the later bounded calls.
    abcd = tuple(np.asarray(M, float) for M in (P0.A, P0.B, P0.C, P0.D))
    ref = run_bounded(_change_of_variables_optimum, abcd + (gp.nmeas, gp.ncon), timeout_s=120)
    assert out["lmi_form"] == "elimination"
    # Both forms are interior-point solves of degenerate SDPs (near the optimum X and Y grow without bound),
    # whose objective converges only like a fractional power of Clarabel's 1e-8 gap (eps^(2^-d) for
    # singularity degree d, Sturm 2000: 1e-4 for d = 1, 1e-2 for d = 2), and the solver's path differs
    # between its releases.  The package's contract is the backoff: the optimal level within it of the true
    # optimum, so the reconstruction level is at most twice the backoff above the optimum.  (A strictness
    # margin on the level solve, the bug this catches, put it 1.6e-3 above.)
    assert abs(out["gamma_optimal"] / ref - 1) <= lmi.DEFAULT_BACKOFF, (out["gamma_optimal"], ref)
    assert out["gamma"] == pytest.approx(out["gamma_optimal"] * (1 + lmi.DEFAULT_BACKOFF), rel=1e-12)


@pytest.mark.parametrize("a", [0.5, 2.0])
def test_scalar_dgkf_optimum_in_the_elimination_form(a):
    # gamma_opt = a + sqrt(a^2 + 2) (Doyle, Glover, Khargonekar & Francis 1989; _synthesis_problems).
    P, gamma_opt, _ = dgkf_scalar(a)
    res = hinf(P, nmeas=1, ncon=1, method="lmi")
    assert res.info["gamma_optimal"] == pytest.approx(gamma_opt, rel=1e-5)
    assert gamma_opt * (1 - LEVEL_RTOL) <= res.achieved_norm <= res.claimed_norm * (1 + LEVEL_RTOL)


@pytest.mark.slow
@pytest.mark.parametrize("fallback", [False, True], ids=["central", "change-of-variables"])
def test_reconstruction_meets_its_level(monkeypatch, fallback):
    if fallback:  # no central attempt: the change-of-variables LMI reconstructs the controller
        monkeypatch.setattr(lmi, "_CENTRAL_ATTEMPTS", ())
    gp = PROBLEMS["bar_two_active_order2"]()
    res = hinf(gp, method="lmi")
    expected = "change of variables" if fallback else "central"
    assert res.info["reconstruction"].startswith(expected)
    assert res.stable
    assert res.achieved_norm <= res.claimed_norm * (1 + LEVEL_RTOL)
    # no controller beats the optimum, which the interior point finds to ~sqrt(1e-8) = 1e-4 (degenerate SDP)
    assert res.achieved_norm >= res.info["gamma_optimal"] * (1 - 1e-4)


def test_level_set_by_a_resonance_no_input_reaches_is_degenerate():
    # z1 = x1 of a resonator driven by w alone (u does not enter it), z2 = u: every controller leaves
    # z1 as it is, so the optimum is the resonator's peak, 1 / (2 zeta wn^2 sqrt(1 - zeta^2)) at
    # wn sqrt(1 - 2 zeta^2) (a closed form), and the level does not determine the controller.
    wn, zeta = 2 * np.pi * 7.0, 0.05
    A = np.array([[0.0, 1.0], [-wn**2, -2 * zeta * wn]])
    B = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])  # inputs w1, w2 (sensor noise), u
    C = np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 0.0]])  # outputs z1, z2 = u, y = x1 + w2
    D = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1e-3], [0.0, 1e-6, 0.0]])
    P = control.ss(A, B, C, D)
    peak = 1 / (2 * zeta * wn**2 * np.sqrt(1 - zeta**2))
    out = lmi.level_degeneracy(P, 1, 1, peak)
    assert out["degenerate_level"] and out["level_bound_side"] == "control"
    # The bound's peak is refined by bounded Brent: at a maximum the value's error is second order in the
    # frequency's (Brent's limit there, sqrt(eps) relative, squared: eps), plus the pointwise bound's round-off
    # (eps times the resonator's Q = 10): 1e-9.  The peak's frequency is fixed only to sqrt(eps) = 1.5e-8 (the
    # value is flat there): 1e-6.  A missing 2 pi or the undamped wn (0.25 % off) fails both.
    assert out["level_bound"] == pytest.approx(peak, rel=1e-9)
    assert out["level_bound_hz"] == pytest.approx(wn * np.sqrt(1 - 2 * zeta**2) / (2 * np.pi), rel=1e-6)
    # Above the bound by more than the tolerance: the controller would shape the peak.
    assert not lmi.level_degeneracy(P, 1, 1, 1.01 * peak)["degenerate_level"]


@pytest.mark.parametrize("a", [0.5, 2.0])
def test_dgkf_optimum_is_not_degenerate(a):
    # The scalar DGKF problem's optimum a + sqrt(a^2 + 2) is set by the coupling of the two Riccati
    # solutions, not by a frequency out of the input's reach.
    P, gamma_opt, _ = dgkf_scalar(a)
    out = lmi.level_degeneracy(P, 1, 1, gamma_opt)
    assert not out["degenerate_level"]
    assert out["level_bound"] < gamma_opt * (1 - lmi.DEGENERACY_RTOL)


@pytest.mark.parametrize("a", [0.5, 2.0])
def test_cvxpy_route_reaches_the_scalar_dgkf_optimum(a):
    # Another solver name sends the same cone programs through cvxpy (here SCS): the closed-form optimum
    # a + sqrt(a^2 + 2) again, and a controller that meets its level on the closed loop.
    P, gamma_opt, _ = dgkf_scalar(a)
    out = lmi.hinf_lmi(P, 1, 1, solver="SCS")
    assert out["solver"] == "SCS"
    assert out["gamma_optimal"] == pytest.approx(gamma_opt, rel=1e-5)
    K = control.ss(out["Ak"], out["Bk"], out["Ck"], out["Dk"])
    cl = control.ss(*lower_lft(P, K, 1, 1))
    assert np.all(np.linalg.eigvals(cl.A).real < 0)
    assert hinf_norm(cl) <= out["gamma"] * (1 + LEVEL_RTOL)  # SCS is run at eps 1e-8 too
