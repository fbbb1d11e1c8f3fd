"""State-space arrays and frequency responses shared by the closed-loop norms and the design evaluation.

Plain NumPy and SciPy, below :mod:`~activemount.synthesis.result` and
:mod:`~activemount.synthesis.evaluation`, which both use them.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
import scipy.optimize

__all__ = ["abcd", "freqresp", "grid_hinf_norm", "is_stable"]


def abcd(sys):
    """``(A, B, C, D)`` of a state-space system as float arrays of consistent shapes (empty for no states).

    Parameters
    ----------
    sys : control.StateSpace
        The system.

    Returns
    -------
    A, B, C, D : numpy.ndarray
    """
    n = sys.nstates
    return (np.asarray(sys.A, float).reshape(n, n), np.asarray(sys.B, float).reshape(n, sys.ninputs),
            np.asarray(sys.C, float).reshape(sys.noutputs, n),
            np.asarray(sys.D, float).reshape(sys.noutputs, sys.ninputs))


def freqresp(A, B, C, D, w, chunk=256, dt=None):
    """``C (jwI - A)^-1 B + D`` for each ``w`` (rad/s), shape ``(len(w), p, m)``; discrete at ``z = exp(jw dt)``.

    Parameters
    ----------
    A, B, C, D : numpy.ndarray
        The state-space matrices (:func:`abcd`).
    w : array_like
        Angular frequencies, rad/s.
    chunk : int
        Frequencies solved together (bounds the memory of one batched solve).
    dt : float, optional
        Sample time (s) of a discrete system: ``C (zI - A)^-1 B + D`` at ``z = exp(j w dt)``.

    Returns
    -------
    numpy.ndarray
        Complex, shape ``(len(w), p, m)``.
    """
    w = np.atleast_1d(np.asarray(w, float))
    n = A.shape[0]
    out = np.empty((w.size, C.shape[0], B.shape[1]), complex)
    if n == 0:
        out[:] = D
        return out
    # Hessenberg form: the same transfer function, better conditioned solves.
    H, Q = scipy.linalg.hessenberg(A, calc_q=True)
    Bq, Cq = Q.T @ B, C @ Q
    eye = np.eye(n)
    for k in range(0, w.size, chunk):
        ww = w[k:k + chunk]
        s = 1j * ww if dt is None else np.exp(1j * ww * dt)
        M = s[:, None, None] * eye[None] - H[None]
        X = np.linalg.solve(M, np.broadcast_to(Bq, (ww.size,) + Bq.shape))
        out[k:k + chunk] = Cq[None] @ X + D[None]
    return out


def is_stable(sys, rtol=1e-12):
    """True if every pole has ``Re < -rtol * max(1, |pole|)`` (continuous time).

    Parameters
    ----------
    sys : control.StateSpace or LTI
        The system (its ``A`` matrix is used).
    rtol : float
        Relative stability margin.

    Returns
    -------
    bool
    """
    A = abcd(sys)[0]
    if A.size == 0:
        return True
    lam = np.linalg.eigvals(A)
    return bool(np.all(lam.real < -rtol * np.maximum(1.0, np.abs(lam))))


def _sigma_max(A, B, C, D, w):
    H = freqresp(A, B, C, D, w)
    return np.linalg.norm(H, ord=2, axis=(1, 2))


def grid_hinf_norm(sys, points=4000):
    """H-infinity norm from a dense log grid, refined around its largest peaks.

    The grid spans two decades beyond the closed-loop poles and includes every
    pole's imaginary part (the lightly damped resonances).  The result is a
    lower bound of the true norm, refined to ~1e-10 relative.

    Parameters
    ----------
    sys : control.StateSpace or LTI
        A stable system.
    points : int
        Points of the log grid before refinement.

    Returns
    -------
    norm : float
    peak_hz : float
    """
    A, B, C, D = abcd(sys)
    if A.size == 0:
        return float(np.linalg.norm(D, 2)), 0.0
    lam = np.linalg.eigvals(A)
    mags = np.abs(lam[np.abs(lam) > 0])
    lo = (mags.min() if mags.size else 1.0) / 100.0
    hi = (mags.max() if mags.size else 1.0) * 100.0
    w = np.unique(np.concatenate([[0.0], np.geomspace(lo, hi, int(points)), np.abs(lam.imag)]))
    s = _sigma_max(A, B, C, D, w)
    order = np.argsort(s)[::-1]
    best, best_w = float(s[order[0]]), float(w[order[0]])
    tried = 0
    for k in order:
        if tried >= 6:
            break
        if 0 < k < w.size - 1 and not (s[k] >= s[k - 1] and s[k] >= s[k + 1]):
            continue
        tried += 1
        a, b = w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]
        if b <= a:
            continue
        res = scipy.optimize.minimize_scalar(lambda x: -_sigma_max(A, B, C, D, [x])[0], bounds=(a, b),
                                             method="bounded", options=dict(xatol=1e-12 * max(b, 1e-300)))
        if -res.fun > best:
            best, best_w = float(-res.fun), float(res.x)
    return best, best_w / (2 * np.pi)
