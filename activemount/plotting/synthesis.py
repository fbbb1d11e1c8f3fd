"""Plots of controller designs: transmitted force with and without control, actuator effort."""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords
from ._common import figure_axes

__all__ = ["plot_evaluation"]


def _db(x):
    return 20 * np.log10(np.maximum(np.abs(x), np.finfo(float).tiny))


@renamed_keywords(axes="ax")
def plot_evaluation(ev, outputs=None, inputs=None, title=None, ax=None):
    """Forces with and without control, the amplification over the wide band, and the stroke against its limit.

    Parameters
    ----------
    ev : ClosedLoopEvaluation
        From :meth:`activemount.synthesis.DesignResult.evaluate`.
    outputs : list of str, optional
        Outputs to draw (default all).
    inputs : list of str, optional
        Exogenous inputs whose responses are drawn (default all).
    title : str, optional
    ax : (Axes, Axes, Axes), optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    outs = list(outputs) if outputs is not None else ev.outputs
    ins = list(inputs) if inputs is not None else ev.inputs
    fig, axes = figure_axes(ax, 3, 1, figsize=(7.0, 8.6))
    ax, ax_a, ax_u = axes
    f = ev.f_hz
    colors = [f"C{k}" for k in range(10)]
    k = 0
    for o in outs:
        io = ev.outputs.index(o)
        for i in ins:
            ii = ev.inputs.index(i)
            c = colors[k % 10]
            lbl = f"{o} / {i}" if len(ins) > 1 else o
            ax.plot(f, _db(ev.open_loop[io, ii]), color=c, linestyle="--", label=f"{lbl} passive")
            ax.plot(f, _db(ev.closed_loop[io, ii]), color=c, label=f"{lbl} controlled")
            k += 1
    lines = []
    for b in ev.bands_hz:
        for a in (ax, ax_a, ax_u):
            a.axvspan(b[0], b[1], color="0.9", zorder=0)
        text = f"{b[0]:g}-{b[1]:g} Hz: {ev.band_reduction_db[b]:.2f} dB less force"
        bd = ev.bounds.get(b)
        if bd:
            text += f" (bound at own stroke {bd['own_stroke_db']:.2f} dB"
            if bd.get("limit_db") is not None:
                text += f", at the stroke limit {bd['limit_db']:.2f} dB"
            text += ")"
        lines.append(text)
    # the band figures as a caption above the panel, so the legend (lower left) cannot hide them
    ax.set_title("\n".join(lines), fontsize="small", loc="left")
    scaled = {k: v for k, v in ev.input_amplitude.items() if v != 1.0}
    amp = (", " + ", ".join(f"{k} = {v:g} {'N m' if k == 'T' else 'units'}" for k, v in scaled.items())
           if scaled else " per input unit")
    ax.set_ylabel(f"force (dB re 1 N){amp}", fontsize="small")
    ax.legend(fontsize="x-small", ncol=2, loc="lower left")
    ax_a.semilogx(ev.amplification_f_hz, ev.amplification_db, "k", lw=1.0)
    ax_a.axhline(0.0, color="0.5", lw=0.8)
    ax_a.axhline(3.0, color="C3", ls=":", lw=1.0, label="+3 dB")
    ax_a.plot([ev.worst_amplification_hz], [ev.worst_amplification_db], "C3o",
              label=f"worst {ev.worst_amplification_db:+.2f} dB at {ev.worst_amplification_hz:.4g} Hz")
    ax_a.set_ylabel("controlled / passive\n(dB, sum of |F|^2)", fontsize="small")
    ax_a.legend(fontsize="x-small")
    chk = ev.actuator_check
    if chk is not None:
        for j, lim in enumerate(chk.limits):
            ax_u.semilogx(chk.f_hz, chk.stroke_m[j] * 1e3, color=colors[j % 10], label=f"{lim.input}: stroke |x_A|")
            if lim.stroke_limit_m is not None:
                ax_u.axhline(lim.stroke_limit_m * 1e3, color=colors[j % 10], ls=":", label=f"{lim.input}: stroke limit")
        ax_u.set_ylabel("stroke (mm)", fontsize="small")
        if ev.violations:
            ax_u.set_title("; ".join(ev.violations)[:160], fontsize="x-small", color="C3")
    else:
        for j, a in enumerate(ev.controls):
            for i in ins:
                ii = ev.inputs.index(i)
                ax_u.plot(f, np.abs(ev.actuator[j, ii]), color=colors[j % 10],
                          label=f"{a} / {i}" if len(ins) > 1 else a)
        ax_u.set_ylabel("actuator command (its unit)", fontsize="small")
    ax_u.set_xlabel("frequency (Hz)")
    ax_u.legend(fontsize="x-small")
    lo = min(float(np.min(f)), float(np.min(ev.amplification_f_hz)))
    hi = max(float(np.max(f)), float(np.max(ev.amplification_f_hz)))
    for a in axes:
        a.set_xscale("log")
        a.set_xlim(lo, hi)  # one frequency axis for the three panels
        a.grid(True, which="both", alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig
