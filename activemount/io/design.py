"""Design files: a TOML description of a synthesis problem, run by :func:`run_design`.

Schema (paths relative to the design file)::

    name = "SDOF active mount, H-infinity"      # optional, default: file stem
    norm = "hinf"                               # "hinf" | "h2" | "lqg" (deprecated key: 'objective')
    method = "auto"                             # "riccati" | "lmi" | "auto" (lqg: riccati)
    band_hz = [5.0, 50.0]                       # design band of the evaluation
    timeout_s = 60.0                            # optional bound of the whole design (every solver call)

    plant = "system"                            # plant source (default "system")
    system = "../systems/powertrain.toml"       # for "system": activemount.load_system(...).plant()
    # plant = "factory"                         # a registered Python function (never imported
    # factory = "mass_spring_damper"            #   from the file: see register_plant_factory)
    # [plant_options]                           # keyword arguments of the source
    # m = 35.0

    [signals]
    w = ["T"]
    u = ["front_u"]
    z = ["front_Fr", "u:front_u"]               # "u:<input>": actuator effort
    y = ["front_Fr"]                            # plant outputs (sensors) and/or inputs of w:
    # y = ["T", "front_Fr"]                     #   a measured reference (two degrees of freedom)

    [weights]                                   # per signal of w and z; missing = 1
    T = 100.0                                   # constant (N m per unit w)
    front_Fr = { gain = 2e-3, poles_hz = [80.0] }
    "u:front_u" = { gain = 1e3, zeros_hz = [20.0], poles_hz = [400.0] }

    # high-pass with a floor: gain s^2/(s^2 + 2 zeta w s + w^2) + floor, w = 2 pi high_pass_hz
    rear_Fr = { high_pass_hz = 20.0, zeta = 0.5, gain = 2e-2, floor = 1e-3 }

    [noise]                                     # sensor noise per measurement (its unit)
    front_Fr = 1.0

    [sensors]                                   # optional sensor models of the measurements
    transmission_Fr = { kind = "piezoelectric", high_pass_hz = 0.5 }   # or "strain_gauge" (passes DC)
    T = { kind = "reference", high_pass_hz = 0.5 }                     # a reference with its mean removed

    [requirements]                              # optional margins at the plant input (docs/theory.md#margins)
    modulus_margin_min = 0.5                    # 1 / max |S|; also disk_margin_min, gain_margin_db_min,
    max_iterations = 6                          #   phase_margin_deg_min; with an input disturbance
    factor = 2.0                                #   "d:<u>" in w, its weight is raised by factor until met

    [options]                                   # optional solver options
    routine = "sb10fd"                          # H-infinity Riccati route: "sb10fd" | "sb10ad"
    solver = "CLARABEL"                         # cvxpy solver of the LMI route
    scaling = "auto"                            # "auto" | "none"

    [implementation]                            # optional: the discrete controller an ECU runs
    sample_rate_hz = 2000.0                     # >= 2 x the top of band_hz (default 2000)
    delay_samples = 1                           # computation delay, integer >= 0 (default 1)
    order = 10                                  # reduced controller's states (>= its unstable part, >= 1)
    # reduction_tol = 1e-4                      #   or: discard Hankel singular values below tol x the largest

    [objective]                                 # optional: the study's comparison objective
    weights = { front_Fr = 1.0 }                # force of z -> weight of its |F|^2 (missing = 1)
    caps_db = { front_Fr = 0.0 }                # the bound keeps |F| <= 10^(cap/20) |F_passive|

The table ``[objective]`` is not part of the synthesis: it says how the study
judges every line of its active-control comparison of this design set (the sum
of ``w_k |F_k|^2`` over the designs' forces, the bound capped per path); the
study takes it when every design agrees.  Without it the objective is the plain
sum.  (A text value ``objective = "h2"`` is the deprecated name of ``norm``.)

    [uncertainty]                               # optional: robust performance over a stated set
    actuator_gain = [0.75, 1.33]                # factor on the actuator (activemount.active.UncertaintySet)
    actuator_phase_deg = [-20.0, 20.0]          # phase error, deg
    rubber_rate = [0.8, 1.5]                    # factor on every rubber stiffness and damping
    fluid_resistance = [0.7, 1.5]               # factor on every inertia-track resistance
    delay_samples = 1                           # extra delay: 0..n samples
    sample_rate_hz = 2000.0                     # of the implementation
    samples = 200                               # Monte Carlo samples
    seed = 0                                    # their random-number seed
    target_db = 4.0                             # reduction whose miss probability is reported

A weight is a number or a table ``{gain, zeros_hz, poles_hz, zero_pairs,
pole_pairs}`` meaning ``W(s) = gain * prod(1 + s/wz) prod(s^2/wn^2 + 2 zeta
s/wn + 1) / (same over the poles)`` with ``w = 2 pi f``; pairs are
``[f_hz, zeta]``.  ``gain`` is therefore the static gain; the weight must be
proper.  Every problem names the file and the key.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path

import control
import numpy as np

from ..deprecation import deprecated_alias, moved_getattr, renamed_fields, take_renamed
from ..errors import ActiveMountError, ParameterError, RequirementError, SolverError, SynthesisError, SystemFileError
from ..synthesis.plant import DISTURBANCE_PREFIX, generalized_plant
from ..synthesis.riccati import DEFAULT_TIMEOUT_S, MAX_TIMEOUT_S, time_budget
from ..synthesis.weights import high_pass_weight, shaped_weight
from ._common import take_keys
from .files import as_path, read_toml
from .system import load_system

__all__ = [
    "NORMS",
    "PLANT_FACTORY_ENTRY_POINTS",
    "PLANT_SOURCES",
    "Design",
    "load_design",
    "plant_factories",
    "register_plant_factory",
    "register_plant_source",
    "robustness_of",
    "run_design",
    "uncertainty_from_spec",
    "weight_from_spec",
]

#: Key ``norm`` of a design file, the closed-loop norm minimised: ``"hinf"`` (H-infinity), ``"h2"``, or ``"lqg"``
#: (the H2 norm of the LQG cost).  ``OBJECTIVES`` is its deprecated name.
NORMS = ("hinf", "h2", "lqg")
#: Former keys of a design file, still read with a DeprecationWarning naming the file: old -> new.
_RENAMED_KEYS = {"objective": "norm"}
_TOP_KEYS = {"name", "norm", "method", "band_hz", "timeout_s", "plant", "system", "factory",
             "plant_options", "signals", "weights", "noise", "options", "implementation", "uncertainty",
             "sensors", "requirements"}
_SENSOR_KEYS = {"kind", "high_pass_hz", "bandwidth_hz"}
_SENSOR_KINDS = ("piezoelectric", "strain_gauge", "reference")
_REQUIREMENT_KEYS = {"modulus_margin_min", "disk_margin_min", "gain_margin_db_min", "phase_margin_deg_min",
                     "max_iterations", "factor"}
#: Default number of times the input-disturbance weights are raised to meet the margin requirements.
MAX_MARGIN_ITERATIONS = 6
#: Default factor of each raise.
MARGIN_FACTOR = 2.0
_OPTION_KEYS = {"routine", "solver", "scaling", "rel_tol", "backoff"}
_WEIGHT_KEYS = {"gain", "zeros_hz", "poles_hz", "zero_pairs", "pole_pairs"}
#: Highest corner frequency of a weight (Hz): the plausible frequency range's top (overflow beyond it).
MAX_WEIGHT_HZ = 1e9
#: Smallest weight gain magnitude (and 1 / the largest): beyond 1e+-15 the scaled problem loses every digit.
MIN_WEIGHT_GAIN = 1e-15
_HIGH_PASS_KEYS = {"high_pass_hz", "zeta", "gain", "floor"}
_IMPLEMENTATION_KEYS = ("sample_rate_hz", "delay_samples", "order", "reduction_tol")

#: Plant sources by name: ``loader(options, system_path, where) -> control.StateSpace``.
PLANT_SOURCES = {}
#: Entry-point group through which installed packages offer plant factories.
PLANT_FACTORY_ENTRY_POINTS = "activemount.plant_factories"
# Registered plant factories: name -> callable(**plant_options) -> control.StateSpace.
_FACTORIES = {}


def register_plant_source(name, loader):
    """Register a plant source for design files (``plant = "<name>"``).

    Parameters
    ----------
    name : str
    loader : callable
        ``loader(options, system_path, where)`` with ``options`` the
        ``[plant_options]`` table (dict), ``system_path`` the resolved
        ``system`` path (or ``None``) and ``where`` a prefix for messages;
        returns a ``control.StateSpace`` with named signals.
    """
    if not isinstance(name, str) or not name:
        raise ParameterError(f"register_plant_source: name must be non-empty text, got {name!r}")
    if not callable(loader):
        raise ParameterError(f"register_plant_source: loader for '{name}' must be callable")
    PLANT_SOURCES[name] = loader


def register_plant_factory(name, factory):
    """Make a Python function available to design files as ``plant = "factory"``, ``factory = name``.

    A design file is data: it can only *name* a factory registered here (by
    Python code the user runs, by an installed package's
    ``activemount.plant_factories`` entry point, or by the command line's
    ``--plant-factory NAME=module:function``); it never imports or calls
    anything by itself.

    Parameters
    ----------
    name : str
        The name design files use.
    factory : callable
        ``factory(**plant_options)`` returning a ``control.StateSpace`` with
        named signals; it also receives ``system=<path>`` when the design file
        gives a ``system``.
    """
    if not isinstance(name, str) or not name.strip():
        raise ParameterError(f"register_plant_factory: name must be non-empty text, got {name!r}")
    if not callable(factory):
        raise ParameterError(f"register_plant_factory: factory {name!r} must be callable, got "
                             f"{type(factory).__name__}")
    _FACTORIES[name] = factory


def _entry_point_factories():
    from importlib.metadata import entry_points

    return {ep.name: ep for ep in entry_points(group=PLANT_FACTORY_ENTRY_POINTS)}


def plant_factories():
    """Names of the plant factories design files may use (registered and installed entry points).

    Returns
    -------
    list of str
        Sorted names: those of :func:`register_plant_factory` and of the
        ``activemount.plant_factories`` entry points.
    """
    return sorted(set(_FACTORIES) | set(_entry_point_factories()))


def _factory(name, where):
    if name in _FACTORIES:
        return _FACTORIES[name]
    eps = _entry_point_factories()
    if name in eps:
        try:
            return eps[name].load()
        except Exception as exc:  # an installed package's broken entry point: say which
            raise SystemFileError(f"{where}: plant factory {name!r} (entry point {eps[name].value}) cannot be "
                                  f"loaded: {type(exc).__name__}: {exc}") from None
    known = ", ".join(n for n in plant_factories() if ":" not in n) or "none"
    raise SystemFileError(
        f"{where}: key 'factory' = {name!r} is not a registered plant factory (registered: {known}); a design "
        "file cannot import code: register the function with activemount.register_plant_factory(name, function) "
        f"in Python, an '{PLANT_FACTORY_ENTRY_POINTS}' entry point, or the command line's "
        "--plant-factory NAME=module:function")


def factory_from_command_line(spec):
    """Register ``NAME=module:function`` given on the command line (the user's own choice of code).

    Returns
    -------
    str
        The registered name.
    """
    name, sep, target = str(spec).partition("=")
    mod, colon, func = target.partition(":")
    if not sep or not colon or not name.strip() or not mod or not func:
        raise ParameterError(f"--plant-factory {spec!r} must be NAME=package.module:function")
    try:
        fn = getattr(importlib.import_module(mod), func)
    except (ImportError, AttributeError) as exc:
        raise ParameterError(f"--plant-factory {spec!r}: cannot import {target} ({exc})") from None
    register_plant_factory(name.strip(), fn)
    return name.strip()


def _system_source(options, system_path, where):
    if system_path is None:
        raise SystemFileError(f"{where}: key 'system' (path of the system file) is required with plant = 'system'")
    take_keys(dict(options), f"{where}: [plant_options]", optional=("wrench_inputs",))
    system = load_system(system_path)
    return system.plant(**options)


def _factory_source(options, system_path, where, factory=None):
    fn = _factory(factory, where)
    kwargs = dict(options)
    if system_path is not None:
        kwargs["system"] = system_path
    try:
        return fn(**kwargs)
    except ActiveMountError as exc:
        raise SystemFileError(f"{where}: plant factory {factory!r}: {exc}") from None
    except TypeError as exc:
        raise SystemFileError(f"{where}: [plant_options] do not fit plant factory {factory!r} ({exc})") from None
    except Exception as exc:  # user code: report it in one line, whatever it raised
        raise SystemFileError(f"{where}: plant factory {factory!r} failed: {type(exc).__name__}: {exc}") from None


def _sdof_source(options, system_path, where):
    """The single-DOF active-mount system: ``[plant_options]`` m (kg), mount (active preset name,
    default "active_mount_D"), excitation ("force" | "base")."""
    from ..active.sdof import ActiveSDOF
    from ..mounts.active import get_active_preset

    opts = dict(options)
    take_keys(opts, f"{where}: [plant_options]", required=("m",), optional=("mount", "excitation"))
    mount = get_active_preset(opts.get("mount", "active_mount_D"), where=f"{where}: [plant_options] key 'mount'")
    return ActiveSDOF(m=opts["m"], mount=mount).plant(excitation=opts.get("excitation", "force"))


def _register_examples():
    from ..synthesis import examples

    for fn in (examples.mass_spring_damper, examples.two_mount_bar, examples.hydraulic_mass):
        # Registered under the short name and under the qualified name (still accepted in design
        # files); nothing else can be reached from a file.
        register_plant_factory(fn.__name__, fn)
        register_plant_factory(f"activemount.synthesis.examples:{fn.__name__}", fn)


register_plant_source("system", _system_source)
register_plant_source("factory", _factory_source)
register_plant_source("sdof", _sdof_source)
_register_examples()


def _freqs(spec, key, where, pairs=False):
    vals = spec.get(key, [])
    if not isinstance(vals, list):
        raise SystemFileError(f"{where}: key '{key}' must be a list, got {vals!r}")
    out = []
    for v in vals:
        try:
            if pairs:
                if not (isinstance(v, list) and len(v) == 2):
                    raise ParameterError("must be [f_hz, zeta]")
                f, z = float(v[0]), float(v[1])
                if not (np.isfinite(f) and 0 < f <= MAX_WEIGHT_HZ and np.isfinite(z) and 0 < z <= 1e3):
                    raise ParameterError(f"needs 0 < f_hz <= {MAX_WEIGHT_HZ:g} and 0 < zeta <= 1000")
                out.append((f, z))
            else:
                f = float(v)
                if not (np.isfinite(f) and 0 < f <= MAX_WEIGHT_HZ):
                    raise ParameterError(f"must be positive and at most {MAX_WEIGHT_HZ:g} Hz")
                out.append(f)
        except (TypeError, ValueError) as exc:
            raise SystemFileError(f"{where}: key '{key}' entry {v!r} violates the rule: {exc}") from None
    return out


def weight_from_spec(spec, where="weight"):
    """A SISO weight from a design-file entry (number or table, see module docstring).

    Parameters
    ----------
    spec : float or dict
        A finite non-zero constant, or a table ``{gain, zeros_hz, poles_hz,
        zero_pairs, pole_pairs}``: ``gain`` the static gain, corner frequencies in
        Hz, pairs ``[f_hz, zeta]``.
    where : str
        Prefix of the messages (file and key).

    Returns
    -------
    float or control.TransferFunction
        The constant itself, or the proper transfer function
        ``gain * prod(1 + s/wz) prod(s^2/wn^2 + 2 zeta s/wn + 1) / (same over the poles)``.

    Raises
    ------
    SystemFileError
        For an unknown key, a missing or zero gain, bad frequencies or an
        improper weight (more zeros than poles).
    """
    if isinstance(spec, bool) or not isinstance(spec, (int, float, dict)):
        raise SystemFileError(f"{where}: a weight must be a number or a table {{gain = ..., poles_hz = [...]}}, "
                              f"got {spec!r}")
    if not isinstance(spec, dict):
        g = float(spec)
        if not np.isfinite(g) or not MIN_WEIGHT_GAIN <= abs(g) <= 1 / MIN_WEIGHT_GAIN:
            raise SystemFileError(f"{where}: weight = {spec!r} violates the rule: must be finite with "
                                  f"{MIN_WEIGHT_GAIN:g} <= |weight| <= {1 / MIN_WEIGHT_GAIN:g}")
        return g
    if "high_pass_hz" in spec:
        return _high_pass_from_spec(spec, where)
    _table_keys(spec, _WEIGHT_KEYS, where, f" (or {sorted(_HIGH_PASS_KEYS)} for a high-pass weight)",
                "static gain of the weight")
    g = _number(spec, "gain", where, f"must be a finite number with {MIN_WEIGHT_GAIN:g} <= |gain| <= "
                f"{1 / MIN_WEIGHT_GAIN:g}", lambda v: MIN_WEIGHT_GAIN <= abs(v) <= 1 / MIN_WEIGHT_GAIN)
    zs, ps = _freqs(spec, "zeros_hz", where), _freqs(spec, "poles_hz", where)
    zp, pp = _freqs(spec, "zero_pairs", where, True), _freqs(spec, "pole_pairs", where, True)
    nz, npole = len(zs) + 2 * len(zp), len(ps) + 2 * len(pp)
    if nz > npole:
        raise SystemFileError(f"{where}: the weight has {nz} zeros but {npole} poles (improper); "
                              "add poles_hz above the band")
    return shaped_weight(g, zs, ps, zp, pp)


def _number(spec, key, where, rule, ok, default=None):
    v = spec.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or not ok(v):
        raise SystemFileError(f"{where}: key '{key}' = {v!r} violates the rule: {rule}")
    return float(v)


def _table_keys(spec, allowed, where, alternative, gain_meaning):
    """Unknown keys and the required ``gain`` of a weight table, named."""
    unknown = set(spec) - allowed
    if unknown:
        raise SystemFileError(f"{where}: unknown key(s) {sorted(unknown)}; allowed {sorted(allowed)}{alternative}")
    if "gain" not in spec:
        raise SystemFileError(f"{where}: key 'gain' ({gain_meaning}) is required")


def _high_pass_from_spec(spec, where):
    """``{high_pass_hz, zeta, gain, floor}``: ``gain s^2 / (s^2 + 2 zeta w s + w^2) + floor``."""
    _table_keys(spec, _HIGH_PASS_KEYS, where, " in a high-pass weight", "the high-pass weight's gain above its corner")
    f = _number(spec, "high_pass_hz", where, "must be a positive corner frequency in Hz", lambda v: v > 0)
    g = _number(spec, "gain", where, "must be a finite non-zero number", lambda v: v != 0)
    z = _number(spec, "zeta", where, "must be a positive damping ratio", lambda v: v > 0, default=0.5 ** 0.5)
    fl = _number(spec, "floor", where, "must be a number >= 0 (the weight at 0 Hz)", lambda v: v >= 0, default=0.0)
    return high_pass_weight(g, f, zeta=z, floor=fl)


def _names(value, where, key):
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise SystemFileError(f"{where}: key '{key}' must be a non-empty list of signal names, got {value!r}")
    return value


@renamed_fields(objective="norm")
@dataclass
class Design:
    """A parsed and validated design file (see the module docstring)."""

    path: Path
    """The design file."""
    name: str
    """Name of the design (key ``name``, default the file stem)."""
    norm: str
    """The closed-loop norm minimised: ``"hinf"`` (H-infinity), ``"h2"``, or ``"lqg"`` (the H2 norm of the LQG
    cost); :data:`NORMS`.  ``objective`` is its deprecated alias."""
    method: str
    """Synthesis route: ``"riccati"``, ``"lmi"`` or ``"auto"``."""
    band_hz: tuple
    """``(lo, hi)`` design band of the evaluation, Hz (``0 < lo < hi``)."""
    timeout_s: float
    """Bound of each solver call, s (> 0)."""
    plant_source: str
    """Name of the plant source in :data:`PLANT_SOURCES` (key ``plant``)."""
    system_path: Path | None
    """Resolved system file (key ``system``), or ``None``."""
    plant_options: dict
    """Keyword arguments of the plant source (table ``[plant_options]``)."""
    factory: str | None
    """Name of the registered plant factory with ``plant = "factory"``, else ``None``."""
    signals: dict
    """Signal names ``{"w": [...], "u": [...], "z": [...], "y": [...]}`` of the plant (``"u:<input>"`` in
    ``z`` is the actuator effort)."""
    weights: dict
    """Signal name -> weight (float or SISO ``control.TransferFunction``) of ``w`` and ``z``; missing = 1."""
    noise: dict
    """Measurement name -> sensor-noise weight, in the measurement's unit."""
    options: dict = field(default_factory=dict)
    """Solver options (table ``[options]``: ``routine``, ``solver``, ``scaling``, ``rel_tol``, ``backoff``)."""
    implementation: dict | None = None
    """Table ``[implementation]``: ``sample_rate_hz`` (Hz), ``delay_samples`` (samples), ``order`` (states) or
    ``reduction_tol`` (relative Hankel tolerance); ``None`` without the table (a continuous design only)."""
    comparison_objective: dict = field(default_factory=lambda: dict(weights={}, caps_db={}, given=False))
    """The study's comparison objective (table ``[objective]``): ``weights`` (force -> weight, missing = 1),
    ``caps_db`` (force -> cap of the bound in dB; both empty: the plain sum) and ``given`` (the file has the
    table)."""
    uncertainty: dict | None = None
    """Table ``[uncertainty]``, validated (:func:`uncertainty_from_spec`): ``set`` (an
    :class:`~activemount.active.UncertaintySet`), ``samples``, ``seed``, ``target_db``; ``None`` without it."""
    sensors: dict = field(default_factory=dict)
    """Measurement name -> sensor model (:class:`~activemount.active.sensors.LoadCell` or
    :class:`~activemount.active.sensors.TorqueReference`), table ``[sensors]``."""
    requirements: object = None
    """Required margins (:class:`~activemount.synthesis.margins.MarginRequirements`), table ``[requirements]``,
    or ``None``."""
    margin_iterations: tuple = (MAX_MARGIN_ITERATIONS, MARGIN_FACTOR)
    """``(max_iterations, factor)`` of raising the input-disturbance weights until the requirements hold."""
    _system: object = field(default=None, repr=False, compare=False)
    """The loaded system of a ``plant = "system"`` design (cached by :meth:`system`)."""

    # deprecated alias of norm
    objective = deprecated_alias("objective", "norm", "Design")

    def system(self):
        """The :class:`~activemount.system.MountingSystem` of a ``plant = "system"`` design, loaded once.

        ``None`` for other plant sources (a factory's plant has no device limits the package knows).
        """
        if self.plant_source != "system" or PLANT_SOURCES.get("system") is not _system_source:
            return None
        if self._system is None:
            if self.system_path is None:
                raise SystemFileError(f"{self.path}: key 'system' (path of the system file) is required with "
                                      "plant = 'system'")
            self._system = load_system(self.system_path)
        return self._system

    def plant(self):
        """The physical plant (``control.StateSpace`` with named signals) from the plant source."""
        where = f"{self.path}"
        loader = PLANT_SOURCES[self.plant_source]
        try:
            if self.system() is not None:
                take_keys(dict(self.plant_options), f"{where}: [plant_options]", optional=("wrench_inputs",))
                sys = self.system().plant(**self.plant_options)
            elif self.plant_source == "factory":
                sys = _factory_source(self.plant_options, self.system_path, where, factory=self.factory)
            else:
                sys = loader(self.plant_options, self.system_path, where)
        except SystemFileError:
            raise
        except ActiveMountError as exc:
            raise SystemFileError(f"{where}: loading the plant failed: {exc}") from None
        if not isinstance(sys, control.StateSpace):
            raise SystemFileError(f"{where}: plant source '{self.plant_source}' returned {type(sys).__name__}, "
                                  "not a control.StateSpace")
        return sys

    def generalized_plant(self, plant=None):
        """The :class:`GeneralizedPlant` of this design."""
        plant = self.plant() if plant is None else plant
        return self._generalized_plant(plant, self.weights)

    def _generalized_plant(self, plant, weights):
        plant = self.plant() if plant is None else plant
        sensors = {k: v.statespace(k) for k, v in self.sensors.items()}
        try:
            return generalized_plant(plant, w=self.signals["w"], u=self.signals["u"], z=self.signals["z"],
                                     y=self.signals["y"], weights=weights, noise=self.noise,
                                     scaling=self.options.get("scaling", "auto"), sensors=sensors)
        except ParameterError as exc:
            raise SystemFileError(f"{self.path}: [signals]/[weights]/[noise]: {exc}") from None

    def device(self):
        """The physical device (:class:`~activemount.active.SystemDevice`: actuator limits, the
        least-squares bound) of a system design with active mounts, else ``None``."""
        system = self.system()
        if system is None or not system.active_inputs:
            return None
        from ..active.device import SystemDevice

        return SystemDevice(system)

    def run(self, plant=None, *, device=None):
        """Synthesize: returns the :class:`DesignResult`, with the device attached for a system's plant.

        ``plant`` (a ``control.StateSpace`` with the design's signal names) is
        the plant to design for; default the design's own plant source, whose
        device (:meth:`device`) is then attached.  With another ``plant``,
        ``device`` is that plant's device (a
        :class:`~activemount.active.SystemDevice` or ``None``): the
        design file's own system is not the plant's.

        ``timeout_s`` bounds the whole design: every solver call (both routes
        of ``method = "auto"``, both Riccati equations of LQG) shares one
        deadline.  Synthesis errors (a failed precondition, a solver that
        failed or ran out of time) name the design file.
        """
        from ..synthesis.linear_quadratic import lqg
        from ..synthesis.synthesize import h2, hinf

        impl = self.implementation
        with time_budget(self.timeout_s, f"design file {self.path} (timeout_s)"):
            if plant is None:
                plant = self.plant()
                device = self.device()
            physical = plant
            if impl is not None:
                plant = self._delayed(plant)
            common = dict(timeout_s=self.timeout_s, name=self.name, band_hz=self.band_hz)
            opts = dict(self.options)
            opts.pop("scaling", None)
            if self.norm == "h2":
                opts.pop("routine", None)
                opts.pop("rel_tol", None)

            def synthesize(weights):
                gp = self._generalized_plant(plant, weights)
                try:
                    if self.norm == "lqg":
                        return lqg(gp, **common)
                    if self.norm == "h2":
                        return h2(gp, method=self.method, **common, **opts)
                    return hinf(gp, method=self.method, **common, **opts)
                except (SynthesisError, SolverError) as exc:
                    if str(exc).startswith(str(self.path)):
                        raise
                    raise type(exc)(f"{self.path}: {exc}") from None

            res = self._meet_requirements(synthesize)
        res.device = device
        if res.generalized_plant.plant is not None:
            from ..active.sensors import static_figures

            res.static_figures = static_figures(res)
        if impl is not None:
            self._implement(res, physical)
        return res

    def _meet_requirements(self, synthesize):
        """Synthesize; with margin requirements, raise the input-disturbance weights until they hold.

        The weights of the ``"d:<u>"`` inputs of ``w`` are multiplied by ``factor`` up to
        ``max_iterations`` times (``docs/theory.md#margins``); the iterations are recorded in ``info``.
        """
        from ..synthesis.margins import judge_margins, require_margins

        res = synthesize(self.weights)
        res.requirements = self.requirements
        if not self.requirements:
            return res
        dist = [s for s in self.signals["w"] if s.startswith(DISTURBANCE_PREFIX)]
        n_max, factor = self.margin_iterations
        scale, history, raised = 1.0, [], 0
        while True:
            verdicts = judge_margins(res.margins, self.requirements)
            history.append(f"x{scale:g}: " + ", ".join(f"{v.requirement} {v.value:.3g}" for v in verdicts))
            if all(v.met for v in verdicts) or not dist or raised >= n_max:
                break
            scale *= factor
            raised += 1
            weights = dict(self.weights)
            for s in dist:
                weights[s] = _scaled_weight(self.weights.get(s, 1.0), scale)
            res = synthesize(weights)
            res.requirements = self.requirements
        res.info["margin_iterations"] = raised
        res.info["margin_weight_scale"] = scale
        res.info["margin_history"] = "; ".join(history)
        how = (f" after raising the weight of {', '.join(dist)} {raised} times by {factor:g} (to x{scale:g})"
               if dist else "; the design has no input disturbance 'd:<u>' in [signals] w whose weight the "
               "synthesis could raise (add one, with a weight in [weights])")
        try:
            require_margins(res.margins, self.requirements, where=str(self.path))
        except RequirementError as exc:
            raise RequirementError(f"{exc}{how}") from None
        return res

    def _delayed(self, plant):
        """The plant the synthesis sees with an ``[implementation]``: the sampled loop's delay on the actuators."""
        from ..synthesis.implementation import delay_inputs, effective_delay_s

        tau = effective_delay_s(self.implementation["sample_rate_hz"], self.implementation["delay_samples"])
        return delay_inputs(plant, self.signals["u"], tau)

    def _implement(self, res, physical):
        """Reduce and discretise the controller, judge the sampled loop (``res.implementation``)."""
        from ..synthesis.implementation import implement_design

        impl = self.implementation
        try:
            implement_design(res, physical, sample_rate_hz=impl["sample_rate_hz"],
                             delay_samples=impl["delay_samples"], order=impl.get("order"),
                             reduction_tol=impl.get("reduction_tol"), where=f"{self.path}: [implementation]")
        except ParameterError as exc:
            raise SystemFileError(str(exc)) from None
        if self.requirements:
            # the margins the requirement is about are the implemented loop's, the one the car runs
            from ..synthesis.margins import require_margins

            require_margins(res.implementation_result.margins, self.requirements,
                            where=f"{self.path}: the sampled loop of the [implementation]")


def load_design(path):
    """Read and validate a design file (schema in the module docstring).

    Nothing is synthesized and no plant is built yet, except that a named plant
    factory must be registered: :meth:`Design.run` does the work.

    Parameters
    ----------
    path : str or Path
        The design file (TOML); its ``system`` path is relative to its folder.

    Returns
    -------
    Design
        The validated design, weights already built.

    Raises
    ------
    SystemFileError
        Naming the file and the key for an unknown or missing key, a bad
        value, a missing system file or an unregistered plant factory.
    """
    path = as_path(path, "load_design", "design file")
    spec = dict(read_toml(path, what="design file"))
    where = str(path)
    # a table [objective] is the comparison objective; a text 'objective' the deprecated name of 'norm'
    objective_table = spec.pop("objective") if isinstance(spec.get("objective"), dict) else None
    spec = take_renamed(spec, _RENAMED_KEYS, where, what="key", error=SystemFileError)
    unknown = set(spec) - _TOP_KEYS
    if unknown:
        raise SystemFileError(f"{where}: unknown key(s) {sorted(unknown)}; allowed {sorted(_TOP_KEYS)}")
    name = spec.get("name", path.stem)
    if not isinstance(name, str):
        raise SystemFileError(f"{where}: key 'name' must be text, got {name!r}")
    for key in ("norm", "method", "plant"):
        if key in spec and not isinstance(spec[key], str):
            raise SystemFileError(f"{where}: key '{key}' = {spec[key]!r:.60} must be text")
    norm = spec.get("norm", "hinf")
    if norm not in NORMS:
        raise SystemFileError(f"{where}: key 'norm' = {norm!r} must be one of {list(NORMS)}")
    method = spec.get("method", "auto")
    if method not in ("riccati", "lmi", "auto"):
        raise SystemFileError(f"{where}: key 'method' = {method!r} must be one of ['riccati', 'lmi', 'auto']")
    if norm == "lqg" and method == "lmi":
        raise SystemFileError(f"{where}: key 'method' = 'lmi' is not available for norm 'lqg' "
                              "(use norm = 'h2' for the LMI route to the same optimum)")
    band = spec.get("band_hz", [5.0, 50.0])
    if (not isinstance(band, list) or len(band) != 2 or not all(isinstance(b, (int, float)) and not
                                                                 isinstance(b, bool) for b in band)
            or not 0 < band[0] < band[1] or not np.all(np.isfinite(band))):
        raise SystemFileError(f"{where}: key 'band_hz' = {band!r} must be [lo, hi] with 0 < lo < hi (Hz)")
    timeout = spec.get("timeout_s", DEFAULT_TIMEOUT_S)
    if (isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or not 0 < timeout <= MAX_TIMEOUT_S):
        raise SystemFileError(f"{where}: key 'timeout_s' = {timeout!r} must be a positive number of seconds, at "
                              f"most {MAX_TIMEOUT_S:g} (one day)")
    source = spec.get("plant", "system")
    if source not in PLANT_SOURCES:
        raise SystemFileError(f"{where}: key 'plant' = {source!r} is not a known plant source "
                              f"({sorted(PLANT_SOURCES)})")
    system = spec.get("system")
    if system is not None and not isinstance(system, str):
        raise SystemFileError(f"{where}: key 'system' must be a path (text), got {system!r}")
    system_path = (path.parent / system).resolve() if system is not None else None
    if system_path is not None and not system_path.is_file():
        what = "is not a regular file (a pipe, device or socket)" if system_path.exists() else "no such file"
        raise SystemFileError(f"{where}: key 'system' = {system!r}: {what} ({system_path})")
    factory = spec.get("factory")
    if source == "factory" and factory is None:
        raise SystemFileError(f"{where}: key 'factory' (the name of a registered plant factory) is required with "
                              "plant = 'factory'")
    if factory is not None and not isinstance(factory, str):
        raise SystemFileError(f"{where}: key 'factory' must be the name (text) of a registered plant factory, "
                              f"got {factory!r}")
    if source == "factory":
        _factory(factory, where)  # unknown names fail here, before any other work
    popts = spec.get("plant_options", {})
    if not isinstance(popts, dict):
        raise SystemFileError(f"{where}: key 'plant_options' must be a table")
    sig = spec.get("signals")
    if not isinstance(sig, dict):
        raise SystemFileError(f"{where}: table [signals] with keys w, u, z, y is required")
    unknown = set(sig) - {"w", "u", "z", "y"}
    missing = {"w", "u", "z", "y"} - set(sig)
    if unknown or missing:
        raise SystemFileError(f"{where}: [signals] needs exactly the keys w, u, z, y "
                              f"(missing {sorted(missing)}, unknown {sorted(unknown)})")
    signals = {k: _names(sig[k], f"{where}: [signals]", k) for k in ("w", "u", "z", "y")}
    if all(z.startswith("u:") for z in signals["z"]):
        raise SystemFileError(f"{where}: [signals] key 'z' = {signals['z']!r} holds only actuator-effort terms "
                              "('u:...'): the optimum is then no control at all (K = 0); add the transmitted "
                              "forces or motions to be reduced to z")
    for s in signals["y"]:
        if s in signals["u"]:
            raise SystemFileError(f"{where}: [signals] key 'y' entry {s!r} is an actuator input (in u): the "
                                  "controller knows its own command; y names plant outputs (sensors) or inputs "
                                  "of w (a measured reference)")
    if len(set(signals["y"])) != len(signals["y"]):
        raise SystemFileError(f"{where}: [signals] key 'y' = {signals['y']!r} names a measurement twice")
    wtab = spec.get("weights", {})
    ntab = spec.get("noise", {})
    for tab, label in ((wtab, "weights"), (ntab, "noise")):
        if not isinstance(tab, dict):
            raise SystemFileError(f"{where}: key '{label}' must be a table")
    weights = {k: weight_from_spec(v, f"{where}: [weights] key '{k}'") for k, v in wtab.items()}
    noise = {k: weight_from_spec(v, f"{where}: [noise] key '{k}'") for k, v in ntab.items()}
    stray = [k for k in noise if k not in signals["y"]]
    if stray:
        raise SystemFileError(f"{where}: [noise] key {stray[0]!r} is not a measurement ([signals] y = "
                              f"{signals['y']!r}); sensor noise belongs to a measured signal")
    opts = spec.get("options", {})
    if not isinstance(opts, dict) or set(opts) - _OPTION_KEYS:
        bad = sorted(set(opts) - _OPTION_KEYS) if isinstance(opts, dict) else opts
        raise SystemFileError(f"{where}: [options] has unknown key(s) {bad}; allowed {sorted(_OPTION_KEYS)}")
    sensors = _sensors_from_spec(spec.get("sensors", {}), signals, where)
    requirements, iterations = _requirements_from_spec(spec.get("requirements"), where)
    implementation = _implementation(spec, where, band)
    comparison = _comparison_objective(objective_table, signals, where)
    return Design(path=path, name=name, norm=norm, method=method, band_hz=(float(band[0]), float(band[1])),
                  timeout_s=float(timeout), plant_source=source, system_path=system_path, plant_options=popts,
                  factory=factory, signals=signals, weights=weights, noise=noise, options=dict(opts),
                  implementation=implementation, comparison_objective=comparison,
                  uncertainty=_uncertainty_table(spec, where), sensors=sensors, requirements=requirements,
                  margin_iterations=iterations)


def _scaled_weight(weight, scale):
    """A weight (number or SISO system) times ``scale``."""
    return weight * scale


def _sensors_from_spec(tab, signals, where):
    """The ``[sensors]`` table: measurement name -> LoadCell or TorqueReference, checked."""
    from ..active.sensors import LoadCell, TorqueReference

    if not isinstance(tab, dict):
        raise SystemFileError(f"{where}: key 'sensors' must be a table of measurement = {{kind = ...}}")
    out = {}
    for name, spec in tab.items():
        at = f"{where}: [sensors] key '{name}'"
        if name not in signals["y"]:
            raise SystemFileError(f"{at}: not a measurement ([signals] y = {signals['y']!r}); a sensor model "
                                  "belongs to a measured signal")
        if not isinstance(spec, dict):
            raise SystemFileError(f"{at} = {spec!r} must be a table {{kind = \"piezoelectric\", high_pass_hz = 0.5}}")
        bad = sorted(set(spec) - _SENSOR_KEYS)
        if bad:
            raise SystemFileError(f"{at}: unknown key(s) {bad}; allowed {sorted(_SENSOR_KEYS)}")
        kind = spec.get("kind")
        if kind not in _SENSOR_KINDS:
            raise SystemFileError(f"{at}: key 'kind' = {kind!r} must be one of {list(_SENSOR_KINDS)}")
        reference = name in signals["w"]
        if reference != (kind == "reference"):
            what = "an exogenous input (a measured reference)" if reference else "a plant output (a force)"
            fix = "kind = 'reference'" if reference else f"a load cell kind {list(_SENSOR_KINDS[:2])}"
            raise SystemFileError(f"{at}: kind {kind!r} does not fit '{name}', {what}: use {fix}")
        for key in ("high_pass_hz", "bandwidth_hz"):
            if key in spec:
                _number(spec, key, at, "must be a positive frequency in Hz", lambda v: 0 < v <= MAX_WEIGHT_HZ)
        try:
            if kind == "reference":
                if "bandwidth_hz" in spec:
                    raise ParameterError("key 'bandwidth_hz' is not a property of a reference")
                out[name] = TorqueReference(**{k: float(v) for k, v in spec.items() if k != "kind"})
            else:
                out[name] = LoadCell(kind=kind, **{k: float(v) for k, v in spec.items() if k != "kind"})
        except ParameterError as exc:
            raise SystemFileError(f"{at}: {exc}") from None
    return out


def _requirements_from_spec(tab, where):
    """The ``[requirements]`` table: MarginRequirements and (max_iterations, factor), checked."""
    from ..synthesis.margins import MarginRequirements

    if tab is None:
        return None, (MAX_MARGIN_ITERATIONS, MARGIN_FACTOR)
    at = f"{where}: [requirements]"
    if not isinstance(tab, dict):
        raise SystemFileError(f"{where}: key 'requirements' must be a table")
    bad = sorted(set(tab) - _REQUIREMENT_KEYS)
    if bad:
        raise SystemFileError(f"{at}: unknown key(s) {bad}; allowed {sorted(_REQUIREMENT_KEYS)}")
    rules = dict(modulus_margin_min=("must be in (0, 1]: max |S| >= 1 in every loop", lambda v: 0 < v <= 1),
                 disk_margin_min=("must be in (0, 2)", lambda v: 0 < v < 2),
                 gain_margin_db_min=("must be a positive number of dB", lambda v: 0 < v < 1e3),
                 phase_margin_deg_min=("must be in (0, 180) degrees", lambda v: 0 < v < 180))
    req = {k: _number(tab, k, at, *rules[k]) for k in rules if k in tab}
    n = tab.get("max_iterations", MAX_MARGIN_ITERATIONS)
    if isinstance(n, bool) or not isinstance(n, int) or not 0 <= n <= 50:
        raise SystemFileError(f"{at}: key 'max_iterations' = {n!r} violates the rule: must be an integer from 0 to 50")
    factor = _number(tab, "factor", at, "must be a number in (1, 100]", lambda v: 1 < v <= 100, default=MARGIN_FACTOR)
    if not req:
        raise SystemFileError(f"{at}: requires nothing; give at least one of {sorted(rules)}")
    return MarginRequirements(**req), (n, factor)


def _implementation(spec, where, band):
    """The ``[implementation]`` table, checked (``None`` when absent)."""
    from ..synthesis.implementation import DEFAULT_DELAY_SAMPLES, DEFAULT_SAMPLE_RATE_HZ

    if "implementation" not in spec:
        return None
    tab = spec["implementation"]
    if not isinstance(tab, dict):
        raise SystemFileError(f"{where}: key 'implementation' must be a table [implementation]")
    w = f"{where}: [implementation]"
    take_keys(dict(tab), w, optional=_IMPLEMENTATION_KEYS)
    top = float(band[1])
    fs = _number(tab, "sample_rate_hz", w, f"must be a number >= 2 x the top of band_hz ({2 * top:g} Hz: the "
                 "band must lie below the Nyquist frequency)", lambda v: v >= 2 * top, default=DEFAULT_SAMPLE_RATE_HZ)
    out = dict(sample_rate_hz=fs)
    for key, default, rule in (("delay_samples", DEFAULT_DELAY_SAMPLES, "must be an integer >= 0 (samples of "
                                "computation delay)", ), ("order", None, "must be an integer >= 1 (states of the "
                                                          "reduced controller)")):
        v = tab.get(key, default)
        if v is None:
            continue
        lowest = 0 if key == "delay_samples" else 1
        if isinstance(v, bool) or not isinstance(v, int) or v < lowest:
            raise SystemFileError(f"{w}: key '{key}' = {v!r} violates the rule: {rule}")
        out[key] = int(v)
    if "reduction_tol" in tab:
        if "order" in tab:
            raise SystemFileError(f"{w}: keys 'order' and 'reduction_tol' both given; give one")
        out["reduction_tol"] = _number(tab, "reduction_tol", w, "must be a number with 0 < tol < 1 (relative to "
                                       "the largest Hankel singular value)", lambda v: 0 < v < 1)
    return out


#: Largest magnitude of a cap in ``[objective] caps_db`` (dB), as the bound's (activemount.active.optimum).
_CAP_LIMIT_DB = 60.0


def _comparison_objective(table, signals, where):
    """The table ``[objective]``: ``{"weights": {force: w}, "caps_db": {force: dB}, "given": bool}``, checked.

    A weight or a cap names a force output of ``[signals] z`` (the forces the study's objective sums); a
    weight is a finite number >= 0, not all of them 0; a cap a finite number of dB within +-60.
    """
    out = dict(weights={}, caps_db={}, given=table is not None)
    if table is None:
        return out
    unknown = set(table) - {"weights", "caps_db"}
    if unknown:
        raise SystemFileError(f"{where}: [objective] has unknown key(s) {sorted(unknown)}; allowed ['caps_db', "
                              "'weights']")
    forces = [z for z in signals["z"] if not z.startswith("u:")]
    for key, rule in (("weights", "a finite number >= 0"), ("caps_db", f"a finite number of dB within "
                                                                         f"+-{_CAP_LIMIT_DB:g}")):
        tab = table.get(key, {})
        if not isinstance(tab, dict):
            raise SystemFileError(f"{where}: [objective] key '{key}' = {tab!r:.60} must be a table force -> number")
        for name, v in tab.items():
            if name not in forces:
                raise SystemFileError(f"{where}: [objective] {key} key {name!r} is not a force output of [signals] "
                                      f"z ({', '.join(forces)}): the study's objective sums those")
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)
            ok = ok and (v >= 0 if key == "weights" else abs(v) <= _CAP_LIMIT_DB)
            if not ok:
                raise SystemFileError(f"{where}: [objective] {key} key {name!r} = {v!r} violates the rule: must be "
                                      f"{rule}")
            out[key][name] = float(v)
    w = out["weights"]
    if w and len(w) == len(forces) and not any(v > 0 for v in w.values()):
        raise SystemFileError(f"{where}: [objective] weights = {w!r} violates the rule: at least one force must "
                              "have a positive weight")
    return out


#: Keys of a design file's ``[uncertainty]`` table: the set's fields, then how it is sampled.
UNCERTAINTY_KEYS = ("actuator_gain", "actuator_phase_deg", "rubber_rate", "fluid_resistance", "delay_samples",
                    "sample_rate_hz", "samples", "seed", "target_db")
#: Most Monte Carlo samples a design file may ask for (each rebuilds and judges a plant).
MAX_UNCERTAINTY_SAMPLES = 100_000


def uncertainty_from_spec(spec, where="[uncertainty]"):
    """The uncertainty set and its sampling from a design file's ``[uncertainty]`` table, validated.

    Parameters
    ----------
    spec : dict
        The table: ranges ``actuator_gain``, ``actuator_phase_deg`` (deg), ``rubber_rate``,
        ``fluid_resistance`` as ``[low, high]``; ``delay_samples`` and ``samples`` whole numbers,
        ``sample_rate_hz`` (Hz), ``seed``, ``target_db`` (dB).  Missing keys take the defaults of
        :data:`activemount.active.robustness.DEFAULT_UNCERTAINTY` (200 samples, seed 0, target 4 dB).
    where : str
        Prefix of the messages (file and table).

    Returns
    -------
    dict
        ``set`` (:class:`~activemount.active.UncertaintySet`), ``samples``, ``seed``, ``target_db``.

    Raises
    ------
    SystemFileError
        Naming the file, the key, the value and the rule.
    """
    from ..active.robustness import DEFAULT_SAMPLES, UncertaintySet

    if not isinstance(spec, dict):
        raise SystemFileError(f"{where}: must be a table, got {spec!r:.60}")
    unknown = sorted(set(spec) - set(UNCERTAINTY_KEYS))
    if unknown:
        raise SystemFileError(f"{where}: unknown key(s) {unknown}; allowed {list(UNCERTAINTY_KEYS)}")
    for key in ("actuator_gain", "actuator_phase_deg", "rubber_rate", "fluid_resistance"):
        v = spec.get(key)
        if v is not None and not (isinstance(v, list) and len(v) == 2 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
            raise SystemFileError(f"{where}: key '{key}' = {v!r:.60} violates the rule: must be [low, high] "
                                  "(two numbers)")
    for key, lower in (("delay_samples", 0), ("samples", 1), ("seed", 0)):
        v = spec.get(key)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < lower):
            raise SystemFileError(f"{where}: key '{key}' = {v!r:.60} violates the rule: must be a whole number "
                                  f">= {lower}")
    n = spec.get("samples", DEFAULT_SAMPLES)
    if n > MAX_UNCERTAINTY_SAMPLES:
        raise SystemFileError(f"{where}: key 'samples' = {n} violates the rule: at most "
                              f"{MAX_UNCERTAINTY_SAMPLES} (each sample rebuilds and judges a plant)")
    target = spec.get("target_db", 4.0)
    if isinstance(target, bool) or not isinstance(target, (int, float)) or not np.isfinite(target):
        raise SystemFileError(f"{where}: key 'target_db' = {target!r:.60} violates the rule: must be a finite "
                              "number of dB")
    rate = spec.get("sample_rate_hz")
    if rate is not None and (isinstance(rate, bool) or not isinstance(rate, (int, float))):
        raise SystemFileError(f"{where}: key 'sample_rate_hz' = {rate!r:.60} violates the rule: must be a "
                              "positive number of Hz")
    fields = {k: (tuple(spec[k]) if isinstance(spec[k], list) else spec[k]) for k in UNCERTAINTY_KEYS[:6]
              if k in spec}
    try:
        uset = UncertaintySet(**fields)
    except ParameterError as exc:
        raise SystemFileError(f"{where}: {str(exc).replace('UncertaintySet: parameter', 'key')}") from None
    return dict(set=uset, samples=int(n), seed=int(spec.get("seed", 0)), target_db=float(target))


def _uncertainty_table(spec, where):
    """The validated ``[uncertainty]`` table of a design file, or ``None`` without one."""
    if "uncertainty" not in spec:
        return None
    return uncertainty_from_spec(spec["uncertainty"], f"{where}: [uncertainty]")


def robustness_of(design, result, *, samples=None, seed=None):
    """A design's robust performance over its ``[uncertainty]`` set (the default set without one).

    Parameters
    ----------
    design : Design
        The design file (its system, plant options and table).
    result : DesignResult
        Its synthesised controller.
    samples, seed : int, optional
        Override the table's sample count and seed.

    Returns
    -------
    RobustPerformance
        Or ``None`` for a design without a system to perturb (a factory plant).
    """
    from ..active.robustness import DEFAULT_SAMPLES, DEFAULT_UNCERTAINTY, robust_performance

    system = design.system()
    if system is None or not system.active_inputs:
        return None
    tab = design.uncertainty or dict(set=DEFAULT_UNCERTAINTY, samples=DEFAULT_SAMPLES, seed=0, target_db=4.0)
    try:
        return robust_performance(result, tab["set"], samples=tab["samples"] if samples is None else samples,
                                  seed=tab["seed"] if seed is None else seed, system=system,
                                  plant_options=design.plant_options, target_db=tab["target_db"],
                                  timeout_s=max(design.timeout_s, 0.5 * tab['samples']))
    except ParameterError as exc:
        raise SystemFileError(f"{design.path}: [uncertainty]: {exc}") from None


def run_design(path, *, robustness=None):
    """Load a design file and synthesize its controller.

    Parameters
    ----------
    path : str or Path
        The design file (TOML, see the module docstring).
    robustness : bool, optional
        Evaluate the robust performance (``DesignResult.robustness``): ``None`` (default) when the file has an
        ``[uncertainty]`` table, ``True`` always (the default set without a table), ``False`` never.

    Returns
    -------
    DesignResult
    """
    design = load_design(path)
    res = design.run()
    if robustness or (robustness is None and design.uncertainty is not None):
        res.robustness = robustness_of(design, res)
    return res


#: Deprecated names (activemount.deprecation.RENAMED_NAMES) resolve with a warning.
__getattr__ = moved_getattr(__name__)
