"""One checker for parameters and shapes.

:func:`check` is the single entry point used at every boundary of the package
(parameter dataclasses, system files, data files, synthesis problems).  Its
messages always name the parameter, show its value and state the rule, e.g.::

    HydraulicMount: parameter 'k_r' = -320000.0 violates the rule: must be positive

Tolerances are relative (symmetry is judged against the matrix norm), because
stiffness of order 1e5 N/m and compliance of order 1e-11 m^5/N meet in one model.
"""

from __future__ import annotations

import numpy as np

from .errors import ParameterError, ShapeError

__all__ = ["check", "check_choice", "format_value"]

#: Relative tolerance for symmetry checks, ``|A - A^T| <= SYMMETRY_RTOL * |A|``.
SYMMETRY_RTOL = 1e-9


def format_value(value, max_items=6):
    """Short printable form of a value for an error message.

    Parameters
    ----------
    value : object
        Scalar, sequence or array to show.
    max_items : int
        Elements of an array or sequence shown before ``...``.

    Returns
    -------
    str
        A float with 6 significant digits; an array or sequence as its first
        ``max_items`` elements and its shape; anything else as its ``repr``
        cut to 80 characters.
    """
    if isinstance(value, np.ndarray) or isinstance(value, (list, tuple)):
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            return repr(value)[:80]
        flat = arr.ravel()
        items = ", ".join(f"{v:.6g}" for v in flat[:max_items])
        more = ", ..." if flat.size > max_items else ""
        return f"[{items}{more}] (shape {arr.shape})"
    if isinstance(value, float):
        return f"{value:.6g}"
    return repr(value)[:80]


def _fail(name, value, rule, where, exc=ParameterError, what="parameter", error=None):
    prefix = f"{where}: " if where else ""
    msg = f"{prefix}{what} '{name}' = {format_value(value)} violates the rule: {rule}"
    if error is not None and not issubclass(exc, error):
        exc = error
    raise exc(msg)


def check(
    name,
    value,
    *,
    where=None,
    shape=None,
    positive=False,
    nonnegative=False,
    finite=True,
    symmetric=False,
    positive_definite=False,
    increasing=False,
    integer=False,
    allow_none=False,
    lower=None,
    upper=None,
    what="parameter",
    error=None,
):
    """Validate a scalar or array parameter and return it as float / ndarray.

    Parameters
    ----------
    name : str
        Parameter name used in the message.
    value : scalar or array_like
        The value to check.
    where : str, optional
        Context prefix for the message (class name, file and key, ...).
    shape : tuple, optional
        Required shape; ``()`` for a scalar.  ``None`` in a position accepts
        any length there.  Scalars are returned as ``float``.
    positive, nonnegative : bool
        Sign rules, applied elementwise.
    finite : bool
        Reject NaN and infinity (default True).
    symmetric : bool
        Square matrix equal to its transpose within a relative tolerance.
    positive_definite : bool
        Symmetric positive definite (implies ``symmetric``).
    increasing : bool
        1-D and strictly increasing.
    integer : bool
        Whole numbers only (returned as int for scalars).
    allow_none : bool
        ``None`` passes through unchanged.
    lower, upper : float, optional
        Inclusive bounds.
    what : str
        Word before the name in messages (``"parameter"``, ``"key"``, ``"column"``).
    error : type, optional
        Exception class to raise instead of :class:`ParameterError` (a
        subclass such as :class:`~activemount.errors.SystemFileError`);
        shape errors stay :class:`ShapeError` unless ``error`` is given.

    Returns
    -------
    float or int or numpy.ndarray

    Raises
    ------
    ParameterError
        On a bad value; :class:`ShapeError` on a bad shape.

    Examples
    --------
    >>> check("k_r", 320e3, positive=True)
    320000.0
    """
    if value is None:
        if allow_none:
            return None
        _fail(name, value, "a value is required", where, ParameterError, what, error)
    if isinstance(value, (bool, np.bool_)):
        _fail(name, value, "must be a number, not a boolean", where, ParameterError, what, error)
    if isinstance(value, str):
        _fail(name, value, "must be a number, not text", where, ParameterError, what, error)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        _fail(name, value, "must be numeric", where, ParameterError, what, error)

    if shape is not None:
        shape = tuple(shape)
        ok = arr.ndim == len(shape) and all(s is None or s == a for s, a in zip(shape, arr.shape))
        if not ok:
            dims = ", ".join("n" if s is None else str(s) for s in shape)
            want = "a scalar" if shape == () else f"shape ({dims})"
            _fail(name, value, f"must be {want}, got shape {arr.shape}", where, ShapeError, what, error)
    if finite and not np.all(np.isfinite(arr)):
        _fail(name, value, "must be finite (no NaN or infinity)", where, ParameterError, what, error)
    if positive and not np.all(arr > 0):
        _fail(name, value, "must be positive", where, ParameterError, what, error)
    if nonnegative and not np.all(arr >= 0):
        _fail(name, value, "must be non-negative", where, ParameterError, what, error)
    if lower is not None and not np.all(arr >= lower):
        _fail(name, value, f"must be >= {lower:g}", where, ParameterError, what, error)
    if upper is not None and not np.all(arr <= upper):
        _fail(name, value, f"must be <= {upper:g}", where, ParameterError, what, error)
    if integer and not np.all(arr == np.round(arr)):
        _fail(name, value, "must be a whole number", where, ParameterError, what, error)
    if increasing:
        if arr.ndim != 1:
            _fail(name, value, "must be one-dimensional", where, ShapeError, what, error)
        if arr.size > 1 and not np.all(np.diff(arr) > 0):
            _fail(name, value, "must be strictly increasing", where, ParameterError, what, error)
    if symmetric or positive_definite:
        if arr.ndim != 2 or arr.shape[0] != arr.shape[1]:
            _fail(name, value, "must be a square matrix", where, ShapeError, what, error)
        scale = np.linalg.norm(arr)
        if np.linalg.norm(arr - arr.T) > SYMMETRY_RTOL * max(scale, np.finfo(float).tiny):
            _fail(name, value, "must be symmetric", where, ParameterError, what, error)
    if positive_definite:
        eig = np.linalg.eigvalsh(0.5 * (arr + arr.T))
        if not eig[0] > 1e-12 * max(abs(eig[-1]), np.finfo(float).tiny):
            _fail(name, value, f"must be positive definite (smallest eigenvalue {eig[0]:.3g})", where, ParameterError,
                  what, error)

    if arr.ndim == 0:
        return int(arr) if integer else float(arr)
    return arr


def check_choice(name, value, choices, *, where=None):
    """Check that ``value`` is one of ``choices`` and return it.

    Parameters
    ----------
    name : str
        Parameter name used in the message.
    value : object
        The value to check (compared with ``in``, so by equality).
    choices : collection
        The admissible values; all of them are listed in the message.
    where : str, optional
        Context prefix for the message (class name, file and key, ...).

    Returns
    -------
    object
        ``value`` itself, unchanged.

    Raises
    ------
    ParameterError
        When ``value`` is not among ``choices``.
    """
    if value not in choices:
        opts = ", ".join(repr(c) for c in choices)
        _fail(name, value, f"must be one of {opts}", where)
    return value
