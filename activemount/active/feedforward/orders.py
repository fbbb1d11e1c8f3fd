"""Engine orders against speed: the order sweep (passive, bound, feedforward, feedback) and the engine-order job.

:func:`order_sweep` evaluates, for every order of an engine and every speed,
the passive force, the stroke-limited bound, the harmonic FxLMS steady state
and optionally a feedback controller's loop; :func:`run_engine_orders` adds
time-domain FxLMS runs at fixed speeds and through a run-up (the job of the
``activemount control`` command).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ...errors import ParameterError
from ...results import Result, json_safe
from ...validation import check
from ..engine import Engine, SpeedProfile
from ..optimum import least_squares_bound
from .common import _errors
from .fxlms import simulate_fxlms
from .harmonic import harmonic_fxlms

__all__ = [
    "order_sweep",
    "OrderSweepResult",
    "EngineOrderResult",
    "run_engine_orders",
]

# ----------------------------------------------------------------------------- order sweep
@dataclass(frozen=True)
class OrderSweepResult(Result):
    """Forces against engine speed per order: passive, the bound, filtered-x LMS and a feedback loop.

    Arrays of the error cost (sum of ``|F|^2``, N^2) are ``(n_orders, n_speed)``.
    """

    rpm: np.ndarray
    """Engine speeds, rpm."""
    orders: tuple
    """Engine orders."""
    outputs: list
    """Force outputs."""
    harmonic: tuple
    """One :class:`HarmonicFxLMSResult` per order (its ``bound`` is the stroke-limited bound)."""
    bound_device: tuple
    """One :class:`~activemount.active.SinusoidalInputResult` per order: the bound within every device limit."""
    feedback: tuple | None = None
    """Per order, the feedback loop's complex forces ``(n_outputs, n_speed)`` and commands, or ``None``."""
    feedback_name: str = ""
    """Label of the feedback controller."""

    def costs(self, k):
        """``{"passive", "bound (stroke)", "bound (device)", "FxLMS", "feedback"}`` -> cost per speed of order k."""
        h = self.harmonic[k]
        out = {"passive": h.cost_passive, "bound (stroke)": h.bound.cost_active,
               "bound (device)": self.bound_device[k].cost_active, "FxLMS": h.cost_active}
        if self.feedback is not None:
            out["feedback"] = np.sum(np.abs(self.feedback[k][0]) ** 2, axis=0)
        return out

    def to_dict(self):
        """JSON data: per order, the costs in dB re 1 N^2 and the strokes."""
        orders = []
        for k, n in enumerate(self.orders):
            h = self.harmonic[k]
            d = {name: 10 * np.log10(np.maximum(c, 1e-300)) for name, c in self.costs(k).items()}
            orders.append(dict(order=n, f_hz=h.f_hz, torque_nm=h.torque_nm, cost_db=d,
                               stroke_fxlms_m=np.abs(h.x_A), stroke_bound_m=h.bound.X_A,
                               stroke_limit_m=[lim.stroke_limit_m for lim in h.check.limits],
                               violations_fxlms=h.check.violations,
                               feedback_stroke_m=None if self.feedback is None else np.abs(self.feedback[k][1])))
        return json_safe(dict(rpm=self.rpm, orders=list(self.orders), outputs=self.outputs, per_order=orders,
                              feedback=self.feedback_name or None))

    def summary(self):
        """Per order: mean reduction of each strategy over the speeds."""
        lines = [f"order sweep {self.rpm.min():.0f}-{self.rpm.max():.0f} rpm ({self.rpm.size} speeds), outputs "
                 f"{', '.join(self.outputs)}"]
        for k, n in enumerate(self.orders):
            c = self.costs(k)
            p = c.pop("passive")
            parts = []
            for name, v in c.items():
                with np.errstate(invalid="ignore"):
                    r = 10 * np.log10(np.nansum(p) / np.nansum(v)) if np.all(np.isfinite(v)) else float("nan")
                parts.append(f"{name} {r:.2f} dB")
            lines.append(f"  order {n:g}: reduction over the speeds " + ", ".join(parts))
            lines += [f"    {s}" for s in self.harmonic[k].summary().splitlines()[1:]]
        return "\n".join(lines)

    def plot(self, ax=None, order=None):
        """Force against engine speed (and stroke against its limit); see :func:`plotting.feedforward.plot_orders`."""
        from ...plotting.feedforward import plot_orders

        return plot_orders(self, ax=ax, order=order)


def _feedback_loop(system, controller, f, errs, A):
    """Closed-loop forces and commands of a controller ``u = K y`` (signals named after the plant's).

    A design result is closed as it is built and judged, by its own evaluation
    (:meth:`~activemount.synthesis.DesignResult.evaluate`: the design's sensor models and, with a discrete
    implementation, the sampled-data loop).  A plain ``control.StateSpace`` is closed here on the system's
    frequency responses: ``y`` are plant outputs (sensors) or the torque ``T`` itself (a measured reference,
    the two-degree-of-freedom designs), whose row is the torque amplitude, untouched by ``u``.
    """
    if hasattr(controller, "evaluate") and hasattr(controller, "generalized_plant"):
        ev = controller.evaluate(f_hz=f, outputs=list(errs), inputs=["T"], input_amplitude={"T": 1.0}, device=None)
        return ev.closed_loop[:, 0, :] * A, ev.actuator[:, 0, :] * A
    K = controller
    ys, us = list(K.input_labels), list(K.output_labels)
    plant_in = system.input_names
    known_out = system.output_names()
    for s in ys:
        if s not in known_out and s != "T":
            raise ParameterError(f"controller input {s!r} is not a plant output (nor the torque T, a measured "
                                 "reference)")
    for s in us:
        if s not in plant_in or s == "T":
            raise ParameterError(f"controller output {s!r} is not an actuator input of the plant ({plant_in[1:]})")
    sensed = [s for s in ys if s != "T"]
    frd = system.frf(f, outputs=errs + sensed, inputs=["T"] + us, method="direct")
    H = np.asarray(frd.frdata)
    ne = len(errs)
    rows = {s: H[ne + i] for i, s in enumerate(sensed)}
    ref = np.zeros((1 + len(us), f.size), complex)
    ref[0] = 1.0  # y = T: one per unit torque, no path from the commands
    Hy = np.stack([rows.get(s, ref) for s in ys]) if ys else np.zeros((0, 1 + len(us), f.size), complex)
    Kf = np.asarray(K(2j * np.pi * f)).reshape(len(us), len(ys), f.size)
    F = np.empty((ne, f.size), complex)
    U = np.empty((len(us), f.size), complex)
    for k in range(f.size):
        Hyt, Hyu = Hy[:, 0, k], Hy[:, 1:, k]
        Kk = Kf[:, :, k]
        u = np.linalg.solve(np.eye(len(us)) - Kk @ Hyu, Kk @ Hyt) * A[k]
        F[:, k] = H[:ne, 0, k] * A[k] + H[:ne, 1:, k] @ u
        U[:, k] = u
    return F, U


def order_sweep(system, engine, rpm, *, orders=None, outputs=None, limits="device", secondary_path_error_deg=0.0,
                leakage=0.0, controller=None, controller_name=None, static_torque_nm=0.0):
    """Forces against engine speed for each engine order: passive, bounds, filtered-x LMS, feedback.

    Parameters
    ----------
    system : MountingSystem
    engine : Engine or float
        The excitation (a number: that torque amplitude, N m, for every order and speed).
    rpm : array_like
        Engine speeds, rpm.
    orders : sequence of float, optional
        Default: the engine's orders (order 2 for a number).
    outputs : list of str, optional
        Force outputs (default every transmitted force).
    limits : "device", None or dict
        Actuator limits (see :func:`~activemount.active.limits.actuator_limits`).
    secondary_path_error_deg, leakage : float
        Of the filtered-x LMS (:func:`harmonic_fxlms`).
    controller : control.StateSpace or DesignResult, optional
        A controller ``u = K y`` whose inputs are plant outputs (or the torque
        ``T``, a measured reference) and outputs actuator inputs (a design's
        ``controller``).
    controller_name : str, optional
    static_torque_nm : float

    Returns
    -------
    OrderSweepResult
    """
    if isinstance(engine, Engine):
        ords = engine.order_numbers if orders is None else tuple(orders)
    else:
        check("engine", engine, shape=(), positive=True)
        ords = (2.0,) if orders is None else tuple(orders)
    errs = _errors(system, outputs)
    harm, dev, fb = [], [], []
    for n in ords:
        h = harmonic_fxlms(system, rpm, order=n, torque_nm=engine, outputs=errs, limits=limits,
                           secondary_path_error_deg=secondary_path_error_deg, leakage=leakage,
                           static_torque_nm=static_torque_nm)
        harm.append(h)
        dev.append(least_squares_bound(system, h.f_hz, outputs=errs, torque_nm=h.torque_nm, limits=limits,
                                       static_torque_nm=static_torque_nm))
        if controller is not None:
            fb.append(_feedback_loop(system, controller, h.f_hz, errs, h.torque_nm))
    name = controller_name or (getattr(controller, "name", "") if controller is not None else "")
    return OrderSweepResult(rpm=harm[0].rpm, orders=tuple(float(n) for n in ords), outputs=errs, harmonic=tuple(harm),
                            bound_device=tuple(dev), feedback=tuple(fb) if controller is not None else None,
                            feedback_name=str(name or "feedback"))


# ----------------------------------------------------------------------------- the whole job
@dataclass(frozen=True)
class EngineOrderResult(Result):
    """Engine-order control: the order sweep and a simulated filtered-x LMS run (:func:`run_engine_orders`)."""

    sweep: OrderSweepResult
    """Passive, bounds and the harmonic filtered-x LMS against speed, per order."""
    response: object
    """The simulated run (:func:`simulate_fxlms`), ``None`` when not simulated."""
    order: float
    """The order of the simulated run."""
    simulated_s: float
    """Simulated time, s."""
    wall_time_s: float
    """Computation time of the simulation, s."""

    @property
    def speed_ratio(self):
        """Simulated time over computation time (how many times faster than real time)."""
        return self.simulated_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")

    def _track(self, cycles=8):
        info = self.response.fxlms
        tm, A = info.track(self.response, info.errors, cycles=cycles)
        rpm = np.interp(tm, np.asarray(self.response.time), info.rpm)
        _, X = info.track(self.response, [lim.stroke_output for lim in info.limits], cycles=cycles)
        return rpm, np.sum(np.abs(A) ** 2, axis=0), np.abs(X)

    def to_dict(self):
        """JSON data: the sweep, the run's settings and its order track."""
        out = dict(sweep=self.sweep.to_dict(), order=self.order)
        if self.response is not None:
            rpm, cost, X = self._track()
            out.update(fxlms=self.response.fxlms.to_dict(), simulated_s=self.simulated_s,
                       wall_time_s=self.wall_time_s, speed_ratio=self.speed_ratio,
                       track=dict(rpm=rpm, cost_db=10 * np.log10(np.maximum(cost, 1e-300)), stroke_m=X))
        return json_safe(out)

    def summary(self):
        """The sweep's summary and the simulated run in words."""
        lines = [self.sweep.summary()]
        if self.response is not None:
            info = self.response.fxlms
            rpm, cost, X = self._track()
            k = [abs(n - self.order) < 1e-12 for n in self.sweep.orders].index(True)
            harm = self.sweep.harmonic[k]
            c_h = np.interp(rpm, harm.rpm, harm.cost_active)
            gap = 10 * np.log10(cost / c_h)
            lines.append(f"simulated filtered-x LMS, order {self.order:g}: {self.simulated_s:.3g} s in "
                         f"{self.wall_time_s:.3g} s ({self.speed_ratio:.0f} times faster than real time)")
            lines += ["  " + t.strip() for t in info.summary().splitlines()[1:]]
            lines.append(f"  order track against the harmonic steady state: {np.min(gap):+.2f} to "
                         f"{np.max(gap):+.2f} dB (median {np.median(gap):+.2f} dB; positive = above it, e.g. "
                         "lagging a fast run-up)")
            for j, lim in enumerate(info.limits):
                cap = "unlimited" if lim.stroke_limit_m is None else f"limit {lim.stroke_limit_m * 1e3:g} mm"
                lines.append(f"  {lim.input}: largest stroke {np.max(X[j]) * 1e3:.3g} mm ({cap})")
        return "\n".join(lines)

    def plot(self, ax=None):
        """Force and stroke against speed (run-up) or the convergence in time (steady speed)."""
        from ...plotting.feedforward import plot_fxlms, plot_fxlms_run_up, plot_orders

        if self.response is None:
            return plot_orders(self.sweep, ax=ax, order=self.order)
        if self.response.fxlms.rpm.min() == self.response.fxlms.rpm.max():
            return plot_fxlms(self.response, ax=ax)
        return plot_fxlms_run_up(self.response, self.sweep, ax=ax)


def run_engine_orders(system, engine, rpm, *, orders=None, outputs=None, sweep_rpm=None, limits="device",
                      simulate=True, static_torque_nm=0.0, controller=None, **fxlms):
    """Engine-order control of a system: an order sweep and a simulated filtered-x LMS run of the first order.

    Parameters
    ----------
    system : MountingSystem
    engine : Engine or float
        Excitation (see :func:`order_sweep`).
    rpm : float, (t, rpm) or SpeedProfile
        Speed of the simulated run.
    orders : sequence of float, optional
        Orders of the sweep (default the engine's); the run controls the first.
    outputs : list of str, optional
        Force outputs (error signals).
    sweep_rpm : array_like, optional
        Speeds of the sweep (default 109 speeds over the run's range, or the steady speed).
    limits : "device", None or dict
    simulate : bool
        Also run :func:`simulate_fxlms`.
    static_torque_nm : float
    controller : control.StateSpace, optional
        A feedback controller for the sweep (:func:`order_sweep`).
    **fxlms
        ``step_size``, ``leakage``, ``secondary_path_error_deg``, ``sample_rate_hz``, ... of the run
        (the sweep's harmonic version uses the same phase error and leakage).

    Returns
    -------
    EngineOrderResult
    """
    prof = SpeedProfile.coerce(rpm, fxlms.pop("t_end_s", None))
    if sweep_rpm is None:
        sweep_rpm = [prof.rpm_min] if prof.is_steady else np.linspace(prof.rpm_min, prof.rpm_max, 109)
    if isinstance(engine, Engine):
        ords = tuple(orders) if orders is not None else engine.order_numbers
    else:
        ords = tuple(orders) if orders is not None else (2.0,)
    sw = order_sweep(system, engine, sweep_rpm, orders=ords, outputs=outputs, limits=limits,
                     secondary_path_error_deg=fxlms.get("secondary_path_error_deg", 0.0),
                     leakage=fxlms.get("leakage", 0.0), controller=controller, static_torque_nm=static_torque_nm)
    resp, wall = None, 0.0
    if simulate:
        t0 = time.perf_counter()
        resp = simulate_fxlms(system, prof, order=ords[0], torque_nm=engine, outputs=sw.outputs, limits=limits,
                              static_torque_nm=static_torque_nm, **fxlms)
        wall = time.perf_counter() - t0
    return EngineOrderResult(sweep=sw, response=resp, order=float(ords[0]), simulated_s=prof.duration_s,
                             wall_time_s=wall)
