"""Mount-layout optimisation: rates, positions and angles against system requirements.

:func:`optimize_layout` minimises (or maximises) one or two objectives of a
:class:`~activemount.system.MountingSystem` over chosen mount parameters
within bounds, subject to requirement constraints (KED decoupling, frequency
bands, TRA alignment, transmitted force at the idle firing frequency, static
deflection).  Everything is evaluated with the batched engine:

* gradients: one batched call evaluates the design and the ``2 n_var``
  central-difference neighbours (second-order one-sided stencils at a bound),
  so a gradient costs about one stacked eigensolution, not ``2 n_var``
  separate ones; the variables are scaled to ``[0, 1]`` inside the optimiser;
* local method: SLSQP (``scipy.optimize.minimize``) from several starts (the
  given layout and a Latin hypercube), best feasible result kept;
* global method: ``scipy.optimize.differential_evolution`` on a penalised
  objective, whole populations evaluated in one batched call
  (``vectorized=True``), then polished by SLSQP with the true constraints;
* two objectives: the Pareto front by the epsilon-constraint method
  (minimise the first subject to the second below a level, for levels between
  the two single-objective optima), dominated points removed.

An optimisation that finds no feasible point returns a result with
``feasible = False`` and ``violations`` naming each violated constraint at the
best point (``raise_if_infeasible()`` turns that into an error).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from ..deprecation import warn_renamed
from ..errors import ParameterError, SolverError
from ..results import Result, json_safe
from ..validation import check, check_choice
from .batch import single_threaded_blas
from .quantities import LayoutModel, Quantity, StaticLoad, Variable

__all__ = ["Objective", "Constraint", "LayoutResult", "ParetoFront", "optimize_layout", "check_constraint_set"]

#: Tolerance on normalised constraint values for a point to count as feasible.
FEASIBILITY_TOL = 1e-6


@dataclass(frozen=True)
class Objective:
    """An objective: minimise, maximise, or bring a quantity to a target."""

    quantity: Quantity
    """What to optimise."""
    sense: str = "min"
    """``"min"``, ``"max"`` or ``"target"``."""
    target: float | None = None
    """Target value for ``sense="target"`` (quantity's unit): minimises ``((q - target)/scale)^2``."""
    scale: float | None = None
    """Normalisation (quantity's unit); default the magnitude at the initial layout (or the target)."""

    def __post_init__(self):
        if not isinstance(self.quantity, Quantity):
            raise ParameterError(f"Objective: parameter 'quantity' must be a Quantity, got {self.quantity!r}")
        check_choice("sense", self.sense, ("min", "max", "target"), where=f"objective {self.quantity.key}")
        if self.sense == "target":
            object.__setattr__(self, "target", check("target", self.target, shape=(),
                                                     where=f"objective {self.quantity.key}"))
        elif self.target is not None:
            raise ParameterError(f"objective {self.quantity.key}: parameter 'target' is only for sense = 'target'")
        if self.scale is not None:
            object.__setattr__(self, "scale", check("scale", self.scale, shape=(), positive=True,
                                                    where=f"objective {self.quantity.key}"))

    @property
    def label(self):
        if self.sense == "target":
            return f"{self.quantity.label} -> {self.target:g} {self.quantity.unit}"
        return f"{self.sense} {self.quantity.label}"


@dataclass(frozen=True)
class Constraint:
    """A requirement ``lower <= quantity <= upper`` (either bound may be absent)."""

    quantity: Quantity
    """The constrained quantity (frequency in Hz, decoupling in percent, force in N, ...)."""
    lower: float | None = None
    """Lower bound, quantity's unit."""
    upper: float | None = None
    """Upper bound, quantity's unit."""

    def __post_init__(self):
        if not isinstance(self.quantity, Quantity):
            raise ParameterError(f"Constraint: parameter 'quantity' must be a Quantity, got {self.quantity!r}")
        where = f"constraint on {self.quantity.key}"
        lo = check("lower", self.lower, shape=(), allow_none=True, where=where)
        hi = check("upper", self.upper, shape=(), allow_none=True, where=where)
        if lo is None and hi is None:
            raise ParameterError(f"{where}: give 'lower', 'upper' or both")
        if lo is not None and hi is not None and not lo <= hi:
            raise ParameterError(f"{where}: bounds reversed: lower = {lo:g} is above upper = {hi:g}")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    @property
    def interval(self):
        return (-np.inf if self.lower is None else self.lower, np.inf if self.upper is None else self.upper)

    def describe(self):
        u = self.quantity.unit
        if self.lower is not None and self.upper is not None:
            return f"{self.lower:g} <= {self.quantity.label} <= {self.upper:g} {u}".rstrip()
        if self.lower is not None:
            return f"{self.quantity.label} >= {self.lower:g} {u}".rstrip()
        return f"{self.quantity.label} <= {self.upper:g} {u}".rstrip()

    def satisfied(self, values, rtol=1e-9):
        """Elementwise test of quantity values (array) against the requirement."""
        v = np.asarray(values, float)
        lo, hi = self.interval
        tol_lo = rtol * max(abs(lo), 1.0) if np.isfinite(lo) else 0.0
        tol_hi = rtol * max(abs(hi), 1.0) if np.isfinite(hi) else 0.0
        return (v >= lo - tol_lo) & (v <= hi + tol_hi)

    def violation(self, value):
        """How far a value lies outside the interval (quantity's unit; 0 inside)."""
        lo, hi = self.interval
        return float(max(lo - value, value - hi, 0.0))


def check_constraint_set(constraints):
    """Reject constraint sets that no layout can meet.

    A bound outside a quantity's physical range (decoupling above 100 %, a TRA
    angle above 90 deg, a negative frequency ceiling), or two constraints on
    the same quantity whose intervals do not overlap.

    Parameters
    ----------
    constraints : sequence of Constraint
        The requirements (bounds in each quantity's unit).

    Raises
    ------
    ParameterError
        Naming the constraints and the reason.
    """
    by_key = {}
    for c in constraints:
        lo, hi = c.interval
        plo, phi = c.quantity.physical_range
        if lo > phi or hi < plo:
            raise ParameterError(f"infeasible constraint set: '{c.describe()}' lies outside the possible range "
                                 f"{plo:g} to {phi:g} {c.quantity.unit} of {c.quantity.label}")
        by_key.setdefault(c.quantity.key, []).append(c)
    for _key, group in by_key.items():
        lo = max(c.interval[0] for c in group)
        hi = min(c.interval[1] for c in group)
        if lo > hi:
            raise ParameterError("infeasible constraint set: " + " and ".join(f"'{c.describe()}'" for c in group)
                                 + " cannot hold together")


# ----------------------------------------------------------------------------- evaluation
class _Problem:
    """Normalised problem: u in [0, 1]^n, objective values and constraint functions g(u) >= 0."""

    def __init__(self, model, objectives, constraints, fd_step=1e-6):
        self.model = model
        self.objectives = list(objectives)
        self.constraints = list(constraints)
        self.quantities = [o.quantity for o in self.objectives] + [c.quantity for c in self.constraints]
        self.lo, self.hi = model.lower, model.upper
        self.h = fd_step
        self.n_designs = 0
        self._cache_key = None
        self._cache = None
        x0 = np.clip(model.initial(), self.lo, self.hi)
        q0 = self.quantities_at(self.to_x(self.to_u(x0))[None])[0]
        self.obj_scale = []
        for o, v in zip(self.objectives, q0[:len(self.objectives)]):
            s = o.scale or (abs(o.target) if o.sense == "target" and o.target else abs(v))
            self.obj_scale.append(s if np.isfinite(s) and s > 0 else 1.0)
        # Constraint rows: (index into quantities, sign, bound, scale) for g = sign (q - bound) / scale >= 0.
        self.rows = []
        for j, c in enumerate(self.constraints):
            qi = len(self.objectives) + j
            for bound, sign in ((c.lower, 1.0), (c.upper, -1.0)):
                if bound is not None:
                    self.rows.append((qi, sign, bound, max(abs(bound), 1e-12) if bound else 1.0, j))

    def to_u(self, x):
        return (np.asarray(x, float) - self.lo) / (self.hi - self.lo)

    def to_x(self, u):
        return self.lo + np.asarray(u, float) * (self.hi - self.lo)

    def quantities_at(self, X):
        self.n_designs += X.shape[0]
        return self.model.evaluate(X, self.quantities)

    def obj_from_q(self, Q, which):
        """Normalised objective ``which`` from quantity values (..., n_q)."""
        o = self.objectives[which]
        v = Q[..., which] / self.obj_scale[which]
        if o.sense == "min":
            return v
        if o.sense == "max":
            return -v
        return (v - o.target / self.obj_scale[which]) ** 2

    def g_from_q(self, Q):
        return np.stack([sign * (Q[..., qi] - bound) / scale for qi, sign, bound, scale, _ in self.rows], axis=-1) \
            if self.rows else np.zeros(Q.shape[:-1] + (0,))

    def stencil(self, u):
        """Quantities at u and their derivatives in u (central, one-sided at the bounds), one batch."""
        u = np.asarray(u, float)
        key = u.tobytes()
        if key == self._cache_key:
            return self._cache
        n, h = u.size, self.h
        fwd = u - h < 0  # lower bound: one-sided forward stencil
        bwd = u + h > 1
        P = np.repeat(u[None], 2 * n + 1, axis=0)
        for i in range(n):
            if fwd[i]:
                P[1 + 2 * i, i] += h
                P[2 + 2 * i, i] += 2 * h
            elif bwd[i]:
                P[1 + 2 * i, i] -= h
                P[2 + 2 * i, i] -= 2 * h
            else:
                P[1 + 2 * i, i] += h
                P[2 + 2 * i, i] -= h
        Q = self.quantities_at(self.to_x(P))
        q0 = Q[0]
        dQ = np.empty((q0.size, n))
        for i in range(n):
            a, b = Q[1 + 2 * i], Q[2 + 2 * i]
            if fwd[i]:
                dQ[:, i] = (-3 * q0 + 4 * a - b) / (2 * h)
            elif bwd[i]:
                dQ[:, i] = (3 * q0 - 4 * a + b) / (2 * h)
            else:
                dQ[:, i] = (a - b) / (2 * h)
        self._cache_key, self._cache = key, (q0, dQ)
        return q0, dQ

    # scalar objective / constraints for scipy
    def f_and_grad(self, u, which=0, weights=None):
        q0, dQ = self.stencil(u)
        if not np.all(np.isfinite(q0)):
            return 1e6, np.zeros(u.size)
        o = self.objectives[which]
        s = self.obj_scale[which]
        if o.sense == "min":
            return q0[which] / s, dQ[which] / s
        if o.sense == "max":
            return -q0[which] / s, -dQ[which] / s
        d = (q0[which] - o.target) / s
        return d * d, 2 * d * dQ[which] / s

    def g_and_jac(self, u):
        q0, dQ = self.stencil(u)
        if not self.rows:
            return np.zeros(0), np.zeros((0, u.size))
        g = np.array([sign * (q0[qi] - bound) / scale for qi, sign, bound, scale, _ in self.rows])
        J = np.array([sign * dQ[qi] / scale for qi, sign, bound, scale, _ in self.rows])
        g = np.where(np.isfinite(g), g, -1e6)
        return g, J

    def max_violation(self, u):
        g, _ = self.g_and_jac(u)
        return float(max(0.0, -g.min())) if g.size else 0.0


def _slsqp(prob, u0, which=0, extra=None, maxiter=200, ftol=1e-10):
    """SLSQP from u0 on objective ``which``; ``extra``: additional (fun, jac) inequality constraints."""
    cons = []
    if prob.rows:
        cons.append(dict(type="ineq", fun=lambda u: prob.g_and_jac(u)[0], jac=lambda u: prob.g_and_jac(u)[1]))
    for fun, jac in (extra or []):
        cons.append(dict(type="ineq", fun=fun, jac=jac))
    res = scipy.optimize.minimize(lambda u: prob.f_and_grad(u, which)[0], np.clip(u0, 0, 1),
                                  jac=lambda u: prob.f_and_grad(u, which)[1], method="SLSQP",
                                  bounds=[(0.0, 1.0)] * u0.size, constraints=cons,
                                  options=dict(maxiter=maxiter, ftol=ftol))
    u = np.clip(res.x, 0, 1)
    viol = prob.max_violation(u)
    for fun, _ in (extra or []):
        viol = max(viol, float(max(0.0, -np.min(fun(u)))))
    return dict(u=u, f=prob.f_and_grad(u, which)[0], violation=viol, success=bool(res.success),
                message=str(res.message), nit=int(res.nit))


def _better(a, b):
    """Is run a better than run b (feasible first, then objective, then violation)?"""
    fa, fb = a["violation"] <= FEASIBILITY_TOL, b["violation"] <= FEASIBILITY_TOL
    if fa != fb:
        return fa
    if fa:
        return a["f"] < b["f"]
    return a["violation"] < b["violation"]


def _solve(prob, which, method, starts, seed, maxiter, u_init, extra=None, popsize=15):
    """Best run over the chosen method(s); returns (best run, list of runs)."""
    runs = []
    n = prob.lo.size
    if method in ("multistart", "both"):
        U = [u_init]
        if starts > 1:
            from scipy.stats import qmc

            U += list(qmc.LatinHypercube(d=n, seed=seed).random(starts - 1))
        for i, u0 in enumerate(U):
            r = _slsqp(prob, np.asarray(u0), which, extra, maxiter)
            r["start"] = "initial" if i == 0 else f"lhs{i}"
            runs.append(r)
    if method in ("global", "both"):
        def penalised(Ut):  # Ut: (n, S), one batched call per population
            Ut = np.atleast_2d(Ut.T if Ut.ndim == 2 else Ut[None])
            Q = prob.quantities_at(prob.to_x(Ut))
            f = prob.obj_from_q(Q, which)
            g = prob.g_from_q(Q)
            pen = np.sum(np.minimum(g, 0.0) ** 2, axis=-1)
            for fun, _ in (extra or []):
                pen = pen + np.array([np.sum(np.minimum(fun(u), 0.0) ** 2) for u in Ut])
            out = f + 1e4 * pen
            return np.where(np.isfinite(out), out, 1e12)

        de = scipy.optimize.differential_evolution(penalised, [(0.0, 1.0)] * n, seed=seed, maxiter=maxiter,
                                                   popsize=popsize, tol=1e-8, polish=False, vectorized=True,
                                                   updating="deferred", x0=np.clip(u_init, 0, 1))
        r = _slsqp(prob, de.x, which, extra, maxiter)
        r["start"] = "differential_evolution"
        runs.append(r)
    best = runs[0]
    for r in runs[1:]:
        if _better(r, best):
            best = r
    return best, runs


@dataclass
class ParetoFront(Result):
    """Non-dominated layouts for two objectives.

    Attributes
    ----------
    objectives : list of Objective
    values : ndarray (n_points, 2)
        Objective quantities (their own units) along the front.
    x : ndarray (n_points, n_var)
        Variable values of each point.
    feasible : ndarray (n_points,), bool
    """

    objectives: list
    values: np.ndarray
    x: np.ndarray
    feasible: np.ndarray

    def summary(self):
        """One line per point of the front: the two objective values and feasibility."""
        a, b = (o.label for o in self.objectives)
        lines = [f"Pareto front, {len(self.values)} points: {a} against {b}"]
        lines += [f"  {v[0]:12.6g} {v[1]:12.6g}{'' if ok else '  (infeasible)'}"
                  for v, ok in zip(self.values, self.feasible)]
        return "\n".join(lines)

    def to_dict(self):
        """Objective labels, values, variables and feasibility of every point, as JSON data."""
        return json_safe(dict(objectives=[o.label for o in self.objectives], values=self.values,
                              x=self.x, feasible=self.feasible))

    def plot(self, ax=None):
        """The front in the plane of the two objectives."""
        from ..plotting.sweep import plot_pareto

        return plot_pareto(self, ax=ax)


@dataclass
class LayoutResult(Result):
    """Result of :func:`optimize_layout`.

    Attributes
    ----------
    variable_names : list of str
    x, x_initial : ndarray (n_var,)
        Best and initial variable values (physical units).
    objective_values : dict
        Objective quantity (own unit) at the best point, by quantity key.
    constraint_values : dict
        Constrained quantity at the best point, by quantity key.
    feasible : bool
    violations : list of str
        Each constraint violated at the best point, with value and requirement.
    system : MountingSystem
        The layout at the best point (a real system: ``system.modes()`` works).
    runs : list of dict
        Every local run (start, objective, max violation, success, message).
    objectives : list of Objective
        What was optimised.
    constraints : list of Constraint
        The requirements imposed.
    pareto : ParetoFront or None
        The front when there are two objectives.
    n_designs : int
        Designs evaluated by the batched engine.
    elapsed_s : float
        Wall time of the optimisation, s.
    initial_values : dict
        Objective and constrained quantities at the initial layout, by quantity key.
    variables : list of Variable
        The variables (names, bounds, units), in the order of ``x``.
    """

    variable_names: list
    x: np.ndarray
    x_initial: np.ndarray
    objectives: list
    constraints: list
    objective_values: dict
    constraint_values: dict
    feasible: bool
    violations: list
    system: object
    runs: list
    pareto: ParetoFront | None = None
    n_designs: int = 0
    elapsed_s: float = 0.0
    initial_values: dict = field(default_factory=dict)
    variables: list = field(default_factory=list)

    @property
    def message(self):
        if self.feasible:
            return "feasible optimum found"
        return "no feasible layout found; violated at the best point: " + "; ".join(self.violations)

    def raise_if_infeasible(self):
        """Raise :class:`~activemount.errors.SolverError` listing the violated constraints."""
        if not self.feasible:
            raise SolverError(self.message)
        return self

    def table(self):
        """Deprecated name of :meth:`summary`."""
        warn_renamed("table()", "summary()", "LayoutResult", "method", stacklevel=3)
        return self.summary()

    def summary(self):
        """Variables (initial, optimum), objectives, constraints and how the search went."""
        lines = [f"{'variable':<32} {'initial':>12} {'optimum':>12}"]
        for nm, a, b in zip(self.variable_names, self.x_initial, self.x):
            lines.append(f"{nm:<32} {a:12.6g} {b:12.6g}")
        lines.append("")
        for o in self.objectives:
            k = o.quantity.key
            lines.append(f"objective {o.label}: {self.initial_values.get(k, np.nan):.6g} -> "
                         f"{self.objective_values[k]:.6g} {o.quantity.unit}")
        for c in self.constraints:
            k = c.quantity.key
            ok = "ok" if bool(c.satisfied(self.constraint_values[k])) else "VIOLATED"
            lines.append(f"constraint {c.describe()}: {self.constraint_values[k]:.6g} ({ok})")
        lines.append(f"{self.message}; {len(self.runs)} local runs, {self.n_designs} designs evaluated "
                     f"in {self.elapsed_s:.2f} s")
        return "\n".join(lines)

    def to_dict(self):
        """Variables, objective and constraint values, feasibility and the runs, as JSON data."""
        return json_safe(dict(variables=dict(zip(self.variable_names, map(float, self.x))),
                    initial=dict(zip(self.variable_names, map(float, self.x_initial))),
                    objectives={k: float(v) for k, v in self.objective_values.items()},
                    constraints={k: float(v) for k, v in self.constraint_values.items()},
                    feasible=bool(self.feasible), violations=list(self.violations),
                    runs=[dict(start=r["start"], objective=float(r["f"]), max_violation=float(r["violation"]),
                               success=r["success"], message=r["message"]) for r in self.runs],
                    pareto=None if self.pareto is None else self.pareto.to_dict(),
                    n_designs=int(self.n_designs), elapsed_s=float(self.elapsed_s)))

    def plot(self, ax=None):
        """Pareto front when there is one, else the objective/constraint values against their requirements."""
        from ..plotting.sweep import plot_layout_result

        return plot_layout_result(self, ax=ax)


def _as_list(items, cls, what):
    if items is None:
        return []
    if isinstance(items, cls):
        return [items]
    items = list(items)
    for it in items:
        if not isinstance(it, cls):
            raise ParameterError(f"optimize_layout: every {what} must be a {cls.__name__}, got {it!r}")
    return items


def optimize_layout(system, variables, objectives, constraints=(), *, kind="real", static=None, f_hz=None,
                    method="multistart", starts=4, seed=0, maxiter=200, pareto_points=9, popsize=15,
                    initial=None):
    """Optimise mount rates, positions and angles of a mounting system.

    Parameters
    ----------
    system : MountingSystem
        Rigid base.  Non-Voigt elements keep their rates at ``f_hz`` (static by default) and cannot be variables.
    variables : sequence of Variable
    objectives : Objective or sequence of one or two
        Two objectives produce a Pareto front (``result.pareto``); the
        returned best point is then the first objective's optimum.
    constraints : sequence of Constraint
    kind : {"real", "complex"}
        Modes behind the modal quantities (undamped real modes by default, the
        field's usual KED; complex for damping ratios).
    static : StaticLoad, optional
        Load case of ``static_deflection``.
    method : {"multistart", "global", "both"}
        SLSQP from ``starts`` points (the given layout and a Latin hypercube),
        differential evolution polished by SLSQP, or both.
    starts : int
    seed : int
    maxiter : int
        Iteration limit of each local run and of differential evolution.
    pareto_points : int
        Points on the Pareto front (two objectives).
    initial : array_like, optional
        Starting variable values (physical units); default the system's own.

    Returns
    -------
    LayoutResult

    Raises
    ------
    ParameterError
        Bad specification: unknown mount or parameter, reversed bounds, no or
        more than two objectives, an infeasible constraint set.
    """
    # One BLAS thread throughout: SLSQP's small dense algebra then gives the same bits whatever the
    # process's thread settings (a Dask client in the same process changes them), so runs are reproducible,
    # and tiny-matrix BLAS is faster single-threaded on this machine anyway.
    with single_threaded_blas():
        return _optimize_layout(system, variables, objectives, constraints, kind=kind, static=static, f_hz=f_hz,
                                method=method, starts=starts, seed=seed, maxiter=maxiter,
                                pareto_points=pareto_points, popsize=popsize, initial=initial)


def _optimize_layout(system, variables, objectives, constraints, *, kind, static, f_hz, method, starts, seed,
                     maxiter, pareto_points, popsize, initial):
    t0 = time.perf_counter()
    variables = _as_list(variables, Variable, "variable")
    objectives = _as_list(objectives, Objective, "objective")
    constraints = _as_list(constraints, Constraint, "constraint")
    if not variables:
        raise ParameterError("optimize_layout: at least one variable is required")
    if not 1 <= len(objectives) <= 2:
        raise ParameterError(f"optimize_layout: one or two objectives are required, got {len(objectives)}")
    check_choice("method", method, ("multistart", "global", "both"))
    starts = check("starts", starts, integer=True, lower=1, upper=1000)
    maxiter = check("maxiter", maxiter, shape=(), integer=True, lower=1, upper=10_000)
    popsize = check("popsize", popsize, shape=(), integer=True, lower=4, upper=500)
    seed = check("seed", seed, shape=(), integer=True, lower=0)
    pareto_points = check("pareto_points", pareto_points, integer=True, lower=2, upper=200)
    check_constraint_set(constraints)
    model = LayoutModel(system, variables, kind=kind, static=static if static is not None else StaticLoad(), f_hz=f_hz)
    prob = _Problem(model, objectives, constraints)
    x_init = model.initial() if initial is None else check("initial", initial, shape=(model.n_var,))
    u_init = np.clip(prob.to_u(x_init), 0, 1)
    q_init = prob.quantities_at(prob.to_x(u_init)[None])[0]

    best, runs = _solve(prob, 0, method, starts, seed, maxiter, u_init, popsize=popsize)
    front = None
    if len(objectives) == 2:
        best2, runs2 = _solve(prob, 1, method, starts, seed, maxiter, u_init, popsize=popsize)
        runs += runs2
        f2_at = lambda u: prob.f_and_grad(u, 1)[0]  # noqa: E731
        lo2, hi2 = f2_at(best2["u"]), f2_at(best["u"])
        pts = [best["u"], best2["u"]]
        levels = np.linspace(hi2, lo2, pareto_points)[1:-1] if hi2 > lo2 else []
        u_prev = best["u"]
        for eps in levels:
            extra = [(lambda u, e=eps: np.array([e - prob.f_and_grad(u, 1)[0]]),
                      lambda u: -prob.f_and_grad(u, 1)[1][None, :])]
            cands = [_slsqp(prob, u_prev, 0, extra, maxiter), _slsqp(prob, best2["u"], 0, extra, maxiter)]
            r = cands[0] if _better(cands[0], cands[1]) else cands[1]
            r["start"] = f"pareto eps={eps:.4g}"
            runs.append(r)
            pts.append(r["u"])
            u_prev = r["u"]
        U = np.array(pts)
        Q = prob.quantities_at(prob.to_x(U))
        F = np.stack([prob.obj_from_q(Q, 0), prob.obj_from_q(Q, 1)], axis=1)
        feas = np.array([prob.max_violation(u) <= FEASIBILITY_TOL for u in U])
        keep = []
        for i in range(len(U)):
            dominated = any(np.all(F[j] <= F[i] + 1e-12) and np.any(F[j] < F[i] - 1e-12) for j in range(len(U))
                            if j != i and feas[j] >= feas[i])
            if not dominated:
                keep.append(i)
        keep = sorted(set(keep), key=lambda i: F[i, 0])
        # drop duplicates (the anchors can coincide with level points)
        uniq = []
        for i in keep:
            if not any(np.allclose(F[i], F[j], rtol=1e-9, atol=1e-12) for j in uniq):
                uniq.append(i)
        front = ParetoFront(objectives=objectives, values=Q[uniq][:, :2], x=prob.to_x(U[uniq]), feasible=feas[uniq])

    u = best["u"]
    x = prob.to_x(u)
    q = prob.quantities_at(x[None])[0]
    no = len(objectives)
    violations = []
    for j, c in enumerate(constraints):
        v = q[no + j]
        if not (np.isfinite(v) and bool(c.satisfied(v, rtol=1e-6))):
            violations.append(f"{c.describe()} violated: value {v:.6g} {c.quantity.unit}".rstrip())
    return LayoutResult(
        variable_names=model.variable_names, x=x, x_initial=np.asarray(x_init, float),
        objectives=objectives, constraints=constraints,
        objective_values={o.quantity.key: float(q[i]) for i, o in enumerate(objectives)},
        constraint_values={c.quantity.key: float(q[no + j]) for j, c in enumerate(constraints)},
        feasible=not violations, violations=violations, system=model.system_at(x), runs=runs, pareto=front,
        n_designs=prob.n_designs, elapsed_s=time.perf_counter() - t0,
        initial_values={k.key: float(v) for k, v in zip(prob.quantities, q_init)}, variables=list(model.variables))
