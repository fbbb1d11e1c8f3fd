"""Engine-order plots: order torques, force against engine speed per order, FxLMS convergence, stroke vs its limit."""

from __future__ import annotations

import numpy as np

from ._common import figure_axes

__all__ = ["plot_engine_orders", "plot_orders", "plot_harmonic_fxlms", "plot_fxlms", "plot_fxlms_run_up"]

_STYLE = {"passive": ("k", "-", 2.0), "bound (stroke)": ("C3", "--", 1.4), "bound (device)": ("C1", ":", 1.6),
          "FxLMS": ("C0", "-", 1.2), "feedback": ("C2", "-.", 1.2)}


def _db(cost):
    return 10 * np.log10(np.maximum(np.asarray(cost, dtype=float), 1e-300))


def plot_engine_orders(engine, ax=None):
    """Torque amplitude (N m) of each order of an :class:`~activemount.active.engine.Engine` against speed (rpm).

    Parameters
    ----------
    engine : Engine
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_axes(ax, figsize=(6.4, 3.6))
    for o in engine.orders:
        ax.plot(o.rpm, o.amplitude_nm, label=f"order {o.order:g}")
    return _against_speed(fig, ax, "torque amplitude (N m)",
                          f"{engine.name}: {engine.cylinders} cylinders, {engine.strokes}-stroke")


def _against_speed(fig, ax, ylabel, title):
    """Labels, grid and legend of a one-panel plot against engine speed."""
    ax.set_xlabel("engine speed (rpm)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def plot_orders(sweep, ax=None, order=None):
    """Force against engine speed for one order: passive, bounds, FxLMS, feedback; stroke against its limit.

    Parameters
    ----------
    sweep : activemount.active.feedforward.OrderSweepResult
    ax : (Axes, Axes), optional
        Force and stroke axes.
    order : float, optional
        The order to draw (default the first).

    Returns
    -------
    matplotlib.figure.Figure
    """
    k = 0 if order is None else [abs(n - order) < 1e-12 for n in sweep.orders].index(True)
    h = sweep.harmonic[k]
    fig, (ax_f, ax_s) = figure_axes(ax, 2, 1, sharex=True, figsize=(7.0, 6.0), height_ratios=[2, 1])
    r = sweep.rpm
    for name, cost in sweep.costs(k).items():
        color, ls, lw = _STYLE[name]
        label = name if name != "feedback" else f"feedback ({sweep.feedback_name})"
        ax_f.plot(r, _db(cost), color=color, ls=ls, lw=lw, label=label)
    if not h.stable.all():
        ax_f.plot(r[~h.stable], _db(h.cost_passive[~h.stable]), "x", color="C0", label="FxLMS unstable")
    ax_f.set_ylabel(f"sum of |F|^2 (dB re 1 N^2)\n{len(sweep.outputs)} forces")
    ax_f.set_title(f"engine order {sweep.orders[k]:g}: force against speed "
                   f"(model phase error {h.secondary_path_error_deg:g} deg)", fontsize=10)
    ax_f.legend(fontsize="x-small", ncol=2)
    for j, name in enumerate(h.inputs):
        ax_s.plot(r, np.abs(h.x_A[j]) * 1e3, color="C0", label=f"{name}: FxLMS")
        ax_s.plot(r, h.bound.X_A[j] * 1e3, color="C3", ls="--", label=f"{name}: bound (stroke)")
        ax_s.plot(r, sweep.bound_device[k].X_A[j] * 1e3, color="C1", ls=":", label=f"{name}: bound (device)")
        if sweep.feedback is not None:
            ax_s.plot(r, np.abs(sweep.feedback[k][1][j]) * 1e3, color="C2", ls="-.", label=f"{name}: feedback")
        cap = h.check.limits[j].stroke_limit_m
        if cap is not None:
            ax_s.axhline(cap * 1e3, color="C3", lw=1.0, label=f"{name}: stroke limit")
    ax_s.set_yscale("log")
    ax_s.set_ylabel("stroke |x_A| (mm)")
    ax_s.set_xlabel("engine speed (rpm)")
    ax_s.legend(fontsize="x-small", ncol=2)
    for a in (ax_f, ax_s):
        a.grid(True, which="both", alpha=0.3)
    return fig


def plot_harmonic_fxlms(result, ax=None):
    """Error cost against speed of a :class:`~activemount.active.feedforward.HarmonicFxLMSResult`, with the bound.

    Parameters
    ----------
    result : HarmonicFxLMSResult
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_axes(ax, figsize=(7.0, 4.0))
    r = result.rpm
    ax.plot(r, _db(result.cost_passive), "k-", lw=2, label="passive")
    ax.plot(r, _db(result.bound.cost_active), "C3--", label="bound (stroke limit)")
    ax.plot(r, _db(result.cost_active), "C0-", label=f"FxLMS ({result.secondary_path_error_deg:g} deg model error)")
    return _against_speed(fig, ax, "sum of |F|^2 (dB re 1 N^2)", f"engine order {result.order:g}")


def plot_fxlms(response, ax=None, signals=None):
    """FxLMS convergence against time: error signals, the weights, and the stroke against its limit.

    Parameters
    ----------
    response : control.TimeResponseData
        From :func:`activemount.active.feedforward.simulate_fxlms`.
    ax : (Axes, Axes, Axes), optional
    signals : list of str, optional
        Error signals to draw (default up to four).

    Returns
    -------
    matplotlib.figure.Figure
    """
    info = response.fxlms
    t = np.asarray(response.time)
    labels = list(response.output_labels)
    fig, axes = figure_axes(ax, 3, 1, sharex=True, figsize=(7.0, 7.5), height_ratios=[2, 1, 1])
    for name in (signals or info.errors[:4]):
        axes[0].plot(t, response.outputs[labels.index(name)], lw=0.5, label=name)
    axes[0].set_ylabel("error signals (N)")
    speed = (f"{info.rpm.min():.0f} rpm" if info.rpm.min() == info.rpm.max()
             else f"{info.rpm.min():.0f}-{info.rpm.max():.0f} rpm")
    title = f"filtered-x LMS, order {info.order:g}, {speed}"
    if info.diverged:
        title += f": DIVERGED at {info.divergence_time_s:.3g} s (controller switched off)"
        for a in axes:
            a.axvline(info.divergence_time_s, color="C3", ls="--")
    axes[0].set_title(title, fontsize=10)
    axes[0].legend(fontsize="x-small", ncol=2, loc="upper right")
    states = list(response.state_labels)
    for name in info.inputs:
        wc = response.states[states.index(f"{name}_w_cos")]
        ws = response.states[states.index(f"{name}_w_sin")]
        axes[1].plot(t, wc * 1e3, label=f"{name}: w_cos")
        axes[1].plot(t, ws * 1e3, label=f"{name}: w_sin")
        axes[1].plot(t, np.hypot(wc, ws) * 1e3, "k", lw=0.8, label=f"{name}: |W|")
    axes[1].set_ylabel("weights (mm)")
    axes[1].legend(fontsize="x-small", ncol=3, loc="upper right")
    for lim in info.limits:
        if lim.stroke_output in labels:
            axes[2].plot(t, response.outputs[labels.index(lim.stroke_output)] * 1e3, lw=0.5, label=lim.stroke_output)
        if lim.stroke_limit_m is not None:
            for s in (1, -1):
                axes[2].axhline(s * lim.stroke_limit_m * 1e3, color="C3", lw=1.0,
                                label=f"{lim.input}: stroke limit" if s > 0 else None)
    axes[2].set_ylabel("actuator x_A (mm)")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(fontsize="x-small", loc="upper right")
    for a in axes:
        a.grid(True, alpha=0.3)
    if info.rpm.max() > info.rpm.min():
        top = axes[0].secondary_xaxis("top", functions=(lambda x: np.interp(x, t, info.rpm),
                                                        lambda r: np.interp(r, info.rpm, t)))
        top.set_xlabel("engine speed (rpm)")
    return fig


def plot_fxlms_run_up(response, sweep=None, ax=None, cycles=8):
    """Order-tracked error cost of a simulated FxLMS run-up against speed, over the harmonic curves of ``sweep``.

    Parameters
    ----------
    response : control.TimeResponseData
        From :func:`activemount.active.feedforward.simulate_fxlms` (a run-up).
    sweep : OrderSweepResult, optional
        Passive, bound and harmonic FxLMS curves of the same order, drawn under the simulation.
    ax : (Axes, Axes), optional
        Force and stroke axes.
    cycles : int
        Order cycles per demodulation window.

    Returns
    -------
    matplotlib.figure.Figure
    """
    info = response.fxlms
    t = np.asarray(response.time)
    labels = list(response.output_labels)
    tm, A = info.track(response, info.errors, cycles=cycles)
    rpm = np.interp(tm, t, info.rpm)
    if sweep is not None:
        fig = plot_orders(sweep, ax=ax, order=info.order)
        ax_f, ax_s = fig.axes[0], fig.axes[1]
    else:
        fig, (ax_f, ax_s) = figure_axes(ax, 2, 1, sharex=True, figsize=(7.0, 6.0), height_ratios=[2, 1])
    ax_f.plot(rpm, _db(np.sum(np.abs(A) ** 2, axis=0)), ".", color="C4", ms=3,
              label=f"FxLMS simulated ({cycles}-cycle windows)")
    ax_f.legend(fontsize="x-small", ncol=2)
    for lim in info.limits:
        if lim.stroke_output in labels:
            _, X = info.track(response, [lim.stroke_output], cycles=cycles)
            ax_s.plot(rpm, np.abs(X[0]) * 1e3, ".", color="C4", ms=3, label=f"{lim.input}: simulated")
    ax_s.legend(fontsize="x-small", ncol=2)
    ax_s.set_xlabel("engine speed (rpm)")
    ax_s.set_ylabel("stroke |x_A| (mm)")
    ax_f.set_ylabel("sum of |F|^2 (dB re 1 N^2)")
    return fig
