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

H-infinity (:func:`hinf_lmi`), in three steps:

1. The optimal level from the *elimination (projection) form* of Gahinet &
   Apkarian (1994): the controller variables are projected out, leaving two
   LMIs in ``X`` (``R``) and ``Y`` (``S``) alone (on the null spaces of
   ``[B2^T, D12^T]`` and ``[C2, D21]``) and the coupling ``[[X, I], [I, Y]]
   >= 0``; ``n(n+1)`` unknowns and blocks of size ``n + nz - ncon + nw``
   instead of ``2n + nw + nz`` (Boyd, El Ghaoui, Feron & Balakrishnan 1994,
   the elimination lemma).  Its level is the LMI optimum, reported as
   ``gamma_optimal``; nothing of this solve is thrown away.
   It is solved in balanced coordinates, balanced *first* (no solve is
   repeated): the two projected LMIs without the coupling (the
   state-feedback and the filtering certificate, a tenth of the cost of the
   coupled solve: no ``2n x 2n`` block) give ``X, Y`` whose diagonals fix
   a diagonal state scaling ``T = (diag X / diag Y)^(1/4)`` (powers of 2).
   Measured on the two-mount bar: optimum 0.357514 unbalanced, 0.357367
   balanced so (the change-of-variables form: 0.357367); on the shipped
   powertrain problem 12 iterations instead of 18.
2. The ``X, Y`` of step 1 rebalance the coordinates once more for the
   reconstruction.
3. One reconstruction solve at the relaxed level ``gamma_optimal (1 +
   backoff)``, again in the elimination form, maximising ``t`` in ``[[X, t
   I], [t I, Y]] >= 0`` with ``X, Y`` bounded and the projected LMIs held
   with a margin, so that ``I - X Y`` stays away from singular (near the
   optimum it becomes singular: the LMI counterpart of ``rho(X Y) =
   gamma^2``).  For those fixed ``X, Y`` the change-of-variables LMI is
   affine in ``[[Ah, Bh], [Ch, Dh]]`` with constant outer factors, and its
   central solution (Iwasaki & Skelton 1994, "All controllers for the general
   H-infinity control problem: LMI existence conditions and state space
   formulas", Automatica 30(8):1307-1317) gives the controller variables in
   closed form.  The controller is accepted when its closed loop is stable
   with a norm at most the level (``ab13dd``); otherwise the
   change-of-variables LMI itself is solved at the level (the full form, with
   the controller variables as unknowns).

Warm starts: Clarabel has none (cvxpy's ``warm_start`` does not reach it);
what carries over from step 1 is the level (no gamma search), the balancing
and the bounds on ``X, Y``.  The claim (``gamma``) is the level of step 3;
the package reports the norm computed from the closed loop
(:mod:`activemount.synthesis.result`).

H2 (:func:`h2_lmi`) keeps the change-of-variables LMIs: a first solve, a
balanced re-solve and the reconstruction solve.

Time is rescaled, ``s -> alpha s`` with ``alpha`` the geometric mean of the
extreme plant pole magnitudes (the H-infinity norm is invariant, the H2 norm
scales by ``sqrt(alpha)``): on a 12-state two-mount problem with weights from
20 to 400 Hz Clarabel returned "optimal_inaccurate" 4 % above the Riccati
value in 2.2 s without it, and the optimum in 0.4 s with it.  Each solve runs in a bounded child process
(:func:`activemount.synthesis.riccati.run_bounded`) with Clarabel's own time
limit as a second guard.  Default solver Clarabel (SCS was slower and less
accurate on the powertrain problem; docs/theory.md#numerics).
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..errors import SolverError, SolverTimeoutError
from ..validation import check
from .riccati import DEFAULT_TIMEOUT_S, check_timeout, remaining_time, run_bounded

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


def _h2_worker(A, B, C, D, nmeas, ncon, solver, backoff, time_limit):
    """H2 LMI: level-one solve, balanced re-solve, then the reconstruction solve (module docstring).

    Minimises ``trace Q`` (the squared H2 bound); norms are returned as norms.
    """
    import cvxpy as cp

    n = A.shape[0]
    I_n = np.eye(n)
    t0 = time.perf_counter()

    def remaining():
        return max(time_limit - (time.perf_counter() - t0), 1.0)

    def norm(cost):
        return float(np.sqrt(max(cost, 0.0)))

    def level_one(A, B, C):
        v, cons, _ = _h2_problem(A, B, C, D, nmeas, ncon)  # its LMIs contain [[X, I], [I, Y]] > 0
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
    v2, cons, (B2, C2) = _h2_problem(A, B, C, D, nmeas, ncon)
    level = cp.trace(v2["Q"]) <= c_opt * (1.0 + backoff) ** 2
    t = cp.Variable()
    XYt = cp.bmat([[v2["X"], t * I_n], [t * I_n, v2["Y"]]])
    prob2 = cp.Problem(cp.Maximize(t), cons + [level, _sym(XYt) >> 0, t >= 1.0,
                                               v2["X"] << rho * I_n, v2["Y"] << rho * I_n])
    try:
        status2 = _solve(prob2, solver, remaining())
        sol, tv = v2, float(t.value)
        claim = norm(float(np.trace(v2["Q"].value)))
    except SolverError:
        # Fall back to the optimal-level solution (a valid, if ill-conditioned, certificate).
        status2, sol, tv = "skipped (fallback to the optimal-level solution)", v, 1.0
        claim = norm(c_opt)
    Dh = np.zeros((ncon, nmeas))  # strictly proper controller
    Ak, Bk, Ck, Dk, cond = _reconstruct(A, B2, C2, *(sol[k].value for k in ("X", "Y", "Ah", "Bh", "Ch")), Dh)
    # Controller states are in the balanced coordinates; its input/output map is unchanged.
    return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, gamma=claim, gamma_optimal=norm(c_opt), status=status1,
                status_reconstruction=status2, coupling_t=tv, cond_I_minus_XY=cond,
                gamma_optimal_unbalanced=norm(c0))


def _null_basis(M):
    """Orthonormal basis (columns) of the null space of ``M``."""
    _, sv, Vt = np.linalg.svd(M)
    rank = int(np.sum(sv > 1e-12 * max(sv.max(initial=0.0), 1e-300)))
    return Vt[rank:].T


def _projected_lmis(A, B1, B2, C1, C2, D11, D12, D21, R, S, g):
    """The two elimination (projection) LMIs of Gahinet & Apkarian (1994) in ``R, S`` (cvxpy expressions).

    ``N_R^T [[A R + R A^T, R C1^T, B1], [C1 R, -g I, D11], [B1^T, D11^T, -g I]] N_R < 0`` with ``N_R``
    spanning the null space of ``[B2^T, D12^T]`` (and ``I`` on the ``w`` rows), and the dual one in
    ``S`` with the null space of ``[C2, D21]``; ``R, S`` are the ``X, Y`` of the change of variables.
    """
    import cvxpy as cp
    import scipy.linalg

    nw, nz = B1.shape[1], C1.shape[0]
    WR = scipy.linalg.block_diag(_null_basis(np.hstack([B2.T, D12.T])), np.eye(nw))
    WS = scipy.linalg.block_diag(_null_basis(np.hstack([C2, D21])), np.eye(nz))
    MR = cp.bmat([[A @ R + R @ A.T, R @ C1.T, B1], [C1 @ R, -g * np.eye(nz), D11], [B1.T, D11.T, -g * np.eye(nw)]])
    MS = cp.bmat([[A.T @ S + S @ A, S @ B1, C1.T], [B1.T @ S, -g * np.eye(nw), D11.T], [C1, D11, -g * np.eye(nz)]])
    return _sym(WR.T @ MR @ WR), _sym(WS.T @ MS @ WS)


def _inv_sqrt(P):
    lam, V = np.linalg.eigh(_sym(P))
    return (V / np.sqrt(lam)[None, :]) @ V.T


def _central_variables(A, B1, B2, C1, C2, D11, D12, D21, X, Y, g):
    """``Ah, Bh, Ch, Dh`` for fixed ``X, Y``: the central solution of the change-of-variables LMI.

    For fixed ``X, Y`` the bounded-real LMI of the change of variables is
    ``Psi + Gam K Lam + (Gam K Lam)^T < 0`` in ``K = [[Ah, Bh], [Ch, Dh]]``
    with constant ``Gam, Lam``; its solvability conditions are the two
    projected LMIs.  The central solution of Iwasaki & Skelton (1994),
    ``K = -rho Gam^T Phi Lam^T (Lam Phi Lam^T)^-1`` with ``Phi = (rho Gam
    Gam^T - Psi)^-1 > 0``, is taken after the congruence ``blkdiag(X^-1/2,
    Y^-1/2, I, I)``: without it the entries of ``Psi`` spanned 1e4 against
    margins of 1e-5 and the formula lost the LMI to round-off (measured on
    the two-mount bar).  Returns ``K``'s blocks and the largest eigenvalue
    of the LMI it gives (negative when it holds).
    """
    import scipy.linalg

    n, nw, nz, ncon, nmeas = A.shape[0], B1.shape[1], C1.shape[0], B2.shape[1], C2.shape[0]
    Z = np.zeros
    Psi = _sym(np.block([
        [A @ X + X @ A.T, A, B1, X @ C1.T],
        [A.T, A.T @ Y + Y @ A, Y @ B1, C1.T],
        [B1.T, B1.T @ Y, -g * np.eye(nw), D11.T],
        [C1 @ X, C1, D11, -g * np.eye(nz)]]))
    Gam = np.block([[Z((n, n)), np.eye(n), Z((n, nw)), Z((n, nz))], [B2.T, Z((ncon, n)), Z((ncon, nw)), D12.T]]).T
    Lam = np.block([[np.eye(n), Z((n, n)), Z((n, nw)), Z((n, nz))], [Z((nmeas, n)), C2, D21, Z((nmeas, nz))]])
    W = scipy.linalg.block_diag(_inv_sqrt(X), _inv_sqrt(Y), np.eye(nw), np.eye(nz))
    Psi, Gam, Lam = _sym(W.T @ Psi @ W), W.T @ Gam, Lam @ W
    # rho with rho Gam Gam^T - Psi > 0: in the basis [U1 (range of Gam), U2], by the Schur complement
    # on the U2 block (-Psi22 > 0 is the first projected LMI).
    U, sg, _ = np.linalg.svd(Gam, full_matrices=True)
    m = Gam.shape[1]
    U1, U2 = U[:, :m], U[:, m:]
    P11, P12, P22 = U1.T @ Psi @ U1, U1.T @ Psi @ U2, U2.T @ Psi @ U2
    Sc = P11 + P12 @ np.linalg.solve(-P22, P12.T)
    rho = 2.0 * max(float(np.linalg.eigvalsh(_sym(Sc / sg[:m, None] / sg[None, :m]))[-1]), 1e-12)
    Phi = _sym(np.linalg.inv(rho * Gam @ Gam.T - Psi))
    K = -rho * Gam.T @ Phi @ Lam.T @ np.linalg.inv(Lam @ Phi @ Lam.T)
    GKL = Gam @ K @ Lam
    worst = float(np.linalg.eigvalsh(_sym(Psi + GKL + GKL.T))[-1])
    return K[:n, :n], K[:n, n:], K[n:, :n], K[n:, n:], worst


#: Reconstruction solves tried in turn: (margin of the projected LMIs relative to the level, cap on the
#: coupling ``t`` or None, bound ``X, Y <= rho I`` or not).  Measured: with ``t <= 2`` and no bound the
#: 28-state two-actuator problem took 11 iterations (cond(I - XY) = 9e3) where ``t`` unbounded made
#: Clarabel fail; the two-mount bar cannot reach ``t = 2`` at the level and needs the bounded, uncapped
#: form (t = 1.12).  A margin of 1e-4 was infeasible on the shipped powertrain problem; 1e-5 to 1e-7 gave
#: the same controller.
_CENTRAL_ATTEMPTS = ((1e-6, 2.0, False), (1e-6, None, True), (1e-9, None, True))


def _hinf_worker(A, B, C, D, nmeas, ncon, solver, backoff, time_limit):
    """H-infinity LMI: optimal level in the elimination form, then one reconstruction solve (module docstring)."""
    import cvxpy as cp
    from slycot.exceptions import SlycotError

    from .riccati import _closed_loop, _is_stable, _linf

    n = A.shape[0]
    I_n = np.eye(n)
    t0 = time.perf_counter()

    def remaining():
        return max(time_limit - (time.perf_counter() - t0), 1.0)

    def rebalance(A, B, C, R, S):
        # diag R = diag S within a factor sqrt 2 in the new coordinates (R -> T^-1 R T^-1, S -> T S T)
        T = _xy_balance(R, S)
        return (A * (1 / T)[:, None] * T[None, :], B / T[:, None], C * T[None, :],
                R / T[:, None] / T[None, :], S * T[:, None] * T[None, :])

    eps = _EPS * max(1.0, np.linalg.norm(A, 2))
    # 0. Balance first: the two projected LMIs without the coupling (the state-feedback and filtering
    # certificates, no 2n x 2n block; a tenth of the coupled solve) carry the states' units.
    R, S, g = cp.Variable((n, n), symmetric=True), cp.Variable((n, n), symmetric=True), cp.Variable()
    LR, LS = _projected_lmis(A, *_split(A, B, C, D, nmeas, ncon), R, S, g)
    try:
        _solve(cp.Problem(cp.Minimize(g), [LR << 0, LS << 0]), solver, remaining())
        g_relaxed = float(g.value)
        A, B, C, _, _ = rebalance(A, B, C, R.value, S.value)
    except SolverTimeoutError:
        raise
    except SolverError:  # no balancing then; the coupled solve says whether the problem is solvable
        g_relaxed = None
    # 1. The optimal level, in the projected LMIs (R, S and gamma only) with the coupling.
    R, S, g = cp.Variable((n, n), symmetric=True), cp.Variable((n, n), symmetric=True), cp.Variable()
    LR, LS = _projected_lmis(A, *_split(A, B, C, D, nmeas, ncon), R, S, g)
    status1 = _solve(cp.Problem(cp.Minimize(g), [
        LR << -eps * np.eye(LR.shape[0]), LS << -eps * np.eye(LS.shape[0]),
        _sym(cp.bmat([[R, I_n], [I_n, S]])) >> 0]), solver, remaining())
    g_opt = float(g.value)
    # 2. Its R, S balance the coordinates of the reconstruction once more.
    A, B, C, R1, S1 = rebalance(A, B, C, R.value, S.value)
    blocks = _split(A, B, C, D, nmeas, ncon)
    level = g_opt * (1.0 + backoff)
    rho = 10.0 * max(np.linalg.eigvalsh(R1)[-1], np.linalg.eigvalsh(S1)[-1], 1.0)
    # 3. Reconstruction at the relaxed level: R, S with the coupling [[R, t I], [t I, S]] >= 0 as strong as
    # possible (I - R S kept away from singular), then the controller from the central formula.
    notes = []
    for margin, t_cap, bounded in _CENTRAL_ATTEMPTS:
        what = f"margin {margin:g}, t <= {t_cap if t_cap else 'inf'}, {'bounded' if bounded else 'unbounded'} X, Y"
        R2, S2, t = cp.Variable((n, n), symmetric=True), cp.Variable((n, n), symmetric=True), cp.Variable()
        LR, LS = _projected_lmis(A, *blocks, R2, S2, level)
        mu = max(margin * level, eps)
        cons = [LR << -mu * np.eye(LR.shape[0]), LS << -mu * np.eye(LS.shape[0]),
                _sym(cp.bmat([[R2, t * I_n], [t * I_n, S2]])) >> 0, t >= 1.0]
        cons += [t <= t_cap] if t_cap else []
        cons += [R2 << rho * I_n, S2 << rho * I_n] if bounded else []
        try:
            status2 = _solve(cp.Problem(cp.Maximize(t), cons), solver, remaining())
        except SolverTimeoutError:
            raise
        except SolverError as exc:
            notes.append(f"{what}: {exc}")
            continue
        X, Y = R2.value, S2.value
        try:
            Ah, Bh, Ch, Dh, worst = _central_variables(A, *blocks, X, Y, level)
            Ak, Bk, Ck, Dk, cond = _reconstruct(A, blocks[1], blocks[3], X, Y, Ah, Bh, Ch, Dh)
            cl = _closed_loop(A, B, C, D, nmeas, ncon, Ak, Bk, Ck, Dk)
            # The closed loop decides (the LMI's own largest eigenvalue is kept for the record: at these
            # margins round-off can leave it at +1e-9 while the loop meets the level).
            achieved = _linf(*cl) if _is_stable(cl[0]) else np.inf
        except (np.linalg.LinAlgError, ValueError, ArithmeticError, SlycotError) as exc:
            notes.append(f"{what}: central controller failed ({type(exc).__name__}: {exc})")
            continue
        if achieved <= level * (1 + 1e-6):
            return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, gamma=level, gamma_optimal=g_opt, gamma_uncoupled=g_relaxed,
                        status=status1, status_reconstruction=status2, coupling_t=float(t.value), cond_I_minus_XY=cond,
                        lmi_form="elimination", reconstruction=f"central ({what})",
                        reconstruction_lmi_max_eig=worst, reconstruction_notes=notes)
        notes.append(f"{what}: central controller not verified (closed-loop norm {achieved:.6g}, "
                     f"LMI largest eigenvalue {worst:.3g})")
    # 4. Fallback: the change-of-variables LMI itself at the level (controller variables explicit).
    v2, cons, (B2, C2) = _hinf_problem(A, B, C, D, nmeas, ncon)
    t = cp.Variable()
    coupling = _sym(cp.bmat([[v2["X"], t * I_n], [t * I_n, v2["Y"]]])) >> 0
    prob2 = cp.Problem(cp.Maximize(t), cons + [v2["g"] == level, coupling, t >= 1.0, v2["X"] << rho * I_n,
                                               v2["Y"] << rho * I_n])
    status2 = _solve(prob2, solver, remaining())
    Ak, Bk, Ck, Dk, cond = _reconstruct(A, B2, C2, *(v2[k].value for k in ("X", "Y", "Ah", "Bh", "Ch")), v2["Dh"].value)
    return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, gamma=level, gamma_optimal=g_opt, gamma_uncoupled=g_relaxed,
                status=status1, status_reconstruction=status2, coupling_t=float(t.value), cond_I_minus_XY=cond,
                lmi_form="elimination", reconstruction="change of variables", reconstruction_notes=notes)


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
    timeout_s = check_timeout(timeout_s, where=what)
    budget = remaining_time(timeout_s)  # within a design's time_budget, what is left of it
    A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    alpha = _frequency_scale(A)
    t0 = time.perf_counter()
    # The solver's own limit fires first; the process bound catches a hang in compilation.
    scaled = (A / alpha, B / np.sqrt(alpha), C / np.sqrt(alpha), D, nmeas, ncon)
    worker = _hinf_worker if objective == "hinf" else _h2_worker
    out = run_bounded(worker, scaled + (solver, backoff, 0.9 * budget), timeout_s=timeout_s,
                      routine=f"{what} (cvxpy/{solver})")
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
        optimum, elimination form), ``reconstruction`` (``"central
        (margin ...)"`` or ``"change of variables"``), solver status and
        conditioning diagnostics.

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
