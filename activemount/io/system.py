"""System files (TOML) into :class:`MountingSystem`.

Format::

    name = "4-mount transverse powertrain"    # optional (default: file name)
    description = "..."                        # optional

    [powertrain]
    mass = 139.5                               # kg
    inertia = [[8.493, -1.187, -0.368], [-1.187, 3.505, 1.476], [-0.368, 1.476, 7.147]]  # kg m^2
    cg = [0.0, 0.0, 0.0]                       # m, reference frame (optional, default 0)
    crank_axis = [1.0, 0.0, 0.0]               # torque axis (optional, default x)

    [base]                                     # optional; default rigid
    model = "mass-spring-damper"               # or "rigid"
    mass = 20.0                                # kg under each mount
    stiffness = [1e6, 1e6, 1e6]                # N/m, reference-frame x, y, z
    damping = [200.0, 200.0, 200.0]            # N s/m
    # or a measured base: model = "frf", frequency_hz = [...] and the diagonal
    # dynamic stiffness of the base point, stiffness_re / stiffness_im = [[kx, ky, kz], ...] (N/m)

    [[mounts]]
    name = "right"
    position = [-0.0135, 0.389, 0.203]         # m, elastic centre, reference frame
    orientation_deg = [0.0, 0.0, 0.0]          # Euler "xyz", degrees (optional)
    stiffness = {p = 91e3, q = 200e3}          # N/m along local p, q (r: the element below)
    damping = {p = 910.0, q = 2000.0}          # N s/m along local p, q
    [mounts.axes.r]                            # optional: the element on that axis instead of a Voigt one
    model = "hydraulic"
    preset = "mount_D"
    # [mounts.base] overrides [base] for this mount

    [[mounts]]
    name = "left"
    position = [-0.3, 0.39, 0.2]
    stiffness = [91e3, 200e3, 512.95e3]        # N/m along local p, q, r: three Voigt elements
    damping = [910.0, 2000.0, 198.0]           # N s/m

``stiffness``/``damping`` give the Voigt rates of the axes without an element
table: three values (p, q, r) when no axis has one, else a table of the
remaining axes; a value for an axis that an element table sets is an error
(it would be ignored), and both keys are left out when all three axes have
element tables.  ``[[requirements]]`` and ``[static]`` (see
:mod:`activemount.io.requirements`) may follow: ``activemount study`` checks
them.  Every problem is a :class:`~activemount.errors.SystemFileError` naming
the file and the key.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from ..errors import ParameterError, SystemFileError
from ..mounts.elements import TabulatedElement, VoigtElement
from ..system.geometry import AXIS_NAMES
from ..system.model import Base, BaseFRF, Mount, MountingSystem, Powertrain
from ..validation import check, check_text
from ._common import take_keys, wrap_errors
from .elements import MODELS, element_from_spec
from .files import atomic_output, read_toml

__all__ = ["load_system", "system_from_dict", "wrap_errors", "system_to_dict", "write_system", "toml_text"]


def load_system(path):
    """Read a system file into a :class:`MountingSystem`.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    MountingSystem

    Raises
    ------
    SystemFileError
        With the file, the key and the rule in one line.

    Examples
    --------
    >>> import activemount
    >>> from activemount.io import shipped_file
    >>> system = activemount.load_system(shipped_file("systems", "transverse_4mount.toml"))
    >>> [m.name for m in system.mounts]
    ['engine', 'transmission', 'front', 'rear']
    """
    if not isinstance(path, (str, Path)):
        raise ParameterError(f"load_system: parameter 'path' must be a file path (str or Path), got "
                             f"{type(path).__name__}; build a system from a dict with system_from_dict")
    path = Path(path)
    system = system_from_dict(read_toml(path, what="system file"), source=str(path), base_dir=path.parent,
                              default_name=path.stem)
    # Not a field (equality and replace() ignore it): later errors about the system name its file.
    system.__dict__["source"] = str(path)
    return system


def _chk(src, key, value, **rules):
    return check(key, value, where=src, what="key", error=SystemFileError, **rules)


def _base(spec, src, key):
    if not isinstance(spec, dict):
        raise SystemFileError(f"{src}: key '{key}' must be a table")
    model = spec.get("model", "mass-spring-damper")
    if model == "rigid":
        take_keys(spec, f"{src}: key '{key}'", optional=("model",))
        return None
    if model == "frf":
        take_keys(spec, f"{src}: key '{key}'", required=("model", "frequency_hz", "stiffness_re", "stiffness_im"))
        f = _chk(src, f"{key}.frequency_hz", spec["frequency_hz"], shape=(None,), nonnegative=True, increasing=True)
        re = _chk(src, f"{key}.stiffness_re", spec["stiffness_re"], shape=(f.size, 3))
        im = _chk(src, f"{key}.stiffness_im", spec["stiffness_im"], shape=(f.size, 3))
        return wrap_errors(src, key, BaseFRF, frequency_hz=f, stiffness=re + 1j * im)
    if model != "mass-spring-damper":
        raise SystemFileError(f"{src}: key '{key}.model' = {model!r} must be 'rigid', 'mass-spring-damper' or 'frf'")
    take_keys(spec, f"{src}: key '{key}'", required=("mass", "stiffness"), optional=("model", "damping"))
    mass = _chk(src, f"{key}.mass", spec["mass"], shape=(), positive=True)
    k = _chk(src, f"{key}.stiffness", spec["stiffness"], shape=(3,), positive=True)
    c = _chk(src, f"{key}.damping", spec.get("damping", [0.0, 0.0, 0.0]), shape=(3,), nonnegative=True)
    return Base(mass=mass, stiffness=k, damping=c)


def _voigt_rates(ms, axes, src, key):
    """Stiffness and damping of the axes without an element table: ``({axis: k}, {axis: c})``.

    ``stiffness``/``damping`` are three values (p, q, r) when no axis has an
    element table, else tables naming exactly the remaining axes
    (``{p = 150e3, q = 150e3}``): a value for an axis that an element table
    sets would be ignored, so it is an error rather than a silent no-op.
    """
    free = [a for a in AXIS_NAMES if a not in axes]
    rates = {}
    for rk, rule in (("stiffness", "N/m"), ("damping", "N s/m")):
        value = ms.get(rk)
        if value is None:
            if free:
                raise SystemFileError(f"{src}: key '{key}': missing key '{rk}' (required unless all three axes are "
                                      "given in 'axes')")
            rates[rk] = {}
            continue
        if isinstance(value, dict):
            given = [a for a in value if a in AXIS_NAMES]
            unknown = sorted(set(value) - set(AXIS_NAMES))
            if unknown:
                raise SystemFileError(f"{src}: key '{key}.{rk}.{unknown[0]}' is not an axis; axes: p, q, r")
        else:
            given = list(AXIS_NAMES)
        taken = [a for a in given if a in axes]
        if taken:
            a = taken[0]
            model = axes[a].get("model", "?") if isinstance(axes[a], dict) else "?"
            example = ", ".join(f"{f} = ..." for f in free)
            fix = f"give {rk} = {{{example}}} for the other axes only" if free else f"remove '{rk}'"
            raise SystemFileError(
                f"{src}: key '{key}.{rk}' gives a value for axis {a}, which [mounts.axes.{a}] (model {model!r}) "
                f"sets with its own rates, so the value would be ignored: {fix}")
        if isinstance(value, dict):
            missing = [a for a in free if a not in value]
            if missing:
                raise SystemFileError(f"{src}: key '{key}.{rk}': missing axis '{missing[0]}' ({rule})")
            vals = _chk(src, f"{key}.{rk}", [value[a] for a in free], shape=(len(free),), nonnegative=True)
        else:
            vals = _chk(src, f"{key}.{rk}", value, shape=(3,), nonnegative=True)
        rates[rk] = dict(zip(free, (float(v) for v in vals)))
    return rates["stiffness"], rates["damping"]


def system_from_dict(data, source="<dict>", base_dir=None, default_name="system"):
    """Build a :class:`MountingSystem` from a parsed system-file dict.

    Parameters
    ----------
    data : dict
        The system file's tables (format in the module docstring): keys
        ``powertrain`` (mass in kg, inertia in kg m^2, cg in m, crank axis),
        ``mounts`` (array of tables: position in m, orientation in deg, rates
        in N/m and N s/m or per-axis element tables), optional ``name``,
        ``description`` and ``base``.
    source : str
        Named in every message (the file name).
    base_dir : str or Path, optional
        Folder against which file names in element tables are resolved.
    default_name : str
        System name when ``data`` has no ``name``.

    Returns
    -------
    MountingSystem

    Raises
    ------
    SystemFileError
        Naming ``source``, the key and the rule broken.
    """
    src = source
    if not isinstance(data, dict):
        raise SystemFileError(f"{src}: a system must be a table (dict) with keys powertrain and mounts, got "
                              f"{type(data).__name__}")
    take_keys(data, src, required=("powertrain", "mounts"), optional=("name", "description", "base", "requirements",
                                                                      "static"))
    if "requirements" in data or "static" in data:
        from .requirements import requirements_from_dict

        requirements_from_dict(data, src)  # checked with the file; the study reads them
    name = check_text("name", data.get("name", default_name), where=src, what="key", error=SystemFileError)
    if "description" in data and not isinstance(data["description"], str):
        raise SystemFileError(f"{src}: key 'description' must be text, got {data['description']!r:.60}")

    pt = data["powertrain"]
    if not isinstance(pt, dict):
        raise SystemFileError(f"{src}: key 'powertrain' must be a table")
    take_keys(pt, f"{src}: key 'powertrain'", required=("mass", "inertia"), optional=("cg", "crank_axis"))
    mass = _chk(src, "powertrain.mass", pt["mass"], shape=(), positive=True)
    inertia = _chk(src, "powertrain.inertia", pt["inertia"], shape=(3, 3), positive_definite=True)
    cg = _chk(src, "powertrain.cg", pt.get("cg", [0.0, 0.0, 0.0]), shape=(3,))
    crank = _chk(src, "powertrain.crank_axis", pt.get("crank_axis", [1.0, 0.0, 0.0]), shape=(3,))
    if not np.max(np.abs(crank)) > 0:
        raise SystemFileError(f"{src}: key 'powertrain.crank_axis' = {crank.tolist()} must have non-zero length")
    powertrain = wrap_errors(src, "powertrain", Powertrain, mass=mass, inertia=inertia, cg=cg, crank_axis=crank)

    default_base = _base(data["base"], src, "base") if "base" in data else None

    mounts_spec = data["mounts"]
    if not isinstance(mounts_spec, list) or not mounts_spec:
        raise SystemFileError(f"{src}: key 'mounts' must be a non-empty array of tables ([[mounts]])")
    mounts, seen = [], set()
    for i, ms in enumerate(mounts_spec):
        key = f"mounts[{i}]"
        if not isinstance(ms, dict):
            raise SystemFileError(f"{src}: key '{key}' must be a table")
        take_keys(ms, f"{src}: key '{key}'", required=("name", "position"),
                  optional=("orientation_deg", "stiffness", "damping", "axes", "base"))
        mname = ms["name"]
        if not isinstance(mname, str):
            raise SystemFileError(f"{src}: key '{key}.name' must be text, got {mname!r}")
        if mname in seen:
            raise SystemFileError(f"{src}: key '{key}.name' = {mname!r} duplicates an earlier mount name")
        seen.add(mname)
        key = f"mounts[{i}] ({mname})"
        pos = _chk(src, f"{key}.position", ms["position"], shape=(3,))
        ori = _chk(src, f"{key}.orientation_deg", ms.get("orientation_deg", [0.0, 0.0, 0.0]), shape=(3,))
        axes = ms.get("axes", {})
        if not isinstance(axes, dict):
            raise SystemFileError(f"{src}: key '{key}.axes' must be a table with entries p, q, r")
        take_keys(axes, f"{src}: key '{key}.axes'", optional=AXIS_NAMES)
        k, c = _voigt_rates(ms, axes, src, key)
        elements = []
        for ax in AXIS_NAMES:
            if ax in axes:
                elements.append(element_from_spec(axes[ax], where=f"{src}: key '{key}.axes.{ax}'",
                                                  base_dir=base_dir))
            else:
                elements.append(wrap_errors(src, f"{key}.stiffness", VoigtElement, k=k[ax], c=c[ax]))
        base = _base(ms["base"], src, f"{key}.base") if "base" in ms else default_base
        mounts.append(wrap_errors(src, key, Mount, name=mname, position=pos, orientation_deg=ori,
                            elements=tuple(elements), base=base))
    return wrap_errors(src, "mounts", MountingSystem, powertrain=powertrain, mounts=tuple(mounts), name=name)


# ----------------------------------------------------------------------------- writing
def _floats(a):
    return np.asarray(a, dtype=float).tolist()


def _element_table(element, where):
    """File table of one non-Voigt element: ``preset`` plus the fields that differ from it, or every field."""
    from ..mounts.active import Actuator
    from ..mounts.presets import PRESETS

    model = getattr(element, "model", None)
    if isinstance(element, TabulatedElement):
        return dict(model="tabulated", frequency_hz=_floats(element.frequency_hz),
                    stiffness=_floats(element.stiffness), damping=_floats(element.damping))
    if model not in MODELS or not dataclasses.is_dataclass(element) or model in ("voigt", "tabulated",
                                                                                 "quasilinear"):
        raise ParameterError(f"write_system: {where} is a {type(element).__name__} (model {model!r}), which has no "
                             "table in system files")
    fields = [f.name for f in dataclasses.fields(element)]

    def differs(preset):
        return [f for f in fields if getattr(element, f) != getattr(preset, f)]

    candidates = sorted((len(differs(e)), n) for n, e in PRESETS.items() if type(e) is type(element))
    table = dict(model=model)
    keys = fields
    if candidates and candidates[0][0] < len(fields):
        name = candidates[0][1]
        table["preset"] = name
        keys = differs(PRESETS[name])
    for f in keys:
        v = getattr(element, f)
        if isinstance(v, Actuator):
            act = {a.name: float(getattr(v, a.name)) for a in dataclasses.fields(v) if getattr(v, a.name) is not None}
            if act or "preset" in table:  # an ideal actuator is the default; against a preset say it
                table["actuator"] = act
        elif v is not None:
            table[f] = float(v)
    return table


def _base_table(base, where):
    if isinstance(base, Base):
        return {"model": "mass-spring-damper", "mass": float(base.mass), "stiffness": _floats(base.stiffness),
                "damping": _floats(base.damping)}
    K = np.asarray(base.stiffness)
    diag = np.einsum("fii->fi", K)
    if not np.array_equal(K, np.einsum("fi,ij->fij", diag, np.eye(3))):
        raise ParameterError(f"write_system: {where}: a base FRF with coupled (non-diagonal) stiffness has no table "
                             "in system files (they hold the diagonal x, y, z only)")
    return {"model": "frf", "frequency_hz": _floats(base.frequency_hz), "stiffness_re": _floats(diag.real),
            "stiffness_im": _floats(diag.imag)}


def system_to_dict(system, requirements=None, static=None, description=None):
    """The system-file dict of a :class:`MountingSystem` (what :func:`system_from_dict` reads back).

    Every mount is written with its position, orientation, the Voigt rates of
    its Voigt axes and an element table for each other axis (a preset with
    the parameters that differ from it, or every parameter), and its base.

    Parameters
    ----------
    system : MountingSystem
    requirements : sequence of Constraint, optional
        Written as ``[[requirements]]`` (checked by ``activemount study``).
    static : StaticLoad, optional
        Load case of the static-deflection requirement, written as ``[static]``.
    description : str, optional

    Returns
    -------
    dict

    Raises
    ------
    ParameterError
        For an element or base that system files cannot describe (a custom
        element model, a base FRF with coupled axes).
    """
    from ..system.model import MountingSystem

    if not isinstance(system, MountingSystem):
        raise ParameterError(f"system_to_dict: parameter 'system' must be a MountingSystem, got "
                             f"{type(system).__name__}")
    pt = system.powertrain
    out = {"name": system.name}
    if description:
        out["description"] = str(description)
    out["powertrain"] = {"mass": float(pt.mass), "inertia": _floats(pt.inertia), "cg": _floats(pt.cg),
                         "crank_axis": _floats(pt.crank_axis)}
    mounts = []
    for m in system.mounts:
        md = {"name": m.name, "position": _floats(m.position), "orientation_deg": _floats(m.orientation_deg)}
        voigt = {a: e for a, e in zip(AXIS_NAMES, m.elements) if type(e) is VoigtElement}
        if len(voigt) == 3:
            md["stiffness"] = [float(e.k) for e in voigt.values()]
            md["damping"] = [float(e.c) for e in voigt.values()]
        elif voigt:
            md["stiffness"] = {a: float(e.k) for a, e in voigt.items()}
            md["damping"] = {a: float(e.c) for a, e in voigt.items()}
        axes = {a: _element_table(e, f"element {m.name}_{a}") for a, e in zip(AXIS_NAMES, m.elements)
                if a not in voigt}
        if axes:
            md["axes"] = axes
        if m.base is not None:
            md["base"] = _base_table(m.base, f"mount {m.name!r} base")
        mounts.append(md)
    out["mounts"] = mounts
    if static is not None:
        out["static"] = {"torque_nm": float(static.torque_nm), "gravity": _floats(static.gravity)}
    if requirements:
        out["requirements"] = [_requirement_table(c) for c in requirements]
    return out


def _requirement_table(c):
    q = c.quantity
    t = {"quantity": q.name}
    if q.mode is not None:
        t["mode"] = q.mode
    if q.frequency_hz is not None:
        t["frequency_hz"] = float(q.frequency_hz)
    for b in ("lower", "upper"):
        if getattr(c, b) is not None:
            t[b] = float(getattr(c, b))
    return t


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # the shortest text that reads back as the same float
    if isinstance(v, str):
        return json.dumps(v)  # JSON's escapes are valid TOML basic-string escapes
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise ParameterError(f"toml_text: value {v!r} of type {type(v).__name__} has no TOML form")


def _toml_key(k):
    return k if k.replace("_", "").replace("-", "").isalnum() and k.isascii() else json.dumps(k)


#: Keys whose table values are written inline (``stiffness = {p = ..., q = ...}``), not as ``[sections]``.
_INLINE = frozenset({"stiffness", "damping", "actuator"})


def _toml_table(d, prefix, lines):
    """Plain keys first, then sub-tables ``[prefix.key]`` and arrays of tables ``[[prefix.key]]``."""
    def is_tables(v):
        return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)

    def section(k, v):
        return (isinstance(v, dict) and k not in _INLINE) or is_tables(v)

    for k, v in d.items():
        if not section(k, v):
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    for k, v in d.items():
        if section(k, v):
            name = f"{prefix}.{_toml_key(k)}" if prefix else _toml_key(k)
            for item in (v if is_tables(v) else [v]):
                if is_tables(v) or any(not section(kk, vv) for kk, vv in item.items()):
                    lines += ["", f"[[{name}]]" if is_tables(v) else f"[{name}]"]
                # a table of tables only ([mounts.axes]) needs no header of its own
                _toml_table(item, name, lines)


def toml_text(data, header=None):
    """TOML text of a dict of plain data (tables, arrays of tables, numbers, text, arrays).

    Floats are written with the shortest text that reads back as the same
    number, so ``tomllib.loads(toml_text(d)) == d`` for such data.

    Parameters
    ----------
    data : dict
    header : str or list of str, optional
        Comment lines at the top.

    Returns
    -------
    str
    """
    lines = []
    if header:
        for h in [header] if isinstance(header, str) else header:
            lines += [f"# {ln}".rstrip() for ln in str(h).splitlines()]
        lines.append("")
    _toml_table(data, "", lines)
    return "\n".join(lines).strip("\n") + "\n"


def write_system(system, path, *, header=None, requirements=None, static=None, description=None):
    """Write a complete system file that :func:`load_system` reads back into the same system.

    The file is written to a temporary file beside ``path`` and renamed into
    place, so a reader never sees half a file; it gets the mode of any newly
    created file (``0o666`` less the umask).

    Parameters
    ----------
    system : MountingSystem
    path : str or Path
    header : str or list of str, optional
        Comment lines at the top of the file (e.g. where the system came from).
    requirements, static, description
        See :func:`system_to_dict`.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ParameterError
        For a system that system files cannot describe, or when the file
        cannot be written (the message names the path and the reason).

    Examples
    --------
    >>> import tempfile, pathlib, activemount
    >>> from activemount.io import shipped_file
    >>> s = activemount.load_system(shipped_file("systems", "transverse_4mount.toml"))
    >>> p = write_system(s, pathlib.Path(tempfile.mkdtemp()) / "copy.toml")
    >>> bool(abs(activemount.load_system(p).modes().natural_frequency_hz - s.modes().natural_frequency_hz).max() == 0)
    True
    """
    path = Path(path)
    text = toml_text(system_to_dict(system, requirements=requirements, static=static, description=description),
                     header=header)
    try:
        with atomic_output(path) as tmp:
            tmp.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise ParameterError(f"{path}: cannot write the system file ({exc.strerror or exc})") from None
    return path
