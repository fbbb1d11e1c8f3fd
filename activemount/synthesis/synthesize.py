"""H-infinity and H2 synthesis drivers: preconditions, solver, honest result.

Every driver takes a :class:`~activemount.synthesis.GeneralizedPlant` or, for
interoperability, a partitioned ``control.StateSpace`` with ``nmeas`` and
``ncon`` (python-control's convention: the last ``nmeas`` outputs are the
measurements, the last ``ncon`` inputs the control inputs), and returns a
:class:`~activemount.synthesis.DesignResult`.  Controllers follow
python-control's sign convention ``u = K y`` (positive feedback).

``method``:

* ``"riccati"``: slycot (H-infinity: verified gamma bisection with ``sb10fd``
  by default, or ``sb10ad`` as in ``control.hinfsyn``; H2: ``sb10hd``);
* ``"lmi"``: cvxpy (Gahinet-Apkarian / Scherer change of variables, Clarabel);
* ``"auto"``: Riccati, and the LMI if the Riccati route fails or times out.

A direct feedthrough ``D22`` from ``u`` to ``y`` is removed before synthesis
and put back into the controller afterwards (``K = (I + K0 D22)^-1 K0``).
"""

from __future__ import annotations

import time

import numpy as np

from ..deprecation import renamed_keywords
from ..errors import SolverError
from ..validation import check_choice
from .lmi import DEFAULT_BACKOFF, DEFAULT_SOLVER, h2_lmi, hinf_lmi
from .plant import _ss, as_generalized_plant
from .preconditions import check_preconditions
from .result import make_result
from .riccati import DEFAULT_TIMEOUT_S, check_timeout, h2_riccati, hinf_riccati

__all__ = ["hinf", "h2", "METHODS", "prepare", "restore_d22"]

#: Accepted ``method`` values.
METHODS = ("riccati", "lmi", "auto")


@renamed_keywords(objective="norm")
def prepare(P, nmeas, ncon, norm, scaling="auto"):
    """GeneralizedPlant with preconditions checked, and its scaled plant with ``D22 = 0``.

    Parameters
    ----------
    P : GeneralizedPlant or control.StateSpace
        The problem ``[w, u] -> [z, y]``.
    nmeas, ncon : int or None
        Required with a plain ``StateSpace`` (see :func:`as_generalized_plant`).
    norm : {"hinf", "h2", "lqg"}
        The closed-loop norm minimised (``"hinf"`` H-infinity, ``"h2"``, or
        ``"lqg"`` the H2 norm of the LQG cost): which preconditions are
        checked.  ``objective`` is its deprecated name.
    scaling : {"auto", "none"}
        Numerical scaling of a plain ``StateSpace``.

    Returns
    -------
    gp : GeneralizedPlant
    P0 : control.StateSpace
        :attr:`GeneralizedPlant.P` with ``D22`` set to zero.
    D22 : ndarray
        The removed (scaled) ``D22``.

    Raises
    ------
    PreconditionError
        A synthesis precondition fails.
    """
    gp = as_generalized_plant(P, nmeas, ncon, scaling=scaling)
    check_preconditions(gp, norm)
    D = np.array(gp.P.D, float)
    nz, nw = gp.P.noutputs - gp.nmeas, gp.P.ninputs - gp.ncon
    D22 = D[nz:, nw:].copy()
    D[nz:, nw:] = 0.0
    P0 = _ss(gp.P.A, gp.P.B, gp.P.C, D, gp.P.input_labels, gp.P.output_labels)
    return gp, P0, D22


def restore_d22(out, D22, gp):
    """Controller (scaled) for the plant with ``D22`` from one designed with ``D22 = 0``.

    With ``u = K0 y0`` designed for ``y0 = y - D22 u``, the controller of the
    real loop is ``K = K0 (I + D22 K0)^-1`` in state-space form.

    Parameters
    ----------
    out : dict
        Solver result with ``Ak, Bk, Ck, Dk``.
    D22 : ndarray (nmeas, ncon)
        The removed feedthrough (scaled units).
    gp : GeneralizedPlant
        The problem (for the signal counts and names).

    Returns
    -------
    control.StateSpace
        Controller ``y -> u`` in the scaled units, signals named after ``gp``.

    Raises
    ------
    SolverError
        When ``I + Dk D22`` is singular (the loop would be ill-posed).
    """
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(out[k], float)) for k in ("Ak", "Bk", "Ck", "Dk"))
    nk = Ak.shape[0] if np.asarray(out["Ak"]).size else 0
    Ak, Bk, Ck = Ak.reshape(nk, nk), Bk.reshape(nk, gp.nmeas), Ck.reshape(gp.ncon, nk)
    Dk = Dk.reshape(gp.ncon, gp.nmeas)
    if np.any(D22):
        E = np.eye(gp.ncon) + Dk @ D22
        if np.linalg.cond(E) > 1e12:
            raise SolverError("the controller makes the loop ill-posed with the plant's D22 "
                              "(I + Dk D22 singular)")
        Ei = np.linalg.inv(E)
        Ak = Ak - Bk @ D22 @ Ei @ Ck
        Bk = Bk @ (np.eye(gp.nmeas) - D22 @ Ei @ Dk)
        Ck, Dk = Ei @ Ck, Ei @ Dk
    return _ss(Ak, Bk, Ck, Dk, gp.y, gp.u)


def _common(method, timeout_s, where):
    check_choice("method", method, METHODS, where=where)
    return check_timeout(timeout_s, where=where)


def _design(norm, gp, D22, method, riccati_call, lmi_call, name, band_hz):
    """Run the chosen route (``auto`` falls back to the LMI and says why) and make the result."""
    extra = {}
    t0 = time.perf_counter()
    if method == "lmi":
        used, out = "lmi", lmi_call()
    elif method == "riccati":
        used, out = "riccati", riccati_call()
    else:
        try:
            used, out = "riccati", riccati_call()
        except SolverError as exc:  # includes SolverTimeoutError
            used, out = "lmi", lmi_call()
            extra["fallback_reason"] = f"riccati failed: {exc}"
    elapsed = time.perf_counter() - t0
    Ks = restore_d22(out, D22, gp)
    info = {k: v for k, v in out.items() if k not in ("Ak", "Bk", "Ck", "Dk")}
    info.update(extra)
    return make_result(gp, Ks, norm=norm, method=used, claimed=out.get("gamma"),
                       solve_time_s=out.get("solve_time_s", elapsed), info=info, name=name, band_hz=band_hz)


def hinf(P, nmeas=None, ncon=None, *, method="auto", routine="sb10fd", solver=DEFAULT_SOLVER,
         timeout_s=DEFAULT_TIMEOUT_S, rel_tol=1e-3, backoff=DEFAULT_BACKOFF, scaling="auto",
         name="", band_hz=None):
    """H-infinity output-feedback controller.

    Parameters
    ----------
    P : GeneralizedPlant or control.StateSpace
        The problem ``[w, u] -> [z, y]``.
    nmeas, ncon : int, optional
        Required with a plain ``StateSpace``.
    method : {"auto", "riccati", "lmi"}
    routine : {"sb10fd", "sb10ad"}
        Riccati route (see :func:`activemount.synthesis.riccati.hinf_riccati`).
    solver : str
        cvxpy solver of the LMI route (default Clarabel).
    timeout_s : float
        Bound of each solver call (s).
    rel_tol : float
        Relative gamma tolerance of the Riccati bisection.
    backoff : float
        Relative relaxation of the LMI optimum used to reconstruct the controller.
    scaling : {"auto", "none"}
        Numerical scaling of a plain ``StateSpace``.
    name : str
        Label of the design.
    band_hz : (float, float), optional
        Design band used by the default evaluation.

    Returns
    -------
    DesignResult
        ``achieved_norm`` is the closed-loop H-infinity norm computed from the
        returned controller (never the solver's gamma, kept as ``claimed_norm``).

    Raises
    ------
    PreconditionError
        A synthesis precondition fails (the message names it and the fix).
    SolverTimeoutError, SolverError, SynthesisError
    """
    timeout_s = _common(method, timeout_s, "hinf")
    gp, P0, D22 = prepare(P, nmeas, ncon, "hinf", scaling)
    return _design(
        "hinf", gp, D22, method,
        lambda: hinf_riccati(P0, gp.nmeas, gp.ncon, routine=routine, rel_tol=rel_tol, timeout_s=timeout_s),
        lambda: hinf_lmi(P0, gp.nmeas, gp.ncon, solver=solver, backoff=backoff, timeout_s=timeout_s),
        name, band_hz)


def h2(P, nmeas=None, ncon=None, *, method="auto", solver=DEFAULT_SOLVER, timeout_s=DEFAULT_TIMEOUT_S,
       backoff=DEFAULT_BACKOFF, scaling="auto", name="", band_hz=None):
    """H2 output-feedback controller (strictly proper).

    ``achieved_norm`` is the closed-loop H2 norm from the controllability
    Gramian.  The Riccati route (``sb10hd``) makes no claim (``claimed_norm`` is
    ``None``); the LMI route claims its certified bound ``sqrt(trace Q)``.
    Requires ``D11 = 0``.

    Parameters
    ----------
    P : GeneralizedPlant or control.StateSpace
        The problem ``[w, u] -> [z, y]``.
    nmeas, ncon : int, optional
        Required with a plain ``StateSpace``.
    method : {"auto", "riccati", "lmi"}
        Synthesis route.
    solver : str
        cvxpy solver of the LMI route (default Clarabel).
    timeout_s : float
        Bound of each solver call (s).
    backoff : float
        Relative relaxation of the LMI optimum used to reconstruct the controller.
    scaling : {"auto", "none"}
        Numerical scaling of a plain ``StateSpace``.
    name : str
        Label of the design.
    band_hz : (float, float), optional
        Design band used by the default evaluation, Hz.

    Returns
    -------
    DesignResult
        The controller with its closed-loop H2 norm (``achieved_norm``) and the
        route's claim (``claimed_norm``).

    Raises
    ------
    PreconditionError
        A synthesis precondition fails (the message names it and the fix).
    SolverTimeoutError, SolverError, SynthesisError
    """
    timeout_s = _common(method, timeout_s, "h2")
    gp, P0, D22 = prepare(P, nmeas, ncon, "h2", scaling)
    return _design(
        "h2", gp, D22, method,
        lambda: h2_riccati(P0, gp.nmeas, gp.ncon, timeout_s=timeout_s),
        lambda: h2_lmi(P0, gp.nmeas, gp.ncon, solver=solver, backoff=backoff, timeout_s=timeout_s),
        name, band_hz)
