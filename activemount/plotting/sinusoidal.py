"""Sinusoidal active input on a mounting system: forces with/without input, actuator amplitude and phase."""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords
from ._common import figure_axes

__all__ = ["plot_sinusoidal_optimum_system"]


@renamed_keywords(axes="ax")
def plot_sinusoidal_optimum_system(result, ax=None, title=None):
    """The sinusoidal optimum on a system, in three panels.

    Transmitted forces (dB re 1 N) passive (dashed) and active (solid),
    actuator amplitude ``X_A`` (mm, stroke-limited points marked) and phase
    ``phi_A`` (deg), against frequency (Hz).

    Parameters
    ----------
    result : SinusoidalInputResult
        From :func:`activemount.optimal_sinusoidal_input`.
    ax : sequence of three matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when ``None``.
    title : str, optional
        Title of the top panel.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 3, 1, sharex=True, figsize=(7.0, 7.5), height_ratios=[2, 1, 1])
    f = result.frequency_hz
    ax = axes[0]
    ax.plot(f, 10 * np.log10(np.maximum(result.cost_passive, 1e-24)), "k--", lw=1.2, label="passive (total)")
    ax.plot(f, 10 * np.log10(np.maximum(result.cost_active, 1e-24)), "k-", lw=1.6, label="with input (total)")
    if len(result.outputs) <= 4:
        for k, name in enumerate(result.outputs):
            line = ax.plot(f, 20 * np.log10(np.maximum(np.abs(result.forces_passive[:, k]), 1e-12)), "--", lw=0.8)[0]
            ax.plot(f, 20 * np.log10(np.maximum(np.abs(result.forces_active[:, k]), 1e-12)), "-",
                    color=line.get_color(), lw=1.0, label=name)
    ax.set_ylabel(f"weighted sum |F_T|^2\n(dB re 1 N^2), T0 = {result.torque_nm:g} N m")
    ax.legend(fontsize="x-small", ncol=2)
    for j, name in enumerate(result.inputs):
        axes[1].plot(f, result.X_A[:, j] * 1e3, label=name)
        lim = result.stroke_limited[:, j]
        if lim.any():
            axes[1].plot(f[lim], result.X_A[lim, j] * 1e3, "o", ms=3, color="C3", label=f"{name} at stroke limit")
        axes[2].plot(f, np.degrees(result.phi_A[:, j]), label=name)
    axes[1].set_ylabel("X_A (mm)")
    axes[1].legend(fontsize="x-small")
    axes[2].set_ylabel("phi_A (deg)")
    axes[2].set_xlabel("frequency (Hz)")
    for a in axes:
        a.grid(True, alpha=0.3)
    if title:
        axes[0].set_title(title, fontsize=10)
    return fig
