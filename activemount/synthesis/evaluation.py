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

A design with an implementation (``DesignResult.implementation``, a discrete
controller) is judged on its sampled loop by default: the plant sampled with a
zero-order hold at the controller's rate and closed with the discrete
controller (:func:`~activemount.synthesis.implementation.sampled_loop`), both
open and closed loop evaluated at ``z = exp(j 2 pi f dt)`` up to the Nyquist
frequency (``docs/theory.md#implementation``); ``loop="continuous"`` judges the
continuous controller instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from ..errors import ParameterError
from ..results import Result, json_safe
from ..validation import check
from ._statespace import abcd, freqresp
from .implementation import sampled_plant
from .loop import close_loop, with_sensors
from .plant import EFFORT_PREFIX

__all__ = ["ClosedLoopEvaluation", "evaluate_design", "AMPLIFICATION_BAND_HZ", "TORQUE_NM", "BAND_POINTS",
           "WIDE_POINTS", "LOOPS"]

#: Default band (Hz) of the worst amplification and of the actuator check.
AMPLIFICATION_BAND_HZ = (0.5, 500.0)
#: Default torque amplitude (N m) of the judging figures.
TORQUE_NM = 100.0
#: Choices of ``loop`` in :func:`evaluate_design` (``None``: the sampled loop when the design has an implementation).
LOOPS = ("continuous", "sampled")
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
    sample_rate_hz: float | None = None
    """Sample rate (Hz) of a sampled loop (the discrete implementation); ``None`` for the continuous loop."""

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
            bounds=by_band(self.bounds), actuators=actuators, violations=self.violations, notes=self.notes,
            loop="continuous" if self.sample_rate_hz is None else "sampled", sample_rate_hz=self.sample_rate_hz))

    def _display_facts(self):
        """The reduction in each band (dB) and the worst amplification (dB, Hz)."""
        facts = [(f"reduction {_band_key(b)}", f"{self.band_reduction_db[b]:.4g} dB") for b in self.bands_hz
                 if b in self.band_reduction_db]
        return facts + [("worst amplification", f"{self.worst_amplification_db:+.4g} dB at "
                                                f"{self.worst_amplification_hz:.4g} Hz")]

    def summary(self):
        """The judging figures in words."""
        amp = "" if self.torque_nm is None else f", torque {self.torque_nm:g} N m"
        kind = "closed loop" if self.sample_rate_hz is None else f"sampled loop at {self.sample_rate_hz:g} Hz"
        lines = [f"{kind}, objective {' + '.join(self.objective)}{amp}"]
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


def _loop(result, ins, outs, monitors=(), implementation=None):
    """Step 1: open-loop ``ins -> outs`` and closed-loop ``ins -> outs + commands + monitors`` state spaces.

    The closed loop is formed by signal names (:func:`close_loop`); the physical plant's states are
    scaled by the design's balancing first (the same input/output map, better conditioned).  With an
    ``implementation`` both loops are sampled: the plant with a zero-order hold at its rate, closed with its
    discrete controller.  Each loop is ``(A, B, C, D, dt)``, ``dt = None`` in continuous time.
    """
    gp = result.generalized_plant
    sensors = getattr(gp, "sensors", None) or {}
    if implementation is not None:
        # the physical plant (no delay approximation) and the discrete controller, both through the sensors;
        # the design's state scaling for the plant's own states, none for the sensors' (they come last)
        plant, K = implementation.plant, implementation.controller
        n = plant.nstates
        d = np.asarray(gp.state_scale[:n]) if gp.plant is not None and n else None
        plant, K = with_sensors(plant, K, sensors)
        if d is not None:
            d = np.concatenate([d, np.ones(plant.nstates - n)])
        return _sampled_data_loops(plant, K, ins, outs, list(gp.u), list(monitors), d)
    if gp.plant is not None:
        # the design's sensor models in series with what the controller measures
        plant, K = with_sensors(gp.plant, result.controller, sensors)
        d = np.asarray(gp.state_scale[: plant.nstates]) if plant.nstates else None
    else:  # a partitioned problem: the scaled plant [w, u] -> [z, y] is the plant, named
        plant, K, d = gp.P, gp.scale_controller(result.controller), None
    dt = None
    cl = close_loop(plant, K, inputs=ins, outputs=outs + list(gp.u) + list(monitors), state_scale=d)
    A, B, C, D = abcd(plant)
    if d is not None:
        A, B, C = A * (1 / d)[:, None] * d[None, :], B / d[:, None], C * d[None, :]
    labels_in, labels_out = list(plant.input_labels), list(plant.output_labels)
    iw, io = [labels_in.index(s) for s in ins], [labels_out.index(s) for s in outs]
    nu = len(gp.u)
    ol = (A, B[:, iw], np.vstack([C[io], np.zeros((nu, A.shape[0]))]), np.vstack([D[np.ix_(io, iw)],
                                                                              np.zeros((nu, len(iw)))]), dt)
    return ol, abcd(cl) + (dt,)


class _SampledDataLoop:
    """A continuous plant under a discrete controller: the response at the fundamental of a sinusoidal input.

    A sinusoid ``w`` (the torque: a continuous signal, never held) reaches the measurements, which are sampled
    exactly, ``y_k = G_yw(jw) w``; the controller's commands close the sampled loop through the plant sampled
    with a zero-order hold, ``u_k = (I - K_d G_yu,d)^-1 K_d G_yw w`` at ``z = exp(jw dt)``; the held command's
    fundamental is ``H_0(jw) u_k`` with ``H_0 = (1 - exp(-jw dt)) / (jw dt)``, and it drives the continuous
    plant, ``z = G_zw w + G_zu H_0 u_k`` (Franklin, Powell and Workman 1998; ``docs/theory.md#implementation``).
    The hold's images, at ``k / dt -+ f``, lie above the Nyquist frequency and are not in these responses.
    The open loop is the continuous plant.  ``A`` and ``dt`` are the sampled closed loop's (its poles set the
    evaluation grid); outputs are the judged outputs, then the commands (held fundamental), then the monitors.
    """

    def __init__(self, plant, K, ins, outs, controls, monitors, d):
        A, B, C, D = abcd(plant)
        if d is not None:
            A, B, C = A * (1 / d)[:, None] * d[None, :], B / d[:, None], C * d[None, :]
        self.dt = float(K.dt)
        p_in, p_out = list(plant.input_labels), list(plant.output_labels)
        iw, iu = [p_in.index(s) for s in ins], [p_in.index(s) for s in controls]
        iz = [p_out.index(s) for s in list(outs) + list(monitors)]
        self.nz, self.nu = len(outs), len(controls)
        self.parts = (A, B, C, D, iw, iu, iz)
        measured = list(K.input_labels)
        self.measured = [(p_out.index(s), None) if s in p_out else (None, ins.index(s)) for s in measured]
        self.K = abcd(K)
        Pd = sampled_plant(plant, 1.0 / self.dt, state_scale=d)
        self.Pd = abcd(Pd)
        self.closed = close_loop(Pd, K, inputs=ins, outputs=list(outs) + list(controls) + list(monitors))
        self.A = abcd(self.closed)[0]

    def response(self, w):
        """``(len(w), outputs + commands + monitors, inputs)`` complex responses at angular frequencies ``w``."""
        A, B, C, D, iw, iu, iz = self.parts
        H = freqresp(A, B, C, D, w)  # continuous plant, every input and output
        Hd = freqresp(*self.Pd, w, dt=self.dt)  # sampled plant: u_k -> y_k
        Kd = freqresp(*self.K, w, dt=self.dt)
        nm, nw = len(self.measured), len(iw)
        Gyw = np.zeros((w.size, nm, nw), complex)
        Gyu = np.zeros((w.size, nm, len(iu)), complex)
        for r, (i, j) in enumerate(self.measured):
            if i is None:
                Gyw[:, r, j] = 1.0  # a measured reference is the exogenous input itself
            else:
                Gyw[:, r] = H[:, i][:, iw]
                Gyu[:, r] = Hd[:, i][:, iu]
        eye = np.eye(len(iu))
        uk = np.linalg.solve(eye[None] - Kd @ Gyu, Kd @ Gyw)  # (f, u, w)
        x = 1j * w * self.dt
        hold = np.where(np.abs(x) > 0, (1 - np.exp(-x)) / np.where(x == 0, 1, x), 1.0)
        uh = hold[:, None, None] * uk
        Z = H[:, iz][:, :, iw] + H[:, iz][:, :, iu] @ uh
        return np.concatenate([Z[:, :self.nz], uh, Z[:, self.nz:]], axis=1)


class _ContinuousOpenLoop:
    """The continuous plant ``ins -> outs`` (zero command rows), the reference of a sampled-data loop."""

    def __init__(self, loop):
        self.loop, self.dt = loop, None
        self.A = loop.parts[0]

    def response(self, w):
        """Open-loop responses at angular frequencies ``w``, the closed loop's output layout."""
        A, B, C, D, iw, _, iz = self.loop.parts
        H = freqresp(A, B[:, iw], C[iz[:self.loop.nz]], D[np.ix_(iz[:self.loop.nz], iw)], w)
        return np.concatenate([H, np.zeros((w.size, self.loop.nu, len(iw)), complex)], axis=1)


def _sampled_data_loops(plant, K, ins, outs, controls, monitors, d):
    """Open and closed loop of a continuous plant under a discrete controller (:class:`_SampledDataLoop`)."""
    cl = _SampledDataLoop(plant, K, ins, outs, controls, monitors, d)
    return _ContinuousOpenLoop(cl), cl


def _responses(sys, f_hz, scale_in):
    """``(output, input, frequency)`` complex responses of a loop times the input amplitudes.

    A loop is ``(A, B, C, D, dt)`` or a sampled-data loop (:class:`_SampledDataLoop`).
    """
    w = 2 * np.pi * np.asarray(f_hz, float)
    H = sys.response(np.atleast_1d(w)) if hasattr(sys, "response") else freqresp(*sys[:4], w, dt=sys[4])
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


def _poles_of(loop):
    """``(A, dt)`` of a loop: its state matrix and sample time (``None`` in continuous time)."""
    return (loop.A, loop.dt) if hasattr(loop, "response") else (loop[0], loop[4])


def _wide_grid(band, systems):
    """Log grid of the wide band plus the damped natural frequencies of the loops' lightly damped poles."""
    lo, hi = band
    extra = []
    for A, dt in systems:
        if A.size:
            lam = np.linalg.eigvals(A)
            if dt is not None:  # a discrete pole z: s = log(z) / dt
                lam = np.log(lam.astype(complex) + (lam == 0)) / dt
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
                    torque_nm=TORQUE_NM, amplification_band_hz=AMPLIFICATION_BAND_HZ, device=None, loop=None):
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
    loop : {"continuous", "sampled"}, optional
        The loop judged: the continuous controller, or the discrete implementation on the sampled plant
        (default: ``"sampled"`` when the design has an implementation, else ``"continuous"``).  Every
        frequency of a sampled loop must lie at or below its Nyquist frequency.

    Returns
    -------
    ClosedLoopEvaluation
    """
    gp = result.generalized_plant
    impl = getattr(result, "implementation_result", None)
    if loop is None:
        loop = "continuous" if impl is None else "sampled"
    if loop not in LOOPS:
        raise ParameterError(f"evaluate: loop = {loop!r} must be one of {list(LOOPS)}")
    if loop == "continuous":
        impl = None
    elif impl is None:
        raise ParameterError("evaluate: loop = 'sampled' needs a design with an implementation (a design file's "
                             "[implementation] table)")
    bands = _bands(result, bands_hz)
    wide = tuple(float(x) for x in check("amplification_band_hz", amplification_band_hz, shape=(2,), positive=True,
                                         increasing=True, where="evaluate"))
    torque_nm = check("torque_nm", torque_nm, shape=(), positive=True, where="evaluate")
    if f_hz is None:
        f_hz = np.geomspace(min(b[0] for b in bands) / 5.0, max(b[1] for b in bands) * 5.0, 600)
    f_hz = check("f_hz", f_hz, shape=(None,), nonnegative=True, where="evaluate")
    if impl is not None:
        nyq = 0.5 * impl.sample_rate_hz
        for what, top in (("f_hz", np.max(f_hz, initial=0.0)), ("amplification_band_hz", wide[1]),
                          ("bands_hz", max(b[1] for b in bands))):
            if top > nyq * (1 + 1e-12):
                raise ParameterError(f"evaluate: {what} reaches {top:g} Hz, above the Nyquist frequency {nyq:g} Hz "
                                     f"of the implementation sampled at {impl.sample_rate_hz:g} Hz")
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
    ol, cl = _loop(result, ins, outs, monitors, impl)
    if impl is not None:
        notes.append(f"sampled loop: the plant sampled with a zero-order hold at {impl.sample_rate_hz:g} Hz, the "
                     f"discrete implementation ({impl.order} states, {impl.delay_samples} sample(s) of delay); "
                     "passive and controlled evaluated at z = exp(j 2 pi f dt)")
    no, nu = len(outs), len(gp.u)
    io = [outs.index(o) for o in objective]
    Hol, Hcl = _responses(ol, f_hz, scale_in), _responses(cl, f_hz, scale_in)
    red, worst, total, act = _band_figures(ol, cl, bands, scale_in, outs, objective, nu)
    fw = _wide_grid(wide, [_poles_of(ol), _poles_of(cl)])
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
        peak_stroke_hz=where, stroke_limit_m=limit, bounds=bounds, actuator_check=chk, torque_nm=T0, notes=notes,
        sample_rate_hz=None if impl is None else float(impl.sample_rate_hz))

