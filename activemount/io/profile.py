"""Displacement profiles from CSV files, and the shipped synthetic realistic profile.

A profile file has the columns ``time_s,displacement_mm`` (others are
ignored); lines starting with ``#`` are comments.  Time must increase strictly
from a non-negative start.  Problems raise
:class:`~activemount.errors.DataFileError` naming the file, the line and the
column.
"""

from __future__ import annotations

import numpy as np

from ..errors import DataFileError, ParameterError
from ..mounts.excitation import ProfileExcitation
from .files import as_path, read_csv
from .shipped import shipped_dir, shipped_file

__all__ = ["MAX_PROFILE_ROWS", "PROFILE_COLUMNS", "REALISTIC_PROFILE_PATH", "read_profile", "realistic_profile"]

#: Columns a profile file must have.
PROFILE_COLUMNS = ("time_s", "displacement_mm")
#: Most samples read from a profile file.
MAX_PROFILE_ROWS = 1_000_000
#: The shipped synthetic realistic profile read by :func:`realistic_profile`
#: (written by ``data/scripts/make_realistic_profile.py``).
REALISTIC_PROFILE_PATH = shipped_dir("data") / "realistic_profile.csv"


def read_profile(path, name=None, max_rows=MAX_PROFILE_ROWS):
    """Read a displacement profile from a CSV file with columns ``time_s,displacement_mm``.

    Parameters
    ----------
    path : str or Path
    name : str, optional
        Label of the excitation (default: the file stem).
    max_rows : int
        Most samples read.

    Returns
    -------
    ProfileExcitation
        Displacement converted to m.
    """
    path = as_path(path, "read_profile", "profile file")
    table = read_csv(path, PROFILE_COLUMNS, allow_extra=True, min_rows=4, max_rows=max_rows,
                     what="profile file")
    t = table["time_s"]
    table.check("time_s", t >= 0, "must be non-negative")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = back[0] + 1
        table.fail(i, "time_s", f"{t[i]:g} is not greater than the previous time {t[i - 1]:g} "
                                "(time must increase strictly)")
    try:
        return ProfileExcitation(t, table["displacement_mm"] * 1e-3, name=name or path.stem)
    except ParameterError as exc:
        raise DataFileError(f"{path}: {exc}") from None


def realistic_profile():
    """The shipped *synthetic* realistic profile (10 s).

    Not a measurement: ``data/scripts/make_realistic_profile.py`` synthesises
    it with a fixed random seed (see that script for its ingredients), to
    resemble the measured realistic road profile of the hydraulic-mount review
    ([Review] Fig. 5(a); ``docs/theory.md#table-1``, section 7.4).

    Returns
    -------
    ProfileExcitation
        Displacement in m (package sign: positive compresses the upper
        chamber), sampled at 1 kHz, named ``"realistic profile (synthetic)"``.
    """
    return read_profile(shipped_file("data", "realistic_profile.csv"), name="realistic profile (synthetic)")
