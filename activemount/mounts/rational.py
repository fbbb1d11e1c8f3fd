"""Rational fit of a measured dynamic stiffness: a stable, passive, minimal mount element.

Engineers hold measured complex dynamic stiffness ``K(f)``, not lumped
parameters.  :func:`fit_rational` turns such data into a
:class:`RationalElement`,

.. math::

    K(s) = k_\\infty + c\\,s + \\sum_i \\frac{r_i}{s - p_i},

with real ``k_inf`` (N/m), ``c >= 0`` (N s/m) and poles ``p_i`` in the open
left half plane (real, or in conjugate pairs with conjugate residues), so
that the element has a minimal state-space block ``[x, x_dot] -> F_T`` like
every other element (``docs/theory.md#rational-fit``).

The fit is vector fitting with pole relocation (Gustavsen and Semlyen 1999), then
refines the poles on the true relative residual ``(K_fit - K) / |K|`` by variable projection (Golub
and Pereyra 1973), because vector fitting's fixed point is biased with noisy data.  Without ``order``
the order is the smallest that meets ``tol`` or, with noisy data, the smallest within 5 % of the least
two-fold cross-validation error (the data's noise floor); the choice is reported (:class:`RationalFit`).

A passive mount has ``Im K(j omega) >= 0`` for all ``omega >= 0`` (and ``K(0) >= 0``).  Passivity is
checked analytically (the frequencies where ``Im K`` changes sign) and on a dense grid; a fit that
violates it is made passive by perturbing its residues, ``k_inf`` and ``c`` with the poles fixed
(least squares under linear constraints, Lawson and Hanson 1974), and the error this adds is reported.
The derivation: ``docs/theory.md#rational-fit`` (section 4.7).

>>> import numpy as np
>>> from activemount.mounts import MOUNT_D
>>> f = np.geomspace(1, 200, 80)
>>> element = fit_rational(f, MOUNT_D.dynamic_stiffness(f))
>>> element.order, element.fit.rms_error < 1e-6, element.is_passive()
(2, True, True)
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.optimize

from ..errors import ParameterError, SolverError
from ..results import Result, json_safe
from ..validation import check
from .elements import ELEMENT_INPUTS, ELEMENT_OUTPUT, Element, _ret, as_f_hz

__all__ = [
    "RationalElement",
    "RationalFit",
    "PassivityCheck",
    "fit_rational",
    "check_passivity",
    "DEFAULT_TOLERANCE",
    "CV_SLACK",
    "PLATEAU_ORDERS",
    "MIN_POINTS",
    "DATA_PASSIVITY_TOLERANCE_DEG",
    "PASSIVITY_GRID_HZ",
]

#: Default RMS relative error (0.2 %) at which the automatic order choice stops.
DEFAULT_TOLERANCE = 2e-3
#: When no order meets the tolerance, the smallest order whose cross-validation error is within
#: this fraction of the least one is kept (a higher order would only fit the noise).
CV_SLACK = 0.05
#: The automatic order choice stops trying higher orders when this many orders above the best
#: one did not lower the cross-validation error (the noise floor is reached).
PLATEAU_ORDERS = 3
#: Fewest frequencies a fit accepts (an order-1 fit has four real unknowns in ``k_inf, c, r, p``).
MIN_POINTS = 4
#: A measured loss angle below minus this (degrees) cannot come from a passive mount: the
#: passive fit refuses such data (smaller negative values are measurement noise, fitted at 0).
DATA_PASSIVITY_TOLERANCE_DEG = 1.0
#: Frequency range (Hz) of the dense passivity grid reported with every fit, 20 points a decade.
PASSIVITY_GRID_HZ = (1e-3, 1e5)

_VF_ITERATIONS = 40
_ENFORCE_ROUNDS = 12
_REFINE_ITERATIONS = 40  # Gauss-Newton steps of the pole refinement (each costs one Jacobian)


# ----------------------------------------------------------------- poles and bases
def _split_poles(poles, tol=1e-9):
    """Real poles and the upper members of conjugate pairs of a pole set (complex array)."""
    poles = np.asarray(poles, complex)
    real = np.abs(poles.imag) <= tol * np.maximum(np.abs(poles), 1e-300)
    return np.sort(poles[real].real), poles[~real & (poles.imag > 0)]


def _basis(s, rp, cp):
    """Real-coefficient basis: ``1/(s-a)`` per real pole; ``1/(s-a) + 1/(s-a*)``, ``j/(s-a) - j/(s-a*)`` per pair."""
    s = np.asarray(s, complex)[:, None]
    cols = [1 / (s - rp[None, :])]
    if cp.size:
        g1, g2 = 1 / (s - cp[None, :]), 1 / (s - np.conj(cp)[None, :])
        pair = np.empty((s.shape[0], 2 * cp.size), complex)
        pair[:, 0::2] = g1 + g2
        pair[:, 1::2] = 1j * (g1 - g2)
        cols.append(pair)
    return np.hstack(cols)


def _real_form(rp, cp):
    """``(A, b)`` of the basis: ``C (sI - A)^-1 b`` with ``C = e_k^T`` is basis column ``k``."""
    n = rp.size + 2 * cp.size
    A = np.zeros((n, n))
    b = np.zeros(n)
    A[np.arange(rp.size), np.arange(rp.size)] = rp
    b[:rp.size] = 1.0
    for k, a in enumerate(cp):
        i = rp.size + 2 * k
        A[i:i + 2, i:i + 2] = [[a.real, a.imag], [-a.imag, a.real]]
        b[i] = 2.0
    return A, b


def _start_poles(order, start="pairs"):
    """Starting poles (scaled frequency, band about 1).

    ``"pairs"``: pairs ``-beta/100 +- j beta`` log-spaced (Gustavsen and Semlyen's recommendation),
    one real pole if the order is odd; ``"real"``: real poles log-spaced over the band, the
    relaxation spectrum of a viscoelastic rubber.
    """
    if start == "real":
        return -np.geomspace(0.01, 3.0, order), np.zeros(0, complex)
    n_pairs = order // 2
    beta = np.geomspace(0.05, 1.0, n_pairs) if n_pairs else np.zeros(0)
    cp = -beta / 100 + 1j * beta
    rp = np.array([-0.3]) if order % 2 else np.zeros(0)
    return rp, cp


def _stable(poles):
    """Reflect unstable poles into the left half plane and keep poles off the imaginary axis."""
    poles = np.asarray(poles, complex)
    re = -np.abs(poles.real)
    re = np.minimum(re, -1e-6 * np.abs(poles))
    return re + 1j * poles.imag


def _lstsq(M, y):
    """Least squares with column scaling (columns of very different size)."""
    scale = np.linalg.norm(M, axis=0)
    scale[scale == 0] = 1.0
    x = np.linalg.lstsq(M / scale, y, rcond=None)[0]
    return x / scale


def _stack(Mc):
    return np.vstack([Mc.real, Mc.imag])


def _vector_fit(s, K, w, order, start="pairs"):
    """Vector fitting of ``K(s)`` (scaled units) at fixed order: the relocated stable poles ``(rp, cp)``."""
    rp, cp = _start_poles(order, start)
    for _ in range(_VF_ITERATIONS):
        Phi = _basis(s, rp, cp)
        N = Phi.shape[1]
        Mc = np.hstack([Phi, np.ones((s.size, 1)), s[:, None], -K[:, None] * Phi]) * w[:, None]
        x = _lstsq(_stack(Mc), np.concatenate([(K * w).real, (K * w).imag]))
        ct = x[N + 2:]
        A, b = _real_form(rp, cp)
        new = _stable(np.linalg.eigvals(A - np.outer(b, ct)))
        nrp, ncp = _split_poles(new, tol=1e-7)
        if nrp.size + 2 * ncp.size != order:  # a pair split unevenly: keep the previous poles
            break
        old = np.sort_complex(np.concatenate([rp, cp]))
        rp, cp = nrp, ncp
        cur = np.sort_complex(np.concatenate([rp, cp]))
        if old.size == cur.size and np.all(np.abs(old - cur) <= 1e-10 * np.maximum(np.abs(cur), 1e-12)):
            break
    return rp, cp


def _design(s, rp, cp):
    """Complex design matrix of the linear parameters ``[basis coefficients, k_inf, c]``."""
    return np.hstack([_basis(s, rp, cp), np.ones((s.size, 1)), s[:, None]])


# --------------------------------------------------- residues of the real basis
def _residues(rp, cp, coef):
    """Poles and residues (complex arrays, conjugate pairs listed both) of basis coefficients."""
    nr = rp.size
    poles = list(rp.astype(complex))
    res = list(coef[:nr].astype(complex))
    for k, a in enumerate(cp):
        r = coef[nr + 2 * k] + 1j * coef[nr + 2 * k + 1]
        poles += [a, np.conj(a)]
        res += [r, np.conj(r)]
    return np.array(poles), np.array(res)


def _coefficients(poles, residues):
    """Inverse of :func:`_residues`: ``(rp, cp, coef)``."""
    rp, cp = _split_poles(poles)
    coef = []
    for a in rp:
        coef.append(float(residues[np.argmin(np.abs(poles - a))].real))
    for a in cp:
        r = residues[np.argmin(np.abs(poles - a))]
        coef += [float(r.real), float(r.imag)]
    return rp, cp, np.array(coef)


# ------------------------------------------------------------------- passivity
@dataclass(frozen=True)
class PassivityCheck(Result):
    """Passivity of a stiffness ``K(s)``: ``Im K(j omega) >= 0`` for all ``omega >= 0`` and ``K(0) >= 0``."""

    crossover_hz: np.ndarray
    """Frequencies (Hz) where ``Im K`` changes sign (purely imaginary zeros of ``G(s) + G(-s)``)."""
    violation_bands_hz: tuple
    """``(f_lo, f_hi)`` bands (Hz) where ``Im K < 0`` (``f_hi`` may be ``inf``)."""
    static_stiffness: float
    """``K(0)`` in N/m."""
    grid_f_hz: np.ndarray = field(repr=False)
    """The dense grid of the numerical check (Hz)."""
    grid_min_loss_angle_deg: float = 0.0
    """Smallest loss angle on the grid, degrees (the passivity margin; >= 0 when passive)."""
    grid_min_loss_angle_f_hz: float = 0.0
    """Where it occurs, Hz."""

    @property
    def passive(self):
        """True when neither test finds ``Im K < 0`` and ``K(0) >= 0``."""
        return not self.violation_bands_hz and self.grid_min_loss_angle_deg >= 0 and self.static_stiffness >= 0

    def _display_facts(self):
        """The verdict, the smallest loss angle (deg) and ``K(0)`` (N/m)."""
        return [(None, "passive" if self.passive else "NOT passive"),
                ("smallest loss angle", f"{self.grid_min_loss_angle_deg:.4g} deg"),
                ("K(0)", f"{self.static_stiffness:.4g} N/m")]

    def summary(self):
        bands = ", ".join(f"{lo:.4g}-{hi:.4g} Hz" for lo, hi in self.violation_bands_hz) or "none"
        return (f"passivity: {'passive' if self.passive else 'NOT passive'}; Im K < 0 bands (analytic): {bands}; "
                f"smallest loss angle on {self.grid_f_hz[0]:g}-{self.grid_f_hz[-1]:g} Hz: "
                f"{self.grid_min_loss_angle_deg:.4g} deg at {self.grid_min_loss_angle_f_hz:.4g} Hz; "
                f"K(0) = {self.static_stiffness:.6g} N/m")

    def to_dict(self):
        return json_safe(dict(passive=self.passive, crossover_hz=self.crossover_hz,
                              violation_bands_hz=[list(b) for b in self.violation_bands_hz],
                              static_stiffness_n_per_m=self.static_stiffness,
                              grid_range_hz=[self.grid_f_hz[0], self.grid_f_hz[-1]],
                              grid_min_loss_angle_deg=self.grid_min_loss_angle_deg,
                              grid_min_loss_angle_f_hz=self.grid_min_loss_angle_f_hz))


def _impedance_realization(poles, residues, c):
    """Real ``(A, B, C, D)`` of ``G(s) = c + sum (r/p) / (s - p)``: ``Im K(j w) = w Re G(j w)``."""
    rp, cp, coef = _coefficients(poles, residues / poles)
    A, b = _real_form(rp, cp)
    return A, b[:, None], coef[None, :], np.array([[c]])


def _re_G(poles, residues, c, w):
    """``Re G(j w) = Im K(j w) / w`` (with its limit at ``w = 0``), for an array ``w`` (rad/s)."""
    w = np.asarray(w, float)
    rr = residues / poles
    return c + np.real(np.sum(rr[None, :] / (1j * w[:, None] - poles[None, :]), axis=1))


def _crossovers(poles, residues, c):
    """Positive frequencies (rad/s) of the purely imaginary zeros of ``G(s) + G(-s)``."""
    if poles.size == 0:
        return np.zeros(0)
    wref = float(np.median(np.abs(poles)))
    A, B, C, D = _impedance_realization(poles / wref, residues / wref, c * wref)
    n = A.shape[0]
    # Phi(s) = G(s) + G(-s): states of G and of G(-s) = -C (sI + A)^-1 B + D.
    Ap = scipy.linalg.block_diag(A, -A)
    Bp = np.vstack([B, B])
    Cp = np.hstack([C, -C])
    Dp = 2 * D
    M = np.block([[Ap, Bp], [Cp, Dp]])
    E = scipy.linalg.block_diag(np.eye(2 * n), np.zeros((1, 1)))
    z = scipy.linalg.eigvals(M, E)
    z = z[np.isfinite(z)]
    on_axis = np.abs(z.real) <= 1e-6 * np.maximum(np.abs(z), 1e-12)
    w = np.unique(np.round(np.abs(z[on_axis].imag), 12))
    return np.sort(w[w > 0]) * wref


def check_passivity(poles, residues, k_inf, c, grid_hz=PASSIVITY_GRID_HZ):
    """Passivity of ``K(s) = k_inf + c s + sum r_i / (s - p_i)``, analytically and on a dense grid.

    Parameters
    ----------
    poles, residues : complex array_like
        Stable poles (rad/s) and residues (N/m rad/s), conjugate pairs listed both.
    k_inf : float
        Constant term, N/m.
    c : float
        Coefficient of ``s``, N s/m.
    grid_hz : (float, float)
        Range of the dense check grid, Hz (20 points a decade).

    Returns
    -------
    PassivityCheck
    """
    poles = np.asarray(poles, complex)
    residues = np.asarray(residues, complex)
    wc = _crossovers(poles, residues, c)
    edges = np.concatenate([[0.0], wc, [np.inf]])
    bands = []
    wp = float(np.median(np.abs(poles))) if poles.size else 1.0
    for lo, hi in itertools.pairwise(edges):
        if np.isinf(hi):
            probe = [2 * lo, 1e3 * max(lo, wp)] if lo > 0 else wp * np.array([1e-3, 1.0, 1e3])
        elif lo == 0:
            probe = [0.5 * hi]
        else:
            probe = [np.sqrt(lo * hi)]
        if np.min(_re_G(poles, residues, c, probe)) < 0:
            bands.append((lo / (2 * np.pi), hi / (2 * np.pi)))
    if c < 0 and not (bands and np.isinf(bands[-1][1])):
        bands.append((edges[-2] / (2 * np.pi), np.inf))
    lo_hz, hi_hz = grid_hz
    f = np.geomspace(lo_hz, hi_hz, round(20 * np.log10(hi_hz / lo_hz)) + 1)
    s = 2j * np.pi * f
    K = k_inf + c * s + np.sum(residues[None, :] / (s[:, None] - poles[None, :]), axis=1)
    phi = np.degrees(np.angle(K))
    i = int(np.argmin(phi))
    K0 = float(np.real(k_inf - np.sum(residues / poles)))
    return PassivityCheck(crossover_hz=wc / (2 * np.pi), violation_bands_hz=tuple(bands), static_stiffness=K0,
                          grid_f_hz=f, grid_min_loss_angle_deg=float(phi[i]), grid_min_loss_angle_f_hz=float(f[i]))


def _lsi(E, f, G, h):
    """``min ||E x - f||`` subject to ``G x >= h`` (Lawson and Hanson: LSI -> LDP -> NNLS)."""
    Q, R = np.linalg.qr(E)
    if np.min(np.abs(np.diag(R))) <= 1e-13 * np.max(np.abs(np.diag(R))):
        raise SolverError("fit_rational: the constrained refit is rank deficient (poles too close together)")
    Rinv = scipy.linalg.solve_triangular(R, np.eye(R.shape[0]))
    x0 = Rinv @ (Q.T @ f)
    Gt = G @ Rinv
    ht = h - G @ x0
    if np.all(ht <= 0):
        return x0
    # least-distance problem min ||y|| s.t. Gt y >= ht, through NNLS
    Em = np.vstack([Gt.T, ht[None, :]])
    e = np.zeros(Em.shape[0])
    e[-1] = 1.0
    scale = max(np.abs(Em).max(), 1e-300)
    u, _ = scipy.optimize.nnls(Em / scale, e, maxiter=50 * Em.shape[1])
    r = Em @ u / scale - e
    if abs(r[-1]) < 1e-12:
        raise SolverError("fit_rational: the passivity constraints are infeasible for these poles")
    y = -r[:-1] / r[-1]
    return x0 + Rinv @ y


# ------------------------------------------------------------------------- result
@dataclass(frozen=True, eq=False)
class RationalFit(Result):
    """Outcome of :func:`fit_rational`: the data, the error per frequency, the order choice, passivity."""

    f_hz: np.ndarray = field(repr=False)
    """Frequencies of the data, Hz."""
    K_data: np.ndarray = field(repr=False)
    """Measured complex stiffness, N/m."""
    K_fit: np.ndarray = field(repr=False)
    """The fitted element's stiffness at :attr:`f_hz`, N/m."""
    order: int
    """Number of poles (states) of the element."""
    order_choice: str
    """How the order was chosen (given, or the rule and the numbers it used)."""
    tolerance: float
    """RMS relative error the automatic order choice aimed at."""
    noise_floor: float | None
    """Least two-fold cross-validation error of the orders tried (the data's noise floor); ``None``
    when the order was given or an order met the tolerance."""
    rms_by_order: dict = field(repr=False)
    """RMS relative error of every order tried, order -> value."""
    passivity: PassivityCheck | None
    """Passivity of the final element (``None`` when not asked)."""
    enforced: bool
    """True when the unconstrained fit was not passive and its residues were perturbed."""
    rms_error_before_enforcement: float | None
    """RMS relative error of the unconstrained fit, when the enforcement changed it."""
    terms: tuple = field(repr=False, default=())
    """``(k_inf, c, poles, residues)`` of the fitted element (see :class:`RationalElement`)."""

    def stiffness(self, f_hz):
        """The fitted ``K(j 2 pi f)`` (N/m) at any frequencies (Hz), off the data too."""
        k_inf, c, poles, residues = self.terms
        s = 2j * np.pi * np.atleast_1d(np.asarray(f_hz, float))
        return k_inf + c * s + np.sum(residues[None, :] / (s[:, None] - poles[None, :]), axis=1)

    @property
    def relative_error(self):
        """``(K_fit - K_data) / |K_data|`` per frequency (complex)."""
        return (self.K_fit - self.K_data) / np.abs(self.K_data)

    @property
    def magnitude_error(self):
        """Relative error of ``|K|`` per frequency."""
        return np.abs(self.K_fit) / np.abs(self.K_data) - 1

    @property
    def loss_angle_error_deg(self):
        """Error of the loss angle per frequency, degrees."""
        return np.degrees(np.angle(self.K_fit / self.K_data))

    @property
    def rms_error(self):
        """RMS of the relative complex error."""
        return float(np.sqrt(np.mean(np.abs(self.relative_error) ** 2)))

    @property
    def max_magnitude_error(self):
        return float(np.max(np.abs(self.magnitude_error)))

    @property
    def max_loss_angle_error_deg(self):
        return float(np.max(np.abs(self.loss_angle_error_deg)))

    def _display_facts(self):
        """Order, points and band (Hz), the RMS error (percent) and passivity."""
        facts = [("order", f"{self.order}"), ("points", f"{self.f_hz.size}"),
                 ("f", f"{self.f_hz.min():.4g}-{self.f_hz.max():.4g} Hz"),
                 ("rms error", f"{100 * self.rms_error:.4g} %")]
        if self.passivity is not None:
            facts.append((None, "passive" if self.passivity.passive else "NOT passive"))
        return facts

    def summary(self):
        lines = [f"rational fit of {self.f_hz.size} points, {self.f_hz[0]:g}-{self.f_hz[-1]:g} Hz: order "
                 f"{self.order} ({self.order_choice})",
                 f"error: rms {100 * self.rms_error:.3g} %, max |K| {100 * self.max_magnitude_error:.3g} %, "
                 f"max loss angle {self.max_loss_angle_error_deg:.3g} deg"]
        if self.enforced:
            lines.append(f"passivity enforced: rms error {100 * self.rms_error_before_enforcement:.3g} % -> "
                         f"{100 * self.rms_error:.3g} %")
        if self.passivity is not None:
            lines.append(self.passivity.summary())
        return "\n".join(lines)

    def to_dict(self):
        return json_safe(dict(
            order=self.order, order_choice=self.order_choice, tolerance=self.tolerance,
            noise_floor=self.noise_floor, rms_by_order={str(k): v for k, v in self.rms_by_order.items()},
            f_hz=self.f_hz, magnitude_error=self.magnitude_error, loss_angle_error_deg=self.loss_angle_error_deg,
            rms_error=self.rms_error, max_magnitude_error=self.max_magnitude_error,
            max_loss_angle_error_deg=self.max_loss_angle_error_deg,
            passivity=None if self.passivity is None else self.passivity.to_dict(),
            enforced=self.enforced, rms_error_before_enforcement=self.rms_error_before_enforcement))

    def plot(self, ax=None, **kwargs):
        """Data against fit and the error per frequency; see :func:`.plotting.estimation.plot_rational_fit`."""
        from ..plotting.estimation import plot_rational_fit

        return plot_rational_fit(self, ax=ax, **kwargs)


# ------------------------------------------------------------------------ element
@dataclass(frozen=True, eq=False)
class RationalElement(Element):
    """Element with a rational dynamic stiffness ``K(s) = k_inf + c s + sum r_i / (s - p_i)``.

    Usually made by :func:`fit_rational` from measured data; its ``fit``
    holds the fit report.

    Examples
    --------
    A standard linear solid, ``K = k_0 + k_1 s / (s + a)`` = ``k_0 + k_1 - k_1 a / (s + a)``:

    >>> e = RationalElement(k_inf=3e5, c=0.0, poles=[-200.0], residues=[-1e5 * 200])
    >>> round(e.static_stiffness)      # k_inf - r / p = k_0
    200000
    >>> e.is_passive()
    True
    """

    k_inf: float
    """Constant term of ``K(s)`` in N/m (the stiffness the poles' terms add to at high frequency)."""
    c: float
    """Coefficient of ``s`` (viscous damping at high frequency) in N s/m."""
    poles: np.ndarray = field(repr=False)
    """Poles in rad/s (real, or conjugate pairs both listed), in the open left half plane."""
    residues: np.ndarray = field(repr=False)
    """Residues in N/m rad/s, real for real poles, conjugate for conjugate poles."""
    fit: RationalFit | None = field(default=None, repr=False, compare=False)
    """The fit that produced the element, or ``None``."""

    model = "measured"

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "k_inf", check("k_inf", self.k_inf, shape=(), where=where))
        object.__setattr__(self, "c", check("c", self.c, shape=(), where=where))
        p = np.atleast_1d(np.asarray(self.poles, dtype=complex))
        r = np.atleast_1d(np.asarray(self.residues, dtype=complex))
        if p.ndim != 1 or r.shape != p.shape:
            raise ParameterError(f"{where}: parameters 'poles' (shape {p.shape}) and 'residues' (shape {r.shape}) "
                                 "violate the rule: one residue per pole, 1-D")
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(r))):
            raise ParameterError(f"{where}: parameters 'poles' and 'residues' must be finite")
        if np.any(p.real >= 0):
            bad = p[p.real >= 0][0]
            raise ParameterError(f"{where}: parameter 'poles' has {bad:.6g}, which violates the rule: poles must "
                                 "lie in the open left half plane (a stable element)")
        rp, cp, coef = _coefficients(p, r)
        poles, res = _residues(rp, cp, coef)
        if poles.size != p.size or not np.allclose(np.sort_complex(poles), np.sort_complex(p), rtol=1e-9, atol=0) \
                or not np.allclose(np.sort_complex(res), np.sort_complex(r), rtol=1e-7,
                                   atol=1e-12 * max(np.abs(r).max(), 1e-300)):
            raise ParameterError(f"{where}: parameters 'poles' and 'residues' violate the rule: complex poles come "
                                 "in conjugate pairs with conjugate residues, real poles have real residues")
        for name, val in (("poles", poles), ("residues", res)):
            val.setflags(write=False)
            object.__setattr__(self, name, val)

    def __repr__(self):
        return (f"RationalElement(order {self.order}, K(0) = {self.static_stiffness:.6g} N/m, "
                f"k_inf = {self.k_inf:.6g} N/m, c = {self.c:.6g} N s/m)")

    @property
    def order(self):
        """Number of poles (states)."""
        return int(self.poles.size)

    def dynamic_stiffness(self, f_hz):
        f = as_f_hz(f_hz)
        s = 2j * np.pi * f
        K = self.k_inf + self.c * s + np.sum(self.residues[None, :] / (s[:, None] - self.poles[None, :]), axis=1)
        return _ret(f_hz, K)

    @property
    def static_stiffness(self):
        """``K(0) = k_inf - sum r_i / p_i`` in N/m."""
        return float(np.real(self.k_inf - np.sum(self.residues / self.poles)))

    def passivity(self, grid_hz=PASSIVITY_GRID_HZ):
        """:class:`PassivityCheck` of the element (analytic and dense-grid)."""
        return check_passivity(self.poles, self.residues, self.k_inf, self.c, grid_hz)

    def is_passive(self):
        """True when ``Im K(j omega) >= 0`` at every frequency and ``K(0) >= 0``."""
        return self.passivity().passive

    def statespace(self, name=None):
        """Minimal state-space block ``[x, x_dot] -> F_T``: one state per real pole, two per pair.

        States are scaled so that a unit deflection gives states of the
        order of one: ``xi' = p xi + |p| x`` for a real pole (output
        ``r / |p| xi``), the real 2x2 form ``[[Re p, Im p], [-Im p, Re p]]``
        with input ``[2 |p|, 0]`` for a pair.  ``x_dot`` enters through ``c``.
        """
        import control

        rp, cp, coef = _coefficients(self.poles, self.residues)
        A, b = _real_form(rp, cp)
        mags = np.concatenate([np.abs(rp), np.repeat(np.abs(cp), 2)])
        B = np.zeros((A.shape[0], 2))
        B[:, 0] = b * mags
        C = (coef / np.maximum(mags, 1e-300))[None, :]
        D = np.array([[self.k_inf, self.c]])
        states = [f"xi_{i}" for i in range(A.shape[0])] or None
        return control.ss(A, B, C, D, inputs=list(ELEMENT_INPUTS), outputs=[ELEMENT_OUTPUT], states=states,
                          name=name)


# ---------------------------------------------------------------------------- fit
def _checked_data(f_hz, K, where):
    f = np.asarray(f_hz, dtype=float) if np.ndim(f_hz) else np.atleast_1d(np.asarray(f_hz, float))
    f = check("f_hz", f, shape=(None,), nonnegative=True, where=where)
    Kc = np.asarray(K, dtype=complex)
    if Kc.shape != f.shape:
        raise ParameterError(f"{where}: parameter 'K' has shape {Kc.shape}, which violates the rule: one complex "
                             f"stiffness per frequency, shape {f.shape}")
    if not np.all(np.isfinite(Kc)):
        i = int(np.flatnonzero(~np.isfinite(Kc))[0])
        raise ParameterError(f"{where}: parameter 'K' = {Kc[i]} at {f[i]:g} Hz violates the rule: must be finite")
    if np.any(np.abs(Kc) == 0):
        i = int(np.flatnonzero(np.abs(Kc) == 0)[0])
        raise ParameterError(f"{where}: parameter 'K' = 0 at {f[i]:g} Hz violates the rule: a mount's |K| is > 0")
    order = np.argsort(f)
    f, Kc = f[order], Kc[order]
    if np.any(np.diff(f) == 0):
        i = int(np.flatnonzero(np.diff(f) == 0)[0])
        raise ParameterError(f"{where}: parameter 'f_hz' repeats {f[i]:g} Hz; one stiffness per frequency")
    if f.size < MIN_POINTS:
        raise ParameterError(f"{where}: {f.size} frequencies are too few for a rational fit; at least "
                             f"{MIN_POINTS} are needed (order 1 has {MIN_POINTS} real unknowns)")
    if f[0] == 0 and abs(Kc[0].imag) > 1e-9 * abs(Kc[0]):
        raise ParameterError(f"{where}: parameter 'K' at 0 Hz = {Kc[0]} violates the rule: the static stiffness "
                             "is real")
    return f, Kc


def _refuse_active_data(f, K, where):
    phi = np.degrees(np.angle(K))
    bad = phi < -DATA_PASSIVITY_TOLERANCE_DEG
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(
            f"{where}: the data cannot be fitted passively: loss angle {phi[i]:.3g} deg at {f[i]:g} Hz "
            f"(Im K < 0 on {int(bad.sum())} points) violates the rule Im K >= 0 of a passive mount (more than "
            f"{DATA_PASSIVITY_TOLERANCE_DEG:g} deg below 0 is not noise); check the sign convention of the "
            "loss angle, or fit with passive=False")
    if np.real(K[0]) <= 0 and f[0] < 1e-3 * f[-1]:
        raise ParameterError(f"{where}: Re K = {K[0].real:.6g} N/m at {f[0]:g} Hz violates the rule: a mount's "
                             "static stiffness is positive")


def _linear_fit(s, K, w, rp, cp):
    """Residues, ``k_inf`` and ``c`` for fixed poles (weighted linear least squares): ``(theta, error)``."""
    D = _design(s, rp, cp)
    theta = _lstsq(_stack(D * w[:, None]), np.concatenate([(K * w).real, (K * w).imag]))
    return theta, (D @ theta - K) * w


def _refine(s, K, w, rp, cp):
    """Poles of the weighted least-squares optimum near the vector-fitting poles (variable projection).

    Vector fitting minimises ``|sigma K - p|`` rather than ``|K - p / sigma|``; with noisy data its
    fixed point is biased (spurious lightly damped pairs).  The poles are therefore refined by
    :func:`scipy.optimize.least_squares` on the true residual, the linear parameters eliminated
    (Golub and Pereyra's variable projection), real poles as ``log(-a)`` and pairs as
    ``log(-Re a), log(Im a)``.
    """
    nr, nc = rp.size, cp.size

    def unpack(x):
        return -np.exp(x[:nr]), -np.exp(x[nr:nr + nc]) + 1j * np.exp(x[nr + nc:])

    def residual(x):
        a, b = unpack(x)
        r = _linear_fit(s, K, w, a, b)[1]
        return np.concatenate([r.real, r.imag])

    x0 = np.concatenate([np.log(-rp), np.log(np.maximum(-cp.real, 1e-9)), np.log(cp.imag)])
    lo, hi = np.log(1e-7), np.log(1e4)
    x0 = np.clip(x0, lo + 1e-9, hi - 1e-9)
    with np.errstate(all="ignore"):
        sol = scipy.optimize.least_squares(residual, x0, bounds=(lo, hi), method="trf", xtol=1e-10, ftol=1e-12,
                                           max_nfev=_REFINE_ITERATIONS)
    if not np.all(np.isfinite(sol.fun)) or sol.cost > 0.5 * np.sum(residual(x0) ** 2):
        return rp, cp
    a, b = unpack(sol.x)
    return np.sort(a), b


def _fit_order(s, K, w, order, previous=None):
    """Fit at one order (scaled units): vector fitting, then the least-squares poles; ``(rp, cp, theta, rms)``.

    Starts: the two of :func:`_start_poles` and, given the fit of the order below (``previous``),
    its poles with one real pole added at the top of the band, so that the error does not grow
    with the order for want of a good start.
    """
    best = None
    starts = ["pairs", "real"] + ([previous] if previous is not None else [])
    for start in starts:
        if isinstance(start, str):
            rp, cp = _vector_fit(s, K, w, order, start)
        else:
            rp, cp = np.sort(np.append(start[0], -1.0)), start[1]
        rp, cp = _refine(s, K, w, rp, cp)
        theta, err = _linear_fit(s, K, w, rp, cp)
        rms = float(np.sqrt(np.mean(np.abs(err) ** 2)))
        if best is None or rms < best[3]:
            best = (rp, cp, theta, rms)
    return best


def _prune(s, K, w, rp, cp, theta):
    """Drop poles whose terms are negligible over the data (keeps the realization minimal)."""
    Phi = _basis(s, rp, cp)
    kmax = np.abs(K).max()
    keep_r = [i for i in range(rp.size) if np.abs(Phi[:, i] * theta[i]).max() > 1e-9 * kmax]
    keep_c = [k for k in range(cp.size)
              if np.abs(Phi[:, rp.size + 2 * k:rp.size + 2 * k + 2] @ theta[rp.size + 2 * k:rp.size + 2 * k + 2]).max()
              > 1e-9 * kmax]
    if len(keep_r) == rp.size and len(keep_c) == cp.size:
        return rp, cp, theta
    rp, cp = rp[keep_r], cp[keep_c]
    Mc = _design(s, rp, cp) * w[:, None]
    theta = _lstsq(_stack(Mc), np.concatenate([(K * w).real, (K * w).imag]))
    return rp, cp, theta


def _constraint_rows(w, rp, cp):
    """Rows ``g`` with ``g @ theta = Re G(j w) = Im K(j w) / w`` (and the limit at ``w = 0``)."""
    w = np.asarray(w, float)
    rows = np.empty((w.size, rp.size + 2 * cp.size + 2))
    pos = w > 0
    if np.any(pos):
        D = _design(1j * w[pos], rp, cp)
        rows[pos] = D.imag / w[pos][:, None]
    if np.any(~pos):
        # d/dw Im phi(j w) at 0 = Re phi'(0): -Re(1/a^2) per pole term; c contributes 1, k_inf 0
        d = -1 / rp**2
        g = [d.real]
        if cp.size:
            ga, gb = -1 / cp**2, -1 / np.conj(cp) ** 2
            pair = np.empty(2 * cp.size)
            pair[0::2] = np.real(ga + gb)
            pair[1::2] = np.real(1j * (ga - gb))
            g.append(pair)
        rows[~pos] = np.concatenate(g + [[0.0, 1.0]])[None, :]
    return rows


def _enforce(s, K, w, rp, cp, theta, wmax_scaled):
    """Least squares under ``Re G(j w_m) >= margin``, ``c >= 0``, ``K(0) >= 0``, until the analytic test passes."""
    Mc = _design(s, rp, cp) * w[:, None]
    E = _stack(Mc)
    y = np.concatenate([(K * w).real, (K * w).imag])
    scale = np.linalg.norm(E, axis=0)
    scale[scale == 0] = 1.0
    grid = np.concatenate([[0.0], np.geomspace(1e-6 * s.imag.min(initial=1.0) if s.imag.min() > 0 else 1e-6,
                                               1e4 * wmax_scaled, 400)])
    margin = 1e-6 * float(np.median(np.maximum(K.imag, 0) / np.maximum(s.imag, 1e-12)) + 1e-12)
    extra = np.zeros(0)
    n = theta.size
    k0_row = np.concatenate([np.real(_basis(np.zeros(1), rp, cp))[0], [1.0, 0.0]])
    for _ in range(_ENFORCE_ROUNDS):
        wm = np.concatenate([grid, extra])
        G = _constraint_rows(wm, rp, cp)
        c_row = np.zeros(n)
        c_row[-1] = 1.0
        G = np.vstack([G, c_row, k0_row])
        h = np.concatenate([np.full(wm.size, margin), [0.0, 0.0]])
        x = _lsi(E / scale, y, G / scale, h)
        theta = x / scale
        poles, res = _residues(rp, cp, theta[:-2])
        chk = check_passivity(poles, res, theta[-2], theta[-1], grid_hz=(1e-7, 1e7))
        if chk.passive:
            return theta
        add = []
        for lo, hi in chk.violation_bands_hz:
            lo_w, hi_w = 2 * np.pi * lo, 2 * np.pi * (hi if np.isfinite(hi) else 10 * max(lo, 1.0))
            add.append(np.geomspace(max(lo_w, 1e-9), hi_w, 30) if lo_w > 0 else np.linspace(0, hi_w, 30))
        if not add:
            add.append(np.array([2 * np.pi * chk.grid_min_loss_angle_f_hz]))
        extra = np.concatenate([extra] + add)
    raise SolverError("fit_rational: passivity enforcement did not converge; the data may not admit a passive fit "
                      "of this order (try another order or passive=False)")


def _cross_validation_error(s, K, w, order, previous):
    """RMS relative error at the left-out points of two folds (even and odd points), each fitted on the other.

    ``previous`` maps each fold to the poles of its fit at the order below (updated in place).
    """
    err = []
    for fold in (0, 1):
        train = np.arange(s.size) % 2 == fold
        rp, cp, theta, _ = _fit_order(s[train], K[train], w[train], order, previous.get(fold))
        previous[fold] = (rp, cp)
        err.append((_design(s[~train], rp, cp) @ theta - K[~train]) * w[~train])
    return float(np.sqrt(np.mean(np.abs(np.concatenate(err)) ** 2)))


def fit_rational(f_hz, K, *, order=None, passive=True, tol=DEFAULT_TOLERANCE, max_order=20, where=None):
    """Fit a measured complex dynamic stiffness with a stable, minimal (and passive) rational element.

    Parameters
    ----------
    f_hz : array_like
        Frequencies in Hz (>= 0, distinct; any order).
    K : complex array_like
        Measured dynamic stiffness ``K(j 2 pi f)`` in N/m, one per frequency
        (``|K| exp(j loss angle)``).
    order : int, optional
        Number of poles.  Default: chosen from the residual (module docstring).
    passive : bool
        Enforce ``Im K(j omega) >= 0`` at every frequency and ``K(0) >= 0``
        (default).  ``False`` keeps the unconstrained fit (still stable).
    tol : float
        RMS relative error at which the automatic order choice stops (default 0.2 %).
    max_order : int
        Largest order tried by the automatic choice.
    where : str, optional
        Prefix of error messages (file and key).

    Returns
    -------
    RationalElement
        With the report in ``fit`` (:class:`RationalFit`: error per frequency,
        order choice, passivity).

    Raises
    ------
    ParameterError
        Too few points, non-finite or zero values, repeated frequencies, a
        complex static stiffness, or (``passive=True``) data that no passive
        mount can produce (loss angle below -:data:`DATA_PASSIVITY_TOLERANCE_DEG`).
    SolverError
        The passivity enforcement failed.
    """
    where = where or "fit_rational"
    f, Kd = _checked_data(f_hz, K, where)
    tol = check("tol", tol, shape=(), positive=True, where=where)
    if passive:
        _refuse_active_data(f, Kd, where)
    highest = f.size - 2
    if order is not None:
        order = int(check("order", order, shape=(), integer=True, lower=1, where=where))
        if order > highest:
            raise ParameterError(f"{where}: parameter 'order' = {order} violates the rule: {f.size} frequencies "
                                 f"allow at most order {highest}")
    max_order = int(check("max_order", max_order, shape=(), integer=True, lower=1, where=where))
    wref = 2 * np.pi * float(f[-1])
    Kref = float(np.median(np.abs(Kd)))
    s = 2j * np.pi * f / wref
    Ks = Kd / Kref
    w = 1 / np.abs(Ks)
    fits = {}
    if order is not None:
        fits[order] = _fit_order(s, Ks, w, order)
        chosen, choice, floor = order, "given", None
    else:
        cv, folds = {}, {}
        chosen = None
        for n in range(1, min(max_order, highest // 2) + 1):
            fits[n] = _fit_order(s, Ks, w, n, fits[n - 1][:2] if n > 1 else None)
            if fits[n][3] <= tol:
                chosen = n
                break
            cv[n] = _cross_validation_error(s, Ks, w, n, folds)
            if n - min(cv, key=cv.get) >= PLATEAU_ORDERS:
                break  # the noise floor: PLATEAU_ORDERS more orders did not predict the left-out points better
        if chosen is not None:
            floor = None
            choice = f"smallest order with rms error <= tol {100 * tol:.3g} %"
        else:
            floor = min(cv.values())
            target = (1 + CV_SLACK) * floor
            chosen = min(n for n, v in cv.items() if v <= target)
            choice = (f"smallest order whose two-fold cross-validation error is within {100 * CV_SLACK:g} % of the "
                      f"least ({100 * floor:.3g} %, the noise floor; tol {100 * tol:.3g} % not reached), orders "
                      f"1-{max(fits)} tried")
        if fits[chosen][3] > 0.5:
            raise SolverError(f"{where}: no order up to {max(fits)} fits the data (rms error "
                              f"{100 * fits[chosen][3]:.3g} %); the data may not be a dynamic stiffness")
    rp, cp, theta, _ = fits[chosen]
    rp, cp, theta = _prune(s, Ks, w, rp, cp, theta)
    rms_before = None
    enforced = False
    if passive:
        poles, res = _residues(rp, cp, theta[:-2])
        chk = check_passivity(poles, res, theta[-2], theta[-1], grid_hz=(1e-7, 1e7))
        if not chk.passive:
            rms_before = float(np.sqrt(np.mean(np.abs((_design(s, rp, cp) @ theta - Ks) * w) ** 2)))
            theta = _enforce(s, Ks, w, rp, cp, theta, float(2 * np.pi * PASSIVITY_GRID_HZ[1] / wref))
            enforced = True
    poles, res = _residues(rp, cp, theta[:-2])
    element = RationalElement(k_inf=theta[-2] * Kref, c=theta[-1] * Kref / wref, poles=poles * wref,
                              residues=res * Kref * wref)
    report = RationalFit(
        f_hz=f, K_data=Kd, K_fit=np.atleast_1d(element.dynamic_stiffness(f)), order=element.order,
        order_choice=choice, tolerance=float(tol), noise_floor=floor,
        rms_by_order={n: v[3] for n, v in fits.items()}, passivity=element.passivity() if passive else None,
        enforced=enforced, rms_error_before_enforcement=rms_before,
        terms=(element.k_inf, element.c, element.poles, element.residues),
    )
    if passive and not report.passivity.passive:
        raise SolverError(f"{where}: the enforced fit is still not passive ({report.passivity.summary()})")
    object.__setattr__(element, "fit", report)
    return element
