"""Lookup by name in a table of named mounts: the kinds, the clear error, the former per-module tables.

Below the element modules that define presets (:mod:`~activemount.mounts.hydraulic`,
:mod:`~activemount.mounts.active`) and the one table that collects them
(:mod:`~activemount.mounts.presets`): each looks up in the presets it knows, with the
same messages.
"""

from __future__ import annotations

from ..deprecation import warn_renamed
from ..errors import ParameterError

__all__ = ["preset_kind", "matching_names", "find_preset", "deprecated_table"]


def preset_kind(element):
    """The kind of a preset: its element's file model name (``element.model``), else its class name.

    Parameters
    ----------
    element : Element
        A preset element (or any element).

    Returns
    -------
    str
        E.g. ``"hydraulic"``, ``"active-hydraulic"`` or ``"hydraulic_nonlinear"``.
    """
    return getattr(element, "model", type(element).__name__)


def _kinds(kind):
    return kind if isinstance(kind, tuple) else (kind,)


def _matches(element, kind):
    if kind is None:
        return True
    return any(isinstance(element, k) if isinstance(k, type) else preset_kind(element) == k for k in _kinds(kind))


def _describe(kind):
    return " or ".join(k.__name__ if isinstance(k, type) else repr(k) for k in _kinds(kind))


def matching_names(table, kind=None):
    """Sorted names of the presets of ``table`` of one kind (or of any kind in a tuple, when given).

    Parameters
    ----------
    table : dict
        Name -> element.
    kind : str, type or tuple of them, optional
        A file model name (``"hydraulic"``...) or an element class.

    Returns
    -------
    list of str
    """
    return sorted(n for n, e in table.items() if _matches(e, kind))


def find_preset(table, name, kind=None, where=None):
    """The preset ``name`` of ``table``; a clear error lists the presets of the wanted kind.

    Parameters
    ----------
    table : dict
        Name -> element.
    name : str
        Preset name.
    kind : str, type or tuple of them, optional
        Accept only presets of this kind.
    where : str, optional
        File and key (or option) for the error message.

    Returns
    -------
    Element

    Raises
    ------
    ParameterError
        Unknown name, or a preset of another kind.
    """
    element = table.get(name) if isinstance(name, str) else None
    if element is not None and _matches(element, kind):
        return element
    prefix = f"{where}: " if where else ""
    known = ", ".join(f"{n} ({preset_kind(table[n])})" for n in matching_names(table, kind)) or "none"
    msg = f"{prefix}preset {name!r} does not exist; known presets: {known}"
    if element is not None:
        msg += f"; {name!r} is of kind {preset_kind(element)!r}, not {_describe(kind)}"
    raise ParameterError(msg)


def deprecated_table(module, old, table):
    """A copy of ``table`` for a former per-module preset table, with its deprecation warning.

    Parameters
    ----------
    module : str
        The module whose attribute ``old`` was the table.
    old : str
        The former attribute name (``"PRESETS"``, ``"ACTIVE_PRESETS"``).
    table : dict
        Name -> element, the presets of that module.

    Returns
    -------
    dict
    """
    # stacklevel 4: warn_renamed, this function, the module __getattr__, its caller
    warn_renamed(old, "activemount.mounts.presets.PRESETS", module, "name", stacklevel=4)
    return dict(table)
