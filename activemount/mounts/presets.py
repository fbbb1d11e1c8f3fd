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

from ..errors import ParameterError
from . import active, hydraulic
from ._preset_lookup import find_preset, matching_names, preset_kind
from .hydraulic import FREE_DECOUPLER_AREA, FREE_DECOUPLER_DAMPING
from .nonlinear import MOUNT_D_NONLINEAR

__all__ = ["PRESETS", "NONLINEAR_COUNTERPARTS", "get_preset", "preset_names", "preset_kind", "nonlinear_counterpart"]

#: Every named mount: name -> element.
PRESETS = {
    # mount_D, mount_D_free, mount_D_free_published: their module's lookup (hydraulic.get_preset) uses them too
    **hydraulic._PRESETS,
    # active_mount_D, piezo_mount, piezo_mount_force_lever (active.get_active_preset)
    **active._PRESETS,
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
    return matching_names(PRESETS, kind)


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
    return find_preset(PRESETS, name, kind, where)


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

