"""Dynamic-stiffness plots in the style of [Review] Fig. 2 (the hydraulic-mount review, docs/references.md)."""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords
from ._common import figure_axes

__all__ = ["plot_stiffness"]


@renamed_keywords(axes="ax")
def plot_stiffness(curves, f_hz=None, labels=None, ax=None, xscale="linear", markers=None,
                   title=None, styles=None):
    """Plot ``|K|`` (N/mm) and loss angle (degrees) against frequency (in the style of [Review] Fig. 2).

    Parameters
    ----------
    curves : sequence
        Each item is an element (anything with ``dynamic_stiffness(f_hz)``,
        evaluated on ``f_hz``) or a tuple ``(f_hz, K)`` of frequencies in Hz
        and complex stiffness in N/m.
    f_hz : array_like, optional
        Frequencies (Hz) at which elements are evaluated.
    labels : sequence of str, optional
        One label per curve.
    ax : (Axes, Axes), optional
        Existing axes for magnitude and loss angle.
    xscale : {"linear", "log"}
        Frequency axis scale.
    markers : sequence of bool, optional
        Draw a curve as points (measured data) instead of a line.
    styles : sequence of dict, optional
        Extra matplotlib keyword arguments per curve (colour, line style).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 2, 1, sharex=True, figsize=(6.4, 5.6))
    ax_mag, ax_phi = axes
    n = len(curves)
    labels = list(labels) if labels is not None else [None] * n
    markers = list(markers) if markers is not None else [False] * n
    styles = list(styles) if styles is not None else [{}] * n
    for curve, label, marker, style in zip(curves, labels, markers, styles):
        if isinstance(curve, tuple):
            f, K = np.asarray(curve[0], float), np.asarray(curve[1], complex)
        else:
            if f_hz is None:
                raise ValueError("plot_stiffness: f_hz is required to evaluate elements")
            f = np.asarray(f_hz, float)
            K = np.asarray(curve.dynamic_stiffness(f), complex)
        kw = dict(style)
        if marker:
            kw.setdefault("marker", "o")
            kw.setdefault("linestyle", "none")
            kw.setdefault("markersize", 4)
        line = ax_mag.plot(f, np.abs(K) / 1e3, label=label, **kw)[0]
        kw.setdefault("color", line.get_color())
        ax_phi.plot(f, np.degrees(np.angle(K)), **kw)
    ax_mag.set_ylabel("|K| (N/mm)")
    ax_phi.set_ylabel("loss angle (deg)")
    ax_phi.set_xlabel("frequency (Hz)")
    for ax in axes:
        ax.set_xscale(xscale)
        ax.grid(True, which="both", alpha=0.3)
    if any(labels):
        ax_mag.legend(fontsize="small")
    if title:
        ax_mag.set_title(title)
    return fig
