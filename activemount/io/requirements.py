"""Requirements of a mounting system, checked by ``activemount study``.

The same keys as the ``[[requirements]]`` of sweep files, in a file of their
own (``activemount study SYSTEM --requirements FILE``) or in the system file::

    [static]                           # optional: load case of static_deflection
    torque_nm = 150.0                  # static reaction torque about the crank axis, N m
    gravity = [0.0, 0.0, -9.81]        # m/s^2, reference frame

    [[requirements]]
    quantity = "frequency"             # frequency, decoupling, tra_angle, damping_ratio,
    mode = "z"                         #   transmitted_force, static_deflection
    lower = 5.0                        # and/or upper, in the quantity's unit
    upper = 7.0                        #   (Hz, %, deg, -, N/(N m), mm)

    [[requirements]]
    quantity = "decoupling"            # KED of the mode in its DOF; share about the TRA for "roll"
    mode = "roll"
    lower = 85.0

    [[requirements]]
    quantity = "tra_angle"             # roll mode's rotation axis against the torque roll axis
    upper = 10.0

    [[requirements]]
    quantity = "static_deflection"     # largest mount deflection under weight and static torque
    upper = 8.0

Named modes: ``x, y, z, rx, ry, rz`` is the mode with the largest kinetic
energy in that DOF, ``roll`` the mode with the largest share about the torque
roll axis (:mod:`activemount.sweep.quantities`).  Every problem is a
:class:`~activemount.errors.SystemFileError` naming the file and the key.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import SystemFileError
from .elements import take_keys
from .files import read_toml

__all__ = ["Requirements", "load_requirements", "requirements_from_dict", "REQUIREMENT_KEYS"]

#: Top-level keys of a requirements file (and the keys a system file may carry for them).
REQUIREMENT_KEYS = ("requirements", "static")


@dataclass(frozen=True)
class Requirements:
    """Requirements of a mounting system and the load case of its static deflection."""

    constraints: tuple
    """The requirements, :class:`~activemount.sweep.optimize.Constraint` objects."""
    static: object | None
    """:class:`~activemount.sweep.quantities.StaticLoad` given with them, or ``None`` (the study's own)."""
    source: str
    """File the requirements were read from."""


def requirements_from_dict(data, source="<dict>"):
    """The requirements in a parsed file (the keys :data:`REQUIREMENT_KEYS` of ``data``).

    Parameters
    ----------
    data : dict
        The parsed file (a requirements file or a system file).
    source : str
        The file, for messages.

    Returns
    -------
    Requirements or None
        ``None`` when ``data`` has neither key.
    """
    from ..sweep.quantities import StaticLoad
    from .specs import _constraints
    from .system import wrap_errors

    if not any(k in data for k in REQUIREMENT_KEYS):
        return None
    static = None
    if "static" in data:
        st = data["static"]
        if not isinstance(st, dict):
            raise SystemFileError(f"{source}: key 'static' must be a table")
        take_keys(st, f"{source}: key 'static'", optional=("torque_nm", "gravity"))
        static = wrap_errors(source, "static", StaticLoad, **st)
    constraints = tuple(_constraints(data, source, "requirements"))
    return Requirements(constraints=constraints, static=static, source=source)


def load_requirements(path):
    """Read a requirements file (see the module docstring).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Requirements

    Raises
    ------
    SystemFileError
        Naming the file, the key, the value and the rule.
    """
    path = Path(path)
    data = read_toml(path, what="requirements file")
    take_keys(data, str(path), required=("requirements",), optional=REQUIREMENT_KEYS)
    return requirements_from_dict(data, str(path))
