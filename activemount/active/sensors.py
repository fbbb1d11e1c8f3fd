"""Sensor models of a feedback design, and what slow and static signals make the actuator do.

A controller never sees a force itself: it sees a load cell's signal.  A strain-gauge load cell
passes DC, so the powertrain's static weight, a slow torque or a road load reach the controller,
which commands stroke for them (a millimetre of stroke spent on a static load is not available for
the vibration, and the actuator's stroke limit is about 1 mm).  A piezoelectric load cell with its
charge amplifier does not pass DC: it is a first-order high-pass with the amplifier's time constant
(Gautschi 2002, ch. 3 and 5).  A measured torque reference has its mean removed the same way (a
high-pass on the reference), so feedforward acts on the torque's oscillating part only.

Every model gives ``passes_dc`` and ``statespace(signal)``, a SISO ``control.StateSpace`` from the
true signal to the measured one with input and output both labelled ``signal`` (it goes in series
with the plant output of that name).  Design files name them in a ``[sensors]`` table; the sensor
dynamics are put in series with the measurements before the generalized plant is built, so the
synthesis sees them and the evaluation closes the loop through the same (``docs/theory.md#sensors``).

:func:`static_figures` reports, for a design, the stroke from a static sensed load (per kN), from a
static torque (150 N m by default) and the largest stroke per 100 N of sensed force below 5 Hz,
each against its limit, in words.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from ..errors import ParameterError
from ..validation import check, check_choice

__all__ = [
    "LoadCell",
    "TorqueReference",
    "LOAD_CELL_KINDS",
    "PIEZO_HIGH_PASS_HZ",
    "REFERENCE_HIGH_PASS_HZ",
    "STATIC_STROKE_LIMIT_M_PER_KN",
    "TORQUE_STROKE_LIMIT_M",
    "STATIC_TORQUE_NM",
    "SLOW_GAIN_LIMIT_M_PER_100N",
    "SLOW_BAND_HZ",
    "static_figures",
]

#: Kinds of load cell: a piezoelectric one does not pass DC, a strain-gauge one does.
LOAD_CELL_KINDS = ("piezoelectric", "strain_gauge")
#: REPRESENTATIVE corner (Hz) of a piezoelectric load cell with its charge amplifier: a time constant of
#: 0.32 s, the "short" setting of common charge amplifiers (Gautschi 2002), well below the 7-10 Hz rigid-body
#: modes, so the band of interest keeps its phase within 4 degrees at 7 Hz.
PIEZO_HIGH_PASS_HZ = 0.5
#: REPRESENTATIVE corner (Hz) of the mean removal of a measured torque reference: as the load cell's, so
#: the slowest engine order at idle (the second order at 600 rpm, 20 Hz) passes unchanged.
REFERENCE_HIGH_PASS_HZ = 0.5
#: Largest stroke from a static sensed load, m per kN of load (a twentieth of the 1 mm stroke limit).
STATIC_STROKE_LIMIT_M_PER_KN = 0.05e-3
#: Largest stroke from the static torque :data:`STATIC_TORQUE_NM`, m.
TORQUE_STROKE_LIMIT_M = 0.05e-3
#: Static torque (N m) of the torque stroke figure: a representative mean engine torque.
STATIC_TORQUE_NM = 150.0
#: Largest stroke per 100 N of sensed force below :data:`SLOW_BAND_HZ`, m (road loads and manoeuvres live
#: there; the actuator has no authority below the inertia-track resonance).
SLOW_GAIN_LIMIT_M_PER_100N = 0.2e-3
#: Top of the slow band (Hz) of the slow-gain figure.
SLOW_BAND_HZ = 5.0


def _high_pass(f_hz):
    wc = 2 * np.pi * f_hz
    return control.ss([[-wc]], [[1.0]], [[-wc]], [[1.0]])  # s / (s + wc)


def _low_pass(f_hz):
    wb = 2 * np.pi * f_hz
    return control.ss([[-wb]], [[wb]], [[1.0]], [[0.0]])  # wb / (s + wb)


def _named(sys, signal):
    if not isinstance(signal, str) or not signal:
        raise ParameterError(f"sensor statespace: 'signal' must be a signal name (text), got {signal!r}")
    sys = control.ss(sys)
    return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=[signal], outputs=[signal],
                      states=[f"sensor_{signal}_x{k}" for k in range(sys.nstates)] or None)


@dataclass(frozen=True)
class LoadCell:
    """A force sensor: piezoelectric (a high-pass, no DC) or strain gauge (passes DC), optionally band-limited."""

    kind: str = "piezoelectric"
    """``"piezoelectric"`` (charge amplifier: first-order high-pass) or ``"strain_gauge"`` (passes DC)."""
    high_pass_hz: float | None = None
    """Corner of the charge amplifier's high-pass, Hz (> 0; piezoelectric only; default
    :data:`PIEZO_HIGH_PASS_HZ`)."""
    bandwidth_hz: float | None = None
    """Corner of a first-order low-pass of the cell and its amplifier, Hz (> 0), or ``None`` (ideal)."""

    def __post_init__(self):
        where = type(self).__name__
        check_choice("kind", self.kind, LOAD_CELL_KINDS, where=where)
        if self.kind == "piezoelectric":
            f = PIEZO_HIGH_PASS_HZ if self.high_pass_hz is None else self.high_pass_hz
            object.__setattr__(self, "high_pass_hz", float(check("high_pass_hz", f, shape=(), positive=True,
                                                                 where=where)))
        elif self.high_pass_hz is not None:
            raise ParameterError(f"{where}: parameter 'high_pass_hz' = {self.high_pass_hz!r} violates the rule: a "
                                 "strain-gauge load cell passes DC (no high-pass); use kind = 'piezoelectric'")
        if self.bandwidth_hz is not None:
            b = float(check("bandwidth_hz", self.bandwidth_hz, shape=(), positive=True, where=where))
            if self.high_pass_hz is not None and b <= self.high_pass_hz:
                raise ParameterError(f"{where}: parameter 'bandwidth_hz' = {b:g} violates the rule: must be above "
                                     f"high_pass_hz = {self.high_pass_hz:g}")
            object.__setattr__(self, "bandwidth_hz", b)

    @property
    def passes_dc(self):
        """True for a strain-gauge cell (it measures static loads), False for a piezoelectric one."""
        return self.high_pass_hz is None

    def statespace(self, signal):
        """The cell from the true force to the measured one, a SISO ``control.StateSpace``.

        Parameters
        ----------
        signal : str
            The force's name (input and output label), e.g. ``"transmission_Fr"``.

        Returns
        -------
        control.StateSpace
            ``s / (s + w_c)`` (piezoelectric) or 1 (strain gauge), times ``w_b / (s + w_b)`` with a bandwidth.
        """
        sys = control.ss([], [], [], [[1.0]])
        if self.high_pass_hz is not None:
            sys = _high_pass(self.high_pass_hz)
        if self.bandwidth_hz is not None:
            sys = control.series(sys, _low_pass(self.bandwidth_hz))
        return _named(sys, signal)


@dataclass(frozen=True)
class TorqueReference:
    """A measured torque (or order) reference with its mean removed: a first-order high-pass."""

    high_pass_hz: float = REFERENCE_HIGH_PASS_HZ
    """Corner of the mean removal, Hz (> 0)."""

    kind = "reference"

    def __post_init__(self):
        object.__setattr__(self, "high_pass_hz", float(check("high_pass_hz", self.high_pass_hz, shape=(),
                                                             positive=True, where=type(self).__name__)))

    @property
    def passes_dc(self):
        """False: the mean is removed."""
        return False

    def statespace(self, signal):
        """The reference from the true torque to the one the controller receives, ``s / (s + w_c)``.

        Parameters
        ----------
        signal : str
            The reference's name (input and output label), e.g. ``"T"``.

        Returns
        -------
        control.StateSpace
        """
        return _named(_high_pass(self.high_pass_hz), signal)


# ------------------------------------------------------------------ static and slow figures

def _response(sys, s):
    A = np.asarray(sys.A, float).reshape(sys.nstates, sys.nstates)
    B = np.asarray(sys.B, float).reshape(sys.nstates, sys.ninputs)
    C = np.asarray(sys.C, float).reshape(sys.noutputs, sys.nstates)
    D = np.asarray(sys.D, float).reshape(sys.noutputs, sys.ninputs)
    if not A.size:
        return np.repeat(D[:, :, None].astype(complex), len(s), axis=2)
    out = np.empty((sys.noutputs, sys.ninputs, len(s)), complex)
    eye = np.eye(A.shape[0])
    for k, sk in enumerate(s):
        out[:, :, k] = C @ np.linalg.solve(sk * eye - A, B) + D
    return out


def _verdict(value, limit):
    if not np.isfinite(value):
        return "not computable"
    return "within" if value <= limit else f"EXCEEDS it by {(value - limit) * 1e3:.3g} mm"


def static_figures(result, *, torque_nm=STATIC_TORQUE_NM, slow_band_hz=SLOW_BAND_HZ, points=200):
    """What static and slow signals make the actuator do, through the design's sensors and loop.

    A sensed load ``F`` (a static weight, a road load) is an offset on the true force at the sensor;
    the controller sees it through its sensor and the loop answers with
    ``u = (I - K G_yu)^-1 K H F`` (``docs/theory.md#sensors``).  The stroke is the actuator displacement
    output of the device (``<mount>_x_A``), else the command.  A static torque acts on the plant (the
    sensors see the forces it makes) and, when the controller measures it, through the reference model.

    Parameters
    ----------
    result : DesignResult
        A design on a named plant (``generalized_plant.plant`` set).
    torque_nm : float
        Static torque of the torque figure (N m).
    slow_band_hz : float
        Top of the slow band (Hz).
    points : int
        Points of the log grid of the slow band (0.01 Hz up, and 0 Hz).

    Returns
    -------
    dict
        ``static_stroke_m_per_kn`` (per measured force), ``torque_stroke_m`` (at ``torque_nm``),
        ``slow_gain_m_per_100n`` and ``slow_gain_hz`` (per measured force, the largest below
        ``slow_band_hz``), the limits, ``within`` (every figure within its limit), ``stroke_output`` and
        ``lines`` (the figures in words).
    """
    gp = result.generalized_plant
    plant = getattr(gp, "plant", None)
    if plant is None:
        return dict(lines=["static figures: not computable for a partitioned generalized plant (no named plant)"])
    torque_nm = check("torque_nm", torque_nm, shape=(), positive=True, where="static_figures")
    slow_band_hz = check("slow_band_hz", slow_band_hz, shape=(), positive=True, where="static_figures")
    K = result.controller
    sensors = dict(getattr(gp, "sensors", {}) or {})
    p_in, p_out = list(plant.input_labels), list(plant.output_labels)
    u = list(gp.u)
    device = result.device
    strokes = dict(getattr(device, "stroke_outputs", {}) or {}) if device is not None else {}
    stroke_out = [strokes.get(a) for a in u]
    f = np.concatenate([[0.0], np.geomspace(min(0.01, slow_band_hz / 10), slow_band_hz, int(points))])
    s = 2j * np.pi * f
    P = _response(plant, s)
    Kf = _response(K, s)  # (ncon, nmeas, f)
    meas = list(K.input_labels)
    H = np.ones((len(meas), len(f)), complex)
    for r, m in enumerate(meas):
        if m in sensors:
            H[r] = _response(sensors[m], s)[0, 0]
    iu = [p_in.index(a) for a in u]
    # what the controller measures, per plant input: G_y(u) (sensed), G_y(T)
    Gyu = np.zeros((len(meas), len(u), len(f)), complex)
    for r, m in enumerate(meas):
        if m in p_out:
            Gyu[r] = P[p_out.index(m)][iu] * H[r][None, :]

    def stroke(cmd):
        """Stroke (per actuator) from commands (ncon, f): through the plant's displacement outputs."""
        out = np.empty_like(cmd)
        for j, name in enumerate(stroke_out):
            out[j] = cmd[j] if name is None else np.sum(P[p_out.index(name)][iu] * cmd, axis=0)
        return out

    def loop_answer(excitation):
        """Commands from a sensed excitation (nmeas, f): u = (I - K G_yu)^-1 K e."""
        cmd = np.empty((len(u), len(f)), complex)
        for k in range(len(f)):
            E = np.eye(len(u)) - Kf[:, :, k] @ Gyu[:, :, k]
            cmd[:, k] = np.linalg.solve(E, Kf[:, :, k] @ excitation[:, k])
        return cmd

    out = dict(stroke_output=[n or a for n, a in zip(stroke_out, u)], static_stroke_m_per_kn={},
               slow_gain_m_per_100n={}, slow_gain_hz={}, torque_nm=float(torque_nm),
               static_stroke_limit_m_per_kn=STATIC_STROKE_LIMIT_M_PER_KN, torque_stroke_limit_m=TORQUE_STROKE_LIMIT_M,
               slow_gain_limit_m_per_100n=SLOW_GAIN_LIMIT_M_PER_100N, slow_band_hz=float(slow_band_hz),
               sensors={m: ("sensor model" if m in sensors else "ideal (passes DC)") for m in meas})
    lines = []
    ok = True
    for r, m in enumerate(meas):
        if m not in p_out:
            continue
        e = np.zeros((len(meas), len(f)), complex)
        e[r] = H[r]
        x = np.max(np.abs(stroke(loop_answer(e))), axis=0)  # per N of sensed force
        dc, k = float(x[0]) * 1e3, int(np.argmax(x))
        slow = float(x[k]) * 100.0
        out["static_stroke_m_per_kn"][m] = dc
        out["slow_gain_m_per_100n"][m] = slow
        out["slow_gain_hz"][m] = float(f[k])
        ok &= dc <= STATIC_STROKE_LIMIT_M_PER_KN and slow <= SLOW_GAIN_LIMIT_M_PER_100N
        lines.append(f"static sensed load on {m}: {dc * 1e3:.3g} mm per kN "
                     f"(limit {STATIC_STROKE_LIMIT_M_PER_KN * 1e3:g} mm): {_verdict(dc, STATIC_STROKE_LIMIT_M_PER_KN)}")
        lines.append(f"slow force on {m}: up to {slow * 1e3:.3g} mm per 100 N below {slow_band_hz:g} Hz "
                     f"(at {f[k]:.3g} Hz; limit {SLOW_GAIN_LIMIT_M_PER_100N * 1e3:g} mm): "
                     f"{_verdict(slow, SLOW_GAIN_LIMIT_M_PER_100N)}")
    if "T" in p_in and "T" not in u:
        iT = p_in.index("T")
        e = np.zeros((len(meas), 1), complex)
        for r, m in enumerate(meas):
            e[r, 0] = (P[p_out.index(m), iT, 0] * H[r, 0]) if m in p_out else (H[r, 0] if m == "T" else 0.0)
        Kf0, Gyu0 = Kf[:, :, :1], Gyu[:, :, :1]
        cmd = np.linalg.solve(np.eye(len(u)) - Kf0[:, :, 0] @ Gyu0[:, :, 0], Kf0[:, :, 0] @ e[:, 0])
        x = np.abs(np.array([cmd[j] if n is None else np.sum(P[p_out.index(n)][iu, 0] * cmd)
                             for j, n in enumerate(stroke_out)]))
        ts = float(np.max(x)) * torque_nm
        out["torque_stroke_m"] = ts
        ok &= ts <= TORQUE_STROKE_LIMIT_M
        lines.append(f"static torque {torque_nm:g} N m: {ts * 1e3:.3g} mm of stroke commanded "
                     f"(limit {TORQUE_STROKE_LIMIT_M * 1e3:g} mm): {_verdict(ts, TORQUE_STROKE_LIMIT_M)}")
    out["within"] = bool(ok)
    out["lines"] = lines
    return out
