"""Sweep and optimisation specification files (TOML).

Common keys::

    system = "../systems/transverse_4mount.toml"   # system file, relative to this file
    modes = "real"                                 # "real" (undamped, default) or "complex"
    f_hz = 10.0                                    # optional: element rates at this frequency (default static)

    [static]                                       # optional: load case of static_deflection
    torque_nm = 150.0                              # N m about the crank axis
    gravity = [0.0, 0.0, -9.81]                    # m/s^2, reference frame

    [[variables]]                                  # optimisation and layout sweeps
    mount = "front"                                # or a list moved together, e.g. ["left", "right"]
    parameter = "stiffness.r"                      # stiffness|damping.p|q|r, position|orientation.x|y|z
    lower = 50e3                                   # parameter's unit (N/m, N s/m, m, deg)
    upper = 300e3
    factors = [1.0, -1.0]                          # optional, one per mount (mirror pairs)

    [[constraints]]                                # optimisation; called [[requirements]] in sweeps
    quantity = "frequency"                         # frequency, decoupling, tra_angle, damping_ratio,
    mode = "z"                                     #   transmitted_force, static_deflection
    lower = 5.0                                    # and/or upper
    upper = 7.0

Optimisation (``activemount optimize``)::

    [[goals]]                                      # one, or two for a Pareto front (formerly [[objectives]])
    quantity = "decoupling"
    mode = "roll"
    sense = "max"                                  # "min", "max" or "target" (with target = ...)

    [optimizer]                                    # optional
    method = "multistart"                          # "multistart", "global" or "both"
    starts = 4
    seed = 0
    maxiter = 200
    pareto_points = 9

Sweeps (``activemount sweep``)::

    [sweep]
    type = "monte_carlo"                           # or "layout" (uniform within [[variables]] bounds)
    samples = 100000
    seed = 0
    chunk_size = 20000
    backend = "inprocess"                          # or "dask"
    n_workers = 2                                  # local Dask cluster
    # scheduler = "tcp://host:8786"                # a running Dask scheduler

    [tolerances]                                   # monte_carlo
    stiffness = 0.15                               # relative: +/-15 % (uniform) or sigma (normal)
    damping = 0.0
    position_m = 0.003
    orientation_deg = 1.0
    distribution = "uniform"

    [[quantities]]                                 # optional; default frequency and decoupling of every
    quantity = "transmitted_force"                 # named mode and the TRA angle
    frequency_hz = 26.7

Every problem is a :class:`~activemount.errors.SystemFileError` naming the
file and the key.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..deprecation import renamed_fields, take_renamed
from ..errors import SystemFileError
from ..sweep.optimize import Goal
from ..sweep.quantities import StaticLoad, Variable
from ..sweep.robust import Tolerances
from ..system.support import require_supported
from ._common import take_keys, wrap_errors
from .files import as_path, read_toml
from .requirements import _constraints, _quantity, _table_list
from .system import load_system

__all__ = ["OptimizationSpec", "SweepSpec", "load_optimization_spec", "load_sweep_spec"]

_COMMON = ("system", "modes", "f_hz", "static", "description", "name")
def _common(data, src, path):
    if "system" not in data:
        raise SystemFileError(f"{src}: missing key 'system' (path of the system file)")
    if not isinstance(data["system"], str):
        raise SystemFileError(f"{src}: key 'system' must be a path (text)")
    sys_path = (path.parent / data["system"]).resolve() if not Path(data["system"]).is_absolute() else \
        Path(data["system"])
    system = load_system(sys_path)
    require_supported(system, "the nominal layout of a sweep or optimisation")
    modes = data.get("modes", "real")
    if modes not in ("real", "complex"):
        raise SystemFileError(f"{src}: key 'modes' = {modes!r} must be 'real' or 'complex'")
    f_hz = data.get("f_hz")
    if f_hz is not None and (isinstance(f_hz, bool) or not isinstance(f_hz, (int, float)) or f_hz < 0):
        raise SystemFileError(f"{src}: key 'f_hz' = {f_hz!r} must be a frequency >= 0 (Hz)")
    st = data.get("static", {})
    if not isinstance(st, dict):
        raise SystemFileError(f"{src}: key 'static' must be a table")
    take_keys(st, f"{src}: key 'static'", optional=("torque_nm", "gravity"))
    static = wrap_errors(src, "static", StaticLoad, **st)
    variables = []
    for i, t in enumerate(_table_list(data, "variables", src)):
        key = f"variables[{i}]"
        take_keys(t, f"{src}: key '{key}'", required=("mount", "parameter", "lower", "upper"), optional=("factors",))
        variables.append(wrap_errors(src, key, Variable, mount=t["mount"], parameter=t["parameter"], lower=t["lower"],
                               upper=t["upper"], factors=t.get("factors")))
    return system, modes, f_hz, static, variables

@renamed_fields(objectives="goals")
@dataclass
class OptimizationSpec:
    """A parsed optimisation file (``activemount optimize``; format in the module docstring)."""

    path: Path
    """The optimisation file."""
    system: object
    """The :class:`~activemount.system.MountingSystem` of key ``system``."""
    modes: str
    """``"real"`` (undamped) or ``"complex"`` modes."""
    f_hz: float | None
    """Frequency (Hz) at which element rates are taken; ``None`` for the static rates."""
    static: StaticLoad
    """Load case of the static deflection (torque in N m, gravity in m/s^2)."""
    variables: list
    """The :class:`~activemount.sweep.quantities.Variable` of each ``[[variables]]`` table, bounds in the
    parameter's unit (N/m, N s/m, m, deg)."""
    goals: list
    """One or two :class:`~activemount.sweep.optimize.Goal` of ``[[goals]]`` tables (two: a Pareto front); formerly
    ``objectives``."""
    constraints: list
    """The :class:`~activemount.sweep.optimize.Constraint` of each ``[[constraints]]`` table."""
    optimizer: dict = field(default_factory=dict)
    """Keyword arguments of :func:`~activemount.sweep.optimize.optimize_layout` (table ``[optimizer]``)."""

    def run(self, **overrides):
        """Run the optimisation: :func:`~activemount.sweep.optimize.optimize_layout` with the file's settings.

        Parameters
        ----------
        **overrides
            Optimizer settings (``method``, ``starts``, ...) replacing the file's; ``None`` values are ignored.

        Returns
        -------
        LayoutResult
        """
        from ..sweep.optimize import optimize_layout

        opts = dict(self.optimizer)
        opts.update({k: v for k, v in overrides.items() if v is not None})
        return wrap_errors(str(self.path), "optimizer", optimize_layout, self.system, self.variables, self.goals,
                     self.constraints, kind=self.modes, static=self.static, f_hz=self.f_hz, **opts)


def load_optimization_spec(path):
    """Read an optimisation file (see the module docstring).

    The system file is loaded and the variables are checked against it now
    (unknown mounts, rate variables on elements that are not Voigt), so a bad
    file fails before any optimisation runs.

    Parameters
    ----------
    path : str or Path
        The optimisation file (TOML); its ``system`` path is relative to its folder.

    Returns
    -------
    OptimizationSpec

    Raises
    ------
    SystemFileError
        Naming the file and the key.
    """
    path = as_path(path, "load_optimization_spec", "specification file")
    src = str(path)
    data = read_toml(path, what="specification file")
    # the former key [[objectives]] is still read, with a DeprecationWarning naming the file
    data = take_renamed(data, {"objectives": "goals"}, src, what="key", error=SystemFileError)
    take_keys(data, src, required=("system", "variables", "goals"),
              optional=_COMMON + ("variables", "goals", "constraints", "optimizer"))
    system, modes, f_hz, static, variables = _common(data, src, path)
    if not variables:
        raise SystemFileError(f"{src}: key 'variables': at least one [[variables]] table is required")
    goals = []
    for i, t in enumerate(_table_list(data, "goals", src, required=True)):
        k = f"goals[{i}]"
        q = _quantity(t, src, k, extra=("sense", "target", "scale"))
        goals.append(wrap_errors(src, k, Goal, quantity=q, sense=t.get("sense", "min"), target=t.get("target"),
                                 scale=t.get("scale")))
    if len(goals) > 2:
        raise SystemFileError(f"{src}: key 'goals': one or two goals, got {len(goals)}")
    constraints = _constraints(data, src, "constraints")
    opt = data.get("optimizer", {})
    if not isinstance(opt, dict):
        raise SystemFileError(f"{src}: key 'optimizer' must be a table")
    take_keys(opt, f"{src}: key 'optimizer'", optional=("method", "starts", "seed", "maxiter", "pareto_points",
                                                          "popsize"))
    # Validate the model now (unknown mounts, non-Voigt rate variables) rather than at run time.
    from ..sweep.quantities import LayoutModel

    wrap_errors(src, "variables", LayoutModel, system, variables, kind=modes, static=static, f_hz=f_hz)
    return OptimizationSpec(path=path, system=system, modes=modes, f_hz=f_hz, static=static, variables=variables,
                            goals=goals, constraints=constraints, optimizer=opt)


@dataclass
class SweepSpec:
    """A parsed sweep file (``activemount sweep``; format in the module docstring)."""

    path: Path
    """The sweep file."""
    system: object
    """The :class:`~activemount.system.MountingSystem` of key ``system``."""
    modes: str
    """``"real"`` (undamped) or ``"complex"`` modes."""
    f_hz: float | None
    """Frequency (Hz) at which element rates are taken; ``None`` for the static rates."""
    static: StaticLoad
    """Load case of the static deflection (torque in N m, gravity in m/s^2)."""
    variables: list
    """The :class:`~activemount.sweep.quantities.Variable` of a layout sweep (empty for Monte Carlo)."""
    type: str
    """``"monte_carlo"`` (production tolerances) or ``"layout"`` (uniform within the variables' bounds)."""
    samples: int
    """Number of designs drawn (>= 1)."""
    seed: int
    """Random-number seed of the draws (>= 0); each chunk derives its own stream from it."""
    chunk_size: int
    """Designs per chunk (>= 1), the unit of work of a backend."""
    backend: str
    """``"inprocess"`` or ``"dask"``."""
    n_workers: int | None
    """Workers of a local Dask cluster, ``None`` for Dask's default."""
    scheduler: str | None
    """Address of a running Dask scheduler (``tcp://host:8786``), ``None`` for a local cluster."""
    tolerances: Tolerances | None
    """Production tolerances of a Monte Carlo sweep (relative rates, position in m, angle in deg)."""
    requirements: list
    """The :class:`~activemount.sweep.optimize.Constraint` of each ``[[requirements]]`` table."""
    quantities: list | None
    """Quantities recorded per design; ``None`` for the defaults (frequency and decoupling of every named
    mode and the TRA angle)."""

    def run(self, samples=None, backend=None, scheduler=None, n_workers=None, progress=False, keep_samples=None,
            max_samples=None, client=None):
        """Run the sweep (:func:`~activemount.sweep.robust.monte_carlo` or ``sweep_layouts``).

        Arguments given (not ``None``) override the file's.

        Parameters
        ----------
        samples, backend, scheduler, n_workers : optional
            Replace the file's values when given.
        progress : bool
            Progress bar on stderr.
        keep_samples : bool, optional
            Keep every design's values in the result (default: the sweep functions' choice).
        max_samples : int, optional
            Raises the limit :data:`activemount.sweep.robust.MAX_SWEEP_SAMPLES` on the number of designs.
        client : distributed.Client, optional
            A connected Dask client (then the file's scheduler is not used).

        Returns
        -------
        SweepResult
        """
        from ..sweep.robust import MAX_SWEEP_SAMPLES, monte_carlo, sweep_layouts

        def pick(given, own):
            return own if given is None else given

        kw = dict(kind=self.modes, static=self.static, f_hz=self.f_hz, seed=self.seed, chunk_size=self.chunk_size,
                  backend=pick(backend, self.backend), client=client,
                  scheduler=pick(scheduler, self.scheduler) if client is None else None,
                  n_workers=pick(n_workers, self.n_workers), progress=progress, keep_samples=keep_samples,
                  max_samples=pick(max_samples, MAX_SWEEP_SAMPLES))
        n = pick(samples, self.samples)
        if self.type == "monte_carlo":
            return wrap_errors(str(self.path), "sweep", monte_carlo, self.system, n, self.tolerances, self.requirements,
                         self.quantities, **kw)
        return wrap_errors(str(self.path), "sweep", sweep_layouts, self.system, self.variables, n, self.requirements,
                     self.quantities, **kw)


def load_sweep_spec(path):
    """Read a sweep file (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The sweep file (TOML); its ``system`` path is relative to its folder.

    Returns
    -------
    SweepSpec

    Raises
    ------
    SystemFileError
        Naming the file and the key (a Monte Carlo sweep needs ``[tolerances]``,
        a layout sweep ``[[variables]]``).
    """
    path = as_path(path, "load_sweep_spec", "specification file")
    src = str(path)
    data = read_toml(path, what="specification file")
    take_keys(data, src, required=("system", "sweep"),
              optional=_COMMON + ("sweep", "variables", "tolerances", "requirements", "quantities"))
    system, modes, f_hz, static, variables = _common(data, src, path)
    sw = data["sweep"]
    if not isinstance(sw, dict):
        raise SystemFileError(f"{src}: key 'sweep' must be a table")
    take_keys(sw, f"{src}: key 'sweep'", required=("type", "samples"),
              optional=("seed", "chunk_size", "backend", "n_workers", "scheduler"))
    typ = sw["type"]
    if typ not in ("monte_carlo", "layout"):
        raise SystemFileError(f"{src}: key 'sweep.type' = {typ!r} must be 'monte_carlo' or 'layout'")
    for k, lo in (("samples", 1), ("seed", 0), ("chunk_size", 1), ("n_workers", 1)):
        v = sw.get(k)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < lo):
            raise SystemFileError(f"{src}: key 'sweep.{k}' = {v!r} must be a whole number >= {lo}")
    backend = sw.get("backend", "inprocess")
    if backend not in ("inprocess", "dask"):
        raise SystemFileError(f"{src}: key 'sweep.backend' = {backend!r} must be 'inprocess' or 'dask'")
    if "scheduler" in sw:
        from ..sweep.distributed import check_scheduler_address

        wrap_errors(src, "sweep.scheduler", check_scheduler_address, sw["scheduler"])
    tol = None
    if typ == "monte_carlo":
        t = data.get("tolerances")
        if not isinstance(t, dict):
            raise SystemFileError(f"{src}: key 'tolerances': a [tolerances] table is required for a monte_carlo sweep")
        take_keys(t, f"{src}: key 'tolerances'",
                  optional=("stiffness", "damping", "position_m", "orientation_deg", "distribution"))
        tol = wrap_errors(src, "tolerances", Tolerances, **t)
        if variables:
            raise SystemFileError(f"{src}: key 'variables' is for layout sweeps (sweep.type = 'layout')")
    elif not variables:
        raise SystemFileError(f"{src}: key 'variables': a layout sweep needs at least one [[variables]] table")
    requirements = _constraints(data, src, "requirements")
    qs = None
    if "quantities" in data:
        from ..sweep.robust import default_quantities

        qs = default_quantities() + [_quantity(t, src, f"quantities[{i}]")
                                     for i, t in enumerate(_table_list(data, "quantities", src))]
    if typ == "layout":
        from ..sweep.quantities import LayoutModel

        wrap_errors(src, "variables", LayoutModel, system, variables, kind=modes, static=static, f_hz=f_hz)
    return SweepSpec(path=path, system=system, modes=modes, f_hz=f_hz, static=static, variables=variables, type=typ,
                     samples=sw["samples"], seed=sw.get("seed", 0), chunk_size=sw.get("chunk_size", 20_000),
                     backend=backend, n_workers=sw.get("n_workers"), scheduler=sw.get("scheduler"), tolerances=tol,
                     requirements=requirements, quantities=qs)
