"""Mount-layout optimisation: rates, positions and angles against system requirements.

:func:`optimize_layout` minimises (or maximises) one or two goals of a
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
  goal, whole populations evaluated in one batched call
  (``vectorized=True``), then polished by SLSQP with the true constraints;
* two goals: the Pareto front by the epsilon-constraint method
  (minimise the first subject to the second below a level, for levels between
  the two single-goal optima), dominated points removed.

The search judges the constraints with the batched engine (constant element
rates, the file's ``modes``).  ``activemount study`` judges the same
requirements twice on the single system: on the real modes with static rates
*and* on the complex modes with every element's frequency-dependent ``K(s)``
(a hydraulic mount stiffens near its track resonance, and damping mixes
closely spaced modes).  With ``verify=True`` (the default) the best layout is
judged that way too (:func:`study_basis_checks`, the study's own function),
and when it fails a constraint there the search is corrected and run again
from it: each failing requirement becomes an extra constraint on a batched
surrogate of the study's value (complex modes with the rates taken at the
mode's frequency, or the static rates) shifted by the surrogate's error at
the current layout, a bound aimed :data:`VERIFY_MARGIN` inside; at most
:data:`VERIFY_ROUNDS` rounds.  ``feasible`` is true only when the layout
meets every constraint as the study judges it.

An optimisation that finds no feasible point returns a result with
``feasible = False`` and ``violations`` naming each violated constraint at the
best point (``raise_if_infeasible()`` turns that into an error).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from ..deprecation import RenamedKeyDict, moved_getattr, renamed_fields, renamed_keywords, warn_renamed
from ..errors import ActiveMountError, ParameterError, SolverError
from ..results import Result, json_safe
from ..validation import check, check_choice
from .batch import single_threaded_blas
from .quantities import LayoutModel, Quantity, StaticLoad, Variable

__all__ = ["Goal", "Constraint", "LayoutResult", "ParetoFront", "optimize_layout", "check_constraint_set",
           "study_basis_checks", "FEASIBILITY_TOL", "VERIFY_ROUNDS", "VERIFY_MARGIN"]

#: Tolerance on normalised constraint values for a point to count as feasible.
FEASIBILITY_TOL = 1e-6
#: Correction rounds at most after the search when the best layout fails a constraint as the study judges it.
VERIFY_ROUNDS = 6
#: In a correction round, each corrected bound is aimed this far inside (relative to the bound's magnitude, or
#: absolute below 1): the correction is a fixed-point iteration, and without a margin the layout would land
#: on the bound from either side, failing the study's exact test half the time.
VERIFY_MARGIN = 1e-4


@dataclass(frozen=True)
class Goal:
    """A goal of the layout optimiser: minimise, maximise, or bring a quantity to a target.

    ``Objective`` is its deprecated name.
    """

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
            raise ParameterError(f"Goal: parameter 'quantity' must be a Quantity, got {self.quantity!r}")
        check_choice("sense", self.sense, ("min", "max", "target"), where=f"goal {self.quantity.key}")
        if self.sense == "target":
            object.__setattr__(self, "target", check("target", self.target, shape=(),
                                                     where=f"goal {self.quantity.key}"))
        elif self.target is not None:
            raise ParameterError(f"goal {self.quantity.key}: parameter 'target' is only for sense = 'target'")
        if self.scale is not None:
            object.__setattr__(self, "scale", check("scale", self.scale, shape=(), positive=True,
                                                    where=f"goal {self.quantity.key}"))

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
    """Normalised problem: u in [0, 1]^n, goal values and constraint functions g(u) >= 0."""

    def __init__(self, model, goals, constraints, fd_step=1e-6):
        self.model = model
        self.goals = list(goals)
        self.constraints = list(constraints)
        self.quantities = [o.quantity for o in self.goals] + [c.quantity for c in self.constraints]
        self.lo, self.hi = model.lower, model.upper
        self.h = fd_step
        self.n_designs = 0
        self._cache_key = None
        self._cache = None
        x0 = np.clip(model.initial(), self.lo, self.hi)
        q0 = self.quantities_at(self.to_x(self.to_u(x0))[None])[0]
        self.obj_scale = []
        for o, v in zip(self.goals, q0[:len(self.goals)]):
            s = o.scale or (abs(o.target) if o.sense == "target" and o.target else abs(v))
            self.obj_scale.append(s if np.isfinite(s) and s > 0 else 1.0)
        # Constraint rows: (index into quantities, sign, bound, scale) for g = sign (q - bound) / scale >= 0.
        self.rows = []
        for j, c in enumerate(self.constraints):
            qi = len(self.goals) + j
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
        """Normalised goal ``which`` from quantity values (..., n_q)."""
        o = self.goals[which]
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

    # scalar goal / constraints for scipy
    def f_and_grad(self, u, which=0, weights=None):
        q0, dQ = self.stencil(u)
        if not np.all(np.isfinite(q0)):
            return 1e6, np.zeros(u.size)
        o = self.goals[which]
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
    """SLSQP from u0 on goal ``which``; ``extra``: additional (fun, jac) inequality constraints."""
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
    """Is run a better than run b (feasible first, then goal, then violation)?"""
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


# ----------------------------------------------------------------------------- the study's basis
def study_basis_checks(system, constraints, static=None):
    """The constraints judged on one layout as ``activemount study`` judges its requirements.

    Real modes with static rates and complex modes with every element's
    frequency-dependent stiffness, each value tested against its bounds
    (:func:`activemount.assessment.check_requirements`, the study's own
    function; the static deflection under ``static``'s weight and torque).

    Parameters
    ----------
    system : MountingSystem
    constraints : sequence of Constraint
    static : StaticLoad, optional
        Load case of ``static_deflection``; default no torque, standard gravity.

    Returns
    -------
    (RequirementChecks, ModeResult)
        The checks and the complex modes they were taken from (a
        :class:`~activemount.system.modes.ModeAssignmentWarning` of the
        complex modes is not issued here: the study of the layout reports it).
    """
    import warnings

    from ..assessment import check_requirements, static_deflection
    from ..system.modes import ModeAssignmentWarning

    st = static if static is not None else StaticLoad()
    real = system.modes("real")
    with warnings.catch_warnings():  # a candidate's near-tie is not news; the study of the result reports its own
        warnings.simplefilter("ignore", ModeAssignmentWarning)
        cplx = system.modes("complex")
    sd = static_deflection(system, st.torque_nm, st.gravity)
    return check_requirements(system, constraints, real, cplx, sd, source="optimize_layout"), cplx


def _basis_frequency(quantity, cplx):
    """Frequency (Hz) at which the batched surrogate of a complex-mode value takes the element rates."""
    if quantity.name == "transmitted_force":
        return float(quantity.frequency_hz)
    if quantity.name == "tra_angle" or quantity.mode == "roll":
        return float(cplx.natural_frequency_hz[cplx.roll_mode])
    return float(cplx.natural_frequency_hz[int(np.argmax(cplx.ked[cplx.dof_names.index(quantity.mode)]))])


def _study_failures(checks):
    """``(constraint index, basis)`` of every requirement the study would report not met."""
    return [(j, basis) for j, c in enumerate(checks.checks)
            for basis, ok in (("static", c.pass_static), ("complex", c.pass_complex)) if ok is False]


#: Surrogate frequencies closer than this (relative) share one batched model.
_SAME_FREQUENCY = 0.1


def _surrogates(model, constraints, pairs, cplx, x=None, checks=None, fd_step=1e-6):
    """Batched stand-ins for the study's values: a :class:`_Problem` per model, constraints shifted to match.

    ``pairs``: ``(constraint index, basis)``; basis ``"static"`` is the real modes with static rates (exact in
    the batched engine), ``"complex"`` the complex modes with every element's rates at the frequency of the
    constraint's mode in ``cplx`` (nearby frequencies share one model).  With ``checks`` (the study's values
    at layout ``x``) each bound is shifted by the surrogate's error there and aimed :data:`VERIFY_MARGIN`
    inside; without, the bounds are the constraints' own.
    """
    groups = []  # [kind, f or None, [(j, study value)]]
    for j, basis in pairs:
        q = constraints[j].quantity
        value = None if checks is None else (checks.checks[j].value_static if basis == "static" else
                                             checks.checks[j].value_complex)
        if basis == "static" or q.name == "static_deflection":  # the same in every basis
            kind, f = "real", None
        else:
            kind, f = "complex", _basis_frequency(q, cplx)
        for g in groups:
            near = f is None if g[1] is None else f is not None and abs(f - g[1]) <= _SAME_FREQUENCY * g[1]
            if g[0] == kind and near:
                g[2].append((j, value))
                break
        else:
            groups.append([kind, f, [(j, value)]])
    out = []
    for kind, f, items in groups:
        sur = LayoutModel(model.system, list(model.variables), kind=kind, static=model.static, f_hz=f)
        here = None if checks is None else sur.evaluate(x[None], [constraints[j].quantity for j, _ in items])[0]
        shifted = []
        for i, (j, value) in enumerate(items):
            c = constraints[j]
            if checks is None:
                shifted.append(c)
                continue
            d = value - here[i]  # the surrogate's error at this layout
            m = VERIFY_MARGIN * max(abs(c.lower if c.lower is not None else c.upper), 1.0)
            lo = None if c.lower is None else c.lower - d + m
            hi = None if c.upper is None else c.upper - d - m
            if lo is not None and hi is not None and lo > hi:
                lo = hi = 0.5 * (lo + hi)
            shifted.append(Constraint(c.quantity, lo, hi))
        out.append(_Problem(sur, [], shifted, fd_step=fd_step))
    return out


def _as_extra(surrogates):
    """The surrogates' constraints as extra ``(fun, jac)`` inequality constraints of :func:`_slsqp`."""
    return [(lambda u, sp=sp: sp.g_and_jac(u)[0], lambda u, sp=sp: sp.g_and_jac(u)[1]) for sp in surrogates]


def _search_pairs(constraints, kind, f_hz):
    """The study's bases the search adds to its own: the complex modes, and the static rates unless searched."""
    pairs = [(j, "complex") for j, c in enumerate(constraints) if c.quantity.name != "static_deflection"]
    if kind != "real" or f_hz is not None:
        pairs += [(j, "static") for j in range(len(constraints))]
    return pairs


def _correct(model, prob, constraints, static, best, maxiter, rounds, pairs, checks, cplx):
    """Correct the best run until the study's basis is met (module docstring).

    Returns ``(best run, checks, rounds run, runs added, why the checks could not be made or None)``.
    """
    runs, active = [], set(pairs)
    k = 0
    while _study_failures(checks) and k < rounds and best["violation"] <= FEASIBILITY_TOL:
        k += 1
        active |= set(_study_failures(checks))
        surrogates = _surrogates(model, constraints, sorted(active), cplx, prob.to_x(best["u"]), checks, prob.h)
        r = _slsqp(prob, best["u"], 0, _as_extra(surrogates), maxiter)
        prob.n_designs += sum(sp.n_designs for sp in surrogates)
        r["start"] = f"study-basis correction {k}"
        runs.append(r)
        if r["violation"] > FEASIBILITY_TOL:
            break  # no layout meets the corrected constraints near this one: keep the best and its checks
        try:
            checks_r, cplx_r = study_basis_checks(model.system_at(prob.to_x(r["u"])), constraints, static)
        except ActiveMountError as exc:
            return best, checks, k, runs, f"{type(exc).__name__}: {exc}"
        best, checks, cplx = r, checks_r, cplx_r
    return best, checks, k, runs, None


@renamed_fields(objectives="goals")
@dataclass
class ParetoFront(Result):
    """Non-dominated layouts for two goals.

    Attributes
    ----------
    goals : list of Goal
        The two goals (``objectives`` is its deprecated name).
    values : ndarray (n_points, 2)
        The goals' quantities (their own units) along the front.
    x : ndarray (n_points, n_var)
        Variable values of each point.
    feasible : ndarray (n_points,), bool
    """

    goals: list
    values: np.ndarray
    x: np.ndarray
    feasible: np.ndarray

    def summary(self):
        """One line per point of the front: the two goals' values and feasibility."""
        a, b = (o.label for o in self.goals)
        lines = [f"Pareto front, {len(self.values)} points: {a} against {b}"]
        lines += [f"  {v[0]:12.6g} {v[1]:12.6g}{'' if ok else '  (infeasible)'}"
                  for v, ok in zip(self.values, self.feasible)]
        return "\n".join(lines)

    def to_dict(self):
        """Goal labels, values, variables and feasibility of every point, as JSON data (key ``goals``;
        ``objectives`` still reads, deprecated)."""
        return RenamedKeyDict(json_safe(dict(goals=[o.label for o in self.goals], values=self.values,
                                             x=self.x, feasible=self.feasible)),
                              {"objectives": "goals"}, "ParetoFront.to_dict")

    def plot(self, ax=None):
        """The front in the plane of the two goals."""
        from ..plotting.sweep import plot_pareto

        return plot_pareto(self, ax=ax)


@renamed_fields(objectives="goals", objective_values="goal_values")
@dataclass
class LayoutResult(Result):
    """Result of :func:`optimize_layout`.

    Attributes
    ----------
    variable_names : list of str
    x, x_initial : ndarray (n_var,)
        Best and initial variable values (physical units).
    goal_values : dict
        Each goal's quantity (own unit) at the best point, by quantity key (``objective_values`` is its
        deprecated name).
    constraint_values : dict
        Constrained quantity at the best point, by quantity key.
    feasible : bool
    violations : list of str
        Each constraint violated at the best point, with value and requirement.
    system : MountingSystem
        The layout at the best point (a real system: ``system.modes()`` works).
    runs : list of dict
        Every local run (start, normalised goal value, max violation, success, message).
    goals : list of Goal
        What was optimised (``objectives`` is its deprecated name).
    constraints : list of Constraint
        The requirements imposed.
    pareto : ParetoFront or None
        The front when there are two goals.
    n_designs : int
        Designs evaluated by the batched engine.
    elapsed_s : float
        Wall time of the optimisation, s.
    initial_values : dict
        The goals' and constrained quantities at the initial layout, by quantity key.
    variables : list of Variable
        The variables (names, bounds, units), in the order of ``x``.
    study_checks : RequirementChecks or None
        The constraints at the best point as ``activemount study`` judges them (real modes with static rates
        and complex modes with the frequency-dependent elements; :func:`study_basis_checks`); ``None`` when
        not judged (``verify=False``, no constraints, or :attr:`verify_error`).
    verify_error : str or None
        Why the best point could not be judged as the study judges it (then it is not called feasible).
    verify_rounds : int
        Correction rounds run because the study's basis was not met.
    verify_s : float
        Wall time of the judging and the corrections, s (included in :attr:`elapsed_s`).
    basis : str
        What the search judged the constraints on, in words.
    """

    variable_names: list
    x: np.ndarray
    x_initial: np.ndarray
    goals: list
    constraints: list
    goal_values: dict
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
    study_checks: object = None
    verify_error: str | None = None
    verify_rounds: int = 0
    verify_s: float = 0.0
    basis: str = "real modes with static rates (batched engine)"

    @property
    def study_violations(self):
        """Each constraint not met at the best point as the study judges it, with its value and basis."""
        if self.study_checks is None:
            return []
        out = []
        for c in self.study_checks.checks:
            for name, v, ok in (("real modes with static rates", c.value_static, c.pass_static),
                                ("complex modes", c.value_complex, c.pass_complex)):
                if ok is False:
                    out.append(f"{c.requirement} not met on the {name}: value {v:.6g} {c.unit}".rstrip())
        return out

    @property
    def message(self):
        if self.feasible:
            judged = "; every constraint also met as activemount study judges it (real modes with static rates " \
                     "and complex modes)" if self.study_checks is not None else ""
            return "feasible optimum found" + judged
        if self.violations:
            return "no feasible layout found; violated at the best point: " + "; ".join(self.violations)
        if self.verify_error is not None:
            return (f"not called feasible: the best layout meets every constraint on the {self.basis}, but it could "
                    f"not be judged as activemount study judges it ({self.verify_error})")
        return (f"no layout found that meets every constraint as activemount study judges it: the best layout meets "
                f"them on the {self.basis}, but " + "; ".join(self.study_violations)
                + (f" (after {self.verify_rounds} correction rounds)" if self.verify_rounds else ""))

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
        """Variables (initial, optimum), goals, constraints and how the search went."""
        lines = [f"{'variable':<32} {'initial':>12} {'optimum':>12}"]
        for nm, a, b in zip(self.variable_names, self.x_initial, self.x):
            lines.append(f"{nm:<32} {a:12.6g} {b:12.6g}")
        lines.append("")
        for o in self.goals:
            k = o.quantity.key
            lines.append(f"goal {o.label}: {self.initial_values.get(k, np.nan):.6g} -> "
                         f"{self.goal_values[k]:.6g} {o.quantity.unit}")
        study = {} if self.study_checks is None else {c.key: c for c in self.study_checks.checks}

        def judged(v, ok):
            return "-" if v is None else f"{v:.6g} ({'ok' if ok else 'VIOLATED'})"

        for c in self.constraints:
            k = c.quantity.key
            ok = "ok" if bool(c.satisfied(self.constraint_values[k])) else "VIOLATED"
            line = f"constraint {c.describe()}: {self.constraint_values[k]:.6g} ({ok})"
            if k in study:
                sc = study[k]
                line += (f"; as the study judges it: static rates {judged(sc.value_static, sc.pass_static)}, "
                         f"complex modes {judged(sc.value_complex, sc.pass_complex)}")
            lines.append(line)
        lines.append(f"the search judged the constraints on the {self.basis}" + (
            "" if self.study_checks is None else
            f"; the best layout was judged again as activemount study judges it in {self.verify_s:.2f} s"
            + (f" ({self.verify_rounds} correction rounds)" if self.verify_rounds else "")))
        lines.append(f"{self.message}; {len(self.runs)} local runs, {self.n_designs} designs evaluated "
                     f"in {self.elapsed_s:.2f} s")
        return "\n".join(lines)

    def to_dict(self):
        """Variables, goal and constraint values, feasibility and the runs, as JSON data.

        Keys ``goals`` and each run's ``goal`` were ``objectives`` and ``objective`` (still read, deprecated).
        """
        out = json_safe(dict(variables=dict(zip(self.variable_names, map(float, self.x))),
                    initial=dict(zip(self.variable_names, map(float, self.x_initial))),
                    goals={k: float(v) for k, v in self.goal_values.items()},
                    constraints={k: float(v) for k, v in self.constraint_values.items()},
                    feasible=bool(self.feasible), violations=list(self.violations),
                    runs=[dict(start=r["start"], goal=float(r["f"]), max_violation=float(r["violation"]),
                               success=r["success"], message=r["message"]) for r in self.runs],
                    pareto=None if self.pareto is None else self.pareto.to_dict(),
                    n_designs=int(self.n_designs), elapsed_s=float(self.elapsed_s), basis=self.basis,
                    message=self.message,
                    study_basis=None if self.study_checks is None else self.study_checks.to_dict(),
                    study_violations=self.study_violations, verify_error=self.verify_error,
                    verify_rounds=int(self.verify_rounds), verify_s=float(self.verify_s)))
        out["runs"] = [RenamedKeyDict(r, {"objective": "goal"}, "LayoutResult.to_dict") for r in out["runs"]]
        return RenamedKeyDict(out, {"objectives": "goals"}, "LayoutResult.to_dict")

    def plot(self, ax=None):
        """Pareto front when there is one, else the goal/constraint values against their requirements."""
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


@renamed_keywords(objectives="goals")
def optimize_layout(system, variables, goals, constraints=(), *, kind="real", static=None, f_hz=None,
                    method="multistart", starts=4, seed=0, maxiter=200, pareto_points=9, popsize=15,
                    initial=None, verify=True):
    """Optimise mount rates, positions and angles of a mounting system.

    Parameters
    ----------
    system : MountingSystem
        Rigid base.  Non-Voigt elements keep their rates at ``f_hz`` (static by default) and cannot be variables.
    variables : sequence of Variable
    goals : Goal or sequence of one or two
        What to minimise, maximise or bring to a target (``objectives``
        is its deprecated name).  Two goals produce a Pareto front
        (``result.pareto``); the returned best point is then the first
        goal's optimum.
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
        Points on the Pareto front (two goals).
    initial : array_like, optional
        Starting variable values (physical units); default the system's own.
    verify : bool
        Judge the best layout as ``activemount study`` judges its requirements
        (real modes with static rates and complex modes with the
        frequency-dependent elements, :func:`study_basis_checks`), search with
        a batched stand-in for the complex modes, and, when the best layout
        fails there, correct the search (module docstring); ``feasible`` then
        means met on both.  With two goals, the returned best point is
        judged (the front and its ``feasible`` flags are the search's, on the
        file's basis).  Judging the best layout costs a few single-system
        solves; the batched stand-in for the complex modes makes each search
        step several times dearer than the static-rate search (``verify=False``
        skips both).

    Returns
    -------
    LayoutResult

    Raises
    ------
    ParameterError
        Bad specification: unknown mount or parameter, reversed bounds, no or
        more than two goals, an infeasible constraint set.
    """
    # One BLAS thread throughout: SLSQP's small dense algebra then gives the same bits whatever the
    # process's thread settings (a Dask client in the same process changes them), so runs are reproducible,
    # and BLAS threads gain nothing on matrices this small.
    with single_threaded_blas():
        return _optimize_layout(system, variables, goals, constraints, kind=kind, static=static, f_hz=f_hz,
                                method=method, starts=starts, seed=seed, maxiter=maxiter,
                                pareto_points=pareto_points, popsize=popsize, initial=initial, verify=verify)


def _optimize_layout(system, variables, goals, constraints, *, kind, static, f_hz, method, starts, seed,
                     maxiter, pareto_points, popsize, initial, verify):
    t0 = time.perf_counter()
    variables = _as_list(variables, Variable, "variable")
    goals = _as_list(goals, Goal, "goal")
    constraints = _as_list(constraints, Constraint, "constraint")
    if not variables:
        raise ParameterError("optimize_layout: at least one variable is required")
    if not 1 <= len(goals) <= 2:
        raise ParameterError(f"optimize_layout: one or two goals are required, got {len(goals)}")
    check_choice("method", method, ("multistart", "global", "both"))
    starts = check("starts", starts, integer=True, lower=1, upper=1000)
    maxiter = check("maxiter", maxiter, shape=(), integer=True, lower=1, upper=10_000)
    popsize = check("popsize", popsize, shape=(), integer=True, lower=4, upper=500)
    seed = check("seed", seed, shape=(), integer=True, lower=0)
    pareto_points = check("pareto_points", pareto_points, integer=True, lower=2, upper=200)
    check_constraint_set(constraints)
    model = LayoutModel(system, variables, kind=kind, static=static if static is not None else StaticLoad(), f_hz=f_hz)
    prob = _Problem(model, goals, constraints)
    x_init = model.initial() if initial is None else check("initial", initial, shape=(model.n_var,))
    u_init = np.clip(prob.to_u(x_init), 0, 1)
    q_init = prob.quantities_at(prob.to_x(u_init)[None])[0]

    checks, cplx, verify_error, rounds, t_verify, search_extra, search_sur = None, None, None, 0, 0.0, None, []
    verify = bool(verify) and bool(constraints)
    if verify:
        t1 = time.perf_counter()
        try:  # the study's complex modes at the start: where each constraint's mode is, for the surrogates
            _, cplx = study_basis_checks(model.system_at(x_init), constraints, static)
        except ActiveMountError:
            pass  # the start has no complex modes to go by: the search runs without the stand-in, judged after
        else:
            search_sur = _surrogates(model, constraints, _search_pairs(constraints, kind, f_hz), cplx,
                                     fd_step=prob.h)
            search_extra = _as_extra(search_sur)
        t_verify += time.perf_counter() - t1
    best, runs = _solve(prob, 0, method, starts, seed, maxiter, u_init, extra=search_extra, popsize=popsize)
    front = None
    if len(goals) == 2:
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
        front = ParetoFront(goals=goals, values=Q[uniq][:, :2], x=prob.to_x(U[uniq]), feasible=feas[uniq])

    prob.n_designs += sum(sp.n_designs for sp in search_sur)
    if verify:
        t1 = time.perf_counter()
        try:
            checks, cplx = study_basis_checks(model.system_at(prob.to_x(best["u"])), constraints, static)
        except ActiveMountError as exc:
            verify_error = f"{type(exc).__name__}: {exc}"
        else:
            best, checks, rounds, extra_runs, verify_error = _correct(
                model, prob, constraints, static, best, maxiter, VERIFY_ROUNDS,
                _search_pairs(constraints, kind, f_hz), checks, cplx)
            runs += extra_runs
        t_verify += time.perf_counter() - t1
    u = best["u"]
    x = prob.to_x(u)
    q = prob.quantities_at(x[None])[0]
    no = len(goals)
    violations = []
    for j, c in enumerate(constraints):
        v = q[no + j]
        if not (np.isfinite(v) and bool(c.satisfied(v, rtol=1e-6))):
            violations.append(f"{c.describe()} violated: value {v:.6g} {c.quantity.unit}".rstrip())
    study_ok = not verify or (verify_error is None and checks is not None and not _study_failures(checks))
    rates = "static rates" if f_hz is None else f"rates at {float(f_hz):g} Hz"
    basis = f"{'real' if kind == 'real' else 'complex'} modes with constant {rates} (batched engine)"
    if search_extra:
        basis += (" and a batched stand-in for the study's complex modes (constant rates at each constrained "
                  "mode's frequency)")
    return LayoutResult(
        variable_names=model.variable_names, x=x, x_initial=np.asarray(x_init, float),
        goals=goals, constraints=constraints,
        goal_values={o.quantity.key: float(q[i]) for i, o in enumerate(goals)},
        constraint_values={c.quantity.key: float(q[no + j]) for j, c in enumerate(constraints)},
        feasible=not violations and study_ok, violations=violations, system=model.system_at(x), runs=runs,
        pareto=front, n_designs=prob.n_designs, elapsed_s=time.perf_counter() - t0,
        initial_values={k.key: float(v) for k, v in zip(prob.quantities, q_init)}, variables=list(model.variables),
        study_checks=checks, verify_error=verify_error, verify_rounds=rounds, verify_s=t_verify, basis=basis)


#: Deprecated names (activemount.deprecation.RENAMED_NAMES) resolve with a warning.
__getattr__ = moved_getattr(__name__)
