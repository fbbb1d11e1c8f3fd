"""Plots of a quasi-linear estimation: measured against fitted ``K(f, X)`` (in the style of [Review] Fig. 2).

``[Review]`` is the hydraulic-mount review (docs/references.md); the estimation is that of
He and Singh (2005), docs/theory.md#quasi-linear.
"""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords
from ._common import figure_axes

__all__ = ["plot_estimation", "plot_estimated_parameters", "plot_rational_fit"]


@renamed_keywords(axes="ax")
def plot_estimation(fit, f_hz=None, ax=None, xscale=None, title=None):
    """Measured spectra as points and the fitted model as lines, one colour per amplitude.

    Parameters
    ----------
    fit : QuasiLinearFit
        Result of :func:`activemount.mounts.estimate_quasilinear` (``mount.fit``).
    f_hz : array_like, optional
        Frequencies (Hz) of the fitted lines; default 400 points over the data.
    ax : (Axes, Axes), optional
        Axes for ``|K|`` (N/mm) and loss angle (degrees).
    xscale : {"linear", "log"}, optional
        Default: log when the data span more than a decade.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 2, 1, sharex=True, figsize=(6.8, 6.0))
    ax_mag, ax_phi = axes
    f_data = fit.data.frequency_hz
    f_lo, f_hi = float(f_data.min()), float(f_data.max())
    if xscale is None:
        xscale = "log" if f_lo > 0 and f_hi / f_lo > 10 else "linear"
    if f_hz is None:
        f_hz = np.geomspace(max(f_lo, 1e-3), f_hi, 400) if xscale == "log" else np.linspace(f_lo, f_hi, 400)
    colours = [f"C{i % 10}" for i in range(len(fit.amplitudes_mm))]
    for a, c in zip(fit.amplitudes_mm, colours):
        f, K = fit.data.at(a)
        ax_mag.plot(f, np.abs(K) / 1e3, "o", color=c, markersize=3.5, label=f"X = {a:g} mm measured")
        ax_phi.plot(f, np.degrees(np.angle(K)), "o", color=c, markersize=3.5)
        Km = fit.model.dynamic_stiffness(f_hz, a)
        ax_mag.plot(f_hz, np.abs(Km) / 1e3, "-", color=c, linewidth=1.4, label=f"X = {a:g} mm fitted")
        ax_phi.plot(f_hz, np.degrees(np.angle(Km)), "-", color=c, linewidth=1.4)
    ax_mag.set_ylabel("|K| (N/mm)")
    ax_phi.set_ylabel("loss angle (deg)")
    ax_phi.set_xlabel("frequency (Hz)")
    for ax in axes:
        ax.set_xscale(xscale)
        ax.grid(True, which="both", alpha=0.3)
    ax_mag.legend(fontsize="x-small", ncol=2)
    ax_mag.set_title(title or f"quasi-linear fit, regime '{fit.regime}': points measured, lines fitted")
    return fig


@renamed_keywords(axes="ax")
def plot_estimated_parameters(fit, ax=None, title=None):
    """Estimated parameters against amplitude, normalised by their value at the smallest amplitude.

    Error bars are one relative standard deviation; poorly identified
    parameters are drawn hollow and dashed.

    Parameters
    ----------
    fit : QuasiLinearFit
        Result of :func:`~activemount.mounts.quasilinear.estimate_quasilinear`:
        parameters per amplitude (``fit.parameters``), their relative standard
        deviations and the amplitudes in mm.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when ``None``.
    title : str, optional
        Axes title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_axes(ax, 1, 1, figsize=(6.4, 4.2))
    X = fit.amplitudes_mm
    for i, (name, vals) in enumerate(fit.parameters.items()):
        rel = np.asarray(fit.relative_std[name])
        bad = np.any(fit.poorly_identified[name])
        y = vals / vals[0]
        ax.errorbar(X * (1 + 0.01 * (i - 3)), y, yerr=np.minimum(rel, 1.0) * y, marker="o",
                    linestyle="--" if bad else "-", mfc="none" if bad else None, capsize=3,
                    label=f"{name}{' (poorly identified)' if bad else ''}", color=f"C{i}")
    ax.set_xscale("log" if X.size > 1 and X[-1] / X[0] > 5 else "linear")
    ax.set_xlabel("excitation amplitude X (mm)")
    ax.set_ylabel("parameter / value at smallest X")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", ncol=2)
    ax.set_title(title or "estimated parameters against amplitude (error bars: 1 std)")
    return fig


def plot_rational_fit(fit, f_hz=None, ax=None, title=None):
    """A rational fit: measured ``|K|`` and loss angle as points, the fitted element as lines, and the error.

    Parameters
    ----------
    fit : RationalFit
        The report of :func:`activemount.mounts.rational.fit_rational` (``element.fit``).
    f_hz : array_like, optional
        Frequencies (Hz) of the fitted lines; default a decade beyond the data on each side.
    ax : (Axes, Axes, Axes), optional
        Axes for ``|K|`` (N/mm), loss angle (degrees) and the error per frequency.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 3, 1, sharex=True, figsize=(6.8, 7.6))
    ax_mag, ax_phi, ax_err = axes
    f = fit.f_hz
    fpos = f[f > 0]
    lo, hi = float(fpos.min()), float(f.max())
    if f_hz is None:
        f_hz = np.geomspace(lo / 10, hi * 10, 600)
    f_hz = np.asarray(f_hz, float)
    K_c = fit.stiffness(f_hz)
    ax_mag.plot(f, np.abs(fit.K_data) / 1e3, "o", markersize=3.5, color="C0", label="measured")
    ax_mag.plot(f_hz, np.abs(K_c) / 1e3, "-", color="C1", label=f"rational, order {fit.order}")
    ax_phi.plot(f, np.degrees(np.angle(fit.K_data)), "o", markersize=3.5, color="C0")
    ax_phi.plot(f_hz, np.degrees(np.angle(K_c)), "-", color="C1")
    ax_err.plot(f, 100 * fit.magnitude_error, "o-", markersize=3, color="C2", label="|K| error (%)")
    ax_err.plot(f, fit.loss_angle_error_deg, "s-", markersize=3, color="C3", label="loss angle error (deg)")
    ax_mag.set_ylabel("|K| (N/mm)")
    ax_phi.set_ylabel("loss angle (deg)")
    ax_err.set_ylabel("error")
    ax_err.set_xlabel("frequency (Hz)")
    for a in axes:
        a.set_xscale("log")
        a.grid(True, which="both", alpha=0.3)
    ax_mag.legend(fontsize="x-small")
    ax_err.legend(fontsize="x-small")
    ax_mag.set_title(title or f"rational fit: rms error {100 * fit.rms_error:.3g} %")
    return fig
