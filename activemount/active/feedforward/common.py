"""What the engine-order feedforward algorithms share: the sampled plant, actuators, error signals, stroke caps.

The time-domain simulation discretises the plant exactly for piecewise-linear
inputs (first-order hold: the matrix exponential,
``scipy.signal.cont2discrete``) and runs the torque path in large blocks and
the controlled path in short blocks with precomputed block matrices: exact and
vectorised.  The torque is sampled and held linearly like the command; at 32
samples per cycle the hold's gain is ``sinc^2(1/32) = 0.997`` at the order
frequency, so a time-domain result differs from the continuous-time harmonic
one by a few hundredths of a dB.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import ActiveMountWarning, ParameterError, SolverError
from ...validation import check
from ..engine import Engine, OrderTorque
from ..sinusoidal import _objective

__all__ = [
    "sample_rate_rule",
    "FxLMSDivergenceError",
    "FxLMSDivergenceWarning",
    "DEFAULT_STEP_SIZE",
    "SAMPLES_PER_CYCLE",
]

#: Default normalised step size: the error's time constant is ``1 / step_size`` = 10 order cycles.
DEFAULT_STEP_SIZE = 0.1


#: Samples per cycle of the highest order frequency in the default sample rate (at least 1 kHz).
SAMPLES_PER_CYCLE = 32


#: Torque-path block length (samples): the uncontrolled response is computed in blocks this long
#: (cost per sample grows with the block, Python overhead per block falls: 64 is the quickest here).
_TORQUE_BLOCK = 64


class FxLMSDivergenceError(SolverError):
    """The filtered-x LMS adaptation diverged (the error grew beyond the passive level)."""


class FxLMSDivergenceWarning(ActiveMountWarning):
    """The adaptation diverged and was switched off (``on_divergence="stop"``)."""


def sample_rate_rule(f_max_hz):
    """Default sample rate (Hz): ``SAMPLES_PER_CYCLE`` samples per cycle of ``f_max_hz``, at least 1 kHz.

    Rounded up to a multiple of 100 Hz.  At 32 samples per cycle the hold's
    gain at the order frequency is ``sinc^2(1/32) = 0.997``.

    Parameters
    ----------
    f_max_hz : float
        Highest order frequency of the run, Hz.

    Returns
    -------
    float
        Sample rate, Hz.

    Examples
    --------
    >>> sample_rate_rule(30.0), sample_rate_rule(200.0)
    (1000.0, 6400.0)
    """
    f = check("f_max_hz", f_max_hz, shape=(), positive=True)
    return float(max(1000.0, math.ceil(SAMPLES_PER_CYCLE * f / 100.0 - 1e-9) * 100.0))


# ----------------------------------------------------------------------------- shared set-up
def _amplitude_function(torque_nm, order):
    """``rpm -> torque amplitude (N m)`` of the order from a number, an (rpm, amplitude) table or an Engine."""
    if isinstance(torque_nm, Engine):
        tab = torque_nm.table(order)
        return tab.amplitude, f"engine {torque_nm.name!r}, order {order:g}"
    if isinstance(torque_nm, OrderTorque):
        return torque_nm.amplitude, f"table of order {torque_nm.order:g}"
    if isinstance(torque_nm, (tuple, list)) and len(torque_nm) == 2:
        tab = OrderTorque(order, torque_nm[0], torque_nm[1])
        return tab.amplitude, "(rpm, amplitude) table"
    T0 = check("torque_nm", torque_nm, shape=(), positive=True)
    return (lambda rpm: np.full(np.shape(rpm), T0)), f"{T0:g} N m"


def _actuators(system):
    """Every actuator input of the system (each one is driven)."""
    active = [n for n, _ in system.active_inputs]
    if not active:
        raise ParameterError(f"system {system.name!r} has no active mount: no actuator for feedforward control")
    return active


def _errors(system, outputs):
    names, weights = _objective(system, outputs)
    if not np.all(weights == 1.0):
        raise ParameterError("outputs: the filtered-x LMS weights every error signal equally; give a list of "
                             "plant outputs")
    if len(set(names)) != len(names):
        raise ParameterError("outputs: each error signal once")
    return names


def _stroke_caps(lims, actuators):
    by = {lim.input: lim for lim in lims}
    return [by[a].stroke_limit_m for a in actuators]


def _stroke_only(lims, actuators):
    """The limits dict of a stroke-only bound with the same stroke caps (what the projection enforces)."""
    caps = _stroke_caps(lims, actuators)
    return {a: {"stroke_limit_m": c, "cavitation": False, "force_limit_n": None} for a, c in zip(actuators, caps)}


def _check_common(order, secondary_path_error_deg, leakage):
    n = check("order", order, shape=(), positive=True)
    theta = check("secondary_path_error_deg", secondary_path_error_deg, shape=())
    beta = check("leakage", leakage, shape=(), nonnegative=True)
    return n, theta, beta


# ----------------------------------------------------------------------------- discrete plant
def _discrete(system, rows, inputs, fs):
    """First-order-hold (triangle-hold) discretisation of the plant restricted to ``rows`` and ``inputs``.

    Exact for inputs linear between samples: with ``Phi = e^{A T}``,
    ``G1 = int_0^T e^{A s} ds B`` and ``G2 = int_0^T e^{A s} (T - s) / T ds B``
    (one matrix exponential), the state ``xi = x - G2 u`` obeys
    ``xi+ = Phi xi + (G1 + (Phi - I) G2) u`` and ``y = C xi + (D + C G2) u``
    (the same matrices as ``scipy.signal.cont2discrete(..., method="foh")``).

    Returns
    -------
    Ad, Bd, Cd, Dd, G2 : ndarray
        ``G2`` sets the initial state of a run from rest: ``xi_0 = -G2 u_0``.
    """
    import scipy.linalg

    P = system.plant()
    A, B, C, D = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C, P.D))
    iu = [list(P.input_labels).index(n) for n in inputs]
    io = [list(P.output_labels).index(n) for n in rows]
    B, C, D = B[:, iu], C[io], D[np.ix_(io, iu)]
    n, m, T = A.shape[0], B.shape[1], 1.0 / fs
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * T
    M[:n, n:n + m] = B * T
    M[n:n + m, n + m:] = np.eye(m)
    E = scipy.linalg.expm(M)
    Phi, G1, G2 = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
    return Phi, G1 + (Phi - np.eye(n)) @ G2, C, D + C @ G2, G2


class _BlockSim:
    """Exact block simulation of ``x+ = A x + B u``, ``y = C x + D u`` for blocks of ``L`` samples."""

    def __init__(self, A, B, C, D, L):
        n, nu = B.shape
        ny = C.shape[0]
        self.L, self.n, self.nu, self.ny = L, n, nu, ny
        powers = [np.eye(n)]
        for _ in range(L):
            powers.append(A @ powers[-1])
        # Markov parameters h_0 = D, h_k = C A^(k-1) B.
        h = [D] + [C @ powers[k - 1] @ B for k in range(1, L)]
        self.obs = np.vstack([C @ powers[k] for k in range(L)])                       # (L ny, n)
        toe = np.zeros((L, ny, L, nu))
        for k in range(L):
            for i in range(k + 1):
                toe[k, :, i, :] = h[k - i]
        self.toe = toe.reshape(L * ny, L * nu)
        self.AL = powers[L]
        self.ctr = np.hstack([powers[L - 1 - i] @ B for i in range(L)])                # (n, L nu)
        # One matrix-vector product per block: [y; x_next] = M [x; u].
        self.M = np.block([[self.obs, self.toe], [self.AL, self.ctr]])

    def run(self, x, u):
        """Responses ``(m, ny)`` to inputs ``u`` ``(m, nu)`` with ``m <= L`` from state ``x``; the next state."""
        m = u.shape[0]
        if m == self.L:
            v = self.M @ np.concatenate([x, u.reshape(-1)])
            return v[:m * self.ny].reshape(m, self.ny), v[m * self.ny:]
        uf = u.reshape(-1)
        y = (self.obs[:m * self.ny] @ x + self.toe[:m * self.ny, :m * self.nu] @ uf).reshape(m, self.ny)
        return y, None


def _simulate_open(Ad, Bd, Cd, Dd, u, x0=None):
    """Response ``(ny, N)`` of the discrete system to inputs ``u`` ``(N, nu)`` from state ``x0``, in exact blocks."""
    N = u.shape[0]
    L = min(_TORQUE_BLOCK, N)
    sim = _BlockSim(Ad, Bd, Cd, Dd, L)
    x = np.zeros(Ad.shape[0]) if x0 is None else np.asarray(x0, dtype=float)
    y = np.empty((N, Cd.shape[0]))
    for k0 in range(0, N, L):
        blk = u[k0:k0 + L]
        y[k0:k0 + blk.shape[0]], x = sim.run(x, blk)
    return y.T


def _dfrf(Ad, Bd, Cd, Dd, f_hz, fs):
    """Frequency response of the discrete system at ``f_hz``: ``(n_freq, ny, nu)``."""
    z = np.exp(2j * np.pi * np.asarray(f_hz, float) / fs)
    n = Ad.shape[0]
    M = z[:, None, None] * np.eye(n)[None] - Ad[None]
    X = np.linalg.solve(M, np.broadcast_to(Bd.astype(complex), (z.size,) + Bd.shape))
    return np.einsum("yn,fnu->fyu", Cd, X) + Dd[None]
