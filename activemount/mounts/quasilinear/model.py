"""The quasi-linear model: a linear hydraulic mount whose parameters depend on the amplitude ``X``.

He and Singh (2005) model an amplitude-sensitive hydraulic mount as the
linear lumped fluid model (``docs/theory.md``) with parameters that depend on
the excitation amplitude ``X``.  Written in the analogous mechanical
parameters (:meth:`HydraulicMount.mechanical_parameters`)::

    K = k_r + b_r s + k_1 (k_2 + s z) / (k_1 + k_2 + s z)
      = k_r + k_1 + b_r s - k_1^2 / (k_1 + k_2 + s z),
    z = m_i s + b_i                         (decoupler fixed, "low" regime)
    z = (m_i s + b_i) || (m_d s + b_d)      (decoupler free, "high" and "both")

What ``K(f)`` at ONE amplitude can identify
-------------------------------------------
With the decoupler fixed the model has six parameters, but ``K`` only depends
on five combinations of them: ``K - b_r s = k_inf - (k_inf - k_0) w_p^2 /
(s^2 + 2 zeta w_p s + w_p^2)`` with the static stiffness ``k_0``, the blocked
stiffness ``k_inf = k_r + k_1``, the track resonance ``w_p^2 = (k_1 + k_2) /
m_i`` and damping ratio ``zeta``.  The family ``k_1 -> k_1'``, ``(m_i, b_i) ->
beta (m_i, b_i)``, ``k_1 + k_2 -> beta (k_1 + k_2)``, ``k_r -> k_inf - k_1'``
with ``beta = (k_1'/k_1)^2`` leaves ``K`` unchanged for every ``s`` (the same
holds for the free decoupler, with ``m_d, b_d`` scaled too).  A per-amplitude
fit therefore cannot split the rubber from the fluid; the fit
(:mod:`~activemount.mounts.quasilinear.fit`) reports this and the
identifiable combinations (:func:`_characteristics`) instead.

Amplitude interpolation: each parameter is piecewise LINEAR in ``X``
between measured amplitudes (positive values stay positive).  This matches
how the parameters vary: the amplitude laws of He and Singh (2005) and of
measured mounts are close to linear in ``X`` over the measured range (flow
losses ``R_i`` growing with the flow amplitude, the upper-chamber bulge
compliance ``C_1`` with the pressure amplitude), and on synthetic mounts with
known laws linear interpolation of the exact parameters is within 1.3 % of
``|K|`` between amplitudes where a log-log interpolation (a power law per
interval) is off by up to 7.6 % and 6.6 degrees, because a power
law through two amplitudes bends the other way between them
(``docs/theory.md#quasi-linear``).  Outside the measured range the amplitude
is clamped to the nearest measured one with a
:class:`~activemount.errors.ClampWarning`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ...errors import ClampWarning, ParameterError
from ...results import Result
from ...validation import check
from ..elements import _ret, as_f_hz
from ..hydraulic import HydraulicMount

__all__ = [
    "QuasiLinearMount",
    "REGIMES",
    "REGIME_BANDS_HZ",
    "REFERENCE_AREA_M2",
]

#: Regime names: decoupler fixed below ~50 Hz, free above, or free over the whole band.
REGIMES = ("low", "high", "both")
#: Default frequency band (Hz, inclusive) of each regime: the lower (up to 50 Hz) and higher
#: (50-300 Hz) regimes of the review of passive and active hydraulic mounts (``docs/references.md``).
REGIME_BANDS_HZ = {"low": (0.0, 50.0), "high": (50.0, 300.0), "both": (0.0, np.inf)}
#: Piston area (m^2) used to build a :class:`HydraulicMount` when ``A_r`` is
#: unknown.  ``K(f)`` and the ``[x, x_dot] -> F_T`` block do not depend on it;
#: the fluid parameters and internal pressures of such a mount are then those
#: of a 1 m^2 reference piston, not of the real mount.
REFERENCE_AREA_M2 = 1.0

_FIXED = ("k_r", "b_r", "k_1", "k_2", "m_i", "b_i")
_FREE = _FIXED + ("m_d", "b_d")
_UNITS = dict(k_r="N/m", b_r="N s/m", k_1="N/m", k_2="N/m", m_i="kg", b_i="N s/m", m_d="kg", b_d="N s/m")


def _stiffness(s, P, with_jac=False):
    """``K(s)`` for mechanical parameter rows ``P`` (names _FIXED or _FREE order).

    ``P`` has shape (n_par,); returns ``K`` and, with ``with_jac``, the
    logarithmic sensitivities ``p_k dK/dp_k`` (shape (n_s, n_par)).
    """
    k_r, b_r, k_1, k_2, m_i, b_i = P[:6]
    zi = m_i * s + b_i
    free = P.size == 8
    if free:
        m_d, b_d = P[6:]
        zd = m_d * s + b_d
        z = zi * zd / (zi + zd)
    else:
        z = zi
    D = k_1 + k_2 + s * z
    K = k_r + k_1 + b_r * s - k_1**2 / D
    if not with_jac:
        return K
    dK_dz = k_1**2 * s / D**2
    cols = [np.full_like(s, k_r), b_r * s, k_1 * (1 - k_1 / D) ** 2, k_2 * k_1**2 / D**2]
    if free:
        gi = (zd / (zi + zd)) ** 2 * dK_dz
        gd = (zi / (zi + zd)) ** 2 * dK_dz
        cols += [m_i * s * gi, b_i * gi, m_d * s * gd, b_d * gd]
    else:
        cols += [m_i * s * dK_dz, b_i * dK_dz]
    return K, np.stack(cols, axis=1)


def _characteristics(P):
    """Identifiable combinations of one parameter row (dict of floats)."""
    k_r, b_r, k_1, k_2, m_i, b_i = P[:6]
    out = dict(
        static_stiffness_n_per_m=k_r + k_1 * k_2 / (k_1 + k_2),
        high_frequency_stiffness_n_per_m=k_r + k_1,
        track_resonance_hz=np.sqrt((k_1 + k_2) / m_i) / (2 * np.pi),
        track_damping_ratio=b_i / (2 * np.sqrt(m_i * (k_1 + k_2))),
        rubber_damping_n_s_per_m=b_r,
    )
    if P.size == 8:
        m_d, b_d = P[6:]
        m_e = m_i * m_d / (m_i + m_d)
        out["decoupler_resonance_hz"] = np.sqrt((k_1 + k_2) / m_e) / (2 * np.pi)
        out["decoupler_damping_ratio"] = b_d / (2 * np.sqrt(m_d * (k_1 + k_2)))
    return out


@dataclass(frozen=True, eq=False)
class QuasiLinearMount:
    """Hydraulic mount whose analogous mechanical parameters depend on the amplitude ``X``.

    Parameters are stored at the measured amplitudes and interpolated
    piecewise linearly in ``(log X, log theta)``; outside the measured range
    the amplitude is clamped to the nearest one with a
    :class:`~activemount.errors.ClampWarning`.  At a fixed amplitude,
    :meth:`at` gives a :class:`HydraulicMount`, usable wherever one is.
    """

    amplitudes_mm: np.ndarray
    """Amplitudes (mm) at which parameters are given, strictly increasing, > 0."""
    parameters: dict
    """Analogous mechanical parameters, name -> array over :attr:`amplitudes_mm`:
    ``k_r, k_1, k_2`` (N/m), ``b_r, b_i[, b_d]`` (N s/m), ``m_i[, m_d]`` (kg); all > 0."""
    A_r: float | None = None
    """Effective piston area in m^2 (> 0) when known; ``None``: fluid parameters unknown."""
    # typed by the result base class: the report module builds on this one
    fit: Result | None = field(default=None, repr=False, compare=False)
    """The estimation that produced this mount (a :class:`~activemount.mounts.quasilinear.report.QuasiLinearFit`),
    or ``None``."""

    model = "quasilinear"

    def __post_init__(self):
        where = type(self).__name__
        X = check("amplitudes_mm", self.amplitudes_mm, shape=(None,), positive=True, increasing=True, where=where)
        n = X.size
        if n < 1:
            check("amplitudes_mm", X, lower=np.inf, where=where)
        names = tuple(self.parameters)
        if set(names) not in (set(_FIXED), set(_FREE)):
            raise ParameterError(
                f"{where}: parameter names {sorted(names)} violate the rule: must be "
                f"{', '.join(_FIXED)} (decoupler fixed) or also m_d, b_d (decoupler free)"
            )
        order = _FREE if "m_d" in names else _FIXED
        params = {}
        for name in order:
            val = check(name, self.parameters[name], shape=(n,), positive=True, where=where).copy()
            val.setflags(write=False)
            params[name] = val
        X = X.copy()
        X.setflags(write=False)
        object.__setattr__(self, "amplitudes_mm", X)
        object.__setattr__(self, "parameters", MappingProxyType(params))
        object.__setattr__(self, "A_r", check("A_r", self.A_r, shape=(), positive=True, allow_none=True, where=where))

    def __repr__(self):
        amps = ", ".join(f"{a:g}" for a in self.amplitudes_mm)
        kind = "free" if self.free_decoupler else "fixed"
        return f"QuasiLinearMount(decoupler {kind}, amplitudes [{amps}] mm, A_r={self.A_r})"

    @property
    def free_decoupler(self):
        """True when the model has a free decoupler path (``m_d``, ``b_d``)."""
        return "m_d" in self.parameters

    @property
    def parameter_names(self):
        return tuple(self.parameters)

    def _clamped(self, amplitude_mm):
        X = check("amplitude_mm", amplitude_mm, shape=(), positive=True, where=type(self).__name__)
        lo, hi = self.amplitudes_mm[0], self.amplitudes_mm[-1]
        if X < lo * (1 - 1e-9) or X > hi * (1 + 1e-9):
            Xc = min(max(X, lo), hi)
            warnings.warn(
                f"QuasiLinearMount: amplitude {X:g} mm is outside the measured range [{lo:g}, {hi:g}] mm; "
                f"clamped to {Xc:g} mm", ClampWarning, stacklevel=3,
            )
            return Xc
        return min(max(X, lo), hi)

    def parameters_at(self, amplitude_mm):
        """Mechanical parameters (dict, SI) at an amplitude in mm: linear in ``X`` between measured amplitudes.

        Outside the measured range the amplitude is clamped with a warning (module docstring).
        """
        X = self._clamped(amplitude_mm)
        return {name: float(np.interp(X, self.amplitudes_mm, v)) for name, v in self.parameters.items()}

    def fluid_parameters_at(self, amplitude_mm):
        """Fluid parameters ``C_1, C_2, I_i, R_i[, I_d, R_d]`` (SI) at an amplitude; needs :attr:`A_r`."""
        if self.A_r is None:
            raise ParameterError(
                "QuasiLinearMount: parameter 'A_r' = None violates the rule: the fluid parameters "
                "need the piston area; K(f, X) identifies only the analogous mechanical parameters"
            )
        m = self.at(amplitude_mm)
        return {k: v for k, v in m.parameters().items() if k not in ("k_r", "b_r", "A_r")}

    def at(self, amplitude_mm, name=None):
        """The linear :class:`HydraulicMount` at one amplitude (mm).

        Without :attr:`A_r` the mount is built on the reference area
        :data:`REFERENCE_AREA_M2`: its ``K(f)`` and state-space block are
        exact, its fluid parameters are not the real mount's.
        """
        p = self.parameters_at(amplitude_mm)
        return HydraulicMount.from_mechanical(**p, A_r=self.A_r or REFERENCE_AREA_M2)

    def dynamic_stiffness(self, f_hz, amplitude_mm):
        """Complex dynamic stiffness ``K(j 2 pi f, X)`` in N/m at amplitude ``X`` (mm)."""
        f = as_f_hz(f_hz)
        p = self.parameters_at(amplitude_mm)
        K = _stiffness(2j * np.pi * f, np.array([p[n] for n in self.parameter_names]))
        return _ret(f_hz, np.asarray(K, complex))

    def loss_angle_deg(self, f_hz, amplitude_mm):
        """Loss angle in degrees at amplitude ``X`` (mm)."""
        return np.degrees(np.angle(self.dynamic_stiffness(f_hz, amplitude_mm)))

    def rates(self, f_hz, amplitude_mm):
        """Rates ``(k, c)`` with ``K = k + j omega c`` at amplitude ``X`` (mm); see :meth:`Element.rates`."""
        return self.at(amplitude_mm).rates(f_hz)

    def statespace(self, amplitude_mm, name=None, internal=False):
        """State-space block ``[x, x_dot] -> F_T`` of the linear mount at amplitude ``X`` (mm)."""
        return self.at(amplitude_mm).statespace(name=name, internal=internal)

    def frd(self, f_hz, amplitude_mm, name=None):
        """Dynamic stiffness at amplitude ``X`` as :class:`control.FrequencyResponseData`."""
        return self.at(amplitude_mm).frd(f_hz, name=name)

