"""Figure creation shared by the plotting modules."""

from __future__ import annotations

__all__ = ["new_figure", "figure_axes", "save_figure"]


def _plt():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg",) and not _has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _has_display():
    import os

    return bool(os.environ.get("DISPLAY")) or "ipykernel" in __import__("sys").modules


def new_figure(nrows=1, ncols=1, **kwargs):
    """Create a figure and axes (Agg backend when there is no display).

    Parameters
    ----------
    nrows, ncols : int
        Grid of axes.
    **kwargs
        Passed to :func:`matplotlib.pyplot.subplots` (``constrained_layout``
        defaults to True).

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : matplotlib.axes.Axes or ndarray of Axes
        As :func:`matplotlib.pyplot.subplots` returns them.
    """
    plt = _plt()
    kwargs.setdefault("constrained_layout", True)
    return plt.subplots(nrows, ncols, **kwargs)


def figure_axes(axes, nrows=1, ncols=1, **kwargs):
    """``(fig, axes)``: the given axes and their figure, or a new figure (:func:`new_figure`) when ``None``."""
    if axes is None:
        return new_figure(nrows, ncols, **kwargs)
    first = axes[0] if hasattr(axes, "__len__") else axes  # a sequence/array of axes, or one Axes
    return first.figure, axes


def save_figure(fig, path, dpi=130):
    """Save a figure as PNG and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or Path
        File to write; the format follows its suffix (PNG for ``.png``).
    dpi : float
        Resolution, dots per inch.

    Returns
    -------
    str or Path
        ``path``, as given.
    """
    fig.savefig(path, dpi=dpi)
    _plt().close(fig)
    return path
