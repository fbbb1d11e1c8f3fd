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
from ._common import take_keys, wrap_errors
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


# The [[requirements]] tables of system and requirements files and the [[constraints]] of optimisation
# files are read alike; sweep and optimisation files (activemount.io.specs) use these too.  The sweep
# classes are imported on use: a system file without requirements does not load the sweep package.
def _table_list(data, key, src, required=False):
    v = data.get(key, [])
    if not isinstance(v, list) or not all(isinstance(t, dict) for t in v):
        raise SystemFileError(f"{src}: key '{key}' must be an array of tables ([[{key}]])")
    if required and not v:
        raise SystemFileError(f"{src}: missing key '{key}' (at least one [[{key}]] table)")
    return v


def _quantity(t, src, key, extra=()):
    from ..sweep.quantities import Quantity

    take_keys(t, f"{src}: key '{key}'", required=("quantity",), optional=("mode", "frequency_hz") + tuple(extra))
    return wrap_errors(src, key, Quantity, name=t["quantity"], mode=t.get("mode"), frequency_hz=t.get("frequency_hz"))


def _constraints(data, src, key):
    from ..sweep.optimize import Constraint, check_constraint_set

    out = []
    for i, t in enumerate(_table_list(data, key, src)):
        k = f"{key}[{i}]"
        q = _quantity(t, src, k, extra=("lower", "upper"))
        out.append(wrap_errors(src, k, Constraint, quantity=q, lower=t.get("lower"), upper=t.get("upper")))
    wrap_errors(src, key, check_constraint_set, out)
    return out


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
