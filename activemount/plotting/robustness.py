"""Robust-performance plots: a design's samples over its uncertainty set."""

from __future__ import annotations

import numpy as np

from ._common import figure_axes

__all__ = ["plot_robust_performance"]


def plot_robust_performance(rp, ax=None, title=None):
    """Band reduction and worst amplification of every sample against the actuator gain.

    Stable samples are dots coloured by the rubber-rate factor; unstable ones are red crosses on the lower
    (reduction) and upper (amplification) edge; the nominal sample is a black star and the reduction target a
    dashed line.

    Parameters
    ----------
    rp : RobustPerformance
        The evaluation.
    ax : sequence of two matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when ``None``.
    title : str, optional
        Figure title (default the design's name).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.ticker import ScalarFormatter

    fig, axes = figure_axes(ax, 1, 2, figsize=(10.0, 4.0))
    g = np.asarray(rp.parameters["actuator_gain"], float)
    rr = np.asarray(rp.parameters["rubber_rate"], float)
    ok = np.asarray(rp.stable, bool)
    for a, values, label, target in ((axes[0], rp.reduction_db, "band reduction (dB)", rp.target_db),
                                     (axes[1], rp.amplification_db, "worst amplification (dB)", None)):
        v = np.asarray(values, float)
        sc = a.scatter(g[ok], v[ok], c=rr[ok], cmap="viridis", s=18, vmin=rp.uncertainty.rubber_rate[0],
                       vmax=rp.uncertainty.rubber_rate[1], label="stable sample")
        if (~ok).any():
            finite = v[ok][np.isfinite(v[ok])]
            edge = (finite.min() if target is not None else finite.max()) if finite.size else 0.0
            a.scatter(g[~ok], np.full((~ok).sum(), edge), marker="x", color="C3", label="unstable")
        nom = rp.nominal["reduction_db"] if target is not None else rp.nominal["amplification_db"]
        a.scatter([1.0], [nom], marker="*", s=120, color="k", label="nominal", zorder=3)
        if target is not None:
            a.axhline(target, ls="--", color="0.4", lw=1, label=f"target {target:g} dB")
        else:
            a.axhline(0.0, ls=":", color="0.4", lw=1)
        a.set_xscale("log")
        a.xaxis.set_major_formatter(ScalarFormatter())
        a.xaxis.set_minor_formatter(ScalarFormatter())
        a.set_xlabel("actuator gain factor")
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
        a.legend(fontsize="small")
    fig.colorbar(sc, ax=axes[1], label="rubber-rate factor")
    lo, hi = rp.band_hz
    fig.suptitle(title or f"{rp.name}: {rp.n} samples, reduction over {lo:g}-{hi:g} Hz", fontsize=10)
    return fig
