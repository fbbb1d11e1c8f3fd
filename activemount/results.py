"""One shape for every result: ``to_dict()``, ``summary()``, ``plot()``.

Results of analyses (modes, FRFs, decoupling, sinusoidal optimum, controller
designs, sweeps, fits, transients) share the protocol of :class:`Result`:

* ``to_dict()``: plain JSON data (lists, floats, strings, ``None``), never NaN or
  infinity (a non-finite number becomes ``None``), frequencies in Hz under keys
  named ``f_hz`` or ``*_hz``;
* ``summary()``: the text a person reads (``str(result)`` is the same);
* ``plot(ax=None, ...)``: a matplotlib figure, imported only when called.

Frequency axes are attributes named ``f_hz``; frequency-response arrays are
shaped ``(output, input, frequency)``, as python-control's
:class:`control.FrequencyResponseData`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import numbers

import numpy as np

__all__ = ["Result", "json_safe", "dumps", "complex_to_dict"]


def complex_to_dict(z):
    """``{"re": [...], "im": [...]}`` of a complex scalar or array (JSON has no complex numbers).

    Parameters
    ----------
    z : complex or array_like of complex
        Scalar or array of any shape.

    Returns
    -------
    dict
        ``{"re": ..., "im": ...}``, each a float or a nested list of the shape of
        ``z``, through :func:`json_safe` (non-finite parts become ``None``).
    """
    z = np.asarray(z, dtype=complex)
    return {"re": json_safe(z.real), "im": json_safe(z.imag)}


def json_safe(value):
    """``value`` as JSON data: arrays to lists, numpy scalars to Python, non-finite floats to ``None``.

    Dicts, lists, tuples and dataclasses are converted recursively; complex
    numbers become ``{"re": ..., "im": ...}``; paths and other objects become
    their ``str``.

    Parameters
    ----------
    value : object
        Scalar, array, container, dataclass or object with ``to_dict()``.

    Returns
    -------
    None, bool, int, float, str, list or dict
        Data that :func:`json.dumps` writes with ``allow_nan=False``: a
        dataclass or result object becomes its ``to_dict()`` (or a dict of its
        fields), dict keys become ``str``.

    Examples
    --------
    >>> json_safe({"f_hz": np.array([1.0, np.inf]), "n": np.int64(3)})
    {'f_hz': [1.0, None], 'n': 3}
    """
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, numbers.Complex):
        return complex_to_dict(value)
    if isinstance(value, np.ndarray):
        if np.iscomplexobj(value):
            return complex_to_dict(value)
        if value.dtype.kind in "fiub":
            out = value.astype(float) if value.dtype.kind == "f" else value
            if value.dtype.kind == "f" and not np.all(np.isfinite(out)):
                return [json_safe(v) for v in out.tolist()] if out.ndim == 1 else [json_safe(v) for v in out]
            return out.tolist()
        return [json_safe(v) for v in value.tolist()]
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        if hasattr(value, "to_dict"):
            return json_safe(value.to_dict())
        return {f.name: json_safe(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if hasattr(value, "to_dict"):
        return json_safe(value.to_dict())
    return str(value)


def dumps(value, **kwargs):
    """JSON text of ``value`` through :func:`json_safe` (strict: no NaN or infinity ever written).

    Parameters
    ----------
    value : object
        Any result, dict, array, dataclass, ... that :func:`json_safe` converts.
    **kwargs
        Passed to :func:`json.dumps` (``indent``, ``sort_keys``, ...).

    Returns
    -------
    str
        The JSON text.
    """
    return json.dumps(json_safe(value), allow_nan=False, **kwargs)


class Result:
    """Mixin of the result protocol (see the module docstring).

    Subclasses implement :meth:`to_dict` and :meth:`summary`, and
    :meth:`plot` where a figure makes sense.
    """

    def to_dict(self):
        """JSON-ready data of the result (see :func:`json_safe`)."""
        raise NotImplementedError(f"{type(self).__name__}.to_dict")

    def summary(self):
        """Text summary a person reads."""
        raise NotImplementedError(f"{type(self).__name__}.summary")

    def plot(self, ax=None, **kwargs):
        """Figure of the result (matplotlib, imported lazily)."""
        raise NotImplementedError(f"{type(self).__name__} has no plot")

    def to_json(self, **kwargs):
        """JSON text of :meth:`to_dict` (no NaN or infinity)."""
        return dumps(self.to_dict(), **kwargs)

    def __str__(self):
        return self.summary()
