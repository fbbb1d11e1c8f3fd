"""The implementation an ECU runs: delay model, controller reduction, discretisation, the sampled loop.

A controller designed in continuous time runs on a processor that samples the
sensors every ``h = 1 / sample_rate_hz`` seconds, computes for ``delay_samples``
samples and holds its output constant between updates (a zero-order hold).
This module holds the generic pieces (state spaces and signal names only,
``docs/theory.md#implementation``):

1. :func:`delay_inputs`: the delay the continuous synthesis sees, a Pade
   approximation (:data:`PADE_ORDER`) of the effective delay
   ``(delay_samples + 1/2) h`` of the sampled loop (:func:`effective_delay_s`),
   in series with named plant inputs;
2. :func:`reduce_controller`: balanced truncation of the controller's stable
   part, the unstable part kept exactly, to an order or a Hankel-singular-value
   tolerance, with the discarded Hankel singular values and the error bound
   ``2 sum(discarded)`` (Glover 1984, Enns 1984);
3. :func:`discretize_controller`: Tustin's map pre-warped at a chosen frequency,
   then ``delay_samples`` unit delays on the outputs as extra states: one
   discrete ``control.StateSpace`` with ``dt`` and the controller's signal names;
4. :func:`sampled_plant`, :func:`sampled_loop`, :func:`sampled_margins`: the
   plant discretised exactly with a zero-order hold, closed with the discrete
   controller by signal names (:func:`~activemount.synthesis.loop.close_loop`),
   its stability on the unit circle and its margins up to the Nyquist frequency.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np
import scipy.linalg

from ..errors import ParameterError, SynthesisError
from ..results import Result, json_safe
from ..validation import check
from ._statespace import abcd
from .loop import close_loop, controller_signals, with_sensors
from .margins import loop_margins_on_grid

__all__ = [
    "PADE_ORDER",
    "DEFAULT_SAMPLE_RATE_HZ",
    "DEFAULT_DELAY_SAMPLES",
    "ReducedController",
    "ImplementationResult",
    "effective_delay_s",
    "pade_delay",
    "delay_inputs",
    "hankel_singular_values",
    "reduce_controller",
    "discretize_controller",
    "sampled_plant",
    "sampled_loop",
    "sampled_margins",
    "is_stable_discrete",
    "smallest_order",
    "implement_design",
]

#: Order of the Pade approximation of the loop's effective delay: its phase error is below 0.08 degrees up
#: to ``omega tau = 1`` and 2 degrees at ``omega tau = 2`` (order 1: 4.2 and 25 degrees), smaller than what
#: the half-sample model of the zero-order hold itself leaves out (its magnitude, ``sinc``).
PADE_ORDER = 2
#: Sample rate of the implementation when a design file gives none (Hz).
DEFAULT_SAMPLE_RATE_HZ = 2000.0
#: Computation delay when a design file gives none (samples).
DEFAULT_DELAY_SAMPLES = 1

_WHERE = "implementation"


def effective_delay_s(sample_rate_hz, delay_samples):
    """The delay a sampled loop adds: the computation delay plus half a sample for the zero-order hold.

    Parameters
    ----------
    sample_rate_hz : float
        Sample rate of the controller (Hz, > 0).
    delay_samples : int
        Computation delay in samples (>= 0).

    Returns
    -------
    float
        ``(delay_samples + 1/2) / sample_rate_hz`` in s.
    """
    fs = check("sample_rate_hz", sample_rate_hz, shape=(), positive=True, where=_WHERE)
    q = check("delay_samples", delay_samples, shape=(), integer=True, lower=0, where=_WHERE)
    return (q + 0.5) / fs


def pade_delay(delay_s, order=PADE_ORDER, name="delay"):
    """Pade approximation of a pure delay as a SISO state space (``control.pade``).

    Parameters
    ----------
    delay_s : float
        The delay (s, >= 0); 0 gives the identity.
    order : int
        Order of the approximation (>= 1).
    name : str

    Returns
    -------
    control.StateSpace
        ``order`` states, all-pass, unit gain at 0 Hz.
    """
    tau = check("delay_s", delay_s, shape=(), nonnegative=True, where=_WHERE)
    order = check("order", order, shape=(), integer=True, lower=1, where=_WHERE)
    if tau == 0:
        return control.ss([], [], [], [[1.0]], inputs=["in"], outputs=["out"], name=name)
    num, den = control.pade(tau, order)
    return control.ss(control.tf(num, den), inputs=["in"], outputs=["out"], name=name)


def delay_inputs(plant, inputs, delay_s, order=PADE_ORDER):
    """The plant seen through a Pade-approximated delay on the named inputs, signal names kept.

    Parameters
    ----------
    plant : control.StateSpace
        Continuous plant with named inputs and outputs.
    inputs : list of str
        Plant inputs to delay (the actuator commands).
    delay_s : float
        The delay (s; :func:`effective_delay_s` for a sampled loop).
    order : int
        Pade order per input (:data:`PADE_ORDER`).

    Returns
    -------
    control.StateSpace
        Same inputs, outputs and names; states: the plant's, then ``order`` per delayed input
        (``delay_<input>_x<k>``).
    """
    if not isinstance(plant, control.StateSpace) or not plant.isctime():
        raise ParameterError(f"{_WHERE}: the plant to delay must be a continuous control.StateSpace")
    labels = list(plant.input_labels)
    bad = [s for s in inputs if s not in labels]
    if bad:
        raise ParameterError(f"{_WHERE}: inputs {bad} to delay are not plant inputs ({labels})")
    A, B, C, D = abcd(plant)
    Ap, Bp, Cp, Dp = abcd(pade_delay(delay_s, order))
    n, k, m = A.shape[0], Ap.shape[0], len(inputs)
    N = n + m * k
    # Each delayed input j: u_j -> Pade (Ap, Bp, Cp, Dp) -> v_j, the plant's input j; v_j = Cp x_p + Dp u_j.
    An = np.zeros((N, N))
    An[:n, :n] = A
    Bn = np.zeros((N, plant.ninputs))
    Bn[:n] = B
    Cn = np.zeros((plant.noutputs, N))
    Cn[:, :n] = C
    Dn = D.copy()
    states = list(plant.state_labels)
    for i, s in enumerate(inputs):
        j = labels.index(s)
        r = slice(n + i * k, n + (i + 1) * k)
        states += [f"delay_{s}_x{q}" for q in range(k)]
        An[r, r] = Ap
        An[:n, r] = np.outer(B[:, j], Cp[0])
        Bn[:n, j] = B[:, j] * Dp[0, 0]
        Bn[r, j] = Bp[:, 0]
        Cn[:, r] = np.outer(D[:, j], Cp[0])
        Dn[:, j] = D[:, j] * Dp[0, 0]
    return control.ss(An, Bn, Cn, Dn, inputs=labels, outputs=list(plant.output_labels),
                      states=states if N else None, name=plant.name)


# ------------------------------------------------------------------ reduction
def _split_stable(A, B, C):
    """Similarity ``A = blockdiag(A_s, A_u)``: the open-left-half-plane part first, ordered Schur + Sylvester."""
    n = A.shape[0]
    T, Z, ns = scipy.linalg.schur(A, output="real", sort="lhp")
    if 0 < ns < n:
        # [I X; 0 I]^-1 T [I X; 0 I] is block diagonal when T11 X - X T22 = -T12.
        X = scipy.linalg.solve_sylvester(T[:ns, :ns], -T[ns:, ns:], -T[:ns, ns:])
        W = np.eye(n)
        W[:ns, ns:] = X
        Wi = np.eye(n)
        Wi[:ns, ns:] = -X
        Z, Zi = Z @ W, Wi @ Z.T
    else:
        Zi = Z.T
    At, Bt, Ct = Zi @ A @ Z, Zi @ B, C @ Z
    return ns, (At[:ns, :ns], Bt[:ns], Ct[:, :ns]), (At[ns:, ns:], Bt[ns:], Ct[:, ns:])


def _sqrt_factor(W):
    """A factor ``R`` with ``W = R R^T`` of a positive semidefinite Gramian (negative rounding clipped)."""
    W = 0.5 * (W + W.T)
    lam, U = np.linalg.eigh(W)
    return U * np.sqrt(np.clip(lam, 0.0, None))[None, :]


def _balanced_factors(A, B, C):
    """Hankel singular values and the square-root balancing factors of a stable ``(A, B, C)``."""
    Wc = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    Wo = scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C)
    Lc, Lo = _sqrt_factor(Wc), _sqrt_factor(Wo)
    U, s, Vt = np.linalg.svd(Lo.T @ Lc)
    return s, Lc, Lo, U, Vt


def hankel_singular_values(sys):
    """Hankel singular values of the stable part of a continuous system (largest first).

    Parameters
    ----------
    sys : control.StateSpace
        Continuous system; its poles in the closed right half plane are left out (the unstable part).

    Returns
    -------
    numpy.ndarray
        One value per state of the stable part.
    """
    A, B, C, _ = abcd(sys)
    if A.size == 0:
        return np.zeros(0)
    ns, (As, Bs, Cs), _ = _split_stable(A, B, C)
    return _balanced_factors(As, Bs, Cs)[0] if ns else np.zeros(0)


def smallest_order(controller):
    """The smallest order a balanced truncation of ``controller`` can reach: its unstable part, and at least 1.

    Parameters
    ----------
    controller : control.StateSpace
        Continuous controller.

    Returns
    -------
    int
    """
    A = abcd(controller)[0]
    if A.size == 0:
        return 0
    return max(1, int(np.sum(np.linalg.eigvals(A).real >= 0)))


@dataclass
class ReducedController(Result):
    """A controller reduced by balanced truncation of its stable part (``docs/theory.md#implementation``)."""

    controller: control.StateSpace
    """The reduced continuous controller, the full one's signal names."""
    full_order: int
    """States of the full controller."""
    order: int
    """States of the reduced controller."""
    unstable_states: int
    """States of the unstable part, kept exactly (the smallest order is ``max(1, unstable_states)``)."""
    hankel_singular_values: np.ndarray
    """Hankel singular values of the full controller's stable part, largest first."""
    hankel_discarded: np.ndarray
    """Those truncated."""
    error_bound: float
    """``2 sum(hankel_discarded)``: the bound on ``||K - K_r||_inf`` (Glover 1984, Enns 1984)."""

    def to_dict(self):
        """JSON data: orders, the Hankel singular values kept and discarded, the error bound."""
        return json_safe(dict(full_order=self.full_order, order=self.order, unstable_states=self.unstable_states,
                              hankel_singular_values=list(self.hankel_singular_values),
                              hankel_discarded=list(self.hankel_discarded), error_bound=self.error_bound))

    def summary(self):
        """The reduction in words."""
        s = self.hankel_singular_values
        rel = self.error_bound / s[0] if s.size and s[0] > 0 else 0.0
        return (f"balanced truncation {self.full_order} -> {self.order} states ({self.unstable_states} unstable kept); "
                f"discarded Hankel singular values sum to {self.error_bound / 2:.3g} (error bound "
                f"||K - K_r||_inf <= {self.error_bound:.3g}, {rel:.3g} of the largest)")

    def plot(self, ax=None):
        """Hankel singular values, kept and discarded; returns the Figure."""
        import matplotlib.pyplot as plt

        if ax is None:
            _fig, ax = plt.subplots()
        s = self.hankel_singular_values
        k = self.order - self.unstable_states
        ax.semilogy(np.arange(1, k + 1), s[:k], "o", label="kept")
        ax.semilogy(np.arange(k + 1, s.size + 1), s[k:], "x", label="discarded")
        ax.set_xlabel("index")
        ax.set_ylabel("Hankel singular value")
        ax.legend()
        return ax.figure


def reduce_controller(controller, order=None, tol=None, *, where=_WHERE):
    """Balanced truncation of the stable part of a controller; the unstable part is kept exactly.

    Parameters
    ----------
    controller : control.StateSpace
        Continuous controller (``u = K y``).
    order : int, optional
        States of the reduced controller (``>= max(1, unstable states)``, at most the full order).
    tol : float, optional
        Instead of ``order``: discard the Hankel singular values below ``tol`` times the largest
        (``0 < tol < 1``).  Neither: the non-minimal states only (below ``1e-10`` relative).
    where : str
        Prefix of the messages (a design file and its table).

    Returns
    -------
    ReducedController

    Raises
    ------
    ParameterError
        ``order`` below the unstable part (balanced truncation cannot remove an unstable pole: the message
        gives the smallest allowed order), above the full order, or both ``order`` and ``tol``.
    """
    if not isinstance(controller, control.StateSpace) or not controller.isctime():
        raise ParameterError(f"{where}: the controller to reduce must be a continuous control.StateSpace")
    if order is not None and tol is not None:
        raise ParameterError(f"{where}: give 'order' or 'reduction_tol', not both")
    A, B, C, D = abcd(controller)
    n = A.shape[0]
    lowest = smallest_order(controller)
    if order is not None:
        order = check("order", order, shape=(), integer=True, where=where)
        if order < lowest:
            raise ParameterError(f"{where}: key 'order' = {order} violates the rule: order >= the controller's "
                                 f"unstable part and >= 1; balanced truncation keeps unstable poles, and this "
                                 f"controller has {lowest if lowest > 1 else 'at most 1'} of them: the smallest "
                                 f"allowed order is {lowest}")
        if order > n:
            raise ParameterError(f"{where}: key 'order' = {order} violates the rule: at most the controller's "
                                 f"{n} states")
    if tol is not None:
        tol = check("reduction_tol", tol, shape=(), positive=True, where=where)
        if not tol < 1:
            raise ParameterError(f"{where}: key 'reduction_tol' = {tol!r} violates the rule: 0 < tol < 1 (relative "
                                 "to the largest Hankel singular value)")
    if n == 0:
        return ReducedController(controller, 0, 0, 0, np.zeros(0), np.zeros(0), 0.0)
    ns, (As, Bs, Cs), (Au, Bu, Cu) = _split_stable(A, B, C)
    nu = n - ns
    if ns:
        s, Lc, Lo, U, Vt = _balanced_factors(As, Bs, Cs)
    else:
        s = np.zeros(0)
    if order is not None:
        k = order - nu
    else:
        rel = 1e-10 if tol is None else tol
        k = int(np.sum(s > rel * s[0])) if s.size and s[0] > 0 else 0
        k = max(k, lowest - nu)
    k = min(k, ns)
    if k > 0:
        sk = s[:k]
        if sk[-1] <= 0:
            raise ParameterError(f"{where}: the controller's stable part has only "
                                 f"{int(np.sum(s > 0))} non-zero Hankel singular values; order {k + nu} cannot be "
                                 "balanced")
        Tl = (U[:, :k] / np.sqrt(sk)[None, :]).T @ Lo.T
        Tr = Lc @ Vt[:k].T / np.sqrt(sk)[None, :]
        Ar, Br, Cr = Tl @ As @ Tr, Tl @ Bs, Cs @ Tr
    else:
        Ar, Br, Cr = np.zeros((0, 0)), np.zeros((0, B.shape[1])), np.zeros((C.shape[0], 0))
    Ak = scipy.linalg.block_diag(Ar, Au) if nu else Ar
    Bk = np.vstack([Br, Bu])
    Ck = np.hstack([Cr, Cu])
    r = Ak.shape[0]
    K = control.ss(Ak.reshape(r, r), Bk.reshape(r, B.shape[1]), Ck.reshape(C.shape[0], r), D,
                   inputs=list(controller.input_labels), outputs=list(controller.output_labels),
                   states=[f"xr{i}" for i in range(r)] if r else None, name=controller.name)
    disc = s[k:]
    return ReducedController(K, n, r, nu, s, disc, float(2 * disc.sum()))


# ------------------------------------------------------------------ discretisation
def discretize_controller(controller, sample_rate_hz, delay_samples=DEFAULT_DELAY_SAMPLES, *, prewarp_hz=None,
                          name="implementation"):
    """The discrete controller an ECU runs: Tustin's map, then ``delay_samples`` unit delays on the outputs.

    Parameters
    ----------
    controller : control.StateSpace
        Continuous controller ``u = K y`` with named signals.
    sample_rate_hz : float
        Sample rate (Hz, > 0); ``dt = 1 / sample_rate_hz``.
    delay_samples : int
        Computation delay (samples, >= 0): the command computed from the sample at ``k`` is applied at
        ``k + delay_samples``.
    prewarp_hz : float, optional
        Frequency (Hz, below the Nyquist frequency) where the discrete controller's response equals the
        continuous one exactly (default: none, plain Tustin).
    name : str

    Returns
    -------
    control.StateSpace
        Discrete (``dt = 1 / sample_rate_hz``), inputs and outputs named as ``controller``'s; states: the
        controller's, then ``delay_samples`` per output (``delay_<output>_z<k>``).
    """
    fs = check("sample_rate_hz", sample_rate_hz, shape=(), positive=True, where=_WHERE)
    q = check("delay_samples", delay_samples, shape=(), integer=True, lower=0, where=_WHERE)
    if not isinstance(controller, control.StateSpace) or not controller.isctime():
        raise ParameterError(f"{_WHERE}: the controller to discretise must be a continuous control.StateSpace")
    h = 1.0 / fs
    kw = {}
    if prewarp_hz is not None:
        fp = check("prewarp_hz", prewarp_hz, shape=(), positive=True, upper=0.5 * fs, where=_WHERE)
        if fp >= 0.5 * fs:
            raise ParameterError(f"{_WHERE}: prewarp_hz = {fp:g} must lie below the Nyquist frequency {0.5 * fs:g} Hz")
        kw["prewarp_frequency"] = 2 * np.pi * fp
    if controller.nstates:
        Kd = control.c2d(controller, h, method="tustin", **kw)
        A, B, C, D = abcd(Kd)
    else:
        A, B, C, D = abcd(controller)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    states = [f"xk{i}" for i in range(n)]
    if q:
        # Shift register per output: d_1' = v, d_j' = d_{j-1}, u = d_q; v = C x + D y the undelayed command.
        nd = q * p
        S = np.zeros((nd, nd))
        for i in range(p):
            for j in range(1, q):
                S[i * q + j, i * q + j - 1] = 1.0
        E1 = np.zeros((nd, p))
        Eq = np.zeros((p, nd))
        for i in range(p):
            E1[i * q, i] = 1.0
            Eq[i, i * q + q - 1] = 1.0
        A = np.block([[A, np.zeros((n, nd))], [E1 @ C, S]])
        B = np.vstack([B, E1 @ D])
        C = np.hstack([np.zeros((p, n)), Eq])
        D = np.zeros((p, m))
        states += [f"delay_{o}_z{j + 1}" for o in controller.output_labels for j in range(q)]
    N = A.shape[0]
    return control.ss(A.reshape(N, N), B.reshape(N, m), C.reshape(p, N), D.reshape(p, m), h,
                      inputs=list(controller.input_labels), outputs=list(controller.output_labels),
                      states=states if N else None, name=name)


# ------------------------------------------------------------------ the sampled loop
def sampled_plant(plant, sample_rate_hz, *, state_scale=None):
    """The plant discretised exactly with a zero-order hold on every input (``control.c2d(..., 'zoh')``).

    Parameters
    ----------
    plant : control.StateSpace
        Continuous plant with named signals.
    sample_rate_hz : float
        Sample rate (Hz, > 0).
    state_scale : array_like, optional
        Diagonal similarity of the plant's states first (``x = diag(state_scale) x_s``; the same
        input/output map, better conditioned).

    Returns
    -------
    control.StateSpace
        Discrete, ``dt = 1 / sample_rate_hz``, the plant's signal names.
    """
    fs = check("sample_rate_hz", sample_rate_hz, shape=(), positive=True, where=_WHERE)
    if not isinstance(plant, control.StateSpace) or not plant.isctime():
        raise ParameterError(f"{_WHERE}: the plant to sample must be a continuous control.StateSpace")
    A, B, C, D = abcd(plant)
    n = A.shape[0]
    if state_scale is not None:
        d = np.asarray(state_scale, float)
        if d.shape != (n,) or not np.all(d > 0):
            raise ParameterError(f"{_WHERE}: state_scale must hold {n} positive numbers")
        A, B, C = A * (1 / d)[:, None] * d[None, :], B / d[:, None], C * d[None, :]
    h = 1.0 / fs
    m = B.shape[1]
    if n:
        # exp([[A, B], [0, 0]] h) = [[Ad, Bd], [0, I]]: the exact zero-order-hold sampling.
        M = scipy.linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * h)
        A, B = M[:n, :n], M[:n, n:]
    return control.ss(A, B, C, D, h, inputs=list(plant.input_labels), outputs=list(plant.output_labels),
                      states=list(plant.state_labels) if n else None, name=plant.name)


def _as_sampled(plant, controller_d, state_scale):
    if not isinstance(controller_d, control.StateSpace) or controller_d.isctime() or controller_d.dt is True:
        raise ParameterError(f"{_WHERE}: the controller must be a discrete control.StateSpace with a sample "
                             "time dt (discretize_controller)")
    fs = 1.0 / float(controller_d.dt)
    if plant.isctime():
        return sampled_plant(plant, fs, state_scale=state_scale)
    if not np.isclose(float(plant.dt), float(controller_d.dt), rtol=1e-12):
        raise ParameterError(f"{_WHERE}: the sampled plant's dt = {plant.dt} differs from the controller's "
                             f"{controller_d.dt}")
    return plant


def sampled_loop(plant, controller_d, inputs=None, outputs=None, *, state_scale=None, name="sampled_loop"):
    """The sampled closed loop: the plant (ZOH-sampled) and the discrete controller, connected by names.

    Parameters
    ----------
    plant : control.StateSpace
        The physical plant, continuous (sampled here with a zero-order hold at the controller's ``dt``)
        or already discrete with the controller's ``dt``; a perturbed plant is closed the same way.
    controller_d : control.StateSpace
        Discrete controller (:func:`discretize_controller`), inputs and outputs named after plant signals.
    inputs, outputs : list of str, optional
        As :func:`~activemount.synthesis.loop.close_loop`.
    state_scale : array_like, optional
        Diagonal similarity of a continuous plant's states before sampling.
    name : str

    Returns
    -------
    control.StateSpace
        Discrete closed loop ``inputs -> outputs`` (``dt`` of the controller); its frequency response at
        ``z = exp(j omega dt)``, its poles inside the unit circle when stable (:func:`is_stable_discrete`).
    """
    Pd = _as_sampled(plant, controller_d, state_scale)
    return close_loop(Pd, controller_d, inputs=inputs, outputs=outputs, name=name)


def is_stable_discrete(sys, rtol=1e-12):
    """True when every pole of a discrete system lies strictly inside the unit circle.

    Parameters
    ----------
    sys : control.StateSpace
        Discrete system.
    rtol : float
        Margin: ``|z| < 1 - rtol``.

    Returns
    -------
    bool
    """
    A = abcd(sys)[0]
    return bool(A.size == 0 or np.max(np.abs(np.linalg.eigvals(A))) < 1 - rtol)


def sampled_margins(plant, controller_d, *, state_scale=None, points=2000, f_low_hz=None):
    """Margins of the sampled loop broken at the plant input, ``L = -K_d G_d`` on the unit circle up to Nyquist.

    Parameters
    ----------
    plant : control.StateSpace
        The physical plant (continuous: sampled with a zero-order hold; or discrete with the controller's dt).
    controller_d : control.StateSpace
        Discrete controller.
    state_scale : array_like, optional
        State scaling of a continuous plant before sampling.
    points : int
        Points of the log grid from ``f_low_hz`` to just below the Nyquist frequency.
    f_low_hz : float, optional
        Lowest frequency (default: a hundredth of the slowest loop pole's frequency, at most 0.1 Hz).

    Returns
    -------
    dict
        :func:`~activemount.synthesis.margins.loop_margins_on_grid` figures (disk margin, modulus margin
        ``1 / max sigma(S)``, classical margins of a SISO loop) and ``nyquist_hz``.
    """
    Pd = _as_sampled(plant, controller_d, state_scale)
    sig = controller_signals(Pd, controller_d, where=_WHERE)
    A, B, C, D = abcd(Pd)
    labels_in, labels_out = list(Pd.input_labels), list(Pd.output_labels)
    iu = [labels_in.index(s) for s in sig["actuators"]]
    rows_c, rows_d = [], []
    for s in controller_d.input_labels:  # a measured reference does not close a loop: its row is zero
        if s in labels_out:
            i = labels_out.index(s)
            rows_c.append(C[i])
            rows_d.append(D[i, iu])
        else:
            rows_c.append(np.zeros(A.shape[0]))
            rows_d.append(np.zeros(len(iu)))
    h = float(controller_d.dt)
    G = control.ss(A, B[:, iu], np.array(rows_c).reshape(len(rows_c), A.shape[0]), np.array(rows_d), h)
    Kd = control.ss(*abcd(controller_d), h)
    L = -(Kd * G)
    nyq = 0.5 / h
    if f_low_hz is None:
        lam = np.linalg.eigvals(abcd(L)[0]) if L.nstates else np.array([1.0])
        s = np.log(lam[np.abs(lam) > 0].astype(complex)) / h
        f_low_hz = min(0.1, float(np.min(np.abs(s))) / (2 * np.pi) / 100) if s.size else 0.1
        f_low_hz = max(f_low_hz, 1e-4)
    omega = 2 * np.pi * np.geomspace(f_low_hz, nyq * (1 - 1e-6), int(points))
    out = loop_margins_on_grid(L, omega, siso=len(iu) == 1)
    out["nyquist_hz"] = nyq
    return out


# ------------------------------------------------------------------ the result
@dataclass
class ImplementationResult(Result):
    """The discrete controller an ECU runs and its sampled loop, judged against the continuous design.

    :attr:`controller` is what :attr:`DesignResult.implementation
    <activemount.synthesis.DesignResult.implementation>` returns.
    """

    controller: control.StateSpace
    """The discrete controller (``dt = 1 / sample_rate_hz``; the delay in its states), the continuous
    controller's signal names."""
    plant: control.StateSpace
    """The physical plant the sampled loop is formed with (continuous, without the delay approximation)."""
    sample_rate_hz: float
    """Sample rate (Hz)."""
    delay_samples: int
    """Computation delay (samples)."""
    reduction: ReducedController
    """The balanced truncation (orders, Hankel singular values, error bound)."""
    prewarp_hz: float | None = None
    """Frequency (Hz) where Tustin's map is exact (``None``: plain Tustin)."""
    pade_order: int = PADE_ORDER
    """Order of the delay approximation the synthesis saw."""
    stable: bool = None
    """True when every pole of the sampled loop lies inside the unit circle."""
    max_pole_modulus: float = None
    """The largest ``|z|`` of the sampled loop's poles."""
    margins: dict = field(default_factory=dict)
    """Margins of the sampled loop (:func:`sampled_margins`)."""
    evaluation: object = None
    """:class:`~activemount.synthesis.ClosedLoopEvaluation` of the sampled loop, worst amplification up to
    the Nyquist frequency."""
    continuous_evaluation: object = None
    """The same figures of the full continuous controller on the plant with the delay approximation."""
    continuous_margins: dict = field(default_factory=dict)
    """Margins of the continuous design (``DesignResult.margins``)."""

    @property
    def order(self):
        """States of the discrete controller (the reduced controller's and the delay's)."""
        return int(self.controller.nstates)

    @property
    def nyquist_hz(self):
        """Half the sample rate (Hz)."""
        return 0.5 * self.sample_rate_hz

    @property
    def hankel_discarded(self):
        """Hankel singular values the reduction discarded."""
        return self.reduction.hankel_discarded

    def difference(self):
        """Continuous against implemented: band reduction and worst amplification (dB) and their differences.

        Returns
        -------
        dict
            ``band_hz``, ``reduction_db`` and ``worst_amplification_db`` (each ``{"continuous", "implemented",
            "difference"}``, implemented minus continuous), ``worst_amplification_hz`` of both.
        """
        ev, ec = self.evaluation, self.continuous_evaluation
        if ev is None or ec is None:
            return {}
        b = ev.bands_hz[0]
        red = dict(continuous=float(ec.band_reduction_db[b]), implemented=float(ev.band_reduction_db[b]))
        amp = dict(continuous=float(ec.worst_amplification_db), implemented=float(ev.worst_amplification_db))
        for d in (red, amp):
            d["difference"] = d["implemented"] - d["continuous"]
        return dict(band_hz=list(b), reduction_db=red, worst_amplification_db=amp,
                    worst_amplification_hz=dict(continuous=float(ec.worst_amplification_hz),
                                                implemented=float(ev.worst_amplification_hz)))

    def to_dict(self):
        """JSON data: sampling, delay, orders, Hankel figures, stability, margins, the sampled loop's figures."""
        scalar = (int, float, np.floating, str)
        return json_safe(dict(
            sample_rate_hz=self.sample_rate_hz, nyquist_hz=self.nyquist_hz, delay_samples=self.delay_samples,
            effective_delay_s=(self.delay_samples + 0.5) / self.sample_rate_hz, pade_order=self.pade_order,
            discretisation="tustin" + ("" if self.prewarp_hz is None else f", pre-warped at {self.prewarp_hz:g} Hz"),
            prewarp_hz=self.prewarp_hz, order=self.order, reduced_order=self.reduction.order,
            reduction=self.reduction.to_dict(), stable=self.stable, max_pole_modulus=self.max_pole_modulus,
            margins={k: v for k, v in self.margins.items() if isinstance(v, scalar)},
            continuous_margins={k: v for k, v in self.continuous_margins.items() if isinstance(v, scalar)},
            difference=self.difference(),
            evaluation=None if self.evaluation is None else self.evaluation.to_dict()))

    def _display_facts(self):
        """Sampling, delay, order and the sampled loop's stability."""
        return [(None, f"{self.sample_rate_hz:g} Hz, {self.delay_samples} sample delay"),
                ("states", f"{self.order}"), ("sampled loop", "stable" if self.stable else "UNSTABLE")]

    def summary(self):
        """The implementation in words, with the continuous design beside it."""
        lines = [f"implementation: discrete, {self.sample_rate_hz:g} Hz (Nyquist {self.nyquist_hz:g} Hz), "
                 f"{self.delay_samples} sample(s) of computation delay, {self.order} states "
                 f"({self.reduction.order} controller + {self.order - self.reduction.order} delay)",
                 f"  {self.reduction.summary()}",
                 "  Tustin" + ("" if self.prewarp_hz is None else f" pre-warped at {self.prewarp_hz:g} Hz")
                 + f"; the synthesis saw the delay {1e3 * (self.delay_samples + 0.5) / self.sample_rate_hz:.3g} ms "
                 f"(order-{self.pade_order} Pade)",
                 f"  sampled loop       {'stable' if self.stable else 'UNSTABLE'}, max |z| {self.max_pole_modulus:.6f}"]
        mm = self.margins.get("modulus_margin")
        if mm is not None:
            cm = self.continuous_margins.get("modulus_margin", self.continuous_margins.get("stability_margin"))
            lines.append(f"  modulus margin     {mm:.3g} (continuous design {cm:.3g})" if cm is not None
                         else f"  modulus margin     {mm:.3g}")
        dm = self.margins.get("disk_margin")
        if dm is not None:
            lines.append(f"  disk margin        {dm:.3g}")
        d = self.difference()
        if d:
            r, a = d["reduction_db"], d["worst_amplification_db"]
            lo, hi = d["band_hz"]
            lines.append(f"  reduction {lo:g}-{hi:g} Hz: implemented {r['implemented']:.2f} dB, continuous "
                         f"{r['continuous']:.2f} dB ({r['difference']:+.2f} dB)")
            at_hz = d["worst_amplification_hz"]["implemented"]
            lines.append(f"  worst amplification up to {self.nyquist_hz:g} Hz: implemented {a['implemented']:+.2f} dB "
                         f"at {at_hz:.4g} Hz, continuous {a['continuous']:+.2f} dB ({a['difference']:+.2f} dB)")
        if self.evaluation is not None:
            for v in self.evaluation.violations:
                lines.append(f"  violation: {v}")
        return "\n".join(lines)

    def plot(self, ax=None, **kwargs):
        """The sampled loop's evaluation (forces with and without control, amplification, stroke); the Figure."""
        return self.evaluation.plot(ax=ax, **kwargs)


def implement_design(result, plant, *, sample_rate_hz=DEFAULT_SAMPLE_RATE_HZ, delay_samples=DEFAULT_DELAY_SAMPLES,
                     order=None, reduction_tol=None, prewarp_hz=None, where=_WHERE):
    """Reduce, discretise and judge a design's controller on the sampled loop; attach the result to it.

    Parameters
    ----------
    result : DesignResult
        The continuous design (synthesised on the plant with :func:`delay_inputs` for this sampling and delay).
    plant : control.StateSpace
        The physical plant without the delay approximation (sampled here with a zero-order hold).
    sample_rate_hz : float
        Sample rate (Hz).
    delay_samples : int
        Computation delay (samples, >= 0).
    order, reduction_tol : int or float, optional
        Order of the reduced controller, or the relative Hankel tolerance (:func:`reduce_controller`).
    prewarp_hz : float, optional
        Tustin's pre-warping frequency (default: the top of the design band, when it lies below Nyquist).
    where : str
        Prefix of the messages (the design file's table).

    Returns
    -------
    ImplementationResult
        Also set as ``result.implementation_result``; ``result.implementation`` is its controller.
    """
    fs = check("sample_rate_hz", sample_rate_hz, shape=(), positive=True, where=where)
    band = result.band_hz
    if prewarp_hz is None and band is not None and band[1] < 0.5 * fs:
        prewarp_hz = float(band[1])
    red = reduce_controller(result.controller, order=order, tol=reduction_tol, where=where)
    Kd = discretize_controller(red.controller, fs, delay_samples, prewarp_hz=prewarp_hz,
                               name=f"{result.controller.name or 'controller'} implementation")
    gp = result.generalized_plant
    n = plant.nstates
    d = np.asarray(gp.state_scale[:n]) if gp.plant is not None and n else None
    # the loop through the design's sensors (their states last, unscaled); the implementation reads true names
    loop_plant, loop_K = with_sensors(plant, Kd, getattr(gp, "sensors", None))
    if d is not None:
        d = np.concatenate([d, np.ones(loop_plant.nstates - n)])
    cl = sampled_loop(loop_plant, loop_K, state_scale=d)
    zmax = float(np.max(np.abs(np.linalg.eigvals(abcd(cl)[0])))) if cl.nstates else 0.0
    impl = ImplementationResult(controller=Kd, plant=plant, sample_rate_hz=fs, delay_samples=int(delay_samples),
                                reduction=red, prewarp_hz=prewarp_hz, stable=zmax < 1 - 1e-12,
                                max_pole_modulus=zmax, continuous_margins=dict(result.margins))
    if not impl.stable:
        raise SynthesisError(f"{where}: the sampled loop at {fs:g} Hz with {int(delay_samples)} sample(s) of delay and "
                             f"the {Kd.nstates}-state implementation is unstable (a pole at |z| = {zmax:.6g} >= 1); "
                             "raise sample_rate_hz, lower delay_samples or raise order")
    impl.margins = sampled_margins(loop_plant, loop_K, state_scale=d)
    result.implementation_result = impl
    wide = (0.5, 0.5 * fs)
    impl.evaluation = result.evaluate(loop="sampled", amplification_band_hz=wide)
    impl.continuous_evaluation = result.evaluate(loop="continuous", amplification_band_hz=wide)
    return impl
