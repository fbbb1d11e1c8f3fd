"""Estimation of a quasi-linear hydraulic mount from measured ``K(f, X)`` (He and Singh 2005).

The model (:mod:`.model`) is estimated from vendor data only: steady-state
dynamic stiffness spectra at a few amplitudes.

What several amplitudes identify
--------------------------------
One amplitude cannot split the rubber from the fluid (:mod:`.model`).  He
and Singh attribute the amplitude dependence to the fluid: ``R_i(X)`` (track
flow losses grow with flow) and ``C_1(X)`` (upper-chamber bulge compliance),
with the rubber ``k_r, b_r``, the bellows ``C_2`` and the track inertance
``I_i`` (decoupler inertance ``I_d``) fixed.  Fitting all amplitudes jointly
with those *shared* and ``k_1 = A_r^2/C_1``, ``b_i = A_r^2 R_i`` (and
``b_d = A_r^2 R_d``) per amplitude makes the split identifiable as soon as
``C_1`` changes between amplitudes: ``m_i = (k_inf(X_a) - k_inf(X_b)) /
(w_p^2(X_a) - w_p^2(X_b))``.  This is the default
(``amplitude_dependent=None``); ``amplitude_dependent="all"`` fits every
amplitude independently.

Fit
---
:func:`scipy.optimize.least_squares` (trust-region reflective) in
log-parameters (positivity; generous bounds from the data scales), residual
the relative complex error ``(K_model - K_meas) / |K_meas|`` (real and
imaginary parts stacked), which weighs a 1 % error of ``|K|`` and a 0.01 rad
error of the loss angle alike at every frequency, as vendor data are
accurate relative to their size.  The Jacobian is analytic.  The start comes
from the data (:func:`data_derived_start`); no initial guess is asked for.

Identifiability: the covariance of the log-parameters is ``s^2 (J^T J)^-1``
with ``s`` the residual standard deviation (floored at
:data:`RESIDUAL_STD_FLOOR`), so its diagonal is the *relative* variance of
each parameter; a parameter whose relative standard deviation exceeds
:data:`~.report.POORLY_IDENTIFIED_RSTD` is reported as poorly identified
(never fixed silently).
"""

from __future__ import annotations

import os
import warnings

import numpy as np
import scipy.optimize

from ...errors import ActiveMountDeprecationWarning, ParameterError, SolverError
from ...validation import check, check_choice, check_size
from ..stiffness_data import StiffnessData
from .model import (
    _FIXED,
    _FREE,
    REGIME_BANDS_HZ,
    REGIMES,
    QuasiLinearMount,
    _characteristics,
    _stiffness,
)
from .report import QuasiLinearFit, QuasiLinearMismatchWarning

#: Most measured points fitted at once: the joint Jacobian holds 2 x points x parameters values (about
#: 30 parameters), and vendor data have a few hundred points; 20000 points keep it near 10 MB.
MAX_FIT_POINTS = 20_000

__all__ = [
    "estimate_quasilinear",
    "data_derived_start",
    "RESIDUAL_STD_FLOOR",
    "RETRY_RESIDUAL_RMS",
    "START_K2_OVER_K1",
    "START_MI_OVER_MD",
    "START_TRACK_ZETA",
    "TREND_MIN",
    "TREND_SIGMAS",
    "MAX_FIT_POINTS",
]

#: Floor of the residual standard deviation used in the covariance (relative,
#: typical repeatability of stiffness tests): a near-exact fit of noise-free data
#: must not make an ill-conditioned parameter look identified.
RESIDUAL_STD_FLOOR = 1e-3
#: RMS relative residual above which a free-decoupler fit is retried from
#: alternative starts (vendor data are rarely noisier than 1-2 %).
RETRY_RESIDUAL_RMS = 0.03
#: Ratio ``k_2/k_1 = C_1/C_2`` assumed by the start (bellows 10-100x softer
#: than the upper chamber); the fit moves it where the data can.
START_K2_OVER_K1 = 0.02
#: Track-to-decoupler mass ratio ``m_i/m_d`` and track damping ratio assumed by
#: the high-regime start, where the track resonance lies below the band.
START_MI_OVER_MD = 100.0
START_TRACK_ZETA = 0.2

#: The residual-trend check: the low-frequency residual of ``Re K`` must change monotonically
#: with amplitude by more than ``TREND_MIN`` (relative) and by more than ``TREND_SIGMAS``
#: standard errors before the fit warns of an amplitude-dependent rubber.
TREND_MIN = 0.025
TREND_SIGMAS = 4.0

_DEFAULT_VARYING = {"low": ("k_1", "b_i"), "high": ("k_1", "b_i", "b_d"), "both": ("k_1", "b_i", "b_d")}


# ------------------------------------------------------ data-derived start
def _single_resonance(f, K):
    """Estimate ``k_0, k_inf, w_p, zeta, b_r`` of ``K = k_inf + b_r s - (k_inf-k_0) w_p^2/(s^2+2 zeta w_p s+w_p^2)``.

    The resonance is placed at the peak of ``Im K`` (after removing the
    rubber's ``b_r omega``), not at the peak loss angle: for a lightly damped
    track ``Re K`` dips below the resonance and drags the loss-angle peak
    down (16.1 Hz against 19.1 Hz for Mount D), while ``Im K`` of a
    second-order branch peaks at ``w_p`` to within ``zeta^2``.  Its height
    ``(k_inf - k_0)/(2 zeta)`` gives the damping; ``Re K`` at the lowest and
    highest frequencies, corrected for the resonance's tails, give the
    plateaus.
    """
    w = 2 * np.pi * f
    k_lo_meas, k_hi_meas = K.real[0], K.real[-1]
    b_r = 0.0
    k0, kinf = max(k_lo_meas, 1e-3 * np.abs(K).max()), max(k_hi_meas, np.abs(K).max())
    for _ in range(4):
        im = K.imag - b_r * w
        i = int(np.argmax(im))
        if 0 < i < f.size - 1 and np.all(im[i - 1:i + 2] > 0):
            # parabolic peak in log frequency
            x = np.log(w[i - 1:i + 2])
            y = np.log(im[i - 1:i + 2])
            den = (x[0] - 2 * x[1] + x[2])
            xa, xb = x[1] - x[0], x[2] - x[1]
            c2 = ((y[2] - y[1]) / xb - (y[1] - y[0]) / xa) / ((xa + xb) / 2)
            c1 = (y[2] - y[0]) / (xa + xb)
            shift = -c1 / c2 if c2 < 0 and den != 0 else 0.0
            wp = float(np.exp(x[1] + np.clip(shift, -xa, xb)))
        else:
            wp = float(w[i])
        wp = max(wp, 1e-3)

        def shape(r, zeta):
            den = (1 - r**2) ** 2 + (2 * zeta * r) ** 2
            return (1 - r**2) / den, 2 * zeta * r / den  # Re, Im of w_p^2/(w_p^2 - w^2 + 2j zeta w_p w)

        zeta = 0.2
        for _ in range(3):
            delta = max(kinf - k0, 0.02 * k0)
            zeta = float(np.clip(delta / (2 * max(im[i], 1e-12 * delta)), 0.02, 2.0))
            g_lo, _ = shape(w[0] / wp, zeta)
            g_hi, _ = shape(w[-1] / wp, zeta)
            # Re K = k_inf - (k_inf - k_0) g at both ends: two linear equations in (k_0, k_inf)
            M = np.array([[g_lo, 1 - g_lo], [g_hi, 1 - g_hi]])
            try:
                k0_new, kinf_new = np.linalg.solve(M, [k_lo_meas, k_hi_meas])
            except np.linalg.LinAlgError:
                k0_new, kinf_new = k0, kinf
            if not (np.isfinite(k0_new) and np.isfinite(kinf_new)) or abs(np.linalg.cond(M)) > 1e6:
                k0_new, kinf_new = k_lo_meas, max(k_hi_meas, 2 * k_lo_meas)
            k0 = max(k0_new, 1e-3 * np.abs(K).max())
            kinf = max(kinf_new, 1.05 * k0)
        _, h_hi = shape(w[-1] / wp, zeta)
        b_r = max((K.imag[-1] - (kinf - k0) * h_hi) / w[-1], 1e-4 * kinf / w[-1])
    return dict(k0=k0, kinf=kinf, wp=wp, zeta=zeta, b_r=b_r)


def _mechanical_from_resonance(c, eps=START_K2_OVER_K1):
    """Mechanical parameters (fixed decoupler) with the canonical values ``c`` and ``k_2 = eps k_1``."""
    delta = c["kinf"] - c["k0"]
    k_1 = min(delta * (1 + eps), c["kinf"] - 0.1 * c["k0"])
    k_1 = max(k_1, 1.001 * delta) if 1.001 * delta < c["kinf"] else 0.9 * c["kinf"]
    k_r = c["kinf"] - k_1
    k_2 = max(k_1 * (k_1 - delta) / delta, 1e-6 * k_1)
    m_i = (k_1 + k_2) / c["wp"] ** 2
    b_i = 2 * c["zeta"] * c["wp"] * m_i
    return dict(k_r=k_r, b_r=c["b_r"], k_1=k_1, k_2=k_2, m_i=m_i, b_i=b_i)


def data_derived_start(f_hz, K, regime="low"):
    """Starting parameters for one amplitude, from the data alone.

    Parameters
    ----------
    f_hz : ndarray
        Frequencies in Hz, increasing.
    K : ndarray
        Measured complex stiffness in N/m.
    regime : {"low", "high", "both"}

    Returns
    -------
    dict
        Analogous mechanical parameters (SI).  ``low``: the track resonance
        from the data (:func:`_single_resonance`) and ``k_2/k_1`` =
        :data:`START_K2_OVER_K1`.  ``high``: the same estimate placed on the
        decoupler, with the track :data:`START_MI_OVER_MD` times heavier and
        damped at :data:`START_TRACK_ZETA`.  ``both``: the track from the
        data below 50 Hz, the decoupler from the data above.
    """
    f = np.asarray(f_hz, float)
    K = np.asarray(K, complex)
    if regime == "low":
        return _mechanical_from_resonance(_single_resonance(f, K))
    if regime == "high":
        c = _single_resonance(f, K)
        p = _mechanical_from_resonance(c)
        m_d, b_d = p["m_i"], p["b_i"]
        m_i = START_MI_OVER_MD * m_d
        b_i = 2 * START_TRACK_ZETA * np.sqrt(m_i * (p["k_1"] + p["k_2"]))
        return dict(p, m_i=m_i, b_i=b_i, m_d=m_d, b_d=b_d)
    lo, hi = f <= 50.0, f >= 50.0
    if lo.sum() < 4 or hi.sum() < 4:
        return data_derived_start(f, K, "high")
    c_lo = _single_resonance(f[lo], K[lo])
    c_hi = _single_resonance(f[hi], K[hi])
    c = dict(c_lo, kinf=max(c_hi["kinf"], 1.05 * c_lo["k0"]), b_r=c_hi["b_r"])
    p = _mechanical_from_resonance(c)
    m_d = (p["k_1"] + p["k_2"]) / c_hi["wp"] ** 2
    if m_d >= 0.5 * p["m_i"]:  # the decoupler must be the lighter path
        m_d = p["m_i"] / START_MI_OVER_MD
    b_d = 2 * c_hi["zeta"] * c_hi["wp"] * m_d
    return dict(p, m_d=m_d, b_d=b_d)


# -------------------------------------------------------------- estimation
def _bounds(names, f, K):
    """Generous physical bounds (log) from the data scales."""
    k_s = float(np.abs(K).max())
    fpos = f[f > 0]
    w_lo = 2 * np.pi * max(fpos.min() if fpos.size else 0.1, 0.1)
    w_hi = 2 * np.pi * max(f.max(), 1.0)
    lo = dict(k=1e-6 * k_s, b=1e-6 * k_s / w_hi, m=1e-6 * k_s / w_hi**2)
    hi = dict(k=1e3 * k_s, b=1e4 * k_s / w_lo, m=1e4 * k_s / w_lo**2)
    return (np.log([lo[n[0]] for n in names]), np.log([hi[n[0]] for n in names]))



# ------------------------------------------------------ the joint problem
class _JointProblem:
    """Least squares over every amplitude at once, in log-parameters.

    The parameter vector ``theta`` holds the shared parameters first, then
    the amplitude-dependent ones amplitude by amplitude; ``index[j, i]`` is
    the position in ``theta`` of parameter ``names[i]`` at amplitude ``j``.
    """

    def __init__(self, blocks, names, varying, amplitudes_mm, *, analytic_jac, max_nfev):
        self.blocks, self.names = blocks, names
        self.analytic_jac, self.max_nfev = analytic_jac, max_nfev
        self.index, self.labels = _parameter_layout(names, varying, amplitudes_mm)
        self.n_theta = len(self.labels)
        self.lo, self.hi = self._log_bounds()
        self.s_blocks = [2j * np.pi * f for f, _ in blocks]
        self.w_blocks = [1 / np.abs(K) for _, K in blocks]
        self.n_eval = 0

    def _log_bounds(self):
        all_f = np.concatenate([b[0] for b in self.blocks])
        all_K = np.concatenate([b[1] for b in self.blocks])
        lo = np.zeros(self.n_theta)
        hi = np.zeros(self.n_theta)
        blo, bhi = _bounds(self.names, all_f, all_K)
        for j in range(len(self.blocks)):
            lo[self.index[j]] = blo
            hi[self.index[j]] = bhi
        return lo, hi

    def theta_from(self, P):
        """Log-parameter vector of the parameter rows ``P`` (amplitudes x names), inside the bounds."""
        theta = np.zeros(self.n_theta)
        for j in range(len(self.blocks)):
            for i in range(len(self.names)):
                theta[self.index[j, i]] = np.log(P[j, i])
        return np.clip(theta, self.lo + 1e-9, self.hi - 1e-9)

    def unpack(self, theta):
        """Parameter rows (amplitudes x names) of a log-parameter vector."""
        return np.exp(theta[self.index])

    def residual(self, theta):
        """Relative complex error at every point, real parts then imaginary parts."""
        self.n_eval += 1
        P = self.unpack(theta)
        r = [(_stiffness(s, P[j]) - K) * w
             for j, (s, (_, K), w) in enumerate(zip(self.s_blocks, self.blocks, self.w_blocks))]
        r = np.concatenate(r)
        return np.concatenate([r.real, r.imag])

    def jacobian(self, theta):
        """Analytic Jacobian of :meth:`residual` with respect to ``theta``."""
        self.n_eval += 1
        P = self.unpack(theta)
        rows = []
        for j, (s, w) in enumerate(zip(self.s_blocks, self.w_blocks)):
            _, G = _stiffness(s, P[j], with_jac=True)
            Jj = np.zeros((s.size, self.n_theta), dtype=complex)
            np.add.at(Jj.T, self.index[j], (G * w[:, None]).T)
            rows.append(Jj)
        Jc = np.vstack(rows)
        return np.vstack([Jc.real, Jc.imag])

    def solve(self, P):
        """:func:`scipy.optimize.least_squares` from the parameter rows ``P``."""
        with np.errstate(over="ignore", invalid="ignore"):
            return scipy.optimize.least_squares(
                self.residual, self.theta_from(P), jac=self.jacobian if self.analytic_jac else "2-point",
                bounds=(self.lo, self.hi), method="trf", x_scale=1.0, xtol=1e-8, ftol=1e-8, gtol=1e-10,
                max_nfev=self.max_nfev,
            )


def _parameter_layout(names, varying, amplitudes_mm):
    """``index`` (amplitudes x names, positions in ``theta``) and the label of each entry of ``theta``."""
    index = np.zeros((len(amplitudes_mm), len(names)), dtype=int)
    labels, k = [], 0
    for i, n in enumerate(names):
        if n not in varying:
            index[:, i] = k
            labels.append(n)
            k += 1
    for j, a in enumerate(amplitudes_mm):
        for i, n in enumerate(names):
            if n in varying:
                index[j, i] = k
                labels.append(f"{n}@{a:g}mm")
                k += 1
    return index, labels


# ------------------------------------------------------------ the steps
def _checked_arguments(regime, A_r, f_band_hz, amplitude_dependent, jac, max_nfev, where):
    """Validated ``(A_r, band, names, varying, max_nfev)``; ``varying`` in the order of ``names``."""
    check_choice("regime", regime, REGIMES, where=where)
    A_r = check("A_r", A_r, shape=(), positive=True, allow_none=True, where=where)
    band = REGIME_BANDS_HZ[regime] if f_band_hz is None else tuple(
        check("f_band_hz", f_band_hz, shape=(2,), nonnegative=True, increasing=True, where=where))
    names = _FIXED if regime == "low" else _FREE
    if amplitude_dependent is None:
        varying = _DEFAULT_VARYING[regime]
    elif isinstance(amplitude_dependent, str) and amplitude_dependent == "all":
        varying = names
    else:
        varying = tuple(amplitude_dependent)
        for v in varying:
            check_choice("amplitude_dependent", v, names, where=where)
    varying = tuple(n for n in names if n in varying)
    check_choice("jac", jac, ("analytic", "2-point"), where=where)
    max_nfev = check("max_nfev", max_nfev, shape=(), integer=True, lower=1, where=where)
    return A_r, band, names, varying, max_nfev


def _amplitude_blocks(data, sel, band, regime, names, where):
    """``(f, K)`` in the band at each amplitude of ``data``; enough points for the model, or an error."""
    blocks = []
    for a in data.amplitudes_mm:
        f, K = sel.at(a) if np.any(np.isclose(sel.amplitude_mm, a)) else (np.zeros(0), np.zeros(0, complex))
        if f.size < len(names):
            raise ParameterError(
                f"{where}: {data.source or 'data'}: amplitude {a:g} mm has {f.size} points in the "
                f"'{regime}' band {band[0]:g}-{band[1]:g} Hz, too few for the {len(names)} parameters "
                f"of the {'free' if names == _FREE else 'fixed'}-decoupler model"
            )
        blocks.append((f, K))
    return blocks


def _joint_start(blocks, regime, names, varying):
    """Start rows (amplitudes x names): each amplitude's own start, shared parameters at their geometric mean."""
    starts = [data_derived_start(f, K, regime) for f, K in blocks]
    P0 = np.array([[s[n] for n in names] for s in starts])
    for i, n in enumerate(names):
        if n not in varying:
            P0[:, i] = np.exp(np.mean(np.log(P0[:, i])))
    if "k_r" not in varying and "k_1" in varying:
        # keep each amplitude's blocked stiffness k_r + k_1 where its data put it
        ir, i1 = names.index("k_r"), names.index("k_1")
        kinf = np.array([s["k_r"] + s["k_1"] for s in starts])
        P0[:, i1] = np.maximum(kinf - P0[:, ir], 0.05 * kinf)
    return P0


def _solve_with_retries(problem, P0):
    """Solve from ``P0``; a poor free-decoupler minimum is retried from other decoupler starts."""
    sol = problem.solve(P0)
    names, blocks = problem.names, problem.blocks
    if names == _FREE and np.sqrt(2 * np.mean(sol.fun**2)) > RETRY_RESIDUAL_RMS:
        # The free-decoupler start rests on assumed track/decoupler ratios; when
        # it lands in a poor minimum, retry from decoupler paths 3x lighter/heavier
        # and less/more damped, and keep the best.
        im, i_md, i_bd = names.index("b_r"), names.index("m_d"), names.index("b_d")
        for fm, fb in ((0.3, 0.3), (0.3, 3.0), (3.0, 0.3), (3.0, 3.0)):
            P = P0.copy()
            P[:, i_md] *= fm
            P[:, i_bd] *= fb
            P[:, im] = np.maximum(P[:, im], 0.3 * np.median([K.imag[-1] / (2 * np.pi * f[-1]) for f, K in blocks]))
            alt = problem.solve(P)
            if np.all(np.isfinite(alt.fun)) and alt.cost < sol.cost:
                sol = alt
    return sol


def _log_parameter_covariance(J, r, n_theta):
    """Covariance of the log-parameters, ``(cov, cov_pinv)``, via the SVD of the Jacobian ``J``.

    ``cov`` clips the singular values (null directions get a huge standard
    deviation, so they are reported poorly identified); ``cov_pinv`` drops
    them (exact for identifiable combinations).
    """
    dof = max(r.size - n_theta, 1)
    s_res = max(float(np.sqrt(np.sum(r**2) / dof)), RESIDUAL_STD_FLOOR)
    _, S, Vt = np.linalg.svd(J, full_matrices=False)
    tol = 1e-8 * S[0]
    inv_clip = 1 / np.maximum(S, tol) ** 2
    cov = s_res**2 * (Vt.T * inv_clip) @ Vt
    inv_pinv = np.where(S > tol, 1 / np.maximum(S, tol) ** 2, 0.0)
    cov_pinv = s_res**2 * (Vt.T * inv_pinv) @ Vt
    return cov, cov_pinv


def _characteristics_with_std(P, theta, index, cov_pinv):
    """Identifiable characteristics per amplitude and their relative std (delta method, name -> array)."""
    n_amp = P.shape[0]
    chars = [_characteristics(P[j]) for j in range(n_amp)]
    char_names = list(chars[0])
    char_std = {c: np.zeros(n_amp) for c in char_names}
    h = 1e-6
    for j in range(n_amp):
        base = np.array([chars[j][c] for c in char_names])
        grads = np.zeros((len(char_names), theta.size))
        for t in set(index[j].tolist()):
            th = theta.copy()
            th[t] += h
            cj = _characteristics(np.exp(th[index[j]]))
            grads[:, t] = (np.log([cj[c] for c in char_names]) - np.log(base)) / h
        var = np.einsum("ij,jk,ik->i", grads, cov_pinv, grads)
        for c, v in zip(char_names, var):
            char_std[c][j] = np.sqrt(max(v, 0.0))
    characteristics = {c: np.array([ch[c] for ch in chars]) for c in char_names}
    return characteristics, char_std


# --------------------------------------------------------- model mismatch
def _residual_trend(blocks, model, amplitudes_mm, varying):
    """Low-frequency residual per amplitude, and the words of a mismatch (or ``None``).

    With the rubber shared, a rubber whose stiffness changes with amplitude (the Payne effect of
    filled rubber: softening by a few percent per millimetre) shows as a systematic trend with
    amplitude of the residual of ``Re K`` at the low end of the band, where ``K`` is close to the
    static stiffness ``k_r + k_1 k_2 / (k_1 + k_2)``.
    """
    means, ses = [], []
    for (f, K), a in zip(blocks, amplitudes_mm):
        n = max(f.size // 3, 2)
        r = (model.dynamic_stiffness(f[:n], a) - K[:n]).real / np.abs(K[:n])
        means.append(float(np.mean(r)))
        ses.append(float(np.std(r, ddof=1) / np.sqrt(n)) if n > 1 else 0.0)
    means, ses = np.array(means), np.array(ses)
    if means.size < 2 or "k_r" in varying:
        return means, None
    d = np.diff(means)
    change = means[-1] - means[0]
    monotone = np.all(d > 0) or np.all(d < 0)
    if not monotone or abs(change) <= max(TREND_MIN, TREND_SIGMAS * np.hypot(ses[0], ses[-1])):
        return means, None
    words = ("the model is stiffer than the data at large amplitude" if change > 0 else
             "the model is softer than the data at large amplitude")
    msg = (f"the low-frequency residual of Re K changes systematically with amplitude, {100 * means[0]:+.2g} % at "
           f"{amplitudes_mm[0]:g} mm to {100 * means[-1]:+.2g} % at {amplitudes_mm[-1]:g} mm ({words}): the rubber's "
           "stiffness depends on the amplitude (e.g. the Payne effect of filled rubber), which the shared-rubber fit "
           "cannot represent; it biases the fluid split (k_2, i.e. C_2, and with it the static stiffness and k_r) and "
           "the amplitude laws of C_1 and R_i; refit with 'k_r' in amplitude_dependent")
    return means, msg


# -------------------------------------------------------------- estimation
def _read_deprecated_path(path):
    """The deprecated call form ``estimate_quasilinear(path)``: the file read by the io layer, with a warning."""
    # The one import of the io layer from mounts, at call time and for a deprecated form only
    # (tests/test_layering.py DEPRECATED_UPWARD_IMPORTS).
    from ...io.stiffness import read_stiffness_data

    warnings.warn("estimate_quasilinear: a file path as 'data' is deprecated; use "
                  "'activemount.io.read_stiffness_data(path)' and pass the StiffnessData",
                  ActiveMountDeprecationWarning, stacklevel=3)
    return read_stiffness_data(path)


def estimate_quasilinear(data, regime="low", A_r=None, *, f_band_hz=None, amplitude_dependent=None,
                         jac="analytic", max_nfev=400):
    """Estimate a quasi-linear hydraulic mount from measured ``K(f, X)``.

    Parameters
    ----------
    data : StiffnessData or path
        Measured spectra (read a CSV file with :func:`activemount.read_stiffness_data`).
        A file path is deprecated: it is read with that function, with an
        :class:`~activemount.errors.ActiveMountDeprecationWarning`.
    regime : {"low", "high", "both"}
        ``"low"``: decoupler fixed (closed, large amplitude), band up to 50 Hz,
        inertia-track resonance.  ``"high"``: decoupler free (small amplitude),
        band 50-300 Hz, decoupler resonance.  ``"both"``: decoupler free, all
        the data; a decoupler that closes at large amplitude shows as a large
        ``b_d`` there.
    A_r : float, optional
        Effective piston area in m^2; when given, fluid parameters are
        reported (``C_1 = A_r^2/k_1`` ...).  Without it they are not identifiable.
    f_band_hz : (float, float), optional
        Band to fit instead of the regime's default :data:`REGIME_BANDS_HZ`.
    amplitude_dependent : sequence of str or "all", optional
        Parameters fitted separately per amplitude; the rest are shared by all
        amplitudes.  Default: ``k_1, b_i`` (``C_1(X)``, ``R_i(X)``; and ``b_d``
        with a free decoupler).  ``"all"``: independent fits per amplitude.
    jac : {"analytic", "2-point"}
        Analytic Jacobian (default) or finite differences (for comparison).
    max_nfev : int
        Bound on optimiser iterations.

    Returns
    -------
    QuasiLinearMount
        With the estimation report in its ``fit`` attribute (:class:`QuasiLinearFit`).

    Raises
    ------
    ParameterError
        Bad arguments, or fewer points than parameters in the band.
    SolverError
        The optimiser produced non-finite values.

    Warns
    -----
    QuasiLinearMismatchWarning
        When the residuals show what the model cannot represent: with the rubber shared,
        a monotone trend with amplitude of the low-frequency residual larger than
        :data:`TREND_MIN` and :data:`TREND_SIGMAS` standard errors (an amplitude-dependent
        rubber; the message says what it biases).  The words are also in ``fit.mismatch``.
    """
    where = "estimate_quasilinear"
    if isinstance(data, (str, os.PathLike)):
        data = _read_deprecated_path(data)
    if not isinstance(data, StiffnessData):
        raise ParameterError(f"estimate_quasilinear: parameter 'data' must be StiffnessData, got "
                             f"{type(data).__name__}; read a CSV file with activemount.read_stiffness_data(path)")
    check_size(f"{where} of {len(data)} points", len(data), MAX_FIT_POINTS, unit="points",
               limit_name="activemount.mounts.quasilinear.fit.MAX_FIT_POINTS",
               hint="the joint least-squares Jacobian grows with points x parameters; thin the data (a few dozen "
                    "frequencies per amplitude identify every parameter) or fit amplitude ranges separately")
    A_r, band, names, varying, max_nfev = _checked_arguments(regime, A_r, f_band_hz, amplitude_dependent, jac,
                                                             max_nfev, where)
    sel = data.select(*band)
    amps = data.amplitudes_mm
    blocks = _amplitude_blocks(data, sel, band, regime, names, where)
    P0 = _joint_start(blocks, regime, names, varying)
    problem = _JointProblem(blocks, names, varying, amps, analytic_jac=jac == "analytic", max_nfev=max_nfev)
    sol = _solve_with_retries(problem, P0)
    if not np.all(np.isfinite(sol.x)) or not np.all(np.isfinite(sol.fun)):
        raise SolverError(f"{where}: the optimiser produced non-finite parameters ({sol.message})")
    n_used = problem.n_eval

    theta = sol.x
    P = problem.unpack(theta)
    r = problem.residual(theta)
    cov, cov_pinv = _log_parameter_covariance(problem.jacobian(theta), r, problem.n_theta)
    std_theta = np.sqrt(np.diag(cov))
    characteristics, char_std = _characteristics_with_std(P, theta, problem.index, cov_pinv)

    model = QuasiLinearMount(amplitudes_mm=amps, parameters={n: P[:, i] for i, n in enumerate(names)}, A_r=A_r)
    low_residual, mismatch = _residual_trend(blocks, model, amps, varying)
    if mismatch:
        warnings.warn(f"{where}: {data.source or 'data'}: {mismatch}", QuasiLinearMismatchWarning, stacklevel=2)
    fit = QuasiLinearFit(
        model=model, data=sel, regime=regime, f_band_hz=(float(band[0]), float(band[1])),
        amplitude_dependent=varying,
        relative_std={n: std_theta[problem.index[:, i]].copy() for i, n in enumerate(names)},
        correlation=cov / np.outer(std_theta, std_theta), fitted_labels=tuple(problem.labels),
        characteristics=characteristics, characteristics_relative_std=char_std,
        residual_std=float(np.sqrt(np.mean(r**2) * 2)), n_evaluations=int(n_used),
        success=bool(sol.success), message=str(sol.message), start={n: P0[:, i] for i, n in enumerate(names)},
        low_frequency_residual=low_residual, mismatch=mismatch,
    )
    object.__setattr__(model, "fit", fit)
    return model
