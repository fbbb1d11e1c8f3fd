"""Parametric eigensolution plots: natural frequencies (coloured by dominant DOF) and decoupling."""

from __future__ import annotations

from ..deprecation import renamed_keywords
from ._common import figure_axes

__all__ = ["plot_parametric_modes"]

_DOF_COLORS = {"x": "C0", "y": "C1", "z": "C2", "rx": "C3", "ry": "C4", "rz": "C5"}


@renamed_keywords(axes="ax")
def plot_parametric_modes(result, ax=None):
    """Natural frequencies and roll decoupling against one parameter.

    Two panels: natural frequencies against the parameter, each point coloured
    by its mode's dominant DOF and sized by its KED decoupling index; the roll
    mode's share of kinetic energy about the TRA.

    Parameters
    ----------
    result : ParametricModes
        From :func:`~activemount.system.parametric.vary_mount`.
    ax : sequence of two matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when ``None``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = figure_axes(ax, 2, 1, sharex=True, figsize=(6.4, 6.0), height_ratios=[2, 1])
    v = result.values
    for r in range(result.natural_frequency_hz.shape[1]):
        axes[0].plot(v, result.natural_frequency_hz[:, r], color="0.8", lw=0.8, zorder=1)
    seen = set()
    for i, val in enumerate(v):
        for r, dof in enumerate(result.dominant_dof[i]):
            lab = dof if dof not in seen else None
            seen.add(dof)
            axes[0].scatter(val, result.natural_frequency_hz[i, r], s=8 + 0.4 * result.decoupling_index[i, r],
                            color=_DOF_COLORS.get(dof, "k"), label=lab, zorder=2)
    axes[0].set_ylabel("natural frequency (Hz)")
    axes[0].legend(title="dominant DOF", fontsize="x-small", ncol=3)
    axes[1].plot(v, result.roll_tra_share, "k.-")
    axes[1].set_ylabel("roll mode: KE about TRA (%)")
    axes[1].set_xlabel(f"{result.mount}: {result.parameter}")
    axes[1].set_ylim(0, 105)
    for a in axes:
        a.grid(True, alpha=0.3)
    return fig
