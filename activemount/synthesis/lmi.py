"""LMI synthesis: output-feedback H-infinity and H2 with controller reconstruction.

:func:`hinf_lmi` and :func:`h2_lmi` solve the existence conditions of Gahinet & Apkarian (1994) in the
linearizing change of variables of Scherer, Gahinet & Chilali (1997), with Clarabel called directly (any
other solver name runs the same cone program through cvxpy), and recover the controller from
``M N^T = I - X Y``.  Near the optimum ``I - X Y`` is close to singular, so the controller comes from a
second solve at the level relaxed by ``backoff`` that keeps ``X`` and ``Y`` well coupled (the largest
margin ``t`` in ``[[X, t I], [t I, Y]] >= 0``, with a small tie-break that makes the choice unique).
For H-infinity the optimal level is solved in the elimination (projection) form and the controller
variables follow from the central solution of Iwasaki & Skelton (1994).  Before any LMI the plant is
brought to a minimal realization and time is rescaled (the LMIs' accuracy depends on the coordinates);
every controller is verified on the closed loop with the full plant, never taken from the solver's claim.
:func:`level_degeneracy` reports an optimal level that is a frequency-wise lower bound no controller can
beat (the level then does not determine the controller: the evaluation tells controllers apart).  Each
solve runs in a bounded child process (:func:`activemount.synthesis.riccati.run_bounded`) with Clarabel's
own time limit as a second guard.

The derivation, the reconstruction's secondary criterion, the scaling and conditioning argument and the
evidence behind each choice: ``docs/theory.md#lmi-route`` (section 11.4) and ``docs/theory.md#numerics``.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..errors import SolverError, SolverTimeoutError
from ..validation import check
from .riccati import DEFAULT_TIMEOUT_S, check_timeout, remaining_time, run_bounded

__all__ = ["hinf_lmi", "h2_lmi", "level_degeneracy", "DEFAULT_SOLVER", "DEFAULT_BACKOFF", "DEGENERACY_RTOL"]

#: Solver used unless told otherwise (Clarabel called directly; any other name goes through cvxpy).
DEFAULT_SOLVER = "CLARABEL"
#: Relative relaxation of the optimal level for the reconstruction solve.
DEFAULT_BACKOFF = 1e-3
#: Relative distance between the optimal level and the frequency-wise lower bound below which the
#: optimum is reported degenerate (covers the LMI's backoff and the Riccati bisection's tolerance).
DEGENERACY_RTOL = 2e-3
#: Strictness margin of the LMIs, relative to the data's scale.
_EPS = 1e-10
#: Clarabel settings: one thread (on these small dense KKT systems a second thread competes for the cores
#: more than it helps) and no iterative refinement of the KKT solves (every controller is verified on the
#: closed loop anyway).
_CLARABEL_SETTINGS = dict(max_threads=1, iterative_refinement_enable=False)
#: Rank tolerance of the minimal realization (``tb01pd``) and the relative H-infinity error
#: ``||P - P_min|| / ||P||`` above which the full realization is kept.
_MINREAL_TOL = 1e-9
_REDUCTION_RTOL = 1e-8
#: Weight of the tie-break ``delta (||X||^2 + ||Y||^2) / rho^2`` of the reconstruction (``rho`` the scale
#: of the level solution's ``X, Y``, a power of ten): 1e-5 and 1e-3 gave the same closed loop (5.98 dB in
#: the band) on the shipped problem; without it ``X, Y`` are undetermined where the margin does not bind.
_TIE_BREAK = 1e-3


def _split(A, B, C, D, nmeas, ncon):
    nw, nz = B.shape[1] - ncon, C.shape[0] - nmeas
    return (B[:, :nw], B[:, nw:], C[:nz], C[nz:], D[:nz, :nw], D[:nz, nw:], D[nz:, :nw])


def _sym(M):
    return 0.5 * (M + M.T)


# ------------------------------------------------------------------ the cone program
def _tri(k):
    """Row and column of each entry of Clarabel's ``PSDTriangleConeT(k)``: the upper triangle by columns."""
    j, i = np.tril_indices(k)
    return i, j


def _svec(M):
    """Clarabel's vector of a symmetric matrix: upper triangle by columns, off-diagonals times sqrt 2."""
    i, j = _tri(M.shape[0])
    return M[i, j] * np.where(i == j, 1.0, np.sqrt(2.0))


def _sym_map(G, H):
    """Matrix of ``r -> svec(G R H^T + H R G^T)``, ``r`` the upper-triangle entries of a symmetric ``R``.

    ``G, H`` are ``k x n``; the variable ``r_ab`` (``a <= b``, in :func:`_tri` order) stands for ``R_ab =
    R_ba``.
    """
    k, n = G.shape
    K = np.einsum("ia,jb->ijab", G, H)
    K = K + np.einsum("ia,jb->ijab", H, G)  # coefficient of R[a, b] in entry (i, j)
    i, j = _tri(k)
    a, b = _tri(n)
    Kt = K[i, j]
    coef = Kt[:, a, b] + np.where(a != b, Kt[:, b, a], 0.0)
    return coef * np.where(i == j, 1.0, np.sqrt(2.0))[:, None]


class _ConeProgram:
    """``min c^T x + x^T P x / 2`` subject to ``F0 + sum_j F_j(x_j) >= 0`` (PSD blocks) and ``l + a^T x >= 0``.

    Variables are named slots of ``x``; a symmetric ``n x n`` slot holds its upper triangle.  Each
    constraint gives its constant and, per slot, the matrix mapping the slot to the constraint's vector
    (Clarabel's scaled triangle for a PSD block).
    """

    def __init__(self):
        self.slots, self.nx, self.psd, self.nonneg = {}, 0, [], []
        self.c, self.P = None, None

    def sym(self, name, n):
        self.slots[name] = (self.nx, n * (n + 1) // 2, n)
        self.nx += n * (n + 1) // 2

    def scalar(self, name):
        self.slots[name] = (self.nx, 1, None)
        self.nx += 1

    def add_psd(self, F0, terms):
        self.psd.append((np.asarray(F0, float), terms))

    def add_nonneg(self, const, terms):
        self.nonneg.append((float(const), terms))

    def objective(self, linear, quadratic=None):
        """``linear``: slot -> coefficients; ``quadratic``: slot -> diagonal of ``P``."""
        self.c = np.zeros(self.nx)
        for name, v in linear.items():
            o, s, _ = self.slots[name]
            self.c[o:o + s] = v
        self.P = None
        if quadratic:
            self.P = np.zeros(self.nx)
            for name, v in quadratic.items():
                o, s, _ = self.slots[name]
                self.P[o:o + s] = v

    def _rows(self, m, terms):
        A = np.zeros((m, self.nx))
        for name, coef in terms:
            o, s, _ = self.slots[name]
            A[:, o:o + s] += np.reshape(coef, (m, s))
        return A

    def _data(self):
        """``A, b`` with ``b - A x`` in the cones, and the cones as (kind, size)."""
        rows, rhs, cones = [], [], []
        for const, terms in self.nonneg:
            rows.append(-self._rows(1, terms))
            rhs.append([const])
        if self.nonneg:
            cones.append(("nonneg", len(self.nonneg)))
        for F0, terms in self.psd:
            f0 = _svec(F0)
            rows.append(-self._rows(f0.size, terms))
            rhs.append(f0)
            cones.append(("psd", F0.shape[0]))
        return np.vstack(rows), np.concatenate([np.asarray(r, float) for r in rhs]), cones

    def value(self, x, name):
        o, s, n = self.slots[name]
        if n is None:
            return float(x[o])
        i, j = _tri(n)
        M = np.zeros((n, n))
        M[i, j] = x[o:o + s]
        M[j, i] = x[o:o + s]
        return M

    def solve(self, solver, time_limit):
        """``x`` and the status (``"Solved"``, ``"AlmostSolved"``, or another name the caller judges).

        Raises :class:`SolverTimeoutError` at the time limit and :class:`SolverError` when no point comes
        back (infeasible, or the solver failed).
        """
        A, b, cones = self._data()
        if solver == "CLARABEL":
            x, status = self._clarabel(A, b, cones, time_limit)
        else:
            x, status = self._cvxpy(A, b, cones, solver, time_limit)
        if status in ("MaxTime", "user_limit"):
            raise SolverTimeoutError(f"{solver} stopped at its time limit of {time_limit:g} s")
        if x is None or not np.all(np.isfinite(x)) or "Infeasible" in status or "infeasible" in status:
            raise SolverError(f"{solver} returned status '{status}' (LMI infeasible or numerically ill-posed; "
                              "check the preconditions and the scaling)")
        return x, status

    def _clarabel(self, A, b, cones, time_limit):
        import clarabel
        import scipy.sparse as sp

        kinds = {"nonneg": clarabel.NonnegativeConeT, "psd": clarabel.PSDTriangleConeT}
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.time_limit = float(time_limit)
        for key, value in _CLARABEL_SETTINGS.items():
            setattr(settings, key, value)
        P = sp.csc_matrix((self.nx, self.nx)) if self.P is None else sp.diags(self.P, format="csc")
        try:
            sol = clarabel.DefaultSolver(P, self.c, sp.csc_matrix(A), b, [kinds[k](m) for k, m in cones],
                                         settings).solve()
        except Exception as exc:  # a panic in the solver's setup
            raise SolverError(f"CLARABEL failed: {exc}") from None
        status = str(sol.status)
        return np.asarray(sol.x, float), status

    def _cvxpy(self, A, b, cones, solver, time_limit):
        import cvxpy as cp
        import scipy.sparse as sp

        x = cp.Variable(self.nx)
        cons, r = [], 0
        for kind, m in cones:
            size = m if kind == "nonneg" else m * (m + 1) // 2
            s = b[r:r + size] - A[r:r + size] @ x
            if kind == "nonneg":
                cons.append(s >= 0)
            else:  # the scaled triangle back to the full matrix
                i, j = _tri(m)
                off, p = i != j, np.arange(i.size)
                w = np.where(off, 1 / np.sqrt(2.0), 1.0)
                U = sp.csr_matrix((np.r_[w, w[off]], (np.r_[i * m + j, (j * m + i)[off]], np.r_[p, p[off]])),
                                  shape=(m * m, i.size))
                Mx = cp.reshape(U @ s, (m, m), order="C")
                cons.append(0.5 * (Mx + Mx.T) >> 0)
            r += size
        obj = self.c @ x + (0.5 * cp.sum(cp.multiply(self.P, cp.square(x))) if self.P is not None else 0)
        prob = cp.Problem(cp.Minimize(obj), cons)
        opts = dict(time_limit_secs=float(time_limit), eps=1e-8) if solver == "SCS" else {}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # the status says it; the closed loop decides
                prob.solve(solver=solver, **opts)
        except cp.error.SolverError as exc:
            raise SolverError(f"cvxpy/{solver} failed: {exc}") from None
        status = {"optimal": "Solved", "optimal_inaccurate": "AlmostSolved"}.get(prob.status, str(prob.status))
        return (None if x.value is None else np.asarray(x.value, float)), status


# ------------------------------------------------------------------ reconstruction and LMI pieces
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


def _null_basis(M):
    """Orthonormal basis (columns) of the null space of ``M``."""
    _, sv, Vt = np.linalg.svd(M)
    rank = int(np.sum(sv > 1e-12 * max(sv.max(initial=0.0), 1e-300)))
    return Vt[rank:].T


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


def _frequency_scale(A):
    """Frequency unit (rad/s, a power of two): the geometric mean of the extreme |poles|."""
    if A.size == 0:
        return 1.0
    lam = np.abs(np.linalg.eigvals(A))
    lam = lam[lam > 1e-12 * max(lam.max(), 1e-300)]
    if lam.size == 0:
        return 1.0
    return float(2.0 ** np.round(np.log2(np.sqrt(lam.min() * lam.max()))))


# ------------------------------------------------------------------ coordinates
def _minimal(A, B, C, D):
    """Minimal realization by slycot ``tb01pd`` (orthogonal staircase), kept if its error is negligible.

    Returns ``A, B, C`` and a note (the states removed and the relative H-infinity error of the reduction,
    computed by ``ab13dd`` on the difference system).
    """
    from slycot import tb01pd
    from slycot.exceptions import SlycotError

    from .riccati import _ab13dd

    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    k = max(m, p)
    Bp, Cp = np.zeros((n, k)), np.zeros((k, n))
    Bp[:, :m], Cp[:p] = B, C
    try:
        Ar, Br, Cr, nr = tb01pd(n, m, p, A.copy(), Bp, Cp, job="M", equil="N", tol=_MINREAL_TOL)[:4]
    except (SlycotError, ValueError, ArithmeticError) as exc:
        return A, B, C, f"not reduced ({type(exc).__name__}: {exc})"
    if nr == n:
        return A, B, C, "minimal"
    Ar, Br, Cr = Ar[:nr, :nr], Br[:nr, :m], Cr[:p, :nr]
    try:  # ||P - P_min|| relative to ||P|| (the difference system is stable when P is)
        Ad = np.block([[A, np.zeros((n, nr))], [np.zeros((nr, n)), Ar]])
        err = _ab13dd(Ad, np.vstack([B, Br]), np.hstack([C, -Cr]), np.zeros((p, m)))[0]
        ref = max(_ab13dd(A, B, C, D)[0], 1e-300)
    except (SlycotError, ValueError, ArithmeticError) as exc:
        return A, B, C, f"not reduced (error check failed: {type(exc).__name__}: {exc})"
    if not err <= _REDUCTION_RTOL * ref:
        return A, B, C, f"not reduced (a minimal realization of {nr} states was {err / ref:.1e} off)"
    return Ar, Br, Cr, f"{n - nr} of {n} states removed (relative error {err / ref:.1e})"


def _scaled(A, B, C, T):
    """The plant in the coordinates ``x = diag(T) x~``."""
    return A * (1 / T)[:, None] * T[None, :], B / T[:, None], C * T[None, :]


def _elimination_data(A, B1, B2, C1, C2, D11, D12, D21):
    """The two projected LMIs of Gahinet & Apkarian (1994), ``F(R, g) = F0 + g Fg + (G R H^T + H R G^T) < 0``.

    ``N_R^T [[A R + R A^T, R C1^T, B1], [C1 R, -g I, D11], [B1^T, D11^T, -g I]] N_R < 0`` with ``N_R``
    spanning the null space of ``[B2^T, D12^T]`` (and ``I`` on the ``w`` rows), and the dual one in ``S``
    with the null space of ``[C2, D21]``; ``R, S`` are the ``X, Y`` of the change of variables.  Returns,
    per side, ``(F0, Fg, G, H)``.
    """
    import scipy.linalg

    n = A.shape[0]
    Z = np.zeros
    out = {}
    for side, (N, Bw, Cz, Dwz, Aside) in {
            "R": (_null_basis(np.hstack([B2.T, D12.T])), B1, C1, D11, A),
            "S": (_null_basis(np.hstack([C2, D21])), C1.T, B1.T, D11.T, A.T)}.items():
        # side R: blocks (n, nz, nw) = [[A R + R A^T, R C1^T, B1], [C1 R, -g I, D11], [B1^T, D11^T, -g I]]
        # side S: blocks (n, nw, nz) = [[A^T S + S A, S B1, C1^T], [B1^T S, -g I, D11^T], [C1, D11, -g I]]
        p, q = Cz.shape[0], Bw.shape[1]
        W = scipy.linalg.block_diag(N, np.eye(q))
        F0 = np.block([[Z((n, n)), Z((n, p)), Bw], [Z((p, n)), Z((p, p)), Dwz], [Bw.T, Dwz.T, Z((q, q))]])
        Fg = -scipy.linalg.block_diag(Z((n, n)), np.eye(p), np.eye(q))
        W1, W2 = W[:n], W[n:n + p]
        out[side] = (_sym(W.T @ F0 @ W), _sym(W.T @ Fg @ W), W1.T @ Aside + W2.T @ Cz, W1.T)
    return out


def _coupling_terms(n):
    """Maps of ``R, S`` into ``[[R, .], [., S]]`` and the matrix ``[[0, I], [I, 0]]``."""
    E1 = np.vstack([np.eye(n), np.zeros((n, n))])
    E2 = np.vstack([np.zeros((n, n)), np.eye(n)])
    J = np.block([[np.zeros((n, n)), np.eye(n)], [np.eye(n), np.zeros((n, n))]])
    return [("R", _sym_map(E1 / 2, E1)), ("S", _sym_map(E2 / 2, E2))], J


def _level_program(data, n, eps):
    """min g: both projected LMIs ``<= -eps I`` and ``[[R, I], [I, S]] >= 0``."""
    prog = _ConeProgram()
    prog.sym("R", n)
    prog.sym("S", n)
    prog.scalar("g")
    for side, (F0, Fg, G, H) in data.items():
        prog.add_psd(-F0 - eps * np.eye(F0.shape[0]), [(side, -_sym_map(G, H)), ("g", -_svec(Fg)[:, None])])
    terms, J = _coupling_terms(n)
    prog.add_psd(J, terms)
    prog.objective({"g": 1.0})
    return prog


def _reconstruction_program(data, n, level, mu, rho, *, t_cap=None, bounded=False, tie_break=0.0):
    """max t (- tie-break): projected LMIs at the level ``<= -mu I``, ``[[R, t I], [t I, S]] >= 0``, ``t >= 1``."""
    prog = _ConeProgram()
    prog.sym("R", n)
    prog.sym("S", n)
    prog.scalar("t")
    for side, (F0, Fg, G, H) in data.items():
        prog.add_psd(-F0 - level * Fg - mu * np.eye(F0.shape[0]), [(side, -_sym_map(G, H))])
    terms, J = _coupling_terms(n)
    prog.add_psd(np.zeros((2 * n, 2 * n)), terms + [("t", _svec(J)[:, None])])
    prog.add_nonneg(-1.0, [("t", np.ones(1))])
    if t_cap:
        prog.add_nonneg(t_cap, [("t", -np.ones(1))])
    if bounded:
        In = np.eye(n)
        for side in "RS":
            prog.add_psd(rho * In, [(side, -_sym_map(In / 2, In))])
    quadratic = None
    if tie_break:  # tie_break (||R||_F^2 + ||S||_F^2) / rho^2 = x^T P x / 2, off-diagonal entries counted twice
        a, b = _tri(n)
        w = 2.0 * tie_break / rho**2 * np.where(a == b, 1.0, 2.0)
        quadratic = {"R": w, "S": w}
    prog.objective({"t": -1.0}, quadratic)
    return prog


#: Reconstruction solves tried in turn, each verified on the closed loop: (name, margin of the projected
#: LMIs relative to the level, cap on the coupling ``t`` or None, bound ``X, Y <= rho I``, tie-break weight).
#: The first is the secondary criterion (docs/theory.md#lmi-route).  The others are fallbacks: a cap
#: ``t <= 2`` solves where an unbounded ``t`` can make Clarabel fail (the full 28-state realization of the
#: two-actuator problem); the two-mount bar cannot reach ``t = 2`` at the level and needs the bounded,
#: uncapped form (t = 1.12).
_CENTRAL_ATTEMPTS = (
    ("largest coupling margin", 1e-6, None, False, _TIE_BREAK),
    ("coupling margin t <= 2", 1e-6, 2.0, False, 0.0),
    ("coupling margin, bounded X, Y", 1e-6, None, True, 0.0),
    ("coupling margin, bounded X, Y, margin 1e-9", 1e-9, None, True, 0.0),
)


def _hinf_worker(A, B, C, D, nmeas, ncon, solver, backoff, time_limit):
    """H-infinity LMI: minimal realization, the optimal level, one reconstruction solve (docs/theory.md#lmi-route)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):  # BLAS threads would compete with the solver for the cores
        return _hinf_solve(A, B, C, D, nmeas, ncon, solver, backoff, time_limit)


def _hinf_solve(A, B, C, D, nmeas, ncon, solver, backoff, time_limit):
    import cvxpy as cp
    from slycot.exceptions import SlycotError

    from .riccati import _closed_loop, _is_stable, _linf

    t0 = time.perf_counter()
    timing = {}

    def remaining():
        return max(time_limit - (time.perf_counter() - t0), 1.0)

    def lap(key, since):
        timing[key] = round(time.perf_counter() - since, 4)
        return time.perf_counter()

    full = (A, B, C, D)
    Ar, Br, Cr, reduction = _minimal(A, B, C, D)
    n = Ar.shape[0]
    eps = _EPS * max(1.0, np.linalg.norm(Ar, 2))
    t1 = lap("prepare_s", t0)
    # 1. The optimal level, in the projected LMIs (R, S and gamma only) with the coupling, non-strict: the
    # infimum of the strict LMIs is that of their closure, and a strictness margin here moves the level by
    # far more than its size (near the optimum X and Y grow without bound: 1e-10 ||A|| cost 1.6e-3 of the
    # level on the two-mount bar).  The reconstruction below, at the relaxed level, keeps its margin.
    prog = _level_program(_elimination_data(Ar, *_split(Ar, Br, Cr, D, nmeas, ncon)), n, 0.0)
    x, status1 = prog.solve(solver, remaining())
    if status1 not in ("Solved", "AlmostSolved"):
        raise SolverError(f"{solver} returned status '{status1}' for the optimal level (LMI numerically "
                          "ill-posed; check the preconditions and the scaling)")
    g_opt, R1, S1 = prog.value(x, "g"), prog.value(x, "R"), prog.value(x, "S")
    t1 = lap("level_s", t1)
    # 2. Coordinates in which this solution's X and Y have equal diagonals, for the reconstruction.
    T = _xy_balance(R1, S1)
    Ar, Br, Cr = _scaled(Ar, Br, Cr, T)
    R1, S1 = R1 / T[:, None] / T[None, :], S1 * T[:, None] * T[None, :]
    blocks = _split(Ar, Br, Cr, D, nmeas, ncon)
    data = _elimination_data(Ar, *blocks)
    level = g_opt * (1.0 + backoff)
    scale = max(np.linalg.eigvalsh(_sym(R1))[-1], np.linalg.eigvalsh(_sym(S1))[-1], 1.0)
    rho = 10.0 ** np.ceil(np.log10(10.0 * scale))  # a power of ten: the same for nearly the same solutions
    common = dict(gamma=level, gamma_optimal=g_opt, status=status1, lmi_form="elimination",
                  states_lmi=n, states_plant=A.shape[0], realization=reduction, timing=timing)
    # 3. Reconstruction at the relaxed level, then the controller from the central formula.
    notes = []
    for what, margin, t_cap, bounded, tie in _CENTRAL_ATTEMPTS:
        mu = max(margin * level, eps)
        prog = _reconstruction_program(data, n, level, mu, rho, t_cap=t_cap, bounded=bounded, tie_break=tie)
        try:
            x, status2 = prog.solve(solver, remaining())
        except SolverTimeoutError:
            raise
        except SolverError as exc:
            notes.append(f"{what}: {exc}")
            continue
        X, Y, t = prog.value(x, "R"), prog.value(x, "S"), prog.value(x, "t")
        try:
            Ah, Bh, Ch, Dh, worst = _central_variables(Ar, *blocks, X, Y, level)
            Ak, Bk, Ck, Dk, cond = _reconstruct(Ar, blocks[1], blocks[3], X, Y, Ah, Bh, Ch, Dh)
            cl = _closed_loop(*full, nmeas, ncon, Ak, Bk, Ck, Dk)
            # The closed loop with the full plant decides (the LMI's own largest eigenvalue is kept for the
            # record: at these margins round-off can leave it above 0 while the loop meets the level).
            achieved = _linf(*cl) if _is_stable(cl[0]) else np.inf
        except (np.linalg.LinAlgError, ValueError, ArithmeticError, SlycotError) as exc:
            notes.append(f"{what}: central controller failed ({type(exc).__name__}: {exc})")
            continue
        if achieved <= level * (1 + 1e-6):
            lap("reconstruction_s", t1)
            return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, **common, status_reconstruction=status2,
                        coupling_t=t, cond_I_minus_XY=cond, reconstruction=f"central ({what})",
                        reconstruction_lmi_max_eig=worst, reconstruction_notes=notes)
        notes.append(f"{what}: central controller not verified (closed-loop norm {achieved:.6g}, "
                     f"LMI largest eigenvalue {worst:.3g}, solver status {status2})")
    # 4. Fallback: the change-of-variables LMI itself at the level (controller variables explicit).
    v2, cons, (B2, C2) = _hinf_problem(Ar, Br, Cr, D, nmeas, ncon)
    I_n = np.eye(n)
    t = cp.Variable()
    coupling = _sym(cp.bmat([[v2["X"], t * I_n], [t * I_n, v2["Y"]]])) >> 0
    prob2 = cp.Problem(cp.Maximize(t), cons + [v2["g"] == level, coupling, t >= 1.0, v2["X"] << rho * I_n,
                                               v2["Y"] << rho * I_n])
    status2 = _solve(prob2, "CLARABEL" if solver == "CLARABEL" else solver, remaining())
    Ak, Bk, Ck, Dk, cond = _reconstruct(Ar, B2, C2, *(v2[k].value for k in ("X", "Y", "Ah", "Bh", "Ch")),
                                        v2["Dh"].value)
    lap("reconstruction_s", t1)
    return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, **common, status_reconstruction=status2, coupling_t=float(t.value),
                cond_I_minus_XY=cond, reconstruction="change of variables", reconstruction_notes=notes)


def _solve(prob, solver, time_limit):
    """Solve a cvxpy problem (the change-of-variables forms); its status, or an error."""
    import cvxpy as cp

    opts = {}
    if solver == "CLARABEL":
        opts = dict(time_limit=float(time_limit), **_CLARABEL_SETTINGS)
    elif solver == "SCS":
        opts = dict(time_limit_secs=float(time_limit), eps=1e-8)
    try:
        with warnings.catch_warnings():
            # "Solution may be inaccurate" is recorded as the status; the result is verified from the
            # closed loop anyway.
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=solver, **opts)
    except cp.error.SolverError as exc:
        raise SolverError(f"cvxpy/{solver} failed: {exc}") from None
    status = prob.status
    if "limit" in str(status):
        raise SolverTimeoutError(f"cvxpy/{solver} stopped at its time limit of {time_limit:g} s")
    if status not in ("optimal", "optimal_inaccurate"):
        raise SolverError(f"cvxpy/{solver} returned status '{status}' (LMI infeasible or numerically "
                          "ill-posed; check the preconditions and the scaling)")
    return status


# ------------------------------------------------------------------ H2
def _h2_diagnosis(A, B, C, D, nmeas, ncon):
    """Why the H2 LMI may fail: the spread of the H2 Riccati solutions (the LMI variables are their inverses)."""
    import scipy.linalg

    B1, B2, C1, C2, _D11, D12, D21 = _split(A, B, C, D, nmeas, ncon)
    try:
        X2 = scipy.linalg.solve_continuous_are(A, B2, C1.T @ C1, D12.T @ D12, s=C1.T @ D12)
        Y2 = scipy.linalg.solve_continuous_are(A.T, C2.T, B1 @ B1.T, D21 @ D21.T, s=B1 @ D21.T)
    except (np.linalg.LinAlgError, ValueError) as exc:
        return f"(the H2 Riccati equations could not be solved either: {exc})"
    parts = []
    for name, M, what in (("filter", Y2, "states that the disturbance w does not excite, e.g. a weight driven "
                                         "by the control input alone, which the controller knows exactly"),
                          ("control", X2, "states that the performance output z does not see")):
        lam = np.linalg.eigvalsh(_sym(M))
        k = int(np.sum(lam <= 1e-8 * max(lam[-1], 1e-300)))
        if k:
            parts.append(f"the {name} Riccati solution has {k} of {lam.size} eigenvalues below 1e-8 of its largest "
                         f"({what})")
    if not parts:
        return ""
    return ("; " + " and ".join(parts) + ": the LMI variable that is its inverse must grow without bound, so "
            "the LMI optimum is not attained and the interior-point solver stops before it; use "
            "method='riccati' (method='auto' does), or give those states a disturbance (process noise)")


def _h2_worker(A, B, C, D, nmeas, ncon, solver, backoff, time_limit):
    """H2 LMI: minimal realization, the level solve, the reconstruction solve (docs/theory.md#lmi-route, item 8)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return _h2_solve(A, B, C, D, nmeas, ncon, solver, backoff, time_limit)


def _h2_solve(A, B, C, D, nmeas, ncon, solver, backoff, time_limit):
    """Minimises ``trace Q`` (the squared H2 bound); norms are returned as norms."""
    import cvxpy as cp

    from .riccati import _closed_loop, _is_stable

    t0 = time.perf_counter()

    def remaining():
        return max(time_limit - (time.perf_counter() - t0), 1.0)

    def norm(cost):
        return float(np.sqrt(max(cost, 0.0)))

    full = (A, B, C, D)
    A, B, C, reduction = _minimal(A, B, C, D)
    n = A.shape[0]
    I_n = np.eye(n)

    def level_one(A, B, C):
        v, cons, _ = _h2_problem(A, B, C, D, nmeas, ncon)  # its LMIs contain [[X, I], [I, Y]] > 0
        cost = cp.trace(v["Q"])
        try:
            status = _solve(cp.Problem(cp.Minimize(cost), cons), solver, remaining())
        except SolverTimeoutError:
            raise
        except SolverError as exc:
            raise SolverError(f"{exc}{_h2_diagnosis(A, B, C, D, nmeas, ncon)}") from None
        return v, cost, status

    # The SDP's accuracy depends on the state coordinates: X is balanced against Y (one extra solve) so
    # that neither spans many more decades than the other.  A diagonal scaling from the plant's Gramians
    # stopped 0.6 % above the Riccati optimum on the mass-spring-damper (1.1 % with no scaling); balanced
    # so it is within 0.5 %.
    v, cost, _ = level_one(A, B, C)
    T = _xy_balance(v["X"].value, v["Y"].value)
    A, B, C = _scaled(A, B, C, T)
    v, cost, status1 = level_one(A, B, C)
    c_opt, X1, Y1 = float(cost.value), v["X"].value, v["Y"].value
    # The level solution is a valid (if ill-conditioned) certificate too, in these coordinates.
    candidates = [("level solution (reconstruction skipped)", (A, B, C),
                   {k: v[k].value for k in ("X", "Y", "Ah", "Bh", "Ch")}, 1.0, norm(c_opt))]
    rho = 10.0 * max(np.linalg.eigvalsh(_sym(X1))[-1], np.linalg.eigvalsh(_sym(Y1))[-1], 1.0)
    v2, cons, _ = _h2_problem(A, B, C, D, nmeas, ncon)
    level = cp.trace(v2["Q"]) <= c_opt * (1.0 + backoff) ** 2
    t = cp.Variable()
    XYt = cp.bmat([[v2["X"], t * I_n], [t * I_n, v2["Y"]]])
    prob2 = cp.Problem(cp.Maximize(t), cons + [level, _sym(XYt) >> 0, t >= 1.0,
                                               v2["X"] << rho * I_n, v2["Y"] << rho * I_n])
    notes = []
    try:
        status2 = _solve(prob2, solver, remaining())
        candidates.insert(0, (status2, (A, B, C), {k: v2[k].value for k in ("X", "Y", "Ah", "Bh", "Ch")},
                              float(t.value), norm(float(np.trace(v2["Q"].value)))))
    except SolverTimeoutError:
        raise
    except SolverError as exc:
        notes.append(f"reconstruction solve: {exc}")
    Dh = np.zeros((ncon, nmeas))  # strictly proper controller
    for status2, (Ac, Bc, Cc), sol, tv, claim in candidates:
        B2, C2 = _split(Ac, Bc, Cc, D, nmeas, ncon)[1:4:2]
        Ak, Bk, Ck, Dk, cond = _reconstruct(Ac, B2, C2, *(sol[k] for k in ("X", "Y", "Ah", "Bh", "Ch")), Dh)
        if np.all(np.isfinite(Ak)) and _is_stable(_closed_loop(*full, nmeas, ncon, Ak, Bk, Ck, Dk)[0]):
            # Controller states are in the LMI's coordinates; its input/output map is unchanged.
            return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, gamma=claim, gamma_optimal=norm(c_opt), status=status1,
                        status_reconstruction=status2, coupling_t=tv, cond_I_minus_XY=cond,
                        states_lmi=n, states_plant=full[0].shape[0], realization=reduction,
                        reconstruction_notes=notes)
        notes.append(f"{status2}: the controller does not stabilise the loop (cond(I - XY) = {cond:.3g})")
    raise SolverError("H2 LMI: no stabilising controller from the LMI solution (" + "; ".join(notes) + ")"
                      + _h2_diagnosis(A, B, C, D, nmeas, ncon))


# ------------------------------------------------------------------ degenerate optimum
def _pointwise_bounds(A, B, C, D, nmeas, ncon, w):
    """Per frequency (rad/s): the weighted open-loop response and the two bounds no controller can beat.

    At one frequency every controller gives ``P11 + P12 Q P21`` for some matrix ``Q``, so the closed loop
    is at least ``sigma_max((I - P12 P12^+) P11)`` (what no input can cancel, even knowing ``w``) and
    ``sigma_max(P11 (I - P21^+ P21))`` (what the measurement cannot see).  Returns ``(open_loop, control,
    measurement)``.
    """
    nw, nz = B.shape[1] - ncon, C.shape[0] - nmeas
    n = A.shape[0]
    w = np.atleast_1d(np.asarray(w, float))
    M = 1j * w[:, None, None] * np.eye(n)[None] - A[None]
    G = C[None] @ np.linalg.solve(M, np.broadcast_to(B, (w.size,) + B.shape)) + D[None]
    P11, P12, P21 = G[:, :nz, :nw], G[:, :nz, nw:], G[:, nz:, :nw]

    def basis(M):  # orthonormal basis of the column space (numerical rank)
        U, s, _ = np.linalg.svd(M, full_matrices=False)
        keep = s > 1e-12 * np.maximum(s[:, :1], 1e-300)
        return U * keep[:, None, :]

    Uc = basis(P12)
    Vm = basis(np.conj(np.transpose(P21, (0, 2, 1))))
    sig = lambda M: np.linalg.norm(M, ord=2, axis=(1, 2))  # noqa: E731
    ctrl = P11 - Uc @ (np.conj(np.transpose(Uc, (0, 2, 1))) @ P11)
    meas = P11 - (P11 @ Vm) @ np.conj(np.transpose(Vm, (0, 2, 1)))
    return sig(P11), sig(ctrl), sig(meas)


def level_degeneracy(P, nmeas, ncon, gamma, *, rtol=DEGENERACY_RTOL, points=800):
    """Whether the H-infinity level ``gamma`` is fixed by a frequency where control can do nothing.

    The largest over frequency of the bounds of :func:`_pointwise_bounds` is a lower bound of every
    controller's closed-loop norm.  When ``gamma`` (the optimal level) is within ``rtol`` of it, the
    optimum is *degenerate*: the level is the weighted open-loop response at a frequency where the control
    input has no authority (or that the measurement cannot see), every near-optimal controller keeps every
    other frequency below it, and ``gamma`` does not determine the controller.

    Parameters
    ----------
    P : control.StateSpace
        Partitioned plant ``[w, u] -> [z, y]`` (the last ``ncon`` inputs and ``nmeas`` outputs).
    nmeas, ncon : int
        Numbers of measurements and control inputs.
    gamma : float
        The optimal (or achieved) level.
    rtol : float
        Relative tolerance of "equal".
    points : int
        Points of the log grid (the poles' frequencies are added; the peak is refined).

    Returns
    -------
    dict
        ``degenerate_level`` (bool), ``level_bound`` (the lower bound), ``level_bound_hz`` (where),
        ``level_bound_side`` (``"control"``: no input reduces it; ``"measurement"``: the sensor does not
        see it), ``open_loop_at_bound`` (the weighted open-loop response there) and
        ``degeneracy_note`` (a sentence).
    """
    import scipy.optimize

    A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    if A.size == 0 or gamma is None or not np.isfinite(gamma):
        return dict(degenerate_level=False)
    lam = np.linalg.eigvals(A)
    mags = np.abs(lam[np.abs(lam) > 0])
    lo, hi = (mags.min() / 10, mags.max() * 10) if mags.size else (1e-3, 1e3)
    w = np.unique(np.concatenate([np.geomspace(lo, hi, int(points)), np.abs(lam.imag[lam.imag != 0])]))
    w = w[w > 0]

    def bound(wv):
        _ol, c, m = _pointwise_bounds(A, B, C, D, nmeas, ncon, wv)
        return np.maximum(c, m)

    b = bound(w)
    k = int(np.argmax(b))
    a_, b_ = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
    best_w, best = float(w[k]), float(b[k])
    if b_ > a_:
        res = scipy.optimize.minimize_scalar(lambda x: -bound([x])[0], bounds=(a_, b_), method="bounded",
                                             options=dict(xatol=1e-10 * b_))
        if -res.fun > best:
            best_w, best = float(res.x), float(-res.fun)
    ol, c, m = (float(v[0]) for v in _pointwise_bounds(A, B, C, D, nmeas, ncon, [best_w]))
    side = "control" if c >= m else "measurement"
    f_hz = best_w / (2 * np.pi)
    degenerate = bool(best >= gamma * (1 - rtol))
    if degenerate:
        why = ("no control input can lower it, even knowing the disturbance (the actuator has no authority "
               "there)" if side == "control" else "the measurement does not see it")
        note = (f"the optimal level {gamma:.6g} is the weighted open-loop response at {f_hz:.4g} Hz "
                f"({ol:.6g}; at least {best:.6g} with any controller: {why}); every near-optimal controller "
                "keeps all other frequencies below it, so the level does not determine the controller: judge "
                "it by its evaluation")
    else:
        note = (f"the level {gamma:.6g} is above every frequency-wise bound (largest {best:.6g} at "
                f"{f_hz:.4g} Hz): the controller shapes the peak")
    return dict(degenerate_level=degenerate, level_bound=best, level_bound_hz=f_hz, level_bound_side=side,
                open_loop_at_bound=ol, degeneracy_note=note)


# ------------------------------------------------------------------ drivers
def _run(norm, P, nmeas, ncon, solver, backoff, timeout_s, what):
    solver = str(solver).upper()
    if solver != "CLARABEL":
        import cvxpy as cp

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
    worker = _hinf_worker if norm == "hinf" else _h2_worker
    out = run_bounded(worker, scaled + (solver, backoff, 0.9 * budget), timeout_s=timeout_s,
                      routine=f"{what} ({solver})")
    out["solve_time_s"] = time.perf_counter() - t0
    # K(s) = K~(s / alpha) for the plant G~(s) = G(alpha s).
    r = np.sqrt(alpha)
    out["Ak"], out["Bk"], out["Ck"] = alpha * out["Ak"], r * out["Bk"], r * out["Ck"]
    if norm == "h2":  # ||G||_2 = sqrt(alpha) ||G~||_2; the H-inf norm is invariant
        for key in ("gamma", "gamma_optimal"):
            out[key] = r * out[key]
    out["frequency_scale_rad_s"] = alpha
    out["solver"] = solver
    return out


def hinf_lmi(P, nmeas, ncon, *, solver=DEFAULT_SOLVER, backoff=DEFAULT_BACKOFF, timeout_s=DEFAULT_TIMEOUT_S):
    """Output-feedback H-infinity controller by LMI (elimination form of Gahinet and Apkarian 1994).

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
        ``"CLARABEL"`` (default, called directly) or another cvxpy solver name.
    backoff : float
        Relative relaxation of the optimal level for the reconstruction solve
        (keeps ``I - X Y`` well conditioned).
    timeout_s : float
        Bound of each solve, s (a bounded child process).

    Returns
    -------
    dict
        ``Ak, Bk, Ck, Dk`` (``u = K y``; the controller's order is that of the
        minimal realization), ``gamma`` (the level certified for this
        controller, the solver's claim), ``gamma_optimal`` (the LMI optimum,
        elimination form), ``reconstruction`` (``"central (...)"`` or
        ``"change of variables"``), ``coupling_t`` (the coupling margin of the
        reconstruction), ``realization`` and ``states_lmi`` (the minimal
        realization), solver status, timing and conditioning diagnostics.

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
        When the solver fails, is not installed or reports an infeasible LMI;
        the message says when the optimum is not attained (a singular
        Riccati solution) and what to do.
    SolverTimeoutError
        When a solve exceeds ``timeout_s``.
    """
    return _run("h2", P, nmeas, ncon, solver, backoff, timeout_s, "H2 LMI")
