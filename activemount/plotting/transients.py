"""Transient-response plots of mount models and the ``C_1e`` table.

In the style of Figs. 3-5 of the hydraulic-mount review (``[Review]`` in
docs/references.md); the step cases are those of [Review] Table 1(a)
(docs/theory.md#table-1).
"""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords
from ._common import figure_axes, new_figure

__all__ = ["plot_transients", "plot_c1e_table"]

_UNITS = {"F_T": ("transmitted force $F_T$ (N)", 1.0), "p_1": ("$p_1$ (kPa gauge)", 1e-3),
          "p_2": ("$p_2$ (kPa gauge)", 1e-3), "q_i": ("$q_i$ (cm$^3$/s)", 1e6), "q_d": ("$q_d$ (cm$^3$/s)", 1e6),
          "x_d": ("decoupler $x_d$ (mm)", 1e3), "x_m": ("mean $x_m$ (mm)", 1e3)}


@renamed_keywords(axes="ax", seed_sign="review_sign")
def plot_transients(responses, labels=None, signals=("F_T", "p_1", "p_2"), show_input=True, review_sign=False,
                    styles=None, title=None, t_range=None, ax=None):
    """Overlay time responses of several models (one row per signal).

    Parameters
    ----------
    responses : sequence of MountTimeResponse
        Responses from :func:`activemount.mounts.simulate` (same excitation).
    labels : sequence of str, optional
        Legend labels.
    signals : sequence of str
        Outputs to plot, one axis each (``F_T``, ``p_1``, ``p_2``, ``q_i``, ...).
    show_input : bool
        Add a first row with the displacement ``x(t)``.
    review_sign : bool
        Plot ``x`` and ``F_T`` in the review's sign (negative under load,
        ``x = -x_review``, docs/theory.md#conventions) to compare with the
        figures of [Review]; pressures are unaffected.  (``seed_sign`` is a
        deprecated alias, accepted with a warning.)
    styles : sequence of dict, optional
        Matplotlib keyword arguments per response.
    title : str, optional
        Figure title.
    t_range : (float, float), optional
        Time window in s.
    ax : sequence of Axes, optional
        Existing axes, one per row.

    Returns
    -------
    matplotlib.figure.Figure
    """
    responses = list(responses)
    labels = list(labels) if labels is not None else [r.sysname for r in responses]
    styles = list(styles) if styles is not None else [{} for _ in responses]
    rows = (["x"] if show_input else []) + list(signals)
    if ax is None:
        fig, axes = new_figure(len(rows), 1, sharex=True, figsize=(7.0, 1.9 * len(rows) + 0.6), squeeze=False)
        axes = axes[:, 0]
    else:
        fig, axes = ax[0].figure, ax
    sgn = -1.0 if review_sign else 1.0
    for ax, row in zip(axes, rows):
        if row == "x":
            r = responses[0]
            ax.plot(r.time, sgn * r.signal("x") * 1e3, color="k", lw=1.2)
            ax.set_ylabel("$x$ (mm, review's sign)" if review_sign else "$x$ (mm, + compresses)")
            continue
        lab, scale = _UNITS.get(row, (row, 1.0))
        if row == "F_T":
            scale *= sgn
        for r, label, st in zip(responses, labels, styles):
            if row in r.output_labels:
                ax.plot(r.time, r.signal(row) * scale, label=label, **st)
        if row == "p_1":
            ax.axhline(-101.325, color="0.5", lw=0.8, ls=":", label="full vacuum")
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    if t_range is not None:
        axes[-1].set_xlim(*t_range)
    legend_ax = axes[1 if show_input and len(axes) > 1 else 0]
    if legend_ax.get_legend_handles_labels()[0]:
        legend_ax.legend(fontsize=8, loc="best")
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def plot_c1e_table(comparison, ax=None, title=None):
    """Bar chart of the published Table 1(a) against the model's estimated ``C_1e`` (m^5/N).

    Parameters
    ----------
    comparison : activemount.reproductions.Table1Comparison
    ax : Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_axes(ax, figsize=(7.0, 3.6))
    rows = comparison.rows
    n = len(rows)
    pos = np.arange(n)
    w = 0.2
    vals = [([r.case.C1e_overshoot for r in rows], "paper, overshoot", dict(color="C0", alpha=0.5)),
            ([r.overshoot for r in rows], "model, overshoot", dict(color="C0")),
            ([r.case.C1e_decay for r in rows], "paper, decay", dict(color="C1", alpha=0.5)),
            ([r.decay for r in rows], "model, decay", dict(color="C1"))]
    for j, (v, lab, st) in enumerate(vals):
        ax.bar(pos + (j - 1.5) * w, np.asarray(v) * 1e11, w, label=lab, **st)
    c10 = getattr(getattr(rows[0].response.model, "top", None), "C_10", 2.5e-11)
    ax.axhline(c10 * 1e11, color="k", lw=0.8, ls="--", label="$C_{10}$")
    ax.set_xticks(pos, [r.case.label.replace(" mm", "") for r in rows], fontsize=8)
    ax.set_ylabel("$C_{1e}$ ($10^{-11}$ m$^5$/N)")
    ax.legend(fontsize=8, ncol=3)
    ax.grid(True, axis="y", alpha=0.3)
    ax.set_title(title or f"Table 1(a): paper vs model (rise time {comparison.rise_time_s * 1e3:g} ms)", fontsize=10)
    return fig
