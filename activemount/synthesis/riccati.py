"""Riccati-based synthesis through slycot, every call bounded in time.

SLICOT routines cannot be interrupted from Python: a routine that loops
(docs/theory.md#numerics, item 3: ``sb10ad`` ran for more than 10 minutes on
a problem with ``D12 = 0`` and with ``job=2`` on a well-posed plant) would
hang the caller.  Each call here
runs in a child process (``fork`` where the platform has it, else ``spawn``)
that sends its result through a pipe; the parent waits at most ``timeout_s``
seconds, then terminates the child and raises
:class:`~activemount.errors.SolverTimeoutError` naming the routine and the bound.
Inside :func:`time_budget` every call shares one deadline, so a design that
tries several routes (``method="auto"``) or solves several equations (LQG)
ends within its one ``timeout_s``.  However the parent stops (error, Ctrl-C,
SIGTERM raised as an exception by the command line), the child is terminated
first; the child itself ignores Ctrl-C (the parent handles it) and dies on
SIGTERM.

H-infinity: ``control.hinfsyn`` (``sb10ad``, default ``job=3``) decides its
``gamma`` by "decreasing gamma until the closed loop leaves stability", which
is not the H-infinity existence test and returned a gamma *below* the LMI
optimum on the active powertrain plant (docs/theory.md#numerics, item 2).  The default route here is
therefore a bisection on ``gamma`` with ``sb10fd`` (the sub-optimal controller
for a given ``gamma``, whose Riccati and coupling conditions are the existence
test of Glover & Doyle 1988), each candidate controller verified by the
closed-loop poles and the closed-loop norm (``ab13dd``) before ``gamma`` is
accepted.  ``routine="sb10ad"`` keeps python-control's behaviour for comparison.
"""

from __future__ import annotations

import contextlib
import contextvars
import multiprocessing
import signal
import time
import traceback

import numpy as np

from ..errors import ActiveMountError, SolverError, SolverTimeoutError
from ..validation import check, check_choice

__all__ = [
    "run_bounded",
    "time_budget",
    "remaining_time",
    "check_timeout",
    "hinf_riccati",
    "h2_riccati",
    "lqr_bounded",
    "DEFAULT_TIMEOUT_S",
    "MAX_TIMEOUT_S",
    "HINF_ROUTINES",
]

#: Default time bound (s) of one solver call.
DEFAULT_TIMEOUT_S = 60.0
#: Longest time bound (s) accepted: one day (a bound beyond it is no bound, and overflows the OS timers).
MAX_TIMEOUT_S = 86_400.0
#: H-infinity Riccati routes.
HINF_ROUTINES = ("sb10fd", "sb10ad")


def _context():
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


# (deadline from time.monotonic(), total budget in s, what the budget belongs to) of the enclosing time_budget.
_DEADLINE = contextvars.ContextVar("activemount_solver_deadline", default=None)


def check_timeout(timeout_s, name="timeout_s", where=None, error=None):
    """A time bound in seconds: a number in ``(0, MAX_TIMEOUT_S]``.

    Parameters
    ----------
    timeout_s : float
        The bound, s.
    name : str
        Name for the message.
    where : str, optional
        Context prefix (e.g. the design file).
    error : type, optional
        Exception class.

    Returns
    -------
    float
    """
    return check(name, timeout_s, shape=(), positive=True, upper=MAX_TIMEOUT_S, where=where, error=error)


@contextlib.contextmanager
def time_budget(timeout_s, what="the design"):
    """Give every bounded solver call inside the block one shared deadline.

    Parameters
    ----------
    timeout_s : float
        The whole block's time bound in s (``(0, MAX_TIMEOUT_S]``).
    what : str
        What the budget belongs to, for messages (``"design file x.toml"``).

    Examples
    --------
    >>> with time_budget(30.0, "my design"):
    ...     0 < remaining_time(60.0) <= 30.0
    True
    """
    timeout_s = check_timeout(timeout_s, where="time_budget")
    end = time.monotonic() + timeout_s
    outer = _DEADLINE.get()
    if outer is not None and outer[0] < end:  # a nested budget never extends the outer one
        end, timeout_s, what = outer
    token = _DEADLINE.set((end, timeout_s, what))
    try:
        yield
    finally:
        _DEADLINE.reset(token)


def remaining_time(timeout_s):
    """``timeout_s``, or less when the enclosing :func:`time_budget` ends sooner (never below 0).

    Parameters
    ----------
    timeout_s : float
        The call's own bound, s.

    Returns
    -------
    float
        Seconds left for the call.
    """
    budget = _DEADLINE.get()
    if budget is None:
        return float(timeout_s)
    return max(0.0, min(float(timeout_s), budget[0] - time.monotonic()))


def _child(conn, func, args, kwargs):
    # Ctrl-C reaches the whole process group: the parent handles it and stops this child.  SIGTERM (sent by
    # the parent to stop it) must end the child even inside Fortran code, which Python handlers cannot do.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        out = ("ok", func(*args, **kwargs))
    except ActiveMountError as exc:  # our own errors cross the pipe as themselves
        out = ("raise", exc)
    except BaseException as exc:
        out = ("error", f"{type(exc).__name__}: {exc}", traceback.format_exc(limit=4))
    try:
        conn.send(out)
    except Exception as exc:  # unpicklable result
        conn.send(("error", f"result could not be sent back ({type(exc).__name__}: {exc})", ""))
    finally:
        conn.close()


def run_bounded(func, args=(), kwargs=None, *, timeout_s=DEFAULT_TIMEOUT_S, routine=None):
    """Run ``func(*args, **kwargs)`` in a child process, at most ``timeout_s`` seconds.

    Parameters
    ----------
    func : callable
        A module-level function (it must be picklable for the ``spawn`` start
        method); its return value must be picklable (arrays, floats, tuples).
    args, kwargs
        Arguments of ``func``.
    timeout_s : float
        Time bound in seconds (> 0).
    routine : str, optional
        Name used in error messages (default: the function's name).

    Returns
    -------
    object
        What ``func`` returned.

    Raises
    ------
    SolverTimeoutError
        The call did not finish within ``timeout_s``; the child was killed.
    SolverError
        The call raised (message and type of the original error) or the
        child died (e.g. a crash inside Fortran code).
    ActiveMountError
        Errors of this package raised inside the call are re-raised as they are.
    """
    timeout_s = check_timeout(timeout_s, where="run_bounded")
    routine = routine or getattr(func, "__name__", "solver call")
    budget = _DEADLINE.get()
    bound = remaining_time(timeout_s)
    by_budget = budget is not None and bound < timeout_s
    if by_budget and bound <= 0:
        raise SolverTimeoutError(f"{routine} was not started: the time bound of {budget[2]} ({budget[1]:g} s) is "
                                 "used up; raise timeout_s")
    ctx = _context()
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(send, func, tuple(args), dict(kwargs or {})), daemon=True)
    proc.start()
    send.close()
    try:
        if not recv.poll(bound):
            limit = f"of {budget[2]} ({budget[1]:g} s in all)" if by_budget else f"of {timeout_s:g} s"
            raise SolverTimeoutError(
                f"{routine} did not finish within the time bound {limit} and was stopped; "
                "check the problem's preconditions or raise timeout_s")
        try:
            msg = recv.recv()
        except EOFError:
            proc.join(5.0)
            raise SolverError(f"{routine} died without a result (exit code {proc.exitcode})") from None
    finally:
        recv.close()
        if proc.is_alive():
            proc.terminate()
            proc.join(2.0)
            if proc.is_alive():
                proc.kill()
        proc.join(2.0)
    if msg[0] == "ok":
        return msg[1]
    if msg[0] == "raise":
        raise msg[1]
    raise SolverError(f"{routine} failed: {msg[1]}")


# ---------------------------------------------------------------- workers
# These run inside the child process; they take and return plain arrays.

def _is_stable(A, tol=0.0):
    return A.shape[0] == 0 or float(np.max(np.linalg.eigvals(A).real)) < -tol


def _closed_loop(A, B, C, D, nmeas, ncon, Ak, Bk, Ck, Dk):
    """Lower LFT with ``u = K y`` (D22 = 0 assumed, as in the callers)."""
    nw, nz = B.shape[1] - ncon, C.shape[0] - nmeas
    B1, B2 = B[:, :nw], B[:, nw:]
    C1, C2 = C[:nz], C[nz:]
    D11, D12, D21 = D[:nz, :nw], D[:nz, nw:], D[nz:, :nw]
    Acl = np.block([[A + B2 @ Dk @ C2, B2 @ Ck], [Bk @ C2, Ak]])
    Bcl = np.vstack([B1 + B2 @ Dk @ D21, Bk @ D21])
    Ccl = np.hstack([C1 + D12 @ Dk @ C2, D12 @ Ck])
    Dcl = D11 + D12 @ Dk @ D21
    return Acl, Bcl, Ccl, Dcl


def _ab13dd(A, B, C, D):
    """L-infinity norm and peak frequency (rad/s) by slycot ``ab13dd`` (also used by ``result.hinf_norm``)."""
    from slycot import ab13dd

    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    jobd = "Z" if not np.any(D) else "D"
    g, fpeak = ab13dd("C", "I", "S", jobd, n, m, p, A, np.eye(n), B, C, D, 1e-10)
    return float(g), float(fpeak)


def _linf(A, B, C, D):
    if A.shape[0] == 0:
        return float(np.linalg.norm(D, 2))
    return _ab13dd(A, B, C, D)[0]


def _sb10fd_bisection(A, B, C, D, nmeas, ncon, rel_tol, max_iter):
    from slycot import sb10fd
    from slycot.exceptions import SlycotError

    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    log = []

    def attempt(gamma):
        try:
            Ak, Bk, Ck, Dk, rcond = sb10fd(n, m, p, ncon, nmeas, gamma, A, B, C, D)
        except (SlycotError, ValueError, np.linalg.LinAlgError) as exc:
            log.append((gamma, False, str(exc).splitlines()[0][:120]))
            return None
        cl = _closed_loop(A, B, C, D, nmeas, ncon, Ak, Bk, Ck, Dk)
        if not _is_stable(cl[0]):
            log.append((gamma, False, "closed loop unstable"))
            return None
        achieved = _linf(*cl)
        # sb10fd's conditions guarantee ||T|| < gamma; a violation means the
        # Riccati solutions lost accuracy, so gamma is not accepted.
        ok = achieved <= gamma * (1 + 1e-6)
        log.append((gamma, ok, f"achieved {achieved:.6g}"))
        return (Ak, Bk, Ck, Dk, np.asarray(rcond), achieved) if ok else None

    # Upper bound: grow gamma from the feedthrough's norm until a controller exists.
    lo = 0.0
    hi = max(1.0, 2.0 * float(np.linalg.norm(D[: p - nmeas, : m - ncon], 2)))
    best = attempt(hi)
    k = 0
    while best is None:
        lo, hi = hi, hi * 4.0
        k += 1
        if k > 40:
            raise RuntimeError(f"no gamma up to {hi:.3g} admits a controller (sb10fd)")
        best = attempt(hi)
    best_gamma = hi
    it = 0
    while (lo == 0.0 or hi / lo - 1.0 > rel_tol) and it < max_iter:
        mid = np.sqrt(lo * hi) if lo > 0 else hi / 2.0
        res = attempt(mid)
        if res is None:
            lo = mid
        else:
            hi, best, best_gamma = mid, res, mid
        it += 1
        if lo == 0.0 and hi < 1e-12:
            break
    Ak, Bk, Ck, Dk, rcond, _achieved = best
    return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, gamma=best_gamma, gamma_lower=lo, rcond=rcond,
                iterations=len(log), log=log)


def _sb10ad(A, B, C, D, nmeas, ncon, job):
    from slycot import sb10ad

    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    out = sb10ad(n, m, p, ncon, nmeas, 1e100, A, B, C, D, job=job)
    gam, Ak, Bk, Ck, Dk = out[:5]
    return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, gamma=float(gam), rcond=np.asarray(out[9]))


def _sb10hd(A, B, C, D, nmeas, ncon):
    from slycot import sb10hd

    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    Ak, Bk, Ck, Dk, rcond = sb10hd(n, m, p, ncon, nmeas, A, B, C, D)
    return dict(Ak=Ak, Bk=Bk, Ck=Ck, Dk=Dk, rcond=np.asarray(rcond))


def _lqr(A, B, Q, R, N):
    import control

    K, S, E = control.lqr(A, B, Q, R, N)
    return np.asarray(K), np.asarray(S), np.asarray(E)


# ---------------------------------------------------------------- public

def _abcd(P):
    return (np.asarray(P.A, float), np.asarray(P.B, float), np.asarray(P.C, float),
            np.asarray(P.D, float))


def hinf_riccati(P, nmeas, ncon, *, routine="sb10fd", rel_tol=1e-3, max_iter=60,
                 timeout_s=DEFAULT_TIMEOUT_S, job=3):
    """H-infinity controller of a partitioned plant by Riccati equations (slycot).

    ``P`` must already satisfy the preconditions and have ``D22 = 0``
    (:func:`activemount.synthesis.hinf` takes care of both).

    Parameters
    ----------
    P : control.StateSpace
        Plant ordered ``[w, u] -> [z, y]``.
    nmeas, ncon : int
        Numbers of measurements and control inputs (python-control convention).
    routine : {"sb10fd", "sb10ad"}
        ``"sb10fd"``: bisection on gamma with verified candidates (default);
        ``"sb10ad"``: one call of ``sb10ad`` with ``job`` (python-control's ``hinfsyn``).
    rel_tol : float
        Relative width of the final gamma bracket (sb10fd bisection).
    timeout_s : float
        Time bound of the whole computation.

    Returns
    -------
    dict
        ``Ak, Bk, Ck, Dk`` (controller ``u = K y``), ``gamma`` (the solver's
        claim), and diagnostics.
    """
    check_choice("routine", routine, HINF_ROUTINES, where="hinf_riccati")
    A, B, C, D = _abcd(P)
    t0 = time.perf_counter()
    if routine == "sb10fd":
        rel_tol = check("rel_tol", rel_tol, shape=(), positive=True, upper=1.0, where="hinf_riccati")
        out = run_bounded(_sb10fd_bisection, (A, B, C, D, nmeas, ncon, rel_tol, int(max_iter)),
                          timeout_s=timeout_s, routine="slycot sb10fd (gamma bisection)")
    else:
        out = run_bounded(_sb10ad, (A, B, C, D, nmeas, ncon, int(job)), timeout_s=timeout_s,
                          routine=f"slycot sb10ad (job={int(job)})")
    out["solve_time_s"] = time.perf_counter() - t0
    out["routine"] = routine
    return out


def h2_riccati(P, nmeas, ncon, *, timeout_s=DEFAULT_TIMEOUT_S):
    """H2-optimal controller by slycot ``sb10hd`` (as ``control.h2syn``), bounded in time.

    Parameters
    ----------
    P : control.StateSpace
        Partitioned plant ``[w, u] -> [z, y]`` (python-control convention:
        the last ``ncon`` inputs are controls, the last ``nmeas`` outputs measurements).
    nmeas : int
        Number of measurements ``y``.
    ncon : int
        Number of control inputs ``u``.
    timeout_s : float
        Bound of the call, s (a bounded child process).

    Returns
    -------
    dict
        ``Ak, Bk, Ck, Dk`` (``u = K y``), ``solve_time_s`` and ``routine``;
        ``sb10hd`` reports no norm.

    Raises
    ------
    SolverTimeoutError
        When ``sb10hd`` does not return within ``timeout_s``.
    SolverError
        When it fails.
    """
    A, B, C, D = _abcd(P)
    t0 = time.perf_counter()
    out = run_bounded(_sb10hd, (A, B, C, D, nmeas, ncon), timeout_s=timeout_s, routine="slycot sb10hd")
    out["solve_time_s"] = time.perf_counter() - t0
    out["routine"] = "sb10hd"
    return out


def lqr_bounded(A, B, Q, R, N, *, timeout_s=DEFAULT_TIMEOUT_S):
    """``control.lqr(A, B, Q, R, N)`` in a bounded child process.

    Parameters
    ----------
    A, B : array_like
        State and input matrices, shapes ``(n, n)`` and ``(n, m)``.
    Q, R, N : array_like
        State, input and cross weights of ``integral x^T Q x + u^T R u + 2 x^T N u``,
        shapes ``(n, n)``, ``(m, m)``, ``(n, m)``.
    timeout_s : float
        Bound of the call, s.

    Returns
    -------
    K : ndarray (m, n)
        State-feedback gain, ``u = -K x``.
    S : ndarray (n, n)
        Solution of the Riccati equation.
    E : ndarray (n,)
        Closed-loop eigenvalues.

    Raises
    ------
    SolverTimeoutError
        When the call does not return within ``timeout_s``.
    """
    return run_bounded(_lqr, (A, B, Q, R, N), timeout_s=timeout_s, routine="control.lqr")

