"""Named mounts, one table: usable from code, system files (``preset = "..."``) and the command line.

Each preset is a mount element; its *kind* is the element's file model name
(``"hydraulic"``, ``"active-hydraulic"``, ``"active-piezo"``,
``"hydraulic_nonlinear"``), so that a file table ``{model = "hydraulic",
preset = "mount_D"}`` finds only hydraulic presets.

>>> from activemount.mounts.presets import get_preset, preset_names
>>> get_preset("mount_D").track_resonance_hz > 19
True
>>> preset_names("hydraulic")
['mount_D', 'mount_D_free', 'mount_D_free_published']
"""

from __future__ import annotations

import dataclasses

from ..deprecation import warn_renamed
from ..errors import ParameterError
from .active import ACTIVE_MOUNT_D, PIEZO_MOUNT, PIEZO_MOUNT_FORCE_LEVER
from .hydraulic import FREE_DECOUPLER_AREA, FREE_DECOUPLER_DAMPING, MOUNT_D, MOUNT_D_FREE, MOUNT_D_FREE_PUBLISHED
from .nonlinear import MOUNT_D_NONLINEAR

__all__ = ["PRESETS", "NONLINEAR_COUNTERPARTS", "get_preset", "preset_names", "preset_kind", "nonlinear_counterpart"]

#: Every named mount: name -> element.
PRESETS = {
    "mount_D": MOUNT_D,
    "mount_D_free": MOUNT_D_FREE,
    "mount_D_free_published": MOUNT_D_FREE_PUBLISHED,
    "active_mount_D": ACTIVE_MOUNT_D,
    "piezo_mount": PIEZO_MOUNT,
    "piezo_mount_force_lever": PIEZO_MOUNT_FORCE_LEVER,
    "mount_D_nonlinear": MOUNT_D_NONLINEAR.with_fixed_decoupler(),
    "mount_D_free_nonlinear": MOUNT_D_NONLINEAR,
    # the representative decoupler of MOUNT_D_FREE in the nonlinear model
    "mount_D_free_decoupler_nonlinear": MOUNT_D_NONLINEAR.replace(
        decoupler=dataclasses.replace(MOUNT_D_NONLINEAR.decoupler, b_d=FREE_DECOUPLER_DAMPING,
                                      area=FREE_DECOUPLER_AREA)),
}

#: Linear preset -> the preset of its nonlinear model (the same mount, same decoupler state).
NONLINEAR_COUNTERPARTS = {"mount_D": "mount_D_nonlinear", "mount_D_free": "mount_D_free_decoupler_nonlinear",
                          "mount_D_free_published": "mount_D_free_nonlinear"}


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


def preset_names(kind=None):
    """Sorted names of the presets (of one kind, or of any kind in a tuple, when given).

    Parameters
    ----------
    kind : str, type or tuple of them, optional
        A file model name (``"hydraulic"``...) or an element class (e.g.
        :class:`~activemount.mounts.ActiveElement`).

    Returns
    -------
    list of str
        Names of :data:`PRESETS`, sorted.
    """
    return sorted(n for n, e in PRESETS.items() if _matches(e, kind))


def get_preset(name, kind=None, where=None):
    """Look up a preset by name; a clear error lists the known names and their kinds.

    Parameters
    ----------
    name : str
        Preset name, e.g. ``"mount_D"``.
    kind : str, type or tuple of them, optional
        Accept only presets of this kind (see :func:`preset_names`).
    where : str, optional
        File and key (or option) for the error message.

    Returns
    -------
    Element
        The preset element (immutable; change it with its ``replace()``).

    Raises
    ------
    ParameterError
        Unknown name, or a preset of another kind; the message lists the
        presets of the wanted kind.
    """
    element = PRESETS.get(name) if isinstance(name, str) else None
    if element is not None and _matches(element, kind):
        return element
    prefix = f"{where}: " if where else ""
    known = ", ".join(f"{n} ({preset_kind(PRESETS[n])})" for n in preset_names(kind)) or "none"
    msg = f"{prefix}preset {name!r} does not exist; known presets: {known}"
    if element is not None:
        msg += f"; {name!r} is of kind {preset_kind(element)!r}, not {_describe(kind)}"
    raise ParameterError(msg)


def nonlinear_counterpart(name, where=None):
    """The nonlinear model of a linear preset (:data:`NONLINEAR_COUNTERPARTS`).

    Parameters
    ----------
    name : str
        Name of a linear preset, e.g. ``"mount_D"``.
    where : str, optional
        File and key (or option) for the error message.

    Returns
    -------
    NonlinearHydraulicMount
        The preset of the same mount as a nonlinear fluid model
        (``"mount_D"`` -> ``"mount_D_nonlinear"``).

    Raises
    ------
    ParameterError
        When the preset has no nonlinear model; the message lists those that have one.
    """
    if isinstance(name, str) and name in NONLINEAR_COUNTERPARTS:
        return PRESETS[NONLINEAR_COUNTERPARTS[name]]
    prefix = f"{where}: " if where else ""
    raise ParameterError(f"{prefix}preset {name!r} has no nonlinear counterpart; available: "
                         f"{', '.join(sorted(NONLINEAR_COUNTERPARTS))}")


def _deprecated_table(module, old, kind):
    """The presets of one kind, for the deprecated per-module tables (``hydraulic.PRESETS``, ``ACTIVE_PRESETS``)."""
    warn_renamed(old, "activemount.mounts.presets.PRESETS", module, "name", stacklevel=4)
    return {n: PRESETS[n] for n in preset_names(kind)}
