"""Actuator limits and the check of a harmonic response against them.

Every limit of a sinusoidal actuator input is a disc in the complex command
plane: the stroke ``|x_A| <= S`` (``x_A = (x_A / u) u``); the actuator's peak
force ``|F_static| + |c_x x_A + c_p p| <= F_max``
(:meth:`~activemount.mounts.ActiveElement.actuator_force_coefficients`); and
cavitation, the absolute fluid pressure staying above the vapour pressure,
``P_ATM + p_static - |p| >= P_VAPOUR_PA``, with ``p = a_p + b_p u`` the pressure
amplitude (gauge) and ``p_static`` the gauge pressure under the static
deflection.  Each is ``|a + b u| <= c``: a disc of centre ``-a / b`` and radius
``c / |b|``.  :func:`actuator_limits` collects them from a system's devices (or
from overrides), :func:`check_actuators` checks any harmonic response against
them and says in words where a limit is exceeded.

``docs/theory.md`` ("Actuator limits and cavitation") gives the definitions.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..deprecation import renamed_fields, renamed_keywords, take_renamed
from ..errors import ParameterError, ShapeError
from ..mounts.elements import as_f_hz
from ..mounts.nonlinear import P_ATM
from ..results import Result, json_safe
from ..system.geometry import force_output_names
from ..validation import check

__all__ = [
    "P_VAPOUR_PA",
    "ActuatorLimits",
    "ActuatorCheck",
    "actuator_limits",
    "check_actuators",
    "force_outputs",
]

#: Vapour pressure of the mount fluid in Pa (absolute).  REPRESENTATIVE: water at
#: 20 degC (2.34 kPa); a glycol-water fill has a somewhat lower vapour pressure, so
#: this errs on the safe side.  Dissolved air comes out of solution above it, so
#: real mounts start to release gas earlier (``docs/theory.md#representative-values``).
P_VAPOUR_PA = 2.3e3


#: Relative tolerance of "on a limit": a point this close to a disc boundary counts as limited.
_ON_LIMIT_RTOL = 1e-7


_LIMIT_KEYS = ("stroke_limit_m", "force_limit_n", "cavitation", "min_pressure_limit_pa")
#: Deprecated keys of a ``limits`` dict -> the current ones (a limit is named ``*_limit_*``).
_RENAMED_LIMIT_KEYS = dict(stroke_m="stroke_limit_m", peak_force_n="force_limit_n",
                           min_pressure_pa="min_pressure_limit_pa")


def force_outputs(system):
    """Names of every transmitted-force output of a system's plant.

    Parameters
    ----------
    system : MountingSystem

    Returns
    -------
    list of str
        ``<mount>_F<p|q|r>`` for every mount, in mount order.
    """
    return force_output_names(m.name for m in system.mounts)


# ----------------------------------------------------------------------------- limits
@renamed_fields(**_RENAMED_LIMIT_KEYS)
@dataclass(frozen=True)
class ActuatorLimits:
    """The limits of one actuator input (see the module docstring).

    Examples
    --------
    >>> import activemount as am
    >>> system = am.load_system(am.io.shipped_file("systems", "powertrain_1active_3passive.toml"))
    >>> lim = actuator_limits(system)[0]
    >>> lim.input, lim.stroke_limit_m, lim.force_limit_n, lim.pressure_output
    ('engine_u', 0.001, 200.0, 'engine_p_1')
    >>> round(lim.pressure_amplitude_limit_pa / 1e3, 1)      # kPa of swing before cavitation
    97.1
    """

    input: str
    """Plant input of the actuator command (``<mount>_u``)."""
    element: str
    """Element carrying the actuator (``<mount>_<axis>``)."""
    stroke_limit_m: float | None
    """Largest actuator displacement amplitude ``|x_A|`` in m; ``None`` for unlimited."""
    force_limit_n: float | None
    """Largest actuator force (static plus dynamic amplitude) in N; ``None`` for unlimited."""
    pressure_output: str | None
    """Plant output of the fluid pressure next to the actuator (``<mount>_p_1``), ``None`` if it has none."""
    min_pressure_limit_pa: float | None
    """Lowest allowed absolute fluid pressure in Pa (the vapour pressure); ``None``: no cavitation limit."""
    static_pressure_pa: float | None
    """Gauge fluid pressure under the static deflection, Pa (``None`` without a pressure)."""
    stroke_output: str = ""
    """Plant output of the actuator displacement (``<mount>_x_A``)."""
    static_force_n: float = 0.0
    """Actuator force under the static deflection, N (the pressure on the piston at rest)."""
    pressure_name: str = "fluid"
    """What the pressure is called in messages (``"upper chamber"``)."""

    @property
    def pressure_amplitude_limit_pa(self):
        """Pressure amplitude allowed before cavitation, ``P_ATM + static_pressure_pa - min_pressure_limit_pa`` (Pa).

        ``None`` without a cavitation limit.
        """
        if self.min_pressure_limit_pa is None or self.static_pressure_pa is None:
            return None
        return P_ATM + self.static_pressure_pa - self.min_pressure_limit_pa

    @property
    def force_amplitude_limit_n(self):
        """Dynamic actuator force amplitude allowed, ``force_limit_n - |static_force_n|`` (N); ``None`` if unlimited."""
        if self.force_limit_n is None:
            return None
        return self.force_limit_n - abs(self.static_force_n)

    def to_dict(self):
        """JSON data, with the derived amplitude limits."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d["pressure_amplitude_limit_pa"] = self.pressure_amplitude_limit_pa
        d["force_amplitude_limit_n"] = self.force_amplitude_limit_n
        return json_safe(d)


def _limit_overrides(limits, inputs):
    """Per-input overrides of the device limits from ``limits`` ("device", None or a dict)."""
    if isinstance(limits, str):
        if limits != "device":
            raise ParameterError(f"parameter 'limits' = {limits!r} violates the rule: must be 'device', None "
                                 "(unconstrained) or a dict of limits")
        return {n: {} for n in inputs}
    if limits is None:
        return {n: dict(stroke_limit_m=None, force_limit_n=None, cavitation=False) for n in inputs}
    if not isinstance(limits, dict):
        raise ParameterError(f"parameter 'limits' = {limits!r:.80} violates the rule: must be 'device', None or a "
                             f"dict with keys {', '.join(_LIMIT_KEYS)} (or input names mapping to such dicts)")
    limits = take_renamed(limits, _RENAMED_LIMIT_KEYS, "limits", "key", stacklevel=5)
    limits = {k: take_renamed(v, _RENAMED_LIMIT_KEYS, f"limits[{k!r}]", "key", stacklevel=5) if isinstance(v, dict)
              else v for k, v in limits.items()}
    common = {k: v for k, v in limits.items() if k in _LIMIT_KEYS}
    per = {}
    for k, v in limits.items():
        if k in _LIMIT_KEYS:
            continue
        if k not in inputs:
            raise ParameterError(f"limits: unknown key {k!r}; limits are {', '.join(_LIMIT_KEYS)}, actuator inputs "
                                 f"are {', '.join(inputs)}")
        if not isinstance(v, dict) or any(kk not in _LIMIT_KEYS for kk in v):
            raise ParameterError(f"limits[{k!r}] = {v!r:.80} violates the rule: must be a dict with keys "
                                 f"{', '.join(_LIMIT_KEYS)}")
        per[k] = v
    out = {}
    for n in inputs:
        o = {**common, **per.get(n, {})}
        for key in ("stroke_limit_m", "force_limit_n"):
            if key in o:
                o[key] = check(f"limits[{key!r}]", o[key], shape=(), positive=True, allow_none=True)
        if "cavitation" in o and not isinstance(o["cavitation"], bool):
            raise ParameterError(f"limits['cavitation'] = {o['cavitation']!r} violates the rule: must be true or false")
        if "min_pressure_limit_pa" in o:
            o["min_pressure_limit_pa"] = check("limits['min_pressure_limit_pa']", o["min_pressure_limit_pa"],
                                               shape=(), nonnegative=True, upper=P_ATM)
        out[n] = o
    return out


def _element_limits(element, input_name, element_name, stroke_output, pressure_output, x_static, override):
    """:class:`ActuatorLimits` of one active element under a static deflection ``x_static`` (m)."""
    stroke = override.get("stroke_limit_m", element.stroke_limit_m)
    force = override.get("force_limit_n", element.force_limit_n)
    sig = element.pressure_signal
    static_p, static_f = None, 0.0
    if sig is not None:
        static_p = element.static_monitors(x_static)[sig]
        _, c_p0 = element.actuator_force_coefficients(0.0)
        static_f = float((c_p0[0] * static_p).real)
    cavitation = override.get("cavitation", True) and sig is not None
    return ActuatorLimits(
        input=input_name, element=element_name, stroke_limit_m=stroke, force_limit_n=force,
        pressure_output=pressure_output if sig is not None else None,
        min_pressure_limit_pa=override.get("min_pressure_limit_pa", P_VAPOUR_PA) if cavitation else None,
        static_pressure_pa=static_p, stroke_output=stroke_output, static_force_n=static_f,
        pressure_name=element.pressure_name,
    )


def _monitor_outputs(system):
    """``{(element index, monitor signal): plant output name}`` of a mounting system."""
    return {(s.index, s.component): s.name for s in system.output_signals() if s.kind == "monitor"}


def actuator_limits(system, limits="device", *, static_torque_nm=0.0):
    """The limits of every actuator input of a mounting system.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount.
    limits : "device", None or dict
        ``"device"``: each actuator's own ``stroke_limit_m`` and
        ``force_limit_n`` and the cavitation limit at :data:`P_VAPOUR_PA`.
        ``None``: no limit at all.  A dict overrides the device values for
        every input (keys ``stroke_limit_m``, ``force_limit_n`` (``None`` removes
        the limit), ``cavitation`` (bool), ``min_pressure_limit_pa`` (absolute,
        Pa); the deprecated keys ``stroke_m``, ``peak_force_n`` and
        ``min_pressure_pa`` are deprecated) or,
        under an input's name, for that input only.
    static_torque_nm : float
        Static reaction torque about the crank axis (N m) added to the weight
        for the static deflection that sets the static fluid pressure.

    Returns
    -------
    tuple of ActuatorLimits
        One per actuator input, in the plant's input order.
    """
    active = system.active_inputs
    if not active:
        raise ParameterError(f"system {system.name!r} has no active mount: no actuator input")
    inputs = [n for n, _ in active]
    overrides = _limit_overrides(limits, inputs)
    _, d = system.static_deflection(torque_nm=check("static_torque_nm", static_torque_nm, shape=()))
    d = np.asarray(d).ravel()  # element order: mount by mount, axes p, q, r
    mon = _monitor_outputs(system)
    out = []
    for name, e in active:
        el = system.elements[e]
        out.append(_element_limits(el, name, system.element_names[e], mon[(e, "x_A")],
                                   mon.get((e, el.pressure_signal)), float(d[e]), overrides[name]))
    return tuple(out)


# ----------------------------------------------------------------------------- the check
def _runs(mask):
    """Contiguous ``True`` runs of a boolean array as ``(start, stop)`` index pairs."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate([[idx[0]], idx[breaks + 1]])
    stops = np.concatenate([idx[breaks], [idx[-1]]])
    return list(zip(starts, stops))


def _fmt_amplitude(a):
    a = np.asarray(a, dtype=float)
    return f"{float(a):g}" if a.ndim == 0 else f"{a.min():g}-{a.max():g}"


def _fmt_len(x_m):
    return f"{x_m * 1e3:.3g} mm"


def _fmt_p(p_pa):
    return f"{p_pa / 1e3:.3g} kPa" if abs(p_pa) < 1e6 else f"{p_pa / 1e6:.3g} MPa"


def _where(f, start, stop, worst):
    text = f"at {f[worst]:.4g} Hz"
    if stop > start:
        text += f" (over {f[start]:.4g}-{f[stop]:.4g} Hz)"
    return text


@dataclass(frozen=True)
class ActuatorCheck(Result):
    """Stroke, fluid pressure and actuator force of a harmonic response, against the limits.

    Arrays are ``(n_inputs, n_freq)``.  Built by :func:`check_actuators` and by
    every analysis that reports a stroke.
    """

    f_hz: np.ndarray
    """Frequencies, Hz."""
    limits: tuple
    """The :class:`ActuatorLimits` checked, one per input."""
    stroke_m: np.ndarray
    """Actuator displacement amplitude ``|x_A|``, m."""
    pressure_pa: np.ndarray
    """Fluid pressure amplitude ``|p|`` (gauge, dynamic part), Pa; NaN where the element has no pressure."""
    force_n: np.ndarray
    """Peak actuator force ``|F_static| + |F_A|``, N."""

    @property
    def inputs(self):
        """Actuator input names."""
        return [lim.input for lim in self.limits]

    def _col(self, attr):
        return np.array([[np.nan if getattr(lim, attr) is None else getattr(lim, attr)] for lim in self.limits])

    @property
    def min_absolute_pressure_pa(self):
        """Lowest absolute fluid pressure over a cycle, ``P_ATM + p_static - |p|`` (Pa); NaN without a pressure."""
        return P_ATM + self._col("static_pressure_pa") - self.pressure_pa

    @property
    def cavitation_margin_pa(self):
        """``min_absolute_pressure_pa`` minus the allowed minimum (:data:`P_VAPOUR_PA` unless overridden), Pa.

        Negative where the fluid cavitates.
        """
        pmin = np.array([[P_VAPOUR_PA if lim.min_pressure_limit_pa is None else lim.min_pressure_limit_pa]
                         for lim in self.limits])
        return self.min_absolute_pressure_pa - pmin

    @property
    def stroke_ok(self):
        """True where the stroke is within its limit (or unlimited)."""
        return ~(self.stroke_m > self._col("stroke_limit_m") * (1 + 1e-9))

    @property
    def pressure_ok(self):
        """True where the fluid does not cavitate (or no cavitation limit is set)."""
        limited = np.array([[lim.min_pressure_limit_pa is not None] for lim in self.limits])
        return ~(limited & (self.cavitation_margin_pa < -1e-9 * P_ATM))

    @property
    def force_ok(self):
        """True where the actuator force is within its peak (or unlimited)."""
        return ~(self.force_n > self._col("force_limit_n") * (1 + 1e-9))

    @property
    def ok(self):
        """True at frequencies where every limit of every input holds."""
        return np.all(self.stroke_ok & self.pressure_ok & self.force_ok, axis=0)

    @property
    def violations(self):
        """Every violated limit in words, one line per input, kind and contiguous frequency range."""
        f, out = self.f_hz, []
        for j, lim in enumerate(self.limits):
            for a, b in _runs(~self.stroke_ok[j]):
                k = a + int(np.argmax(self.stroke_m[j, a:b + 1]))
                out.append(f"{lim.input}: stroke {_fmt_len(self.stroke_m[j, k])} exceeds the "
                           f"{_fmt_len(lim.stroke_limit_m)} limit {_where(f, a, b, k)}")
            for a, b in _runs(~self.pressure_ok[j]):
                k = a + int(np.argmin(self.min_absolute_pressure_pa[j, a:b + 1]))
                out.append(f"{lim.input}: {lim.pressure_name} cavitates: absolute pressure "
                           f"{_fmt_p(self.min_absolute_pressure_pa[j, k])}, below the "
                           f"{_fmt_p(lim.min_pressure_limit_pa)} vapour pressure, {_where(f, a, b, k)}")
            for a, b in _runs(~self.force_ok[j]):
                k = a + int(np.argmax(self.force_n[j, a:b + 1]))
                out.append(f"{lim.input}: actuator force {self.force_n[j, k]:.4g} N exceeds the "
                           f"{lim.force_limit_n:.4g} N peak force {_where(f, a, b, k)}")
        return out

    def to_dict(self):
        """JSON data: limits, per-input arrays, violations."""
        return json_safe(dict(
            f_hz=self.f_hz, inputs=self.inputs, limits=[lim.to_dict() for lim in self.limits],
            stroke_m=self.stroke_m, pressure_pa=self.pressure_pa,
            min_absolute_pressure_pa=self.min_absolute_pressure_pa, cavitation_margin_pa=self.cavitation_margin_pa,
            force_n=self.force_n, ok=self.ok, violations=self.violations,
        ))

    def _display_facts(self):
        """The band (Hz), the largest stroke (mm) and whether every limit holds."""
        f = self.f_hz
        if f.size == 0:
            return [(None, "no frequency")]
        return [("f", f"{f.size}, {f.min():.4g}-{f.max():.4g} Hz"),
                ("largest stroke", f"{1e3 * np.max(self.stroke_m):.4g} mm"),
                (None, "every limit holds" if np.all(self.ok) else "a limit is exceeded")]

    def summary(self):
        """Largest stroke, pressure and force per input against the limits, and every violation."""
        if self.f_hz.size == 0:
            return "actuator check: no frequency"
        lines = [f"actuator check over {self.f_hz.min():.4g}-{self.f_hz.max():.4g} Hz ({self.f_hz.size} frequencies)"]
        f = self.f_hz
        for j, lim in enumerate(self.limits):
            k = int(np.argmax(self.stroke_m[j]))
            cap = "unlimited" if lim.stroke_limit_m is None else f"limit {_fmt_len(lim.stroke_limit_m)}"
            lines.append(f"  {lim.input} ({lim.element}): stroke up to {_fmt_len(self.stroke_m[j, k])} at "
                         f"{f[k]:.4g} Hz ({cap})")
            if lim.static_pressure_pa is not None:
                k = int(np.nanargmin(self.cavitation_margin_pa[j]))
                pmax = _fmt_p(np.nanmax(self.pressure_pa[j]))
                lines.append(f"    {lim.pressure_name}: pressure amplitude up to {pmax}, "
                             f"lowest absolute pressure {_fmt_p(self.min_absolute_pressure_pa[j, k])} at {f[k]:.4g} Hz "
                             f"(static {_fmt_p(lim.static_pressure_pa)} gauge; cavitation margin "
                             f"{_fmt_p(self.cavitation_margin_pa[j, k])})")
            k = int(np.argmax(self.force_n[j]))
            cap = "unlimited" if lim.force_limit_n is None else f"peak {lim.force_limit_n:.4g} N"
            lines.append(f"    actuator force up to {self.force_n[j, k]:.4g} N at {f[k]:.4g} Hz ({cap})")
        v = self.violations
        lines += ["  violations:"] + [f"    {t}" for t in v] if v else ["  every limit holds"]
        return "\n".join(lines)

    @renamed_keywords(axes="ax")
    def plot(self, ax=None, title=None):
        """Stroke, lowest absolute pressure and actuator force against their limits."""
        from ..plotting.sinusoidal import plot_actuator_check

        return plot_actuator_check(self, ax=ax, title=title)


def _build_check(f, limits, elements, x_A, p):
    """:class:`ActuatorCheck` from complex ``x_A`` and pressure amplitudes ``(n_inputs, n_freq)``."""
    x_A = np.asarray(x_A, complex).reshape(len(limits), f.size)
    p = np.asarray(p, complex).reshape(len(limits), f.size)
    force = np.empty((len(limits), f.size))
    for j, (lim, el) in enumerate(zip(limits, elements, strict=True)):
        c_x, c_p = el.actuator_force_coefficients(f)
        pj = np.where(np.isnan(p[j]), 0.0, p[j])
        force[j] = abs(lim.static_force_n) + np.abs(c_x * x_A[j] + c_p * pj)
    return ActuatorCheck(f_hz=f, limits=tuple(limits), stroke_m=np.abs(x_A), pressure_pa=np.abs(p), force_n=force)


def _response_rows(responses, names, nf):
    """Complex rows of ``responses`` (dict name -> array, or an FRD with one input) for ``names``."""
    if hasattr(responses, "frdata"):
        frd = responses
        if frd.ninputs != 1:
            raise ParameterError(f"responses: an FRD with {frd.ninputs} inputs; give one input (scaled by its "
                                 "amplitude) or a dict of complex amplitudes")
        responses = {n: np.asarray(frd.frdata)[i, 0, :] for i, n in enumerate(frd.output_labels)}
    if not isinstance(responses, dict):
        raise ParameterError(f"parameter 'responses' = {responses!r:.80} violates the rule: must be a dict "
                             "{output name: complex amplitudes per frequency} or a FrequencyResponseData")
    rows = []
    for n in names:
        if n is None:
            rows.append(np.full(nf, np.nan + 0j))
            continue
        if n not in responses:
            raise ParameterError(f"responses: missing {n!r}; the check needs every actuator's displacement and "
                                 f"fluid pressure (given: {', '.join(map(str, responses)) or 'none'})")
        r = np.asarray(responses[n], dtype=complex)
        if r.shape not in ((nf,), (1, nf)):
            raise ShapeError(f"responses[{n!r}] of shape {r.shape} violates the rule: must have one value per "
                             f"frequency ({nf})")
        rows.append(r.reshape(nf))
    return np.array(rows)


def check_actuators(system, f_hz, responses, *, limits="device", static_torque_nm=0.0):
    """Check a harmonic response's actuator stroke, fluid pressure and actuator force against the limits.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount.
    f_hz : array_like
        Frequencies (Hz) of the responses.
    responses : dict or control.FrequencyResponseData
        Complex amplitudes per frequency of every actuator displacement
        ``<mount>_x_A`` (m) and fluid pressure ``<mount>_p_1`` (Pa): what a
        closed loop or a sinusoidal input produces for the excitation's
        amplitude (e.g. ``H(j omega) T_0``).  An FRD must have one input.
    limits : "device", None or dict
        As for :func:`actuator_limits`.
    static_torque_nm : float
        Static torque for the static fluid pressure (N m).

    Returns
    -------
    ActuatorCheck

    Examples
    --------
    >>> import activemount as am
    >>> system = am.load_system(am.io.shipped_file("systems", "powertrain_1active_3passive.toml"))
    >>> chk = check_actuators(system, [7.0], {"engine_x_A": [1.7e-3], "engine_p_1": [-160e3]})
    >>> print("\\n".join(chk.violations))
    engine_u: stroke 1.7 mm exceeds the 1 mm limit at 7 Hz
    engine_u: upper chamber cavitates: absolute pressure -60.6 kPa, below the 2.3 kPa vapour pressure, at 7 Hz
    >>> round(float(chk.force_n[0, 0]))          # A_A (|p_static| + |p_1|), within the 200 N peak
    134
    """
    f = as_f_hz(f_hz)
    lims = actuator_limits(system, limits, static_torque_nm=static_torque_nm)
    elements = [system.elements[e] for _, e in system.active_inputs]
    x_A = _response_rows(responses, [lim.stroke_output for lim in lims], f.size)
    p = _response_rows(responses, [lim.pressure_output for lim in lims], f.size)
    return _build_check(f, lims, elements, x_A, p)


def _with_stroke(limits, stroke_limit_m, n_active):
    """``limits`` with the stroke limit replaced by ``stroke_limit_m`` (scalar or one per input)."""
    if stroke_limit_m is None:
        return limits
    lim = np.atleast_1d(check("stroke_limit_m", stroke_limit_m, positive=True))
    if lim.size == 1:
        lim = np.repeat(lim, n_active)
    if lim.size != n_active:
        raise ParameterError(f"stroke_limit_m: {lim.size} values for {n_active} active inputs")
    return tuple(dataclasses.replace(L, stroke_limit_m=float(s)) for L, s in zip(limits, lim, strict=True))
