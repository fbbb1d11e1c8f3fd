"""Engine-order control specification files (``activemount control CONTROL.toml``).

Format::

    system = "../systems/powertrain_1active_3passive.toml"   # relative to this file
    outputs = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]   # error signals (plant outputs)
    orders = [2.0]                   # optional: orders of the sweep (default the engine's); the run controls the first
    static_torque_nm = 0.0           # optional: static torque for the static fluid pressure (N m)

    [engine]                         # the excitation; or a top-level torque_nm = 100.0 (every order, every speed)
    preset = "inline_four"           # the representative 1.8 l inline four (docs/theory.md#engine-orders)
    # or explicit tables:
    # cylinders = 4
    # strokes = 4
    # [[engine.orders]]
    # order = 2.0
    # rpm = [600.0, 6000.0]
    # amplitude_nm = [120.0, 700.0]

    [speed]                          # one of:
    run_up_rpm = [600.0, 6000.0]     #   a linear run-up over duration_s
    duration_s = 10.0
    # rpm = 900.0                    #   a steady speed for t_end_s (default 2 s)
    # t_end_s = 3.0
    # t_s = [0.0, 5.0, 10.0]         #   a profile (times increasing, speeds > 0)
    # rpm = [800.0, 3000.0, 1500.0]

    [fxlms]                          # optional: the filtered-x LMS settings
    step_size = 0.1                  # normalised: time constant 1 / step_size order cycles
    leakage = 0.0
    secondary_path_error_deg = 0.0
    sample_rate_hz = 6400.0          # default 32 samples per cycle of the highest order frequency, >= 1 kHz
    simulate = true                  # false: the harmonic sweep only

    [sweep]                          # optional: speeds of the harmonic order sweep
    points = 109                     # over the speed range (or rpm = [...])

    [limits]                         # optional: overrides of the device limits
    stroke_limit_m = 1.0e-3          # (force_limit_n, cavitation, min_pressure_limit_pa)

Every problem is a :class:`~activemount.errors.SystemFileError` naming the
file, the key, the value and the rule.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..deprecation import take_renamed
from ..errors import SystemFileError
from ._common import take_keys, wrap_errors
from .files import read_toml, resolve_relative
from .system import load_system

__all__ = ["ControlSpec", "load_control_spec", "ENGINE_PRESETS"]

_TOP = ("system", "outputs", "orders", "static_torque_nm", "engine", "torque_nm", "speed", "fxlms", "sweep", "limits",
        "name", "description")
_FXLMS = ("step_size", "leakage", "secondary_path_error_deg", "sample_rate_hz", "block_length", "divergence_ratio",
          "on_divergence", "simulate")
_LIMITS = ("stroke_limit_m", "force_limit_n", "cavitation", "min_pressure_limit_pa")
#: Former keys of the ``[limits]`` table (a limit is named ``*_limit_*``).
_RENAMED_LIMIT_KEYS = dict(stroke_m="stroke_limit_m", peak_force_n="force_limit_n",
                           min_pressure_pa="min_pressure_limit_pa")


def _inline_four():
    from ..active.engine import inline_four

    return inline_four()


#: Named engines of spec files: name -> factory.
ENGINE_PRESETS = {"inline_four": _inline_four}


def _table(data, key, src):
    v = data.get(key, {})
    if not isinstance(v, dict):
        raise SystemFileError(f"{src}: key '{key}' = {v!r:.60} must be a table ([{key}])")
    return v


def _engine(data, src):
    from ..active.engine import Engine, OrderTorque

    if "engine" in data and "torque_nm" in data:
        raise SystemFileError(f"{src}: keys 'engine' and 'torque_nm' both given; give one excitation")
    if "torque_nm" in data:
        v = data["torque_nm"]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            raise SystemFileError(f"{src}: key 'torque_nm' = {v!r} must be a positive torque amplitude (N m)")
        return float(v)
    if "engine" not in data:
        raise SystemFileError(f"{src}: missing key 'engine' (a table) or 'torque_nm' (the excitation)")
    e = _table(data, "engine", src)
    where = f"{src}: key 'engine'"
    if "preset" in e:
        take_keys(e, where, required=("preset",))
        name = e["preset"]
        if name not in ENGINE_PRESETS:
            raise SystemFileError(f"{src}: key 'engine.preset' = {name!r} is not a known engine; known: "
                                  f"{', '.join(sorted(ENGINE_PRESETS))}")
        return ENGINE_PRESETS[name]()
    take_keys(e, where, required=("orders",), optional=("cylinders", "strokes", "even_firing", "name", "description",
                                                        "orders"))
    tabs = e["orders"]
    if not isinstance(tabs, list) or not tabs or not all(isinstance(t, dict) for t in tabs):
        raise SystemFileError(f"{src}: key 'engine.orders' must be an array of tables ([[engine.orders]])")
    orders = []
    for i, t in enumerate(tabs):
        k = f"engine.orders[{i}]"
        take_keys(t, f"{src}: key '{k}'", required=("order", "rpm", "amplitude_nm"))
        orders.append(wrap_errors(src, k, OrderTorque, t["order"], t["rpm"], t["amplitude_nm"]))
    kw = {k: e[k] for k in ("cylinders", "strokes", "even_firing", "name", "description") if k in e}
    return wrap_errors(src, "engine", Engine, orders=tuple(orders), **kw)


def _speed(data, src):
    from ..active.engine import SpeedProfile

    sp = _table(data, "speed", src)
    if not sp:
        raise SystemFileError(f"{src}: missing key 'speed' (a table: run_up_rpm and duration_s, rpm, or t_s and rpm)")
    where = f"{src}: key 'speed'"
    if "run_up_rpm" in sp:
        take_keys(sp, where, required=("run_up_rpm", "duration_s"))
        r = sp["run_up_rpm"]
        if not isinstance(r, list) or len(r) != 2:
            raise SystemFileError(f"{src}: key 'speed.run_up_rpm' = {r!r:.60} must be [start, end] (rpm)")
        return wrap_errors(src, "speed", SpeedProfile.run_up, r[0], r[1], sp["duration_s"])
    if "t_s" in sp:
        take_keys(sp, where, required=("t_s", "rpm"))
        return wrap_errors(src, "speed", SpeedProfile, sp["t_s"], sp["rpm"])
    take_keys(sp, where, required=("rpm",), optional=("t_end_s",))
    return wrap_errors(src, "speed", SpeedProfile.steady, sp["rpm"], sp.get("t_end_s", 2.0))


def _names(data, key, src):
    v = data.get(key)
    if v is None:
        return None
    if not isinstance(v, list) or not v:
        raise SystemFileError(f"{src}: key '{key}' = {v!r:.60} must be a non-empty array")
    return v


@dataclass
class ControlSpec:
    """A parsed engine-order control file."""

    path: Path
    """The file read."""
    system: object
    """The :class:`~activemount.system.MountingSystem` it names."""
    engine: object
    """The :class:`~activemount.active.engine.Engine` (orders and their torque against speed)."""
    profile: object
    """The :class:`~activemount.active.engine.SpeedProfile` (steady speed or run-up)."""
    outputs: list | None = None
    """Error signals (plant output names); ``None`` for the transmitted forces."""
    orders: list | None = None
    """Orders controlled; ``None`` for every order of the engine."""
    fxlms: dict = field(default_factory=dict)
    """Keyword arguments of :func:`~activemount.active.feedforward.simulate_fxlms` (step size, leakage, ...)."""
    sweep_rpm: np.ndarray | None = None
    """Speeds (rpm) of the harmonic sweep; ``None`` for the profile's range."""
    limits: object = "device"
    """Actuator limits: ``"device"``, ``None`` or a table (see :func:`~activemount.active.limits.actuator_limits`)."""
    static_torque_nm: float = 0.0
    """Static torque for the static chamber pressure, N m."""
    simulate: bool = True
    """Run the time-domain simulation besides the harmonic sweep."""

    def run(self, simulate=None):
        """Run the sweep and (unless ``simulate`` is false) the filtered-x LMS simulation."""
        from ..active.feedforward.orders import run_engine_orders

        return wrap_errors(str(self.path), "fxlms", run_engine_orders, self.system, self.engine, self.profile,
                           orders=self.orders, outputs=self.outputs, sweep_rpm=self.sweep_rpm, limits=self.limits,
                           simulate=self.simulate if simulate is None else simulate,
                           static_torque_nm=self.static_torque_nm, **self.fxlms)


def load_control_spec(path):
    """Read an engine-order control file (see the module docstring).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    ControlSpec

    Raises
    ------
    SystemFileError
        Naming the file, the key, the value and the rule.
    """
    path = Path(path)
    src = str(path)
    data = read_toml(path, what="control specification file")
    take_keys(data, src, required=("system", "speed"), optional=_TOP)
    if not isinstance(data["system"], str):
        raise SystemFileError(f"{src}: key 'system' = {data['system']!r:.60} must be a path (text)")
    system = load_system(resolve_relative(path.parent, data["system"]))
    engine = _engine(data, src)
    profile = _speed(data, src)
    outputs = _names(data, "outputs", src)
    if outputs is not None:
        known = system.output_names()
        for n in outputs:
            if n not in known:
                raise SystemFileError(f"{src}: key 'outputs': {n!r} is not an output of system {system.name!r}")
    orders = _names(data, "orders", src)
    if orders is not None:
        for i, o in enumerate(orders):
            if isinstance(o, bool) or not isinstance(o, (int, float)) or not o > 0:
                raise SystemFileError(f"{src}: key 'orders[{i}]' = {o!r} must be a positive engine order")
        if not isinstance(engine, float):
            for o in orders:
                wrap_errors(src, "orders", engine.table, o)
    fx = _table(data, "fxlms", src)
    take_keys(fx, f"{src}: key 'fxlms'", optional=_FXLMS)
    fx = dict(fx)
    simulate = fx.pop("simulate", True)
    if not isinstance(simulate, bool):
        raise SystemFileError(f"{src}: key 'fxlms.simulate' = {simulate!r} must be true or false")
    sw = _table(data, "sweep", src)
    take_keys(sw, f"{src}: key 'sweep'", optional=("points", "rpm"))
    sweep_rpm = None
    if "rpm" in sw and "points" in sw:
        raise SystemFileError(f"{src}: key 'sweep': give 'points' or 'rpm', not both")
    if "rpm" in sw:
        sweep_rpm = wrap_errors(src, "sweep.rpm", _positive_array, sw["rpm"])
    elif "points" in sw:
        p = sw["points"]
        if isinstance(p, bool) or not isinstance(p, int) or not 2 <= p <= 2000:
            raise SystemFileError(f"{src}: key 'sweep.points' = {p!r} must be a whole number from 2 to 2000")
        sweep_rpm = np.linspace(profile.rpm_min, profile.rpm_max, p)
    lim = take_renamed(_table(data, "limits", src), _RENAMED_LIMIT_KEYS, f"{src}: key 'limits'", "key",
                       error=SystemFileError)
    take_keys(lim, f"{src}: key 'limits'", optional=_LIMITS)
    static = data.get("static_torque_nm", 0.0)
    if isinstance(static, bool) or not isinstance(static, (int, float)):
        raise SystemFileError(f"{src}: key 'static_torque_nm' = {static!r} must be a number (N m)")
    limits = dict(lim) if lim else "device"
    from ..active.limits import actuator_limits

    wrap_errors(src, "limits", actuator_limits, system, limits)  # bad values and passive systems fail here
    spec = ControlSpec(path=path, system=system, engine=engine, profile=profile, outputs=outputs, orders=orders,
                       fxlms=fx, sweep_rpm=sweep_rpm, limits=limits, static_torque_nm=float(static), simulate=simulate)
    _check_speeds(spec, src)
    return spec


def _positive_array(v):
    from ..validation import check

    return np.atleast_1d(check("rpm", v, shape=(None,), positive=True))


def _check_speeds(spec, src):
    """The engine's tables must cover the run's and the sweep's speeds (named now, not after a long run)."""
    if isinstance(spec.engine, float):
        return
    lo, hi = spec.engine.rpm_range
    need = [spec.profile.rpm_min, spec.profile.rpm_max]
    if spec.sweep_rpm is not None:
        need += [float(np.min(spec.sweep_rpm)), float(np.max(spec.sweep_rpm))]
    if min(need) < lo or max(need) > hi:
        raise SystemFileError(f"{src}: key 'speed': {min(need):g}-{max(need):g} rpm is outside the engine's torque "
                              f"tables ({lo:g}-{hi:g} rpm)")
