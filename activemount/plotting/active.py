"""Active-mount plots: cross-point stiffnesses ([Review] Figs. 8-9) and the SDOF optimum ([Review] Fig. 7).

``[Review]`` is the hydraulic-mount review (docs/references.md); the models are in
docs/theory.md#active-mounts and docs/theory.md#sdof.
"""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords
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


@renamed_keywords(axes="ax")
def plot_sinusoidal_optimum(result, ax=None, title=None, label=None, xscale="linear"):
    """Plot an SDOF sinusoidal optimum: ``|F_T|`` with/without input, ``X_A`` (mm), ``phi_A`` (deg).

    Parameters
    ----------
    result : activemount.sdof.SinusoidalOptimum
    ax : (Axes, Axes, Axes), optional
    title, label : str, optional
    xscale : {"linear", "log"}

    Notes
    -----
    The force axis stops three decades below the smallest passive force: where
    the input cancels ``F_T`` (round-off level) the curve leaves the axes.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 3, 1, sharex=True, figsize=(6.4, 7.2))
    ax_f, ax_x, ax_p = axes
    f = result.f_hz
    suffix = f" ({label})" if label else ""
    ax_f.plot(f, np.abs(result.F_T_passive), "k-", label="passive (u = 0)" + suffix)
    ax_f.plot(f, np.abs(result.F_T), "-", label="optimal input" + suffix)
    ax_f.set_yscale("log")
    passive = np.abs(result.F_T_passive)
    ax_f.set_ylim(1e-3 * passive.min(), 2 * passive.max())
    ax_f.set_ylabel("|F_T| (N)")
    ax_f.legend(fontsize="small")
    line = ax_x.plot(f, result.X_A * 1e3, label=label)[0]
    if result.stroke_limit_m is not None:
        ax_x.axhline(result.stroke_limit_m * 1e3, color=line.get_color(), ls=":", label="stroke limit")
        ax_x.legend(fontsize="small")
    ax_x.set_ylabel("X_A (mm)")
    ax_x.set_yscale("log")
    ax_p.plot(f, np.degrees(result.phi_A))
    ax_p.set_ylabel("phi_A (deg)")
    ax_p.set_xlabel("frequency (Hz)")
    ax_p.set_yticks(np.arange(-180, 181, 90))
    for ax in axes:
        ax.set_xscale(xscale)
        ax.grid(True, which="both", alpha=0.3)
    if title:
        ax_f.set_title(title)
    elif result.excitation == "force":
        ax_f.set_title(f"force excitation F0 = {result.amplitude:g} N")
    else:
        ax_f.set_title(f"base excitation X_b0 = {result.amplitude * 1e3:g} mm")
    return fig
