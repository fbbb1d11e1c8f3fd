"""How a controller is judged: its closed loop with the physical plant, by the definitions of
``docs/theory.md#judging``.

:func:`evaluate_design` (``DesignResult.evaluate``) closes the loop of the
plant and the controller by signal names (:func:`~activemount.synthesis.loop.close_loop`;
sensor noise is no part of the physical plant) and reports, in named steps:

1. the spectra: open and closed loop from each exogenous input to each output,
   and the actuator commands, ``(output, input, frequency)``;
2. per band: the band reduction of the objective (the sum of ``|F|^2`` over the
   force outputs and a uniform grid of the band, passive over controlled, dB),
   per output too, and the worst single frequency;
3. the worst amplification over a wide band (0.5-500 Hz by default): the
   largest per-frequency ratio ``sum |F_cl|^2 / sum |F_ol|^2`` (dB; positive =
   more force than passive), refined around its peak;
4. with the physical device (:class:`~activemount.active.SystemDevice`):
   the actuator displacement ``<mount>_x_A`` and fluid pressure ``<mount>_p_1``
   over the wide band checked against the stroke, cavitation and force limits
   (violations in words), per ``torque_nm`` of torque;
5. with the device: the least-squares bound over each band at the design's own
   peak stroke (over the wide band) and at the actuator's stroke limit, and
   the gaps to the band reduction.

Nothing here trusts the design: every figure comes from the closed loop formed
again from the plant and the returned controller.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from ..errors import ParameterError
from ..results import Result, json_safe
from ..validation import check
from ._statespace import abcd, freqresp
from .loop import SENSED_PREFIX, close_loop, sensed_plant
from .plant import EFFORT_PREFIX, _ss

__all__ = ["ClosedLoopEvaluation", "evaluate_design", "AMPLIFICATION_BAND_HZ", "TORQUE_NM", "BAND_POINTS",
           "WIDE_POINTS"]

#: Default band (Hz) of the worst amplification and of the actuator check.
AMPLIFICATION_BAND_HZ = (0.5, 500.0)
#: Default torque amplitude (N m) of the judging figures.
TORQUE_NM = 100.0
#: Points of the uniform grid of each band.
BAND_POINTS = 801
#: Points of the logarithmic grid of the wide band (the lightly damped poles' frequencies are added).
WIDE_POINTS = 1500

_TINY = np.finfo(float).tiny


def _band_key(b):
    return f"{b[0]:g}-{b[1]:g} Hz"


def _db(num, den):
    return 10 * np.log10(np.maximum(num, _TINY) / np.maximum(den, _TINY))


# ------------------------------------------------------------------ result
@dataclass
class ClosedLoopEvaluation(Result):
    """A controller's closed loop with the physical plant, judged (``docs/theory.md#judging``).

    Spectra are per exogenous input, multiplied by ``input_amplitude``
    (default: the torque ``T`` at ``torque_nm``, other inputs 1), noise excluded.
    """

    f_hz: np.ndarray
    """Frequencies (Hz) of the spectra."""
    inputs: list
    """Exogenous plant inputs (columns)."""
    outputs: list
    """Plant outputs (rows)."""
    controls: list
    """Control inputs (actuator commands)."""
    open_loop: np.ndarray
    """Complex responses without control, ``(len(outputs), len(inputs), len(f_hz))``."""
    closed_loop: np.ndarray
    """Complex responses with the controller, same shape."""
    actuator: np.ndarray
    """Complex control-input responses, ``(len(controls), len(inputs), len(f_hz))``."""
    bands_hz: list
    """Frequency bands ``(lo, hi)`` of the reductions."""
    reduction_db: dict
    """Per output and band: ``10 log10`` of the open/closed-loop energy ratio over a uniform
    grid of the band, summed over inputs (positive = less with control)."""
    worst_reduction_db: dict
    """Per output and band: the smallest per-frequency reduction in the band (dB)."""
    actuator_peak: dict
    """Per control input and band: the largest command magnitude in the band (its unit, times the amplitudes)."""
    input_amplitude: dict = field(default_factory=dict)
    """Amplitude that each input's response was multiplied by."""
    objective: list = field(default_factory=list)
    """Force outputs of the objective (the design's performance outputs unless given)."""
    band_reduction_db: dict = field(default_factory=dict)
    """Per band: the band reduction of the objective, the sum of ``|F|^2`` over :attr:`objective`, the
    inputs and a uniform grid, passive over controlled (dB)."""
    amplification_band_hz: tuple = AMPLIFICATION_BAND_HZ
    """Band (Hz) of the worst amplification and the actuator check."""
    amplification_f_hz: np.ndarray = None
    """Frequencies (Hz) of :attr:`amplification_db` (log grid of the wide band)."""
    amplification_db: np.ndarray = None
    """Per frequency: ``10 log10(sum |F_cl|^2 / sum |F_ol|^2)`` over the objective (dB; positive = amplified)."""
    worst_amplification_db: float = None
    """Largest amplification over the wide band (dB), refined around the grid's peak."""
    worst_amplification_hz: float = None
    """Where it is (Hz)."""
    peak_stroke_m: dict = field(default_factory=dict)
    """Per actuator input: the largest actuator displacement ``|x_A|`` over the wide band (m); without a
    device, the largest command ``|u|``."""
    peak_stroke_hz: dict = field(default_factory=dict)
    """Where it is (Hz)."""
    stroke_limit_m: dict = field(default_factory=dict)
    """Per actuator input: its stroke limit (m; ``None`` if unlimited or without a device)."""
    bounds: dict = field(default_factory=dict)
    """Per band (with a device and the torque as the only input): the least-squares bound (dB) at the
    design's own peak stroke (``own_stroke_db``, cap ``own_stroke_m``), at the stroke limit (``limit_db``,
    ``stroke_limit_m``) and unconstrained (``unconstrained_db``), and the gaps ``gap_own_db``,
    ``gap_limit_db`` (bound minus band reduction)."""
    actuator_check: object = None
    """:class:`~activemount.ActuatorCheck` of the closed loop over the wide band (``None`` without a device)."""
    torque_nm: float | None = None
    """Torque amplitude (N m) of the actuator figures and bounds (``None`` if ``T`` is no input)."""
    notes: list = field(default_factory=list)
    """What could not be judged, and why."""

    @property
    def violations(self):
        """Every actuator limit violated over the wide band, in words (empty without a device)."""
        return [] if self.actuator_check is None else list(self.actuator_check.violations)

    @property
    def cavitation_margin_pa(self):
        """Per actuator input: the smallest cavitation margin over the wide band (Pa; negative = cavitates)."""
        chk = self.actuator_check
        if chk is None:
            return {}
        out = {}
        for j, lim in enumerate(chk.limits):
            m = chk.cavitation_margin_pa[j]
            out[lim.input] = float(np.nanmin(m)) if lim.pressure_output and np.any(np.isfinite(m)) else None
        return out

    def to_dict(self):
        """JSON data: band figures, amplification, stroke, pressure and bound against their limits, violations."""
        def by_band(d):
            return {_band_key(b): v for b, v in d.items()}
        chk = self.actuator_check
        actuators = None
        if chk is not None:
            actuators = {}
            for j, lim in enumerate(chk.limits):
                k = int(np.argmax(chk.stroke_m[j]))
                kf = int(np.argmax(chk.force_n[j]))
                entry = dict(peak_stroke_m=float(chk.stroke_m[j, k]), peak_stroke_hz=float(chk.f_hz[k]),
                             stroke_limit_m=lim.stroke_limit_m, peak_force_n=float(chk.force_n[j, kf]),
                             force_limit_n=lim.force_limit_n, ok=bool(np.all(chk.stroke_ok[j] & chk.pressure_ok[j]
                                                                             & chk.force_ok[j])))
                if lim.pressure_output:
                    kp = int(np.nanargmin(chk.cavitation_margin_pa[j]))
                    entry.update(pressure_output=lim.pressure_output,
                                 peak_pressure_pa=float(np.nanmax(chk.pressure_pa[j])),
                                 pressure_amplitude_limit_pa=lim.pressure_amplitude_limit_pa,
                                 min_absolute_pressure_pa=float(chk.min_absolute_pressure_pa[j, kp]),
                                 cavitation_margin_pa=float(chk.cavitation_margin_pa[j, kp]),
                                 cavitation_margin_hz=float(chk.f_hz[kp]))
                actuators[lim.input] = entry
        return json_safe(dict(
            inputs=self.inputs, outputs=self.outputs, controls=self.controls, objective=self.objective,
            input_amplitude=self.input_amplitude, torque_nm=self.torque_nm,
            bands_hz=[list(b) for b in self.bands_hz],
            band_reduction_db=by_band(self.band_reduction_db),
            reduction_db={o: by_band(d) for o, d in self.reduction_db.items()},
            worst_reduction_db={o: by_band(d) for o, d in self.worst_reduction_db.items()},
            actuator_peak={a: by_band(d) for a, d in self.actuator_peak.items()},
            amplification=dict(band_hz=list(self.amplification_band_hz), worst_db=self.worst_amplification_db,
                               worst_hz=self.worst_amplification_hz),
            peak_stroke_m=self.peak_stroke_m, peak_stroke_hz=self.peak_stroke_hz, stroke_limit_m=self.stroke_limit_m,
            bounds=by_band(self.bounds), actuators=actuators, violations=self.violations, notes=self.notes))

    def _display_facts(self):
        """The reduction in each band (dB) and the worst amplification (dB, Hz)."""
        facts = [(f"reduction {_band_key(b)}", f"{self.band_reduction_db[b]:.4g} dB") for b in self.bands_hz
                 if b in self.band_reduction_db]
        return facts + [("worst amplification", f"{self.worst_amplification_db:+.4g} dB at "
                                                f"{self.worst_amplification_hz:.4g} Hz")]

    def summary(self):
        """The judging figures in words."""
        amp = "" if self.torque_nm is None else f", torque {self.torque_nm:g} N m"
        lines = [f"closed loop, objective {' + '.join(self.objective)}{amp}"]
        for b in self.bands_hz:
            lines.append(f"  band {_band_key(b)}: reduction {self.band_reduction_db[b]:.2f} dB")
            bd = self.bounds.get(b)
            if bd:
                own = bd["own_stroke_m"]
                lines.append(f"    least-squares bound {bd['own_stroke_db']:.2f} dB at the design's own peak stroke "
                             f"{1e3 * max(own.values()):.3g} mm (gap {bd['gap_own_db']:.2f} dB)")
                if bd.get("limit_db") is not None:
                    lines.append(f"    least-squares bound {bd['limit_db']:.2f} dB at the "
                                 f"{1e3 * max(bd['stroke_limit_m'].values()):.3g} mm stroke limit "
                                 f"(gap {bd['gap_limit_db']:.2f} dB); unconstrained {bd['unconstrained_db']:.2f} dB")
            for o in self.outputs:
                if o in self.reduction_db and b in self.reduction_db[o]:
                    lines.append(f"    {o:16s} {self.reduction_db[o][b]:7.2f} dB "
                                 f"(worst frequency {self.worst_reduction_db[o][b]:.2f} dB)")
        lo, hi = self.amplification_band_hz
        sign = "amplification" if self.worst_amplification_db > 0 else "least reduction"
        lines.append(f"  worst {sign} {self.worst_amplification_db:+.2f} dB at {self.worst_amplification_hz:.4g} Hz "
                     f"(over {lo:g}-{hi:g} Hz; + = more force than passive)")
        for u, s in self.peak_stroke_m.items():
            if self.actuator_check is None:  # no device: the command, in its own unit
                lines.append(f"  {u}: peak command {s:.4g} at {self.peak_stroke_hz[u]:.4g} Hz")
                continue
            lim = self.stroke_limit_m.get(u)
            cap = f", limit {1e3 * lim:.3g} mm" if lim is not None else ""
            lines.append(f"  {u}: peak stroke {1e3 * s:.3g} mm at {self.peak_stroke_hz[u]:.4g} Hz{cap}")
        for u, m in self.cavitation_margin_pa.items():
            if m is not None:
                lines.append(f"  {u}: smallest cavitation margin {m / 1e3:.3g} kPa")
        v = self.violations
        if self.actuator_check is not None:
            lines += (["  violations:"] + [f"    {t}" for t in v]) if v else ["  every actuator limit holds"]
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)

    def plot(self, ax=None, outputs=None, **kwargs):
        """Open/closed-loop forces, amplification and stroke against the limit (``activemount.plotting.synthesis``)."""
        from ..plotting.synthesis import plot_evaluation

        return plot_evaluation(self, outputs=outputs, ax=ax, **kwargs)


# ------------------------------------------------------------------ steps
def _signals(gp, inputs, outputs):
    """Step 0: exogenous inputs, outputs and objective outputs, checked against the plant."""
    if gp.plant is not None:
        labels_in, labels_out = list(gp.plant.input_labels), list(gp.plant.output_labels)
        ins = list(inputs) if inputs is not None else list(gp.w_physical)
        outs = list(outputs) if outputs is not None else list(dict.fromkeys(gp.z_physical + gp.y_physical))
        objective = list(outputs) if outputs is not None else list(gp.z_physical)
        for s in ins:
            if s not in labels_in or s in gp.u:
                raise ParameterError(f"evaluate: input '{s}' is not an exogenous plant input "
                                     f"(plant inputs {labels_in}, control inputs {gp.u})")
        for s in outs:
            if s not in labels_out:
                raise ParameterError(f"evaluate: output '{s}' is not a plant output ({labels_out})")
    else:
        ins = list(inputs) if inputs is not None else gp.w
        outs = list(outputs) if outputs is not None else gp.z
        objective = [o for o in outs if not o.startswith(EFFORT_PREFIX)] if outputs is None else list(outs)
        for s, have, what in [(s, gp.w, "exogenous input") for s in ins] + [(s, gp.z, "performance output")
                                                                               for s in outs]:
            if s not in have:
                raise ParameterError(f"evaluate: '{s}' is not a {what} of the generalized plant ({have})")
    if not objective:
        raise ParameterError("evaluate: no output to judge (give outputs=[...])")
    return ins, outs, objective


def _loop(result, ins, outs, monitors=()):
    """Step 1: open-loop ``ins -> outs`` and closed-loop ``ins -> outs + commands + monitors`` state spaces.

    The closed loop is formed by signal names (:func:`close_loop`); the physical plant's states are
    scaled by the design's balancing first (the same input/output map, better conditioned).
    """
    gp = result.generalized_plant
    if gp.plant is not None:
        plant, K = gp.plant, result.controller
        sensors = getattr(gp, "sensors", None) or {}
        if sensors:  # the design's sensor models in series with what the controller measures
            plant = sensed_plant(plant, sensors)
            K = _ss(K.A, K.B, K.C, K.D, [SENSED_PREFIX + s if s in sensors else s for s in K.input_labels],
                    list(K.output_labels))
        d = np.asarray(gp.state_scale[: plant.nstates]) if plant.nstates else None
    else:  # a partitioned problem: the scaled plant [w, u] -> [z, y] is the plant, named
        plant, K, d = gp.P, gp.scale_controller(result.controller), None
    cl = close_loop(plant, K, inputs=ins, outputs=outs + list(gp.u) + list(monitors), state_scale=d)
    A, B, C, D = abcd(plant)
    if d is not None:
        A, B, C = A * (1 / d)[:, None] * d[None, :], B / d[:, None], C * d[None, :]
    labels_in, labels_out = list(plant.input_labels), list(plant.output_labels)
    iw, io = [labels_in.index(s) for s in ins], [labels_out.index(s) for s in outs]
    nu = len(gp.u)
    ol = (A, B[:, iw], np.vstack([C[io], np.zeros((nu, A.shape[0]))]), np.vstack([D[np.ix_(io, iw)],
                                                                              np.zeros((nu, len(iw)))]))
    return ol, abcd(cl)


def _responses(sys, f_hz, scale_in):
    """``(output, input, frequency)`` complex responses of ``(A, B, C, D)`` times the input amplitudes."""
    H = freqresp(*sys, 2 * np.pi * np.asarray(f_hz, float))
    return np.moveaxis(H, 0, -1) * scale_in[None, :, None]


def _band_figures(ol, cl, bands, scale_in, outs, objective, nu):
    """Step 2: per band, the objective's band reduction, per-output reductions and worst frequencies, command peaks."""
    io = [outs.index(o) for o in objective]
    red, worst, total, act = {}, {}, {}, {}
    for b in bands:
        f = np.linspace(b[0], b[1], BAND_POINTS)
        Hol, Hcl = _responses(ol, f, scale_in), _responses(cl, f, scale_in)
        no = len(outs)
        e_ol = np.sum(np.abs(Hol[:no]) ** 2, axis=1)  # (out, f), summed over inputs
        e_cl = np.sum(np.abs(Hcl[:no]) ** 2, axis=1)
        red[b] = _db(e_ol.sum(axis=1), e_cl.sum(axis=1))
        worst[b] = np.min(_db(e_ol, e_cl), axis=1)
        total[b] = float(_db(e_ol[io].sum(), e_cl[io].sum()))
        act[b] = np.max(np.sqrt(np.sum(np.abs(Hcl[no:no + nu]) ** 2, axis=1)), axis=1)
    return red, worst, total, act


def _wide_grid(band, systems):
    """Log grid of the wide band plus the damped natural frequencies of the loops' lightly damped poles."""
    lo, hi = band
    extra = []
    for A in systems:
        if A.size:
            lam = np.linalg.eigvals(A)
            wn = np.abs(lam)
            light = (np.abs(lam.imag) > 0) & (-lam.real < 0.5 * wn)
            extra.append(np.abs(lam.imag[light]) / (2 * np.pi))
    f = np.concatenate([np.geomspace(lo, hi, WIDE_POINTS)] + extra)
    return np.unique(f[(f >= lo) & (f <= hi)])


def _amplification(ol, cl, f, scale_in, io):
    """Step 3: per-frequency amplification of the objective over ``f`` and its refined maximum (dB, Hz)."""
    def ratio(fv):
        Hol, Hcl = _responses(ol, fv, scale_in), _responses(cl, fv, scale_in)
        return _db(np.sum(np.abs(Hcl[io]) ** 2, axis=(0, 1)), np.sum(np.abs(Hol[io]) ** 2, axis=(0, 1)))

    amp = ratio(f)
    k = int(np.argmax(amp))
    best, best_f = float(amp[k]), float(f[k])
    a, b = f[max(k - 1, 0)], f[min(k + 1, f.size - 1)]
    if b > a:
        res = scipy.optimize.minimize_scalar(lambda x: -ratio([x])[0], bounds=(a, b), method="bounded",
                                             options=dict(xatol=1e-9 * b))
        if -res.fun > best:
            best, best_f = float(-res.fun), float(res.x)
    return amp, best, best_f


def _actuator_figures(gp, device, cl, f, scale_in, first_monitor, monitors):
    """Step 4: peak stroke per actuator over the wide band and, with a device, the limit check.

    Without a device the command ``|u|`` stands for the stroke (an ideal actuator) and no limit is known.
    """
    H = _responses(cl, f, scale_in)
    if device is None:
        nu = len(gp.u)
        U = np.sqrt(np.sum(np.abs(H[first_monitor - nu:first_monitor]) ** 2, axis=1))  # (u, f)
        peak = {u: float(U[j].max()) for j, u in enumerate(gp.u)}
        where = {u: float(f[int(np.argmax(U[j]))]) for j, u in enumerate(gp.u)}
        return None, peak, where, {u: None for u in gp.u}
    if H.shape[1] != 1:
        raise ParameterError(f"evaluate: the actuator check needs one exogenous input (the torque), got "
                             f"{H.shape[1]}; give inputs=['T']")
    responses = {n: H[first_monitor + i, 0] for i, n in enumerate(monitors)}
    chk = device.check(f, responses)
    peak, where = {}, {}
    for j, lim in enumerate(chk.limits):
        k = int(np.argmax(chk.stroke_m[j]))
        peak[lim.input], where[lim.input] = float(chk.stroke_m[j, k]), float(f[k])
    return chk, peak, where, dict(device.stroke_limits_m)


def _bounds(device, bands, objective, torque_nm, own, limit, total):
    """Step 5: least-squares bounds per band at the design's own peak stroke, at the limit, unconstrained."""
    out = {}
    for b in bands:
        f = np.linspace(b[0], b[1], BAND_POINTS)
        d = dict(own_stroke_m=dict(own), own_stroke_db=device.bound(f, objective, torque_nm, own).reduction_db_band,
                 unconstrained_db=device.bound(f, objective, torque_nm, None).reduction_db_band)
        caps = {u: s for u, s in limit.items() if s is not None}
        d["stroke_limit_m"] = caps
        d["limit_db"] = device.bound(f, objective, torque_nm, caps).reduction_db_band if caps else None
        d["gap_own_db"] = d["own_stroke_db"] - total[b]
        d["gap_limit_db"] = None if d["limit_db"] is None else d["limit_db"] - total[b]
        out[b] = d
    return out


def _bands(result, bands_hz):
    bands = bands_hz if bands_hz is not None else [result.band_hz or (5.0, 50.0)]
    return [tuple(float(x) for x in check("bands_hz", b, shape=(2,), positive=True, increasing=True,
                                          where="evaluate")) for b in bands]


# ------------------------------------------------------------------ driver
def evaluate_design(result, f_hz=None, outputs=None, inputs=None, bands_hz=None, input_amplitude=None, *,
                    torque_nm=TORQUE_NM, amplification_band_hz=AMPLIFICATION_BAND_HZ, device=None):
    """Judge a design's closed loop (see the module docstring); ``DesignResult.evaluate`` calls it.

    Parameters
    ----------
    result : DesignResult
    f_hz : array_like, optional
        Frequencies (Hz) of the stored spectra; default a log grid around the bands.
    outputs : list of str, optional
        Plant outputs of the spectra and the objective (default: the design's performance outputs and
        measured outputs; objective: the performance outputs).
    inputs : list of str, optional
        Exogenous plant inputs (default those of the design).
    bands_hz : list of (lo, hi), optional
        Bands of the reductions (default ``[band_hz]`` of the design, or 5-50 Hz).
    input_amplitude : dict, optional
        Input name -> amplitude of its responses (default: ``T`` at ``torque_nm``, others 1).
    torque_nm : float
        Torque amplitude (N m) of the stroke, pressure and bound figures.
    amplification_band_hz : (float, float)
        Band of the worst amplification and of the actuator check (Hz).
    device : SystemDevice, optional
        Limits and bound of the physical device (default ``result.device``).

    Returns
    -------
    ClosedLoopEvaluation
    """
    gp = result.generalized_plant
    bands = _bands(result, bands_hz)
    wide = tuple(float(x) for x in check("amplification_band_hz", amplification_band_hz, shape=(2,), positive=True,
                                         increasing=True, where="evaluate"))
    torque_nm = check("torque_nm", torque_nm, shape=(), positive=True, where="evaluate")
    if f_hz is None:
        f_hz = np.geomspace(min(b[0] for b in bands) / 5.0, max(b[1] for b in bands) * 5.0, 600)
    f_hz = check("f_hz", f_hz, shape=(None,), nonnegative=True, where="evaluate")
    device = result.device if device is None else device
    notes = []
    if gp.plant is None:
        notes.append("a partitioned generalized plant: the outputs are its weighted performance outputs, "
                     "the inputs its normalized exogenous inputs")
        device = None
    ins, outs, objective = _signals(gp, inputs, outputs)
    amp = {str(k): float(v) for k, v in dict(input_amplitude or {}).items()}
    if "T" in ins and "T" not in amp:
        amp["T"] = float(torque_nm)
    T0 = amp.get("T") if "T" in ins else None
    scale_in = np.array([amp.get(s, 1.0) for s in ins])

    monitors = []
    if device is not None:
        monitors = list(device.monitor_outputs)
        missing = [n for n in monitors if n not in gp.plant.output_labels]
        if missing:
            raise ParameterError(f"evaluate: the device's outputs {missing} are not outputs of the design's plant")
    ol, cl = _loop(result, ins, outs, monitors)
    no, nu = len(outs), len(gp.u)
    io = [outs.index(o) for o in objective]
    Hol, Hcl = _responses(ol, f_hz, scale_in), _responses(cl, f_hz, scale_in)
    red, worst, total, act = _band_figures(ol, cl, bands, scale_in, outs, objective, nu)
    fw = _wide_grid(wide, [ol[0], cl[0]])
    amp_db, worst_amp, worst_amp_f = _amplification(ol, cl, fw, scale_in, io)
    chk, peak, where, limit = _actuator_figures(gp, device, cl, fw, scale_in, no + nu, monitors)
    if device is None:
        notes.append("no physical device attached: the peak stroke is the peak command; actuator limits and "
                     "the least-squares bound are not judged")
    bounds = {}
    if device is not None:
        if ins == ["T"]:
            bounds = _bounds(device, bands, objective, T0, peak, limit, total)
        else:
            notes.append(f"the least-squares bound is defined for the torque alone; inputs {ins}")
    return ClosedLoopEvaluation(
        f_hz=np.asarray(f_hz), inputs=ins, outputs=outs, controls=list(gp.u),
        open_loop=Hol[:no], closed_loop=Hcl[:no], actuator=Hcl[no:no + nu], bands_hz=bands,
        reduction_db={o: {b: float(red[b][k]) for b in bands} for k, o in enumerate(outs)},
        worst_reduction_db={o: {b: float(worst[b][k]) for b in bands} for k, o in enumerate(outs)},
        actuator_peak={a: {b: float(act[b][k]) for b in bands} for k, a in enumerate(gp.u)},
        input_amplitude={s: float(amp.get(s, 1.0)) for s in ins}, objective=objective,
        band_reduction_db=total, amplification_band_hz=wide, amplification_f_hz=fw, amplification_db=amp_db,
        worst_amplification_db=worst_amp, worst_amplification_hz=worst_amp_f, peak_stroke_m=peak,
        peak_stroke_hz=where, stroke_limit_m=limit, bounds=bounds, actuator_check=chk, torque_nm=T0, notes=notes)

