"""Figures of the system study (:func:`activemount.study.run_study`): transmitted forces and actuator stroke."""

from __future__ import annotations

import numpy as np

from ._common import figure_axes

__all__ = ["plot_passive_forces", "plot_active_forces", "plot_stroke"]


def _db(x, ref=1.0):
    return 20 * np.log10(np.maximum(np.abs(x), 1e-300) / ref)


def _total_force(H):
    """Root-sum-square over outputs (axis 0) of complex force spectra."""
    return np.sqrt(np.sum(np.abs(H) ** 2, axis=0))


def plot_passive_forces(system, f_hz, H_direct, H_ss, torque_nm, ax=None):
    """Transmitted force per mount (root-sum-square of its p, q, r forces), passive, in dB re 1 N.

    Parameters
    ----------
    system : MountingSystem
        The system whose mounts are drawn.
    f_hz : ndarray
        Frequencies (Hz).
    H_direct : ndarray (3 n_mounts, n_freq), complex
        Forces (N) by direct inversion, mount by mount, axes p, q, r, for the torque ``torque_nm``.
    H_ss : ndarray or None
        The same forces from the state-space plant (drawn as points), or ``None``.
    torque_nm : float
        Torque amplitude (N m) the forces are for.
    ax : Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_axes(ax, figsize=(7.0, 4.2))
    f = f_hz
    for i, m in enumerate(system.mounts):
        idx = [3 * i, 3 * i + 1, 3 * i + 2]  # forces are ordered mount by mount, axes p, q, r
        line = ax.semilogx(f, _db(_total_force(H_direct[idx])), label=f"{m.name} (direct)")[0]
        if H_ss is not None:
            ax.semilogx(f[::12], _db(_total_force(H_ss[idx][:, ::12])), "o", ms=3, color=line.get_color(),
                        label=f"{m.name} (state space)")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"|F_T| per mount (dB re 1 N), T = {torque_nm:g} N m")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", ncol=2)
    ax.set_title("Transmitted force per mount (root-sum-square of p, q, r), passive", fontsize=10)
    return fig


#: Line styles of the controllers, so that lines which lie on one another stay visible.
_STYLES = [dict(ls="-", lw=2.4, alpha=0.75), dict(ls="--", lw=1.6), dict(ls=":", lw=2.0),
           dict(ls="-.", lw=1.4), dict(ls=(0, (1, 3)), lw=2.0)]


def _style(k):
    return dict(color=f"C{k % 10}", **_STYLES[k % len(_STYLES)])


def plot_active_forces(f_hz, sinusoidal, designs, evaluations, torque_nm, ax=None, labels=None):
    """Sum of squared transmitted forces: passive, sinusoidal optimum and each controller (dB re 1 N^2).

    Parameters
    ----------
    f_hz : ndarray
        Frequencies (Hz) of ``sinusoidal`` and ``evaluations``.
    sinusoidal : SinusoidalInputResult or None
        The sinusoidal optimum (:func:`activemount.optimal_sinusoidal_input`).
    designs : sequence of DesignResult
    evaluations : sequence of ClosedLoopEvaluation
        One per design, input ``T`` first.
    torque_nm : float
        Torque amplitude (N m).
    ax : Axes, optional
    labels : list of str, optional
        Legend entry of each design (default ``name (objective, method)``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_axes(ax, figsize=(7.0, 4.2))
    fb, sin = f_hz, sinusoidal
    if sin is not None:
        ax.plot(fb, 10 * np.log10(sin.cost_passive), "k-", lw=2, label="passive")
        ax.plot(fb, 10 * np.log10(sin.cost_active), "C3--", lw=1.6, label="sinusoidal optimum")
    for k, (d, ev) in enumerate(zip(designs, evaluations)):
        H = ev.closed_loop[:, 0, :]
        ax.plot(fb, 10 * np.log10(np.sum(np.abs(H) ** 2, axis=0)), **_style(k),
                label=labels[k] if labels else f"{d.name} ({d.objective}, {d.method})")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"sum of |F_T|^2 over all mounts\n(dB re 1 N^2), T = {torque_nm:g} N m")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small")
    ax.set_title("Transmitted force: passive, sinusoidal optimum and controllers", fontsize=10)
    return fig


def plot_stroke(f_hz, sinusoidal, designs, evaluations, ax=None, labels=None):
    """Actuator stroke (mm) of the sinusoidal optimum and of each controller.

    Parameters
    ----------
    f_hz : ndarray
        Frequencies (Hz) of ``sinusoidal`` and ``evaluations``.
    sinusoidal : SinusoidalInputResult or None
        The sinusoidal optimum (:func:`activemount.optimal_sinusoidal_input`);
        its amplitude ``X_A`` (m) is drawn dashed.
    designs : sequence of DesignResult
        The controllers, for their names.
    evaluations : sequence of ClosedLoopEvaluation
        One per design, input ``T`` first; ``actuator`` holds the command
        response to ``T`` (m, at the evaluation's ``input_amplitude``).
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when ``None``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = figure_axes(ax, figsize=(7.0, 3.6))
    fb, sin = f_hz, sinusoidal
    if sin is not None:
        for j, u in enumerate(sin.inputs):
            ax.plot(fb, sin.X_A[j] * 1e3, "C3--", label=f"{u}: sinusoidal optimum")
            cap = sin.limits[j].stroke_m if sin.limits else None
            if cap is not None:
                ax.axhline(cap * 1e3, color="C3", ls=":", lw=1.0, label=f"{u}: stroke limit")
    for k, (d, ev) in enumerate(zip(designs, evaluations)):
        U = ev.actuator[:, 0, :]
        for j, u in enumerate(ev.controls):
            ax.plot(fb, np.abs(U[j]) * 1e3, **_style(k), label=f"{u}: {labels[k] if labels else d.name}")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("actuator stroke (mm)")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small")
    return fig
