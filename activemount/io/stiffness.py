"""Measured dynamic stiffness ``K(f, X)`` in the vendor-data CSV format.

One file holds one mount at one or more excitation amplitudes, one row a
point, with the header (columns in any order)::

    frequency_hz,amplitude_mm,stiffness_n_per_mm,loss_angle_deg

``stiffness_n_per_mm`` is ``|K|`` in N/mm and ``loss_angle_deg`` is
``atan2(Im K, Re K)`` in degrees, the way mount suppliers tabulate them.
Lines starting with ``#`` are comments; blank lines are skipped.

Every problem with a file raises :class:`~activemount.errors.DataFileError`
naming the file, the line and the column.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..mounts.stiffness_data import MIN_POINTS_PER_AMPLITUDE, StiffnessData
from ..validation import PLAUSIBLE_RANGES, check
from .files import MAX_CSV_ROWS, as_path, read_csv

__all__ = ["COLUMNS", "read_stiffness_data", "write_stiffness_data"]

#: Column names of the CSV format, in the order the writer uses.
COLUMNS = ("frequency_hz", "amplitude_mm", "stiffness_n_per_mm", "loss_angle_deg")


def read_stiffness_data(path, min_points=MIN_POINTS_PER_AMPLITUDE, max_rows=MAX_CSV_ROWS):
    """Read measured ``K(f, X)`` from a CSV file.

    Parameters
    ----------
    path : str or Path
        CSV file with the header ``frequency_hz,amplitude_mm,stiffness_n_per_mm,loss_angle_deg``
        (any column order).
    min_points : int
        Fewest frequencies required at each amplitude (default
        :data:`~activemount.mounts.stiffness_data.MIN_POINTS_PER_AMPLITUDE`,
        the parameter count of the smallest quasi-linear model).
    max_rows : int
        Most data rows read.

    Returns
    -------
    StiffnessData

    Raises
    ------
    DataFileError
        Naming the file, the line and the column: missing or unknown column,
        a cell that is not a finite number, a negative frequency, a
        non-positive amplitude or stiffness, a stiffness outside the plausible
        range (``measured_stiffness`` of
        :data:`activemount.validation.PLAUSIBLE_RANGES`), a loss angle outside
        (-180, 180] degrees, a frequency repeated at one amplitude, an
        amplitude with fewer than ``min_points`` frequencies.
    """
    path = as_path(path, "read_stiffness_data", "stiffness data file")
    min_points = check("min_points", min_points, shape=(), integer=True, lower=1)
    table = read_csv(path, COLUMNS, max_rows=max_rows, what="stiffness data file")
    f, X = table["frequency_hz"], table["amplitude_mm"]
    table.check("frequency_hz", f >= 0, "must be non-negative")
    fr, xr = PLAUSIBLE_RANGES["frequency"], PLAUSIBLE_RANGES["displacement"]
    table.check("frequency_hz", f <= fr.upper, f"must be at most {fr.upper:g} Hz ({fr.reason})")
    table.check("amplitude_mm", X > 0, "must be positive")
    table.check("amplitude_mm", X <= xr.upper * 1e3, f"must be at most {xr.upper * 1e3:g} mm ({xr.reason})")
    k = table["stiffness_n_per_mm"]
    table.check("stiffness_n_per_mm", k > 0, "must be positive")
    # In the file's unit (N/mm), at the row: the range StiffnessData checks again in N/m without a line.
    rng = PLAUSIBLE_RANGES["measured_stiffness"]
    table.check("stiffness_n_per_mm", (k >= rng.lower * 1e-3) & (k <= rng.upper * 1e-3),
                f"must lie within [{rng.lower * 1e-3:g}, {rng.upper * 1e-3:g}] N/mm ({rng.reason})")
    phi = table["loss_angle_deg"]
    table.check("loss_angle_deg", (phi > -180.0) & (phi <= 180.0), "must lie in (-180, 180] degrees")
    seen = {}
    for i, key in enumerate(zip(X.tolist(), f.tolist())):
        if key in seen:
            table.fail(i, "frequency_hz", f"frequency {key[1]:g} Hz at amplitude {key[0]:g} mm repeats line "
                                          f"{table.lines[seen[key]]}")
        seen[key] = i
    for a in np.unique(X):
        rows = np.flatnonzero(X == a)
        if rows.size < min_points:
            table.fail(rows[-1], "amplitude_mm", f"amplitude {a:g} mm has {rows.size} frequencies, fewer than "
                                                 f"the {min_points} parameters of the smallest quasi-linear model")
    K = table["stiffness_n_per_mm"] * 1e3 * np.exp(1j * np.radians(phi))
    return StiffnessData(f, X, K, source=str(path))


def write_stiffness_data(path, data, comment=None):
    """Write :class:`StiffnessData` as CSV (``|K|`` in N/mm, loss angle in degrees).

    ``comment`` (text, possibly several lines) is written first as ``#`` lines.
    Values carry 10 significant digits, so a read-back reproduces them to 1e-10.

    Parameters
    ----------
    path : str or Path
        The file to write (overwritten).
    data : StiffnessData
        The spectra; one row per (frequency, amplitude) point.
    comment : str, optional
        Provenance text written as ``#`` lines before the header.

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    lines = []
    if comment:
        lines += [f"# {c}".rstrip() for c in str(comment).splitlines()]
    lines.append(",".join(COLUMNS))
    for f, X, m, phi in zip(data.frequency_hz, data.amplitude_mm, data.stiffness_n_per_mm, data.loss_angle_deg):
        lines.append(f"{f:.10g},{X:.10g},{m:.10g},{phi:.10g}")
    path.write_text("\n".join(lines) + "\n")
    return path
