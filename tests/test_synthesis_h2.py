"""H2 synthesis (Riccati, LMI) and LQG (activemount.synthesis.h2, lqg)."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from _synthesis_problems import dgkf_scalar

from activemount.synthesis import generalized_plant, h2, h2_norm, lqg
from activemount.synthesis.examples import mass_spring_damper, two_mount_bar
from activemount.synthesis.lmi import DEFAULT_BACKOFF

#: The LMI controller is reconstructed at the optimal level times (1 + DEFAULT_BACKOFF = 1e-3), and that level
#: is accurate to ~sqrt(Clarabel's 1e-8 gap) = 1e-4 on a degenerate SDP (Sturm 2000): 2e-3 above covers both.
RTOL_LMI = 2 * DEFAULT_BACKOFF
#: Riccati optima by one route (solve, closed-loop Gramian): the norm's round-off, ~eps cond of the Lyapunov solve.
RTOL_RICCATI = 1e-9


@pytest.mark.parametrize("method", ["riccati", "lmi"])
@pytest.mark.parametrize("a", [0.5, 1.0, 2.0], ids=lambda a: f"a={a}")
def test_dgkf_scalar_h2_optimum(a, method):
    # ||T||_2 = sqrt(X2 + X2^3), X2 = a + sqrt(a^2 + 1): _synthesis_problems.dgkf_scalar (DGKF 1989).
    P, _, h2_opt = dgkf_scalar(a)
    res = h2(P, 1, 1, method=method)
    rtol = RTOL_LMI if method == "lmi" else RTOL_RICCATI
    assert h2_opt * (1 - RTOL_RICCATI) <= res.achieved_norm <= h2_opt * (1 + rtol)


def _msd_lqg_problem():
    # Weights in physical terms: 1/(100 N) on the transmitted force, 1/(200 N) on
    # the actuator force, 100 N disturbance, 1 um position noise.
    return generalized_plant(mass_spring_damper(), w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=["x"],
                             weights={"F_d": 100.0, "F_T": 1e-2, "u:F_a": 5e-3}, noise={"x": 1e-6})


def _bar_lqg_problem():
    return generalized_plant(two_mount_bar(), w=["T", "F_d"], u=["front_u", "rear_u"],
                             z=["front_F", "rear_F", "u:front_u", "u:rear_u"], y=["front_d", "rear_d"],
                             weights={"T": 50.0, "F_d": 100.0, "front_F": 2e-3, "rear_F": 2e-3,
                                      "u:front_u": 1e-3, "u:rear_u": 1e-3},
                             noise={"front_d": 1e-6, "rear_d": 1e-6})


@pytest.mark.parametrize("make", [_msd_lqg_problem, _bar_lqg_problem], ids=["msd", "bar_two_active"])
def test_lqg_gains_equal_an_independent_scipy_riccati_solution(make):
    gp = make()
    res = lqg(gp)
    # Independent: scipy's ARE solver on the *physical* (unscaled) generalized plant.
    b = gp.blocks(scaled=False)
    A, B1, B2, C1, C2, D12, D21 = (b[k] for k in ("A", "B1", "B2", "C1", "C2", "D12", "D21"))
    Q, R, N = C1.T @ C1, D12.T @ D12, C1.T @ D12
    X = scipy.linalg.solve_continuous_are(A, B2, Q, R, s=N)
    F = np.linalg.solve(R, B2.T @ X + N.T)
    W, V, S = B1 @ B1.T, D21 @ D21.T, B1 @ D21.T
    Y = scipy.linalg.solve_continuous_are(A.T, C2.T, W, V, s=S)
    L = (Y @ C2.T + S) @ np.linalg.inv(V)
    # scipy solves the unscaled AREs: accurate to ~eps ||H|| / min|lambda(H)| of the Hamiltonian, <= 2e9 for the
    # filter (1 um noise: V = 1e-12), i.e. 4e-7; a wrong gain formula is O(1) off
    assert np.allclose(res.info["lqr_gain"], F, rtol=1e-6, atol=1e-9 * np.abs(F).max())
    assert np.allclose(res.info["kalman_gain"], L, rtol=1e-6, atol=1e-9 * np.abs(L).max())
    # The LQG cost from the Riccati solutions equals the achieved closed-loop H2 norm.
    J = np.sqrt(np.trace(B1.T @ X @ B1) + np.trace(R @ F @ Y @ F.T))
    assert res.achieved_norm == pytest.approx(J, rel=1e-6)
    assert list(res.controller.input_labels) == gp.y and list(res.controller.output_labels) == gp.u


@pytest.mark.parametrize("make", [_msd_lqg_problem, _bar_lqg_problem], ids=["msd", "bar_two_active"])
def test_lqg_is_the_h2_optimum(make):
    # DGKF 1989: the H2-optimal controller is the LQG controller for the same weights.
    gp = make()
    a, b = lqg(gp).achieved_norm, h2(gp, method="riccati").achieved_norm
    assert a == pytest.approx(b, rel=1e-7)


def test_h2_riccati_and_lmi_agree_on_the_msd():
    gp = _msd_lqg_problem()
    a, b = h2(gp, method="riccati").achieved_norm, h2(gp, method="lmi").achieved_norm
    assert a <= b * (1 + RTOL_RICCATI) and b <= a * (1 + RTOL_LMI)


def test_h2_norm_gramian_equals_the_frequency_integral():
    # ||G||_2^2 = (1/pi) * integral_0^inf ||G(jw)||_F^2 dw, integrated numerically.
    res = lqg(_msd_lqg_problem())
    cl = res.closed_loop

    def integrand(w):
        H = np.asarray(cl(1j * w)).reshape(cl.noutputs, cl.ninputs)
        return float(np.sum(np.abs(H) ** 2))

    # w = c tan(theta) maps [0, inf) onto [0, pi/2); breakpoints at the poles.
    c = float(np.median(np.abs(np.linalg.eigvals(cl.A))))
    brk = np.arctan(np.sort(np.abs(np.linalg.eigvals(cl.A))) / c)
    total = scipy.integrate.quad(lambda t: integrand(c * np.tan(t)) * c / np.cos(t) ** 2, 0.0, np.pi / 2,
                                 points=brk, limit=500, epsrel=1e-11, epsabs=0.0)[0]
    # quad asked for 1e-11 on ||G||^2; the Gramian is good to ~eps ||A|| / min|Re lambda| (1.5e3): 1e-9 covers both
    assert h2_norm(cl) == pytest.approx(np.sqrt(total / np.pi), rel=RTOL_RICCATI)
    _, det = h2_norm(cl, return_details=True)
    # two Lyapunov solves, each to ~eps ||A|| / min|Re lambda| = 3e-13: 1e-8 is far above, a wrong B or C is O(1)
    assert det["controllability"] == pytest.approx(det["observability"], rel=1e-8)


def test_h2_norm_of_an_unstable_or_biproper_system_is_infinite():
    assert h2_norm(control.ss([[1.0]], [[1.0]], [[1.0]], [[0.0]])) == np.inf
    assert h2_norm(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.5]])) == np.inf
