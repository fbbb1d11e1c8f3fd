"""Time-domain simulation of linear, LTV and nonlinear hydraulic mounts, and ``C_1e`` estimation.

:func:`simulate` takes any of the three model kinds with the same arguments
and returns a :class:`MountTimeResponse` (a :class:`control.TimeResponseData`)
with named outputs ``F_T`` (N), ``p_1``, ``p_2`` (Pa gauge), ``q_i`` (m^3/s)
and, for the nonlinear model, ``q_d``, ``x_d``, ``x_m``; inputs are ``x`` (m)
and ``x_dot`` (m/s).  The three are solved by three independent methods:

* linear / quasi-linear :class:`HydraulicMount`: ``control.forced_response``
  of its scaled :meth:`~HydraulicMount.statespace` (input linear between samples);
* :class:`LTVHydraulicMount`: matrix exponential per stage (:func:`ltv_response`);
* :class:`NonlinearHydraulicMount`: a stiff integrator on the scaled
  right-hand side of its ``NonlinearIOSystem`` with its analytic Jacobian,
  restarted at the excitation's breakpoints: ODEPACK's LSODA through
  ``scipy.integrate.odeint`` (default), or ``scipy.integrate.solve_ivp``'s
  Radau / BDF.

:func:`estimate_effective_c1` fits the quasi-linear model to the first
overshoot or to the decaying transient of a step response, as the review of
hydraulic mounts does for its Table 1(a) (reproduced in :mod:`activemount.reproductions`).
"""

from __future__ import annotations

import itertools
import math
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.integrate
import scipy.optimize
import scipy.signal

from ..deprecation import moved_getattr, renamed_keywords
from ..errors import ParameterError, SolverError
from ..results import Result, json_safe
from ..validation import check, check_choice, check_size
from .excitation import Excitation, StepExcitation
from .hydraulic import HydraulicMount
from .ltv import LTVHydraulicMount, ltv_response
from .nonlinear import NONLINEAR_OUTPUTS, NonlinearHydraulicMount

__all__ = [
    "MountTimeResponse",
    "simulate",
    "estimate_effective_c1",
    "TransientComparison",
    "compare_models",
    "MAX_SIMULATION_SAMPLES",
]

#: Stiff-capable step methods accepted for the nonlinear model.
STIFF_METHODS = ("LSODA", "Radau", "BDF")

#: Jacobian sources accepted for the nonlinear model's stiff solver.
JACOBIANS = ("analytic", "finite-difference")

#: Most output samples of one simulation (``t_end_s / dt + 1``): the arrays of a nonlinear response hold
#: about 20 values per sample and the outputs are evaluated sample by sample, so 1e6 samples are about
#: 160 MB and some tens of seconds; a longer record is simulated in pieces (or with a coarser ``dt``).
MAX_SIMULATION_SAMPLES = 1_000_000

#: Bound on LSODA's internal steps per output interval: the free decoupler's impacts need a
#: few hundred steps per millisecond at most (steps down to ~1e-7 s), so this only stops a
#: runaway integration (solve_ivp's Radau and BDF have no such bound).
MAX_STEPS_PER_SAMPLE = 100_000


class MountTimeResponse(control.TimeResponseData):
    """Time response of a mount model: a :class:`control.TimeResponseData` that remembers
    the model and excitation it came from.

    Parameters
    ----------
    *args, **kwargs
        Those of :class:`control.TimeResponseData` (time, outputs, states, inputs, labels).
    model, excitation, kind, info
        The attributes below.

    Attributes
    ----------
    model : HydraulicMount, LTVHydraulicMount or NonlinearHydraulicMount
    excitation : Excitation
    kind : str
        ``"linear"``, ``"ltv"`` or ``"nonlinear"``.
    info : dict
        Solver details: for the nonlinear model ``nfev`` (right-hand-side calls, including
        those of a finite-difference Jacobian), ``njev`` (Jacobian evaluations), ``nsteps``
        (LSODA's steps; solve_ivp does not report them), ``method``, ``jacobian``, ``rtol``,
        ``atol``; ``switch_times`` for the LTV model.
    """

    def __init__(self, *args, model=None, excitation=None, kind=None, info=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.model, self.excitation, self.kind, self.info = model, excitation, kind, dict(info or {})

    def signal(self, name):
        """One output (or input ``x``, ``x_dot``) as a 1-D array."""
        if name in self.output_labels:
            return np.asarray(self.outputs)[self.output_labels.index(name)]
        if name in self.input_labels:
            return np.asarray(self.inputs)[self.input_labels.index(name)]
        raise ParameterError(f"signal {name!r} does not exist; known: "
                             f"{', '.join(list(self.output_labels) + list(self.input_labels))}")

    def plot_transient(self, **kwargs):
        """Overlay-style plot of ``x``, ``F_T``, ``p_1``, ``p_2``; see :func:`activemount.plotting.plot_transients`."""
        from ..plotting.transients import plot_transients

        return plot_transients([self], **kwargs)


def _kind(model):
    if isinstance(model, NonlinearHydraulicMount):
        return "nonlinear"
    if isinstance(model, LTVHydraulicMount):
        return "ltv"
    if isinstance(model, HydraulicMount):
        return "linear"
    raise ParameterError(f"simulate: parameter 'model' = {model!r} violates the rule: must be a HydraulicMount, "
                         "LTVHydraulicMount or NonlinearHydraulicMount")


@renamed_keywords(t_end="t_end_s")
def simulate(model, excitation, t_end_s, *, dt=None, rtol=1e-5, atol=None, method="LSODA", jacobian="analytic",
             name=None):
    """Simulate a mount model under a displacement excitation, from rest at ``x(0)``.

    Parameters
    ----------
    model : HydraulicMount, LTVHydraulicMount or NonlinearHydraulicMount
        Linear (quasi-linear), linear time-varying or nonlinear model.
    excitation : Excitation
        Top displacement ``x(t)`` (see :mod:`activemount.mounts.excitation`).
    t_end_s : float
        End time in s (> 0).
    dt : float, optional
        Output sampling interval in s; default the excitation's
        ``suggested_dt_s`` (1 ms or finer).  The linear and LTV solutions take
        the input rate linear between samples, so ``dt`` sets their accuracy
        (error ~ ``dt^2``); the nonlinear one is controlled by ``rtol``.
    rtol : float
        Relative tolerance of the nonlinear integration (default 1e-5: 0.01 N on
        a 1 kN force).
    atol : float, optional
        Absolute tolerance on the *scaled* states, whose unit is the value of
        a 1 mm static deflection (:meth:`NonlinearHydraulicMount.state_units`);
        default ``1e-3 rtol`` (a micrometre-equivalent times ``rtol``).
    method : {"LSODA", "Radau", "BDF"}
        Stiff-capable method for the nonlinear model.  LSODA (default,
        ODEPACK through ``scipy.integrate.odeint``: its step loop runs in
        compiled code, Python is entered only for the right-hand side and the
        Jacobian) switches between Adams and BDF by itself.  Radau and BDF are
        ``scipy.integrate.solve_ivp``'s, whose step loop is Python, so they
        are much slower (``benchmarks/bench_transient.py`` compares them).
    jacobian : {"analytic", "finite-difference"}
        Jacobian handed to the stiff solver for the nonlinear model: the
        closed form (:meth:`NonlinearHydraulicMount.jacobian`, default) or
        the solver's own finite differences (one right-hand-side call per
        state for every Jacobian).
    name : str, optional
        System name stored in the response.

    Returns
    -------
    MountTimeResponse
    """
    kind = _kind(model)
    if not isinstance(excitation, Excitation):
        raise ParameterError(f"simulate: parameter 'excitation' = {excitation!r} violates the rule: must be an "
                             "Excitation (step_excitation, sinusoid, read_profile)")
    t_end = check("t_end_s", t_end_s, shape=(), positive=True, where="simulate")
    excitation.check_time(t_end)
    dt = check("dt", excitation.suggested_dt_s if dt is None else dt, shape=(), positive=True, upper=t_end,
               where="simulate")
    rtol = check("rtol", rtol, shape=(), positive=True, upper=0.1, where="simulate")
    atol = check("atol", 1e-3 * rtol if atol is None else atol, shape=(), positive=True, where="simulate")
    check_choice("method", method, STIFF_METHODS, where="simulate")
    check_choice("jacobian", jacobian, JACOBIANS, where="simulate")

    ratio = t_end / dt
    n_est = round(ratio) + 1 if ratio < 1e15 else ratio  # the count below, without rounding a huge float
    check_size(f"simulate: {t_end:g} s at dt = {dt:.3g} s", n_est, MAX_SIMULATION_SAMPLES, unit="samples",
               limit_name="MAX_SIMULATION_SAMPLES",
               hint="shorten t_end_s (--t-end-s), give a larger dt (--dt), or, for a step, a longer rise time "
                    "(the default dt resolves the excitation: rise time / 30, 40 samples per period)")
    n = round(t_end / dt) + 1
    t = np.linspace(0.0, t_end, n)
    xv = np.array([excitation._xv(float(ti)) for ti in t]).T
    x, xd = xv[0], xv[1]
    if kind == "linear":
        outputs, states, out_labels, st_labels, info = _simulate_linear(model, excitation, t, x, xd)
    elif kind == "ltv":
        outputs, states, out_labels, st_labels, info = _simulate_ltv(model, excitation, t, x, xd)
    else:
        outputs, states, info = _simulate_nonlinear(model, excitation, t, x, xd, rtol, atol, method, jacobian)
        out_labels, st_labels = list(NONLINEAR_OUTPUTS), [f"{s}_scaled" for s in model.state_names]

    return MountTimeResponse(
        t, outputs, states, np.vstack([x, xd]), output_labels=out_labels, state_labels=st_labels,
        input_labels=["x", "x_dot"], issiso=False, sysname=name or f"{kind} {type(model).__name__}",
        title=f"{kind} model, {excitation.label}", model=model, excitation=excitation, kind=kind, info=info,
    )


def _simulate_linear(model, excitation, t, x, xd):
    """``control.forced_response`` of the scaled block, from the static state at ``x(0)``."""
    sys = model.statespace(internal=True)
    p_ref, _ = model.state_units()
    p0 = model.A_r * excitation.x0 / (model.C_1 + model.C_2)
    X0 = np.zeros(sys.nstates)
    X0[0] = p0 / p_ref
    r = control.forced_response(sys, t, np.vstack([x, xd]), X0, return_states=True)
    return (np.asarray(r.outputs), np.asarray(r.states), list(sys.output_labels), list(sys.state_labels), {})


def _simulate_ltv(model, excitation, t, x, xd):
    """Stage-by-stage matrix exponential (:func:`ltv_response`); ``F_T`` from the base mount's rubber and ``p_1``."""
    sol = ltv_response(model, t, xd, x0=excitation.x0)
    m = model.base
    F = m.k_r * x + m.b_r * xd + m.A_r * sol.states[0]
    out_labels = ["F_T", "p_1", "p_2", "q_i"] + (["q_d"] if m.free_decoupler else [])
    info = dict(switch_times=sol.switch_times, switch_stages=sol.switch_stages, stage=sol.stage)
    return np.vstack([F, sol.states]), sol.states, out_labels, out_labels[1:], info


def _simulate_nonlinear(model, excitation, t, x, xd, rtol, atol, method, jacobian):
    rhs, out, jac = model._kernels()
    xv = excitation._xv
    # Corrector iterations and Jacobians revisit the last instant (a quarter of the calls on the
    # realistic profile): remembering the last input saves a spline evaluation there, which is
    # a third of the cost of a right-hand-side call.
    last = [math.nan, 0.0, 0.0]

    def fun(tt, z):
        if tt != last[0]:
            last[1], last[2] = xv(tt)
            last[0] = tt
        return rhs(z, last[1], last[2])

    def dfun(tt, z):
        if tt != last[0]:
            last[1], last[2] = xv(tt)
            last[0] = tt
        return jac(z, last[1], last[2])

    dfun = dfun if jacobian == "analytic" else None
    z0 = model.equilibrium_state(excitation.x0) / model.state_units()
    t_end = float(t[-1])
    cuts = sorted({0.0, t_end, *[float(b) for b in excitation.breakpoints if 0.0 < b < t_end]})
    Z = np.empty((z0.size, t.size))
    stats = dict(nfev=0, njev=0)
    for a, b in itertools.pairwise(cuts):
        sel = (t >= a) & (t <= b) if b == t_end else (t >= a) & (t < b)
        seg = _lsoda_segment if method == "LSODA" else _ivp_segment
        y, z0 = seg(fun, dfun, a, b, z0, t[sel], method, rtol, atol, stats)
        if sel.any():
            Z[:, sel] = y
    outputs = np.array([out(Z[:, i], x[i], xd[i]) for i in range(t.size)]).T
    return outputs, Z, dict(stats, method=method, jacobian=jacobian, rtol=rtol, atol=atol)


def _lsoda_segment(fun, dfun, a, b, z0, ts, method, rtol, atol, stats):
    """One segment with ODEPACK's LSODA (odeint): states at ``ts`` and at ``b``."""
    # LSODA rejects an output time within a few ulps of the start ("too close"): samples that
    # close to a segment end take the state there (it differs by far less than the tolerance).
    tiny = 16 * np.finfo(float).eps * max(abs(a), abs(b))
    inner = (ts > a + tiny) & (ts < b - tiny)
    grid = np.concatenate(([a], ts[inner], [b]))
    with warnings.catch_warnings():
        # failure is reported through full_output below, as a SolverError
        warnings.simplefilter("ignore", scipy.integrate.ODEintWarning)
        y, info = scipy.integrate.odeint(fun, z0, grid, Dfun=dfun, tfirst=True, rtol=rtol, atol=atol,
                                         tcrit=[b], mxstep=MAX_STEPS_PER_SAMPLE, full_output=True)
    if info["message"] != "Integration successful.":
        # entries of tcur past the failure are not set: keep the plausible ones
        tc = np.asarray(info["tcur"], dtype=float)
        tc = tc[(tc >= a) & (tc <= b)]
        raise SolverError(f"simulate: LSODA failed at t = {tc.max() if tc.size else a:g} s (segment ending at "
                          f"{b:g} s): {info['message']}")
    stats["nfev"] += int(info["nfe"][-1])
    stats["njev"] += int(info["nje"][-1])
    stats["nsteps"] = stats.get("nsteps", 0) + int(info["nst"][-1])
    y = y.T
    Y = np.empty((y.shape[0], ts.size))
    Y[:, inner] = y[:, 1:-1]
    Y[:, ts <= a + tiny] = y[:, :1]
    Y[:, ts >= b - tiny] = y[:, -1:]
    return Y, y[:, -1].copy()


def _ivp_segment(fun, dfun, a, b, z0, ts, method, rtol, atol, stats):
    """One segment with solve_ivp's Radau or BDF: states at ``ts`` and at ``b``."""
    grid = np.concatenate((ts, [b] if not ts.size or ts[-1] < b else []))
    kw = {} if dfun is None else dict(jac=dfun)
    sol = scipy.integrate.solve_ivp(fun, (a, b), z0, method=method, t_eval=grid, rtol=rtol, atol=atol, **kw)
    if sol.status != 0:
        raise SolverError(f"simulate: {method} failed at t = {sol.t[-1] if sol.t.size else a:g} s: "
                          f"{sol.message}")
    stats["nfev"] += int(sol.nfev)
    stats["njev"] += int(sol.njev)
    return sol.y[:, :ts.size], sol.y[:, -1].copy()


# --------------------------------------------------------------------------- C_1e estimation
def _default_base(response):
    m = response.model
    if isinstance(m, NonlinearHydraulicMount):
        return m.quasi_linear(x_m=response.excitation.x0, fixed_decoupler=True)
    if isinstance(m, LTVHydraulicMount):
        return m.base
    return m


def _first_overshoot(t, y, exc):
    """Time and (signed) value of the first peak beyond the final value, in the step direction."""
    s = 1.0 if exc.x_to >= exc.x_from else -1.0
    sel = t >= exc.t_start_s
    ts, ys = t[sel], s * y[sel]
    peaks, _ = scipy.signal.find_peaks(ys)
    final = ys[-1]
    for i in peaks:
        if ys[i] > final:
            return float(ts[i]), float(ys[i])
    raise ParameterError("estimate_effective_c1: the response has no overshoot beyond its final value; "
                         "a longer record or a faster step is needed")


def _modal_basis(mount, tw):
    """Free-response basis of a linear mount (constant input): offset and one function per mode."""
    lam = np.linalg.eigvals(np.asarray(mount.statespace().A, dtype=float))
    cols = [np.ones_like(tw)]
    for la in lam:
        if la.imag > 0:
            e = np.exp(la.real * tw)
            cols += [e * np.cos(la.imag * tw), e * np.sin(la.imag * tw)]
        elif la.imag == 0:
            cols.append(np.exp(la.real * tw))
    return np.column_stack(cols)


def estimate_effective_c1(response, part="overshoot", *, base=None, signal="F_T", skip_cycles=1.0,
                          bounds=None):
    """Effective top-chamber compliance ``C_1e`` (m^5/N) fitted to a step response (He and Singh 2005 model).

    Parameters
    ----------
    response : MountTimeResponse
        Step response from :func:`simulate` (its excitation must be a :class:`StepExcitation`).
    part : {"overshoot", "decay"}
        ``"overshoot"``: ``C_1e`` for which the quasi-linear model, driven by
        the same step, reaches the same first overshoot of ``signal``
        (root of a scalar equation).  ``"decay"``: ``C_1e`` whose free
        response (offset plus one damped term per mode of the quasi-linear
        model, amplitudes fitted by linear least squares) best fits the
        decaying transient, from ``skip_cycles`` track periods after the first
        overshoot (and after the end of the transition) to the end of the record.
    base : HydraulicMount, optional
        Quasi-linear model whose ``C_1`` is fitted; default: the response's
        linear model, or the nonlinear model's :meth:`quasi_linear` at the
        initial mean displacement with the decoupler closed.
    signal : str
        Fitted output, ``"F_T"`` (default, what a test machine measures) or ``"p_1"``.
    skip_cycles : float
        Track periods skipped after the overshoot before the decay window.
    bounds : (float, float), optional
        Search interval (m^5/N); default ``base.C_1 / 20`` to ``20 base.C_1``.

    Returns
    -------
    float
        ``C_1e`` in m^5/N.
    """
    where = "estimate_effective_c1"
    check_choice("part", part, ("overshoot", "decay"), where=where)
    if not isinstance(response, MountTimeResponse) or not isinstance(response.excitation, StepExcitation):
        raise ParameterError(f"{where}: parameter 'response' violates the rule: must be a MountTimeResponse of "
                             "a step excitation (simulate(model, step_excitation(...), t_end_s))")
    check_choice("signal", signal, ("F_T", "p_1"), where=where)
    base = _default_base(response) if base is None else base
    if not isinstance(base, HydraulicMount):
        raise ParameterError(f"{where}: parameter 'base' = {base!r} violates the rule: must be a HydraulicMount")
    lo, hi = (base.C_1 / 20, base.C_1 * 20) if bounds is None else bounds
    lo = check("bounds[0]", lo, shape=(), positive=True, where=where)
    hi = check("bounds[1]", hi, shape=(), lower=lo * (1 + 1e-9), where=where)
    exc = response.excitation
    t, y = response.time, response.signal(signal)
    t_pk, y_pk = _first_overshoot(t, y, exc)
    if part == "overshoot":
        return _c1e_from_overshoot(base, exc, t, y_pk, signal, lo, hi, where)
    return _c1e_from_decay(base, exc, t, y, t_pk, skip_cycles, lo, hi, where)


def _c1e_from_overshoot(base, exc, t, y_pk, signal, lo, hi, where):
    """``C_1`` in ``[lo, hi]`` for which ``base`` reaches the overshoot ``y_pk`` (root in log C_1)."""
    dt = float(t[1] - t[0])

    def g(logC):
        r = simulate(base.replace(C_1=math.exp(logC)), exc, float(t[-1]), dt=dt)
        return _first_overshoot(r.time, r.signal(signal), exc)[1] - y_pk

    a, b = math.log(lo), math.log(hi)
    ga, gb = g(a), g(b)
    if np.sign(ga) == np.sign(gb):
        raise SolverError(f"{where}: no C_1e in [{lo:.3g}, {hi:.3g}] m^5/N reproduces the overshoot "
                          f"{y_pk:.6g} ({signal}); widen 'bounds'")
    return math.exp(scipy.optimize.brentq(g, a, b, xtol=1e-7))


def _c1e_from_decay(base, exc, t, y, t_pk, skip_cycles, lo, hi, where):
    """``C_1`` in ``[lo, hi]`` whose free-response basis best fits ``y`` after the overshoot (grid, then bounded)."""
    period = 1.0 / base.track_resonance_hz
    t_w = max(t_pk, exc.t_end_transition) + skip_cycles * period
    sel = t >= t_w
    if t[-1] - t_w < 2 * period:
        raise ParameterError(f"{where}: the decay window from {t_w:.3g} s to {t[-1]:.3g} s holds fewer than two "
                             "track periods; simulate longer")
    tw, yw = t[sel] - t_w, y[sel]

    def resid(logC):
        Phi = _modal_basis(base.replace(C_1=math.exp(logC)), tw)
        coef, *_ = np.linalg.lstsq(Phi, yw, rcond=None)
        return float(np.sum((Phi @ coef - yw) ** 2))

    grid = np.linspace(math.log(lo), math.log(hi), 161)
    vals = [resid(v) for v in grid]
    j = int(np.argmin(vals))
    a, b = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    res = scipy.optimize.minimize_scalar(resid, bounds=(a, b), method="bounded", options=dict(xatol=1e-8))
    return math.exp(float(res.x))


# --------------------------------------------------------------------------- comparisons
@dataclass
class TransientComparison(Result):
    """Responses of several models to one excitation (as in Figs. 3-5 of the review of hydraulic mounts).

    Result protocol: :meth:`summary`, :meth:`to_dict`, :meth:`plot`.
    """

    responses: list
    """One :class:`MountTimeResponse` per model."""
    labels: list
    """Legend label of each response."""

    def _extremes(self):
        out = []
        for lab, r in zip(self.labels, self.responses):
            F, p1 = r.signal("F_T"), r.signal("p_1")
            out.append(dict(label=lab, samples=int(r.time.size), t_end_s=float(r.time[-1]),
                            F_T_min_n=float(F.min()), F_T_max_n=float(F.max()), F_T_final_n=float(F[-1]),
                            p_1_min_pa=float(p1.min()), p_1_max_pa=float(p1.max())))
        return out

    def _display_facts(self):
        """The models compared and the largest transmitted force (N)."""
        ext = self._extremes()
        peak = max((max(abs(e["F_T_min_n"]), abs(e["F_T_max_n"])) for e in ext), default=0.0)
        return [("models", f"{len(ext)} ({', '.join(map(str, self.labels))})"), ("peak |F_T|", f"{peak:.4g} N")]

    def summary(self):
        """Per model: the range and final value of the transmitted force and the upper-chamber pressure."""
        lines = [f"{'model':28s} {'F_T min (N)':>12s} {'F_T max (N)':>12s} {'F_T final (N)':>14s} "
                 f"{'p_1 min (kPa)':>14s} {'p_1 max (kPa)':>14s}"]
        for e in self._extremes():
            lines.append(f"{e['label']:28s} {e['F_T_min_n']:12.4g} {e['F_T_max_n']:12.4g} {e['F_T_final_n']:14.4g} "
                         f"{e['p_1_min_pa'] / 1e3:14.4g} {e['p_1_max_pa'] / 1e3:14.4g}")
        return "\n".join(lines)

    def to_dict(self):
        """JSON data: per model its label, time span and the extremes of ``F_T`` (N) and ``p_1`` (Pa).

        Returns
        -------
        dict
        """
        return json_safe(dict(models=self._extremes()))

    def plot(self, **kwargs):
        """Overlay plot; see :func:`activemount.plotting.plot_transients`."""
        from ..plotting.transients import plot_transients

        return plot_transients(self.responses, labels=self.labels, **kwargs)


@renamed_keywords(t_end="t_end_s")
def compare_models(models, excitation, t_end_s, labels=None, **kwargs):
    """Simulate several models under one excitation (same call, same grid).

    Parameters
    ----------
    models : sequence or dict
        Mount models (linear, quasi-linear, LTV or nonlinear), or a dict ``label -> model``.
    excitation : Excitation
        Displacement excitation of the top (m).
    t_end_s : float
        End time, s.
    labels : sequence of str, optional
        Legend labels (default: the models' class names, or the dict's keys).
    **kwargs
        Passed to :func:`simulate` (``dt``, ``rtol``, ...).

    Returns
    -------
    TransientComparison
    """
    if isinstance(models, dict):
        labels, models = list(models), list(models.values())
    labels = list(labels) if labels is not None else [type(m).__name__ for m in models]
    return TransientComparison([simulate(m, excitation, t_end_s, **kwargs) for m in models], labels)


#: Names that moved out of this module (activemount.deprecation.MOVED_NAMES) resolve with a warning.
__getattr__ = moved_getattr(__name__)
