"""Sweep and layout-optimisation plots: Pareto front, requirement bars, histograms."""

from __future__ import annotations

import numpy as np

from ._common import figure_axes, new_figure

__all__ = ["plot_pareto", "plot_layout_result", "plot_sweep_histograms"]


def plot_pareto(front, ax=None):
    """Pareto front of two goals (their own units), feasible points filled.

    Parameters
    ----------
    front : ParetoFront
        ``values`` of shape ``(n_points, 2)`` and the two goals.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when ``None``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_axes(ax, figsize=(6.0, 4.4))
    V = np.asarray(front.values)
    order = np.argsort(V[:, 0])
    ax.plot(V[order, 0], V[order, 1], "-", color="0.6", zorder=1)
    feas = np.asarray(front.feasible, bool)
    ax.scatter(V[feas, 0], V[feas, 1], color="C0", zorder=2, label="feasible")
    if (~feas).any():
        ax.scatter(V[~feas, 0], V[~feas, 1], facecolors="none", edgecolors="C3", zorder=2, label="infeasible")
    o1, o2 = front.goals
    ax.set_xlabel(f"{o1.quantity.label} ({o1.quantity.unit}) [{o1.sense}]")
    ax.set_ylabel(f"{o2.quantity.label} ({o2.quantity.unit}) [{o2.sense}]")
    ax.set_title(f"Pareto front ({len(V)} non-dominated layouts)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def _requirement_row(ax, q, lo, hi, a, b, sense=None):
    """One quantity in its own unit: the allowed range shaded, the initial and the optimum value."""
    finite = [v for v in (a, b, lo, hi) if v is not None and np.isfinite(v)]
    span = max(max(finite) - min(finite), 1e-9 * max(map(abs, finite), default=1.0), 1e-300) if finite else 1.0
    left, right = min(finite, default=0.0) - 0.25 * span, max(finite, default=1.0) + 0.25 * span
    if q.physical_range[0] >= 0 and min(finite, default=0.0) >= 0:
        left = max(left, 0.0)  # a frequency, a percentage, a deflection: nothing below zero to show
    if lo is not None or hi is not None:
        # A one-sided requirement is allowed up to the edge of the axis, never beyond what it says.
        l_, h_ = (lo if lo is not None else left), (hi if hi is not None else right)
        ax.axvspan(l_, h_, color="C2", alpha=0.2, lw=0, label="allowed")
        for bound in (lo, hi):
            if bound is not None:
                ax.axvline(bound, color="C2", lw=1.5)
    if np.isfinite(a) and np.isfinite(b) and a != b:
        ax.annotate("", (b, 0.0), (a, 0.0), arrowprops=dict(arrowstyle="->", color="0.5", lw=1.0))
    ax.plot([a], [0.0], "o", color="0.5", ms=7, label="initial")
    ax.plot([b], [0.0], "D", color="C0", ms=7, label="optimum")
    unit = f" {q.unit}" if q.unit else ""
    ax.annotate(f"{b:.4g}{unit}", (b, 0.0), textcoords="offset points", xytext=(0, 7), ha="center", fontsize=8)
    ax.set_xlim(left, right)
    ax.set_ylim(-1.0, 1.0)
    ax.set_yticks([])
    ax.tick_params(axis="x", labelsize=7)
    ax.grid(True, axis="x", alpha=0.3)
    what = f"goal ({sense}): " if sense else ""
    ax.set_title(f"{what}{q.label}{f' ({q.unit})' if q.unit else ''}", fontsize=8, loc="left")


def plot_layout_result(result, ax=None):
    """The Pareto front when there is one; else each quantity against its requirement, and the variables.

    Left: one row per goal and constraint in the quantity's own unit,
    the allowed range shaded (a one-sided requirement up to the axis edge),
    the initial and the optimum value.  Right: each variable's initial and
    optimum value within its bounds.

    Parameters
    ----------
    result : LayoutResult
        From :func:`~activemount.sweep.optimize.optimize_layout`.
    ax : matplotlib.axes.Axes, optional
        Axes for the quantities (one Axes; the variables are then not drawn); a new figure when ``None``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if result.pareto is not None:
        return plot_pareto(result.pareto, ax=ax)
    items = [(o.quantity, None, None, o.sense) for o in result.goals] + \
        [(c.quantity, c.lower, c.upper, None) for c in result.constraints]
    values = {**result.goal_values, **result.constraint_values}
    n = len(items)
    variables = list(getattr(result, "variables", []) or [])
    if ax is not None:
        fig, axes, vax = ax.figure, [ax] * n, None
    else:
        import matplotlib.gridspec

        fig = new_figure(figsize=(10.0, 0.9 + 0.95 * max(n, 0.55 * len(variables))))[0]
        fig.clear()
        gs = matplotlib.gridspec.GridSpec(n, 2, figure=fig, width_ratios=(1.3, 1.0))
        axes = [fig.add_subplot(gs[i, 0]) for i in range(n)]
        vax = fig.add_subplot(gs[:, 1]) if variables else None
    if ax is None and not variables:
        fig.set_size_inches(6.0, fig.get_size_inches()[1])
    for axi, (q, lo, hi, sense) in zip(axes, items):
        _requirement_row(axi, q, lo, hi, result.initial_values.get(q.key, np.nan), values.get(q.key, np.nan), sense)
    handles, labels = axes[-1].get_legend_handles_labels()
    for axi in axes:
        for h, lab in zip(*axi.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if vax is None and ax is not None:
        ax.legend(handles, labels, fontsize="x-small", loc="lower right", ncol=3)
    else:
        fig.legend(handles, labels, fontsize="x-small", loc="outside lower left", ncol=3)
    if vax is not None:
        for i, (v, x0, x1) in enumerate(zip(variables, result.x_initial, result.x)):
            width = v.upper - v.lower
            vax.barh(i, 1.0, left=0.0, height=0.5, color="0.9", edgecolor="0.6")
            vax.plot([(x0 - v.lower) / width], [i], "o", color="0.5", ms=6)
            vax.plot([(x1 - v.lower) / width], [i], "D", color="C0", ms=6)
            vax.annotate(f"{x0:.4g} -> {x1:.4g} {v.unit}", (1.02, i), fontsize=7, va="center",
                         annotation_clip=False)
        vax.set_yticks(range(len(variables)), [v.name for v in variables], fontsize=7)
        vax.set_xlim(-0.04, 1.04)
        vax.set_xticks([0.0, 0.5, 1.0], ["lower bound", "", "upper bound"], fontsize=7)
        vax.invert_yaxis()
        vax.set_title("variables: initial (o) and optimum (D) within their bounds", fontsize=8, loc="left")
    fig.suptitle(result.message if result.feasible else "infeasible: " + "; ".join(result.violations)[:110],
                 fontsize=9)
    return fig


def plot_sweep_histograms(result, keys=None, bins=40):
    """Histogram of each quantity of a :class:`~activemount.sweep.SweepResult`, with requirements and nominal.

    Parameters
    ----------
    result : SweepResult
        A sweep run with kept samples.
    keys : sequence of str, optional
        Quantity keys to show (default all).
    bins : int
        Histogram bins.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per quantity, titled with the probability of meeting its
        requirement when it has one.

    Raises
    ------
    ValueError
        When the sweep kept no samples (``keep_samples=False``).
    """
    if result.samples is None:
        raise ValueError("plot_sweep_histograms: the sweep kept no samples (keep_samples=False)")
    keys = list(keys) if keys is not None else result.keys
    n = len(keys)
    ncols = min(4, n)
    nrows = int(np.ceil(n / ncols))
    fig, axes = new_figure(nrows, ncols, figsize=(3.2 * ncols, 2.5 * nrows), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    for ax, key in zip(axes.ravel(), keys):
        j = result.keys.index(key)
        q = result.quantities[j]
        v = result.samples[:, j]
        v = v[np.isfinite(v)]
        ax.hist(v, bins=bins, color="C0", alpha=0.8)
        ax.axvline(result.nominal[j], color="k", lw=1.2, label="nominal")
        for c, p in zip(result.requirements, result.probability):
            if c.quantity.key == key:
                for b in (c.lower, c.upper):
                    if b is not None:
                        ax.axvline(b, color="C3", ls="--", lw=1.2)
                ax.set_title(f"{key}\nP(meets) = {100 * p:.1f} %", fontsize=8)
                break
        else:
            ax.set_title(key, fontsize=8)
        ax.set_xlabel(q.unit or "-", fontsize=8)
        ax.tick_params(labelsize=7)
    lost = getattr(result, "n_unmatched", 0)
    fig.suptitle(f"{result.kind.replace('_', ' ')}: {result.n} designs; P(all requirements) = "
                 f"{100 * result.probability_all:.1f} %" + (f"; {lost} unmatched modes (left out)" if lost else ""),
                 fontsize=10)
    return fig
