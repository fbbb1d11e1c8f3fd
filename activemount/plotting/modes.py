"""Mode and FRF plots: KED heat map / stacked bars, decoupling index, FRF magnitude."""

from __future__ import annotations

import numpy as np

from ..validation import check_choice
from ._common import figure_axes

__all__ = ["plot_ked", "plot_decoupling", "plot_frf"]


def plot_ked(result, style="heatmap", ax=None):
    """Kinetic-energy distribution of a :class:`~activemount.system.ModeResult`.

    ``style="heatmap"``: DOF x mode grid annotated with percentages;
    ``style="bars"``: one stacked bar per mode.

    Parameters
    ----------
    result : ModeResult
        Real or complex modes; ``result.ked`` is the ``(6, 6)`` array of
        percentages (DOF x mode).
    style : {"heatmap", "bars"}
        Grid of percentages, or one stacked bar per mode.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when ``None``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    check_choice("style", style, ("heatmap", "bars"), where="plot_ked")
    fig, ax = figure_axes(ax, figsize=(7.0, 4.2))
    K = np.clip(result.ked, 0, 100)
    labels = [f"{i + 1}\n{f:.2f} Hz" for i, f in enumerate(result.natural_frequency_hz)]
    if style == "heatmap":
        im = ax.imshow(K, cmap="viridis", vmin=0, vmax=100, aspect="auto")
        for i in range(K.shape[0]):
            for j in range(K.shape[1]):
                v = result.ked[i, j]
                ax.text(j, i, f"{0.0 if abs(v) < 0.5 else v:.0f}", ha="center", va="center",
                        color="white" if K[i, j] < 60 else "black", fontsize=8)
        ax.set_yticks(range(len(result.dof_names)), result.dof_names)
        ax.set_xticks(range(K.shape[1]), labels, fontsize=8)
        fig.colorbar(im, ax=ax, label="kinetic energy (%)")
    else:  # "bars"
        bottom = np.zeros(K.shape[1])
        for i, name in enumerate(result.dof_names):
            ax.bar(range(K.shape[1]), K[i], bottom=bottom, label=name)
            bottom += K[i]
        ax.set_xticks(range(K.shape[1]), labels, fontsize=8)
        ax.set_ylabel("kinetic energy (%)")
        ax.set_ylim(0, 100)
        ax.legend(fontsize="small", ncol=3)
    ax.set_xlabel("mode")
    ax.set_title(f"Kinetic-energy distribution ({result.kind} modes); TRA share of roll mode "
                 f"{result.tra_ked[result.roll_mode]:.0f}%", fontsize=10)
    return fig


def plot_decoupling(result, ax=None):
    """Share of the torque response's kinetic energy about the TRA versus frequency.

    Parameters
    ----------
    result : DecouplingResult
        From :func:`~activemount.system.modes.response_decoupling`:
        ``f_hz`` (Hz) and ``tra_share`` (percent), both shape ``(n,)``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when ``None``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_axes(ax, figsize=(6.4, 3.6))
    ax.semilogx(result.f_hz, result.tra_share)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("roll about TRA (% of KE)")
    ax.set_ylim(0, 105)
    ax.grid(True, alpha=0.3)
    ax.set_title("Torque response: share of its kinetic energy in rotation about the TRA", fontsize=10)
    return fig


def plot_frf(frds, labels=None, db_ref=None, ax=None, styles=None, input_index=0, title=None, xscale="log",
             units=None):
    """Magnitude of one or more FRDs (every output, one input) against frequency in Hz.

    Parameters
    ----------
    frds : control.FrequencyResponseData or sequence of them
        Curves to overlay (e.g. state-space and direct inversion); ``frdata``
        of shape ``(output, input, frequency)``, ``omega`` in rad/s.
    labels : sequence of str, optional
        Label prefix per FRD.
    db_ref : float, optional
        Plot ``20 log10(|H| / db_ref)`` (e.g. ``1.0`` for dB re 1 N) instead of ``|H|``.
    ax : matplotlib.axes.Axes or sequence of Axes, optional
        Axes to draw in (one per unit with ``units``); a new figure when ``None``.
    styles : sequence of dict, optional
        Matplotlib line keywords per FRD (default solid, dashed, dotted, dash-dot).
    input_index : int
        Which input's column to plot.
    title : str, optional
        Title (of the figure when there are several axes).
    xscale : str
        ``"log"`` or ``"linear"`` frequency axis.
    units : dict, optional
        Unit of each output's response, ``{output name: "N/(N m)", ...}``: one
        axes per distinct unit, in the order the units first appear, each
        labelled with its unit (a magnitude axis carries one quantity).
        Without it, one axes labelled "magnitude".

    Returns
    -------
    matplotlib.figure.Figure
        One line per output and FRD; an output keeps its colour across FRDs.

    Raises
    ------
    ValueError
        When ``units`` lacks an output, or ``ax`` has not one axes per unit.
    """
    if not isinstance(frds, (list, tuple)):
        frds = [frds]
    outputs = list(dict.fromkeys(o for frd in frds for o in frd.output_labels))
    if units is None:
        groups = {None: outputs}
    else:
        missing = [o for o in outputs if o not in units]
        if missing:
            raise ValueError(f"plot_frf: parameter 'units' names no unit for output(s) {', '.join(missing)}")
        groups = {}
        for o in outputs:
            groups.setdefault(units[o], []).append(o)
    n = len(groups)
    if ax is not None and n > 1 and (not hasattr(ax, "__len__") or len(ax) != n):
        raise ValueError(f"plot_frf: the outputs have {n} units ({', '.join(groups)}); give one axes per unit")
    fig, axes = figure_axes(ax, nrows=n, figsize=(7.0, 4.2 if n == 1 else 2.6 * n + 0.6), sharex=True)
    axes = list(np.ravel(axes)) if hasattr(axes, "__len__") else [axes]
    axis_of = {o: a for a, members in zip(axes, groups.values()) for o in members}
    labels = labels or [None] * len(frds)
    styles = styles or [dict(linestyle=ls) for ls in ("-", "--", ":", "-.")][: len(frds)]
    colors = {}
    for frd, lab, sty in zip(frds, labels, styles):
        f = np.asarray(frd.omega) / (2 * np.pi)
        H = np.asarray(frd.frdata)[:, input_index, :]
        for i, out in enumerate(frd.output_labels):
            y = np.abs(H[i])
            if db_ref is not None:
                y = 20 * np.log10(np.maximum(y, 1e-300) / db_ref)
            kw = dict(sty)
            if out in colors:
                kw["color"] = colors[out]
            line = axis_of[out].plot(f, y, label=f"{out}" + (f" ({lab})" if lab else ""), **kw)[0]
            colors[out] = line.get_color()
    for a, unit in zip(axes, groups):
        a.set_xscale(xscale)
        if db_ref is not None:
            a.set_ylabel("magnitude (dB)" if unit is None else f"dB re {db_ref:g} {unit}")
        else:
            a.set_ylabel("magnitude" if unit is None else f"|H| ({unit})")
            a.set_yscale("log")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize="x-small", ncol=2)
    axes[-1].set_xlabel("frequency (Hz)")
    if title and n == 1:
        axes[0].set_title(title, fontsize=10)
    elif title:
        fig.suptitle(title, fontsize=10)
    return fig
