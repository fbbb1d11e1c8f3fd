"""LMI synthesis in cvxpy: output-feedback H-infinity and H2 with controller reconstruction.

Change of variables of Scherer, Gahinet & Chilali (1997), "Multiobjective
output-feedback control via LMI optimization", IEEE TAC 42(7):896-911; the
H-infinity existence conditions are those of Gahinet & Apkarian (1994), "A linear
matrix inequality approach to H-infinity control", Int. J. Robust Nonlinear
Control 4:421-448).
With symmetric ``X, Y`` and ``Ah, Bh, Ch, Dh`` the closed-loop conditions are
affine; the controller (``D22 = 0``) is recovered from ``M N^T = I - X Y``::

    Dk = Dh
    Ck = (Ch - Dk C2 X) M^-T
    Bk = N^-1 (Bh - Y B2 Dk)
    Ak = N^-1 (Ah - N Bk C2 X - Y B2 Ck M^T - Y (A + B2 Dk C2) X) M^-T

Near the optimum ``I - X Y`` becomes singular (the LMI counterpart of the
coupling condition ``rho(X Y) = gamma^2``), so the controller is reconstructed
from a second solve at a slightly relaxed level (``backoff``) that maximizes
``t`` in ``[[X, t I], [t I, Y]] >= 0`` with ``X, Y`` bounded: this keeps
``M`` and ``N`` well conditioned.  Before that, the state coordinates are
rebalanced from a first solve so that ``diag(X)`` and ``diag(Y)`` match
(``T = (diag X / diag Y)^(1/4)``): on a mass on Mount D with raw SI fluid
states, balanced by ``tb01id`` only, the optimum came out 0.6 % high without
this step and to 1e-6 of the physically scaled problem with it.  Time is
also rescaled, ``s -> alpha s`` with ``alpha`` the geometric mean of the
extreme plant pole magnitudes (the H-infinity norm is invariant, the H2 norm
scales by ``sqrt(alpha)``): on a 12-state two-mount problem with weights from
20 to 400 Hz Clarabel returned "optimal_inaccurate" 4 % above the Riccati
value in 2.2 s without it, and the optimum in 0.4 s with it.  Each solve runs in a bounded child process
(:func:`activemount.synthesis.riccati.run_bounded`) with Clarabel's own time
limit as a second guard.  Default solver Clarabel (docs/theory.md#numerics, item 4: 0.6 s on the
15-state powertrain problem; SCS 7 s and less accurate).
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..errors import SolverError, SolverTimeoutError
from ..validation import check
from .riccati import DEFAULT_TIMEOUT_S, run_bounded

__all__ = ["hinf_lmi", "h2_lmi", "DEFAULT_SOLVER", "DEFAULT_BACKOFF"]

#: cvxpy solver used unless told otherwise.
DEFAULT_SOLVER = "CLARABEL"
#: Relative relaxation of the optimal level for the reconstruction solve.
DEFAULT_BACKOFF = 1e-3
#: Strictness margin of the LMIs, relative to the data's scale.
_EPS = 1e-10


def _split(A, B, C, D, nmeas, ncon):
    nw, nz = B.shape[1] - ncon, C.shape[0] - nmeas
    return (B[:, :nw], B[:, nw:], C[:nz], C[nz:], D[:nz, :nw], D[:nz, nw:], D[nz:, :nw])


def _sym(M):
    return 0.5 * (M + M.T)


def _solve(prob, solver, time_limit):
    import cvxpy as cp

    opts = {}
    if solver == "CLARABEL":
        opts = dict(time_limit=float(time_limit))
    elif solver == "SCS":
        opts = dict(time_limit_secs=float(time_limit), eps=1e-8)
    try:
        with warnings.catch_warnings():
            # "Solution may be inaccurate" is recorded as the status; the
            # result is verified from the closed loop anyway.
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=solver, **opts)
    except cp.error.SolverError as exc:
        raise SolverError(f"cvxpy/{solver} failed: {exc}") from None
    status = prob.status
    if status in ("user_limit",) or "limit" in str(status):
        raise SolverTimeoutError(f"cvxpy/{solver} stopped at its time limit of {time_limit:g} s")
    if status not in ("optimal", "optimal_inaccurate"):
        raise SolverError(f"cvxpy/{solver} returned status '{status}' (LMI infeasible or numerically "
                          "ill-posed; check the preconditions and the scaling)")
    return status


def _reconstruct(A, B2, C2, X, Y, Ah, Bh, Ch, Dh):
    n = A.shape[0]
    U, s, Vt = np.linalg.svd(np.eye(n) - X @ Y)
    sq = np.sqrt(s)
    M = U * sq[None, :]
    N = Vt.T * sq[None, :]
    Minv_T = np.linalg.inv(M).T
    Ninv = np.linalg.inv(N)
    Dk = Dh
    Ck = (Ch - Dk @ C2 @ X) @ Minv_T
    Bk = Ninv @ (Bh - Y @ B2 @ Dk)
    Ak = Ninv @ (Ah - N @ Bk @ C2 @ X - Y @ B2 @ Ck @ M.T - Y @ (A + B2 @ Dk @ C2) @ X) @ Minv_T
    return Ak, Bk, Ck, Dk, float(np.linalg.cond(np.eye(n) - X @ Y))


def _hinf_problem(A, B, C, D, nmeas, ncon):
    """cvxpy variables and the bounded-real LMI of the closed loop (change of variables)."""
    import cvxpy as cp

    B1, B2, C1, C2, D11, D12, D21 = _split(A, B, C, D, nmeas, ncon)
    n, nw, nz = A.shape[0], B1.shape[1], C1.shape[0]
    v = dict(X=cp.Variable((n, n), symmetric=True), Y=cp.Variable((n, n), symmetric=True),
             Ah=cp.Variable((n, n)), Bh=cp.Variable((n, nmeas)), Ch=cp.Variable((ncon, n)),
             Dh=cp.Variable((ncon, nmeas)), g=cp.Variable())
    X, Y, Ah, Bh, Ch, Dh, g = (v[k] for k in ("X", "Y", "Ah", "Bh", "Ch", "Dh", "g"))
    M11 = A @ X + X @ A.T + B2 @ Ch + Ch.T @ B2.T
    M21 = Ah + (A + B2 @ Dh @ C2).T
    M22 = A.T @ Y + Y @ A + Bh @ C2 + C2.T @ Bh.T
    M31 = (B1 + B2 @ Dh @ D21).T
    M32 = (Y @ B1 + Bh @ D21).T
    M41 = C1 @ X + D12 @ Ch
    M42 = C1 + D12 @ Dh @ C2
    M43 = D11 + D12 @ Dh @ D21
    big = cp.bmat([
        [M11, M21.T, M31.T, M41.T],
        [M21, M22, M32.T, M42.T],
        [M31, M32, -g * np.eye(nw), M43.T],
        [M41, M42, M43, -g * np.eye(nz)],
    ])
    eps = _EPS * max(1.0, np.linalg.norm(A, 2))
    cons = [_sym(big) << -eps * np.eye(2 * n + nw + nz)]
    return v, cons, (B2, C2)


def _xy_balance(X, Y):
    """Diagonal state scaling ``T`` that makes ``diag(T^-1 X T^-1) = diag(T Y T)``."""
    dx, dy = np.abs(np.diag(X)), np.abs(np.diag(Y))
    ok = (dx > 0) & (dy > 0)
    t = np.ones_like(dx)
    t[ok] = (dx[ok] / dy[ok]) ** 0.25
    return 2.0 ** np.round(np.log2(t))


def _h2_problem(A, B, C, D, nmeas, ncon):
    """cvxpy variables and the H2 LMIs (strictly proper controller, ``Dk = 0``)."""
    import cvxpy as cp

    B1, B2, C1, C2, _D11, D12, D21 = _split(A, B, C, D, nmeas, ncon)
    n, nw, nz = A.shape[0], B1.shape[1], C1.shape[0]
    v = dict(X=cp.Variable((n, n), symmetric=True), Y=cp.Variable((n, n), symmetric=True),
             Ah=cp.Variable((n, n)), Bh=cp.Variable((n, nmeas)), Ch=cp.Variable((ncon, n)),
             Q=cp.Variable((nz, nz), symmetric=True))
    X, Y, Ah, Bh, Ch, Q = (v[k] for k in ("X", "Y", "Ah", "Bh", "Ch", "Q"))
    I_n = np.eye(n)
    M11 = A @ X + X @ A.T + B2 @ Ch + Ch.T @ B2.T
    M21 = Ah + A.T
    M22 = A.T @ Y + Y @ A + Bh @ C2 + C2.T @ Bh.T
    L1 = cp.bmat([
        [M11, M21.T, B1],
        [M21, M22, Y @ B1 + Bh @ D21],
        [B1.T, (Y @ B1 + Bh @ D21).T, -np.eye(nw)],
    ])
    CX = C1 @ X + D12 @ Ch
    L2 = cp.bmat([[X, I_n, CX.T], [I_n, Y, C1.T], [CX, C1, Q]])
    eps = _EPS * max(1.0, np.linalg.norm(A, 2))
    cons = [_sym(L1) << -eps * np.eye(2 * n + nw), _sym(L2) >> eps * np.eye(2 * n + nz)]
    return v, cons, (B2, C2)


def _lmi_worker(objective, A, B, C, D, nmeas, ncon, solver, backoff, time_limit):
    """Level-one solve, balanced re-solve, then the reconstruction solve (module docstring).

    ``objective`` ``"hinf"`` minimises ``g`` (the H-infinity level), ``"h2"``
    minimises ``trace Q`` (the squared H2 bound); norms are returned as norms.
    """
    import cvxpy as cp

    hinf = objective == "hinf"
    problem = _hinf_problem if hinf else _h2_problem
    n = A.shape[0]
    I_n = np.eye(n)
    t0 = time.perf_counter()

    def remaining():
        return max(time_limit - (time.perf_counter() - t0), 1.0)

    def norm(cost):
        return cost if hinf else float(np.sqrt(max(cost, 0.0)))

    def level_one(A, B, C):
        v, cons, _ = problem(A, B, C, D, nmeas, ncon)
        if hinf:  # the H2 LMIs contain [[X, I], [I, Y]] > 0 already
            cost = v["g"]
            cons = cons + [_sym(cp.bmat([[v["X"], I_n], [I_n, v["Y"]]])) >> 0]
        else:
            cost = cp.trace(v["Q"])
        status = _solve(cp.Problem(cp.Minimize(cost), cons), solver, remaining())
        return v, float(cost.value), status

    # The SDP's accuracy depends on the state coordinates: balance X against Y
    # (one extra solve) so that neither spans many more decades than the other.
    v, c0, _ = level_one(A, B, C)
    T = _xy_balance(v["X"].value, v["Y"].value)
    A, B, C = A * (1 / T)[:, None] * T[None, :], B / T[:, None], C * T[None, :]
    v, c_opt, status1 = level_one(A, B, C)
    X1, Y1 = v["X"].value, v["Y"].value
    # Reconstruction solve: relaxed level, I - XY kept away from singular.
    rho = 10.0 * max(np.linalg.eigvalsh(X1)[-1], np.linalg.eigvalsh(Y1)[-1], 1.0)
    v2, cons, (B2, C2) = problem(A, B, C, D, nmeas, ncon)
    level = v2["g"] == c_opt * (1.0 + backoff) if hinf else cp.trace(v2["Q"]) <= c_opt * (1.0 + backoff) ** 2
    t = cp.Variable()
    XYt = cp.bmat([[v2["X"], t * I_n], [t * I_n, v2["Y"]]])
    prob2 = cp.Problem(cp.Maximize(t), cons + [level, _sym(XYt) >> 0, t >= 1.0,
                                               v2["X"] << rho * I_n, v2["Y"] << rho * I_n])
    try:
        status2 = _solve(prob2, solver, remaining())
        sol, tv = v2, float(t.value)
        # H-infinity: the level is fixed, so the claim is that level exactly.
        claim = c_opt * (1.0 + backoff) if hinf else norm(float(np.trace(v2["Q"].value)))
    except SolverError:
        # Fall back to the optimal-level solution (a valid, if ill-conditioned, certificate).
        status2, sol, tv = "skipped (fallback to the optimal-level solution)", v, 1.0
        claim = norm(c_opt)
    Dh = sol["Dh"].value if hinf else np.zeros((ncon, nmeas))  # H2: strictly proper controller
    Ak, Bk, Ck, Dk, cond = _reconstruct(A, B2, C2, *(sol[k].value for k in ("X", "Y", "Ah", "Bh", "Ch")), Dh)
    # Controller states are in the balanced coordinates; its input/output map is unchanged.
    return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, gamma=claim, gamma_optimal=norm(c_opt), status=status1,
                status_reconstruction=status2, coupling_t=tv, cond_I_minus_XY=cond,
                gamma_optimal_unbalanced=norm(c0))


def _frequency_scale(A):
    """Frequency unit (rad/s, a power of two): the geometric mean of the extreme |poles|."""
    if A.size == 0:
        return 1.0
    lam = np.abs(np.linalg.eigvals(A))
    lam = lam[lam > 1e-12 * max(lam.max(), 1e-300)]
    if lam.size == 0:
        return 1.0
    return float(2.0 ** np.round(np.log2(np.sqrt(lam.min() * lam.max()))))


def _run(objective, P, nmeas, ncon, solver, backoff, timeout_s, what):
    import cvxpy as cp

    solver = str(solver).upper()
    if solver not in cp.installed_solvers():
        raise SolverError(f"{what}: cvxpy solver '{solver}' is not installed "
                          f"(installed: {', '.join(cp.installed_solvers())})")
    backoff = check("backoff", backoff, shape=(), nonnegative=True, upper=0.5, where=what)
    timeout_s = check("timeout_s", timeout_s, shape=(), positive=True, where=what)
    A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    alpha = _frequency_scale(A)
    t0 = time.perf_counter()
    # The solver's own limit fires first; the process bound catches a hang in compilation.
    out = run_bounded(_lmi_worker, (objective, A / alpha, B / np.sqrt(alpha), C / np.sqrt(alpha), D, nmeas, ncon,
                                     solver, backoff, 0.9 * timeout_s),
                      timeout_s=timeout_s, routine=f"{what} (cvxpy/{solver})")
    out["solve_time_s"] = time.perf_counter() - t0
    # K(s) = K~(s / alpha) for the plant G~(s) = G(alpha s).
    r = np.sqrt(alpha)
    out["Ak"], out["Bk"], out["Ck"] = alpha * out["Ak"], r * out["Bk"], r * out["Ck"]
    if objective == "h2":  # ||G||_2 = sqrt(alpha) ||G~||_2; the H-inf norm is invariant
        for key in ("gamma", "gamma_optimal", "gamma_optimal_unbalanced"):
            out[key] = r * out[key]
    out["frequency_scale_rad_s"] = alpha
    out["solver"] = solver
    return out


def hinf_lmi(P, nmeas, ncon, *, solver=DEFAULT_SOLVER, backoff=DEFAULT_BACKOFF, timeout_s=DEFAULT_TIMEOUT_S):
    """Output-feedback H-infinity controller by LMI (Scherer, Gahinet and Chilali 1997 change of variables).

    ``P`` (``control.StateSpace`` ``[w, u] -> [z, y]``) must have ``D22 = 0``
    and satisfy the preconditions; :func:`activemount.synthesis.hinf` ensures both.

    Parameters
    ----------
    P : control.StateSpace
        Partitioned plant ``[w, u] -> [z, y]`` (python-control convention:
        the last ``ncon`` inputs are controls, the last ``nmeas`` outputs measurements).
    nmeas : int
        Number of measurements ``y``.
    ncon : int
        Number of control inputs ``u``.
    solver : str
        cvxpy solver name (default Clarabel).
    backoff : float
        Relative relaxation of the optimal level for the reconstruction solve
        (keeps ``I - X Y`` well conditioned).
    timeout_s : float
        Bound of each solve, s (a bounded child process).

    Returns
    -------
    dict
        ``Ak, Bk, Ck, Dk`` (``u = K y``), ``gamma`` (the level certified for
        this controller, the solver's claim), ``gamma_optimal`` (the LMI
        optimum), solver status and conditioning diagnostics.

    Raises
    ------
    SolverError
        When the solver fails, is not installed or reports an infeasible LMI.
    SolverTimeoutError
        When a solve exceeds ``timeout_s``.
    """
    return _run("hinf", P, nmeas, ncon, solver, backoff, timeout_s, "H-infinity LMI")


def h2_lmi(P, nmeas, ncon, *, solver=DEFAULT_SOLVER, backoff=DEFAULT_BACKOFF, timeout_s=DEFAULT_TIMEOUT_S):
    """Output-feedback H2 controller by LMI (strictly proper, Scherer et al. 1997).

    Requires ``D11 = 0`` and ``D22 = 0``.

    Parameters
    ----------
    P : control.StateSpace
        Partitioned plant ``[w, u] -> [z, y]`` (python-control convention:
        the last ``ncon`` inputs are controls, the last ``nmeas`` outputs measurements).
    nmeas : int
        Number of measurements ``y``.
    ncon : int
        Number of control inputs ``u``.
    solver : str
        cvxpy solver name (default Clarabel).
    backoff : float
        Relative relaxation of the optimal level for the reconstruction solve
        (keeps ``I - X Y`` well conditioned).
    timeout_s : float
        Bound of each solve, s (a bounded child process).

    Returns
    -------
    dict
        As :func:`hinf_lmi`, ``gamma`` being the certified H2 bound
        ``sqrt(trace Q)`` of the controller and ``gamma_optimal`` the LMI optimum.

    Raises
    ------
    SolverError
        When the solver fails, is not installed or reports an infeasible LMI.
    SolverTimeoutError
        When a solve exceeds ``timeout_s``.
    """
    return _run("h2", P, nmeas, ncon, solver, backoff, timeout_s, "H2 LMI")
