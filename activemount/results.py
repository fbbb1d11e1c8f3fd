"""One shape for every result: ``to_dict()``, ``summary()``, ``plot()``.

Results of analyses (modes, FRFs, decoupling, sinusoidal optimum, controller
designs, sweeps, fits, transients) share the protocol of :class:`Result`:

* ``to_dict()``: plain JSON data (lists, floats, strings, ``None``), never NaN or
  infinity (a non-finite number becomes ``None``), frequencies in Hz under keys
  named ``f_hz`` or ``*_hz``;
* ``summary()``: the text a person reads (``str(result)`` is the same);
* ``plot(ax=None, ...)``: a matplotlib figure, imported only when called;
* ``repr(result)``: one short line, ``<ClassName: key facts>`` (a few numbers,
  never the arrays), and ``_repr_html_()`` the same facts as a small HTML table
  for notebooks; both from the class's :meth:`Result._display_facts` (by
  default the first line of ``summary()``).

Frequency axes are attributes named ``f_hz``; frequency-response arrays are
shaped ``(output, input, frequency)``, as python-control's
:class:`control.FrequencyResponseData`.
"""

from __future__ import annotations

import dataclasses
import html
import json
import math
import numbers

import numpy as np

__all__ = ["Result", "json_safe", "dumps", "complex_to_dict", "REPR_MAX_CHARS"]

#: Longest ``repr`` of a result (characters); longer facts are cut with "...".
REPR_MAX_CHARS = 160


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


def _clip(text, n):
    """``text`` on one line, cut to ``n`` characters with "..." when longer."""
    text = " ".join(str(text).split())
    return text if len(text) <= n else text[: max(n - 3, 0)].rstrip() + "..."


class Result:
    """Mixin of the result protocol (see the module docstring).

    Subclasses implement :meth:`to_dict` and :meth:`summary`, and
    :meth:`plot` where a figure makes sense; they may override
    :meth:`_display_facts` to choose what ``repr`` and the notebook table show.
    Every subclass gets this class's ``__repr__`` even when it is a dataclass
    (whose generated ``__repr__`` would print every array), unless it defines
    its own.
    """

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        # In the class's own namespace before @dataclass runs, so the decorator keeps it (it never replaces a
        # __repr__ the class defines).
        if "__repr__" not in cls.__dict__:
            cls.__repr__ = Result.__repr__

    def _display_facts(self):
        """The key facts of the short display: ``[(label, text), ...]`` (label ``None``: the text alone).

        The default is the first line of :meth:`summary`; numbers are given to
        4 significant digits (``:.4g``) with their unit, frequencies in Hz.
        """
        first = next((ln for ln in self.summary().splitlines() if ln.strip()), "")
        return [(None, first.strip())]

    def __repr__(self):
        name = type(self).__name__
        facts = [f"{label} {text}" if label else str(text) for label, text in self._display_facts()]
        return _clip(f"<{name}: {', '.join(facts)}>", REPR_MAX_CHARS - 1).removesuffix(">") + ">"

    def _repr_html_(self):
        """The key facts as a small HTML table (notebooks show it instead of the ``repr``)."""
        rows = "".join(f"<tr><th>{html.escape(str(label or 'summary'))}</th><td>{html.escape(_clip(text, 300))}</td>"
                       "</tr>" for label, text in self._display_facts())
        return (f'<table class="activemount-result"><caption>{html.escape(type(self).__name__)}</caption>'
                f"<tbody>{rows}</tbody></table>")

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
