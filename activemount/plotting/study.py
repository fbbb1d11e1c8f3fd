"""Figures of the system study (:func:`activemount.study.run_study`): transmitted forces and actuator stroke."""

from __future__ import annotations

import numpy as np

from ..deprecation import warn_renamed
from ._common import figure_axes

__all__ = ["plot_passive_forces", "plot_active_comparison", "plot_engine_order_comparison", "plot_active_forces",
           "plot_stroke", "plot_paths"]


def _db(x, ref=1.0):
    return 20 * np.log10(np.maximum(np.abs(x), 1e-300) / ref)


def _total_force(H):
    """Root-sum-square over outputs (axis 0) of complex force spectra."""
    return np.sqrt(np.sum(np.abs(H) ** 2, axis=0))


def plot_passive_forces(system, f_hz, H_direct, H_ss, torque_nm, ax=None):
    """Transmitted force per mount (root-sum-square of its p, q, r forces), passive, in dB re 1 N.

    Parameters
    ----------
    system : MountingSystem
        The system whose mounts are drawn.
    f_hz : ndarray
        Frequencies (Hz).
    H_direct : ndarray (3 n_mounts, n_freq), complex
        Forces (N) by direct inversion, mount by mount, axes p, q, r, for the torque ``torque_nm``.
    H_ss : ndarray or None
        The same forces from the state-space plant (drawn as points), or ``None``.
    torque_nm : float
        Torque amplitude (N m) the forces are for.
    ax : Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    made = ax is None
    fig, ax = figure_axes(ax, figsize=(7.0, 4.2), constrained_layout=False)
    if made:  # fixed margins: constrained layout would measure every tick label at each draw
        fig.subplots_adjust(left=0.11, right=0.98, top=0.92, bottom=0.12)
    f = f_hz
    for i, m in enumerate(system.mounts):
        idx = [3 * i, 3 * i + 1, 3 * i + 2]  # forces are ordered mount by mount, axes p, q, r
        line = ax.semilogx(f, _db(_total_force(H_direct[idx])), label=f"{m.name} (direct)")[0]
        if H_ss is not None:
            ax.semilogx(f[::12], _db(_total_force(H_ss[idx][:, ::12])), "o", ms=3, color=line.get_color(),
                        label=f"{m.name} (state space)")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"|F_T| per mount (dB re 1 N), T = {torque_nm:g} N m")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", ncol=2)
    ax.set_title("Transmitted force per mount (root-sum-square of p, q, r), passive", fontsize=10)
    return fig


#: Line styles of the controllers, so that lines which lie on one another stay visible.
_STYLES = [dict(ls="-", lw=2.4, alpha=0.75), dict(ls="--", lw=1.6), dict(ls=":", lw=2.0),
           dict(ls="-.", lw=1.4), dict(ls=(0, (1, 3)), lw=2.0)]


def _style(k):
    return dict(color=f"C{k % 10}", **_STYLES[k % len(_STYLES)])


def plot_active_forces(f_hz, sinusoidal, designs, evaluations, torque_nm, ax=None, labels=None):
    """Deprecated (use :func:`plot_active_comparison`): sum of squared forces, passive, optimum and controllers.

    Parameters
    ----------
    f_hz : ndarray
        Frequencies (Hz) of ``sinusoidal`` and ``evaluations``.
    sinusoidal : SinusoidalInputResult or None
        The sinusoidal optimum (:func:`activemount.optimal_sinusoidal_input`).
    designs : sequence of DesignResult
    evaluations : sequence of ClosedLoopEvaluation
        One per design, input ``T`` first.
    torque_nm : float
        Torque amplitude (N m).
    ax : Axes, optional
    labels : list of str, optional
        Legend entry of each design (default ``name (norm, method)``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    warn_renamed("plot_active_forces", "plot_active_comparison", "activemount.plotting.study", "function")
    fig, ax = figure_axes(ax, figsize=(7.0, 4.2))
    fb, sin = f_hz, sinusoidal
    if sin is not None:
        ax.plot(fb, 10 * np.log10(sin.cost_passive), "k-", lw=2, label="passive")
        ax.plot(fb, 10 * np.log10(sin.cost_active), "C3--", lw=1.6, label="sinusoidal optimum")
    for k, (d, ev) in enumerate(zip(designs, evaluations)):
        H = ev.closed_loop[:, 0, :]
        ax.plot(fb, 10 * np.log10(np.sum(np.abs(H) ** 2, axis=0)), **_style(k),
                label=labels[k] if labels else f"{d.name} ({d.norm}, {d.method})")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"sum of |F_T|^2 over all mounts\n(dB re 1 N^2), T = {torque_nm:g} N m")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small")
    ax.set_title("Transmitted force: passive, sinusoidal optimum and controllers", fontsize=10)
    return fig


def plot_stroke(f_hz, sinusoidal, designs, evaluations, ax=None, labels=None):
    """Deprecated (use :func:`plot_active_comparison`): the command amplitude (mm) of the optimum and controllers.

    Parameters
    ----------
    f_hz : ndarray
        Frequencies (Hz) of ``sinusoidal`` and ``evaluations``.
    sinusoidal : SinusoidalInputResult or None
        The sinusoidal optimum (:func:`activemount.optimal_sinusoidal_input`);
        its amplitude ``X_A`` (m) is drawn dashed.
    designs : sequence of DesignResult
        The controllers, for their names.
    evaluations : sequence of ClosedLoopEvaluation
        One per design, input ``T`` first; ``actuator`` holds the command
        response to ``T`` (m, at the evaluation's ``input_amplitude``).
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when ``None``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    warn_renamed("plot_stroke", "plot_active_comparison", "activemount.plotting.study", "function")
    fig, ax = figure_axes(ax, figsize=(7.0, 3.6))
    fb, sin = f_hz, sinusoidal
    if sin is not None:
        for j, u in enumerate(sin.inputs):
            ax.plot(fb, sin.X_A[j] * 1e3, "C3--", label=f"{u}: sinusoidal optimum")
            cap = sin.limits[j].stroke_limit_m if sin.limits else None
            if cap is not None:
                ax.axhline(cap * 1e3, color="C3", ls=":", lw=1.0, label=f"{u}: stroke limit")
    for k, (d, ev) in enumerate(zip(designs, evaluations)):
        U = ev.actuator[:, 0, :]
        for j, u in enumerate(ev.controls):
            ax.plot(fb, np.abs(U[j]) * 1e3, **_style(k), label=f"{u}: {labels[k] if labels else d.name}")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("actuator stroke (mm)")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small")
    return fig


#: Line styles by kind in the comparison figures: the bound broad and pale under the others, so that a
#: line lying on it (the converged FxLMS, a controller as good as the bound) stays visible.
_KIND = {"passive": dict(color="k", ls="-", lw=3.0, zorder=1.5),
         "bound": dict(color="C3", ls="-", lw=5.0, alpha=0.35, zorder=1.6),
         "fxlms": dict(color="C1", ls=(0, (5, 2)), lw=1.6)}


#: Controller colours: none of the kinds' (black, red, orange), so no controller looks like the bound or FxLMS.
_CONTROLLER_COLORS = ["C0", "C2", "C4", "C6", "C8", "C9", "C5", "C7"]


def _line_style(kind, k):
    if kind in _KIND:
        return dict(_KIND[kind])
    return dict(_STYLES[k % len(_STYLES)], color=_CONTROLLER_COLORS[k % len(_CONTROLLER_COLORS)])


def _band(ax, band):
    ax.axvspan(band[0], band[1], color="0.85", alpha=0.5, lw=0, zorder=0)


def plot_active_comparison(comparison, ax=None):
    """The active-control comparison: forces, amplification and stroke against the limit, one line per strategy.

    Three panels over the wide band (log frequency), the comparison's band shaded:
    the objective ``sum |F|^2`` (dB re 1 N^2) of the passive system, the bound
    within the limits (over the band, where it is defined) and each controller;
    the amplification against passive (dB; + = more force); the actuator stroke
    ``|x_A|`` (mm) against its limit.

    Parameters
    ----------
    comparison : activemount.active.comparison.ActiveControlComparison
    ax : sequence of three Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    if ax is None:
        fig, ax = figure_axes(None, 3, 1, figsize=(7.6, 9.4), sharex=True, constrained_layout=False)
        fig.subplots_adjust(left=0.12, right=0.97, top=0.95, bottom=0.06, hspace=0.12)
    else:
        fig = ax[0].figure
    a_f, a_amp, a_s = ax
    c = comparison
    k = 0
    for ln in c.lines:
        st = _line_style(ln.kind, k)
        k += ln.kind == "controller"
        label = ln.name + ("" if ln.kind != "bound" else " (= sinusoidal optimum)")
        a_f.plot(ln.f_hz, 10 * np.log10(np.maximum(ln.cost_n2, 1e-300)), label=label, **st)
        if ln.amplification_db is not None:
            a_amp.plot(ln.amplification_f_hz, ln.amplification_db, **st)
        for x in ln.stroke_m.values():
            a_s.plot(ln.stroke_f_hz, np.asarray(x) * 1e3, **st)
    caps = {}
    for ln in c.lines:
        caps.update({u: v for u, v in ln.stroke_limit_m.items() if v is not None})
    for u, cap in caps.items():
        a_s.axhline(cap * 1e3, color="C3", ls=":", lw=1.2)
        a_s.annotate(f"{u} stroke limit {cap * 1e3:.3g} mm", (c.amplification_band_hz[0], cap * 1e3),
                     xytext=(4, 3), textcoords="offset points", fontsize="x-small", color="C3")
    a_amp.axhline(0.0, color="k", lw=0.8)
    for a in ax:
        _band(a, c.band_hz)
        a.grid(True, which="both", alpha=0.3)
        a.set_xscale("log")
    a_s.set_xlim(*c.amplification_band_hz)
    a_s.set_ylim(0, 1.15 * max([1e3 * v for v in caps.values()] + [a_s.get_ylim()[1] / 1.05]))
    lo, hi = c.band_hz
    a_f.set_ylabel(f"root-sum-square force\n(dB re 1 N), T = {c.torque_nm:g} N m")
    a_amp.set_ylabel("against passive (dB)\n+ = amplified")
    a_s.set_ylabel("actuator stroke |x_A| (mm)")
    a_s.set_xlabel("frequency (Hz)")
    a_f.set_title(f"Objective {', '.join(c.objective)}; band {lo:g}-{hi:g} Hz shaded", fontsize=9)
    a_f.legend(fontsize="x-small", loc="lower left")
    return fig


def plot_engine_order_comparison(comparison, ax=None):
    """Force and stroke against engine speed per order, and the FxLMS convergence in cycles.

    One row per order: the objective's root-sum-square force (dB re 1 N) of
    each line, and the actuator stroke ``|x_A|`` (mm) against its limit; a last
    row with the FxLMS convergence in order cycles and in seconds.

    Parameters
    ----------
    comparison : activemount.active.comparison.EngineOrderComparison
    ax : ndarray of Axes (n_orders + 1, 2), optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    c = comparison
    n = len(c.orders)
    active = any(o["convergence_cycles"] is not None and len(o["convergence_cycles"]) for o in c.orders)
    rows = n + (1 if active else 0)
    if ax is None:
        fig, ax = figure_axes(None, rows, 2, figsize=(10.0, 3.0 * rows + 1.2), sharex=True, squeeze=False,
                              constrained_layout=False)
        fig.subplots_adjust(left=0.08, right=0.98, top=1 - 1.0 / (3.0 * rows + 1.2), bottom=0.07, hspace=0.22,
                            wspace=0.22)
    else:
        fig = ax[0][0].figure
    height = fig.get_size_inches()[1]
    r = c.rpm
    for i, o in enumerate(c.orders):
        a_f, a_s = ax[i][0], ax[i][1]
        k, low = 0, np.inf
        for name, ln in o["lines"].items():
            st = _line_style(ln["kind"], k)
            k += ln["kind"] == "controller"
            a_f.plot(r, 10 * np.log10(np.maximum(ln["cost_n2"], 1e-300)), label=name if i == 0 else None, **st)
            for x in ln["stroke_m"].values():
                x = np.asarray(x, float) * 1e3
                a_s.plot(r, np.where(x > 0, x, np.nan), **st)
                low = min(low, np.nanmin(x[x > 0], initial=np.inf))
        for u, cap in c.stroke_limit_m.items():
            if cap is not None:
                a_s.axhline(cap * 1e3, color="C3", ls=":", lw=1.2)
                a_s.annotate(f"{u} stroke limit {cap * 1e3:.3g} mm", (r[0], cap * 1e3), xytext=(4, -10),
                             textcoords="offset points", fontsize="x-small", color="C3")
        a_f.set_ylabel(f"order {o['order']:g}: root-sum-square\nforce (dB re 1 N)")
        a_s.set_ylabel(f"order {o['order']:g}: stroke |x_A| (mm)")
        if not c.stroke_limit_m:
            a_s.set_visible(False)
        else:  # strokes span decades below the limit: a log axis shows every curve and the limit
            a_s.set_yscale("log")
            top = max([1e3 * v for v in c.stroke_limit_m.values() if v is not None] + [a_s.get_ylim()[1]])
            a_s.set_ylim(0.5 * low if np.isfinite(low) else 1e-4 * top, 2.0 * top)
    if active:
        a_c, a_t = ax[n][0], ax[n][1]
        for o in c.orders:
            cyc = np.asarray(o["convergence_cycles"], float)
            a_c.plot(r, cyc, label=f"order {o['order']:g}")
            a_t.plot(r, np.asarray(o["convergence_s"], float), label=f"order {o['order']:g}")
        a_c.set_ylabel(f"FxLMS to within {c.tol_db:g} dB\n(order cycles)")
        a_t.set_ylabel(f"FxLMS to within {c.tol_db:g} dB (s)")
        a_t.set_yscale("log")
        a_c.set_ylim(bottom=0)
        a_c.legend(fontsize="x-small")
    from matplotlib.ticker import NullLocator

    for row in ax:
        for a in row:
            a.grid(True, alpha=0.3)  # major lines only
            a.yaxis.set_minor_locator(NullLocator())  # the log axes' minor ticks cost more to draw than they tell
    for a in ax[-1]:
        a.set_xlabel("engine speed (rpm)")
    fig.suptitle(f"{c.engine['name']}: force against engine speed on {', '.join(c.objective)}", fontsize=10,
                 y=1 - 0.08 / height)
    fig.legend(*ax[0][0].get_legend_handles_labels(), loc="upper center", bbox_to_anchor=(0.5, 1 - 0.3 / height),
               ncol=4, fontsize="x-small", frameon=False)
    return fig


def _bars(a, groups, series, width=0.8):
    """Grouped bars: ``series`` is ``[(label, values per group, style)]``; returns the bars' x centres per series."""
    n = max(len(series), 1)
    w = width / n
    x = np.arange(len(groups), dtype=float)
    out = []
    for i, (label, vals, st) in enumerate(series):
        xi = x - width / 2 + (i + 0.5) * w
        v = np.array([np.nan if y is None else y for y in vals], float)
        a.bar(xi, v, w, label=label, color=st["color"], edgecolor="k", lw=0.4)
        out.append((xi, v))
    a.set_xticks(x)
    a.set_xticklabels(groups, fontsize="small")
    a.axhline(0.0, color="k", lw=0.8)
    a.grid(True, axis="y", alpha=0.3)
    return out


def plot_paths(active, orders=None, ax=None):
    """Per path: how each line of the active-control comparison changes each force of the objective.

    Panels (grouped bars, one bar per line, passive the reference): the change of each path's band energy
    (dB, + = less force) and of the summed objective; the worst in-band amplification of each path (dB, + =
    more force than passive) with its frequency written on the bar and the threshold ``path_worse_db``;
    with ``orders``, the change of each path's energy over the engine speeds per order.

    Parameters
    ----------
    active : dict
        :meth:`ActiveControlComparison.to_dict <activemount.active.comparison.ActiveControlComparison.to_dict>`
        (or the ``active_control`` section of a study's ``results.json``).
    orders : dict, optional
        :meth:`EngineOrderComparison.to_dict <activemount.active.comparison.EngineOrderComparison.to_dict>`.
    ax : sequence of Axes, optional
        Two (three with ``orders``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    threshold = active["path_worse_db"]
    lines = [ln for ln in active["lines"] if ln["kind"] != "passive"]
    paths = list(active["objective"])
    with_orders = orders is not None and any(o.get("per_output") for o in orders["orders"])
    n = 3 if with_orders else 2
    if ax is None:
        fig, ax = figure_axes(None, n, 1, figsize=(10.0, 3.3 * n + 0.9), constrained_layout=False)
        fig.subplots_adjust(left=0.08, right=0.98, top=1 - 0.9 / (3.3 * n + 0.9), bottom=0.06, hspace=0.42)
    else:
        fig = ax[0].figure
    styles, k = [], 0
    for ln in lines:
        st = _line_style(ln["kind"], k)
        k += ln["kind"] == "controller"
        styles.append(st)
    lo, hi = active["band_hz"]
    series = [(ln["name"], [ln["reduction_db"]] + [ln["per_output"][p]["change_db"] for p in paths], st)
              for ln, st in zip(lines, styles)]
    _bars(ax[0], ["sum (objective)"] + paths, series)
    ax[0].set_ylabel(f"band change {lo:g}-{hi:g} Hz\n(dB, + = less force)")
    ax[0].set_title(f"Per path against passive, torque {active['torque_nm']:g} N m: band energy (top), worst "
                    "in-band amplification (middle)", fontsize=9)
    series = [(ln["name"], [ln["per_output"][p]["worst_in_band_db"] for p in paths], st)
              for ln, st in zip(lines, styles)]
    for (xi, v), ln in zip(_bars(ax[1], paths, series), lines):
        for x, y, p in zip(xi, v, paths):
            if np.isfinite(y) and y > threshold:
                ax[1].annotate(f"{ln['per_output'][p]['worst_in_band_hz']:.3g} Hz", (x, y), xytext=(0, 2),
                               textcoords="offset points", ha="center", va="bottom", fontsize=6, rotation=90)
    ax[1].axhline(threshold, color="C3", ls=":", lw=1.2)
    ax[1].annotate(f"+{threshold:g} dB: the path gets worse", (0.0, threshold), xycoords=("axes fraction",
                   "data"), xytext=(4, 3), textcoords="offset points", ha="left", fontsize="x-small", color="C3")
    top = np.nanmax([y for _, v in _finite(series) for y in v] + [threshold])
    ax[1].set_ylim(top=1.25 * top + 1.0)
    ax[1].set_ylabel(f"worst amplification {lo:g}-{hi:g} Hz\n(dB, + = more force)")
    handles, labels = ax[0].get_legend_handles_labels()
    if with_orders:
        a = ax[2]
        groups = [f"order {o['order']:g}\n{p}" for o in orders["orders"] for p in orders["objective"]]
        names = list(orders["orders"][0]["per_output"])
        oc = 0
        series = []
        for nm in names:
            kind = orders["orders"][0]["lines"][nm]["kind"]
            st = _line_style(kind, oc)
            oc += kind == "controller"
            series.append((nm, [o["per_output"][nm][p]["change_db"] for o in orders["orders"]
                                for p in orders["objective"]], st))
        _bars(a, groups, series)
        rpm = orders["rpm"]
        a.set_ylabel(f"change over {rpm[0]:.0f}-{rpm[-1]:.0f} rpm\n(dB, + = less force)")
        a.set_title(f"Engine orders of {orders['engine']['name']}: each path's energy over the speeds", fontsize=9)
        h2, l2 = a.get_legend_handles_labels()
        for h, lab in zip(h2, l2):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="upper center", ncol=min(len(labels), 4), fontsize="x-small", frameon=False,
               bbox_to_anchor=(0.5, 1.0))
    return fig


def _finite(series):
    return [(lab, [y for y in v if y is not None and np.isfinite(y)]) for lab, v, _ in series]
