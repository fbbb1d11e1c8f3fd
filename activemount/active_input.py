"""Sinusoidal active input, actuator limits and the least-squares bound.

The actuators of the active mounts are driven at the excitation frequency with
a constant amplitude and phase at a time, ``x_A(t) = X_A e^{j(omega t + phi_A)}``,
``phi_A`` measured from the torque ``T(t) = T_0 e^{j omega t}``.  At each
frequency the transmitted forces are linear in the complex command amplitudes::

    F(omega) = H_T(omega) T_0 + H_u(omega) U

with ``H_T``, ``H_u`` the plant FRFs from the torque and from the actuator
commands.  The optimum minimises ``sum_k w_k |F_k|^2``: a complex weighted
least-squares problem, ``U* = -(H_u^H W H_u)^-1 H_u^H W H_T T_0`` (one actuator:
``u* = -(G_u^H W G_T) / (G_u^H W G_u) T_0``).

Actuator limits
---------------
Every limit of a sinusoidal input is a disc in the command plane.  The stroke
``|x_A| <= S`` (``x_A = (x_A / u) u``); the actuator's peak force
``|F_static| + |c_x x_A + c_p p| <= F_max`` (:meth:`~activemount.mounts.ActiveElement.actuator_force_coefficients`);
and cavitation: the absolute fluid pressure must stay above the vapour pressure,
``P_ATM + p_static - |p| >= P_VAPOUR_PA``, with ``p = a_p + b_p u`` the pressure
amplitude (gauge) and ``p_static`` the gauge pressure under the static
deflection.  Each is ``|a + b u| <= c``: a disc of centre ``-a / b`` and radius
``c / |b|``.

For one actuator the objective's level sets are circles about ``u*``, so the
constrained optimum is the Euclidean projection of ``u*`` onto the intersection
of the discs, found exactly among a few candidates (``u*``, its projection on
each disc, the pairwise intersections of the circles: the feasible candidate
nearest to ``u*``, :func:`project_onto_discs`).  For several actuators the
problem is a small second-order cone program (cvxpy).  Where the discs do not
intersect (for example the passive mount already cavitates at ``u = 0``) the
result says so in words.

``docs/theory.md`` (sections "Actuator limits and cavitation" and "How active
control is judged") gives the definitions.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .deprecation import deprecated_alias, renamed_keywords, warn_renamed
from .errors import ParameterError, ShapeError
from .mounts.elements import as_f_hz
from .mounts.nonlinear import P_ATM
from .results import Result, json_safe
from .system.geometry import force_output_names
from .validation import check

__all__ = [
    "P_VAPOUR_PA",
    "ActuatorLimits",
    "ActuatorCheck",
    "SinusoidalInputResult",
    "actuator_limits",
    "check_actuators",
    "least_squares_bound",
    "optimal_sinusoidal_input",
    "sinusoidal_response",
    "project_onto_discs",
    "force_outputs",
]

#: Vapour pressure of the mount fluid in Pa (absolute).  REPRESENTATIVE: water at
#: 20 degC (2.34 kPa); a glycol-water fill has a somewhat lower vapour pressure, so
#: this errs on the safe side.  Dissolved air comes out of solution above it, so
#: real mounts start to release gas earlier (``docs/theory.md#representative-values``).
P_VAPOUR_PA = 2.3e3

#: Relative tolerance of "on a limit": a point this close to a disc boundary counts as limited.
_ON_LIMIT_RTOL = 1e-7

_LIMIT_KEYS = ("stroke_m", "peak_force_n", "cavitation", "min_pressure_pa")
_PASSIVE_WORDS = dict(stroke="exceeds the stroke limit", pressure="cavitates", force="exceeds the peak force")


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
@dataclass(frozen=True)
class ActuatorLimits:
    """The limits of one actuator input (see the module docstring).

    Examples
    --------
    >>> import activemount as am
    >>> system = am.load_system(am.io.shipped_file("systems", "powertrain_1active_3passive.toml"))
    >>> lim = actuator_limits(system)[0]
    >>> lim.input, lim.stroke_m, lim.peak_force_n, lim.pressure_output
    ('engine_u', 0.001, 200.0, 'engine_p_1')
    >>> round(lim.pressure_amplitude_limit_pa / 1e3, 1)      # kPa of swing before cavitation
    97.1
    """

    input: str
    """Plant input of the actuator command (``<mount>_u``)."""
    element: str
    """Element carrying the actuator (``<mount>_<axis>``)."""
    stroke_m: float | None
    """Largest actuator displacement amplitude ``|x_A|`` in m; ``None`` for unlimited."""
    peak_force_n: float | None
    """Largest actuator force (static plus dynamic amplitude) in N; ``None`` for unlimited."""
    pressure_output: str | None
    """Plant output of the fluid pressure next to the actuator (``<mount>_p_1``), ``None`` if it has none."""
    min_pressure_pa: float | None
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
        """Pressure amplitude allowed before cavitation, ``P_ATM + static_pressure_pa - min_pressure_pa`` (Pa).

        ``None`` without a cavitation limit.
        """
        if self.min_pressure_pa is None or self.static_pressure_pa is None:
            return None
        return P_ATM + self.static_pressure_pa - self.min_pressure_pa

    @property
    def force_amplitude_limit_n(self):
        """Dynamic actuator force amplitude allowed, ``peak_force_n - |static_force_n|`` (N); ``None`` if unlimited."""
        if self.peak_force_n is None:
            return None
        return self.peak_force_n - abs(self.static_force_n)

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
        return {n: dict(stroke_m=None, peak_force_n=None, cavitation=False) for n in inputs}
    if not isinstance(limits, dict):
        raise ParameterError(f"parameter 'limits' = {limits!r:.80} violates the rule: must be 'device', None or a "
                             f"dict with keys {', '.join(_LIMIT_KEYS)} (or input names mapping to such dicts)")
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
        for key in ("stroke_m", "peak_force_n"):
            if key in o:
                o[key] = check(f"limits[{key!r}]", o[key], shape=(), positive=True, allow_none=True)
        if "cavitation" in o and not isinstance(o["cavitation"], bool):
            raise ParameterError(f"limits['cavitation'] = {o['cavitation']!r} violates the rule: must be true or false")
        if "min_pressure_pa" in o:
            o["min_pressure_pa"] = check("limits['min_pressure_pa']", o["min_pressure_pa"], shape=(),
                                         nonnegative=True, upper=P_ATM)
        out[n] = o
    return out


def _element_limits(element, input_name, element_name, stroke_output, pressure_output, x_static, override):
    """:class:`ActuatorLimits` of one active element under a static deflection ``x_static`` (m)."""
    stroke = override.get("stroke_m", element.stroke_limit_m)
    force = override.get("peak_force_n", element.peak_force_n)
    sig = element.pressure_signal
    static_p, static_f = None, 0.0
    if sig is not None:
        static_p = element.static_monitors(x_static)[sig]
        _, c_p0 = element.actuator_force_coefficients(0.0)
        static_f = float((c_p0[0] * static_p).real)
    cavitation = override.get("cavitation", True) and sig is not None
    return ActuatorLimits(
        input=input_name, element=element_name, stroke_m=stroke, peak_force_n=force,
        pressure_output=pressure_output if sig is not None else None,
        min_pressure_pa=override.get("min_pressure_pa", P_VAPOUR_PA) if cavitation else None,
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
        ``peak_force_n`` and the cavitation limit at :data:`P_VAPOUR_PA`.
        ``None``: no limit at all.  A dict overrides the device values for
        every input (keys ``stroke_m``, ``peak_force_n`` (``None`` removes the
        limit), ``cavitation`` (bool), ``min_pressure_pa`` (absolute, Pa)) or,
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
        pmin = np.array([[P_VAPOUR_PA if lim.min_pressure_pa is None else lim.min_pressure_pa]
                         for lim in self.limits])
        return self.min_absolute_pressure_pa - pmin

    @property
    def stroke_ok(self):
        """True where the stroke is within its limit (or unlimited)."""
        return ~(self.stroke_m > self._col("stroke_m") * (1 + 1e-9))

    @property
    def pressure_ok(self):
        """True where the fluid does not cavitate (or no cavitation limit is set)."""
        limited = np.array([[lim.min_pressure_pa is not None] for lim in self.limits])
        return ~(limited & (self.cavitation_margin_pa < -1e-9 * P_ATM))

    @property
    def force_ok(self):
        """True where the actuator force is within its peak (or unlimited)."""
        return ~(self.force_n > self._col("peak_force_n") * (1 + 1e-9))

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
                           f"{_fmt_len(lim.stroke_m)} limit {_where(f, a, b, k)}")
            for a, b in _runs(~self.pressure_ok[j]):
                k = a + int(np.argmin(self.min_absolute_pressure_pa[j, a:b + 1]))
                out.append(f"{lim.input}: {lim.pressure_name} cavitates: absolute pressure "
                           f"{_fmt_p(self.min_absolute_pressure_pa[j, k])}, below the "
                           f"{_fmt_p(lim.min_pressure_pa)} vapour pressure, {_where(f, a, b, k)}")
            for a, b in _runs(~self.force_ok[j]):
                k = a + int(np.argmax(self.force_n[j, a:b + 1]))
                out.append(f"{lim.input}: actuator force {self.force_n[j, k]:.4g} N exceeds the "
                           f"{lim.peak_force_n:.4g} N peak force {_where(f, a, b, k)}")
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
            cap = "unlimited" if lim.stroke_m is None else f"limit {_fmt_len(lim.stroke_m)}"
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
            cap = "unlimited" if lim.peak_force_n is None else f"peak {lim.peak_force_n:.4g} N"
            lines.append(f"    actuator force up to {self.force_n[j, k]:.4g} N at {f[k]:.4g} Hz ({cap})")
        v = self.violations
        lines += ["  violations:"] + [f"    {t}" for t in v] if v else ["  every limit holds"]
        return "\n".join(lines)

    @renamed_keywords(axes="ax")
    def plot(self, ax=None, title=None):
        """Stroke, lowest absolute pressure and actuator force against their limits."""
        from .plotting.sinusoidal import plot_actuator_check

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


# ----------------------------------------------------------------------------- discs
def _ratio_db(passive, active):
    """``10 log10(passive / active)`` with ``active`` floored at ``eps^2 passive`` (cancellation to round-off)."""
    passive = np.maximum(passive, 1e-300)
    return 10 * np.log10(passive / np.maximum(active, np.finfo(float).eps ** 2 * passive))


def _disc_projection(z, c, r):
    d = z - c
    n = abs(d)
    return z if n <= r else c + r * d / n


def project_onto_discs(point, centers, radii, rtol=1e-9):
    """Euclidean projection of a complex point onto the intersection of discs ``|z - c_i| <= r_i``.

    Exact: the projection onto an intersection of discs is the point itself,
    its projection onto one disc, or an intersection point of two circles; the
    feasible candidate nearest to ``point`` wins.

    Parameters
    ----------
    point : complex
    centers : sequence of complex
    radii : sequence of float
        Negative radii are empty discs.
    rtol : float
        Feasibility tolerance relative to each radius (and to the scale of the problem).

    Returns
    -------
    z : complex
        The projection; for an empty intersection, the candidate with the
        smallest largest violation ``max_i (|z - c_i| - r_i)``.
    active : ndarray of bool
        Discs whose boundary carries ``z``.
    feasible : bool
        False when the intersection is empty.

    Examples
    --------
    >>> z, active, ok = project_onto_discs(3.0 + 0j, [0j, 2 + 0j], [1.0, 2.0])
    >>> complex(round(z.real, 12), round(z.imag, 12)), active.tolist(), ok
    ((1+0j), [True, False], True)
    """
    p = complex(point)
    c = np.asarray(centers, dtype=complex).ravel()
    r = np.asarray(radii, dtype=float).ravel()
    if c.size != r.size:
        raise ShapeError(f"project_onto_discs: {c.size} centers for {r.size} radii")
    if c.size == 0:
        return p, np.zeros(0, bool), True
    scale = max(float(np.max(np.abs(r))), float(np.max(np.abs(c - p))), 1e-300)
    tol = rtol * np.maximum(np.abs(r), 1e-3 * scale)

    def violation(z):
        return np.abs(z - c) - r

    cands = [p] + [_disc_projection(p, ci, max(ri, 0.0)) for ci, ri in zip(c, r)]
    for i in range(c.size):
        for j in range(i + 1, c.size):
            cands += _circle_intersections(c[i], r[i], c[j], r[j])
    cands = np.array(cands, dtype=complex)
    V = np.abs(cands[:, None] - c[None, :]) - r[None, :]
    feasible = np.all(V <= tol[None, :], axis=1)
    if feasible.any():
        idx = np.flatnonzero(feasible)
        k = idx[np.argmin(np.abs(cands[idx] - p))]
        z, ok = cands[k], True
    else:
        k = int(np.argmin(np.max(V / np.maximum(np.abs(r), 1e-3 * scale)[None, :], axis=1)))
        z, ok = cands[k], False
    active = np.abs(violation(z)) <= np.maximum(tol, _ON_LIMIT_RTOL * np.abs(r))
    if ok and abs(z - p) <= 1e-12 * scale:
        active[:] = False  # the free optimum is feasible: nothing is binding
    return complex(z), active, bool(ok)


def _circle_intersections(c1, r1, c2, r2):
    """Intersection points of two circles (0, 1 or 2 complex points)."""
    if r1 < 0 or r2 < 0:
        return []
    d = abs(c2 - c1)
    if d == 0 or d > r1 + r2 or d < abs(r1 - r2):
        return []
    a = (r1**2 - r2**2 + d**2) / (2 * d)
    h = np.sqrt(max(r1**2 - a**2, 0.0))
    e = (c2 - c1) / d
    m = c1 + a * e
    return [m + 1j * h * e, m - 1j * h * e]


# ----------------------------------------------------------------------------- the optimum
def _constraints_at(k, limits, elements_coeffs, MA, MB):
    """Disc constraints ``|a + b U| <= c`` of every limit at frequency index ``k``.

    ``MA`` (2 n_in, n_f) and ``MB`` (2 n_in, n_in, n_f) hold the excitation and
    per-command parts of each input's ``x_A`` (row ``2 j``) and pressure (row ``2 j + 1``).
    Returns ``[(input index, kind, a, b, c)]``.
    """
    cons = []
    for j, lim in enumerate(limits):
        ax, bx = MA[2 * j, k], MB[2 * j, :, k]
        ap, bp = MA[2 * j + 1, k], MB[2 * j + 1, :, k]
        if lim.stroke_m is not None:
            cons.append((j, "stroke", ax, bx, lim.stroke_m))
        if lim.pressure_amplitude_limit_pa is not None:
            cons.append((j, "pressure", ap, bp, lim.pressure_amplitude_limit_pa))
        if lim.peak_force_n is not None:
            c_x, c_p = elements_coeffs[j][0][k], elements_coeffs[j][1][k]
            bpj = 0 * bp if np.isnan(ap) else bp
            apj = 0.0 if np.isnan(ap) else ap
            cons.append((j, "force", c_x * ax + c_p * apj, c_x * bx + c_p * bpj, lim.force_amplitude_limit_n))
    return cons


def _solve_one(r, H, w, cons, f_hz):
    """Minimise ``sum w |r + H U|^2`` over the discs at one frequency.

    Returns ``(U, active limit kinds per input, feasible, note)``.
    """
    nu = H.shape[1]
    sw = np.sqrt(w)
    A, b = sw[:, None] * H, sw * r
    U0 = np.linalg.lstsq(A, -b, rcond=None)[0]
    active = [[] for _ in range(nu)]
    if not cons:
        return U0, active, True, None
    ok0 = all(abs(a + bb @ U0) <= c * (1 + 1e-12) for _, _, a, bb, c in cons)
    if ok0:
        return U0, active, True, None
    if nu == 1:
        const = [(j, kind, a, c) for j, kind, a, bb, c in cons if abs(bb[0]) == 0]
        discs = [(j, kind, -a / bb[0], c / abs(bb[0])) for j, kind, a, bb, c in cons if abs(bb[0]) > 0]
        bad_const = [kind for _, kind, a, c in const if abs(a) > c]
        z, act, ok = project_onto_discs(U0[0], [d[2] for d in discs], [d[3] for d in discs])
        ok = ok and not bad_const
        if not ok:
            # Empty intersection: keep the actuator within its stroke (a mechanical stop) and report the rest.
            stroke = [d for d in discs if d[1] == "stroke"]
            if stroke:
                z = project_onto_discs(U0[0], [d[2] for d in stroke], [d[3] for d in stroke])[0]
            act = [abs(abs(z - d[2]) - d[3]) <= 1e-7 * max(d[3], 1e-300) for d in discs]
        for flag, d in zip(act, discs):
            if flag:
                active[0].append(d[1])
        U = np.array([z])
    else:
        U, act_flags, ok = _socp(A, b, cons, U0)
        for flag, (j, kind, *_rest) in zip(act_flags, cons):
            if flag:
                active[j].append(kind)
    note = None
    if not ok:
        at0 = sorted({kind for _, kind, a, _bb, c in cons if abs(a) > c * (1 + 1e-9)})
        note = f"no actuator input satisfies every limit at {f_hz:.4g} Hz"
        if at0:
            note += f": the passive mount (u = 0) already {' and '.join(_PASSIVE_WORDS[k] for k in at0)}"
        note += "; the stroke-limited input is reported and its violations are listed in the check"
    return U, active, ok, note


def _realify(a, bb):
    """``a + bb U`` (complex) as the real 2-vector ``r + M [Re U; Im U]``."""
    M = np.array([np.concatenate([bb.real, -bb.imag]), np.concatenate([bb.imag, bb.real])])
    return np.array([a.real, a.imag]), M


def _socp_solve(A, b, cons, scale):
    """``min |A U + b|^2`` s.t. ``|a_i + b_i U| <= c_i``: the optimum (or ``None`` if infeasible), in real form."""
    import cvxpy as cp

    nu = A.shape[1]
    z = cp.Variable(2 * nu)
    Ar = np.block([[A.real, -A.imag], [A.imag, A.real]]) * scale
    br = np.concatenate([b.real, b.imag])
    # Each constraint and the objective in their own scale: disc radii of 1e-4 m next to forces of 1e2 N
    # otherwise cost the interior-point solver its accuracy.
    nb = max(float(np.linalg.norm(br)), 1e-300)
    cons_cp = []
    for _, _, a, bb, c in cons:
        if c <= 0:
            return None
        r, M = _realify(a, bb * scale)
        cons_cp.append(cp.norm(r / c + (M / c) @ z) <= 1.0)
    prob = cp.Problem(cp.Minimize(cp.sum_squares((Ar / nb) @ z + br / nb)), cons_cp)
    try:
        prob.solve(solver="CLARABEL")
    except cp.error.SolverError:
        return None
    if prob.status not in ("optimal", "optimal_inaccurate") or z.value is None:
        return None
    v = np.asarray(z.value)
    return (v[:nu] + 1j * v[nu:]) * scale


def _socp(A, b, cons, U0):
    """Several actuators: ``min |A U + b|^2`` s.t. ``|a_i + b_i U| <= c_i`` as a second-order cone program (cvxpy).

    Returns ``(U, on-limit flags per constraint, feasible)``; for an empty
    intersection, the optimum within the stroke discs only.
    """
    scale = max(float(np.max(np.abs(U0))), 1e-9)
    U = _socp_solve(A, b, cons, scale)
    ok = U is not None
    if not ok:
        # Empty intersection: keep every actuator within its stroke (always feasible: x_A = 0 at U = 0).
        stroke = [cn for cn in cons if cn[1] == "stroke"]
        U = _socp_solve(A, b, stroke, scale) if stroke else None
        if U is None:
            U = np.zeros(A.shape[1], complex)
    act = [abs(a + bb @ U) >= c * (1 - 1e-5) for _, _, a, bb, c in cons]
    return U, act, ok


def _optimise(f, HT, Hu, weights, MA, MB, limits, elements):
    """The constrained optimum at every frequency: ``(U (nu, nf), active (nu, nf) str, feasible (nf,), notes)``."""
    nu = Hu.shape[1]
    coeffs = [el.actuator_force_coefficients(f) for el in elements]
    U = np.zeros((nu, f.size), complex)
    active = np.full((nu, f.size), "", dtype=object)
    feasible = np.ones(f.size, bool)
    notes = []
    for k in range(f.size):
        cons = _constraints_at(k, limits, coeffs, MA, MB)
        U[:, k], act, feasible[k], note = _solve_one(HT[:, k], Hu[:, :, k], weights, cons, f[k])
        for j in range(nu):
            active[j, k] = "+".join(act[j])
        if note:
            notes.append(note)
    return U, active.astype(str), feasible, notes


@dataclass(frozen=True)
class SinusoidalInputResult(Result):
    """Transmitted forces with and without a sinusoidal actuator input, per frequency.

    The one result of the sinusoidal optimum, the least-squares bound and a
    user-given sinusoidal input, for the 6-DOF system (excitation: the torque
    ``T`` in N m) and for the single-DOF system (force ``F`` in N or base
    displacement ``x_b`` in m).  Per-input arrays are ``(n_inputs, n_freq)``,
    force arrays ``(n_outputs, n_freq)``, python-control's ``(signal, frequency)``
    order.
    """

    f_hz: np.ndarray
    """Frequencies, Hz."""
    inputs: list
    """Actuator input names (``<mount>_u``; ``u`` for the SDOF system)."""
    outputs: list
    """Force outputs of the objective (N)."""
    weights: np.ndarray
    """Objective weight of each output."""
    command: np.ndarray
    """Complex command amplitude ``u`` (m) of each input, ``(n_inputs, n_freq)``."""
    x_A: np.ndarray
    """Complex actuator displacement amplitude (m), ``(n_inputs, n_freq)``, phase relative to the excitation."""
    forces_passive: np.ndarray
    """Complex forces without input (N), ``(n_outputs, n_freq)``."""
    forces_active: np.ndarray
    """Complex forces with the input (N), ``(n_outputs, n_freq)``."""
    excitation: str
    """Excitation signal: ``"T"`` (torque), ``"F"`` (force on the SDOF mass) or ``"x_b"`` (base displacement)."""
    excitation_unit: str
    """Unit of :attr:`amplitude`: ``"N m"``, ``"N"`` or ``"m"``."""
    amplitude: float
    """Excitation amplitude in :attr:`excitation_unit`, phase 0 (or one per frequency, e.g. an engine order's)."""
    active_limit: np.ndarray
    """Limits binding at the optimum, ``(n_inputs, n_freq)`` strings: ``""``, ``"stroke"``, ``"pressure"``,
    ``"force"`` or several joined by ``"+"``."""
    feasible: np.ndarray
    """False at frequencies where no input satisfies every limit (see :attr:`notes`)."""
    notes: tuple = ()
    """Words on infeasible frequencies."""
    limits: tuple | None = None
    """The :class:`ActuatorLimits` the optimum honoured; ``None`` for a user-given input."""
    check: ActuatorCheck | None = None
    """Stroke, pressure and force of the input against the device limits (:func:`check_actuators`)."""

    frequency_hz = deprecated_alias("frequency_hz", "f_hz", "SinusoidalInputResult")

    # ------------------------------------------------------------ derived
    @property
    def torque_nm(self):
        """Torque amplitude ``T_0`` (N m) for the 6-DOF system; ``None`` for another excitation."""
        return self.amplitude if self.excitation == "T" else None

    torque = deprecated_alias("torque", "torque_nm", "SinusoidalInputResult")

    @property
    def X_A(self):
        """Actuator displacement amplitude ``|x_A|`` (m), ``(n_inputs, n_freq)``."""
        return np.abs(self.x_A)

    @property
    def phi_A(self):
        """Phase of ``x_A`` relative to the excitation (rad), ``(n_inputs, n_freq)``."""
        return np.angle(self.x_A)

    @property
    def X_A_complex(self):
        """Complex actuator displacement ``X_A e^{j phi_A}`` (m): :attr:`x_A`."""
        return self.x_A

    @property
    def U(self):
        """Command amplitude ``|u|`` (m)."""
        return np.abs(self.command)

    @property
    def phi_U(self):
        """Phase of the command relative to the excitation (rad)."""
        return np.angle(self.command)

    @property
    def stroke_limited(self):
        """True where the stroke limit binds, ``(n_inputs, n_freq)``."""
        return np.char.find(self.active_limit.astype(str), "stroke") >= 0

    @property
    def limited(self):
        """True where any limit binds, ``(n_inputs, n_freq)``."""
        return self.active_limit != ""

    @property
    def stroke_limit_m(self):
        """Stroke limit (m) of the first input in the optimum, ``None`` if unlimited."""
        return None if not self.limits else self.limits[0].stroke_m

    @property
    def F_T_passive(self):
        """Deprecated (the SDOF name): ``forces_passive[0]``."""
        warn_renamed("F_T_passive", "forces_passive", "SinusoidalInputResult", "attribute")
        return self.forces_passive[0]

    @property
    def F_T(self):
        """Deprecated (the SDOF name): ``forces_active[0]``."""
        warn_renamed("F_T", "forces_active", "SinusoidalInputResult", "attribute")
        return self.forces_active[0]

    @property
    def cost_passive(self):
        """Weighted sum of squared force amplitudes without input, per frequency (N^2)."""
        return self.weights @ np.abs(self.forces_passive) ** 2

    @property
    def cost_active(self):
        """Weighted sum of squared force amplitudes with the input, per frequency (N^2)."""
        return self.weights @ np.abs(self.forces_active) ** 2

    @property
    def reduction_db(self):
        """``10 log10(cost_passive / cost_active)`` per frequency (dB; positive = less force).

        A force cancelled to round-off reads 313 dB (the active cost is floored at
        ``eps^2`` times the passive one), never infinity.
        """
        return _ratio_db(self.cost_passive, self.cost_active)

    @property
    def reduction_db_band(self):
        """Band reduction: the ratio of the costs summed over the frequency grid (dB)."""
        return float(_ratio_db(self.cost_passive.sum(), self.cost_active.sum()))

    # ------------------------------------------------------------ protocol
    def to_dict(self):
        """JSON data: axis, excitation, inputs and forces (amplitudes; the command complex), limits, check."""
        return json_safe(dict(
            f_hz=self.f_hz, excitation=self.excitation, excitation_unit=self.excitation_unit,
            amplitude=self.amplitude, torque_nm=self.torque_nm, inputs=list(self.inputs), outputs=list(self.outputs),
            weights=self.weights,
            command_m=self.command, X_A_m=self.X_A, phi_A_rad=self.phi_A,
            forces_passive_n=np.abs(self.forces_passive), forces_active_n=np.abs(self.forces_active),
            reduction_db=self.reduction_db, reduction_db_band=self.reduction_db_band,
            active_limit=self.active_limit.tolist(), feasible=self.feasible, notes=list(self.notes),
            limits=None if self.limits is None else [lim.to_dict() for lim in self.limits],
            check=None if self.check is None else self.check.to_dict(),
        ))

    def _display_facts(self):
        """Frequencies (Hz), the excitation, the band's reduction (dB) and whether the limits hold."""
        f = self.f_hz
        facts = [("frequencies", f"{f.size}, {f.min():.4g}-{f.max():.4g} Hz"),
                 ("excitation", f"{self.excitation} = {_fmt_amplitude(self.amplitude)} {self.excitation_unit}"),
                 ("reduction", f"{self.reduction_db_band:.4g} dB")]
        if self.check is not None:
            facts.append((None, "within the device limits" if np.all(self.check.ok) else "a device limit is exceeded"))
        return facts

    def summary(self):
        """Band reduction, largest stroke, where limits bind, infeasible frequencies and limit violations."""
        f = self.f_hz
        lines = [f"sinusoidal input, {f.size} frequencies {f.min():.4g}-{f.max():.4g} Hz, excitation "
                 f"{self.excitation} = {_fmt_amplitude(self.amplitude)} {self.excitation_unit}; outputs "
                 f"{', '.join(self.outputs)}",
                 f"  reduction over the band {self.reduction_db_band:.2f} dB (per frequency "
                 f"{np.min(self.reduction_db):.2f} to {np.max(self.reduction_db):.2f} dB)"]
        for j, name in enumerate(self.inputs):
            k = int(np.argmax(self.X_A[j]))
            lines.append(f"  {name}: largest stroke {_fmt_len(self.X_A[j, k])} at {f[k]:.4g} Hz")
            kinds = sorted({kd for a in self.active_limit[j] if a for kd in a.split("+")})
            for kind in kinds:
                n = int(sum(kind in a.split("+") for a in self.active_limit[j]))
                lines.append(f"    {kind} limit binds at {n} of {f.size} frequencies")
        if self.limits is None:
            lines.append("  user-given input (no limit imposed)")
        elif all(lim.stroke_m is None and lim.peak_force_n is None and lim.min_pressure_pa is None
                 for lim in self.limits):
            lines.append("  unconstrained optimum (limits=None)")
        lines += [f"  {n}" for n in self.notes]
        if self.check is not None:
            v = self.check.violations
            lines += (["  device limits violated:"] + [f"    {t}" for t in v]) if v else ["  within the device limits"]
        return "\n".join(lines)

    @renamed_keywords(axes="ax")
    def plot(self, ax=None, title=None, label=None, xscale="linear"):
        """Forces with and without the input, actuator amplitude against its limit, and phase.

        See :func:`activemount.plotting.sinusoidal.plot_sinusoidal_input`.
        """
        from .plotting.sinusoidal import plot_sinusoidal_input

        return plot_sinusoidal_input(self, ax=ax, title=title, label=label, xscale=xscale)


# ----------------------------------------------------------------------------- 6-DOF entry points
def _setup(system, f_hz, torque_nm):
    """Checked frequencies (Hz, > 0), torque amplitude (N m, > 0) and the system's active inputs."""
    if not hasattr(system, "active_inputs") or not hasattr(system, "plant"):
        raise ParameterError(f"parameter 'system' = {system!r:.60} violates the rule: must be a MountingSystem")
    f = as_f_hz(f_hz)
    check("f_hz", f, positive=True)
    T0 = check("torque_nm", torque_nm, positive=True)
    if np.ndim(T0) and np.shape(T0) != f.shape:
        raise ShapeError(f"parameter 'torque_nm' of shape {np.shape(T0)} violates the rule: must be a number or one "
                         f"amplitude per frequency ({f.size})")
    active = system.active_inputs
    if not active:
        raise ParameterError(f"system {system.name!r} has no active mount: no actuator input to optimise")
    return f, T0, active


def _objective(system, objective):
    if objective is None:
        names = force_outputs(system)
        return names, np.ones(len(names))
    if isinstance(objective, dict):
        names = list(objective)
        weights = np.array([check(f"objective[{n!r}]", objective[n], nonnegative=True) for n in names])
    else:
        names = [objective] if isinstance(objective, str) else list(objective)
        weights = np.ones(len(names))
    known = system.output_names()
    for n in names:
        if n not in known:
            raise ParameterError(f"objective: unknown output {n!r}; transmitted forces are "
                                 f"{', '.join(force_outputs(system))}")
    if not names or not np.any(weights > 0):
        raise ParameterError("objective: at least one weight must be positive")
    return names, weights


def _with_stroke(limits, stroke_limit_m, n_active):
    """``limits`` with the stroke limit replaced by ``stroke_limit_m`` (scalar or one per input)."""
    if stroke_limit_m is None:
        return limits
    lim = np.atleast_1d(check("stroke_limit_m", stroke_limit_m, positive=True))
    if lim.size == 1:
        lim = np.repeat(lim, n_active)
    if lim.size != n_active:
        raise ParameterError(f"stroke_limit_m: {lim.size} values for {n_active} active inputs")
    return tuple(dataclasses.replace(L, stroke_m=float(s)) for L, s in zip(limits, lim, strict=True))


def _plant_parts(system, f, names, limits, T0):
    """Objective FRFs ``HT (ny, nf)``, ``Hu (ny, nu, nf)`` and the monitor parts ``MA``, ``MB`` (torque scaled)."""
    mon = []
    for lim in limits:
        mon += [lim.stroke_output, lim.pressure_output or lim.stroke_output]
    frd = system.frf(f, outputs=list(names) + mon, inputs=system.input_names, method="direct")
    H = np.asarray(frd.frdata)
    ny = len(names)
    HT, Hu = H[:ny, 0, :] * T0, H[:ny, 1:, :]
    MA, MB = H[ny:, 0, :] * T0, H[ny:, 1:, :].copy()
    for j, lim in enumerate(limits):
        if lim.pressure_output is None:
            MA[2 * j + 1] = np.nan
            MB[2 * j + 1] = 0.0
    return HT, Hu, MA, MB


def _system_result(system, f, names, weights, T0, U, parts, limits, check_limits, active, feasible, notes):
    HT, Hu, MA, MB = parts
    elements = [system.elements[e] for _, e in system.active_inputs]
    mon = MA + np.einsum("myf,yf->mf", MB, U)
    x_A, p = mon[0::2], mon[1::2]
    chk = _build_check(f, check_limits, elements, x_A, p)
    return SinusoidalInputResult(
        f_hz=f, inputs=[n for n, _ in system.active_inputs], outputs=list(names), weights=weights, command=U,
        x_A=x_A, forces_passive=HT, forces_active=HT + np.einsum("yuf,uf->yf", Hu, U), excitation="T",
        excitation_unit="N m", amplitude=T0, active_limit=active, feasible=feasible, notes=tuple(notes),
        limits=limits, check=chk,
    )


@renamed_keywords(torque="torque_nm")
def optimal_sinusoidal_input(system, f_hz, objective=None, torque_nm=1.0, stroke_limit_m=None, *,
                             limits="device", static_torque_nm=0.0):
    """Actuator amplitude and phase that minimise the transmitted forces within the actuator limits.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount.
    f_hz : array_like
        Frequencies (Hz, > 0).
    objective : None, list of str or dict
        Force outputs to minimise: ``None`` weights every transmitted force
        equally; a list weights the named outputs equally; a dict maps output
        names to non-negative weights.
    torque_nm : float
        Torque amplitude ``T_0`` (N m); ``torque`` is its deprecated name.
    stroke_limit_m : float or sequence, optional
        Shorthand that replaces the stroke limit of ``limits`` (m, per input or one for all).
    limits : "device", None or dict
        The limits honoured (:func:`actuator_limits`): by default every
        actuator's stroke and peak force and the cavitation limit; ``None``
        for the unconstrained least-squares optimum.
    static_torque_nm : float
        Static torque (N m) for the static fluid pressure.

    Returns
    -------
    SinusoidalInputResult
        With :attr:`~SinusoidalInputResult.active_limit` (which limit binds
        where) and :attr:`~SinusoidalInputResult.check` (stroke, pressure and
        force against the device limits; an unconstrained optimum is checked
        against the device limits too, and its violations are listed).

    Examples
    --------
    >>> import activemount as am
    >>> system = am.load_system(am.io.shipped_file("systems", "powertrain_1active_3passive.toml"))
    >>> res = optimal_sinusoidal_input(system, np.linspace(5, 50, 46), torque_nm=100.0)
    >>> res.X_A.shape, res.forces_active.shape           # (input, frequency), (output, frequency)
    ((1, 46), (12, 46))
    >>> bool(res.X_A.max() <= 1e-3 * (1 + 1e-9)), bool(res.check.ok.all())
    (True, True)
    """
    f, T0, active = _setup(system, f_hz, torque_nm)
    names, weights = _objective(system, objective)
    lims = _with_stroke(actuator_limits(system, limits, static_torque_nm=static_torque_nm), stroke_limit_m,
                        len(active))
    device = lims if limits is not None else _with_stroke(
        actuator_limits(system, "device", static_torque_nm=static_torque_nm), stroke_limit_m, len(active))
    HT, Hu, MA, MB = _plant_parts(system, f, names, lims, T0)
    elements = [system.elements[e] for _, e in active]
    U, act, feasible, notes = _optimise(f, HT, Hu, weights, MA, MB, lims, elements)
    return _system_result(system, f, names, weights, T0, U, (HT, Hu, MA, MB), lims, device, act, feasible, notes)


def least_squares_bound(system, f_hz, *, outputs=None, torque_nm=100.0, limits="device", static_torque_nm=0.0):
    """The per-frequency least-squares bound of the transmitted forces within the actuator limits.

    The same computation as :func:`optimal_sinusoidal_input` (the judging
    definition of ``docs/theory.md#judging``): at each frequency the input that
    minimises the sum of ``|F|^2`` over ``outputs`` for the torque amplitude
    ``torque_nm``, radially projected (one actuator) or cone-constrained
    (several) onto the limits.

    Parameters
    ----------
    system : MountingSystem
    f_hz : array_like
        Frequencies, Hz (> 0).
    outputs : list of str or dict, optional
        Force outputs (or output -> weight); default every transmitted force.
    torque_nm : float or array_like
        Torque amplitude (N m), or one per frequency (an engine order's amplitude at each speed).
    limits : "device", None or dict
        See :func:`actuator_limits`.
    static_torque_nm : float
        Static torque (N m) for the static fluid pressure.

    Returns
    -------
    SinusoidalInputResult
        ``command`` (complex u), ``forces_active`` (residual forces),
        ``reduction_db`` per frequency, ``reduction_db_band``,
        ``active_limit``, ``check``.
    """
    return optimal_sinusoidal_input(system, f_hz, objective=outputs, torque_nm=torque_nm, limits=limits,
                                    static_torque_nm=static_torque_nm)


def _broadcast(name, value, shape):
    try:
        return np.broadcast_to(value, shape)
    except ValueError:
        raise ShapeError(f"parameter {name!r} of shape {np.shape(value)} violates the rule: must broadcast to "
                         f"(n_active, n_freq) = {shape}") from None


@renamed_keywords(torque="torque_nm")
def sinusoidal_response(system, f_hz, X_A, phi_A, outputs=None, torque_nm=1.0, *, static_torque_nm=0.0):
    """Transmitted forces for a user-chosen sinusoidal actuator input, checked against the device limits.

    Parameters
    ----------
    X_A, phi_A : float or array_like, broadcastable to (n_active, n_freq)
        Actuator displacement amplitude (m) and phase relative to the torque (rad).
    outputs : list of str, optional
        Outputs (default: every transmitted force).
    torque_nm : float
        Torque amplitude ``T_0`` (N m); ``torque`` is its deprecated name.
    static_torque_nm : float
        Static torque (N m) for the static fluid pressure.

    Returns
    -------
    SinusoidalInputResult
        With ``forces_active`` for the given input and ``check`` against the device limits.
    """
    f, T0, active = _setup(system, f_hz, torque_nm)
    names, weights = _objective(system, outputs)
    shape = (len(active), f.size)
    XA = _broadcast("X_A", check("X_A", X_A, nonnegative=True), shape)
    ph = _broadcast("phi_A", check("phi_A", phi_A), shape)
    device = actuator_limits(system, "device", static_torque_nm=static_torque_nm)
    # x_A / u of each actuator: the per-command x_A response (zero from the torque).
    parts = _plant_parts(system, f, names, device, T0)
    gains = np.array([parts[3][2 * j, j] for j in range(len(active))])
    U = XA * np.exp(1j * ph) / gains
    none = np.full(shape, "", dtype=str)
    res = _system_result(system, f, names, weights, T0, U, parts, device, device, none, np.ones(f.size, bool), ())
    return dataclasses.replace(res, limits=None)
