"""Engine-order feedforward: filtered-x LMS in the time domain and its harmonic steady state.

Each actuator command is a sinusoid locked to the crank angle ``phi``::

    u_j(t) = Re(W_j e^{j n phi(t)}) = w_c cos(n phi) + w_s sin(n phi),   W_j = w_c - j w_s

with one complex weight per actuator and order.  The reference ``e^{j n phi}``
comes from the crank (or ignition) signal, so the controller needs no
disturbance measurement; the weights adapt to minimise the sum of squared
error signals ``e`` (plant outputs, e.g. transmitted forces) with the
filtered-x LMS algorithm (Widrow and Stearns 1985; Kuo and Morgan 1996;
Elliott 2001)::

    W <- W - mu_k (G^H(f_k) sum_k e_k e^{-j n phi_k} + beta lambda W)  then  W <- P(W)

``G^`` is the controller's model of the secondary path (errors per command)
at the current order frequency, from the sampled plant, rotated by
``secondary_path_error_deg`` to test robustness.  Normalisation:
``mu = 2 alpha f / (fs lambda)`` with ``lambda`` the largest eigenvalue of
``G^H G^``, so that with an exact model the error converges with a time
constant of ``1 / alpha`` order cycles (``alpha = step_size``) whatever the
speed and the plant gain.  ``beta`` (``leakage``) is a dimensionless leakage;
``P`` projects each weight onto its stroke disc ``|x_A / u| |W_j| <= S_j`` so
the weights never wind up against the stroke limit.

The averaged (harmonic) algorithm ``W <- P(W - mu' (G^H (D + G W) + beta lambda W))``
has the fixed point :func:`harmonic_fxlms` computes without simulating: with
an exact or a uniformly phase-rotated model and no leakage, the least-squares
optimum (the stroke-limited one under projection with an exact model); it is
stable if every eigenvalue of ``G^H G + beta lambda I`` has a positive real part,
for one actuator ``cos(theta) > -beta``: a model phase error below 90 degrees.

The time-domain simulation discretises the plant exactly for piecewise-linear
inputs (first-order hold: the matrix exponential, ``scipy.signal.cont2discrete``)
and runs the torque path in large blocks and the controlled path in short
blocks (weights updated once per block) with precomputed block matrices: exact
and vectorised.  ``docs/theory.md#fxlms``.

The torque is sampled and held linearly like the command; at 32 samples per
cycle the hold's gain is ``sinc^2(1/32) = 0.997`` at the order frequency, so a
time-domain result differs from the continuous-time harmonic one by a few
hundredths of a dB.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from .active_input import (
    SinusoidalInputResult,
    _build_check,
    _objective,
    actuator_limits,
    least_squares_bound,
)
from .engine import Engine, OrderTorque, SpeedProfile, demodulate, order_track
from .errors import ActiveMountWarning, ParameterError, SolverError
from .results import Result, json_safe
from .validation import check, check_choice

__all__ = [
    "simulate_fxlms",
    "harmonic_fxlms",
    "order_sweep",
    "order_amplitudes",
    "convergence_cycles",
    "harmonic_convergence_cycles",
    "sample_rate_rule",
    "FxLMSInfo",
    "HarmonicFxLMSResult",
    "OrderSweepResult",
    "EngineOrderResult",
    "run_engine_orders",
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
    return [by[a].stroke_m for a in actuators]


def _stroke_only(lims, actuators):
    """The limits dict of a stroke-only bound with the same stroke caps (what the projection enforces)."""
    caps = _stroke_caps(lims, actuators)
    return {a: {"stroke_m": c, "cavitation": False, "peak_force_n": None} for a, c in zip(actuators, caps)}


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


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class FxLMSInfo(Result):
    """What :func:`simulate_fxlms` did: settings, the reference, the limits and any divergence.

    Attached to the returned :class:`control.TimeResponseData` as ``response.fxlms``.
    """

    order: float
    """Engine order controlled."""
    errors: list
    """Error signals (plant outputs)."""
    inputs: list
    """Actuator inputs driven."""
    sample_rate_hz: float
    """Sample rate, Hz (see :func:`sample_rate_rule`)."""
    block_length: int
    """Samples per weight update."""
    step_size: float
    """Normalised step size ``alpha``: error time constant ``1 / alpha`` order cycles with an exact model."""
    leakage: float
    """Dimensionless leakage ``beta`` (0: none)."""
    secondary_path_error_deg: float
    """Phase rotation of the secondary-path model, degrees."""
    limits: tuple
    """:class:`~activemount.active_input.ActuatorLimits` of the driven inputs (the stroke is projected)."""
    crank_angle_rad: np.ndarray
    """Crank angle at each sample, rad."""
    rpm: np.ndarray
    """Engine speed at each sample, rpm."""
    torque_amplitude_nm: np.ndarray
    """Order torque amplitude at each sample, N m."""
    torque_source: str
    """Where the torque amplitude came from."""
    weights: np.ndarray
    """Final complex weights ``W`` (m), one per input."""
    diverged: bool = False
    """True when the safeguard tripped."""
    divergence_time_s: float | None = None
    """When it tripped, s."""
    message: str = ""
    """Words on the divergence (empty otherwise)."""
    wall_time_s: float = 0.0
    """Wall-clock time of the simulation, s."""

    def track(self, response, signals, cycles=4):
        """Order track of ``signals`` of ``response``: window centres (s) and complex amplitudes ``(n, n_windows)``."""
        labels = list(response.output_labels)
        rows = [labels.index(n) for n in signals]
        return order_track(np.asarray(response.time), np.asarray(response.outputs)[rows], self.crank_angle_rad,
                           self.order, cycles=cycles)

    @property
    def time_constant_cycles(self):
        """Convergence time constant of the error with an exact model, order cycles (``1 / step_size``)."""
        return 1.0 / self.step_size

    def to_dict(self):
        """JSON data (the per-sample arrays left out)."""
        return json_safe(dict(
            order=self.order, errors=self.errors, inputs=self.inputs, sample_rate_hz=self.sample_rate_hz,
            block_length=self.block_length, step_size=self.step_size, leakage=self.leakage,
            time_constant_cycles=self.time_constant_cycles, secondary_path_error_deg=self.secondary_path_error_deg,
            limits=[lim.to_dict() for lim in self.limits], torque_source=self.torque_source,
            rpm_range=[float(self.rpm.min()), float(self.rpm.max())], weights_m=self.weights,
            diverged=self.diverged, divergence_time_s=self.divergence_time_s, message=self.message,
            wall_time_s=self.wall_time_s))

    def summary(self):
        """Settings and outcome in words."""
        lines = [f"filtered-x LMS on order {self.order:g}: {len(self.inputs)} actuator(s) "
                 f"({', '.join(self.inputs)}), {len(self.errors)} error signal(s)",
                 f"  {self.rpm.min():.0f}-{self.rpm.max():.0f} rpm, torque {self.torque_source}; sample rate "
                 f"{self.sample_rate_hz:g} Hz, weights updated every {self.block_length} samples",
                 f"  step size {self.step_size:g} (time constant {self.time_constant_cycles:g} cycles), leakage "
                 f"{self.leakage:g}, model phase error {self.secondary_path_error_deg:g} deg",
                 f"  {self.wall_time_s:.3g} s of computation for "
                 f"{(self.crank_angle_rad.size - 1) / self.sample_rate_hz:.3g} s simulated"]
        lines.append(f"  DIVERGED: {self.message}" if self.diverged else "  no divergence")
        return "\n".join(lines)


def _info(resp):
    info = getattr(resp, "fxlms", None)
    if not isinstance(info, FxLMSInfo):
        raise ParameterError("response: not a result of simulate_fxlms (it has no 'fxlms' information)")
    return info


def order_amplitudes(response, signals=None, *, t_start=None, t_end=None, order=None):
    """Complex amplitudes of the order in a :func:`simulate_fxlms` response, by demodulation over whole cycles.

    Parameters
    ----------
    response : control.TimeResponseData
        From :func:`simulate_fxlms`.
    signals : list of str, optional
        Output names (default: every output).
    t_start, t_end : float, optional
        Window (s); default: the last quarter of the run.
    order : float, optional
        Default: the controlled order.

    Returns
    -------
    dict
        Output name -> complex amplitude (the output's unit).
    """
    info = _info(response)
    t = np.asarray(response.time)
    names = list(response.output_labels) if signals is None else list(signals)
    rows = []
    for n in names:
        if n not in response.output_labels:
            raise ParameterError(f"signals: unknown output {n!r}; outputs are {', '.join(response.output_labels)}")
        rows.append(list(response.output_labels).index(n))
    t0 = t[0] + 0.75 * (t[-1] - t[0]) if t_start is None else t_start
    t1 = t[-1] if t_end is None else t_end
    Y = demodulate(t, np.asarray(response.outputs)[rows], info.crank_angle_rad, info.order if order is None else order,
                   t_start=t0, t_end=t1)
    return dict(zip(names, np.atleast_1d(Y)))


def convergence_cycles(response, *, tol_db=0.5, cycles_per_window=1):
    """Order cycles until the error cost stays within ``tol_db`` of its final value (steady speed).

    The cost is the sum of squared error amplitudes, demodulated over windows
    of whole revolutions holding at least ``cycles_per_window`` order cycles
    (:func:`~activemount.engine.order_track`); the final value is the mean of
    the last 10 % of the windows.

    Parameters
    ----------
    response : control.TimeResponseData
        A result of :func:`simulate_fxlms` at a steady speed.
    tol_db : float
        Band around the final cost, dB.
    cycles_per_window : int
        Fewest order cycles per demodulation window.

    Returns
    -------
    float
        Order cycles from the start to the centre of the first window after
        which every window is within ``tol_db`` of the final cost.
    """
    info = _info(response)
    t = np.asarray(response.time)
    rows = [list(response.output_labels).index(n) for n in info.errors]
    t_mid, A = order_track(t, np.asarray(response.outputs)[rows], info.crank_angle_rad, info.order,
                           cycles=cycles_per_window)
    cost = np.sum(np.abs(A) ** 2, axis=0)
    final = np.mean(cost[-max(1, cost.size // 10):])
    off = np.abs(10 * np.log10(np.maximum(cost, 1e-300) / max(final, 1e-300))) > tol_db
    idx = np.flatnonzero(off)
    if idx.size == 0:
        return 0.0
    if idx[-1] + 1 >= t_mid.size:
        return float("inf")
    phi = np.interp(t_mid[idx[-1] + 1], t, info.crank_angle_rad)
    return float(info.order * (phi - info.crank_angle_rad[0]) / (2 * np.pi))


# ----------------------------------------------------------------------------- time domain
def simulate_fxlms(system, rpm, *, order=2.0, torque_nm=100.0, outputs=None, t_end_s=None, sample_rate_hz=None,
                   secondary_path_error_deg=0.0, step_size=DEFAULT_STEP_SIZE, leakage=0.0, limits="device",
                   block_length=None, divergence_ratio=2.0, on_divergence="raise",
                   static_torque_nm=0.0, timeout_s=120.0):
    """Filtered-x LMS control of one engine order on the plant, simulated in discrete time.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount.
    rpm : float, (t, rpm) or SpeedProfile
        A steady speed (rpm) or a speed profile (times in s, speeds in rpm; see
        :class:`~activemount.engine.SpeedProfile`).
    order : float
        Engine order (``> 0``); its frequency is ``order rpm / 60`` Hz.
    torque_nm : float, (rpm, amplitude) or Engine
        Torque amplitude of the order (N m): constant, a table against speed,
        or an :class:`~activemount.engine.Engine` (its table for ``order``).
    outputs : list of str, optional
        Error signals (plant outputs); default every transmitted force.
    t_end_s : float, optional
        End of the run, s (default: 2 s at a steady speed, the profile's end otherwise).
    sample_rate_hz : float, optional
        Default :func:`sample_rate_rule` of the highest order frequency; at
        least 8 samples per cycle.
    secondary_path_error_deg : float
        Rotates the phase of the controller's secondary-path model (robustness
        test); beyond 90 degrees the algorithm diverges.
    step_size : float
        Normalised step ``alpha`` in ``(0, 1]``: time constant ``1 / alpha`` order cycles.
    leakage : float
        Dimensionless leakage ``beta`` (>= 0): biases the fixed point by about
        ``beta`` (see :func:`harmonic_fxlms`).
    limits : "device", None or dict
        Limits (:func:`~activemount.active_input.actuator_limits`); the weights
        are projected onto the stroke discs, the pressure and the actuator
        force are checked, not enforced.
    block_length : int, optional
        Samples per weight update (default: one cycle of the highest order
        frequency, at least 1; at least ten updates per time constant).
    divergence_ratio : float
        The safeguard trips when the error power, averaged over one time
        constant, exceeds this multiple of the uncontrolled error power (after
        two time constants).
    on_divergence : {"raise", "stop"}
        ``"raise"``: :class:`FxLMSDivergenceError`; ``"stop"``: switch the
        controller off (weights to zero), warn and return the run with
        ``response.fxlms.diverged``.
    static_torque_nm : float
        Static torque (N m) for the static fluid pressure of the check.
    timeout_s : float
        Wall-clock bound; a run that takes longer stops with an error.

    Returns
    -------
    control.TimeResponseData
        Outputs: the error signals, each actuator command ``<mount>_u`` (m),
        its displacement ``<mount>_x_A`` (m) and fluid pressure
        ``<mount>_p_1`` (Pa); states: the weights ``<mount>_u_w_cos``,
        ``<mount>_u_w_sin`` (m); input ``T`` (N m).  ``response.fxlms`` is an
        :class:`FxLMSInfo` (crank angle, speed, settings, divergence).

    Raises
    ------
    ParameterError
        For bad settings (speed, order, profile, outputs, step size).
    FxLMSDivergenceError
        When the adaptation diverges and ``on_divergence="raise"``.
    """
    import control

    wall0 = time.perf_counter()
    n, theta, beta = _check_common(order, secondary_path_error_deg, leakage)
    alpha = check("step_size", step_size, shape=(), positive=True)
    if alpha > 1.0:
        raise ParameterError(f"parameter 'step_size' = {alpha:g} violates the rule: must be at most 1 (a time "
                             "constant below one order cycle: the cycle-averaged gradient the filtered-x LMS relies "
                             "on no longer holds and the adaptation diverges)")
    ratio = check("divergence_ratio", divergence_ratio, shape=(), lower=1.0)
    check_choice("on_divergence", on_divergence, ("raise", "stop"))
    timeout = check("timeout_s", timeout_s, shape=(), positive=True)
    profile = SpeedProfile.coerce(rpm, t_end_s)
    amp_fn, source = _amplitude_function(torque_nm, n)
    acts = _actuators(system)
    errs = _errors(system, outputs)
    lims = actuator_limits(system, limits, static_torque_nm=static_torque_nm)
    caps = np.array([np.inf if c is None else c for c in _stroke_caps(lims, acts)])
    f_max = n * profile.rpm_max / 60.0
    fs = sample_rate_rule(f_max) if sample_rate_hz is None else check("sample_rate_hz", sample_rate_hz, shape=(),
                                                                      positive=True)
    if fs < 8 * f_max:
        raise ParameterError(f"parameter 'sample_rate_hz' = {fs:g} violates the rule: must be at least 8 samples per "
                             f"cycle of the highest order frequency ({f_max:.4g} Hz), i.e. >= {8 * f_max:.4g} Hz")
    L = max(1, int(fs / f_max)) if block_length is None else check("block_length", block_length, shape=(),
                                                                   positive=True, integer=True)

    # Signals: errors, then the monitors of the driven actuators not already among them.
    mon = []
    for lim in lims:
        for s in (lim.stroke_output, lim.pressure_output):
            if s is not None and s not in errs and s not in mon:
                mon.append(s)
    rows = errs + mon
    ne, na = len(errs), len(acts)
    ix = [rows.index(lim.stroke_output) for lim in lims]

    # Time grid, reference, torque.
    N = math.floor(profile.duration_s * fs + 1e-9) + 1
    t = profile.t_s[0] + np.arange(N) / fs
    phi = profile.crank_angle(t)
    rpm_t = profile.rpm_at(t)
    f_t = n * rpm_t / 60.0
    A_t = amp_fn(rpm_t)
    T = A_t * np.cos(n * phi)

    # Exact (first-order-hold) discrete plant; the torque path in one vectorised pass.
    Ad, Bd, Cd, Dd, G2 = _discrete(system, rows, ["T"] + acts, fs)
    # From rest: the hold's state starts at xi_0 = x_0 - G2 u_0 = -G2 T_0 (the command starts at zero).
    yT = _simulate_open(Ad, Bd[:, :1], Cd, Dd[:, :1], T[:, None], x0=-G2[:, 0] * T[0])   # (ny, N)
    Bu, Du = Bd[:, 1:], Dd[:, 1:]

    # Secondary-path model on a grid over the order frequencies, and the stroke gains |x_A / u|.
    f_lo, f_hi = float(f_t.min()), float(f_t.max())
    fgrid = np.array([f_lo]) if f_hi - f_lo <= 1e-9 * f_hi else np.linspace(f_lo, f_hi, 1024)
    Gd = _dfrf(Ad, Bu, Cd, Du, fgrid, fs)                                               # (ng, ny, na)
    Ghat = Gd[:, :ne, :] * np.exp(1j * np.radians(theta))
    gx = np.abs(np.stack([Gd[:, ix[j], j] for j in range(na)], axis=1))                 # (ng, na)
    lam = np.linalg.eigvalsh(np.conj(np.swapaxes(Ghat, 1, 2)) @ Ghat)[:, -1]
    if np.any(lam <= 0):
        raise ParameterError("the actuators have no authority over the error signals at the order frequency")

    # Everything that does not depend on the weights, per block, before the loop.
    starts = np.arange(0, N, L)
    ends = np.minimum(starts + L, N)
    nb = starts.size
    Z = np.exp(1j * n * phi)
    Zc = np.conj(Z)
    if fgrid.size == 1:
        i0 = np.zeros(nb, int)
        w1 = np.zeros(nb)
    else:
        g_idx = np.clip((f_t[starts] - f_lo) / (f_hi - f_lo) * (fgrid.size - 1), 0, fgrid.size - 1)
        i0 = np.minimum(g_idx.astype(int), fgrid.size - 2)
        w1 = g_idx - i0
    i1 = np.minimum(i0 + 1, fgrid.size - 1)
    GbH = np.conj(np.swapaxes((1 - w1)[:, None, None] * Ghat[i0] + w1[:, None, None] * Ghat[i1], 1, 2))
    lb = (1 - w1) * lam[i0] + w1 * lam[i1]
    gb = (1 - w1)[:, None] * gx[i0] + w1[:, None] * gx[i1]
    mu = 2 * alpha * f_t[starts] / (fs * lb)
    leak = beta * lb * (ends - starts) / 2
    lengths = ends - starts
    pas = np.add.reduceat(np.sum(yT[:ne] ** 2, axis=0), starts) / lengths
    cyc = n * (phi[ends - 1] - phi[starts]) / (2 * np.pi) + n * rpm_t[starts] / (60 * fs)
    decay = np.exp(-alpha * cyc)
    elapsed = n * (phi[ends - 1] - phi[0]) / (2 * np.pi)
    warm = 2.0 / alpha

    sim = _BlockSim(Ad, Bu, Cd, Du, L)
    M, nyL, ny = sim.M, L * len(rows), len(rows)
    yTt = np.ascontiguousarray(yT.T)                                                    # (N, ny)
    Yu = np.empty((N, ny))
    x = np.zeros(Ad.shape[0])
    W = np.zeros(na, complex)
    W_blocks = np.zeros((nb, na), complex)
    err_ema = pas_ema = 0.0
    diverged, t_div, message = False, None, ""
    adapting = True
    for b in range(nb):
        k0, k1 = starts[b], ends[b]
        W_blocks[b] = W
        u = (Z[k0:k1, None] * W).real
        if k1 - k0 == L:
            v = M @ np.concatenate((x, u.ravel()))
            yu = v[:nyL].reshape(L, ny)
            x = v[nyL:]
        else:
            yu, _ = sim.run(x, u)
        Yu[k0:k1] = yu
        if not adapting:
            continue
        e = yTt[k0:k1, :ne] + yu[:, :ne]                                                # (m, ne)
        W = W - mu[b] * (GbH[b] @ (Zc[k0:k1] @ e) + leak[b] * W)
        # Projection onto the stroke discs |x_A / u| |W_j| <= S_j: no wind-up against the limit.
        a = gb[b] * np.abs(W)
        if np.any(a > caps):
            W = W * np.minimum(1.0, caps / a)
        # Safeguard: error power against the uncontrolled power, both averaged over one time constant.
        ee = e.ravel()
        err_ema = decay[b] * err_ema + (1 - decay[b]) * float(ee @ ee) / lengths[b]
        pas_ema = decay[b] * pas_ema + (1 - decay[b]) * pas[b]
        if elapsed[b] > warm and err_ema > ratio * pas_ema:
            diverged, t_div = True, float(t[k1 - 1])
            message = (f"the error power rose to {err_ema / pas_ema:.3g} times the uncontrolled power (more than "
                       f"{ratio:g}) at t = {t_div:.3g} s, {rpm_t[k1 - 1]:.0f} rpm; secondary-path phase error "
                       f"{theta:g} deg (the algorithm diverges beyond 90 deg), step size {alpha:g}")
            if on_divergence == "raise":
                raise FxLMSDivergenceError(f"filtered-x LMS diverged: {message}")
            warnings.warn(f"filtered-x LMS diverged and was switched off: {message}", FxLMSDivergenceWarning,
                          stacklevel=2)
            adapting = False
            W = np.zeros(na, complex)
        if b % 512 == 0 and time.perf_counter() - wall0 > timeout:
            raise SolverError(f"simulate_fxlms: stopped after {timeout:g} s of computation at t = {t[k1 - 1]:.3g} s "
                              f"of {t[-1]:.3g} s (timeout_s)")
    y = (yTt + Yu).T
    W_hist = np.repeat(W_blocks, lengths, axis=0).T                                  # (na, N)
    u_hist = (W_hist * Z[None, :]).real

    out_names = errs + acts + mon
    outs = np.vstack([y[:ne], u_hist, y[ne:]]) if mon else np.vstack([y[:ne], u_hist])
    states = np.vstack([np.vstack([W_hist[j].real, -W_hist[j].imag]) for j in range(na)])
    state_names = [nm for a in acts for nm in (f"{a}_w_cos", f"{a}_w_sin")]
    resp = control.TimeResponseData(t, outs, states=states, inputs=T[None, :], output_labels=out_names,
                                    state_labels=state_names, input_labels=["T"],
                                    title=f"filtered-x LMS, order {n:g}", sysname=system.name)
    resp.fxlms = FxLMSInfo(
        order=n, errors=errs, inputs=acts, sample_rate_hz=fs, block_length=L, step_size=alpha, leakage=beta,
        secondary_path_error_deg=theta, limits=lims, crank_angle_rad=phi, rpm=rpm_t, torque_amplitude_nm=A_t,
        torque_source=source, weights=W, diverged=diverged, divergence_time_s=t_div, message=message,
        wall_time_s=time.perf_counter() - wall0)
    return resp


# ----------------------------------------------------------------------------- harmonic steady state
def _harmonic_fixed_point(G, Ghat, D, gx, caps, beta):
    """Fixed point of the averaged (projected) filtered-x LMS at one frequency.

    ``G``, ``Ghat`` (ne, na): plant and model; ``D`` (ne,): uncontrolled
    errors; ``gx`` (na,): ``|x_A / u|``; ``caps`` (na,): stroke caps (inf: none).
    Returns ``(W, stable, min real part of the iteration's eigenvalues / lambda)``.
    """
    na = G.shape[1]
    lam = float(np.linalg.eigvalsh(Ghat.conj().T @ Ghat)[-1])
    a = Ghat.conj().T @ G + beta * lam * np.eye(na)
    b = Ghat.conj().T @ D
    ev = np.linalg.eigvals(a)
    margin = float(np.min(ev.real) / lam)
    stable = margin > 0
    W = np.linalg.solve(a, -b)
    cap_u = caps / gx
    if np.all(np.abs(W) <= cap_u * (1 + 1e-12)):
        return W, stable, margin
    if na == 1:
        # On the stroke circle the (model) gradient a W + b is anti-parallel to W: W = -b / (a + s), s > 0,
        # |W| = cap: s = -Re a + sqrt((|b| / cap)^2 - (Im a)^2).
        aa, bb, c = complex(a[0, 0]), complex(b[0]), float(cap_u[0])
        disc = (abs(bb) / c) ** 2 - aa.imag**2
        s = -aa.real + math.sqrt(max(disc, 0.0))
        return np.array([-bb / (aa + s)]), stable, margin
    # Several actuators: iterate the averaged projected map (contraction for a small enough step).
    mu = 1.0 / (np.linalg.norm(a, 2) * 2)
    for _ in range(200000):
        Wn = W - mu * (a @ W + b)
        over = np.abs(Wn) > cap_u
        Wn[over] *= cap_u[over] / np.abs(Wn[over])
        if np.max(np.abs(Wn - W)) <= 1e-13 * max(np.max(cap_u[np.isfinite(cap_u)], initial=0), np.max(np.abs(Wn))):
            return Wn, stable, margin
        W = Wn
    return W, False, margin


@dataclass(frozen=True)
class HarmonicFxLMSResult(Result):
    """Converged filtered-x LMS per engine speed, without simulating (:func:`harmonic_fxlms`).

    Per-input arrays ``(n_inputs, n_speed)``, force arrays ``(n_outputs, n_speed)``.
    """

    rpm: np.ndarray
    """Engine speeds, rpm."""
    order: float
    """Engine order."""
    f_hz: np.ndarray
    """Order frequency at each speed, Hz."""
    torque_nm: np.ndarray
    """Order torque amplitude at each speed, N m."""
    inputs: list
    """Actuator inputs."""
    outputs: list
    """Error signals."""
    command: np.ndarray
    """Converged complex weight (command amplitude, m)."""
    x_A: np.ndarray
    """Complex actuator displacement, m."""
    forces_passive: np.ndarray
    """Uncontrolled errors (complex)."""
    forces_active: np.ndarray
    """Errors at the fixed point (complex; NaN where the algorithm is unstable)."""
    stable: np.ndarray
    """True where the averaged algorithm converges (every eigenvalue of ``G^H G + beta lambda`` has a positive
    real part)."""
    stability_margin: np.ndarray
    """Smallest real part of those eigenvalues over ``lambda`` (one actuator: ``cos(theta) + beta``)."""
    secondary_path_error_deg: float
    """Model phase error, degrees."""
    leakage: float
    """Leakage ``beta``."""
    bound: SinusoidalInputResult
    """The stroke-limited least-squares bound at the same frequencies and torques."""
    check: object
    """:class:`~activemount.active_input.ActuatorCheck` of the fixed point against the device limits."""

    def _cost(self, F):
        return np.sum(np.abs(F) ** 2, axis=0)

    @property
    def cost_passive(self):
        """Sum of squared error amplitudes without control, per speed."""
        return self._cost(self.forces_passive)

    @property
    def cost_active(self):
        """Sum of squared error amplitudes at the fixed point, per speed (NaN where unstable)."""
        return self._cost(self.forces_active)

    @property
    def reduction_db(self):
        """Reduction of the error cost at each speed, dB (NaN where unstable)."""
        with np.errstate(invalid="ignore"):
            return 10 * np.log10(self.cost_passive / np.maximum(self.cost_active, 1e-300))

    @property
    def gap_to_bound_db(self):
        """``reduction_db`` of the bound minus that of the fixed point, dB (0: the fixed point is the bound)."""
        return self.bound.reduction_db - self.reduction_db

    def to_dict(self):
        """JSON data."""
        return json_safe(dict(
            rpm=self.rpm, order=self.order, f_hz=self.f_hz, torque_nm=self.torque_nm, inputs=self.inputs,
            outputs=self.outputs, command_m=self.command, X_A_m=np.abs(self.x_A),
            forces_passive_n=np.abs(self.forces_passive), forces_active_n=np.abs(self.forces_active),
            reduction_db=self.reduction_db, bound_reduction_db=self.bound.reduction_db,
            gap_to_bound_db=self.gap_to_bound_db, stable=self.stable, stability_margin=self.stability_margin,
            secondary_path_error_deg=self.secondary_path_error_deg, leakage=self.leakage,
            check=self.check.to_dict()))

    def summary(self):
        """Per-speed reduction against the bound, stability and limit violations."""
        speeds = (f"at {self.rpm[0]:.0f} rpm ({self.f_hz[0]:.4g} Hz)" if self.rpm.size == 1 else
                  f"{self.rpm.size} speeds {self.rpm.min():.0f}-{self.rpm.max():.0f} rpm")
        lines = [f"harmonic filtered-x LMS, order {self.order:g}, {speeds}, model phase error "
                 f"{self.secondary_path_error_deg:g} deg, leakage {self.leakage:g}"]
        if not self.stable.all():
            bad = self.rpm[~self.stable]
            lines.append(f"  UNSTABLE at {bad.size} speeds ({bad.min():.0f}-{bad.max():.0f} rpm): the model phase "
                         "error exceeds 90 degrees there; no converged result")
        if self.stable.any():
            gap = self.gap_to_bound_db[self.stable]
            red = self.reduction_db[self.stable]
            lines.append(f"  reduction {np.min(red):.2f} to {np.max(red):.2f} dB; gap to the stroke-limited bound "
                         f"{round(float(np.min(gap)), 3) + 0.0:.3f} to {round(float(np.max(gap)), 3) + 0.0:.3f} dB")
        v = self.check.violations
        lines += (["  device limits violated:"] + [f"    {t}" for t in v]) if v else ["  within the device limits"]
        return "\n".join(lines)

    def plot(self, ax=None):
        """Error cost against speed: passive, bound and the fixed point (see :func:`plotting.feedforward`)."""
        from .plotting.feedforward import plot_harmonic_fxlms

        return plot_harmonic_fxlms(self, ax=ax)


def _order_setup(system, rpm, order, torque_nm):
    r = np.atleast_1d(check("rpm", rpm, positive=True)).astype(float)
    if r.ndim != 1:
        raise ParameterError("parameter 'rpm' violates the rule: must be a speed or a 1-D array of speeds")
    amp_fn, _ = _amplitude_function(torque_nm, order)
    A = np.asarray(amp_fn(r), dtype=float)
    if np.any(A <= 0):
        raise ParameterError(f"the torque of order {order:g} is zero at {r[A <= 0][0]:g} rpm: nothing to control")
    return r, order * r / 60.0, A


def _harmonic_parts(system, rpm, n, torque_nm, outputs, limits, static_torque_nm):
    """Speeds, order frequencies and torques, actuators, errors, limits, stroke caps (m) and the plant's FRF
    ``[errors, x_A, p] x [T, actuators]`` at the order frequencies."""
    r, f, A = _order_setup(system, rpm, n, torque_nm)
    acts = _actuators(system)
    errs = _errors(system, outputs)
    lims = actuator_limits(system, limits, static_torque_nm=static_torque_nm)
    caps = np.array([np.inf if c is None else c for c in _stroke_caps(lims, acts)])
    mon = [lim.stroke_output for lim in lims] + [lim.pressure_output or lim.stroke_output for lim in lims]
    H = np.asarray(system.frf(f, outputs=errs + mon, inputs=["T"] + acts, method="direct").frdata)
    return r, f, A, acts, errs, lims, caps, H


def harmonic_convergence_cycles(system, rpm, *, order=2.0, torque_nm=100.0, outputs=None,
                                step_size=DEFAULT_STEP_SIZE, secondary_path_error_deg=0.0, leakage=0.0,
                                limits="device", tol_db=0.5, max_cycles=5000, static_torque_nm=0.0):
    """Order cycles the filtered-x LMS needs, from rest, to bring the error cost within ``tol_db`` of its final value.

    The averaged (harmonic) algorithm, one step per order cycle at a steady
    speed (``docs/theory.md#fxlms``): averaged over a cycle the update of
    :func:`simulate_fxlms` is ``W <- P(W - (alpha / lambda)(G^^H (D + G W) + beta lambda W))``
    with ``alpha = step_size``, ``lambda`` the largest eigenvalue of ``G^^H G^^``
    and ``P`` the projection onto the stroke discs, from ``W = 0``.  The error
    cost ``sum |D + G W|^2`` is followed cycle by cycle, without a time
    simulation; the result is the first cycle after which it stays within
    ``tol_db`` of its limit.  With an exact model, one actuator and no binding
    stroke the excess cost decays as ``exp(-2 alpha n)``: ``n = ln((R - 1) /
    (10^(tol_db / 10) - 1)) / (2 alpha)`` with ``R`` the passive-to-final cost ratio.
    The time-domain counterpart is :func:`convergence_cycles` of a
    :func:`simulate_fxlms` run.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount.
    rpm : float or array_like
        Engine speed(s), rev/min (each held steady).
    order : float
        Engine order.
    torque_nm : float, (rpm, amplitude) table or Engine
        Torque amplitude of the order, N m.
    outputs : list of str, optional
        Error signals; default the transmitted forces.
    step_size : float
        Normalised step size ``alpha`` in (0, 1].
    secondary_path_error_deg, leakage : float
        As for :func:`harmonic_fxlms`.
    limits : "device", None or dict
        Actuator limits (the stroke is projected).
    tol_db : float
        Band around the final cost, dB (> 0).
    max_cycles : int
        Cycles followed at most.
    static_torque_nm : float
        Static torque of the static chamber pressure, N m.

    Returns
    -------
    ndarray
        Cycles per speed (float); ``inf`` where the algorithm does not
        converge within ``max_cycles`` (unstable, or slower).

    Examples
    --------
    >>> import activemount as am
    >>> s = am.load_system(am.io.shipped_file("systems", "powertrain_1active_3passive.toml"))
    >>> harmonic_convergence_cycles(s, [900.0, 3000.0], outputs=["engine_Fr", "transmission_Fr"]).shape
    (2,)
    """
    n, theta, beta = _check_common(order, secondary_path_error_deg, leakage)
    alpha = check("step_size", step_size, shape=(), positive=True, upper=1.0)
    tol = check("tol_db", tol_db, shape=(), positive=True)
    kmax = int(check("max_cycles", max_cycles, shape=(), integer=True, lower=1, upper=10**7))
    r, _f, A, acts, errs, _lims, caps, H = _harmonic_parts(system, rpm, n, torque_nm, outputs, limits,
                                                           static_torque_nm)
    ne, na = len(errs), len(acts)
    G = np.moveaxis(H[:ne, 1:, :], -1, 0)                          # (speed, error, actuator)
    D = (H[:ne, 0, :] * A[None, :]).T                              # (speed, error)
    Gh = G * np.exp(1j * np.radians(theta))
    gx = np.abs(np.stack([H[ne + j, 1 + j, :] for j in range(na)], axis=1))   # (speed, actuator): |x_A / u|
    cap_u = caps[None, :] / gx
    GhH = np.conj(np.swapaxes(Gh, 1, 2))
    lam = np.linalg.eigvalsh(GhH @ Gh)[:, -1]
    a = GhH @ G + beta * lam[:, None, None] * np.eye(na)
    b = np.einsum("kue,ke->ku", GhH, D)
    mu = alpha / lam
    Wf = np.zeros((r.size, na), complex)
    final = np.full(r.size, np.nan)
    for k in range(r.size):
        Wk, stable, _ = _harmonic_fixed_point(G[k], Gh[k], D[k], gx[k], caps, beta)
        if stable:
            Wf[k], final[k] = Wk, np.sum(np.abs(D[k] + G[k] @ Wk) ** 2)
    band = final * (10 ** (tol / 10) - 1)                          # allowed |cost - final|, N^2
    gnorm = np.sqrt(np.linalg.eigvalsh(np.conj(np.swapaxes(G, 1, 2)) @ G)[:, -1])
    e_final = np.sqrt(final)
    W = np.zeros((r.size, na), complex)
    last_off = np.full(r.size, -1)
    active = np.isfinite(final)
    out = np.full(r.size, np.inf)
    for k in range(kmax + 1):
        cost = np.sum(np.abs(D + np.einsum("keu,ku->ke", G, W)) ** 2, axis=1)
        with np.errstate(invalid="ignore"):
            last_off[active & ~(np.abs(cost - final) <= band)] = k
        # |cost - final| <= |G d|^2 + 2 |E_final| |G d| with d = W - W_final, and |d| only shrinks from here on
        # (the averaged map contracts towards its fixed point): once that bound is inside the band, it stays.
        gd = gnorm * np.linalg.norm(W - Wf, axis=1)
        done = active & (gd**2 + 2 * e_final * gd <= band)
        out[done] = last_off[done] + 1.0
        active &= ~done
        if not active.any():
            break
        W = W - mu[:, None] * (np.einsum("kuv,kv->ku", a, W) + b)
        over = np.abs(W) > cap_u
        W[over] *= cap_u[over] / np.abs(W[over])
    return out


def harmonic_fxlms(system, rpm, *, order=2.0, torque_nm=100.0, outputs=None, secondary_path_error_deg=0.0,
                   leakage=0.0, limits="device", static_torque_nm=0.0):
    """The converged filtered-x LMS per engine speed: the fixed point of the averaged algorithm.

    The secondary-path model is the plant's FRF at the order frequency rotated
    by ``secondary_path_error_deg``.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount.
    rpm : float or array_like
        Engine speed(s), rev/min.
    order : float
        Engine order (> 0).
    torque_nm : float, (rpm, amplitude) table or Engine
        Torque amplitude of the order, N m.
    outputs : list of str, optional
        Error signals (plant output names); default the transmitted forces.
    secondary_path_error_deg : float
        Phase rotation of the secondary-path model, degrees.
    leakage : float
        Leakage factor per update (>= 0).
    limits : "device", None or dict
        Actuator limits (see :func:`activemount.active_input.actuator_limits`).
    static_torque_nm : float
        Static torque of the static chamber pressure, N m.

    Returns
    -------
    HarmonicFxLMSResult
        With the stroke-limited least-squares bound for comparison.  With an
        exact model and no leakage the fixed point is that bound; with a
        phase-rotated model it is the unconstrained optimum wherever the stroke
        does not bind and a biased point on the stroke circle where it does;
        beyond 90 degrees it is unstable (reported, forces NaN).
    """
    n, theta, beta = _check_common(order, secondary_path_error_deg, leakage)
    r, f, A, acts, errs, lims, caps, H = _harmonic_parts(system, rpm, n, torque_nm, outputs, limits, static_torque_nm)
    ne, na = len(errs), len(acts)
    rot = np.exp(1j * np.radians(theta))
    W = np.zeros((na, r.size), complex)
    stable = np.zeros(r.size, bool)
    margin = np.zeros(r.size)
    for k in range(r.size):
        G = H[:ne, 1:, k]
        D = H[:ne, 0, k] * A[k]
        gx = np.abs(np.array([H[ne + j, 1 + j, k] for j in range(na)]))
        W[:, k], stable[k], margin[k] = _harmonic_fixed_point(G, G * rot, D, gx, caps, beta)
    D_all = H[:, 0, :] * A[None, :]
    resp = D_all + np.einsum("yuf,uf->yf", H[:, 1:, :], W)
    F = resp[:ne].copy()
    F[:, ~stable] = np.nan
    x_A = resp[ne:ne + na]
    p = resp[ne + na:].copy()
    for j, lim in enumerate(lims):
        if lim.pressure_output is None:
            p[j] = np.nan
    elements = [system.elements[e] for _, e in system.active_inputs]
    chk = _build_check(f, lims, elements, x_A, p)
    bound = least_squares_bound(system, f, outputs=errs, torque_nm=A, limits=_stroke_only(lims, acts),
                                static_torque_nm=static_torque_nm)
    return HarmonicFxLMSResult(
        rpm=r, order=n, f_hz=f, torque_nm=A, inputs=acts, outputs=errs, command=W, x_A=x_A,
        forces_passive=H[:ne, 0] * A, forces_active=F, stable=stable, stability_margin=margin,
        secondary_path_error_deg=theta, leakage=beta, bound=bound, check=chk)


# ----------------------------------------------------------------------------- order sweep
@dataclass(frozen=True)
class OrderSweepResult(Result):
    """Forces against engine speed per order: passive, the bound, filtered-x LMS and a feedback loop.

    Arrays of the error cost (sum of ``|F|^2``, N^2) are ``(n_orders, n_speed)``.
    """

    rpm: np.ndarray
    """Engine speeds, rpm."""
    orders: tuple
    """Engine orders."""
    outputs: list
    """Force outputs."""
    harmonic: tuple
    """One :class:`HarmonicFxLMSResult` per order (its ``bound`` is the stroke-limited bound)."""
    bound_device: tuple
    """One :class:`~activemount.active_input.SinusoidalInputResult` per order: the bound within every device limit."""
    feedback: tuple | None = None
    """Per order, the feedback loop's complex forces ``(n_outputs, n_speed)`` and commands, or ``None``."""
    feedback_name: str = ""
    """Label of the feedback controller."""

    def costs(self, k):
        """``{"passive", "bound (stroke)", "bound (device)", "FxLMS", "feedback"}`` -> cost per speed of order k."""
        h = self.harmonic[k]
        out = {"passive": h.cost_passive, "bound (stroke)": h.bound.cost_active,
               "bound (device)": self.bound_device[k].cost_active, "FxLMS": h.cost_active}
        if self.feedback is not None:
            out["feedback"] = np.sum(np.abs(self.feedback[k][0]) ** 2, axis=0)
        return out

    def to_dict(self):
        """JSON data: per order, the costs in dB re 1 N^2 and the strokes."""
        orders = []
        for k, n in enumerate(self.orders):
            h = self.harmonic[k]
            d = {name: 10 * np.log10(np.maximum(c, 1e-300)) for name, c in self.costs(k).items()}
            orders.append(dict(order=n, f_hz=h.f_hz, torque_nm=h.torque_nm, cost_db=d,
                               stroke_fxlms_m=np.abs(h.x_A), stroke_bound_m=h.bound.X_A,
                               stroke_limit_m=[lim.stroke_m for lim in h.check.limits],
                               violations_fxlms=h.check.violations,
                               feedback_stroke_m=None if self.feedback is None else np.abs(self.feedback[k][1])))
        return json_safe(dict(rpm=self.rpm, orders=list(self.orders), outputs=self.outputs, per_order=orders,
                              feedback=self.feedback_name or None))

    def summary(self):
        """Per order: mean reduction of each strategy over the speeds."""
        lines = [f"order sweep {self.rpm.min():.0f}-{self.rpm.max():.0f} rpm ({self.rpm.size} speeds), outputs "
                 f"{', '.join(self.outputs)}"]
        for k, n in enumerate(self.orders):
            c = self.costs(k)
            p = c.pop("passive")
            parts = []
            for name, v in c.items():
                with np.errstate(invalid="ignore"):
                    r = 10 * np.log10(np.nansum(p) / np.nansum(v)) if np.all(np.isfinite(v)) else float("nan")
                parts.append(f"{name} {r:.2f} dB")
            lines.append(f"  order {n:g}: reduction over the speeds " + ", ".join(parts))
            lines += [f"    {s}" for s in self.harmonic[k].summary().splitlines()[1:]]
        return "\n".join(lines)

    def plot(self, ax=None, order=None):
        """Force against engine speed (and stroke against its limit); see :func:`plotting.feedforward.plot_orders`."""
        from .plotting.feedforward import plot_orders

        return plot_orders(self, ax=ax, order=order)


def _feedback_loop(system, controller, f, errs, A):
    """Closed-loop forces and commands of a controller ``u = K y`` (signals named after the plant's).

    ``y`` are plant outputs (sensors) or the torque ``T`` itself (a measured reference, the
    two-degree-of-freedom designs): that input's row is the torque amplitude, untouched by ``u``.
    """
    K = getattr(controller, "controller", controller)
    ys, us = list(K.input_labels), list(K.output_labels)
    plant_in = system.input_names
    known_out = system.output_names()
    for s in ys:
        if s not in known_out and s != "T":
            raise ParameterError(f"controller input {s!r} is not a plant output (nor the torque T, a measured "
                                 "reference)")
    for s in us:
        if s not in plant_in or s == "T":
            raise ParameterError(f"controller output {s!r} is not an actuator input of the plant ({plant_in[1:]})")
    sensed = [s for s in ys if s != "T"]
    frd = system.frf(f, outputs=errs + sensed, inputs=["T"] + us, method="direct")
    H = np.asarray(frd.frdata)
    ne = len(errs)
    rows = {s: H[ne + i] for i, s in enumerate(sensed)}
    ref = np.zeros((1 + len(us), f.size), complex)
    ref[0] = 1.0  # y = T: one per unit torque, no path from the commands
    Hy = np.stack([rows.get(s, ref) for s in ys]) if ys else np.zeros((0, 1 + len(us), f.size), complex)
    Kf = np.asarray(K(2j * np.pi * f)).reshape(len(us), len(ys), f.size)
    F = np.empty((ne, f.size), complex)
    U = np.empty((len(us), f.size), complex)
    for k in range(f.size):
        Hyt, Hyu = Hy[:, 0, k], Hy[:, 1:, k]
        Kk = Kf[:, :, k]
        u = np.linalg.solve(np.eye(len(us)) - Kk @ Hyu, Kk @ Hyt) * A[k]
        F[:, k] = H[:ne, 0, k] * A[k] + H[:ne, 1:, k] @ u
        U[:, k] = u
    return F, U


def order_sweep(system, engine, rpm, *, orders=None, outputs=None, limits="device", secondary_path_error_deg=0.0,
                leakage=0.0, controller=None, controller_name=None, static_torque_nm=0.0):
    """Forces against engine speed for each engine order: passive, bounds, filtered-x LMS, feedback.

    Parameters
    ----------
    system : MountingSystem
    engine : Engine or float
        The excitation (a number: that torque amplitude, N m, for every order and speed).
    rpm : array_like
        Engine speeds, rpm.
    orders : sequence of float, optional
        Default: the engine's orders (order 2 for a number).
    outputs : list of str, optional
        Force outputs (default every transmitted force).
    limits : "device", None or dict
        Actuator limits (see :func:`~activemount.active_input.actuator_limits`).
    secondary_path_error_deg, leakage : float
        Of the filtered-x LMS (:func:`harmonic_fxlms`).
    controller : control.StateSpace or DesignResult, optional
        A controller ``u = K y`` whose inputs are plant outputs (or the torque
        ``T``, a measured reference) and outputs actuator inputs (a design's
        ``controller``).
    controller_name : str, optional
    static_torque_nm : float

    Returns
    -------
    OrderSweepResult
    """
    if isinstance(engine, Engine):
        ords = engine.order_numbers if orders is None else tuple(orders)
    else:
        check("engine", engine, shape=(), positive=True)
        ords = (2.0,) if orders is None else tuple(orders)
    errs = _errors(system, outputs)
    harm, dev, fb = [], [], []
    for n in ords:
        h = harmonic_fxlms(system, rpm, order=n, torque_nm=engine, outputs=errs, limits=limits,
                           secondary_path_error_deg=secondary_path_error_deg, leakage=leakage,
                           static_torque_nm=static_torque_nm)
        harm.append(h)
        dev.append(least_squares_bound(system, h.f_hz, outputs=errs, torque_nm=h.torque_nm, limits=limits,
                                       static_torque_nm=static_torque_nm))
        if controller is not None:
            fb.append(_feedback_loop(system, controller, h.f_hz, errs, h.torque_nm))
    name = controller_name or (getattr(controller, "name", "") if controller is not None else "")
    return OrderSweepResult(rpm=harm[0].rpm, orders=tuple(float(n) for n in ords), outputs=errs, harmonic=tuple(harm),
                            bound_device=tuple(dev), feedback=tuple(fb) if controller is not None else None,
                            feedback_name=str(name or "feedback"))


# ----------------------------------------------------------------------------- the whole job
@dataclass(frozen=True)
class EngineOrderResult(Result):
    """Engine-order control: the order sweep and a simulated filtered-x LMS run (:func:`run_engine_orders`)."""

    sweep: OrderSweepResult
    """Passive, bounds and the harmonic filtered-x LMS against speed, per order."""
    response: object
    """The simulated run (:func:`simulate_fxlms`), ``None`` when not simulated."""
    order: float
    """The order of the simulated run."""
    simulated_s: float
    """Simulated time, s."""
    wall_time_s: float
    """Computation time of the simulation, s."""

    @property
    def speed_ratio(self):
        """Simulated time over computation time (how many times faster than real time)."""
        return self.simulated_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def _track(self, cycles=8):
        info = self.response.fxlms
        tm, A = info.track(self.response, info.errors, cycles=cycles)
        rpm = np.interp(tm, np.asarray(self.response.time), info.rpm)
        _, X = info.track(self.response, [lim.stroke_output for lim in info.limits], cycles=cycles)
        return rpm, np.sum(np.abs(A) ** 2, axis=0), np.abs(X)

    def to_dict(self):
        """JSON data: the sweep, the run's settings and its order track."""
        out = dict(sweep=self.sweep.to_dict(), order=self.order)
        if self.response is not None:
            rpm, cost, X = self._track()
            out.update(fxlms=self.response.fxlms.to_dict(), simulated_s=self.simulated_s,
                       wall_time_s=self.wall_time_s, speed_ratio=self.speed_ratio,
                       track=dict(rpm=rpm, cost_db=10 * np.log10(np.maximum(cost, 1e-300)), stroke_m=X))
        return json_safe(out)

    def summary(self):
        """The sweep's summary and the simulated run in words."""
        lines = [self.sweep.summary()]
        if self.response is not None:
            info = self.response.fxlms
            rpm, cost, X = self._track()
            k = [abs(n - self.order) < 1e-12 for n in self.sweep.orders].index(True)
            harm = self.sweep.harmonic[k]
            c_h = np.interp(rpm, harm.rpm, harm.cost_active)
            gap = 10 * np.log10(cost / c_h)
            lines.append(f"simulated filtered-x LMS, order {self.order:g}: {self.simulated_s:.3g} s in "
                         f"{self.wall_time_s:.3g} s ({self.speed_ratio:.0f} times faster than real time)")
            lines += ["  " + t.strip() for t in info.summary().splitlines()[1:]]
            lines.append(f"  order track against the harmonic steady state: {np.min(gap):+.2f} to "
                         f"{np.max(gap):+.2f} dB (median {np.median(gap):+.2f} dB; positive = above it, e.g. "
                         "lagging a fast run-up)")
            for j, lim in enumerate(info.limits):
                cap = "unlimited" if lim.stroke_m is None else f"limit {lim.stroke_m * 1e3:g} mm"
                lines.append(f"  {lim.input}: largest stroke {np.max(X[j]) * 1e3:.3g} mm ({cap})")
        return "\n".join(lines)

    def plot(self, ax=None):
        """Force and stroke against speed (run-up) or the convergence in time (steady speed)."""
        from .plotting.feedforward import plot_fxlms, plot_fxlms_run_up, plot_orders

        if self.response is None:
            return plot_orders(self.sweep, ax=ax, order=self.order)
        if self.response.fxlms.rpm.min() == self.response.fxlms.rpm.max():
            return plot_fxlms(self.response, ax=ax)
        return plot_fxlms_run_up(self.response, self.sweep, ax=ax)


def run_engine_orders(system, engine, rpm, *, orders=None, outputs=None, sweep_rpm=None, limits="device",
                      simulate=True, static_torque_nm=0.0, controller=None, **fxlms):
    """Engine-order control of a system: an order sweep and a simulated filtered-x LMS run of the first order.

    Parameters
    ----------
    system : MountingSystem
    engine : Engine or float
        Excitation (see :func:`order_sweep`).
    rpm : float, (t, rpm) or SpeedProfile
        Speed of the simulated run.
    orders : sequence of float, optional
        Orders of the sweep (default the engine's); the run controls the first.
    outputs : list of str, optional
        Force outputs (error signals).
    sweep_rpm : array_like, optional
        Speeds of the sweep (default 109 speeds over the run's range, or the steady speed).
    limits : "device", None or dict
    simulate : bool
        Also run :func:`simulate_fxlms`.
    static_torque_nm : float
    controller : control.StateSpace, optional
        A feedback controller for the sweep (:func:`order_sweep`).
    **fxlms
        ``step_size``, ``leakage``, ``secondary_path_error_deg``, ``sample_rate_hz``, ... of the run
        (the sweep's harmonic version uses the same phase error and leakage).

    Returns
    -------
    EngineOrderResult
    """
    prof = SpeedProfile.coerce(rpm, fxlms.pop("t_end_s", None))
    if sweep_rpm is None:
        sweep_rpm = [prof.rpm_min] if prof.is_steady else np.linspace(prof.rpm_min, prof.rpm_max, 109)
    if isinstance(engine, Engine):
        ords = tuple(orders) if orders is not None else engine.order_numbers
    else:
        ords = tuple(orders) if orders is not None else (2.0,)
    sw = order_sweep(system, engine, sweep_rpm, orders=ords, outputs=outputs, limits=limits,
                     secondary_path_error_deg=fxlms.get("secondary_path_error_deg", 0.0),
                     leakage=fxlms.get("leakage", 0.0), controller=controller, static_torque_nm=static_torque_nm)
    resp, wall = None, 0.0
    if simulate:
        t0 = time.perf_counter()
        resp = simulate_fxlms(system, prof, order=ords[0], torque_nm=engine, outputs=sw.outputs, limits=limits,
                              static_torque_nm=static_torque_nm, **fxlms)
        wall = time.perf_counter() - t0
    return EngineOrderResult(sweep=sw, response=resp, order=float(ords[0]), simulated_s=prof.duration_s,
                             wall_time_s=wall)
