"""Active control compared on one objective and one band: the bound, the sinusoidal optimum, the controllers.

Every line of a comparison is judged by the same definitions
(``docs/theory.md#judging``): the objective is one set of force outputs (the
sum of ``|F|^2`` over them), the band one band, the torque one amplitude.

:func:`compare_active_control` puts side by side, per frequency:

* the passive system;
* the least-squares bound within the actuator's limits
  (:func:`~activemount.active.optimum.least_squares_bound`: stroke, peak force
  and cavitation at every frequency of the band).  The sinusoidal optimum
  within the limits is this bound (the same computation), so it is one line;
  the unconstrained optimum is kept as a note with its violations in words;
* every controller: its closed loop with the physical plant
  (:meth:`DesignResult.evaluate <activemount.synthesis.DesignResult.evaluate>`),
  with the band reduction, the worst amplification over a wide band (0.5-500
  Hz), the actuator's peak stroke and the smallest cavitation margin over that
  wide band, and the violations in words.

:func:`compare_engine_orders` does the same against engine speed for each
order of an engine: passive, the bound within the limits, the converged
filtered-x LMS (harmonic, :func:`~activemount.active.feedforward.order_sweep`) with its
convergence in cycles (:func:`~activemount.active.feedforward.harmonic_convergence_cycles`),
and every controller's closed loop at the order frequency, each checked
against the actuator's limits.

One number hides the paths: a line that lowers the summed objective may move
force from one mount onto another.  Every line therefore also carries, per
force output of the objective (:attr:`ComparisonLine.per_output`, and
``per_output`` per order of :class:`EngineOrderComparison`), the change of
that path's band energy against passive and its worst amplification with the
frequency, and :func:`path_notes` says in words where a path gets worse while
the sum improves (``docs/theory.md``, "How active control is judged").  The
objective may weight single paths and the bound may cap them
(``caps_db``, :func:`~activemount.active.optimum.least_squares_bound`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..results import Result, json_safe
from ..synthesis.evaluation import BAND_POINTS as _EVALUATION_BAND_POINTS
from ..validation import check
from .limits import actuator_limits, check_actuators
from .optimum import least_squares_bound

__all__ = ["ComparisonLine", "ActiveControlComparison", "EngineOrderComparison", "compare_active_control",
           "compare_engine_orders", "AMPLIFICATION_BAND_HZ", "BAND_POINTS", "PLOT_POINTS", "TABLE_RPM",
           "PATH_WORSE_DB", "path_figures", "path_notes"]

#: Band (Hz) of the worst amplification and of the controllers' stroke and pressure check.
AMPLIFICATION_BAND_HZ = (0.5, 500.0)
#: Points of the uniform grid over the band (the band reduction's definition, the evaluation's own grid).
BAND_POINTS = _EVALUATION_BAND_POINTS
#: Points of the logarithmic grid of the force spectra over the wide band.
PLOT_POINTS = 600
#: Speeds (rpm) of the engine-order table (those inside the speed range are shown).
TABLE_RPM = (800.0, 1500.0, 3000.0, 4500.0, 6000.0)

#: A path gets worse where its force at one in-band frequency rises more than this above passive (dB), or where
#: its band energy rises at all: about the smallest change of level a listener notices (Zwicker and Fastl, 1990).
PATH_WORSE_DB = 1.0
#: A controller exceeds a cap of the bound when its in-band ratio to passive is above the cap by more than this
#: (dB): well above the grid and round-off, well below any change a listener notices.
PATH_CAP_TOL_DB = 0.01

_TINY = np.finfo(float).tiny


def _db(num, den):
    return 10 * np.log10(np.maximum(num, _TINY) / np.maximum(den, _TINY))


# ------------------------------------------------------------------ per path
def _worst(f, ratio_db):
    """Largest entry of ``ratio_db`` (finite ones) and its frequency, or ``(None, None)``."""
    ok = np.isfinite(ratio_db)
    if not ok.any():
        return None, None
    k = int(np.flatnonzero(ok)[np.argmax(ratio_db[ok])])
    return float(ratio_db[k]), float(f[k])


def path_figures(outputs, f_band_hz, passive_band, active_band, f_wide_hz=None, passive_wide=None,
                 active_wide=None):
    """Per force output: the change of its band energy and its worst amplification, in band and over a wide band.

    Parameters
    ----------
    outputs : list of str
        Force outputs (rows of the arrays).
    f_band_hz : ndarray
        Uniform grid of the band (Hz): the band energy is the sum over it (the line's ``reduction_db``
        convention).
    passive_band, active_band : ndarray (n_outputs, n_band), complex
        Forces (N) without and with the strategy on ``f_band_hz``.
    f_wide_hz : ndarray, optional
        A grid of the wide band (Hz); its points and the band's give the wide-band worst amplification.
    passive_wide, active_wide : ndarray (n_outputs, n_wide), complex, optional
        The forces on ``f_wide_hz``; without them the wide-band figures are ``None``.

    Returns
    -------
    dict
        Output -> ``change_db`` (``10 log10`` passive over active band energy; + = less force),
        ``worst_in_band_db``, ``worst_in_band_hz`` (largest ``20 log10 |F| / |F_passive|`` on the band grid),
        ``worst_db``, ``worst_hz`` (the same over the wide band, ``None`` without it).
    """
    Pb, Ab = np.abs(np.asarray(passive_band)) ** 2, np.abs(np.asarray(active_band)) ** 2
    ok = np.isfinite(Ab)
    out = {}
    rb = _db(Ab, Pb)
    rb[~ok] = np.nan
    if f_wide_hz is not None:
        fu = np.concatenate([np.asarray(f_wide_hz, float), np.asarray(f_band_hz, float)])
        rw = np.concatenate([_db(np.abs(np.asarray(active_wide)) ** 2, np.abs(np.asarray(passive_wide)) ** 2), rb],
                            axis=1)
    for i, name in enumerate(outputs):
        wb, wbf = _worst(f_band_hz, rb[i])
        ww, wwf = _worst(fu, rw[i]) if f_wide_hz is not None else (None, None)
        change = float(_db(Pb[i, ok[i]].sum(), Ab[i, ok[i]].sum())) if ok[i].any() else None
        out[name] = dict(change_db=change, worst_in_band_db=wb, worst_in_band_hz=wbf, worst_db=ww, worst_hz=wwf)
    return out


def _worse(fig, threshold_db=PATH_WORSE_DB):
    return (fig["change_db"] is not None and fig["change_db"] < 0) or \
        (fig["worst_in_band_db"] is not None and fig["worst_in_band_db"] > threshold_db)


def path_notes(name, reduction_db, per_output, *, where="in band", span="the band", threshold_db=PATH_WORSE_DB):
    """A sentence when a path gets worse while the summed objective improves, else none.

    A path gets worse when its band energy rises (``change_db < 0``) or its force at one frequency of the
    band rises more than ``threshold_db`` above passive.

    Parameters
    ----------
    name : str
        The line ("the bound", a controller's name).
    reduction_db : float or None
        The line's reduction of the summed objective (dB; + = less force).
    per_output : dict
        :func:`path_figures` of the line (an engine order's figures also give ``worst_rpm``).
    where : str
        Words for where the sum is judged ("over 15-50 Hz").
    span : str
        Words for the grid of ``change_db`` ("the band", "the speeds").
    threshold_db : float
        The rise (dB) at one frequency that makes a path worse.

    Returns
    -------
    list of str
        Empty, or one sentence naming every path that gets worse with its dB and frequency, and the path
        the force moves from.
    """
    if reduction_db is None or not reduction_db > 0:
        return []
    worse = [k for k, v in per_output.items() if _worse(v, threshold_db)]
    if not worse:
        return []
    parts = []
    for k in worse:
        v = per_output[k]
        at = f"{v['worst_in_band_hz']:.3g} Hz" + (f" ({v['worst_rpm']:.0f} rpm)" if "worst_rpm" in v else "")
        words = f"{k} rises {v['worst_in_band_db']:.1f} dB at {at}"
        if v["change_db"] is not None and v["change_db"] < 0:
            words += f" and carries {-v['change_db']:.2f} dB more force over {span}"
        elif v["change_db"] is not None:
            words += f" (over {span} {v['change_db']:.2f} dB less)"
        parts.append(words)
    better = [k for k, v in per_output.items() if v["change_db"] is not None and v["change_db"] > 0]
    frm = max(better, key=lambda k: per_output[k]["change_db"]) if better else None
    onto = [k for k in worse if k != frm]
    text = f"{name} lowers the sum by {reduction_db:.2f} dB {where}, but " + "; ".join(parts)
    if frm is not None and onto:
        text += (f": force moves from {frm} ({per_output[frm]['change_db']:.2f} dB less over {span}) onto "
                 f"{_and(onto)}")
    return [text]


def _order_paths(outputs, rpm, f_hz, passive, active, table_idx):
    """:func:`path_figures` of an engine order over the speeds (the "band"), with the rpm and the table speeds."""
    fig = path_figures(outputs, f_hz, passive, active)
    ratio = _db(np.abs(np.asarray(passive)) ** 2, np.abs(np.asarray(active)) ** 2)  # + = less force
    for i, name in enumerate(outputs):
        v = fig[name]
        v["worst_rpm"] = None if v["worst_in_band_hz"] is None else \
            float(rpm[int(np.argmin(np.abs(np.asarray(f_hz) - v["worst_in_band_hz"])))])
        v["at_table_db"] = [float(ratio[i, k]) if np.isfinite(ratio[i, k]) else None for k in table_idx]
        del v["worst_db"], v["worst_hz"]
    return fig


def _and(items):
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


@dataclass
class ComparisonLine:
    """One line of a comparison: a strategy's figures on the comparison's objective and band."""

    name: str
    """Legend and table label."""
    kind: str
    """``"passive"``, ``"bound"`` (within the actuator's limits; the sinusoidal optimum) or ``"controller"``."""
    reduction_db: float | None
    """Band reduction of the objective (dB; positive = less force than passive)."""
    worst_amplification_db: float | None = None
    """Largest ``10 log10(sum |F|^2 / sum |F_passive|^2)`` over the wide band (dB); ``None`` for the bound
    (a per-frequency optimum never exceeds passive where ``u = 0`` is feasible) and the passive line."""
    worst_amplification_hz: float | None = None
    """Where it is (Hz)."""
    peak_stroke_m: dict = field(default_factory=dict)
    """Actuator input -> largest ``|x_A|`` (m) over :attr:`checked_hz`."""
    peak_stroke_hz: dict = field(default_factory=dict)
    """Where it is (Hz)."""
    stroke_limit_m: dict = field(default_factory=dict)
    """Actuator input -> stroke limit (m; ``None`` if unlimited)."""
    cavitation_margin_pa: dict = field(default_factory=dict)
    """Actuator input -> smallest cavitation margin over :attr:`checked_hz` (Pa; negative = cavitates;
    ``None`` without a fluid chamber)."""
    checked_hz: tuple | None = None
    """Band (Hz) of the stroke and pressure check (the wide band for a controller, the band for the bound)."""
    violations: list = field(default_factory=list)
    """Every actuator limit violated over :attr:`checked_hz`, in words."""
    same_as: list = field(default_factory=list)
    """Other designs with the same controller (merged into this line)."""
    details: dict = field(default_factory=dict)
    """Kind-specific figures (a controller: the bound at its own stroke and the gap; the bound: which limit
    binds)."""
    f_hz: np.ndarray = None
    """Frequencies (Hz) of :attr:`cost_n2`."""
    cost_n2: np.ndarray = None
    """Objective ``sum |F|^2`` per frequency (N^2)."""
    amplification_f_hz: np.ndarray = None
    """Frequencies (Hz) of :attr:`amplification_db`."""
    amplification_db: np.ndarray = None
    """``10 log10(sum |F|^2 / sum |F_passive|^2)`` per frequency (dB)."""
    stroke_f_hz: np.ndarray = None
    """Frequencies (Hz) of :attr:`stroke_m`."""
    stroke_m: dict = field(default_factory=dict)
    """Actuator input -> ``|x_A|`` per frequency (m)."""
    per_output: dict = field(default_factory=dict)
    """Force output of the objective -> its figures (:func:`path_figures`: ``change_db``, ``worst_in_band_db``,
    ``worst_in_band_hz``, ``worst_db``, ``worst_hz``; the bound, defined over the band only, has no wide-band
    figures); empty for the passive line, the reference."""

    def to_dict(self):
        """JSON data: the figures, per path, and the spectra the plots show."""
        return json_safe(dict(
            name=self.name, kind=self.kind, same_as=self.same_as, reduction_db=self.reduction_db,
            worst_amplification_db=self.worst_amplification_db, worst_amplification_hz=self.worst_amplification_hz,
            peak_stroke_m=self.peak_stroke_m, peak_stroke_hz=self.peak_stroke_hz, stroke_limit_m=self.stroke_limit_m,
            cavitation_margin_pa=self.cavitation_margin_pa,
            checked_hz=None if self.checked_hz is None else list(self.checked_hz), violations=self.violations,
            details=self.details, per_output=self.per_output,
            spectra=dict(f_hz=self.f_hz, cost_n2=self.cost_n2, amplification_f_hz=self.amplification_f_hz,
                         amplification_db=self.amplification_db, stroke_f_hz=self.stroke_f_hz,
                         stroke_m=self.stroke_m)))


def _check_figures(chk):
    """Peak stroke, where, and the smallest cavitation margin per input of an :class:`ActuatorCheck`."""
    peak, where, cav, lim = {}, {}, {}, {}
    for j, li in enumerate(chk.limits):
        k = int(np.argmax(chk.stroke_m[j]))
        peak[li.input], where[li.input] = float(chk.stroke_m[j, k]), float(chk.f_hz[k])
        lim[li.input] = li.stroke_limit_m
        m = chk.cavitation_margin_pa[j]
        cav[li.input] = float(np.nanmin(m)) if li.pressure_output and np.any(np.isfinite(m)) else None
    return peak, where, cav, lim


@dataclass
class ActiveControlComparison(Result):
    """Passive, the bound within the limits and every controller on one objective and one band."""

    system: str
    """Name of the system."""
    objective: list
    """Force outputs of the objective."""
    band_hz: tuple
    """Band of the reductions (Hz)."""
    torque_nm: float
    """Torque amplitude (N m)."""
    amplification_band_hz: tuple
    """Band of the worst amplification and of the controllers' actuator check (Hz)."""
    lines: list
    """The :class:`ComparisonLine` objects: passive, the bound, then each distinct controller."""
    limits: list
    """The actuator limits (:meth:`ActuatorLimits.to_dict <activemount.active.limits.ActuatorLimits.to_dict>`)."""
    unconstrained: dict
    """The unconstrained optimum over the band: ``reduction_db``, ``peak_stroke_m``, ``violations``."""
    notes: list = field(default_factory=list)
    """What else a reader must know (infeasible frequencies, merged controllers)."""
    weights: dict | None = None
    """Output -> weight of the objective (``None``: the plain sum, every weight 1)."""
    caps_db: dict = field(default_factory=dict)
    """Output -> cap (dB) the bound honours: ``|F_k| <= 10^(cap/20) |F_k,passive|`` at every frequency."""
    path_notes: list = field(default_factory=list)
    """One sentence per line where a path gets worse while the summed objective improves (:func:`path_notes`),
    and per controller that exceeds a cap of the bound."""

    def line(self, name):
        """The line called ``name``."""
        for ln in self.lines:
            if ln.name == name:
                return ln
        raise ParameterError(f"no line {name!r}; lines: {', '.join(ln.name for ln in self.lines)}")

    def to_dict(self):
        """JSON data: the setting, every line with its spectra, the unconstrained optimum, notes."""
        return json_safe(dict(system=self.system, objective=self.objective, band_hz=list(self.band_hz),
                              torque_nm=self.torque_nm, amplification_band_hz=list(self.amplification_band_hz),
                              limits=self.limits, lines=[ln.to_dict() for ln in self.lines],
                              unconstrained=self.unconstrained, notes=self.notes, objective_weights=self.weights,
                              objective_caps_db=self.caps_db, path_notes=self.path_notes,
                              path_worse_db=PATH_WORSE_DB))

    def summary(self):
        """Per line: in-band reduction, worst amplification, peak stroke against the limit, cavitation margin."""
        lo, hi = self.band_hz
        wl, wh = self.amplification_band_hz
        out = [f"{self.system}: active control on {' + '.join(self.objective)}, {lo:g}-{hi:g} Hz, "
               f"torque {self.torque_nm:g} N m (amplification, stroke and pressure of the controllers over "
               f"{wl:g}-{wh:g} Hz)"]
        for ln in self.lines:
            if ln.kind == "passive":
                continue
            amp = "-" if ln.worst_amplification_db is None else \
                f"{ln.worst_amplification_db:+.2f} dB at {ln.worst_amplification_hz:.4g} Hz"
            strokes = ", ".join(f"{1e3 * s:.3g}" + ("" if ln.stroke_limit_m.get(u) is None else
                                                     f"/{1e3 * ln.stroke_limit_m[u]:.3g}") + " mm"
                                for u, s in ln.peak_stroke_m.items())
            cav = ", ".join(f"{m / 1e3:.3g} kPa" for m in ln.cavitation_margin_pa.values() if m is not None) or "-"
            out.append(f"  {ln.name}: {ln.reduction_db:.2f} dB in band; worst amplification {amp}; peak stroke "
                       f"{strokes}; cavitation margin {cav}; "
                       + ("; ".join(ln.violations) if ln.violations else "within the limits"))
        u = self.unconstrained
        out.append(f"  unconstrained optimum (reference): {u['reduction_db']:.2f} dB, peak stroke "
                   f"{1e3 * max(u['peak_stroke_m'].values()):.3g} mm" +
                   (": " + "; ".join(u["violations"]) if u["violations"] else ", within the limits"))
        out += [f"  note: {n}" for n in self.notes]
        out += self._path_summary()
        return "\n".join(out)

    def _path_summary(self):
        """Per line and path: band change, worst amplification in band and over the wide band; the path notes."""
        lo, hi = self.band_hz
        out = [f"  per path (band change {lo:g}-{hi:g} Hz, + = less force; worst amplification in band; over the "
               "wide band):"]
        for ln in self.lines:
            for k, v in ln.per_output.items():
                wide = "-" if v["worst_db"] is None else f"{v['worst_db']:+.2f} dB at {v['worst_hz']:.4g} Hz"
                out.append(f"    {ln.name}, {k}: {v['change_db']:+.2f} dB; {v['worst_in_band_db']:+.2f} dB at "
                           f"{v['worst_in_band_hz']:.4g} Hz; {wide}")
        out += [f"  path: {n}" for n in self.path_notes]
        return out

    def plot(self, ax=None):
        """Forces, amplification and stroke against its limit (see :func:`.plotting.study.plot_active_comparison`)."""
        from ..plotting.study import plot_active_comparison

        return plot_active_comparison(self, ax=ax)

    def plot_paths(self, ax=None):
        """Per line and path: band change and worst in-band amplification (:func:`.plotting.study.plot_paths`)."""
        from ..plotting.study import plot_paths

        return plot_paths(self.to_dict(), ax=ax)


def _implementation_details(design, ev):
    """A controller line's loop: ``"continuous"``, or ``"sampled"`` with the implementation's rate, delay, states
    and the continuous design's band reduction beside it."""
    impl = getattr(design, "implementation_result", None)
    if ev.sample_rate_hz is None or impl is None:
        return dict(loop="continuous")
    cont = design.evaluate(f_hz=ev.f_hz, outputs=ev.objective, inputs=ev.inputs, bands_hz=ev.bands_hz,
                           input_amplitude=ev.input_amplitude, torque_nm=ev.torque_nm,
                           amplification_band_hz=ev.amplification_band_hz, device=None, loop="continuous")
    b = ev.bands_hz[0]
    return dict(loop="sampled", sample_rate_hz=impl.sample_rate_hz, delay_samples=impl.delay_samples,
                implementation_states=impl.order, continuous_reduction_db=float(cont.band_reduction_db[b]),
                continuous_worst_amplification_db=float(cont.worst_amplification_db))


def _implementation_note(design, ev):
    """The sentence saying that a controller line is its discrete implementation on the sampled loop."""
    impl = getattr(design, "implementation_result", None)
    if ev.sample_rate_hz is None or impl is None:
        return None
    return (f"{design.name}: judged as its discrete implementation ({impl.order} states, {impl.sample_rate_hz:g} Hz, "
            f"{impl.delay_samples} sample(s) of computation delay) on the plant sampled with a zero-order hold; the "
            "continuous controller's figures are in the line's details")


def compare_active_control(system, designs, *, objective, band_hz, torque_nm=100.0, static_torque_nm=0.0,
                           amplification_band_hz=AMPLIFICATION_BAND_HZ, labels=None, same_as=None, device=None,
                           caps_db=None):
    """Passive, the bound within the limits and every controller, on one objective and one band.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount; the physical plant of every design.
    designs : sequence of DesignResult
        Distinct controllers designed on ``system``'s plant (each judged on ``system`` as its device).
    objective : list of str or dict
        Force outputs of the objective, or output -> weight (the objective ``sum w_k |F_k|^2``; a plain list
        weights every output 1).
    band_hz : (float, float)
        Band of the reductions (Hz).
    torque_nm : float
        Torque amplitude (N m).
    static_torque_nm : float
        Static torque (N m) of the static chamber pressure (cavitation).
    amplification_band_hz : (float, float)
        Band of the worst amplification and of the controllers' stroke and pressure check (Hz).
    labels : list of str, optional
        Line label of each design (default its name).
    same_as : list of list of str, optional
        Per design, the names of other designs merged into its line.
    device : SystemDevice, optional
        The device every line is judged on (default ``SystemDevice(system, static_torque_nm=...)``); one
        device shares its least-squares bounds between the designs.
    caps_db : dict, optional
        Output of the objective -> cap (dB) of the bound: ``|F_k| <= 10^(cap/20) |F_k,passive|`` at every
        frequency (:func:`~activemount.active.optimum.least_squares_bound`); a controller that exceeds a cap
        in band is named in :attr:`~ActiveControlComparison.path_notes`.

    Returns
    -------
    ActiveControlComparison
        Every line with its figures per path (:attr:`ComparisonLine.per_output`) and the notes where a
        path gets worse while the sum improves.
    """
    from .device import SystemDevice

    band = tuple(float(x) for x in check("band_hz", band_hz, shape=(2,), positive=True, increasing=True,
                                         where="compare_active_control"))
    wide = tuple(float(x) for x in check("amplification_band_hz", amplification_band_hz, shape=(2,), positive=True,
                                         increasing=True, where="compare_active_control"))
    T0 = float(check("torque_nm", torque_nm, shape=(), positive=True, where="compare_active_control"))
    objective, w = _weighted(objective)
    weighted = bool(np.any(w != 1.0))
    spec = dict(zip(objective, w.tolist())) if weighted else objective
    caps = dict(caps_db or {})
    if device is None:
        device = SystemDevice(system, static_torque_nm=static_torque_nm)
    elif device.system is not system or device.static_torque_nm != static_torque_nm:
        raise ParameterError("compare_active_control: the device must be the system's, at the same static torque")
    fb = np.linspace(band[0], band[1], BAND_POINTS)
    fw = np.geomspace(wide[0], wide[1], PLOT_POINTS)
    passive = np.asarray(system.frf(fw, outputs=objective, inputs=["T"], method="direct").frdata)[:, 0, :] * T0
    lines = [ComparisonLine(name="passive", kind="passive", reduction_db=0.0, f_hz=fw,
                            cost_n2=w @ np.abs(passive) ** 2)]
    notes = []

    bound = least_squares_bound(system, fb, outputs=spec, torque_nm=T0, limits="device",
                                static_torque_nm=static_torque_nm, caps_db=caps or None)
    peak, where, cav, lim = _check_figures(bound.check)
    binding = sorted({k for row in bound.active_limit for a in row if a for k in a.split("+")})
    lines.append(ComparisonLine(
        name="bound within the limits", kind="bound", reduction_db=bound.reduction_db_band, peak_stroke_m=peak,
        peak_stroke_hz=where, stroke_limit_m=lim, cavitation_margin_pa=cav, checked_hz=band,
        violations=list(bound.check.violations), f_hz=fb, cost_n2=bound.cost_active,
        amplification_f_hz=fb, amplification_db=-bound.reduction_db, stroke_f_hz=fb,
        stroke_m={u: bound.X_A[j] for j, u in enumerate(bound.inputs)},
        details=dict(binding_limits=binding,
                     binding_share={k: float(np.mean([[k in a.split("+") for a in row]
                                                      for row in bound.active_limit])) for k in binding}),
        per_output=path_figures(objective, fb, bound.forces_passive, bound.forces_active)))
    notes += list(bound.notes)

    # the controllers' evaluations reuse it (one device); a weighted objective's own optimum otherwise
    free = least_squares_bound(system, fb, outputs=spec, torque_nm=T0, limits=None,
                               static_torque_nm=static_torque_nm) if weighted else device.bound(fb, objective, T0, None)
    unconstrained = dict(reduction_db=free.reduction_db_band,
                         peak_stroke_m={u: float(free.X_A[j].max()) for j, u in enumerate(free.inputs)},
                         violations=list(free.check.violations))

    # the stroke curve on the plotting grid: x_A = H_xT T0 + H_xu u (the judged peak comes from the evaluation's
    # finer grid, which holds the loops' lightly damped poles)
    acts = [li.input for li in bound.limits]
    Hx = np.asarray(system.frf(fw, outputs=[li.stroke_output for li in bound.limits], inputs=["T"] + acts,
                               method="direct").frdata)
    cost_passive = lines[0].cost_n2
    nw = fw.size
    for k, d in enumerate(designs):
        # the plotting grid and the band's uniform grid in one evaluation: the spectra, and the paths' band figures
        ev = d.evaluate(f_hz=np.concatenate([fw, fb]), outputs=objective, inputs=["T"], bands_hz=[band],
                        input_amplitude={"T": T0}, torque_nm=T0, amplification_band_hz=wide, device=device)
        peak, where, cav, lim = _check_figures(ev.actuator_check)
        impl = _implementation_note(d, ev)
        if impl:
            notes.append(impl)
        U = np.array([ev.actuator[ev.controls.index(u), 0, :nw] if u in ev.controls else np.zeros(nw)
                      for u in acts])
        x_A = Hx[:, 0, :] * T0 + np.einsum("xuf,uf->xf", Hx[:, 1:, :], U)
        F_ol, F_cl = ev.open_loop[:, 0, :], ev.closed_loop[:, 0, :]
        cost = w @ np.abs(F_cl[:, :nw]) ** 2
        amp = _db(cost, cost_passive)
        red, worst_db, worst_hz = float(ev.band_reduction_db[band]), float(ev.worst_amplification_db), float(
            ev.worst_amplification_hz)
        bd = ev.bounds.get(band, {})
        if weighted:  # the evaluation judges the plain sum: the weighted figures from the same spectra
            red = float(_db(w @ np.sum(np.abs(F_ol[:, nw:]) ** 2, axis=1), w @ np.sum(np.abs(F_cl[:, nw:]) ** 2,
                                                                                      axis=1)))
            i = int(np.argmax(amp))
            worst_db, worst_hz, bd = float(amp[i]), float(fw[i]), {}
        elif caps:
            bd = {}  # the bound at the controller's own stroke is the uncapped one: not comparable
        name = labels[k] if labels else d.name
        lines.append(ComparisonLine(
            name=name, kind="controller", reduction_db=red,
            worst_amplification_db=worst_db, worst_amplification_hz=worst_hz, peak_stroke_m=peak,
            peak_stroke_hz=where, stroke_limit_m=lim,
            cavitation_margin_pa=cav, checked_hz=wide, violations=list(ev.violations),
            same_as=list(same_as[k]) if same_as else [], f_hz=fw, cost_n2=cost,
            amplification_f_hz=fw, amplification_db=amp, stroke_f_hz=fw,
            stroke_m={u: np.abs(x_A[j]) for j, u in enumerate(acts)},
            details=dict(design=d.name, norm=d.norm, method=d.method,
                         bound_own_stroke_db=bd.get("own_stroke_db"), gap_own_stroke_db=bd.get("gap_own_db"),
                         **_implementation_details(d, ev)),
            per_output=path_figures(objective, fb, F_ol[:, nw:], F_cl[:, nw:], fw, F_ol[:, :nw], F_cl[:, :nw])))
    pnotes = []
    for ln in lines[1:]:
        pnotes += path_notes("the bound" if ln.kind == "bound" else ln.name, ln.reduction_db, ln.per_output,
                             where=f"over {band[0]:g}-{band[1]:g} Hz")
        for out, cap in caps.items():
            v = ln.per_output[out]
            if ln.kind == "controller" and v["worst_in_band_db"] > cap + PATH_CAP_TOL_DB:
                pnotes.append(f"{ln.name} exceeds the bound's cap on {out} ({cap:+g} dB): {v['worst_in_band_db']:+.1f} "
                              f"dB at {v['worst_in_band_hz']:.3g} Hz")
    return ActiveControlComparison(system=system.name, objective=objective, band_hz=band, torque_nm=T0,
                                   amplification_band_hz=wide, lines=lines,
                                   limits=[li.to_dict() for li in bound.limits], unconstrained=json_safe(unconstrained),
                                   notes=notes, weights=spec if weighted else None,
                                   caps_db={k: float(v) for k, v in caps.items()}, path_notes=pnotes)


def _weighted(objective):
    """Output names and weights of an objective given as a list (weights 1) or a dict output -> weight."""
    if isinstance(objective, dict):
        names = list(objective)
        w = np.array([float(check(f"objective[{n!r}]", objective[n], shape=(), nonnegative=True,
                                  where="compare_active_control")) for n in names])
        if names and not np.any(w > 0):
            raise ParameterError("compare_active_control: objective weights "
                                 f"{objective!r} violate the rule: at least one must be positive")
    else:
        names = [objective] if isinstance(objective, str) else list(objective)
        w = np.ones(len(names))
    if not names:
        raise ParameterError("compare_active_control: the objective names no force output")
    return names, w


# ------------------------------------------------------------------ engine orders
@dataclass
class EngineOrderComparison(Result):
    """Force against engine speed per order: passive, the bound, converged FxLMS and each controller.

    Costs are the objective's ``sum |F|^2`` (N^2), arrays ``(n_speed,)`` per order and line.
    """

    system: str
    """Name of the system."""
    engine: dict
    """The engine (:meth:`Engine.to_dict <activemount.active.engine.Engine.to_dict>` without its tables)."""
    objective: list
    """Force outputs."""
    rpm: np.ndarray
    """Engine speeds, rpm."""
    orders: list
    """Per order: ``order``, ``f_hz``, ``torque_nm``, ``lines`` (name -> dict of ``kind``, ``cost_n2``,
    ``stroke_m`` per input, ``violations``), ``convergence_cycles`` of the FxLMS."""
    step_size: float
    """The FxLMS's normalised step size of :attr:`orders`' convergence."""
    tol_db: float
    """Band around the final error of the convergence, dB."""
    stroke_limit_m: dict
    """Actuator input -> stroke limit (m)."""
    table_rpm: list
    """Speeds of the table (rpm)."""
    notes: list = field(default_factory=list)
    """What else a reader must know."""
    path_notes: list = field(default_factory=list)
    """One sentence per order and line where a path gets worse while the sum improves over the speeds
    (:func:`path_notes`).  Each order's ``per_output`` holds, per line and force output, ``change_db`` (the
    energy over the speeds, passive over active), ``worst_in_band_db`` (largest ``20 log10 |F| / |F_passive|``
    over the speeds) at ``worst_in_band_hz`` and ``worst_rpm``, and ``at_table_db`` (the change at each table
    speed, + = less force)."""

    def at(self, k, rpm):
        """Per line of order ``k``: ``(force rss N, reduction dB)`` at the speed nearest ``rpm``."""
        i = int(np.argmin(np.abs(self.rpm - rpm)))
        o = self.orders[k]
        p = o["lines"]["passive"]["cost_n2"][i]
        return {n: (float(np.sqrt(v["cost_n2"][i])), float(_db(p, v["cost_n2"][i]))) for n, v in o["lines"].items()}

    def to_dict(self):
        """JSON data: the curves the plot shows, per order and line."""
        return json_safe(dict(system=self.system, engine=self.engine, objective=self.objective, rpm=self.rpm,
                              orders=self.orders, step_size=self.step_size, tol_db=self.tol_db,
                              stroke_limit_m=self.stroke_limit_m, table_rpm=self.table_rpm, notes=self.notes,
                              path_notes=self.path_notes))

    def summary(self):
        """Per order: each line's force and reduction at the table's speeds, the FxLMS convergence."""
        out = [f"{self.system}: engine orders of {self.engine['name']} over {self.rpm.min():.0f}-"
               f"{self.rpm.max():.0f} rpm on {' + '.join(self.objective)}"]
        for k, o in enumerate(self.orders):
            out.append(f"  order {o['order']:g}:")
            for r in self.table_rpm:
                vals = self.at(k, r)
                out.append(f"    {r:.0f} rpm: " + "; ".join(
                    f"{n} {F:.3g} N" + ("" if n == "passive" else f" ({red:+.1f} dB)") for n, (F, red) in vals.items()))
            c = np.asarray(o["convergence_cycles"], float)
            if c.size:
                fin = c[np.isfinite(c)]
                out.append(f"    FxLMS convergence (step size {self.step_size:g}, within {self.tol_db:g} dB): "
                           + (f"{fin.min():.0f}-{fin.max():.0f} cycles" if fin.size else "never"))
            for n, v in o["lines"].items():
                if v["violations"]:
                    out.append(f"    {n}: " + "; ".join(v["violations"]))
            for n, paths in o.get("per_output", {}).items():
                out.append(f"    {n} per path (change over the speeds; worst): " + "; ".join(
                    f"{k} {v['change_db']:+.2f} dB, {v['worst_in_band_db']:+.1f} dB at {v['worst_rpm']:.0f} rpm"
                    for k, v in paths.items() if v["change_db"] is not None))
        out += [f"  note: {n}" for n in self.notes]
        out += [f"  path: {n}" for n in self.path_notes]
        return "\n".join(out)

    def plot(self, ax=None):
        """Force and stroke against speed per order, FxLMS convergence (:mod:`activemount.plotting.study`)."""
        from ..plotting.study import plot_engine_order_comparison

        return plot_engine_order_comparison(self, ax=ax)


def _monitor_check(system, f, A, U, static_torque_nm):
    """:class:`ActuatorCheck` of commands ``U`` (inputs, speed) at the order frequencies and torques ``A``."""
    lims = actuator_limits(system, "device", static_torque_nm=static_torque_nm)
    mon = [lim.stroke_output for lim in lims] + [lim.pressure_output for lim in lims if lim.pressure_output]
    acts = [lim.input for lim in lims]
    H = np.asarray(system.frf(f, outputs=mon, inputs=["T"] + acts, method="direct").frdata)
    resp = H[:, 0, :] * A[None, :] + np.einsum("yuf,uf->yf", H[:, 1:, :], U)
    return check_actuators(system, f, dict(zip(mon, resp)), static_torque_nm=static_torque_nm)


def compare_engine_orders(system, engine, rpm, designs=(), *, objective, labels=None, step_size=None, tol_db=0.5,
                          static_torque_nm=0.0, table_rpm=TABLE_RPM):
    """Force against engine speed for every order of ``engine``, each strategy checked against the limits.

    Parameters
    ----------
    system : MountingSystem
    engine : Engine
        The excitation (e.g. :func:`activemount.active.engine.inline_four`).
    rpm : array_like
        Engine speeds (rpm), increasing.
    designs : sequence of DesignResult
        Controllers (closed at each order frequency, :func:`~activemount.active.feedforward.order_sweep`).
    objective : list of str
        Force outputs (the FxLMS's error signals and the bound's objective).
    labels : list of str, optional
        Line label of each design (default its name).
    step_size : float, optional
        FxLMS normalised step size of the convergence (default
        :data:`~activemount.active.feedforward.DEFAULT_STEP_SIZE`).
    tol_db : float
        Band around the final error cost of the convergence (dB).
    static_torque_nm : float
        Static torque (N m) of the static chamber pressure.
    table_rpm : sequence of float
        Speeds of the table; those inside the range are kept.

    Returns
    -------
    EngineOrderComparison
        Without an active mount, the passive line only.
    """
    from .feedforward import DEFAULT_STEP_SIZE, harmonic_convergence_cycles, order_sweep

    r = np.asarray(check("rpm", rpm, shape=(None,), positive=True, where="compare_engine_orders"), float)
    alpha = DEFAULT_STEP_SIZE if step_size is None else step_size
    objective = list(objective)
    table = [float(v) for v in table_rpm if r.min() <= v <= r.max()]
    orders, notes, caps, path_words = [], [], {}, []
    if not system.active_inputs:
        for n in engine.order_numbers:
            f, A = n * r / 60.0, engine.amplitude_nm(n, r)
            H = np.asarray(system.frf(f, outputs=objective, inputs=["T"], method="direct").frdata)[:, 0, :] * A
            orders.append(dict(order=n, f_hz=f, torque_nm=A, convergence_cycles=[],
                               lines={"passive": dict(kind="passive", cost_n2=np.sum(np.abs(H) ** 2, axis=0),
                                                      stroke_m={}, violations=[])}))
        notes.append("no active mount: the passive forces only")
    else:
        sweeps = [order_sweep(system, engine, r, outputs=objective, controller=d, static_torque_nm=static_torque_nm)
                  for d in designs] or [order_sweep(system, engine, r, outputs=objective,
                                                    static_torque_nm=static_torque_nm)]
        first = sweeps[0]
        for k, n in enumerate(first.orders):
            h, dev = first.harmonic[k], first.bound_device[k]
            caps = {lim.input: lim.stroke_limit_m for lim in h.check.limits}
            lines = {
                "passive": dict(kind="passive", cost_n2=h.cost_passive, stroke_m={}, violations=[]),
                "bound within the limits": dict(kind="bound", cost_n2=dev.cost_active,
                                                stroke_m=dict(zip(dev.inputs, dev.X_A)),
                                                violations=list(dev.check.violations)),
                "FxLMS (converged)": dict(kind="fxlms", cost_n2=h.cost_active,
                                          stroke_m=dict(zip(h.inputs, np.abs(h.x_A))),
                                          violations=list(h.check.violations)),
            }
            for j, (d, sw) in enumerate(zip(designs, sweeps)):
                F, U = sw.feedback[k]
                chk = _monitor_check(system, h.f_hz, h.torque_nm, U, static_torque_nm)
                lines[labels[j] if labels else d.name] = dict(
                    kind="controller", cost_n2=np.sum(np.abs(F) ** 2, axis=0),
                    stroke_m=dict(zip(chk.inputs, chk.stroke_m)), violations=list(chk.violations))
            conv = harmonic_convergence_cycles(system, r, order=n, torque_nm=engine, outputs=objective,
                                               step_size=alpha, tol_db=tol_db, static_torque_nm=static_torque_nm)
            forces = {"bound within the limits": dev.forces_active, "FxLMS (converged)": h.forces_active}
            forces.update({labels[j] if labels else d.name: sw.feedback[k][0] for j, (d, sw) in
                           enumerate(zip(designs, sweeps))})
            tidx = [int(np.argmin(np.abs(r - v))) for v in table]
            per = {ln: _order_paths(objective, r, h.f_hz, h.forces_passive, F, tidx) for ln, F in forces.items()}
            for ln, F in forces.items():
                ok = np.all(np.isfinite(F), axis=0)
                red = float(_db(np.sum(np.abs(h.forces_passive[:, ok]) ** 2), np.sum(np.abs(F[:, ok]) ** 2))) \
                    if ok.any() else None
                path_words += path_notes(f"order {n:g}: {'the bound' if ln.startswith('bound') else ln}", red,
                                         per[ln], where=f"over {r.min():.0f}-{r.max():.0f} rpm", span="the speeds")
            orders.append(dict(order=n, f_hz=h.f_hz, torque_nm=h.torque_nm, lines=lines, convergence_cycles=conv,
                               convergence_s=conv / h.f_hz, per_output=per))
        notes.append("FxLMS: the converged (harmonic) filtered-x LMS on the order with the crank-angle reference "
                     "and an exact secondary-path model; its stroke is projected onto the limit, so it equals the "
                     "stroke-limited bound, and it is checked against the other limits. Convergence: order cycles "
                     f"from rest to within {tol_db:g} dB of the final error at a steady speed (step size "
                     f"{alpha:g}, time constant {1 / alpha:g} cycles), from the averaged algorithm.")
    return EngineOrderComparison(system=system.name, engine=dict(name=engine.name, description=engine.description),
                                 objective=objective, rpm=r, orders=orders, step_size=float(alpha),
                                 tol_db=float(tol_db), stroke_limit_m=caps, table_rpm=table, notes=notes,
                                 path_notes=path_words)
