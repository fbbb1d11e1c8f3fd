"""One checker for parameters and shapes.

:func:`check` is the single entry point used at every boundary of the package
(parameter dataclasses, system files, data files, synthesis problems).  Its
messages always name the parameter, show its value and state the rule, e.g.::

    HydraulicMount: parameter 'k_r' = -320000.0 violates the rule: must be positive

Tolerances are relative (symmetry is judged against the matrix norm), because
stiffness of order 1e5 N/m and compliance of order 1e-11 m^5/N meet in one model.
"""

from __future__ import annotations

import dataclasses
import re
import warnings
from typing import NamedTuple

import numpy as np

from .errors import ImplausibleValueError, ParameterError, PlausibilityWarning, ShapeError, SizeLimitError

__all__ = [
    "check",
    "check_choice",
    "format_value",
    "PlausibleRange",
    "PLAUSIBLE_RANGES",
    "check_plausible",
    "check_text",
    "control_name",
    "check_size",
    "checked_replace",
    "MAX_NAME_LENGTH",
]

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
        # judged on the matrix divided by its largest entry: no overflow for entries near the float range
        amax = float(np.max(np.abs(arr))) if arr.size else 0.0
        unit = arr / amax if amax > 0 else arr
        if np.linalg.norm(unit - unit.T) > SYMMETRY_RTOL * max(np.linalg.norm(unit), np.finfo(float).tiny):
            _fail(name, value, "must be symmetric", where, ParameterError, what, error)
    if positive_definite:
        eig = np.linalg.eigvalsh(0.5 * (unit + unit.T))
        if not eig[0] > 1e-12 * max(abs(eig[-1]), np.finfo(float).tiny):
            _fail(name, value, f"must be positive definite (smallest eigenvalue {eig[0] * max(amax, 0.0):.3g})",
                  where, ParameterError,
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


# ----------------------------------------------------------------------------- plausible ranges
class PlausibleRange(NamedTuple):
    """Range of values a quantity can physically take, and the narrower range it usually takes.

    A value outside ``[lower, upper]`` is an error (the model would compute
    numbers that mean nothing, or overflow); outside ``[warn_lower,
    warn_upper]`` it is possible but unusual and gets a
    :class:`~activemount.errors.PlausibilityWarning`.  ``None`` means no bound.
    """

    unit: str
    lower: float | None
    upper: float | None
    warn_lower: float | None
    warn_upper: float | None
    reason: str


#: Plausible ranges of the physical inputs, by quantity (checked where the values enter the package).
#: Magnitudes are checked for signed quantities (positions, displacements, torques).
PLAUSIBLE_RANGES = {
    "powertrain_mass": PlausibleRange(
        "kg", 1e-3, 1e6, 1.0, 1e4,
        "powertrains weigh from about 1 kg (a small single-cylinder engine) to 10 t (heavy truck, marine "
        "or generator sets); below 1 g or above 1000 t a rigid body on engine mounts is not what is modelled"),
    "principal_inertia": PlausibleRange(
        "kg m^2", 1e-8, 1e7, 1e-3, 1e4,
        "principal moments of powertrains lie between about 1e-3 kg m^2 (a 1 kg unit of 3 cm radius of "
        "gyration) and 1e4 kg m^2 (a 10 t unit of 1 m)"),
    "mount_offset": PlausibleRange(
        "m", None, 100.0, None, 10.0,
        "engine mounts sit within a few metres of the powertrain's centre of gravity (10 m covers the "
        "largest marine engines); 100 m away no mount supports the same rigid body"),
    "coordinate": PlausibleRange(
        "m", -1e4, 1e4, None, None,
        "the reference frame is the powertrain's or the vehicle's: coordinates beyond 10 km lose the "
        "millimetre resolution of a mount position in round-off"),
    "element_rate": PlausibleRange(
        "N/m", 0.0, 1e12, None, 1e9,
        "elastomeric and hydraulic mounts have rates of 1e4 to 1e7 N/m, stiff bushings up to 1e9 N/m; "
        "1e12 N/m is a steel block, beyond which the rigid-body model itself is wrong"),
    "measured_stiffness": PlausibleRange(
        "N/m", 1.0, 1e12, None, 1e9,
        "measured dynamic stiffness |K| of mounts is 1e3 to 1e7 N/m (1 to 1e4 N/mm), of stiff bushings up to "
        "1e9 N/m; below 1 N/m (0.001 N/mm) nothing carries a powertrain and the number is a unit or export slip "
        "(the fit's relative weights 1/|K| overflow near 1e-300 N/m); 1e12 N/m is a steel block"),
    "element_damping": PlausibleRange(
        "N s/m", 0.0, 1e9, None, 1e6,
        "mount damping is 1e1 to 1e4 N s/m (loss factors of 0.05 to 1 at 1 to 100 Hz); 1e9 N s/m would lock "
        "the powertrain at every frequency of interest"),
    "base_mass": PlausibleRange(
        "kg", 1e-6, 1e8, 1e-2, 1e5,
        "the base mass under a mount (bracket, subframe, hull section) is 0.01 kg to 100 t"),
    "base_stiffness": PlausibleRange(
        "N/m", 0.0, 1e16, None, 1e13,
        "base (body, subframe) stiffness is 1e6 to 1e9 N/m; up to 1e13 N/m stands in for a rigid base; "
        "beyond 1e16 N/m the base frequencies overflow the state space's scaling"),
    "base_damping": PlausibleRange(
        "N s/m", 0.0, 1e12, None, 1e8,
        "base damping of structures is far below 1e8 N s/m"),
    "displacement": PlausibleRange(
        "m", -0.1, 0.1, -0.03, 0.03,
        "engine-mount travel is limited by snubbers to about +/-10 to 20 mm (30 mm is generous); beyond "
        "100 mm the mount would be torn apart, so no mount model describes it"),
    "torque": PlausibleRange(
        "N m", -1e6, 1e6, -2e4, 2e4,
        "engine torques are below 3 kN m, reaction torques at the mounts below about 20 kN m with the "
        "lowest gear of a heavy truck"),
    "gravity": PlausibleRange(
        "m/s^2", None, 1e3, None, 50.0,
        "static loads of a powertrain are its weight (9.81 m/s^2) and manoeuvre loads of a few g; 1000 m/s^2 "
        "(100 g) is a crash, not a static load case"),
    "angle": PlausibleRange(
        "deg", -3600.0, 3600.0, -360.0, 360.0,
        "orientation angles are periodic: beyond one turn an angle is almost surely a unit mistake (radians "
        "for degrees, or a scaling slip)"),
    "frequency": PlausibleRange(
        "Hz", 0.0, 1e9, None, None,
        "lumped-parameter mount models describe a few kHz at most, and a high-frequency limit is still found "
        "at 1e7 Hz; above 1 GHz no frequency is a mechanical vibration, and near 1e150 Hz the fluid models' "
        "terms overflow"),
}


def _bound(v):
    return f"{v:g}"


def _outside(values, lo, hi):
    """Elementwise: below ``lo`` or above ``hi`` (either may be ``None``: no bound)."""
    out = np.zeros(values.shape, bool)
    if lo is not None:
        out |= values < lo
    if hi is not None:
        out |= values > hi
    return out


def check_plausible(name, value, quantity, *, where=None, what="parameter", magnitude=False, error=None,
                    stacklevel=2):
    """Check a value against :data:`PLAUSIBLE_RANGES`; returns it unchanged.

    Parameters
    ----------
    name : str
        Name for the message.
    value : float or array_like
        Finite values (check them with :func:`check` first).
    quantity : str
        Key of :data:`PLAUSIBLE_RANGES`.
    where : str, optional
        Context prefix (class, file and key).
    what : str
        Word before the name ("parameter", "key", "option").
    magnitude : bool
        Check ``|value|``: the absolute value of a scalar, the Euclidean norm of a vector (along the last
        axis, e.g. a position); leave it off for a series of signed samples.
    error : type, optional
        Exception class for values outside the possible range (default
        :class:`~activemount.errors.ImplausibleValueError`).

    stacklevel : int
        Of the warning.

    Returns
    -------
    float or ndarray
        ``value`` unchanged.

    Raises
    ------
    ImplausibleValueError
        Outside the possible range.

    Warns
    -----
    PlausibilityWarning
        Outside the usual range.

    Examples
    --------
    >>> check_plausible("mass", 139.5, "powertrain_mass")
    139.5
    """
    rng = PLAUSIBLE_RANGES[quantity]
    arr = np.asarray(value, dtype=float)
    probe = np.linalg.norm(arr, axis=-1) if (magnitude and arr.ndim >= 1) else (np.abs(arr) if magnitude else arr)
    probe = np.atleast_1d(probe)
    label = f"|{name}|" if magnitude else name
    prefix = f"{where}: " if where else ""
    lo, hi = rng.lower, rng.upper
    bad = _outside(probe, lo, hi)
    if bad.any():
        v = float(probe[bad][0])
        span = (f"within [{_bound(lo)}, {_bound(hi)}] {rng.unit}" if lo is not None and hi is not None else
                f"at most {_bound(hi)} {rng.unit}" if hi is not None else f"at least {_bound(lo)} {rng.unit}")
        raise (error or ImplausibleValueError)(
            f"{prefix}{what} '{label}' = {v:.6g} {rng.unit} violates the rule: must lie {span} ({rng.reason})")
    wlo, whi = rng.warn_lower, rng.warn_upper
    odd = _outside(probe, wlo, whi)
    if odd.any():
        v = float(probe[odd][0])
        span = " to ".join(_bound(b) if b is not None else "-" for b in (wlo, whi))
        warnings.warn(f"{prefix}{what} '{label}' = {v:.6g} {rng.unit} is unusual (usual range {span} {rng.unit}: "
                      f"{rng.reason}); check the value and its unit", PlausibilityWarning, stacklevel=stacklevel + 1)
    return value


# ----------------------------------------------------------------------------- names
#: Longest name (system, design) accepted: names appear in one-line messages and plot titles.
MAX_NAME_LENGTH = 200
_CONTROL_NAME = re.compile(r"[^A-Za-z0-9_]+")


def check_text(name, value, *, where=None, what="parameter", max_length=MAX_NAME_LENGTH, error=None):
    """A name for people: text of 1 to ``max_length`` printable characters on one line.

    Returns the text stripped of leading and trailing blanks.

    Parameters
    ----------
    name : str
        Name for the message.
    value : str
        The text.
    where : str, optional
        Context prefix.
    what : str
        Word before the name ("parameter", "key").
    max_length : int
        Most characters.
    error : type, optional
        Exception class (default :class:`~activemount.errors.ParameterError`).

    Returns
    -------
    str

    Examples
    --------
    >>> check_text("name", " powertrain v2.1 ")
    'powertrain v2.1'
    """
    prefix = f"{where}: " if where else ""
    exc = error or ParameterError
    if not isinstance(value, str):
        raise exc(f"{prefix}{what} '{name}' = {value!r} violates the rule: must be text")
    text = value.strip()
    if not text:
        raise exc(f"{prefix}{what} '{name}' = {value!r} violates the rule: must not be empty")
    if len(text) > max_length:
        raise exc(f"{prefix}{what} '{name}' violates the rule: at most {max_length} characters, got {len(text)}")
    if not text.isprintable():
        raise exc(f"{prefix}{what} '{name}' = {value[:40]!r} violates the rule: printable characters on one line "
                  "(no newlines, tabs or control characters)")
    return text


def control_name(text, default="system"):
    """A valid python-control system name derived from any text.

    python-control refuses ``.`` in system names (it separates a system from
    its signal in ``interconnect``); every run of characters other than
    letters, digits and underscores becomes one underscore, and a name that
    would not start with a letter gets ``default`` in front.

    Parameters
    ----------
    text : str
        Any name (a file stem, a person's title for the system).
    default : str
        Prefix for a name that would not start with a letter.

    Returns
    -------
    str

    Examples
    --------
    >>> control_name("powertrain.v2")
    'powertrain_v2'
    >>> control_name("4-mount layout (final)")
    'system_4_mount_layout_final'
    """
    name = _CONTROL_NAME.sub("_", str(text)).strip("_")
    if not name:
        return default
    return name if name[0].isalpha() else f"{default}_{name}"


# ----------------------------------------------------------------------------- sizes
def check_size(what, estimate, limit, *, unit, hint, where=None, limit_name=None):
    """Refuse work whose estimated size exceeds a stated limit, saying how to go on.

    Parameters
    ----------
    what : str
        The request ("the simulation", "the FRF").
    estimate, limit : float
        Estimated size and its limit, in ``unit``.
    unit : str
        "samples", "points", "bytes", ...
    hint : str
        How to go on (fewer points, chunks, the option raising the limit).
    where : str, optional
        Context prefix.
    limit_name : str, optional
        Name of the constant or option holding the limit.

    Returns
    -------
    float
        ``estimate``, when within the limit.

    Raises
    ------
    SizeLimitError
    """
    if not np.isfinite(estimate) or estimate > limit:
        prefix = f"{where}: " if where else ""
        named = f" ({limit_name})" if limit_name else ""
        est = "an unbounded number of" if not np.isfinite(estimate) else _count(estimate)
        raise SizeLimitError(f"{prefix}{what} would need {est} {unit}, more than the limit of {_count(limit)} "
                             f"{unit}{named}; {hint}")
    return estimate


def _count(x):
    """Whole numbers below 1e7 in full (5000, 1000000), others in 3 significant digits (1.8e+13)."""
    x = float(x)
    return str(int(x)) if x.is_integer() and abs(x) < 1e7 else f"{x:.3g}"


def checked_replace(obj, changes, where=None):
    """``dataclasses.replace(obj, **changes)``, refusing unknown field names with a clear message.

    Parameters
    ----------
    obj : dataclass instance
        A frozen parameter object.
    changes : dict
        Field name -> new value.
    where : str, optional
        Context prefix (default the class name).

    Returns
    -------
    object
        The copy, validated again by its class.

    Examples
    --------
    >>> from activemount.mounts import MOUNT_D
    >>> checked_replace(MOUNT_D, {"k_r": 3e5}).k_r
    300000.0
    """
    fields = [f.name for f in dataclasses.fields(obj) if f.init]
    unknown = [k for k in changes if k not in fields]
    if unknown:
        who = where or f"{type(obj).__name__}.replace"
        raise ParameterError(f"{who}: parameter {unknown[0]!r} violates the rule: must be one of the fields "
                             f"{', '.join(fields)}")
    return dataclasses.replace(obj, **changes)
