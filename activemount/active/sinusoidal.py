"""Sinusoidal actuator input: the forces it leaves, and the one result shape of every sinusoidal input.

The actuators are driven at the excitation frequency with a constant
amplitude and phase, ``x_A(t) = X_A e^{j(omega t + phi_A)}``, ``phi_A``
measured from the torque ``T(t) = T_0 e^{j omega t}``.  At each frequency the
transmitted forces are linear in the complex command amplitudes::

    F(omega) = H_T(omega) T_0 + H_u(omega) U

with ``H_T``, ``H_u`` the plant FRFs from the torque and from the actuator
commands.  :func:`sinusoidal_response` evaluates a user-chosen input;
:mod:`activemount.active.optimum` finds the best one within the limits.  Both
return a :class:`SinusoidalInputResult`, checked against the device limits
(:mod:`activemount.active.limits`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..deprecation import deprecated_alias, renamed_keywords, warn_renamed
from ..errors import ParameterError, ShapeError
from ..mounts.elements import as_f_hz
from ..results import Result, json_safe
from ..validation import check
from .limits import (
    ActuatorCheck,
    _build_check,
    _fmt_amplitude,
    _fmt_len,
    actuator_limits,
    force_outputs,
)

__all__ = [
    "SinusoidalInputResult",
    "sinusoidal_response",
]

# ----------------------------------------------------------------------------- discs
def _ratio_db(passive, active):
    """``10 log10(passive / active)`` with ``active`` floored at ``eps^2 passive`` (cancellation to round-off)."""
    passive = np.maximum(passive, 1e-300)
    return 10 * np.log10(passive / np.maximum(active, np.finfo(float).eps ** 2 * passive))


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
    caps_db: dict = dataclasses.field(default_factory=dict)
    """Output -> cap (dB) the optimum honoured: ``|F_k| <= 10^(cap/20) |F_k,passive|`` at every frequency."""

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
        return None if not self.limits else self.limits[0].stroke_limit_m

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
    def path_ratio_db(self):
        """``20 log10(|F_active| / |F_passive|)`` per output and frequency (dB; + = more force on that path)."""
        return -_ratio_db(np.abs(self.forces_passive) ** 2, np.abs(self.forces_active) ** 2)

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
            check=None if self.check is None else self.check.to_dict(), caps_db=dict(self.caps_db),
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
        elif all(lim.stroke_limit_m is None and lim.force_limit_n is None and lim.min_pressure_limit_pa is None
                 for lim in self.limits):
            lines.append("  unconstrained optimum (limits=None)")
        ratio = self.path_ratio_db
        for name, cap in self.caps_db.items():
            i = self.outputs.index(name)
            k = int(np.argmax(ratio[i]))
            lines.append(f"  cap on {name} ({cap:+g} dB): largest ratio to passive {ratio[i, k]:+.2f} dB at "
                         f"{f[k]:.4g} Hz")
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
        from ..plotting.sinusoidal import plot_sinusoidal_input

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
