"""Displacement excitations of a mount: non-ideal steps, sinusoids, measured profiles.

Every excitation gives the top displacement ``x(t)`` (m, positive compressing
the upper chamber, as everywhere in the package) and its rate ``x_dot(t)``
(m/s) analytically, so that the simulated models see a consistent pair and a
stiff integrator never meets a kink it has to resolve.

The step cases of the published Table 1(a) are in :mod:`activemount.reproductions`.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.interpolate

from ..deprecation import moved_getattr, renamed_keywords
from ..errors import OutOfRangeError, ParameterError, ShapeError
from ..validation import check, check_plausible

#: Latest sample time of a profile (s): 11 days, far beyond any record simulated at once.
MAX_PROFILE_TIME_S = 1e6
#: Closest spacing of profile samples (s): 1 ns is far below any measured profile's sampling, and a
#: cubic spline through closer samples loses its coefficients to overflow.
MIN_PROFILE_STEP_S = 1e-9

__all__ = [
    "MAX_PROFILE_TIME_S",
    "MIN_PROFILE_STEP_S",
    "Excitation",
    "StepExcitation",
    "SinusoidExcitation",
    "ProfileExcitation",
    "step_excitation",
    "sinusoid",
]



class Excitation:
    """Interface: ``x(t)`` (m) and ``x_dot(t)`` (m/s), scalar or array ``t`` (s)."""

    #: Short description used in plot titles and CSV headers.
    label = "excitation"

    def _xv(self, t):  # pragma: no cover - interface
        """``(x, x_dot)`` at scalar time ``t`` as plain floats."""
        raise NotImplementedError

    def x(self, t):
        """Displacement (m) at time(s) ``t`` (s)."""
        return self._eval(t, 0)

    def x_dot(self, t):
        """Displacement rate (m/s) at time(s) ``t`` (s)."""
        return self._eval(t, 1)

    def _eval(self, t, k):
        if np.ndim(t) == 0:
            return self._xv(float(t))[k]
        t = np.asarray(t, dtype=float)
        return np.array([self._xv(float(ti))[k] for ti in t.ravel()]).reshape(t.shape)

    @property
    def x0(self):
        """Initial displacement ``x(0)`` in m (the model starts at rest there)."""
        return self._xv(0.0)[0]

    @renamed_keywords(t_end="t_end_s")
    def check_time(self, t_end_s):
        """Raise :class:`OutOfRangeError` when ``t_end_s`` (s) lies beyond the excitation's data."""
        return t_end_s

    @property
    def suggested_dt_s(self):
        """Output sampling interval (s) that resolves the excitation (at most 1 ms)."""
        return 1e-3

    @property
    def breakpoints(self):
        """Times (s) where the excitation's smoothness changes; integrators restart there."""
        return ()


@dataclass(frozen=True)
class StepExcitation(Excitation):
    """Non-ideal step from ``x_from`` to ``x_to``: a raised-cosine transition.

    ``x(t) = x_from + (x_to - x_from) (1 - cos(pi (t - t_0) / T_r)) / 2`` for
    ``t_0 <= t <= t_0 + T_r``, constant outside.  The rate is continuous (zero
    at both ends), as on a servo-hydraulic test machine; an ideal step is the
    limit ``T_r -> 0``, which has no finite rate and is refused.
    """

    x_from: float
    """Initial displacement in m."""
    x_to: float
    """Final displacement in m."""
    rise_time_s: float
    """Transition time ``T_r`` in s (> 0)."""
    t_start_s: float = 0.01
    """Start of the transition ``t_0`` in s (>= 0)."""

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "x_from", check("x_from", self.x_from, shape=(), where=where))
        object.__setattr__(self, "x_to", check("x_to", self.x_to, shape=(), where=where))
        check_plausible("x_from", self.x_from, "displacement", where=where, magnitude=True)
        check_plausible("x_to", self.x_to, "displacement", where=where, magnitude=True)
        object.__setattr__(self, "rise_time_s", check("rise_time_s", self.rise_time_s, shape=(), positive=True,
                                                      where=where))
        object.__setattr__(self, "t_start_s", check("t_start_s", self.t_start_s, shape=(), nonnegative=True,
                                                    where=where))

    @property
    def label(self):
        return f"step {self.x_from * 1e3:g} -> {self.x_to * 1e3:g} mm in {self.rise_time_s * 1e3:g} ms"

    @property
    def t_end_transition(self):
        """End of the transition in s."""
        return self.t_start_s + self.rise_time_s

    def _xv(self, t):
        s = t - self.t_start_s
        if s <= 0.0:
            return self.x_from, 0.0
        if s >= self.rise_time_s:
            return self.x_to, 0.0
        w = math.pi / self.rise_time_s
        d = self.x_to - self.x_from
        return self.x_from + 0.5 * d * (1.0 - math.cos(w * s)), 0.5 * d * w * math.sin(w * s)

    @property
    def suggested_dt_s(self):
        return min(1e-3, self.rise_time_s / 30.0)

    @property
    def breakpoints(self):
        return (self.t_start_s, self.t_end_transition)


@dataclass(frozen=True)
class SinusoidExcitation(Excitation):
    """``x(t) = x_mean + X sin(2 pi f t + phi)``: a sinusoid about a mean offset."""

    amplitude: float
    """Amplitude ``X`` in m (>= 0)."""
    f_hz: float
    """Frequency in Hz (> 0)."""
    mean: float = 0.0
    """Mean displacement in m."""
    phase_rad: float = 0.0
    """Phase in rad."""

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "amplitude", check("amplitude", self.amplitude, shape=(), nonnegative=True,
                                                    where=where))
        object.__setattr__(self, "f_hz", check_plausible(
            "f_hz", check("f_hz", self.f_hz, shape=(), positive=True, where=where), "frequency", where=where))
        object.__setattr__(self, "mean", check("mean", self.mean, shape=(), where=where))
        object.__setattr__(self, "phase_rad", check("phase_rad", self.phase_rad, shape=(), where=where))
        check_plausible("amplitude", self.amplitude, "displacement", where=where)
        check_plausible("mean", self.mean, "displacement", where=where, magnitude=True)
        # the peak displacement |mean| + amplitude is what the mount sees
        check_plausible("mean| + |amplitude", abs(self.mean) + self.amplitude, "displacement", where=where)

    @property
    def label(self):
        return f"sinusoid {self.amplitude * 1e3:g} mm at {self.f_hz:g} Hz about {self.mean * 1e3:g} mm"

    def _xv(self, t):
        w = 2.0 * math.pi * self.f_hz
        a = w * t + self.phase_rad
        return self.mean + self.amplitude * math.sin(a), self.amplitude * w * math.cos(a)

    @property
    def suggested_dt_s(self):
        return min(1e-3, 1.0 / (40.0 * self.f_hz))


@dataclass(frozen=True)
class ProfileExcitation(Excitation):
    """A sampled displacement profile, interpolated by a cubic spline.

    The spline (not-a-knot) gives a continuous rate; before the first sample
    the displacement is held at its first value, and asking for times beyond
    the last sample is an error rather than an extrapolation.
    """

    time_s: np.ndarray = field(repr=False)
    """Sample times in s (strictly increasing, first >= 0)."""
    displacement: np.ndarray = field(repr=False)
    """Displacement in m at each sample time."""
    name: str = "profile"
    """Name used in labels."""

    def __post_init__(self):
        where = type(self).__name__
        t = check("time_s", self.time_s, shape=(None,), nonnegative=True, increasing=True, where=where,
                  upper=MAX_PROFILE_TIME_S)
        if t.size > 1 and np.min(np.diff(t)) < MIN_PROFILE_STEP_S:
            i = int(np.argmin(np.diff(t)))
            raise ParameterError(f"{where}: parameter 'time_s' has samples {t[i]:.9g} and {t[i + 1]:.9g} s only "
                                 f"{t[i + 1] - t[i]:.3g} s apart, which violates the rule: at least "
                                 f"{MIN_PROFILE_STEP_S:g} s apart")
        x = check("displacement", self.displacement, shape=(t.size,), where=where)
        check_plausible("displacement", x, "displacement", where=where)
        if t.size < 4:
            raise ShapeError(f"{where}: parameter 'time_s' with {t.size} sample(s) violates the rule: a profile needs "
                             "at least 4 samples (a cubic spline)")
        for attr, val in (("time_s", t), ("displacement", x)):
            val = val.copy()
            val.setflags(write=False)
            object.__setattr__(self, attr, val)
        spl = scipy.interpolate.CubicSpline(t, x, bc_type="not-a-knot")
        object.__setattr__(self, "_breaks", t.tolist())
        object.__setattr__(self, "_coef", spl.c.T.tolist())

    @property
    def label(self):
        return self.name

    @property
    def t_last(self):
        """Time of the last sample in s."""
        return self._breaks[-1]

    @renamed_keywords(t_end="t_end_s")
    def check_time(self, t_end_s):
        if t_end_s > self.t_last * (1 + 1e-12):
            raise OutOfRangeError(f"{self.name}: t_end_s = {t_end_s:g} s lies beyond the profile's last sample "
                                  f"({self.t_last:g} s); shorten t_end_s or extend the profile")
        return t_end_s

    def _xv(self, t):
        br = self._breaks
        if t <= br[0]:
            c = self._coef[0]
            return c[3], 0.0
        i = min(bisect.bisect_right(br, t) - 1, len(br) - 2)
        c0, c1, c2, c3 = self._coef[i]
        h = t - br[i]
        return ((c0 * h + c1) * h + c2) * h + c3, (3.0 * c0 * h + 2.0 * c1) * h + c2

    @property
    def suggested_dt_s(self):
        return min(1e-3, float(np.min(np.diff(self.time_s))))

    @property
    def breakpoints(self):
        return (self._breaks[0],)


# ------------------------------------------------------------------ constructors
def step_excitation(from_mm, to_mm, rise_time_s, t_start_s=0.01):
    """Non-ideal step of the mean displacement (package sign: positive compresses).

    Parameters
    ----------
    from_mm, to_mm : float
        Initial and final displacement in mm.
    rise_time_s : float
        Raised-cosine transition time in s (> 0; an ideal step has no finite rate).
    t_start_s : float
        Start of the transition in s.

    Returns
    -------
    StepExcitation

    Examples
    --------
    >>> e = step_excitation(0.0, 3.7, 0.02)
    >>> round(e.x(1.0) * 1e3, 6)
    3.7
    """
    where = "step_excitation"
    a = check("from_mm", from_mm, shape=(), where=where)
    b = check("to_mm", to_mm, shape=(), where=where)
    check("rise_time_s", rise_time_s, shape=(), positive=True, where=where)
    return StepExcitation(a * 1e-3, b * 1e-3, rise_time_s, t_start_s)


def sinusoid(amplitude_mm, f_hz, mean_mm=0.0, phase_rad=0.0):
    """Sinusoid ``mean + amplitude sin(2 pi f t + phase)`` with amplitude and mean in mm.

    Parameters
    ----------
    amplitude_mm : float
        Amplitude ``X`` in mm (>= 0).
    f_hz : float
        Frequency in Hz (> 0).
    mean_mm : float
        Mean displacement in mm (package sign: positive compresses the upper chamber).
    phase_rad : float
        Phase in rad.

    Returns
    -------
    SinusoidExcitation
        The excitation, amplitude and mean converted to m.
    """
    where = "sinusoid"
    a = check("amplitude_mm", amplitude_mm, shape=(), nonnegative=True, where=where)
    m = check("mean_mm", mean_mm, shape=(), where=where)
    return SinusoidExcitation(a * 1e-3, f_hz, m * 1e-3, phase_rad)


#: Names that moved out of this module (activemount.deprecation.MOVED_NAMES) resolve with a warning.
__getattr__ = moved_getattr(__name__)
