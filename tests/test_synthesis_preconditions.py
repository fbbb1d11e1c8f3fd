"""Synthesis preconditions: each violation is a clear PreconditionError (activemount.synthesis.preconditions)."""

from __future__ import annotations

import control
import numpy as np
import pytest
from _synthesis_problems import dgkf_scalar

from activemount.errors import PreconditionError
from activemount.synthesis import as_generalized_plant, check_preconditions, generalized_plant, h2, hinf, lqg
from activemount.synthesis.examples import mass_spring_damper


def _partitioned(A, B1, B2, C1, C2, D11, D12, D21, D22=None):
    D22 = np.zeros((C2.shape[0], B2.shape[1])) if D22 is None else D22
    return control.ss(A, np.hstack([B1, B2]), np.vstack([C1, C2]), np.block([[D11, D12], [D21, D22]]))


def _notch_problem(w0=10.0):
    """P12(s) = (s^2 + w0^2) / (s^2 + s + w0^2): zeros at +-j w0, all else regular."""
    A = np.array([[0.0, 1.0], [-w0**2, -1.0]])
    B1 = np.array([[1.0, 0.0], [0.0, 0.0]])
    B2 = np.array([[0.0], [1.0]])
    C1 = np.array([[0.0, -1.0]])
    C2 = np.array([[1.0, 0.0]])
    return _partitioned(A, B1, B2, C1, C2, np.zeros((1, 2)), np.array([[1.0]]), np.array([[0.0, 1.0]]))


def test_a_regular_problem_passes():
    P, _, _ = dgkf_scalar(1.0)
    diag = check_preconditions(as_generalized_plant(P, 1, 1), "h2")
    assert diag["D12_sv_min"] == pytest.approx(1.0) and diag["D21_sv_min"] == pytest.approx(1.0)


def test_not_stabilisable():
    # x1' = x1 (unstable) is not reached by u.
    A = np.diag([1.0, -1.0])
    P = _partitioned(A, np.eye(2), np.array([[0.0], [1.0]]), np.array([[1.0, 1.0], [0.0, 0.0]]),
                     np.array([[1.0, 1.0]]), np.zeros((2, 2)), np.array([[0.0], [1.0]]), np.array([[0.0, 1.0]]))
    with pytest.raises(PreconditionError, match=r"\(A, B2\) is not stabilisable: the mode at s = 1 .*cannot be "
                                                r"moved by the control inputs"):
        hinf(P, 1, 1, scaling="none")


def test_not_detectable():
    A = np.diag([1.0, -1.0])
    P = _partitioned(A, np.eye(2), np.array([[1.0], [1.0]]), np.array([[1.0, 1.0], [0.0, 0.0]]),
                     np.array([[0.0, 1.0]]), np.zeros((2, 2)), np.array([[0.0], [1.0]]), np.array([[0.0, 1.0]]))
    with pytest.raises(PreconditionError, match=r"\(C2, A\) is not detectable: the mode at s = 1 .*not seen by the "
                                                r"measurements"):
        h2(P, 1, 1, scaling="none")


def test_rigid_body_mode_without_actuation_is_named():
    # A free mass (no spring) with force actuator but measured velocity only: the
    # position integrator is not detectable.
    A = np.array([[0.0, 1.0], [0.0, -0.1]])
    P = _partitioned(A, np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[0.0], [1.0]]),
                     np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([[0.0, 1.0]]), np.zeros((2, 2)),
                     np.array([[0.0], [1.0]]), np.array([[0.0, 1.0]]))
    with pytest.raises(PreconditionError, match=r"not detectable: the mode at s = 0"):
        hinf(P, 1, 1, scaling="none")


def test_d12_rank_deficient_with_two_actuators():
    # Two actuators but only their sum is weighted: D12 = [1 1] has rank 1 < 2.
    A = np.array([[-1.0]])
    P = _partitioned(A, np.array([[1.0, 0.0]]), np.array([[1.0, 2.0]]), np.array([[1.0], [0.0]]),
                     np.array([[1.0]]), np.zeros((2, 2)), np.array([[0.0, 0.0], [1.0, 1.0]]), np.array([[0.0, 1.0]]))
    with pytest.raises(PreconditionError, match=r"D12 \(2x2\) must have full column rank 2 but has rank 1"):
        hinf(P, 1, 2, scaling="none")


def test_d21_rank_without_sensor_noise_names_the_fix():
    gp = generalized_plant(mass_spring_damper(), w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=["x"],
                           weights={"F_d": 100.0, "F_T": 1e-2, "u:F_a": 1e-2})
    with pytest.raises(PreconditionError, match=r"D21 \(1x1\) must have full row rank 1 but has rank 0.*"
                                                r"Add sensor noise on each measurement \(noise=\{'x'"):
        lqg(gp)


def test_imaginary_axis_zero_of_p12():
    with pytest.raises(PreconditionError, match=r"P12 = \[A - jwI, B2; C1, D12\] loses rank at s = 0 \+ 10j "
                                                r"\(1.592 Hz\)"):
        hinf(_notch_problem(10.0), 1, 1, scaling="none")


def test_imaginary_axis_zero_of_p21_by_duality():
    P = _notch_problem(10.0)
    Pt = control.ss(P.A.T, P.C.T, P.B.T, P.D.T)  # the dual problem: P12 zeros become P21 zeros
    with pytest.raises(PreconditionError, match=r"P21 = \[A - jwI, B1; C2, D21\] loses rank at s = 0 \+ 10j"):
        hinf(Pt, 1, 1, scaling="none")


def test_zero_at_the_origin_of_p12():
    # z = u - x with x' = -x + u: P12(s) = s / (s + 1) has a zero at s = 0.
    P = _partitioned(np.array([[-1.0]]), np.array([[1.0, 0.0]]), np.array([[1.0]]), np.array([[-1.0]]),
                     np.array([[1.0]]), np.zeros((1, 2)), np.array([[1.0]]), np.array([[0.0, 1.0]]))
    with pytest.raises(PreconditionError, match=r"P12 .* loses rank at s = 0: a zero on the imaginary axis"):
        hinf(P, 1, 1, scaling="none")


def test_lightly_damped_zero_is_not_flagged():
    # The same notch with 1 % damping in the numerator is a regular problem.
    w0, zeta = 10.0, 0.01
    A = np.array([[0.0, 1.0], [-w0**2, -1.0]])
    P = _partitioned(A, np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]),
                     np.array([[0.0, 2 * zeta * w0 - 1.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 2)),
                     np.array([[1.0]]), np.array([[0.0, 1.0]]))
    check_preconditions(as_generalized_plant(P, 1, 1, scaling="none"), "hinf")


def test_h2_needs_zero_d11_but_hinf_does_not():
    P, _, _ = dgkf_scalar(1.0)
    D = np.array(P.D)
    D[0, 0] = 0.5
    P = control.ss(P.A, P.B, P.C, D)
    with pytest.raises(PreconditionError, match=r"D11 is not zero .*infinite H2 norm"):
        h2(P, 1, 1)
    assert hinf(P, 1, 1, method="riccati").stable


def test_a_measured_reference_needs_no_noise_but_a_repeated_one_is_named():
    # Two degrees of freedom: the measured reference F_d is the exogenous input itself, so its row of D21
    # holds its own weight and A2 holds without sensor noise; measured twice, the rows are dependent.
    from activemount.synthesis.examples import mass_spring_damper

    G = mass_spring_damper()
    common = dict(w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], weights={"F_d": 100.0, "F_T": 1e-2, "u:F_a": 5e-3})
    gp = generalized_plant(G, y=["F_d", "x"], noise={"x": 1e-6}, **common)
    check_preconditions(gp, "h2")
    assert h2(gp, method="riccati").stable
    G2 = control.ss(G.A, G.B, np.vstack([G.C, np.zeros((1, G.nstates))]), np.vstack([G.D, [[1.0, 0.0]]]),
                    inputs=G.input_labels, outputs=list(G.output_labels) + ["F_d_copy"])
    gp2 = generalized_plant(G2, y=["F_d", "F_d_copy", "x"], noise={"x": 1e-6}, **common)
    with pytest.raises(PreconditionError, match=r"D21 \(3x2\) must have full row rank 3.*measured reference "
                                                r"\(F_d\).*its own sensor noise"):
        check_preconditions(gp2, "h2")
