"""The harmonic (averaged) steady state of filtered-x LMS, computed without simulating.

The averaged algorithm ``W <- P(W - mu' (G^H (D + G W) + beta lambda W))`` has
a fixed point that :func:`harmonic_fxlms` computes directly: with an exact or
a uniformly phase-rotated secondary-path model and no leakage, the
least-squares optimum (the stroke-limited one under projection with an exact
model).  It is stable if every eigenvalue of ``G^H G + beta lambda I`` has a
positive real part; for one actuator ``cos(theta) > -beta``: a model phase
error below 90 degrees.  ``docs/theory.md#fxlms``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...results import Result, json_safe
from ...validation import check
from ..limits import _build_check, actuator_limits
from ..optimum import least_squares_bound
from ..sinusoidal import SinusoidalInputResult
from .common import (
    DEFAULT_STEP_SIZE,
    _actuators,
    _amplitude_function,
    _check_common,
    _errors,
    _stroke_caps,
    _stroke_only,
)

__all__ = [
    "harmonic_fxlms",
    "harmonic_convergence_cycles",
    "HarmonicFxLMSResult",
]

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
    """:class:`~activemount.active.limits.ActuatorCheck` of the fixed point against the device limits."""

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
        from ...plotting.feedforward import plot_harmonic_fxlms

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
        Actuator limits (see :func:`activemount.active.limits.actuator_limits`).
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
