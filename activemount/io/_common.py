"""Helpers shared by the file formats: the keys of a file table, and the file named in a value's error.

The lowest module of :mod:`activemount.io` with :mod:`~activemount.io.files`:
every format module uses these, so they import nothing of the formats.
"""

from __future__ import annotations

import warnings

from ..errors import ParameterError, PlausibilityWarning, SystemFileError

__all__ = ["take_keys", "wrap_errors"]


def take_keys(params, where, *, required=(), optional=()):
    """Check a parameter table's keys: all required present, none unknown.

    Parameters
    ----------
    params : dict
        The table as read from the file.
    where : str
        File and key for messages.
    required : sequence of str
        Keys that must be present.
    optional : sequence of str
        Keys that may be present as well.

    Returns
    -------
    dict
        ``params`` itself.

    Raises
    ------
    SystemFileError
        Naming ``where``, the key and the allowed keys.
    """
    allowed = set(required) | set(optional)
    unknown = sorted(set(params) - allowed)
    if unknown:
        raise SystemFileError(
            f"{where}: unknown key '{unknown[0]}'; allowed keys: {', '.join(sorted(allowed))}"
        )
    missing = [k for k in required if k not in params]
    if missing:
        raise SystemFileError(f"{where}: missing key '{missing[0]}'")
    return params


def wrap_errors(src, key, fn, *args, **kwargs):
    """Call ``fn``; a :class:`ParameterError` it raises becomes a :class:`SystemFileError` naming ``src``, ``key``.

    A :class:`~activemount.errors.PlausibilityWarning` it gives is given again with ``src`` and ``key`` in front.

    Parameters
    ----------
    src : str
        The file (prefix of the message).
    key : str
        The key whose value ``fn`` validates.
    fn : callable
        Constructor or function to call.
    *args, **kwargs
        Its arguments.

    Returns
    -------
    object
        What ``fn`` returns.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PlausibilityWarning)
        try:
            result = fn(*args, **kwargs)
        except SystemFileError:
            raise
        except ParameterError as exc:
            raise SystemFileError(f"{src}: key '{key}': {exc}") from None
    for w in caught:
        if issubclass(w.category, PlausibilityWarning) and not str(w.message).startswith(str(src)):
            warnings.warn(f"{src}: key '{key}': {w.message}", w.category, stacklevel=3)
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return result
