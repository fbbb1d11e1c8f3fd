"""The combined time-domain check of a feedback loop in the car: static weight, torque step, road bump, engine order.

A feedback controller that looks good in the frequency domain can still be
unusable in the car: a load cell that passes DC shows it the static mount
forces, a torque step and a road bump show it forces in a band where the
actuator has little authority, and the command it computes then runs into the
actuator's stroke.  :func:`simulate_loads` runs the sampled closed loop through
one :class:`LoadScenario` that applies them together:

* the **static weight** (and the static torque): the powertrain rests on its
  mounts; the linear plant is about this equilibrium, so the weight acts on the
  loop only through the load cells, which add their DC gain times the static
  mount force to what they measure (a DC-passing strain-gauge cell shows all of
  it, a high-pass piezoelectric cell none), and through the static fluid
  pressure and actuator force the limits start from;
* a **torque step** about the crank axis (200 N m);
* a **road bump**: a vertical base acceleration pulse (0.5 g, 1-cosine, 50 ms),
  applied in the frame of the rigid base as the inertial force ``-m a_b`` on
  the powertrain at its centre of gravity (the plant's wrench inputs);
* an **engine order**: order 2 of :func:`~activemount.active.inline_four` at
  900 rpm with its torque amplitude.

The plant is discretised exactly (zero-order hold on the command, which the
actuator holds between samples; first-order hold on the disturbances, as in
:mod:`activemount.active.feedforward.common`); the controller is a discrete
state-space system (a continuous one is discretised by Tustin's rule and given
a one-sample computation delay); the measured outputs pass through the load
cells' dynamics.  The command is clipped at every sample by a list of
:class:`CommandLimit` (the stroke through the actuator's DC gain; the actuator
force through the monitored signals), and the controller state is kept
consistent with the clipped command by the observer (conditioning) form of
anti-windup, ``x+ = A x + B y + L (u_clipped - u)`` with ``L`` from
:func:`anti_windup_gain`.  The result, :class:`LoadResponse`, holds the time
response with named signals, the peak stroke against its limit, the time spent
at a limit, the lowest absolute fluid pressure against the vapour pressure and
a verdict in words.

``docs/theory.md`` ("The time-domain check in the car") gives the equations and
the sources (Hanus, Kinnaert and Henrotte 1987; Walgama and Sternby 1990;
Astrom and Rundqwist 1989; Kothare et al. 1994).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .._threads import one_blas_thread
from ..errors import ParameterError, ShapeError, SizeLimitError, SolverError
from ..mounts.nonlinear import P_ATM
from ..results import Result, json_safe
from ..system.assembly import STANDARD_GRAVITY
from ..system.model import WRENCH_INPUTS
from ..validation import check
from .engine import inline_four, order_frequency_hz
from .limits import actuator_limits, force_outputs

__all__ = [
    "LoadScenario",
    "CommandLimit",
    "LoadResponse",
    "command_limits",
    "anti_windup_gain",
    "discrete_controller",
    "simulate_loads",
    "load_check",
    "DEFAULT_SAMPLE_RATE_HZ",
    "MAX_LOAD_SAMPLES",
    "ANTI_WINDUP_RATIO",
]

#: Default sample rate of the controller, Hz: 2 kHz, 67 samples per cycle of the 30 Hz order at 900 rpm
#: and 40 per cycle at the 50 Hz top of the design band.
DEFAULT_SAMPLE_RATE_HZ = 2000.0

#: Most samples of one simulation (``t_end_s * sample_rate_hz + 1``): 10 s at 20 kHz.  The loop is
#: stepped sample by sample (the clipping is not linear), so time and memory grow with it.
MAX_LOAD_SAMPLES = 200_000

#: Default ratio ``epsilon`` of the anti-windup gain's design: the clipped part of the command is treated as
#: sensor noise of ``epsilon`` times the controller's peak gain (see :func:`anti_windup_gain`).
ANTI_WINDUP_RATIO = 0.1

#: Relative tolerance of "at a limit": a clipped command within this of the bound counts as limited.
_AT_LIMIT_RTOL = 1e-9

#: Parts of a :class:`LoadScenario` (:meth:`LoadScenario.only`).
PARTS = ("static", "torque_step", "bump", "order")


# ----------------------------------------------------------------------------- scenario
@dataclass(frozen=True)
class LoadScenario:
    """The loads of the combined time-domain check, applied together (see the module docstring).

    Each part can be switched off (an amplitude of 0, ``static_weight=False``);
    :meth:`only` keeps some parts.  The defaults are REPRESENTATIVE: a 200 N m
    step of the reaction torque (a gear change or tip-in), a 0.5 g road bump of
    50 ms (a pothole or a speed bump taken briskly) and the idle-range order 2
    of the representative inline four at 900 rpm.

    Examples
    --------
    >>> s = LoadScenario()
    >>> s.torque_step_nm, s.bump_peak_g, s.order, s.rpm
    (200.0, 0.5, 2.0, 900.0)
    >>> round(s.order_amplitude_nm, 1), s.order_frequency_hz
    (107.0, 30.0)
    >>> s.only("bump").torque_step_nm, s.only("bump").static_weight
    (0.0, False)
    """

    static_weight: bool = True
    """True: the load cells see the static mount forces of the weight and the static torque (through their DC
    gain); False: the cells are zeroed at rest (the static offsets are taken out of the measurement)."""
    static_torque_nm: float = 150.0
    """Static reaction torque about the crank axis, N m (with the weight: the static mount forces, fluid pressure
    and actuator force)."""
    torque_step_nm: float = 200.0
    """Height of the reaction-torque step about the crank axis, N m (0: none)."""
    t_step_s: float = 0.1
    """Time of the torque step, s."""
    bump_peak_g: float = 0.5
    """Peak vertical base acceleration of the road bump, in units of standard gravity (9.81 m/s^2; 0: none)."""
    bump_duration_s: float = 0.05
    """Duration of the bump's 1-cosine acceleration pulse, s."""
    t_bump_s: float = 0.6
    """Start of the bump, s."""
    order: float = 2.0
    """Engine order of the order torque."""
    rpm: float = 900.0
    """Engine speed of the order torque, rpm."""
    order_torque_nm: float | None = None
    """Amplitude of the order torque, N m (0: none); ``None``: that of :func:`~activemount.active.inline_four`
    at :attr:`order` and :attr:`rpm`."""
    t_end_s: float = 1.2
    """Length of the run, s."""

    def __post_init__(self):
        where = "LoadScenario"
        if not isinstance(self.static_weight, (bool, np.bool_)):
            raise ParameterError(f"{where}: parameter 'static_weight' = {self.static_weight!r} violates the rule: "
                                 "must be true or false")
        object.__setattr__(self, "static_weight", bool(self.static_weight))
        object.__setattr__(self, "static_torque_nm", check("static_torque_nm", self.static_torque_nm, shape=(),
                                                           where=where))
        object.__setattr__(self, "t_end_s", check("t_end_s", self.t_end_s, shape=(), positive=True, where=where))
        for name in ("torque_step_nm", "bump_peak_g"):
            object.__setattr__(self, name, check(name, getattr(self, name), shape=(), nonnegative=True, where=where))
        for name in ("t_step_s", "t_bump_s"):
            object.__setattr__(self, name, check(name, getattr(self, name), shape=(), nonnegative=True,
                                                 upper=self.t_end_s, where=where))
        object.__setattr__(self, "bump_duration_s", check("bump_duration_s", self.bump_duration_s, shape=(),
                                                          positive=True, upper=self.t_end_s, where=where))
        object.__setattr__(self, "order", check("order", self.order, shape=(), positive=True, where=where))
        object.__setattr__(self, "rpm", check("rpm", self.rpm, shape=(), positive=True, where=where))
        if self.order_torque_nm is not None:
            object.__setattr__(self, "order_torque_nm", check("order_torque_nm", self.order_torque_nm, shape=(),
                                                              nonnegative=True, where=where))
        if self.bump_peak_g > 0 and self.t_bump_s + self.bump_duration_s > self.t_end_s:
            raise ParameterError(f"{where}: the bump (t_bump_s = {self.t_bump_s:g} s, bump_duration_s = "
                                 f"{self.bump_duration_s:g} s) violates the rule: must end by t_end_s = "
                                 f"{self.t_end_s:g} s")
        if self.bump_peak_g > 10.0:
            raise ParameterError(f"{where}: parameter 'bump_peak_g' = {self.bump_peak_g:g} violates the rule: "
                                 "must be at most 10 g (a road input, not a crash)")

    @property
    def order_amplitude_nm(self):
        """Amplitude of the order torque, N m (:attr:`order_torque_nm`, or the inline four's)."""
        if self.order_torque_nm is not None:
            return self.order_torque_nm
        return float(inline_four().amplitude_nm(self.order, self.rpm))

    @property
    def order_frequency_hz(self):
        """Frequency of the order torque, Hz (``order * rpm / 60``)."""
        return float(order_frequency_hz(self.order, self.rpm))

    def only(self, *parts):
        """The same scenario with only ``parts`` kept (of ``"static"``, ``"torque_step"``, ``"bump"``, ``"order"``).

        Parameters
        ----------
        *parts : str
            The parts to keep.

        Returns
        -------
        LoadScenario
        """
        bad = [p for p in parts if p not in PARTS]
        if bad:
            raise ParameterError(f"LoadScenario.only: unknown part(s) {bad}; the parts are {', '.join(PARTS)}")
        off = dict(static=dict(static_weight=False), torque_step=dict(torque_step_nm=0.0),
                   bump=dict(bump_peak_g=0.0), order=dict(order_torque_nm=0.0))
        changes = {}
        for p in PARTS:
            if p not in parts:
                changes.update(off[p])
        if "order" in parts and self.order_torque_nm is None:
            changes["order_torque_nm"] = self.order_amplitude_nm
        return dataclasses.replace(self, **changes)

    def torque_nm(self, t_s):
        """Dynamic reaction torque about the crank axis (N m) at ``t_s``: the step plus the order (a sine from 0)."""
        t = np.asarray(t_s, dtype=float)
        step = np.where(t >= self.t_step_s, self.torque_step_nm, 0.0)
        return step + self.order_amplitude_nm * np.sin(2 * np.pi * self.order_frequency_hz * t)

    def bump_acceleration_m_s2(self, t_s):
        """Vertical base acceleration (m/s^2, up) at ``t_s``: ``a_0 (1 - cos(2 pi (t - t_b) / tau)) / 2`` in it."""
        t = np.asarray(t_s, dtype=float)
        a0 = self.bump_peak_g * _G_STANDARD
        tau = (t - self.t_bump_s) / self.bump_duration_s
        inside = (tau >= 0) & (tau <= 1)
        return np.where(inside, 0.5 * a0 * (1 - np.cos(2 * np.pi * np.clip(tau, 0, 1))), 0.0)

    def to_dict(self):
        """JSON data: the fields, the order's amplitude and frequency."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d.update(order_amplitude_nm=self.order_amplitude_nm, order_frequency_hz=self.order_frequency_hz)
        return json_safe(d)

    def describe(self):
        """The scenario in one line of words."""
        parts = []
        if self.static_weight:
            parts.append(f"static weight and {self.static_torque_nm:g} N m static torque")
        if self.torque_step_nm > 0:
            parts.append(f"{self.torque_step_nm:g} N m torque step at {self.t_step_s:g} s")
        if self.bump_peak_g > 0:
            parts.append(f"{self.bump_peak_g:g} g bump of {1e3 * self.bump_duration_s:g} ms at {self.t_bump_s:g} s")
        if self.order_amplitude_nm > 0:
            parts.append(f"order {self.order:g} at {self.rpm:g} rpm ({self.order_amplitude_nm:.4g} N m, "
                         f"{self.order_frequency_hz:.4g} Hz)")
        return ", ".join(parts) or "no load"


_G_STANDARD = float(np.linalg.norm(STANDARD_GRAVITY))


# ----------------------------------------------------------------------------- limits of the command
@dataclass(frozen=True)
class CommandLimit:
    """One limit of one actuator command: ``|offset + sum_i c_i y_i + g u| <= limit`` at every sample.

    ``y_i`` are plant outputs at the sample (with the new command applied: a
    feedthrough ``D_i`` from the command adds ``c_i D_i u``), ``u`` the command
    (m).  The stroke limit is ``|g u| <= S`` with ``g`` the actuator's DC gain
    ``x_A / u``; the actuator force is ``|F_static + c_x x_A + c_p p| <=
    F_max``.  The command is clipped to the interval where every limit of its
    input holds; a later actuator model (a current limit) adds one more entry.
    """

    input: str
    """Plant input of the command (``<mount>_u``)."""
    kind: str
    """What is limited, in words (``"stroke"``, ``"actuator force"``)."""
    limit: float
    """The bound, in :attr:`unit` (> 0)."""
    unit: str
    """Unit of the limited quantity (``"m"``, ``"N"``)."""
    command_gain: float = 0.0
    """``g``: the limited quantity per m of command outside the plant outputs (the stroke: the actuator's DC gain)."""
    outputs: tuple = ()
    """Plant outputs ``y_i`` the limited quantity is made of."""
    coefficients: tuple = ()
    """``c_i``, one per output, in :attr:`unit` per unit of the output."""
    offset: float = 0.0
    """Static value of the limited quantity, in :attr:`unit` (the actuator force under the static load)."""

    def __post_init__(self):
        where = f"CommandLimit({self.input!r}, {self.kind!r})"
        object.__setattr__(self, "limit", check("limit", self.limit, shape=(), positive=True, where=where))
        object.__setattr__(self, "command_gain", check("command_gain", self.command_gain, shape=(), where=where))
        object.__setattr__(self, "offset", check("offset", self.offset, shape=(), where=where))
        outs, cs = tuple(self.outputs), tuple(float(c) for c in self.coefficients)
        if len(outs) != len(cs):
            raise ShapeError(f"{where}: {len(outs)} outputs and {len(cs)} coefficients; give one coefficient per "
                             "output")
        if not np.all(np.isfinite(cs)):
            raise ParameterError(f"{where}: parameter 'coefficients' = {cs} violates the rule: must be finite")
        object.__setattr__(self, "outputs", outs)
        object.__setattr__(self, "coefficients", cs)

    def to_dict(self):
        """JSON data: the fields."""
        return json_safe({f.name: getattr(self, f.name) for f in dataclasses.fields(self)})


def command_limits(system, limits="device", *, static_torque_nm=0.0):
    """The :class:`CommandLimit` list of every actuator of a system: its stroke and its actuator force.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount.
    limits : "device", None or dict
        As for :func:`~activemount.active.actuator_limits`.
    static_torque_nm : float
        Static reaction torque (N m) of the static actuator force.

    Returns
    -------
    limits : list of CommandLimit
        The stroke through the actuator's DC gain; the actuator force where its
        coefficients ``c_x, c_p`` do not depend on frequency (the hydraulic
        mount's piston, ``A_A p_1``).
    notes : list of str
        Limits that cannot be applied sample by sample, in words.
    """
    lims = actuator_limits(system, limits, static_torque_nm=static_torque_nm)
    out, notes = [], []
    for lim, (_, e) in zip(lims, system.active_inputs, strict=True):
        el = system.elements[e]
        if lim.stroke_limit_m is not None:
            gain = float(np.real(el.actuator.transfer(0.0)))
            out.append(CommandLimit(input=lim.input, kind="stroke", limit=lim.stroke_limit_m, unit="m",
                                    command_gain=gain))
        if lim.force_limit_n is not None:
            rows = _force_rows(el, lim)
            if rows is None:
                notes.append(f"{lim.input}: the actuator force of a {type(el).__name__} depends on frequency "
                             f"(internal states); its {lim.force_limit_n:.4g} N limit is checked in the frequency "
                             "domain only, not clipped here")
                continue
            out.append(CommandLimit(input=lim.input, kind="actuator force", limit=lim.force_limit_n, unit="N",
                                    outputs=rows[0], coefficients=rows[1], offset=lim.static_force_n))
    return out, notes


def _force_rows(element, lim):
    """``(outputs, coefficients)`` of the actuator force ``c_x x_A + c_p p`` when ``c_x, c_p`` are constants.

    ``None`` when they depend on frequency (the force is then a dynamic output of internal states).
    """
    f = np.array([0.0, 1.0, 10.0, 100.0, 1000.0])
    c_x, c_p = element.actuator_force_coefficients(f)
    for c in (c_x, c_p):
        if np.ptp(np.abs(c)) > 1e-9 * (np.max(np.abs(c)) + 1e-300) or np.any(np.imag(c) != 0):
            return None
    outs, cs = [lim.stroke_output], [float(c_x[0].real)]
    if lim.pressure_output is not None:
        outs.append(lim.pressure_output)
        cs.append(float(c_p[0].real))
    return tuple(outs), tuple(cs)


# ----------------------------------------------------------------------------- controller
def _abcd(sys):
    return tuple(np.atleast_2d(np.asarray(M, dtype=float)) for M in (sys.A, sys.B, sys.C, sys.D))


def discrete_controller(controller, sample_rate_hz, *, delay_samples=1, method="tustin"):
    """A continuous controller as the sampled controller the loop runs: discretised, with a computation delay.

    Parameters
    ----------
    controller : control.StateSpace
        Continuous (``dt = 0``), ``u = K y`` (positive feedback), named inputs and outputs.
    sample_rate_hz : float
        Sample rate, Hz.
    delay_samples : int
        Unit delays (one sample each) on every output, inside the states
        (0: the command is computed in no time).
    method : str
        :func:`control.c2d` method; ``"tustin"`` (the bilinear rule) keeps the
        controller's frequency response up to the warping of frequencies near Nyquist.

    Returns
    -------
    control.StateSpace
        Discrete, ``dt = 1 / sample_rate_hz``, inputs and outputs named as ``controller``'s.
    """
    import control

    fs = check("sample_rate_hz", sample_rate_hz, shape=(), positive=True)
    d = check("delay_samples", delay_samples, shape=(), nonnegative=True, integer=True)
    d = int(d)
    if d > 100:
        raise ParameterError(f"parameter 'delay_samples' = {d} violates the rule: must be at most 100")
    if not isinstance(controller, control.StateSpace) or not controller.isctime(strict=False):
        raise ParameterError("parameter 'controller' violates the rule: must be a continuous control.StateSpace "
                             "(dt = 0)")
    if controller.dt is None:  # a static gain, or a system of either kind: taken as continuous
        controller = control.ss(controller.A, controller.B, controller.C, controller.D, 0,
                                inputs=list(controller.input_labels), outputs=list(controller.output_labels),
                                name=controller.name)
    Kd = control.c2d(controller, 1.0 / fs, method=method)
    A, B, C, D = _abcd(Kd)
    n, m = A.shape[0], C.shape[0]
    if d > 0:
        # Shift register of d commands: z_1+ = v, z_{i+1}+ = z_i, u = z_d (v the undelayed command).
        nd = d * m
        Ad = np.zeros((nd, nd))
        Ad[m:, :-m] = np.eye(nd - m)
        Bd = np.zeros((nd, m))
        Bd[:m] = np.eye(m)
        Cd = np.zeros((m, nd))
        Cd[:, -m:] = np.eye(m)
        A = np.block([[A, np.zeros((n, nd))], [Bd @ C, Ad]])
        B = np.vstack([B, Bd @ D])
        C = np.hstack([np.zeros((m, n)), Cd])
        D = np.zeros_like(D)
    return control.ss(A, B, C, D, 1.0 / fs, inputs=list(controller.input_labels),
                      outputs=list(controller.output_labels), name=f"{controller.name} (sampled)")


def anti_windup_gain(controller, *, ratio=ANTI_WINDUP_RATIO):
    """Gain ``L`` of the observer (conditioning) form of anti-windup: ``x+ = A x + B y + L (u_clipped - u)``.

    The controller's state is corrected by the part of its command that the
    actuator did not deliver, so it stays the state of a controller whose output
    is the applied command.  ``L`` is the Kalman gain of the controller seen as
    a system driven by sensor noise ``v`` on its input, ``x+ = A x + B v``,
    ``u = C x + D v``, observed through its output (Walgama and Sternby 1990:
    the conditioning technique is an observer), with the noise covariance
    ``B B^T`` (and ``B D^T``, ``D D^T + (ratio ||K||)^2``): for an invertible
    ``D`` and ``ratio -> 0`` it is the conditioning of Hanus, Kinnaert and
    Henrotte (1987), ``L = B D^-1``; for a strictly proper controller (a
    computation delay) it stays defined.  ``A - L C`` is stable whatever the
    controller, so a controller held at a limit cannot run away.

    Parameters
    ----------
    controller : control.StateSpace
        Discrete controller.
    ratio : float
        ``epsilon > 0``: the weight of the command's own noise, relative to the
        controller's peak gain ``||K||`` from 1e-3 of the Nyquist frequency to it.  Smaller: the state is
        pulled harder to the applied command.

    Returns
    -------
    ndarray (n_states, n_outputs)
    """
    import scipy.linalg

    eps = check("ratio", ratio, shape=(), positive=True)
    if controller.isctime(strict=True):
        raise ParameterError("anti_windup_gain: parameter 'controller' violates the rule: must be discrete (dt > 0)")
    A, B, C, D = _abcd(controller)
    n = A.shape[0]
    if n == 0:
        return np.zeros((0, C.shape[0]))
    peak = _peak_gain(A, B, C, D)
    Q = B @ B.T
    Q = Q + 1e-9 * max(np.trace(Q) / n, 1e-300) * np.eye(n)
    R = D @ D.T + (eps * peak) ** 2 * np.eye(C.shape[0])
    S = B @ D.T
    try:
        P = scipy.linalg.solve_discrete_are(A.T, C.T, Q, R, s=S)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise SolverError(f"anti_windup_gain: the filter Riccati equation of the controller has no stabilising "
                          f"solution ({exc})") from None
    L = np.linalg.solve((C @ P @ C.T + R).T, (A @ P @ C.T + S).T).T
    rho = float(np.max(np.abs(np.linalg.eigvals(A - L @ C))))
    if not rho < 1.0:
        raise SolverError(f"anti_windup_gain: A - L C has spectral radius {rho:.6g} >= 1; the anti-windup "
                          "observer is not stable")
    return L


def _peak_gain(A, B, C, D, n_freq=400):
    """Largest singular value of a discrete system's frequency response from 1e-3 of Nyquist to Nyquist.

    The grid starts above 0 so that an integrating controller has a finite scale (its gain at 1 Hz for 2 kHz).
    """
    w = np.geomspace(1e-3, 1.0, n_freq) * np.pi
    n = A.shape[0]
    peak = 0.0
    for z in np.exp(1j * w):
        try:
            H = C @ np.linalg.solve(z * np.eye(n) - A, B) + D
        except np.linalg.LinAlgError:  # a pole on the grid
            continue
        peak = max(peak, float(np.linalg.norm(H, 2)))
    return peak if 0 < peak < np.inf else 1.0


# ----------------------------------------------------------------------------- sensors
def _sensor_ss(sensor, signal):
    """A SISO state space of a load cell from the true to the measured signal (``None``: an ideal cell)."""
    import control

    if sensor is None:
        return control.ss([], [], [], [[1.0]])
    if hasattr(sensor, "statespace") and not isinstance(sensor, control.LTI):
        sensor = sensor.statespace(signal)
    if isinstance(sensor, control.TransferFunction):
        sensor = control.ss(sensor)
    if not isinstance(sensor, control.StateSpace) or sensor.ninputs != 1 or sensor.noutputs != 1:
        raise ParameterError(f"sensors[{signal!r}] = {sensor!r:.80} violates the rule: must be a SISO "
                             "control.StateSpace or TransferFunction (true signal -> measured signal), or an object "
                             "with statespace(signal)")
    if not sensor.isctime(strict=False) or (sensor.dt not in (0, None)):
        raise ParameterError(f"sensors[{signal!r}]: must be continuous (dt = 0): the cell's dynamics are "
                             "discretised with the plant")
    A = np.asarray(sensor.A, float)
    if A.size and np.max(np.linalg.eigvals(A).real) >= 0:
        raise ParameterError(f"sensors[{signal!r}]: the sensor's poles must be stable (an integrating or unstable "
                             "cell has no static reading)")
    return sensor


def _sensor_map(sensors, measured):
    if sensors is None or isinstance(sensors, dict):
        sensors = dict(sensors or {})
        bad = sorted(set(sensors) - set(measured))
        if bad:
            raise ParameterError(f"sensors: {bad} are not measured by the controller (it measures "
                                 f"{', '.join(measured)})")
        return {y: _sensor_ss(sensors.get(y), y) for y in measured}
    return {y: _sensor_ss(sensors, y) for y in measured}


def _dc(sys):
    A, B, C, D = _abcd(sys)
    if A.size == 0:
        return D
    return D - C @ np.linalg.solve(A, B)


# ----------------------------------------------------------------------------- discretisation
def _mixed_hold(A, Bw, Bu, T):
    """Exact discretisation, first-order hold on ``w`` and zero-order hold on ``u``, from one matrix exponential.

    With ``Phi = e^{A T}``, ``G_u = int_0^T e^{A s} ds B_u``,
    ``G1 = int_0^T e^{A s} ds B_w`` and ``G2 = int_0^T e^{A s} (T - s) / T ds B_w``,
    the state ``xi = x - G2 w`` obeys ``xi+ = Phi xi + (G1 + (Phi - I) G2) w + G_u u``
    (``y = C xi + (D_w + C G2) w + D_u u``).

    Returns
    -------
    Phi, Gw, Gu, G2 : ndarray
    """
    import scipy.linalg

    n, mw, mu = A.shape[0], Bw.shape[1], Bu.shape[1]
    N = n + mu + 2 * mw
    M = np.zeros((N, N))
    M[:n, :n] = A * T
    M[:n, n:n + mu] = Bu * T
    M[:n, n + mu:n + mu + mw] = Bw * T
    M[n + mu:n + mu + mw, n + mu + mw:] = np.eye(mw)
    E = scipy.linalg.expm(M)
    Phi, Gu = E[:n, :n], E[:n, n:n + mu]
    G1, G2 = E[:n, n + mu:n + mu + mw], E[:n, n + mu + mw:]
    return Phi, G1 + (Phi - np.eye(n)) @ G2, Gu, G2


# ----------------------------------------------------------------------------- result
@dataclass(frozen=True, repr=False)
class LoadResponse(Result):
    """The combined time-domain check of one controller: the response, its peaks against the limits, a verdict.

    Signals of :attr:`response` (a :class:`control.TimeResponseData`; changes
    from the static equilibrium unless said otherwise): every transmitted force
    ``<mount>_F<p|q|r>`` (N), per actuator the displacement ``<mount>_x_A`` (m),
    the fluid pressure ``<mount>_p_1`` (Pa gauge, change), the actuator force
    ``<input>_F_A`` (N, with its static value), the command the controller
    computed ``<input>_commanded`` and the command applied after the clipping
    ``<input>`` (m); per measurement ``<y>_measured``, what the controller
    read (the load cell's output, with its DC gain times the static force).
    Inputs: the torque ``T`` (N m) and the bump's inertial force ``f_z`` (N).
    """

    response: object
    """:class:`control.TimeResponseData` of the run."""
    scenario: LoadScenario
    """The loads."""
    limits: tuple
    """:class:`CommandLimit` of every actuator: what the response is checked against (and clipped at)."""
    pressure_limits: tuple
    """``(input, pressure output, static gauge pressure Pa, min absolute pressure limit Pa)`` per actuator with a
    cavitation limit."""
    sample_rate_hz: float
    """Sample rate of the loop, Hz."""
    anti_windup: bool
    """Whether the controller state was conditioned on the clipped command."""
    clipped: bool
    """Whether the command was clipped at :attr:`limits` (False: the linear loop)."""
    sensors: dict
    """Per measurement: ``{"dc_gain": ..., "passes_dc": ..., "order": ...}`` of its load cell."""
    static_measured: dict
    """Per measurement: the static offset the controller read (DC gain of the cell times the static force), N."""
    notes: tuple = ()
    """Words on limits not applied sample by sample."""
    name: str = ""
    """Name of the controller's design."""

    # ----------------------------------------------------------- figures
    def _signal(self, name):
        return np.asarray(self.response.outputs)[list(self.response.output_labels).index(name)]

    @property
    def time_s(self):
        """Sample times, s."""
        return np.asarray(self.response.time)

    @property
    def inputs(self):
        """Actuator inputs, in plant order."""
        return list(dict.fromkeys(lim.input for lim in self.limits)) or list(self._actuators)

    @property
    def _actuators(self):
        return [n[:-len("_commanded")] for n in self.response.output_labels if n.endswith("_commanded")]

    def stroke_limit_m(self, input_name):
        """Stroke limit of an actuator (m), ``None`` when unlimited."""
        for lim in self.limits:
            if lim.input == input_name and lim.kind == "stroke":
                return lim.limit
        return None

    def _stroke_name(self, input_name):
        return input_name[:-2] + "_x_A" if input_name.endswith("_u") else f"{input_name}_x_A"

    @property
    def peak_stroke_m(self):
        """Largest ``|x_A|`` per actuator, m (what the actuator did)."""
        return {a: float(np.max(np.abs(self._signal(self._stroke_name(a))))) for a in self._actuators}

    @property
    def peak_commanded_stroke_m(self):
        """Largest stroke the controller asked for per actuator, m (DC gain times ``|u_commanded|``)."""
        out = {}
        for a in self._actuators:
            g = next((lim.command_gain for lim in self.limits if lim.input == a and lim.kind == "stroke"), 1.0)
            out[a] = float(np.max(np.abs(g * self._signal(f"{a}_commanded"))))
        return out

    def saturated(self, input_name):
        """Boolean per sample: the applied command differs from the computed one (a limit is active)."""
        u = self._signal(f"{input_name}_commanded")
        v = self._signal(input_name)
        scale = max(float(np.max(np.abs(u))), 1e-300)
        return np.abs(u - v) > _AT_LIMIT_RTOL * scale

    @property
    def saturated_time_s(self):
        """Time each actuator spent at a limit, s."""
        return {a: float(np.count_nonzero(self.saturated(a)) / self.sample_rate_hz) for a in self._actuators}

    def absolute_pressure_pa(self, input_name):
        """Absolute fluid pressure next to an actuator at each sample, Pa (``P_ATM + static + change``)."""
        for a, po, p0, _ in self.pressure_limits:
            if a == input_name:
                return P_ATM + p0 + self._signal(po)
        raise ParameterError(f"absolute_pressure_pa: actuator {input_name!r} has no cavitation limit")

    @property
    def min_absolute_pressure_pa(self):
        """Lowest absolute fluid pressure per actuator with a cavitation limit, Pa (``P_ATM + static + change``)."""
        return {a: float(P_ATM + p0 + np.min(self._signal(po))) for a, po, p0, _ in self.pressure_limits}

    @property
    def peak_actuator_force_n(self):
        """Largest ``|F_A|`` per actuator, N (static included); NaN where the force has no constant coefficients."""
        out = {}
        for a in self._actuators:
            F = self._signal(f"{a}_F_A")
            out[a] = float(np.max(np.abs(F))) if np.all(np.isfinite(F)) else math.nan
        return out

    def _force_limit(self, a):
        return next((lim.limit for lim in self.limits if lim.input == a and lim.kind == "actuator force"), None)

    @property
    def violations(self):
        """Every limit the controller ran into or the response broke, in words (empty: every limit holds)."""
        out = []
        for a in self._actuators:
            S = self.stroke_limit_m(a)
            asked = self.peak_commanded_stroke_m[a]
            did = self.peak_stroke_m[a]
            ts = self.saturated_time_s[a]
            if self.clipped and S is not None and asked > S * (1 + 1e-9):
                out.append(f"{a}: the controller commands up to {1e3 * asked:.3g} mm of stroke against the "
                           f"{1e3 * S:.3g} mm limit; the command is clipped ({ts:.3g} s at a limit, "
                           f"{100 * ts / self.scenario.t_end_s:.3g} % of the run)")
            elif ts > 0:
                out.append(f"{a}: the command is clipped at a limit for {ts:.3g} s")
            if S is not None and did > S * (1 + 1e-6):
                out.append(f"{a}: stroke {1e3 * did:.3g} mm exceeds the {1e3 * S:.3g} mm limit"
                           + ("" if self.clipped else " (the command is not clipped: the linear loop)"))
            F = self._force_limit(a)
            if F is not None and self.peak_actuator_force_n[a] > F * (1 + 1e-6):  # NaN: not computed, no flag
                out.append(f"{a}: actuator force {self.peak_actuator_force_n[a]:.4g} N exceeds the {F:.4g} N limit")
        for a, _, _, pmin in self.pressure_limits:
            p = self.min_absolute_pressure_pa[a]
            if p < pmin:
                out.append(f"{a}: the fluid cavitates: absolute pressure down to {p / 1e3:.3g} kPa, below the "
                           f"{pmin / 1e3:.3g} kPa vapour pressure")
        return out

    @property
    def within_limits(self):
        """True when the controller never asked for more than a limit allows and the fluid does not cavitate."""
        return not self.violations

    @property
    def verdict(self):
        """The check in words: within the limits, or which limit is reached and how it was handled."""
        who = self.name or "the controller"
        if self.within_limits:
            return f"{who}: every limit holds under {self.scenario.describe()} (peak stroke {self._stroke_words()})"
        how = ("the command clipped with anti-windup" if self.anti_windup else
               "the command clipped WITHOUT anti-windup") if self.clipped else "the command NOT clipped"
        return f"{who}: a LIMIT IS REACHED under {self.scenario.describe()}: " + "; ".join(self.violations) + \
            f" ({how})"

    def _stroke_words(self):
        words = []
        for a, s in self.peak_stroke_m.items():
            S = self.stroke_limit_m(a)
            words.append(f"{a} {1e3 * s:.3g} mm" + ("" if S is None else f" of {1e3 * S:.3g} mm"))
        return ", ".join(words)

    def recovery_time_s(self, reference, *, after_s, signals=None, fraction=0.05):
        """Time after ``after_s`` until the forces stay within ``fraction`` of a reference response (s).

        The error at each sample is the Euclidean norm over ``signals`` of the
        difference to ``reference`` (the same loop unclipped, say), measured
        against the largest norm of the reference's signals over the run.

        Parameters
        ----------
        reference : LoadResponse
            On the same time grid.
        after_s : float
            Start of the count, s (the end of the load that saturated the actuator).
        signals : sequence of str, optional
            Outputs compared; default every transmitted force ``<mount>_F<p|q|r>``.
        fraction : float
            Band around the reference, relative to its peak (0 < fraction < 1).

        Returns
        -------
        float
            0 when the error is within the band from ``after_s`` on; ``inf`` when it
            does not return within the run.
        """
        t = self.time_s
        if t.shape != reference.time_s.shape or not np.allclose(t, reference.time_s):
            raise ParameterError("recovery_time_s: parameter 'reference' violates the rule: must be on the same "
                                 "time grid (the same scenario and sample rate)")
        after = check("after_s", after_s, shape=(), nonnegative=True, upper=float(t[-1]))
        frac = check("fraction", fraction, shape=(), positive=True, upper=1.0)
        names = [n for n in self.response.output_labels if _is_force(n)] if signals is None else list(signals)
        bad = [n for n in names if n not in self.response.output_labels]
        if bad or not names:
            raise ParameterError(f"recovery_time_s: signals {bad or names} are not outputs of the response")
        mine = np.array([self._signal(n) for n in names])
        ref = np.array([reference._signal(n) for n in names])
        err = np.linalg.norm(mine - ref, axis=0)
        peak = float(np.max(np.linalg.norm(ref, axis=0)))
        out = np.flatnonzero((err > frac * peak) & (t >= after))
        if out.size == 0:
            return 0.0
        if out[-1] == t.size - 1:
            return math.inf
        return float(t[out[-1] + 1] - after)

    # ----------------------------------------------------------- protocol
    def to_dict(self):
        """JSON data: the settings, the peaks against the limits, the violations and the verdict (no time series)."""
        return json_safe(dict(
            name=self.name, scenario=self.scenario.to_dict(), sample_rate_hz=self.sample_rate_hz,
            anti_windup=self.anti_windup, sensors=self.sensors, static_measured_n=self.static_measured,
            limits=[lim.to_dict() for lim in self.limits], peak_stroke_m=self.peak_stroke_m,
            peak_commanded_stroke_m=self.peak_commanded_stroke_m, saturated_time_s=self.saturated_time_s,
            peak_actuator_force_n=self.peak_actuator_force_n, min_absolute_pressure_pa=self.min_absolute_pressure_pa,
            min_pressure_limit_pa={a: p for a, _, _, p in self.pressure_limits},
            violations=self.violations, within_limits=self.within_limits, verdict=self.verdict,
            notes=list(self.notes)))

    def _display_facts(self):
        return [(None, self.name or "load check"), ("peak stroke", self._stroke_words()),
                (None, "within the limits" if self.within_limits else "a limit is reached")]

    def summary(self):
        """The scenario, the peaks against the limits and the verdict."""
        lines = [f"time-domain load check of {self.name or 'the controller'}: {self.scenario.describe()}, "
                 f"{self.scenario.t_end_s:g} s at {self.sample_rate_hz:g} Hz, "
                 + ("with" if self.anti_windup else "without") + " anti-windup"]
        for y, d in self.sensors.items():
            lines.append(f"  load cell {y}: DC gain {d['dc_gain']:.3g} ("
                         + ("passes DC" if d["passes_dc"] else "blocks DC")
                         + f"), static reading {self.static_measured[y]:.4g} N")
        for a in self._actuators:
            S = self.stroke_limit_m(a)
            cap = "unlimited" if S is None else f"limit {1e3 * S:.3g} mm"
            lines.append(f"  {a}: stroke up to {1e3 * self.peak_stroke_m[a]:.3g} mm ({cap}), commanded up to "
                         f"{1e3 * self.peak_commanded_stroke_m[a]:.3g} mm, {self.saturated_time_s[a]:.3g} s at a limit")
            F = self._force_limit(a)
            lines.append(f"    actuator force up to {self.peak_actuator_force_n[a]:.4g} N"
                         + ("" if F is None else f" (limit {F:.4g} N)"))
        for a, _, _, pmin in self.pressure_limits:
            lines.append(f"    lowest absolute pressure {self.min_absolute_pressure_pa[a] / 1e3:.4g} kPa "
                         f"(vapour pressure {pmin / 1e3:.3g} kPa)")
        lines += [f"  note: {n}" for n in self.notes]
        lines.append("  " + self.verdict)
        return "\n".join(lines)

    def plot(self, ax=None, title=None):
        """Stroke against its limit with the clipped intervals shaded, the measured forces, the fluid pressure."""
        from ..plotting.loads import plot_load_response

        return plot_load_response(self, ax=ax, title=title)


# ----------------------------------------------------------------------------- simulation
def _is_force(name):
    """A transmitted-force output ``<mount>_F<p|q|r>``."""
    return len(name) > 3 and name[-3:-1] == "_F" and name[-1] in "pqr"


def _controller_of(controller):
    """The state-space controller of a ``DesignResult`` (its sampled implementation if it has one) or itself."""
    import control

    if isinstance(controller, control.LTI):
        return controller, ""
    impl = getattr(controller, "implementation", None)
    if isinstance(impl, control.StateSpace):
        return impl, getattr(controller, "name", "") or ""
    K = getattr(controller, "controller", None)
    if isinstance(K, control.StateSpace):
        return K, getattr(controller, "name", "") or ""
    raise ParameterError(f"parameter 'controller' = {controller!r:.80} violates the rule: must be a control.StateSpace "
                         "(u = K y, positive feedback, named signals) or a DesignResult")


@one_blas_thread
def simulate_loads(system, controller, scenario=None, *, sensors=None, sample_rate_hz=None, delay_samples=1,
                   anti_windup=True, anti_windup_ratio=ANTI_WINDUP_RATIO, limits="device", clip=True,
                   method="tustin"):
    """The sampled closed loop under a :class:`LoadScenario`, the command clipped at the actuator's limits.

    Parameters
    ----------
    system : MountingSystem
        The plant's system, with at least one active mount and a rigid base.
    controller : control.StateSpace or DesignResult
        ``u = K y`` (positive feedback), inputs named as plant outputs (the
        measurements), outputs as actuator inputs.  A discrete controller is run
        as it is (its ``dt`` is the sample period); a continuous one is
        discretised by :func:`discrete_controller` (``method``, ``delay_samples``).
        A ``DesignResult`` gives its ``implementation`` when it has one, else its
        ``controller``.
    scenario : LoadScenario, optional
        Default :class:`LoadScenario` ``()``.
    sensors : dict, SISO system or object, optional
        Load-cell dynamics, per measurement (``{name: sensor}``, missing: ideal)
        or one for every measurement: a SISO continuous ``control.StateSpace``
        or ``TransferFunction`` from the true to the measured force, or an
        object with ``statespace(signal)``.  ``None``: ideal cells (pass DC).
    sample_rate_hz : float, optional
        Of a continuous controller; default :data:`DEFAULT_SAMPLE_RATE_HZ` (a
        discrete controller's own rate otherwise).
    delay_samples : int
        Computation delay of a continuous controller, samples.
    anti_windup : bool
        Condition the controller state on the clipped command (:func:`anti_windup_gain`).
    anti_windup_ratio : float
        ``ratio`` of :func:`anti_windup_gain`.
    limits : "device", None or dict
        The limits the command is clipped at and the response is checked
        against, as for :func:`~activemount.active.actuator_limits`.
    clip : bool
        Clip the command at the limits (False: the linear loop, still checked
        against them).
    method : str
        :func:`control.c2d` method for a continuous controller.

    Returns
    -------
    LoadResponse

    Raises
    ------
    SizeLimitError
        When ``t_end_s * sample_rate_hz + 1`` exceeds :data:`MAX_LOAD_SAMPLES`.
    ParameterError
        For signal names the plant does not have, a compliant base, or a
        controller sampled at another rate than ``sample_rate_hz``.
    """
    import control

    scenario = LoadScenario() if scenario is None else scenario
    if not isinstance(scenario, LoadScenario):
        raise ParameterError(f"parameter 'scenario' = {scenario!r:.80} violates the rule: must be a LoadScenario")
    if not isinstance(anti_windup, (bool, np.bool_)):
        raise ParameterError(f"parameter 'anti_windup' = {anti_windup!r} violates the rule: must be true or false")
    if not system.active_inputs:
        raise ParameterError(f"system {system.name!r} has no active mount: no actuator to command")
    if system.ndof != 6:
        raise ParameterError(f"system {system.name!r} has a compliant base ({system.ndof} degrees of freedom): the "
                             "bump's inertial force on the base masses is not a plant input; give the system on a "
                             "rigid base")
    K, name = _controller_of(controller)
    if isinstance(K, control.TransferFunction):
        raise ParameterError("parameter 'controller' violates the rule: must be a control.StateSpace with named "
                             "signals (a transfer function has no signal names the plant knows)")
    if K.isctime(strict=False):
        fs = DEFAULT_SAMPLE_RATE_HZ if sample_rate_hz is None else check("sample_rate_hz", sample_rate_hz, shape=(),
                                                                         positive=True)
        Kd = discrete_controller(K, fs, delay_samples=delay_samples, method=method)
    else:
        if K.dt is True or K.dt is None:
            raise ParameterError("parameter 'controller' violates the rule: a discrete controller must have a "
                                 "numeric sample period dt")
        fs = 1.0 / float(K.dt)
        if sample_rate_hz is not None and abs(check("sample_rate_hz", sample_rate_hz, shape=(), positive=True) - fs) \
                > 1e-9 * fs:
            raise ParameterError(f"parameter 'sample_rate_hz' = {sample_rate_hz:g} violates the rule: must be the "
                                 f"discrete controller's own rate 1/dt = {fs:g} Hz (or left out)")
        Kd = K
    if fs > 1e6:
        raise ParameterError(f"sample rate {fs:g} Hz violates the rule: must be at most 1 MHz")
    N = math.floor(scenario.t_end_s * fs + 1e-9) + 1
    if N > MAX_LOAD_SAMPLES:
        raise SizeLimitError(f"t_end_s * sample_rate_hz = {scenario.t_end_s:g} s x {fs:g} Hz gives {N} samples, "
                             f"more than MAX_LOAD_SAMPLES = {MAX_LOAD_SAMPLES}; shorten the run or lower the rate")
    T = 1.0 / fs

    P = system.plant(wrench_inputs=True)
    p_in, p_out = list(P.input_labels), list(P.output_labels)
    meas, acts = list(Kd.input_labels), list(Kd.output_labels)
    refs = [y for y in meas if y not in p_out and y == "T"]
    if refs:  # a measured reference (two-degree-of-freedom designs): the torque itself, an output of the plant
        import control

        A0, B0, C0, D0 = _abcd(P)
        Dr = np.zeros((len(refs), B0.shape[1]))
        for r, y in enumerate(refs):
            Dr[r, p_in.index(y)] = 1.0
        P = control.ss(A0, B0, np.vstack([C0, np.zeros((len(refs), A0.shape[0]))]), np.vstack([D0, Dr]),
                       inputs=p_in, outputs=p_out + refs)
        p_out = list(P.output_labels)
    actuators = [n for n, _ in system.active_inputs]
    for y in meas:
        if y not in p_out:
            raise ParameterError(f"controller input {y!r} is not a plant output of system {system.name!r}")
    for a in acts:
        if a not in actuators:
            raise ParameterError(f"controller output {a!r} is not an actuator input of system {system.name!r} "
                                 f"(actuators: {', '.join(actuators)})")
    sens = _sensor_map(sensors, meas)

    # ---- static state: the mount forces of the weight and the static torque (plant DC gain), what the cells read
    A, B, C, D = _abcd(P)
    w_names = ["T", *WRENCH_INPUTS]
    iw = [p_in.index(n) for n in w_names]
    iu = [p_in.index(a) for a in acts]
    G0 = D - C @ np.linalg.solve(A, B)
    w_static = np.zeros(len(w_names))
    w_static[0] = scenario.static_torque_nm
    w_static[1:4] = system.powertrain.mass * np.asarray(STANDARD_GRAVITY)
    y_static = G0[:, iw] @ w_static
    static_measured = {}
    for y in meas:
        g = float(_dc(sens[y])[0, 0])
        static_measured[y] = g * float(y_static[p_out.index(y)]) if scenario.static_weight else 0.0

    # ---- limits (the physical static pressure and actuator force, whatever the cells read)
    if not isinstance(clip, (bool, np.bool_)):
        raise ParameterError(f"parameter 'clip' = {clip!r} violates the rule: must be true or false")
    lims, notes = command_limits(system, limits, static_torque_nm=scenario.static_torque_nm)
    lims = [lim for lim in lims if lim.input in acts]
    clipped = lims if clip else []
    alims = actuator_limits(system, limits, static_torque_nm=scenario.static_torque_nm)
    pressure_limits = tuple((lim.input, lim.pressure_output, lim.static_pressure_pa, lim.min_pressure_limit_pa)
                            for lim in alims if lim.input in acts and lim.min_pressure_limit_pa is not None
                            and lim.pressure_output is not None)
    force_of = {}  # the actuator force's rows (the static force with it), whether limited or not
    for lim, (_, e) in zip(alims, system.active_inputs, strict=True):
        rows = _force_rows(system.elements[e], lim)
        if rows is not None:
            force_of[lim.input] = (rows, lim.static_force_n)

    # ---- continuous augmented plant: plant outputs kept, then the cells' outputs; inputs w (T, wrench), u
    rows_keep = force_outputs(system) + [lim.stroke_output for lim in alims] + \
        [lim.pressure_output for lim in alims if lim.pressure_output is not None]
    rows_keep = list(dict.fromkeys(r for r in rows_keep if r))
    iy = [p_out.index(n) for n in rows_keep]
    blocks = []
    Cs_rows, Ds_rows = [], []
    for y in meas:
        As, Bs, Cs, Ds = _abcd(sens[y])
        blocks.append((As, Bs, Cs, Ds, p_out.index(y)))
    nx = A.shape[0] + sum(b[0].shape[0] for b in blocks)
    Aa = np.zeros((nx, nx))
    Aa[:A.shape[0], :A.shape[0]] = A
    Bin = B[:, iw + iu]
    Ba = np.zeros((nx, Bin.shape[1]))
    Ba[:A.shape[0]] = Bin
    off = A.shape[0]
    for As, Bs, Cs, Ds, j in blocks:
        k = As.shape[0]
        Aa[off:off + k, off:off + k] = As
        Aa[off:off + k, :A.shape[0]] = Bs @ C[j:j + 1]
        Ba[off:off + k] = Bs @ D[j:j + 1, iw + iu]
        row_C = np.zeros(nx)
        row_C[:A.shape[0]] = (Ds @ C[j:j + 1])[0]
        row_C[off:off + k] = Cs[0]
        Cs_rows.append(row_C)
        Ds_rows.append((Ds @ D[j:j + 1, iw + iu])[0])
        off += k
    Ca = np.vstack([np.hstack([C[iy], np.zeros((len(iy), nx - A.shape[0]))])] + ([np.array(Cs_rows)] if meas else []))
    Da = np.vstack([D[np.ix_(iy, iw + iu)]] + ([np.array(Ds_rows)] if meas else []))
    nw = len(iw)
    Phi, Gw, Gu, G2 = _mixed_hold(Aa, Ba[:, :nw], Ba[:, nw:], T)
    Cw = Da[:, :nw] + Ca @ G2
    Cu = Da[:, nw:]

    # ---- disturbances on the sample grid
    t = np.arange(N) * T
    w = np.zeros((N, nw))
    w[:, 0] = scenario.torque_nm(t)
    w[:, 3] = -system.powertrain.mass * scenario.bump_acceleration_m_s2(t)  # f_z: -m a_b in the base's frame

    # ---- controller and anti-windup
    Ac, Bc, Cc, Dc = _abcd(Kd)
    nc = Ac.shape[0]
    if Bc.size == 0:
        Bc = np.zeros((nc, len(meas)))
    if Cc.size == 0:
        Cc = np.zeros((len(acts), nc))
    aw = bool(anti_windup) and bool(clipped) and nc > 0
    L = anti_windup_gain(Kd, ratio=anti_windup_ratio) if aw else np.zeros((nc, len(acts)))
    y_off = np.array([static_measured[y] for y in meas])

    # ---- the loop
    ny_keep = len(rows_keep)
    m_rows = slice(ny_keep, ny_keep + len(meas))
    rows = {n: i for i, n in enumerate(rows_keep)}
    lim_rows = [(acts.index(lim.input), lim, [rows[o] for o in lim.outputs]) for lim in clipped]
    xi = -G2 @ w[0]
    xc = np.zeros(nc)
    u_prev = np.zeros(len(acts))
    Y = np.empty((N, ny_keep))
    Ym = np.empty((N, len(meas)))
    U = np.empty((N, len(acts)))
    V = np.empty((N, len(acts)))
    for k in range(N):
        free = Ca @ xi + Cw @ w[k]
        y_meas = free[m_rows] + Cu[m_rows] @ u_prev + y_off
        u = Cc @ xc + Dc @ y_meas
        v = u.copy()
        for j in range(len(acts)):
            lo, hi = -np.inf, np.inf
            base = free + Cu @ v  # the outputs with the commands decided so far
            for jj, lim, ri in lim_rows:
                if jj != j:
                    continue
                a = lim.offset + sum(c * (base[r] - Cu[r, j] * v[j]) for c, r in zip(lim.coefficients, ri))
                b = lim.command_gain + sum(c * Cu[r, j] for c, r in zip(lim.coefficients, ri))
                if b == 0.0:
                    continue
                e1, e2 = (-lim.limit - a) / b, (lim.limit - a) / b
                e_lo, e_hi = min(e1, e2), max(e1, e2)
                if e_lo > hi or e_hi < lo:
                    # the limits cannot all hold: keep the earlier ones (the stroke first), nearest to this one
                    lo = hi = hi if e_lo > hi else lo
                else:
                    lo, hi = max(lo, e_lo), min(hi, e_hi)
            v[j] = min(max(v[j], lo), hi)
        Y[k] = free[:ny_keep] + Cu[:ny_keep] @ v
        Ym[k] = y_meas
        U[k], V[k] = u, v
        xc = Ac @ xc + Bc @ y_meas + L @ (v - u)
        xi = Phi @ xi + Gw @ w[k] + Gu @ v
        u_prev = v

    # ---- actuator force (static included) on the samples
    F_A = np.zeros((N, len(acts)))
    for j, a in enumerate(acts):
        if a in force_of:
            (outs_f, cs_f), static_f = force_of[a]
            F_A[:, j] = static_f + sum(c * Y[:, rows[o]] for c, o in zip(cs_f, outs_f, strict=True))
        else:
            F_A[:, j] = np.nan
    out_names = rows_keep + [f"{a}_F_A" for a in acts] + [f"{a}_commanded" for a in acts] + list(acts) + \
        [f"{y}_measured" for y in meas]
    outs = np.vstack([Y.T, F_A.T, U.T, V.T, Ym.T])
    resp = control.TimeResponseData(t, outs, inputs=np.vstack([w[:, 0], w[:, 3]]), output_labels=out_names,
                                    input_labels=["T", "f_z"], title=f"load check: {scenario.describe()}",
                                    sysname=system.name)
    sensor_info = {y: dict(dc_gain=float(_dc(sens[y])[0, 0]), passes_dc=bool(abs(_dc(sens[y])[0, 0]) > 1e-6),
                           order=int(sens[y].nstates)) for y in meas}
    return LoadResponse(response=resp, scenario=scenario, limits=tuple(lims), pressure_limits=pressure_limits,
                        sample_rate_hz=float(fs), anti_windup=aw, clipped=bool(clipped), sensors=sensor_info,
                        static_measured=static_measured, notes=tuple(notes), name=name)


def load_check(design, *, scenario=None, sensors=None, anti_windup=True, sample_rate_hz=None):
    """The default time-domain load check of a design, for the study and ``activemount design``.

    Parameters
    ----------
    design : DesignResult
        With the device of a system's plant attached (``design.device``, as
        :func:`activemount.io.design.run_design` gives it).
    scenario : LoadScenario, optional
        Default :class:`LoadScenario` ``()`` (static weight, 200 N m step,
        0.5 g bump, order 2 at 900 rpm).
    sensors : optional
        As for :func:`simulate_loads`; default the design's own sensor models (the loop as built), ideal cells
        (which pass DC) for a design without them.
    anti_windup : bool
        As for :func:`simulate_loads`.
    sample_rate_hz : float, optional
        As for :func:`simulate_loads`.

    Returns
    -------
    LoadResponse
    """
    device = getattr(design, "device", None)
    system = getattr(device, "system", None)
    if system is None:
        raise ParameterError(f"load_check: design {getattr(design, 'name', design)!r:.80} has no system device "
                             "attached (run it from a design file with plant = 'system')")
    scenario = LoadScenario() if scenario is None else scenario
    if sensors is None:
        sensors = dict(getattr(getattr(design, "generalized_plant", None), "sensors", None) or {}) or None
    return simulate_loads(system, design, scenario, sensors=sensors, anti_windup=anti_windup,
                          sample_rate_hz=sample_rate_hz)
