"""Filtered-x LMS engine-order feedforward in the time domain.

Each actuator command is a sinusoid locked to the crank angle ``phi``::

    u_j(t) = Re(W_j e^{j n phi(t)}) = w_c cos(n phi) + w_s sin(n phi),   W_j = w_c - j w_s

with one complex weight per actuator and order.  The reference ``e^{j n phi}``
comes from the crank (or ignition) signal, so the controller needs no
disturbance measurement; the weights adapt to minimise the sum of squared
error signals ``e`` with the filtered-x LMS algorithm (Widrow and Stearns
1985; Kuo and Morgan 1996; Elliott 2001)::

    W <- W - mu_k (G^H(f_k) sum_k e_k e^{-j n phi_k} + beta lambda W)  then  W <- P(W)

``G^`` is the controller's model of the secondary path at the current order
frequency, from the sampled plant, rotated by ``secondary_path_error_deg`` to
test robustness.  Normalisation: ``mu = 2 alpha f / (fs lambda)`` with
``lambda`` the largest eigenvalue of ``G^H G^``, so that with an exact model the
error converges with a time constant of ``1 / alpha`` order cycles
(``alpha = step_size``) whatever the speed and the plant gain.  ``beta``
(``leakage``) is a dimensionless leakage; ``P`` projects each weight onto its
stroke disc ``|x_A / u| |W_j| <= S_j`` so the weights never wind up against the
stroke limit.  ``docs/theory.md#fxlms``.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from ...deprecation import renamed_keywords
from ...errors import ParameterError, SolverError
from ...results import Result, json_safe
from ...validation import check, check_choice
from ..engine import SpeedProfile, demodulate, order_track
from ..limits import actuator_limits
from .common import (
    DEFAULT_STEP_SIZE,
    FxLMSDivergenceError,
    FxLMSDivergenceWarning,
    _actuators,
    _amplitude_function,
    _BlockSim,
    _check_common,
    _dfrf,
    _discrete,
    _errors,
    _simulate_open,
    _stroke_caps,
    sample_rate_rule,
)

__all__ = [
    "simulate_fxlms",
    "order_amplitudes",
    "convergence_cycles",
    "FxLMSInfo",
]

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
    """:class:`~activemount.active.limits.ActuatorLimits` of the driven inputs (the stroke is projected)."""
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


@renamed_keywords(t_start="t_start_s", t_end="t_end_s")
def order_amplitudes(response, signals=None, *, t_start_s=None, t_end_s=None, order=None):
    """Complex amplitudes of the order in a :func:`simulate_fxlms` response, by demodulation over whole cycles.

    Parameters
    ----------
    response : control.TimeResponseData
        From :func:`simulate_fxlms`.
    signals : list of str, optional
        Output names (default: every output).
    t_start_s, t_end_s : float, optional
        Window (s); default: the last quarter of the run (``t_start``, ``t_end`` are their deprecated names).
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
    t0 = t[0] + 0.75 * (t[-1] - t[0]) if t_start_s is None else t_start_s
    t1 = t[-1] if t_end_s is None else t_end_s
    Y = demodulate(t, np.asarray(response.outputs)[rows], info.crank_angle_rad, info.order if order is None else order,
                   t_start_s=t0, t_end_s=t1)
    return dict(zip(names, np.atleast_1d(Y)))


def convergence_cycles(response, *, tol_db=0.5, cycles_per_window=1):
    """Order cycles until the error cost stays within ``tol_db`` of its final value (steady speed).

    The cost is the sum of squared error amplitudes, demodulated over windows
    of whole revolutions holding at least ``cycles_per_window`` order cycles
    (:func:`~activemount.active.engine.order_track`); the final value is the mean of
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
        :class:`~activemount.active.engine.SpeedProfile`).
    order : float
        Engine order (``> 0``); its frequency is ``order rpm / 60`` Hz.
    torque_nm : float, (rpm, amplitude) or Engine
        Torque amplitude of the order (N m): constant, a table against speed,
        or an :class:`~activemount.active.engine.Engine` (its table for ``order``).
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
        Limits (:func:`~activemount.active.limits.actuator_limits`); the weights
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
