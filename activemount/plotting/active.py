"""Active-mount plots: cross-point stiffnesses ([Review] Figs. 8-9).

The sinusoidal optimum is drawn by :mod:`activemount.plotting.sinusoidal`.  ``[Review]`` is the
hydraulic-mount review (docs/references.md); the models are in docs/theory.md#active-mounts.
"""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords, warn_renamed
from ._common import figure_axes

__all__ = ["plot_cross_point", "plot_sinusoidal_optimum"]


@renamed_keywords(axes="ax")
def plot_cross_point(mounts, f_hz, labels=None, ax=None, xscale="log", command=False, title=None):
    """Plot ``|K_TP|``, ``|K_TA|`` (N/mm) and their phases (degrees) against frequency.

    Parameters
    ----------
    mounts : sequence of ActiveElement
        Mounts to plot; ``K_TP`` solid, ``K_TA`` dashed, one colour per mount.
    f_hz : array_like
        Frequencies in Hz.
    labels : sequence of str, optional
        One label per mount.
    ax : (Axes, Axes), optional
        Existing axes for magnitude and phase.
    xscale : {"log", "linear"}
        Frequency axis scale.
    command : bool
        Also plot ``K_TU`` (from the command, actuator dynamics included), dotted.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 2, 1, sharex=True, figsize=(6.4, 5.6))
    ax_mag, ax_phi = axes
    f = np.asarray(f_hz, float)
    labels = list(labels) if labels is not None else [type(m).__name__ for m in mounts]
    for mount, label in zip(mounts, labels):
        curves = [("K_TP", mount.K_TP(f), "-"), ("K_TA", mount.K_TA(f), "--")]
        if command:
            curves.append(("K_TU", mount.K_TU(f), ":"))
        color = None
        for what, K, ls in curves:
            line = ax_mag.plot(f, np.abs(K) / 1e3, ls, color=color, label=f"{label}: {what}")[0]
            color = line.get_color()
            ax_phi.plot(f, np.degrees(np.angle(K)), ls, color=color)
    ax_mag.set_yscale("log")
    ax_mag.set_ylabel("|K| (N/mm)")
    ax_phi.set_ylabel("phase (deg)")
    ax_phi.set_xlabel("frequency (Hz)")
    for ax in axes:
        ax.set_xscale(xscale)
        ax.grid(True, which="both", alpha=0.3)
    ax_mag.legend(fontsize="small")
    if title:
        ax_mag.set_title(title)
    return fig


def plot_sinusoidal_optimum(result, ax=None, title=None, label=None, xscale="linear"):
    """Deprecated name of :func:`activemount.plotting.sinusoidal.plot_sinusoidal_input` (SDOF and 6-DOF alike).

    Parameters
    ----------
    result, ax, title, label, xscale
        As :func:`~activemount.plotting.sinusoidal.plot_sinusoidal_input`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .sinusoidal import plot_sinusoidal_input

    warn_renamed("plot_sinusoidal_optimum", "plot_sinusoidal_input", "activemount.plotting", "function")
    return plot_sinusoidal_input(result, ax=ax, title=title, label=label, xscale=xscale)
