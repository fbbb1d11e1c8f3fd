"""LQG: LQR state feedback plus a Kalman filter, as one controller with named signals.

The weights are those of the generalized plant, in physical terms: ``z``
holds the weighted transmitted forces (or motions) and the weighted actuator
commands, ``w`` the weighted torque and the sensor noises.  With
``z = C1 x + D12 u`` and ``w`` unit-intensity white noise the LQG cost is
``E[z^T z]``, i.e.::

    Q = C1^T C1,  R = D12^T D12,  N = C1^T D12          (regulator)
    W = B1 B1^T,  V = D21 D21^T,  S = B1 D21^T          (filter, x' = A x + B1 w)

and the LQG controller is the H2-optimal controller of the same plant
(Doyle, Glover, Khargonekar & Francis 1989, the H2 theorem): its closed-loop
H2 norm is ``sqrt(trace(B1^T X B1) + trace(R F Y F^T))``, with ``X``, ``Y``
the regulator and filter Riccati solutions and ``F`` the regulator gain.
That value is the solver's claim; the achieved norm is computed from the
closed loop as for every design.

Both Riccati equations are solved by ``control.lqr`` (slycot when present;
the filter by duality, since ``control.lqe`` has no cross-covariance) in
bounded child processes.
"""

from __future__ import annotations

import time

import numpy as np

from .plant import _ss
from .result import make_result
from .riccati import DEFAULT_TIMEOUT_S, check_timeout, lqr_bounded
from .synthesize import prepare

__all__ = ["lqg"]


def lqg(P, nmeas=None, ncon=None, *, timeout_s=DEFAULT_TIMEOUT_S, scaling="auto", name="", band_hz=None):
    """LQG controller of a generalized plant.

    Parameters
    ----------
    P : GeneralizedPlant or control.StateSpace
        Problem ``[w, u] -> [z, y]``; the weights define ``Q, R, N, W, V, S``
        (module docstring).
    nmeas, ncon : int, optional
        Required with a plain ``StateSpace``.
    timeout_s : float
        Bound of each Riccati solve (s).
    scaling : {"auto", "none"}
        Numerical scaling of a plain ``StateSpace``.
    name : str
    band_hz : (float, float), optional

    Returns
    -------
    DesignResult
        ``norm = "lqg"``, ``method = "riccati"``; ``achieved_norm`` is the
        closed-loop H2 norm.  ``info`` holds ``lqr_gain`` (``u = -F x``) and
        ``kalman_gain`` ``L`` in the states and units of the physical
        generalized plant, and the closed-loop regulator and filter poles.
    """
    timeout_s = check_timeout(timeout_s, where="lqg")
    gp, _P0, D22 = prepare(P, nmeas, ncon, "lqg", scaling)
    b = gp.blocks(scaled=True)
    A, B1, B2, C1, C2 = b["A"], b["B1"], b["B2"], b["C1"], b["C2"]
    D12, D21 = b["D12"], b["D21"]
    Q, R, N = C1.T @ C1, D12.T @ D12, C1.T @ D12
    W, V, S = B1 @ B1.T, D21 @ D21.T, B1 @ D21.T
    t0 = time.perf_counter()
    F, X, E_reg = lqr_bounded(A, B2, Q, R, N, timeout_s=timeout_s)
    # Filter by duality (control.lqe has no cross-covariance): the regulator
    # problem of (A^T, C2^T) with weights W, V, S gives L^T and the error covariance Y.
    Lt, Y, E_est = lqr_bounded(A.T, C2.T, W, V, S, timeout_s=timeout_s)
    L = np.atleast_2d(Lt).T
    elapsed = time.perf_counter() - t0
    F = np.atleast_2d(F)
    # x_hat' = A x_hat + B2 u + L (y - C2 x_hat - D22 u),  u = -F x_hat.
    Ak = A - B2 @ F - L @ C2 + L @ D22 @ F
    Ks = _ss(Ak, L, -F, np.zeros((gp.ncon, gp.nmeas)), gp.y, gp.u)
    claimed = float(np.sqrt(max(np.trace(B1.T @ X @ B1) + np.trace(R @ F @ Y @ F.T), 0.0)))
    d = gp.state_scale
    info = dict(
        routine="control.lqr (regulator and, by duality, filter)",
        lqr_gain=np.diag(gp.u_scale) @ F / d[None, :],
        kalman_gain=d[:, None] * L / gp.y_scale[None, :],
        regulator_poles=np.asarray(E_reg), estimator_poles=np.asarray(E_est),
        riccati_solve_time_s=elapsed,
    )
    return make_result(gp, Ks, norm="lqg", method="riccati", claimed=claimed, solve_time_s=elapsed,
                       info=info, name=name, band_hz=band_hz)
