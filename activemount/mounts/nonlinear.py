"""Nonlinear lumped fluid model of a hydraulic mount ([Review] section 3).

The hydraulic-mount review ("Motion and Vibration Control Using Passive and
Active Hydraulic Mounts", ``[Review]`` in docs/references.md) summarizes the
model; the equations and choices are in docs/theory.md#nonlinear.

The equations extend the linear model of :mod:`activemount.mounts.hydraulic`
(``x`` positive compresses the upper chamber, rigid base) with one
replaceable *law* per nonlinearity::

    C_1(p_1) dp_1/dt = A_r dx/dt - q_i - A_d v_d              top chamber, multi-staged
    dV_2/dt          = q_i + A_d v_d,    p_2 = V_2 / C_2(x_m)    bottom chamber, mean-load dependent
    I_i dq_i/dt      = p_1 - p_2 - dp_i(q_i)                   track, laminar + turbulent
    m_d dv_d/dt      = A_d (p_1 - p_2) - b_d v_d + F_c(x_d, v_d) decoupler plate in its gap
    dx_m/dt          = (x - x_m) / tau_m                       mean displacement
    F_T              = k_r x + b_r dx/dt + A_r p_1

``p_1``, ``p_2`` are gauge pressures (Pa, relative to atmospheric ``p_a``), so
the absolute upper-chamber pressure is ``p_a + p_1``.  Volumes are counted
from the unloaded state (``x = 0``, ``p = 0``), so that
``V_1(p_1) + V_2 = A_r x`` holds at every instant with
``V_1(p) = integral_0^p C_1`` (each law supplies that integral in closed form).

Sign convention and the review's.  The package's ``x`` is positive when the upper
chamber is compressed (docs/theory.md#conventions).  [Review] reports mean displacement and load
as negative under the engine's weight (``x_m = -3.7 mm`` at ``F_m = -1200 N``);
both signs flip together, so the review's ``x_review = -x`` and its
``F_review = -F_T``.  Loading (the review's step-down ``0 -> -3.7 mm``, [Review] Table 1(a)) is therefore
``x: 0 -> +3.7 mm`` here: the upper chamber is pressurised and stiffens.
Unloading (the review's step-up) draws ``p_1`` towards vacuum: the chamber
softens as dissolved gas comes out of solution and finally cavitates.
See :data:`activemount.reproductions.TABLE1_STEPS`.

Modelling choices where [Review] gives nothing (assumed, representative values;
docs/theory.md#representative-values) are documented at each law and at
:data:`MOUNT_D_NONLINEAR`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from ..errors import ParameterError
from ..validation import check, checked_replace
from .hydraulic import MOUNT_D_DECOUPLER_AREA, X_REF, HydraulicMount

__all__ = [
    "P_ATM",
    "ConstantCompliance",
    "StagedTopCompliance",
    "MeanLoadBottomCompliance",
    "TrackResistance",
    "Decoupler",
    "NonlinearHydraulicMount",
    "MOUNT_D_NONLINEAR",
    "NONLINEAR_OUTPUTS",
]

#: Atmospheric pressure in Pa (ISO 2533 standard atmosphere).
P_ATM = 101325.0

#: Output names of :meth:`NonlinearHydraulicMount.iosystem` (N, Pa, Pa, m^3/s, m^3/s, m, m).
NONLINEAR_OUTPUTS = ("F_T", "p_1", "p_2", "q_i", "q_d", "x_d", "x_m")


def _vectorize(fun, arg):
    """Apply a scalar law to a scalar or an array."""
    if np.ndim(arg) == 0:
        return fun(float(arg))
    arr = np.asarray(arg, dtype=float)
    return np.array([fun(float(a)) for a in arr.ravel()]).reshape(arr.shape)


# --------------------------------------------------------------------------- compliance laws
@dataclass(frozen=True)
class ConstantCompliance:
    """A constant compliance: the linear model's chamber (law switched off).

    Usable as the top law (function of ``p_1``) and as the bottom law (function
    of ``x_m``).
    """

    C: float
    """Compliance in m^5/N (> 0)."""

    def __post_init__(self):
        object.__setattr__(self, "C", check("C", self.C, shape=(), positive=True, where=type(self).__name__))

    def compliance(self, arg):
        """``C`` (m^5/N), whatever the argument (pressure in Pa or mean displacement in m)."""
        return _vectorize(lambda a: self.C, arg)

    def volume(self, p):
        """Stored volume ``C p`` (m^3) at gauge pressure ``p`` (Pa)."""
        return self.C * np.asarray(p, dtype=float) if np.ndim(p) else self.C * float(p)

    def _c(self, a):
        return self.C

    def _dc(self, a):
        return 0.0

    def _v(self, p):
        return self.C * p


@dataclass(frozen=True)
class StagedTopCompliance:
    """Multi-staged upper-chamber compliance ``C_1(p_1)`` ([Review] Table 1(b), section 3).

    Three stages of the gauge pressure ``p_1`` (Pa)::

        p_1 < 0          C_10 - a (p_1/U)^17 + c_g (1/P^2 - 1/p_a^2)     vacuum softening
        0 <= p_1 <= p_lo C_10                                             linear band
        p_1 > p_lo       C_10 + (C_1s - C_10) S((p_1 - p_lo)/(p_hi - p_lo))  dynamic stiffening

    with ``P = p_a + p_1`` the absolute pressure and ``S`` the smoothstep
    ``3u^2 - 2u^3`` (clipped to [0, 1]), so that ``C_1`` is continuous with a
    continuous slope at the stiffening stage.

    *Vacuum polynomial and its unit.*  [Review] Table 1(b) gives ``C_1 = -7e-45 p_1^17 +
    2.5e-11`` below atmospheric pressure "with p_1 in Pa".  Read in Pa the
    term reaches ``C_10`` at ``p_1 = -94 Pa`` and ``7e6 m^5/N`` (10^17 times
    ``C_10``) at ``-1 kPa``: a suction of one thousandth of an atmosphere would
    make the chamber absorb any volume, i.e. no step-up response could show
    an overshoot at all.  Read in kPa it reaches ``C_10`` only at ``-94 kPa``
    and gives ``C_1 = 1.13e-10 m^5/N`` (4.5 ``C_10``) at full vacuum, the same
    order as the step-up ``C_1e`` of [Review] Table 1(a) (7.63e-11).  The
    polynomial is therefore evaluated in kPa (``polynomial_unit_pa = 1e3``);
    ``polynomial_unit_pa = 1`` reproduces the literal reading.

    *Cavitation.*  The polynomial stays finite at ``P = 0``, so on its own it
    would let the absolute pressure become negative.  The term
    ``c_g (1/P^2 - 1/p_a^2)`` is the compliance of released gas and vapour
    (isothermal, ``P V = c_g``), which vanishes at atmospheric pressure and
    grows without bound as ``P -> 0``: the stored volume diverges like
    ``-c_g / P``, so no finite piston stroke can drive ``P`` to zero.  The law
    is elastic (no hysteresis of gas re-absorption); that is a modelling
    choice that [Review] does not settle.

    *Stiffening.*  The review's loading (step-down) overshoot gives ``C_1e =
    1.09e-11 m^5/N``, equal to the static ``C_1`` at ``F_m = -1200 N`` ([Review]
    Table 1(b), static ``C_1`` measured by Tiwari et al. (2003)).  The stage
    starts at ``p_lo`` and is complete at ``p_hi``;
    the limiting compliance ``C_1s`` and the band are model parameters (not
    published: [Review] gives no pressure scale for them; :data:`MOUNT_D_NONLINEAR`
    documents the values used).
    """

    C_10: float = 2.5e-11
    """Linear-band (nominal) compliance in m^5/N (> 0); published: ``C_10 = 2.5e-11`` ([Review] section 3)."""
    vacuum_coefficient: float = 7e-45
    """Coefficient ``a`` of the vacuum polynomial, m^5/N per ``U^17`` (>= 0); published: 7e-45 ([Review] Table 1(b))."""
    vacuum_exponent: int = 17
    """Odd exponent of the vacuum polynomial (published: 17, [Review] Table 1(b))."""
    polynomial_unit_pa: float = 1e3
    """Pressure unit ``U`` (Pa) in which the polynomial is evaluated (> 0); 1e3 = kPa (see above)."""
    gas_content: float = 2.0e-3
    """Released-gas constant ``c_g = P V_g`` in N m = J (>= 0); 0 disables cavitation."""
    C_1s: float = 2.5e-11
    """Compliance at full dynamic stiffening in m^5/N (> 0); ``C_10`` disables the stage."""
    p_lo: float = 5e4
    """Gauge pressure (Pa) where stiffening starts (>= 0)."""
    p_hi: float = 2e5
    """Gauge pressure (Pa) where stiffening is complete (> ``p_lo``)."""
    p_atm: float = P_ATM
    """Atmospheric pressure in Pa (> 0)."""

    def __post_init__(self):
        where = type(self).__name__
        for name, rule in dict(C_10="positive", vacuum_coefficient="nonnegative", polynomial_unit_pa="positive",
                               gas_content="nonnegative", C_1s="positive", p_lo="nonnegative",
                               p_atm="positive").items():
            object.__setattr__(self, name, check(name, getattr(self, name), shape=(), where=where, **{rule: True}))
        n = check("vacuum_exponent", self.vacuum_exponent, shape=(), integer=True, lower=1, where=where)
        if n % 2 == 0:
            raise ParameterError(f"{where}: parameter 'vacuum_exponent' = {n} violates the rule: must be odd "
                                 "(an even power would stiffen, not soften, below atmospheric pressure)")
        object.__setattr__(self, "vacuum_exponent", n)
        object.__setattr__(self, "p_hi", check("p_hi", self.p_hi, shape=(), where=where,
                                                lower=self.p_lo * (1 + 1e-9) + 1e-9))

    def replace(self, **changes):
        """Copy with some parameters changed (validated again)."""
        return checked_replace(self, changes)

    # scalar kernels (used in the right-hand side; plain floats are much faster than numpy scalars)
    def _c(self, p):
        C = self.C_10
        if p < 0.0:
            C -= self.vacuum_coefficient * (p / self.polynomial_unit_pa) ** self.vacuum_exponent
            if self.gas_content:
                P = self.p_atm + p
                if P <= 0.0:
                    return math.inf
                C += self.gas_content * (1.0 / (P * P) - 1.0 / (self.p_atm * self.p_atm))
        elif p > self.p_lo:
            u = min((p - self.p_lo) / (self.p_hi - self.p_lo), 1.0)
            C += (self.C_1s - self.C_10) * u * u * (3.0 - 2.0 * u)
        return C

    def _dc(self, p):
        """Slope ``dC_1/dp_1`` (m^5/N per Pa) of :meth:`_c`, for the analytic Jacobian."""
        if p < 0.0:
            n, U = self.vacuum_exponent, self.polynomial_unit_pa
            d = -self.vacuum_coefficient * n * (p / U) ** (n - 1) / U
            if self.gas_content:
                P = self.p_atm + p
                if P <= 0.0:
                    return -math.inf
                d -= 2.0 * self.gas_content / (P * P * P)
            return d
        if p > self.p_lo:
            w = self.p_hi - self.p_lo
            u = (p - self.p_lo) / w
            if u < 1.0:
                return (self.C_1s - self.C_10) * 6.0 * u * (1.0 - u) / w
        return 0.0

    def _v(self, p):
        V = self.C_10 * p
        if p < 0.0:
            n, U = self.vacuum_exponent, self.polynomial_unit_pa
            V -= self.vacuum_coefficient * U * (p / U) ** (n + 1) / (n + 1)
            if self.gas_content:
                P, pa = self.p_atm + p, self.p_atm
                if P <= 0.0:
                    return -math.inf
                V += self.gas_content * (1.0 / pa - 1.0 / P - p / (pa * pa))
        elif p > self.p_lo:
            w = self.p_hi - self.p_lo
            u = (p - self.p_lo) / w
            integ = u**3 - 0.5 * u**4 if u <= 1.0 else 0.5 + (u - 1.0)
            V += (self.C_1s - self.C_10) * w * integ
        return V

    def compliance(self, p_1):
        """``C_1(p_1)`` in m^5/N at gauge pressure ``p_1`` (Pa); ``inf`` at or below full vacuum."""
        return _vectorize(self._c, p_1)

    def volume(self, p_1):
        """Stored volume ``V_1(p_1) = integral_0^p_1 C_1(p) dp`` in m^3."""
        return _vectorize(self._v, p_1)

    def absolute_pressure(self, p_1):
        """Absolute pressure ``p_a + p_1`` in Pa."""
        return self.p_atm + np.asarray(p_1, dtype=float)


@dataclass(frozen=True)
class MeanLoadBottomCompliance:
    """Bottom-chamber compliance ``C_2(x_m)`` stiffening under mean load ([Review] section 3, Fig. 5).

    ``C_2(x_m) = C_20 / (1 + (r - 1) max(x_m, 0) / x_full)``: the bellows is
    stretched by the fluid that a mean compression ``x_m`` pushes into the
    bottom chamber, so its compliance drops.  [Review] predicts ``p_2`` under
    its realistic (loaded) profile with the effective ``C_2e = C_20/1.8``
    (Fig. 5 caption); this law reaches that ratio ``r = 1.8`` at the review's
    full mean load, ``x_full = 3.7 mm`` (``F_m = -1200 N``).  The linear
    dependence between those two anchor points is a modelling choice.

    The chamber is *secant*: ``p_2 = V_2 / C_2(x_m)``, so that ``C_1 p_1 +
    C_2 p_2`` is the displaced volume (volume conservation) even while
    ``C_2`` changes with the mean load.
    """

    C_20: float = 2.4e-9
    """Compliance without mean load in m^5/N (> 0); published: ``C_20 = 2.4e-9`` ([Review] section 3)."""
    stiffening_ratio: float = 1.8
    """Ratio ``C_20 / C_2`` at ``x_m = x_full`` (>= 1); published: 1.8 ([Review] Fig. 5)."""
    x_full: float = 3.7e-3
    """Mean compression in m at which the ratio is reached (> 0); published: 3.7 mm ([Review] section 3)."""

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "C_20", check("C_20", self.C_20, shape=(), positive=True, where=where))
        object.__setattr__(self, "stiffening_ratio",
                           check("stiffening_ratio", self.stiffening_ratio, shape=(), lower=1.0, where=where))
        object.__setattr__(self, "x_full", check("x_full", self.x_full, shape=(), positive=True, where=where))

    def _c(self, x_m):
        if x_m <= 0.0:  # (a conditional, not max(): this runs in every right-hand-side call)
            return self.C_20
        return self.C_20 / (1.0 + (self.stiffening_ratio - 1.0) * x_m / self.x_full)

    def _dc(self, x_m):
        """Slope ``dC_2/dx_m`` (m^4/N) of :meth:`_c`, for the analytic Jacobian."""
        if x_m <= 0.0:
            return 0.0
        a = (self.stiffening_ratio - 1.0) / self.x_full
        den = 1.0 + a * x_m
        return -self.C_20 * a / (den * den)

    def compliance(self, x_m):
        """``C_2(x_m)`` in m^5/N at mean displacement ``x_m`` (m)."""
        return _vectorize(self._c, x_m)


# --------------------------------------------------------------------------- track and decoupler
@dataclass(frozen=True)
class TrackResistance:
    """Flow-dependent inertia-track resistance: ``dp = (R_lam + R_turb |q|) q``.

    ``R_lam`` is the published (linear) ``R_i`` of Mount D ([Review] section 3); the quadratic term is the
    entrance/exit (minor) loss of a turbulent jet, ``R_turb = zeta rho /
    (2 A_i^2)``, with the track cross-section ``A_i = rho l_i / I_i`` taken
    from the published track length and inertance.  :meth:`from_geometry`
    builds it.
    """

    R_lam: float = 3.45e7
    """Laminar (linear) resistance in N s/m^5 (>= 0); published: ``R_i = 3.45e7`` ([Review] section 3)."""
    R_turb: float = 0.0
    """Turbulent coefficient in N s^2/m^8 = kg/m^7 (>= 0); 0 switches the law off."""

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "R_lam", check("R_lam", self.R_lam, shape=(), nonnegative=True, where=where))
        object.__setattr__(self, "R_turb", check("R_turb", self.R_turb, shape=(), nonnegative=True, where=where))

    @classmethod
    def from_geometry(cls, R_lam, I_i, l_i, rho=1070.0, loss_coefficient=1.5):
        """Track law from the track geometry.

        Parameters
        ----------
        R_lam : float
            Laminar resistance (N s/m^5).
        I_i : float
            Track inertance ``rho l_i / A_i`` (kg/m^4).
        l_i : float
            Track length (m).
        rho : float
            Fluid density (kg/m^3); 1070 is a water-glycol mixture (assumed).
        loss_coefficient : float
            Sum of entrance and exit loss coefficients (1.5: sharp entrance 0.5
            plus exit 1.0, a textbook value; assumed).
        """
        where = f"{cls.__name__}.from_geometry"
        I_i = check("I_i", I_i, shape=(), positive=True, where=where)
        l_i = check("l_i", l_i, shape=(), positive=True, where=where)
        rho = check("rho", rho, shape=(), positive=True, where=where)
        zeta = check("loss_coefficient", loss_coefficient, shape=(), nonnegative=True, where=where)
        area = rho * l_i / I_i
        return cls(R_lam=R_lam, R_turb=zeta * rho / (2 * area**2))

    def _dp(self, q):
        return (self.R_lam + self.R_turb * abs(q)) * q

    def _ddp(self, q):
        """Incremental resistance ``d(dp)/dq`` (N s/m^5), for the analytic Jacobian."""
        return self.R_lam + 2.0 * self.R_turb * abs(q)

    def pressure_drop(self, q_i):
        """Pressure drop (Pa) at track flow ``q_i`` (m^3/s)."""
        return _vectorize(self._dp, q_i)

    def resistance(self, q_i):
        """Secant resistance ``R_i(q_i) = dp / q`` in N s/m^5."""
        return self.R_lam + self.R_turb * np.abs(np.asarray(q_i, dtype=float))


@dataclass(frozen=True)
class Decoupler:
    """Decoupler plate moving freely inside its gap, then closed ([Review] section 3).

    The plate (mass ``m_d``, viscous damping ``b_d``, area ``A_d``) is centred
    in a gap of total free travel ``l_g`` (``|x_d| <= l_g/2`` free).  Contact
    with the cage is *smooth*: a stiff penalty spring and damper acting on the
    penetration ``delta = |x_d| - l_g/2 > 0``, tuned by a contact frequency
    and damping ratio (a choice: event-based impact would need the state
    machine outside a ``NonlinearIOSystem``).  With 10 kHz the plate
    penetrates about 1e-5 m (1 % of the gap) under 500 kPa, and the leak
    volume ``A_d delta`` is under 1e-3 of a 3.7 mm piston stroke.

    ``gap=None`` removes the cage (a free plate: the linear
    ``I_d = m_d / A_d^2``, ``R_d = b_d / A_d^2`` path of :data:`~activemount.mounts.hydraulic.MOUNT_D_FREE_PUBLISHED`).
    """

    m_d: float = 6e-3
    """Plate mass in kg (> 0); published: 6e-3 kg ([Review] section 3)."""
    b_d: float = 100.0
    """Plate viscous damping in N s/m (>= 0); published: 100 N s/m ([Review] section 3)."""
    area: float = MOUNT_D_DECOUPLER_AREA
    """Plate area ``A_d`` in m^2 (> 0); default the documented assumption MOUNT_D_DECOUPLER_AREA."""
    gap: float | None = 1.1e-3
    """Total free travel ``l_g`` in m (> 0), ``None`` for no cage; published: 1.1e-3 m ([Review] section 3)."""
    contact_frequency_hz: float = 1.0e4
    """Plate natural frequency on the contact spring, Hz (> 0); sets the penalty stiffness."""
    contact_damping_ratio: float = 0.5
    """Damping ratio of the plate on the contact spring (>= 0)."""

    #: The contact damping ramps in over this fraction of the gap, so the force stays continuous at first touch.
    _DAMPING_RAMP = 0.01

    def __post_init__(self):
        where = type(self).__name__
        for name, rule in dict(m_d="positive", b_d="nonnegative", area="positive",
                               contact_frequency_hz="positive", contact_damping_ratio="nonnegative").items():
            object.__setattr__(self, name, check(name, getattr(self, name), shape=(), where=where, **{rule: True}))
        object.__setattr__(self, "gap", check("gap", self.gap, shape=(), positive=True, allow_none=True, where=where))

    @property
    def contact_stiffness(self):
        """Penalty stiffness ``m_d (2 pi f_c)^2`` in N/m."""
        return self.m_d * (2 * np.pi * self.contact_frequency_hz) ** 2

    @property
    def contact_damping(self):
        """Penalty damping ``2 zeta sqrt(k_c m_d)`` in N s/m."""
        return 2 * self.contact_damping_ratio * float(np.sqrt(self.contact_stiffness * self.m_d))

    @property
    def I_d(self):
        """Linear-path inertance ``m_d / A_d^2`` in kg/m^4."""
        return self.m_d / self.area**2

    @property
    def R_d(self):
        """Linear-path resistance ``b_d / A_d^2`` in N s/m^5."""
        return self.b_d / self.area**2

    def contact_force(self, x_d, v_d):
        """Cage force on the plate (N) at position ``x_d`` (m) and velocity ``v_d`` (m/s)."""
        f = self._make_kernel()
        x, v = np.broadcast_arrays(np.asarray(x_d, dtype=float), np.asarray(v_d, dtype=float))
        if x.ndim == 0:
            return f(float(x), float(v))
        return np.array([f(a, b) for a, b in zip(x.ravel(), v.ravel())]).reshape(x.shape)

    def _make_kernel(self):
        if self.gap is None:
            return lambda x, v: 0.0
        half, k, c = 0.5 * self.gap, self.contact_stiffness, self.contact_damping
        d_s = self._DAMPING_RAMP * self.gap

        def force(x, v):
            if x > half:
                d = x - half
                return -max(k * d + c * v * min(d / d_s, 1.0), 0.0)
            if x < -half:
                d = -half - x
                return max(k * d - c * v * min(d / d_s, 1.0), 0.0)
            return 0.0

        return force

    def _make_jacobian_kernel(self):
        """Partial derivatives ``(dF_c/dx_d, dF_c/dv_d)`` (N/m, N s/m) of :meth:`_make_kernel`'s force."""
        if self.gap is None:
            return lambda x, v: (0.0, 0.0)
        half, k, c = 0.5 * self.gap, self.contact_stiffness, self.contact_damping
        d_s = self._DAMPING_RAMP * self.gap

        def slopes(x, v):
            if x > half:
                d = x - half
                s = min(d / d_s, 1.0)
                if k * d + c * v * s > 0.0:
                    return (-(k + c * v / d_s) if d < d_s else -k), -c * s
            elif x < -half:
                d = -half - x
                s = min(d / d_s, 1.0)
                if k * d - c * v * s > 0.0:
                    return (-(k - c * v / d_s) if d < d_s else -k), -c * s
            return 0.0, 0.0

        return slopes


# --------------------------------------------------------------------------- the mount
@dataclass(frozen=True)
class NonlinearHydraulicMount:
    """Nonlinear fluid model of a hydraulic mount with replaceable laws.

    See the module docstring for the equations.  Each law is a small frozen
    dataclass; :meth:`linearized` switches all of them off (the linear
    :class:`HydraulicMount` in nonlinear clothing), :meth:`quasi_linear` gives
    the linear model with effective parameters at an operating point.

    Examples
    --------
    >>> from activemount.mounts import MOUNT_D_NONLINEAR
    >>> sys = MOUNT_D_NONLINEAR.iosystem()
    >>> sys.input_labels, sys.output_labels[:3]
    (['x', 'x_dot'], ['F_T', 'p_1', 'p_2'])
    """

    k_r: float
    """Rubber stiffness in N/m (> 0)."""
    b_r: float
    """Rubber viscous damping in N s/m (>= 0)."""
    A_r: float
    """Effective piston area in m^2 (> 0)."""
    I_i: float
    """Inertia-track inertance in kg/m^4 (> 0)."""
    top: StagedTopCompliance | ConstantCompliance
    """Upper-chamber compliance law ``C_1(p_1)`` (``_c``, ``_v`` of gauge pressure in Pa)."""
    bottom: MeanLoadBottomCompliance | ConstantCompliance
    """Lower-chamber compliance law ``C_2(x_m)`` (``_c`` of mean displacement in m)."""
    track: TrackResistance
    """Inertia-track resistance law."""
    decoupler: Decoupler | None = None
    """Decoupler plate, or ``None`` for a fixed (closed) decoupler."""
    mean_time_constant_s: float = 0.5
    """Time constant ``tau_m`` (s, > 0) of the first-order filter that defines the mean displacement ``x_m``."""

    model = "hydraulic_nonlinear"

    def __post_init__(self):
        where = type(self).__name__
        for name, rule in dict(k_r="positive", b_r="nonnegative", A_r="positive", I_i="positive",
                               mean_time_constant_s="positive").items():
            object.__setattr__(self, name, check(name, getattr(self, name), shape=(), where=where, **{rule: True}))
        for name, kinds in (("top", (StagedTopCompliance, ConstantCompliance)),
                            ("bottom", (MeanLoadBottomCompliance, ConstantCompliance)),
                            ("track", (TrackResistance,)), ("decoupler", (Decoupler, type(None)))):
            val = getattr(self, name)
            if not isinstance(val, kinds):
                raise ParameterError(f"{where}: parameter '{name}' = {val!r} violates the rule: must be one of "
                                     + ", ".join(k.__name__ for k in kinds))

    def replace(self, **changes):
        """Copy with some parameters or laws changed (validated again)."""
        return checked_replace(self, changes)

    def with_fixed_decoupler(self):
        """The same mount with the decoupler held closed."""
        return self.replace(decoupler=None)

    def linearized(self):
        """Every nonlinearity switched off: constant ``C_1 = C_1(0)``, ``C_2 = C_2(0)``,
        laminar track, decoupler without cage.  Equal to :meth:`quasi_linear` at ``x_m = 0``."""
        dec = None if self.decoupler is None else dataclasses.replace(self.decoupler, gap=None)
        return self.replace(top=ConstantCompliance(self.top._c(0.0)), bottom=ConstantCompliance(self.bottom._c(0.0)),
                            track=TrackResistance(self.track.R_lam, 0.0), decoupler=dec)

    def quasi_linear(self, x_m=0.0, C_1e=None, C_2e=None, R_ie=None, fixed_decoupler=False):
        """Linear (quasi-linear) model with effective parameters at an operating point.

        Parameters
        ----------
        x_m : float
            Mean displacement (m) of the operating point; sets ``C_2(x_m)`` and the
            static pressure at which ``C_1`` is evaluated.
        C_1e, C_2e, R_ie : float, optional
            Effective values overriding the laws' small-signal values.
        fixed_decoupler : bool
            Drop the decoupler path (large-amplitude regime: plate held against the cage).

        Returns
        -------
        HydraulicMount
        """
        x_m = check("x_m", x_m, shape=(), where=f"{type(self).__name__}.quasi_linear")
        p0 = self.equilibrium_pressure(x_m)
        kw = {}
        if self.decoupler is not None and not fixed_decoupler:
            kw = dict(I_d=self.decoupler.I_d, R_d=self.decoupler.R_d)
        return HydraulicMount(
            k_r=self.k_r, b_r=self.b_r, A_r=self.A_r,
            C_1=self.top._c(p0) if C_1e is None else C_1e,
            C_2=self.bottom._c(x_m) if C_2e is None else C_2e,
            I_i=self.I_i, R_i=self.track.R_lam if R_ie is None else R_ie, **kw)

    # ------------------------------------------------------------ operating point
    def equilibrium_pressure(self, x_m):
        """Static gauge pressure (Pa, both chambers) at mean displacement ``x_m`` (m).

        Solves ``V_1(p) + C_2(x_m) p = A_r x_m`` (volume balance, track at rest).
        """
        x_m = float(x_m)
        C2, V = self.bottom._c(x_m), self.A_r * x_m
        if V == 0.0:
            return 0.0
        f = lambda p: self.top._v(p) + C2 * p - V  # noqa: E731  (monotone increasing in p)
        lo, hi = -self.top.p_atm * (1 - 1e-12) if hasattr(self.top, "p_atm") else -1e12, 1e3
        while f(hi) < 0:
            hi *= 4
        if f(lo) > 0:  # only for a law without cavitation: widen downwards
            while f(lo) > 0:
                lo *= 4
        return float(scipy.optimize.brentq(f, lo, hi, xtol=1e-12, rtol=1e-14))

    def static_force(self, x_m):
        """Static transmitted force ``k_r x_m + A_r p(x_m)`` in N (positive in compression)."""
        return self.k_r * float(x_m) + self.A_r * self.equilibrium_pressure(x_m)

    def mean_displacement_for_load(self, F_m):
        """Mean displacement (m) that carries the static load ``F_m`` (N, positive in compression).

        The review's ``F_m = -1200 N`` ([Review] Table 1(b), its sign) is ``F_m = +1200 N`` here and gives about 3.7 mm.
        """
        F_m = check("F_m", F_m, shape=(), where=f"{type(self).__name__}.mean_displacement_for_load")
        k0 = self.k_r
        return float(scipy.optimize.brentq(lambda x: self.static_force(x) - F_m,
                                           -abs(F_m) / k0 - 1e-6, abs(F_m) / k0 + 1e-6, xtol=1e-15))

    # ------------------------------------------------------------ states
    @property
    def state_names(self):
        """Physical state names, in order."""
        names = ["p_1", "V_2", "q_i"]
        if self.decoupler is not None:
            names += ["x_d", "v_d"]
        return names + ["x_m"]

    def state_units(self):
        """Reference unit of each state (the scaled state is state / unit).

        ``p_ref`` and ``q_ref`` are those of the small-signal linear model
        (:meth:`HydraulicMount.state_units`), ``V_2`` in ``A_r X_REF``, the plate
        position in units of its gap and its velocity in ``q_ref / A_d``,
        ``x_m`` in ``X_REF``.
        """
        p_ref, q_ref = self.linearized().quasi_linear().state_units()
        units = [p_ref, self.A_r * X_REF, q_ref]
        if self.decoupler is not None:
            units += [self.decoupler.gap or X_REF, q_ref / self.decoupler.area]
        return np.array(units + [X_REF])

    def equilibrium_state(self, x0):
        """Physical state vector at static equilibrium with the top at ``x0`` (m)."""
        p = self.equilibrium_pressure(x0)
        z = [p, self.bottom._c(float(x0)) * p, 0.0]
        if self.decoupler is not None:
            z += [0.0, 0.0]
        return np.array(z + [float(x0)])

    # ------------------------------------------------------------ right-hand side
    def _kernels(self):
        """Fast scalar right-hand side, output and Jacobian functions of the *scaled* state.

        ``rhs(z, x, x_dot)`` and ``out(z, x, x_dot)`` return lists,
        ``jac(z, x, x_dot)`` the ``(n, n)`` array ``d rhs / d z``; ``z`` is a
        1-D float ndarray.  The hot path unpacks ``z`` with ``tolist()`` and
        works on plain floats: numpy scalar arithmetic would cost twice the
        time of the whole call.
        """
        A_r, I_i, k_r, b_r = self.A_r, self.I_i, self.k_r, self.b_r
        c1, c2, dp_track = self.top._c, self.bottom._c, self.track._dp
        dc1, dc2, ddp_track = self.top._dc, self.bottom._dc, self.track._ddp
        tau = self.mean_time_constant_s
        u = self.state_units()
        up, uv, uq, um = float(u[0]), float(u[1]), float(u[2]), float(u[-1])
        dec = self.decoupler
        if dec is None:
            def rhs(z, x, xd):
                z0, z1, z2, z3 = z.tolist()
                p1, V2, q, xm = z0 * up, z1 * uv, z2 * uq, z3 * um
                p2 = V2 / c2(xm)
                return [(A_r * xd - q) / c1(p1) / up, q / uv, (p1 - p2 - dp_track(q)) / I_i / uq,
                        (x - xm) / tau / um]

            def out(z, x, xd):
                z0, z1, z2, z3 = z.tolist()
                p1, V2, q, xm = z0 * up, z1 * uv, z2 * uq, z3 * um
                return [k_r * x + b_r * xd + A_r * p1, p1, V2 / c2(xm), q, 0.0, 0.0, xm]

            def jac(z, x, xd):
                z0, z1, z2, z3 = z.tolist()
                p1, V2, q, xm = z0 * up, z1 * uv, z2 * uq, z3 * um
                C1, C2 = c1(p1), c2(xm)
                dC2 = V2 * dc2(xm) / (C2 * C2)  # d(V_2/C_2)/dx_m is -dC2
                return np.array([
                    [-(A_r * xd - q) * dc1(p1) / (C1 * C1), 0.0, -uq / (C1 * up), 0.0],
                    [0.0, 0.0, uq / uv, 0.0],
                    [up / (I_i * uq), -uv / (C2 * I_i * uq), -ddp_track(q) / I_i, dC2 * um / (I_i * uq)],
                    [0.0, 0.0, 0.0, -1.0 / tau]])
        else:
            A_d, m_d, b_d = dec.area, dec.m_d, dec.b_d
            ux, uw = float(u[3]), float(u[4])
            contact, contact_slopes = dec._make_kernel(), dec._make_jacobian_kernel()

            def rhs(z, x, xd):
                z0, z1, z2, z3, z4, z5 = z.tolist()
                p1, V2, q, xp, v, xm = z0 * up, z1 * uv, z2 * uq, z3 * ux, z4 * uw, z5 * um
                p2 = V2 / c2(xm)
                qd = A_d * v
                return [(A_r * xd - q - qd) / c1(p1) / up, (q + qd) / uv, (p1 - p2 - dp_track(q)) / I_i / uq,
                        v / ux, (A_d * (p1 - p2) - b_d * v + contact(xp, v)) / m_d / uw, (x - xm) / tau / um]

            def out(z, x, xd):
                z0, z1, z2, z3, z4, z5 = z.tolist()
                p1, V2, q, xp, v, xm = z0 * up, z1 * uv, z2 * uq, z3 * ux, z4 * uw, z5 * um
                return [k_r * x + b_r * xd + A_r * p1, p1, V2 / c2(xm), q, A_d * v, xp, xm]

            def jac(z, x, xd):
                z0, z1, z2, z3, z4, z5 = z.tolist()
                p1, V2, q, xp, v, xm = z0 * up, z1 * uv, z2 * uq, z3 * ux, z4 * uw, z5 * um
                C1, C2 = c1(p1), c2(xm)
                dC2 = V2 * dc2(xm) / (C2 * C2)  # d(V_2/C_2)/dx_m is -dC2
                fx, fv = contact_slopes(xp, v)
                return np.array([
                    [-(A_r * xd - q - A_d * v) * dc1(p1) / (C1 * C1), 0.0, -uq / (C1 * up), 0.0,
                     -A_d * uw / (C1 * up), 0.0],
                    [0.0, 0.0, uq / uv, 0.0, A_d * uw / uv, 0.0],
                    [up / (I_i * uq), -uv / (C2 * I_i * uq), -ddp_track(q) / I_i, 0.0, 0.0, dC2 * um / (I_i * uq)],
                    [0.0, 0.0, 0.0, 0.0, uw / ux, 0.0],
                    [A_d * up / (m_d * uw), -A_d * uv / (C2 * m_d * uw), 0.0, fx * ux / (m_d * uw), (fv - b_d) / m_d,
                     A_d * dC2 * um / (m_d * uw)],
                    [0.0, 0.0, 0.0, 0.0, 0.0, -1.0 / tau]])
        return rhs, out, jac

    def jacobian(self, z, x, x_dot):
        """Analytic Jacobian ``d(dz/dt)/dz`` of the scaled right-hand side (1/s).

        Parameters
        ----------
        z : array_like
            Scaled state (:meth:`state_units`, order :attr:`state_names`).
        x, x_dot : float
            Top displacement (m) and velocity (m/s).

        Returns
        -------
        numpy.ndarray
            ``(n, n)`` matrix, row ``i`` the gradient of ``dz_i/dt``.  Where a
            law has a kink (contact onset, ``x_m = 0``, ``p_1 = 0``) it is the
            one-sided derivative of the branch the law evaluates.  This is the
            matrix :func:`activemount.mounts.simulate` hands to the stiff solver.
        """
        where = f"{type(self).__name__}.jacobian"
        z = check("z", np.asarray(z, dtype=float), shape=(len(self.state_names),), where=where)
        x = check("x", x, shape=(), where=where)
        x_dot = check("x_dot", x_dot, shape=(), where=where)
        return self._kernels()[2](z, x, x_dot)

    def iosystem(self, name=None):
        """The model as a :class:`control.NonlinearIOSystem`.

        Inputs ``x`` (m) and ``x_dot`` (m/s), outputs :data:`NONLINEAR_OUTPUTS`
        (``F_T`` in N, ``p_1``, ``p_2`` in Pa gauge, ``q_i``, ``q_d`` in m^3/s,
        ``x_d``, ``x_m`` in m); states scaled by :meth:`state_units` and named
        ``<state>_scaled``.  The right-hand side is the one
        :func:`activemount.mounts.simulate` integrates.
        """
        import control

        rhs, out, _ = self._kernels()

        def updfcn(t, z, u, params):
            return np.array(rhs(np.asarray(z, dtype=float), u[0], u[1]))

        def outfcn(t, z, u, params):
            return np.array(out(np.asarray(z, dtype=float), u[0], u[1]))

        return control.nlsys(updfcn, outfcn, inputs=["x", "x_dot"], outputs=list(NONLINEAR_OUTPUTS),
                             states=[f"{s}_scaled" for s in self.state_names], name=name)

    def volumes(self, p_1, p_2, x_m):
        """Stored volumes ``(V_1(p_1), C_2(x_m) p_2)`` in m^3 (volume balance: their sum is ``A_r x``)."""
        return self.top.volume(p_1), np.asarray(self.bottom.compliance(x_m)) * np.asarray(p_2, dtype=float)


MOUNT_D_NONLINEAR = NonlinearHydraulicMount(
    k_r=320e3, b_r=0.5e3, A_r=3.31e-3, I_i=2.81e6,
    top=StagedTopCompliance(C_10=2.5e-11, vacuum_coefficient=7e-45, vacuum_exponent=17, polynomial_unit_pa=1e3,
                            gas_content=2.0e-3, C_1s=0.85e-11, p_lo=5e4, p_hi=2.5e5),
    bottom=MeanLoadBottomCompliance(C_20=2.4e-9, stiffening_ratio=1.8, x_full=3.7e-3),
    track=TrackResistance.from_geometry(R_lam=3.45e7, I_i=2.81e6, l_i=0.236),
    decoupler=Decoupler(m_d=6e-3, b_d=100.0, area=MOUNT_D_DECOUPLER_AREA, gap=1.1e-3),
)
"""Mount D ([Review] section 3) as a nonlinear fluid model (decoupler free inside its gap).

Published values ([Review] section 3, docs/theory.md#mount-d): ``k_r, b_r, A_r,
I_i, R_i`` (laminar track part), ``l_i = 0.236 m``,
``m_d = 6e-3 kg``, ``b_d = 100 N s/m``, ``l_g = 1.1e-3 m``, ``C_10 = 2.5e-11``,
``C_20 = 2.4e-9 m^5/N``, the vacuum polynomial ``-7e-45 p^17`` (in kPa, see
:class:`StagedTopCompliance`) and ``C_2e = C_20/1.8`` (Fig. 5).

Assumptions (not published, [Review] gives none; docs/theory.md#representative-values): decoupler area 5e-4 m^2
(:data:`MOUNT_D_DECOUPLER_AREA`); fluid density 1070 kg/m^3 and loss
coefficient 1.5 for the turbulent track term; released-gas constant
``c_g = 2e-3 J`` (the gas term is 2 % of ``C_10`` at -50 kPa gauge and equals
``C_10`` at 9 kPa absolute); stiffening from 50 kPa to 250 kPa gauge towards
``C_1s = 0.85e-11 m^5/N``; mean-displacement filter 0.5 s.  The stiffening and
gas values were chosen so that the effective ``C_1e`` fitted to simulated
step responses falls near [Review] Table 1(a) (see ``notebooks/transients.ipynb``);
they are not measurements.
"""
