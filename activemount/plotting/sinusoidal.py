"""Sinusoidal active input (SDOF and 6-DOF alike) and actuator checks: forces, stroke against its limit, phase."""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords, warn_renamed
from ._common import figure_axes

__all__ = ["plot_sinusoidal_input", "plot_actuator_check", "plot_sinusoidal_optimum_system"]


def _db(x, floor):
    return 20 * np.log10(np.maximum(np.abs(x), floor))


@renamed_keywords(axes="ax")
def plot_sinusoidal_input(result, ax=None, title=None, label=None, xscale="linear"):
    """Three panels: forces (dB re 1 N) without (dashed) and with (solid) the input, ``X_A`` (mm), ``phi_A`` (deg).

    Parameters
    ----------
    result : activemount.active.sinusoidal.SinusoidalInputResult
        Of the 6-DOF system or the single-DOF system.
    ax : (Axes, Axes, Axes), optional
    title, label : str, optional
        Figure title; a label appended to the legend entries.
    xscale : {"linear", "log"}

    Notes
    -----
    With several outputs the weighted sum of ``|F|^2`` is drawn in black and up
    to four outputs in colour.  The force axis stops 60 dB below the largest
    passive force: where the input cancels a force (round-off level) the curve
    leaves the axes.  Frequencies where a limit binds are marked on the stroke
    panel; the stroke limit is a dotted line.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 3, 1, sharex=True, figsize=(7.0, 7.5), height_ratios=[2, 1, 1])
    ax_f, ax_x, ax_p = axes
    f = result.f_hz
    suffix = f" ({label})" if label else ""
    passive_peak = float(np.max(np.abs(result.forces_passive)))
    floor = max(passive_peak, 1e-30) * 1e-3
    if len(result.outputs) > 1:
        ax_f.plot(f, 10 * np.log10(np.maximum(result.cost_passive, floor**2)), "k--", lw=1.2,
                  label="passive (weighted sum)" + suffix)
        ax_f.plot(f, 10 * np.log10(np.maximum(result.cost_active, floor**2)), "k-", lw=1.6,
                  label="with input (weighted sum)" + suffix)
    if len(result.outputs) <= 4:
        for k, name in enumerate(result.outputs):
            line = ax_f.plot(f, _db(result.forces_passive[k], floor), "--", lw=0.9)[0]
            ax_f.plot(f, _db(result.forces_active[k], floor), "-", color=line.get_color(), lw=1.1,
                      label=f"{name}: passive (dashed), with input" + suffix)
    n_out = len(result.outputs)
    top = 20 * np.log10(max(passive_peak, 1e-30)) + (10 * np.log10(n_out) if n_out > 1 else 0)
    ax_f.set_ylim(top - 60, top + 6)
    amp = np.asarray(result.amplitude, dtype=float)
    amp_text = f"{float(amp):g}" if amp.ndim == 0 else f"{amp.min():g}-{amp.max():g}"
    unit = "|F| (dB re 1 N); sum: dB re 1 N^2" if n_out > 1 else "|F| (dB re 1 N)"
    ax_f.set_ylabel(f"{unit}\n{result.excitation} = {amp_text} {result.excitation_unit}")
    ax_f.legend(fontsize="x-small", ncol=1)
    for j, name in enumerate(result.inputs):
        line = ax_x.plot(f, result.X_A[j] * 1e3, label=f"{name}{suffix}")[0]
        lim = result.limited[j]
        if lim.any():
            kinds = sorted({k for a in result.active_limit[j] if a for k in a.split("+")})
            ax_x.plot(f[lim], result.X_A[j, lim] * 1e3, "o", ms=3, color="C3",
                      label=f"{name}: {', '.join(kinds)} limit binds")
        cap = None if result.limits is None else result.limits[j].stroke_limit_m
        if cap is None and result.check is not None:
            cap = result.check.limits[j].stroke_limit_m
        if cap is not None:
            ax_x.axhline(cap * 1e3, color=line.get_color(), ls=":", lw=1.0, label=f"{name}: stroke limit")
        ax_p.plot(f, np.degrees(result.phi_A[j]), color=line.get_color(), label=name)
    ax_x.set_ylabel("X_A (mm)")
    if np.all(result.X_A > 0):
        ax_x.set_yscale("log")
    ax_x.legend(fontsize="x-small")
    ax_p.set_ylabel("phi_A (deg)")
    ax_p.set_yticks(np.arange(-180, 181, 90))
    ax_p.set_xlabel("frequency (Hz)")
    for a in axes:
        a.set_xscale(xscale)
        a.grid(True, which="both", alpha=0.3)
    if title:
        ax_f.set_title(title, fontsize=10)
    return fig


@renamed_keywords(axes="ax")
def plot_actuator_check(check, ax=None, title=None):
    """Three panels: stroke (mm), lowest absolute fluid pressure (kPa) and actuator force (N) against their limits.

    Parameters
    ----------
    check : activemount.active.limits.ActuatorCheck
    ax : (Axes, Axes, Axes), optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 3, 1, sharex=True, figsize=(7.0, 7.0))
    f = check.f_hz
    pmin = check.min_absolute_pressure_pa
    for j, lim in enumerate(check.limits):
        line = axes[0].plot(f, check.stroke_m[j] * 1e3, label=lim.input)[0]
        c = line.get_color()
        if lim.stroke_limit_m is not None:
            axes[0].axhline(lim.stroke_limit_m * 1e3, color=c, ls=":", label=f"{lim.input}: stroke limit")
        if lim.static_pressure_pa is not None:
            axes[1].plot(f, pmin[j] / 1e3, color=c, label=f"{lim.input}: {lim.pressure_name}")
        axes[2].plot(f, check.force_n[j], color=c, label=lim.input)
        if lim.force_limit_n is not None:
            axes[2].axhline(lim.force_limit_n, color=c, ls=":", label=f"{lim.input}: peak force")
    pv = [lim.min_pressure_limit_pa for lim in check.limits if lim.min_pressure_limit_pa is not None]
    if pv:
        axes[1].axhline(min(pv) / 1e3, color="C3", ls="--", label="vapour pressure (cavitation below)")
    axes[0].set_ylabel("stroke |x_A| (mm)")
    axes[1].set_ylabel("lowest absolute\npressure (kPa)")
    axes[2].set_ylabel("actuator force (N)")
    axes[2].set_xlabel("frequency (Hz)")
    for a in axes:
        a.grid(True, alpha=0.3)
        a.legend(fontsize="x-small")
    if title:
        axes[0].set_title(title, fontsize=10)
    return fig


def plot_sinusoidal_optimum_system(result, ax=None, title=None):
    """Deprecated name of :func:`plot_sinusoidal_input`.

    Parameters
    ----------
    result, ax, title
        As :func:`plot_sinusoidal_input`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    warn_renamed("plot_sinusoidal_optimum_system", "plot_sinusoidal_input", "activemount.plotting", "function")
    return plot_sinusoidal_input(result, ax=ax, title=title)
