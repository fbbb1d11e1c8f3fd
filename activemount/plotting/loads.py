"""The combined time-domain load check (``activemount.active.transients``): stroke and limit, forces, fluid pressure."""

from __future__ import annotations

import textwrap

import numpy as np

from ._common import figure_axes

__all__ = ["plot_load_response", "shade_runs"]


def shade_runs(ax, t, mask, **kwargs):
    """Shade the time intervals where ``mask`` is true.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    t : array_like
        Sample times, s.
    mask : array_like of bool
        One flag per sample.
    **kwargs
        Passed to ``ax.axvspan`` (the first span carries any ``label``).

    Returns
    -------
    int
        The number of shaded intervals.
    """
    t = np.asarray(t, float)
    m = np.asarray(mask, bool)
    if not m.any():
        return 0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], m.view(np.int8), [0]])))
    dt = t[1] - t[0] if t.size > 1 else 0.0
    for i, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
        ax.axvspan(t[a], t[b - 1] + dt, **(kwargs if i == 0 else {k: v for k, v in kwargs.items() if k != "label"}))
    return len(edges) // 2


def plot_load_response(result, ax=None, title=None):
    """Three panels: stroke (mm) with its limit, measured and sensed forces (N), absolute fluid pressure (kPa).

    Parameters
    ----------
    result : activemount.active.LoadResponse
    ax : (Axes, Axes, Axes), optional
    title : str, optional

    Notes
    -----
    Intervals where the command is clipped at a limit are shaded on every
    panel; the stroke the controller asked for is dashed beside the one the
    actuator made; the limit is dotted, and the verdict heads the stroke panel.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 3, 1, figsize=(9, 8.5), sharex=True)
    a_x, a_f, a_p = axes
    t = result.time_s
    resp = result.response
    labels = list(resp.output_labels)
    Y = np.asarray(resp.outputs)

    def sig(name):
        return Y[labels.index(name)]

    for a in result._actuators:
        mask = result.saturated(a)
        for axis in axes:
            shade_runs(axis, t, mask, color="tab:red", alpha=0.12, lw=0,
                       label="command clipped" if axis is a_x else None)
        g = next((lim.command_gain for lim in result.limits if lim.input == a and lim.kind == "stroke"), 1.0)
        a_x.plot(t, 1e3 * g * sig(f"{a}_commanded"), "--", color="0.4", lw=1.0, label=f"{a}: commanded")
        a_x.plot(t, 1e3 * sig(result._stroke_name(a)), color="tab:blue", lw=1.3, label=f"{result._stroke_name(a)}")
        S = result.stroke_limit_m(a)
        if S is not None:
            for s in (S, -S):
                a_x.axhline(1e3 * s, color="k", ls=":", lw=1.0)
            a_x.text(t[0], 1e3 * S, f" limit {1e3 * S:.3g} mm", va="bottom", fontsize=8)
    a_x.set_ylabel("actuator stroke (mm)")
    a_x.legend(loc="upper right", fontsize=8)
    a_x.grid(True, alpha=0.3)

    for i, y in enumerate(result.static_measured):
        c = f"C{i + 2}"
        a_f.plot(t, sig(y), color=c, lw=1.2, label=f"{y} (true change)")
        a_f.plot(t, sig(f"{y}_measured"), color=c, ls="--", lw=1.0, label=f"{y} as measured")
    for a in result._actuators:
        fname = a[:-2] + "_Fr" if a.endswith("_u") else None
        if fname in labels and fname not in result.static_measured:
            a_f.plot(t, sig(fname), color="tab:purple", lw=0.9, alpha=0.8, label=f"{fname} (true change)")
    a_f.set_ylabel("force (N)")
    a_f.legend(loc="upper right", fontsize=8)
    a_f.grid(True, alpha=0.3)

    for a, po, _, pmin in result.pressure_limits:
        a_p.plot(t, 1e-3 * result.absolute_pressure_pa(a), color="tab:green", lw=1.2, label=f"{po} (absolute)")
        a_p.axhline(1e-3 * pmin, color="k", ls=":", lw=1.0)
        a_p.text(t[0], 1e-3 * pmin, f" vapour pressure {1e-3 * pmin:.3g} kPa", va="bottom", fontsize=8)
    a_p.set_ylabel("fluid pressure (kPa abs)")
    a_p.set_xlabel("time (s)")
    if result.pressure_limits:
        a_p.legend(loc="upper right", fontsize=8)
    a_p.grid(True, alpha=0.3)
    verdict = textwrap.shorten(result.verdict, 330, placeholder=" ...")
    a_x.set_title("\n".join(textwrap.wrap(verdict, 130)), fontsize=7, loc="left")
    fig.suptitle(title or f"load check: {result.name or 'controller'}", fontsize=11)
    return fig
