"""State-space arrays and frequency responses shared by the closed-loop norms and the design evaluation.

Plain NumPy and SciPy, below :mod:`~activemount.synthesis.result` and
:mod:`~activemount.synthesis.evaluation`, which both use them.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["abcd", "freqresp"]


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
