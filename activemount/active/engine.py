"""Engine-order excitation: engines, speed profiles, order torques and their demodulation.

A reciprocating engine's torque about the crank axis is periodic in the crank
angle ``phi`` (rad): its components are *engine orders*, ``n`` cycles per
crank revolution, at the frequency ``f_n = n rpm / 60`` (Hz).  A four-stroke
engine with ``z`` evenly fired cylinders fires ``z / 2`` times per revolution,
so its torque holds the orders ``k z / 2`` (an inline four: orders 2, 4, 6, ...,
order 2 dominant); a two-stroke fires ``z`` times.

The time signal of order ``n`` is ``T_n(t) = A_n(rpm(t)) cos(n phi(t))``, with
the crank angle the integral of the speed, ``phi(t) = int 2 pi rpm / 60 dt``,
and ``A_n`` from a table of amplitude against speed (N m), interpolated
linearly.  The order phase is referred to the crank angle: the crank (or
ignition) signal a feedforward controller uses as its reference.

The representative default, :func:`inline_four`, is derived in
:func:`slider_crank_order_torques` from the gas-pressure and reciprocating
inertia torques of a 1.8 l inline four (``docs/theory.md#engine-orders``).
"""

from __future__ import annotations

import dataclasses
import fractions
import functools
import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..deprecation import renamed_keywords
from ..errors import OutOfRangeError, ParameterError, ShapeError
from ..results import Result, json_safe
from ..validation import check

__all__ = [
    "OrderTorque",
    "Engine",
    "SpeedProfile",
    "order_frequency_hz",
    "demodulate",
    "order_track",
    "slider_crank_order_torques",
    "inline_four",
    "with_orders",
]


def order_frequency_hz(order, rpm):
    """Frequency of engine order ``order`` at ``rpm`` (rev/min): ``order rpm / 60`` in Hz.

    Parameters
    ----------
    order : float or array_like
        Engine order (> 0): events per crank revolution (an inline four's dominant order is 2).
    rpm : float or array_like
        Engine speed, rev/min (> 0).

    Returns
    -------
    float or ndarray
        The order frequency, Hz.

    Examples
    --------
    >>> order_frequency_hz(2.0, 800.0)
    26.666666666666668
    """
    n = check("order", order, positive=True)
    return n * check("rpm", rpm, positive=True) / 60.0


# ----------------------------------------------------------------------------- order tables
@dataclass(frozen=True)
class OrderTorque:
    """Torque amplitude of one engine order against engine speed (a table, interpolated linearly).

    Examples
    --------
    >>> t = OrderTorque(2.0, rpm=[600.0, 6000.0], amplitude_nm=[100.0, 700.0])
    >>> float(t.amplitude(3300.0))
    400.0
    """

    order: float
    """Engine order (cycles per crank revolution, > 0)."""
    rpm: np.ndarray
    """Engine speeds of the table, rev/min (> 0, strictly increasing, at least two)."""
    amplitude_nm: np.ndarray
    """Torque amplitude of the order at each speed, N m (>= 0)."""

    def __post_init__(self):
        where = f"OrderTorque(order={self.order!r})"
        object.__setattr__(self, "order", check("order", self.order, shape=(), positive=True, where=where))
        rpm = check("rpm", self.rpm, shape=(None,), positive=True, increasing=True, where=where)
        amp = check("amplitude_nm", self.amplitude_nm, shape=(None,), nonnegative=True, where=where)
        if rpm.size < 2:
            raise ParameterError(f"{where}: parameter 'rpm' violates the rule: a table needs at least two speeds")
        if amp.size != rpm.size:
            raise ShapeError(f"{where}: {amp.size} amplitudes for {rpm.size} speeds")
        rpm.setflags(write=False)
        amp.setflags(write=False)
        object.__setattr__(self, "rpm", rpm)
        object.__setattr__(self, "amplitude_nm", amp)

    def amplitude(self, rpm):
        """Amplitude (N m) at ``rpm``, linear between table points; outside the table an error names the range."""
        r = np.asarray(check("rpm", rpm, positive=True), dtype=float)
        lo, hi = self.rpm[0], self.rpm[-1]
        if np.any(r < lo * (1 - 1e-12)) or np.any(r > hi * (1 + 1e-12)):
            bad = float(np.atleast_1d(r)[(np.atleast_1d(r) < lo) | (np.atleast_1d(r) > hi)][0])
            raise OutOfRangeError(f"order {self.order:g} torque: speed {bad:g} rpm is outside the table "
                                  f"({lo:g}-{hi:g} rpm)")
        return np.interp(r, self.rpm, self.amplitude_nm)

    def to_dict(self):
        """JSON data of the table."""
        return json_safe(dict(order=self.order, rpm=self.rpm, amplitude_nm=self.amplitude_nm))


@dataclass(frozen=True)
class Engine(Result):
    """A reciprocating engine as an excitation: cylinders, strokes and the torque of its orders.

    Examples
    --------
    >>> e = inline_four()
    >>> e.cylinders, e.strokes, e.firing_order, e.order_numbers
    (4, 4, 2.0, (2.0, 4.0))
    >>> round(float(e.amplitude_nm(2.0, 900.0)), 1)      # N m of order 2 at 900 rpm
    107.0
    """

    orders: tuple
    """The :class:`OrderTorque` tables of the orders of interest (distinct orders)."""
    cylinders: int = 4
    """Number of cylinders (>= 1)."""
    strokes: int = 4
    """Strokes per working cycle: 4 (a firing every two revolutions per cylinder) or 2."""
    even_firing: bool = True
    """Evenly spaced firings; then the firing orders are the multiples of :attr:`firing_order`."""
    name: str = "engine"
    """Name used in reports."""
    description: str = ""
    """Where the tables come from."""

    def __post_init__(self):
        where = "Engine"
        cyl = check("cylinders", self.cylinders, shape=(), positive=True, integer=True, where=where)
        object.__setattr__(self, "cylinders", cyl)
        if self.strokes not in (2, 4):
            raise ParameterError(f"{where}: parameter 'strokes' = {self.strokes!r} violates the rule: must be 2 or 4")
        orders = tuple(self.orders)
        if not orders or not all(isinstance(o, OrderTorque) for o in orders):
            raise ParameterError(f"{where}: parameter 'orders' violates the rule: must be a non-empty sequence of "
                                 "OrderTorque tables")
        nums = [o.order for o in orders]
        if len(set(nums)) != len(nums):
            raise ParameterError(f"{where}: parameter 'orders' violates the rule: order {nums} given twice")
        object.__setattr__(self, "orders", orders)

    @property
    def firing_order(self):
        """Firings per crank revolution: ``cylinders * 2 / strokes`` (an inline four-stroke four: 2)."""
        return self.cylinders * 2.0 / self.strokes

    @property
    def order_numbers(self):
        """The orders of interest, in table order."""
        return tuple(o.order for o in self.orders)

    @property
    def rpm_range(self):
        """Speeds (rpm) that every order table covers: ``(lowest, highest)``."""
        return max(o.rpm[0] for o in self.orders), min(o.rpm[-1] for o in self.orders)

    def table(self, order):
        """The :class:`OrderTorque` of ``order``; a clear error lists the orders the engine has."""
        n = check("order", order, shape=(), positive=True)
        for o in self.orders:
            if abs(o.order - n) <= 1e-12 * n:
                return o
        raise ParameterError(f"engine {self.name!r} has no torque table for order {n:g}; its orders are "
                             f"{', '.join(f'{m:g}' for m in self.order_numbers)}")

    def amplitude_nm(self, order, rpm):
        """Torque amplitude (N m) of ``order`` at ``rpm``."""
        return self.table(order).amplitude(rpm)

    def order_frequency_hz(self, order, rpm):
        """Frequency (Hz) of ``order`` at ``rpm``."""
        return order_frequency_hz(order, rpm)

    def torque(self, t_s, profile, orders=None):
        """Torque signal about the crank axis (N m): ``sum_n A_n(rpm(t)) cos(n phi(t))``.

        Parameters
        ----------
        t_s : array_like
            Times, s, within the profile.
        profile : SpeedProfile, float or (t, rpm)
            Engine speed (see :meth:`SpeedProfile.coerce`).
        orders : sequence of float, optional
            Orders to include (default: every order of the engine).

        Returns
        -------
        ndarray
            Torque at each time, N m.
        """
        prof = SpeedProfile.coerce(profile)
        t = np.asarray(check("t_s", t_s), dtype=float)
        phi = prof.crank_angle(t)
        rpm = prof.rpm_at(t)
        out = np.zeros_like(t)
        for n in (self.order_numbers if orders is None else orders):
            tab = self.table(n)
            out += tab.amplitude(rpm) * np.cos(tab.order * phi)
        return out

    def to_dict(self):
        """JSON data: the engine and its order tables."""
        return json_safe(dict(name=self.name, cylinders=self.cylinders, strokes=self.strokes,
                              even_firing=self.even_firing, firing_order=self.firing_order,
                              description=self.description, orders=[o.to_dict() for o in self.orders]))

    def summary(self):
        """The engine and the range of each order's torque."""
        lines = [f"engine {self.name!r}: {self.cylinders} cylinders, {self.strokes}-stroke, "
                 f"firing order {self.firing_order:g}" + (f" ({self.description})" if self.description else "")]
        for o in self.orders:
            lines.append(f"  order {o.order:g}: {o.amplitude_nm.min():.4g}-{o.amplitude_nm.max():.4g} N m over "
                         f"{o.rpm[0]:g}-{o.rpm[-1]:g} rpm")
        return "\n".join(lines)

    def plot(self, ax=None):
        """Torque amplitude of each order against speed."""
        from ..plotting.feedforward import plot_engine_orders

        return plot_engine_orders(self, ax=ax)


# ----------------------------------------------------------------------------- speed profiles
@dataclass(frozen=True)
class SpeedProfile:
    """Engine speed against time: a steady speed or a run-up ``(t, rpm)``, linear between points.

    Examples
    --------
    >>> p = SpeedProfile.run_up(600.0, 6000.0, 10.0)
    >>> float(p.rpm_at(5.0)), round(float(p.crank_angle(10.0)) / (2 * np.pi), 1)   # revolutions in 10 s
    (3300.0, 550.0)
    """

    t_s: np.ndarray
    """Times, s (strictly increasing, at least two)."""
    rpm: np.ndarray
    """Engine speed at each time, rev/min (> 0)."""

    def __post_init__(self):
        where = "SpeedProfile"
        t = np.atleast_1d(check("t_s", self.t_s, shape=(None,), where=where))
        r = np.atleast_1d(check("rpm", self.rpm, shape=(None,), positive=True, where=where))
        if t.size < 2:
            raise ParameterError(f"{where}: parameter 't_s' violates the rule: a profile needs at least two times "
                                 "(use SpeedProfile.steady for one speed)")
        if r.size != t.size:
            raise ShapeError(f"{where}: {r.size} speeds for {t.size} times")
        if not np.all(np.diff(t) > 0):
            k = int(np.flatnonzero(np.diff(t) <= 0)[0])
            raise ParameterError(f"{where}: parameter 't_s' violates the rule: must be strictly increasing (a profile "
                                 f"cannot go back in time: t = {t[k]:g} s is followed by {t[k + 1]:g} s)")
        t.setflags(write=False)
        r.setflags(write=False)
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "rpm", r)

    @classmethod
    def steady(cls, rpm, t_end_s=2.0):
        """A steady speed (rpm, > 0) from 0 to ``t_end_s`` (s, > 0)."""
        r = check("rpm", rpm, shape=(), positive=True)
        t_end = check("t_end_s", t_end_s, shape=(), positive=True)
        return cls(np.array([0.0, t_end]), np.array([r, r]))

    @classmethod
    def run_up(cls, rpm_start, rpm_end, duration_s):
        """A linear run-up (or run-down) from ``rpm_start`` to ``rpm_end`` in ``duration_s`` seconds."""
        r0 = check("rpm_start", rpm_start, shape=(), positive=True)
        r1 = check("rpm_end", rpm_end, shape=(), positive=True)
        d = check("duration_s", duration_s, shape=(), positive=True)
        return cls(np.array([0.0, d]), np.array([r0, r1]))

    @classmethod
    def coerce(cls, value, t_end_s=None):
        """A profile from a number (steady rpm for ``t_end_s``, default 2 s), a ``(t, rpm)`` pair or a profile."""
        if isinstance(value, cls):
            return value if t_end_s is None else value.until(t_end_s)
        if np.ndim(value) == 0 and not isinstance(value, (tuple, list, dict, set)):
            return cls.steady(value, 2.0 if t_end_s is None else t_end_s)
        if isinstance(value, (tuple, list)) and len(value) == 2:
            prof = cls(value[0], value[1])
            return prof if t_end_s is None else prof.until(t_end_s)
        raise ParameterError(f"parameter 'rpm' = {value!r:.80} violates the rule: must be a speed (rpm), a (t, rpm) "
                             "pair of arrays or a SpeedProfile")

    def until(self, t_end_s):
        """The profile cut at ``t_end_s`` (s), which must lie within it."""
        t_end = check("t_end_s", t_end_s, shape=(), positive=True)
        if t_end > self.t_s[-1] * (1 + 1e-12) or t_end <= self.t_s[0]:
            raise OutOfRangeError(f"t_end_s = {t_end:g} s is outside the speed profile ({self.t_s[0]:g}-"
                                  f"{self.t_s[-1]:g} s)")
        keep = self.t_s < t_end
        return SpeedProfile(np.append(self.t_s[keep], t_end), np.append(self.rpm[keep], self.rpm_at(t_end)))

    @property
    def t_end_s(self):
        """Last time of the profile, s."""
        return float(self.t_s[-1])

    @property
    def duration_s(self):
        """Length of the profile, s."""
        return float(self.t_s[-1] - self.t_s[0])

    @property
    def is_steady(self):
        """True for a constant speed."""
        return bool(np.all(self.rpm == self.rpm[0]))

    @property
    def rpm_min(self):
        """Lowest speed, rpm."""
        return float(self.rpm.min())

    @property
    def rpm_max(self):
        """Highest speed, rpm."""
        return float(self.rpm.max())

    def _inside(self, t):
        t = np.asarray(t, dtype=float)
        span = self.t_s[-1] - self.t_s[0]
        if np.any(t < self.t_s[0] - 1e-12 * span) or np.any(t > self.t_s[-1] + 1e-12 * span):
            raise OutOfRangeError(f"time outside the speed profile ({self.t_s[0]:g}-{self.t_s[-1]:g} s)")
        return np.clip(t, self.t_s[0], self.t_s[-1])

    def rpm_at(self, t_s):
        """Speed (rpm) at times ``t_s`` (s), linear between the profile's points."""
        return np.interp(self._inside(t_s), self.t_s, self.rpm)

    def crank_angle(self, t_s):
        """Crank angle (rad) at ``t_s``: the exact integral of the piecewise-linear speed from the first time."""
        t = self._inside(t_s)
        w = 2 * np.pi * self.rpm / 60.0
        dt = np.diff(self.t_s)
        phi_nodes = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * dt)])
        k = np.clip(np.searchsorted(self.t_s, t, side="right") - 1, 0, self.t_s.size - 2)
        tau = t - self.t_s[k]
        slope = (w[k + 1] - w[k]) / dt[k]
        return phi_nodes[k] + w[k] * tau + 0.5 * slope * tau**2

    def to_dict(self):
        """JSON data of the profile."""
        return json_safe(dict(t_s=self.t_s, rpm=self.rpm))


# ----------------------------------------------------------------------------- demodulation
def _revolutions_per_unit(order):
    """Crank revolutions after which every order that is a multiple of ``order``'s denominator repeats.

    Integer orders repeat every revolution, half orders every two: windows of whole units keep the
    other orders of an engine orthogonal to the one demodulated.
    """
    return fractions.Fraction(order).limit_denominator(16).denominator


def _whole_cycles(phi, order, t, t_start, t_end):
    """Indices and order-angle limits of the largest whole number of repetition units within ``[t_start, t_end]``."""
    sel = np.flatnonzero((t >= t_start) & (t <= t_end))
    if sel.size < 2:
        raise ParameterError(f"demodulation window {t_start:g}-{t_end:g} s holds fewer than two samples")
    unit = 2 * np.pi * _revolutions_per_unit(order)
    units = int(np.floor((phi[sel[-1]] - phi[sel[0]]) / unit + 1e-9))
    if units < 1:
        raise ParameterError(f"demodulation window {t_start:g}-{t_end:g} s holds less than one cycle of order "
                             f"{order:g} ({unit / (2 * np.pi):g} crank revolution(s))")
    a = order * phi[sel[0]]
    return sel, a, a + order * unit * units, units


@renamed_keywords(t_start="t_start_s", t_end="t_end_s")
def demodulate(t_s, y, crank_angle, order, *, t_start_s=None, t_end_s=None):
    """Complex amplitude of order ``order`` in a sampled signal, over whole cycles.

    ``Y = (2 / Phi) int y e^{-j n phi} d(n phi)`` over the largest whole number
    of crank revolutions in ``[t_start_s, t_end_s]`` (two for a half order: the
    other orders stay orthogonal), ``Phi`` the order angle spanned, by the
    trapezoidal rule in the order angle, so that ``y = Re(Y e^{j n phi})`` for
    a pure order signal.  At a steady speed over whole cycles this is exact up
    to the sampling of the integral.

    Parameters
    ----------
    t_s, y, crank_angle : array_like
        Times (s), the signal (any unit; several signals as rows) and the crank angle (rad) at each time.
    order : float
    t_start_s, t_end_s : float, optional
        Window, s (default: the whole signal; ``t_start``, ``t_end`` are their deprecated names).

    Returns
    -------
    complex or ndarray of complex
        One amplitude per signal row, in the signal's unit.
    """
    t = np.asarray(t_s, dtype=float)
    phi = np.asarray(crank_angle, dtype=float)
    Y = np.atleast_2d(np.asarray(y, dtype=float))
    n = check("order", order, shape=(), positive=True)
    sel, a, b, _ = _whole_cycles(phi, n, t, t[0] if t_start_s is None else t_start_s,
                                 t[-1] if t_end_s is None else t_end_s)
    theta = n * phi[sel]
    ys = Y[:, sel]
    # Trapezoids in the order angle, cut exactly at the whole-cycle end b (linear interpolation).
    k = int(np.searchsorted(theta, b, side="right"))
    th = theta[:k]
    yy = ys[:, :k]
    if k < theta.size and th[-1] < b:
        w = (b - th[-1]) / (theta[k] - th[-1])
        th = np.append(th, b)
        yy = np.hstack([yy, (yy[:, -1] + w * (ys[:, k] - yy[:, -1]))[:, None]])
    g = yy * np.exp(-1j * th)[None, :]
    out = 2 * np.sum(0.5 * (g[:, 1:] + g[:, :-1]) * np.diff(th)[None, :], axis=1) / (b - a)
    return out[0] if np.ndim(y) == 1 else out


def order_track(t_s, y, crank_angle, order, *, cycles=4):
    """Amplitude of an order over successive windows of at least ``cycles`` order cycles (a run-up's order track).

    Each window spans whole crank revolutions (see :func:`demodulate`).

    Parameters
    ----------
    t_s : array_like
        Sample times, s.
    y : array_like
        Signals, ``(n_signals, n_samples)`` or 1-D, in their own unit.
    crank_angle : array_like
        Crank angle at each sample, rad (from :meth:`SpeedProfile.crank_angle`).
    order : float
        Engine order demodulated.
    cycles : int
        Fewest order cycles per window.

    Returns
    -------
    t_mid : ndarray
        Window centres, s.
    amplitude : ndarray, complex
        ``(n_signals, n_windows)`` (one row for a 1-D ``y``).
    """
    t = np.asarray(t_s, dtype=float)
    phi = np.asarray(crank_angle, dtype=float)
    n = check("order", order, shape=(), positive=True)
    c = check("cycles", cycles, shape=(), positive=True, integer=True)
    # Windows of whole repetition units (revolutions) holding at least ``cycles`` order cycles.
    unit = 2 * np.pi * _revolutions_per_unit(n)
    span = unit * math.ceil(c / (n * unit / (2 * np.pi)) - 1e-9)
    edges = np.arange(phi[0], phi[-1], span)
    idx = np.searchsorted(phi, edges)
    Y = np.atleast_2d(np.asarray(y, dtype=float))
    t_mid, amps = [], []
    for i0, i1 in itertools.pairwise(idx):
        if i1 - i0 < 8:
            continue
        seg = slice(i0, min(i1 + 2, t.size))  # one sample past the edge: the window spans whole cycles
        amps.append(demodulate(t[seg], Y[:, seg], phi[seg], n))
        t_mid.append(0.5 * (t[i0] + t[min(i1, t.size - 1)]))
    A = np.array(amps).T if amps else np.zeros((Y.shape[0], 0), complex)
    return np.array(t_mid), A


# ----------------------------------------------------------------------------- the representative inline four
@functools.lru_cache(maxsize=8)
def _cycle_torque_parts(bore_m, piston_stroke_m, rod_m, compression_ratio, p_intake_pa, p_exhaust_pa, imep_pa, gamma,
                        wiebe_a, wiebe_m, start_deg, duration_deg, cylinders, n_samples):
    """Gas torque of the whole engine and its inertia torque per (rad/s)^2 per kg, on one working cycle."""
    r, lam = piston_stroke_m / 2, piston_stroke_m / 2 / rod_m
    Ap = np.pi * bore_m**2 / 4
    Vd = Ap * piston_stroke_m
    Vc = Vd / (compression_ratio - 1)
    c = np.arange(n_samples) * 4 * np.pi / n_samples - 2 * np.pi  # cycle angle from gas-exchange TDC, -360..360 deg
    s, co = np.sin(c), np.cos(c)
    D = np.sqrt(1 - lam**2 * s**2)
    x = r * (1 - co) + rod_m * (1 - D)                       # piston travel from TDC
    dx = r * s * (1 + lam * co / D)                           # dx / dphi
    d2x = r * co + r * lam * ((co**2 - s**2) / D + lam**2 * s**2 * co**2 / D**3)
    V = Vc + Ap * x
    closed = (c >= -np.pi) & (c < np.pi)                     # compression and expansion (IVC, EVO at BDC)
    cc, Vcl = c[closed], V[closed]
    ths, dth = np.radians(start_deg), np.radians(duration_deg)
    xb = np.where(cc > ths, 1 - np.exp(-wiebe_a * np.clip((cc - ths) / dth, 0, None) ** (wiebe_m + 1)), 0.0)

    def pressure(Q):
        # First law of a closed charge with heat release Q x_b: d(p V^gamma) = (gamma - 1) V^(gamma - 1) dQ.
        dQ = np.diff(xb) * Q
        Vm = 0.5 * (Vcl[1:] + Vcl[:-1])
        pV = p_intake_pa * Vcl[0] ** gamma + (gamma - 1) * np.concatenate([[0.0], np.cumsum(Vm ** (gamma - 1) * dQ)])
        p = np.where(c < -np.pi, p_intake_pa, p_exhaust_pa)
        p[closed] = pV / Vcl**gamma
        return p

    dV = Ap * dx
    step = 4 * np.pi / n_samples

    def imep(p):
        return float(np.sum(p * dV) * step / Vd)

    i0 = imep(pressure(0.0))
    Q = (imep_pa - i0) / (imep(pressure(1.0)) - i0)          # IMEP is linear in the heat released
    p = pressure(Q)
    gas1 = (p - 1.0e5) * Ap * dx                              # crankcase at 1 bar
    inertia1 = -d2x * dx                                      # per kg and per (rad/s)^2
    shift = n_samples // cylinders if cylinders else 0
    gas = sum(np.roll(gas1, k * shift) for k in range(cylinders))
    inertia = sum(np.roll(inertia1, k * shift) for k in range(cylinders))
    return gas, inertia, float(p.max()), float(Q)


@renamed_keywords(stroke_m="piston_stroke_m")
def slider_crank_order_torques(rpm, orders=(2.0, 4.0), *, bore_m=0.081, piston_stroke_m=0.0873,
                               rod_m=0.140, compression_ratio=10.5, reciprocating_mass_kg=0.55, imep_pa=4.0e5,
                               p_intake_pa=0.6e5, p_exhaust_pa=1.05e5, gamma=1.3, wiebe_a=5.0, wiebe_m=2.0,
                               combustion_start_deg=-15.0, combustion_duration_deg=60.0, cylinders=4,
                               n_samples=7200):
    """Order torques of an evenly fired four-stroke inline engine from gas pressure and reciprocating inertia.

    The model (``docs/theory.md#engine-orders``): slider-crank kinematics of
    each cylinder; a cylinder pressure that is the intake pressure during
    intake, the exhaust pressure during exhaust and, between (valve events at
    bottom dead centre), a closed charge compressed and expanded with the
    polytropic exponent ``gamma`` and a Wiebe heat release
    ``x_b = 1 - exp(-a ((phi - phi_s) / dphi)^(m + 1))`` scaled to the
    indicated mean effective pressure ``imep_pa``; the gas torque
    ``(p - 1 bar) A_p dx/dphi`` and the inertia torque of the reciprocating mass
    ``-m_rec omega^2 (d^2x/dphi^2) dx/dphi``; cylinders fired every
    ``720 / cylinders`` degrees.  The order components come from the Fourier
    series of the engine's torque over one working cycle.

    Parameters
    ----------
    rpm : array_like
        Speeds, rev/min.
    orders : sequence of float
        Orders wanted (multiples of 0.5).
    bore_m, piston_stroke_m, rod_m, compression_ratio, reciprocating_mass_kg
        Geometry (m: the piston stroke is not an actuator's, hence its name; ``stroke_m`` is its deprecated
        name), compression ratio, reciprocating mass per cylinder (kg).
    imep_pa, p_intake_pa, p_exhaust_pa : float
        Load: indicated mean effective pressure and the gas-exchange pressures (Pa).
    gamma, wiebe_a, wiebe_m, combustion_start_deg, combustion_duration_deg : float
        Polytropic exponent and the Wiebe function (start before top dead centre negative).
    cylinders : int
    n_samples : int
        Samples of the working cycle.

    Returns
    -------
    dict
        ``amplitude_nm`` (n_orders, n_rpm), ``gas_nm`` and ``inertia_nm``
        (the two parts, n_orders, n_rpm), ``mean_torque_nm`` (the gas torque's
        mean, ``imep V_d / (4 pi)``), ``peak_pressure_pa``.
    """
    r = np.atleast_1d(check("rpm", rpm, positive=True))
    orders = [check("order", o, shape=(), positive=True) for o in orders]
    gas, inertia, p_max, _ = _cycle_torque_parts(bore_m, piston_stroke_m, rod_m, compression_ratio, p_intake_pa,
                                                 p_exhaust_pa, imep_pa, gamma, wiebe_a, wiebe_m,
                                                 combustion_start_deg, combustion_duration_deg, int(cylinders),
                                                 int(n_samples))
    Cg = np.fft.rfft(gas) / n_samples * 2
    Ci = np.fft.rfft(inertia) / n_samples * 2 * reciprocating_mass_kg
    w2 = (2 * np.pi * r / 60) ** 2
    amp, g, i = [], [], []
    for n in orders:
        h = round(2 * n)  # harmonic of the 720-degree cycle
        if abs(h - 2 * n) > 1e-9:
            raise ParameterError(f"order {n:g} violates the rule: a four-stroke engine's orders are multiples of 0.5")
        tot = Cg[h] + Ci[h] * w2
        amp.append(np.abs(tot))
        g.append(np.full(r.size, abs(Cg[h])))
        i.append(np.abs(Ci[h]) * w2)
    return dict(amplitude_nm=np.array(amp), gas_nm=np.array(g), inertia_nm=np.array(i),
                mean_torque_nm=float(Cg[0].real / 2), peak_pressure_pa=p_max)


@functools.lru_cache(maxsize=1)
def inline_four():
    """The representative default engine: a 1.8 l four-stroke inline four at part load, orders 2 and 4.

    REPRESENTATIVE (chosen, not measured): bore 81 mm, stroke 87.3 mm
    (1.80 l), connecting rod 140 mm, compression ratio 10.5, 0.55 kg of
    reciprocating mass per cylinder; part load: IMEP 4 bar (57 N m of mean
    indicated torque), intake 0.6 bar, exhaust 1.05 bar; Wiebe heat release
    from 15 degrees before top dead centre over 60 degrees (``a = 5``,
    ``m = 2``).  Tables from 500 to 7000 rpm every 100 rpm
    (:func:`slider_crank_order_torques`).  Order 2: 107 N m at 900 rpm (gas
    torque 126 N m against 19 N m of inertia torque in opposite phase),
    falling to a minimum near 2700 rpm where the two cancel, 700 N m at
    6000 rpm where inertia dominates.
    """
    rpm = np.arange(500.0, 7001.0, 100.0)
    parts = slider_crank_order_torques(rpm, (2.0, 4.0))
    tables = tuple(OrderTorque(n, rpm, a) for n, a in zip((2.0, 4.0), parts["amplitude_nm"]))
    return Engine(orders=tables, cylinders=4, strokes=4, name="inline_four",
                  description="representative 1.8 l inline four at part load (IMEP 4 bar), gas and inertia torque")


def with_orders(engine, orders):
    """The engine restricted to some of its orders.

    Parameters
    ----------
    engine : Engine
    orders : sequence of float
        Orders to keep (each must be in the engine's table).

    Returns
    -------
    Engine
    """
    return dataclasses.replace(engine, orders=tuple(engine.table(n) for n in orders))
