"""Element tables of system and parameter files, and the registry of element models.

A file describes one axis of a mount as a table with a ``model`` key and that
model's parameters, e.g. ``{model = "hydraulic", preset = "mount_D", R_i = 5e7}``.
Each model has a factory ``factory(params, where, base_dir) -> Element``
registered under its name; :func:`register_model` adds more.  Built-in models:

``voigt``
    ``k`` (N/m), ``c`` (N s/m, default 0).
``tabulated``
    ``file`` (CSV with columns ``frequency_hz, stiffness_n_per_m,
    damping_n_s_per_m``) or the arrays ``frequency_hz``, ``stiffness``,
    ``damping``.
``hydraulic``
    ``preset`` and/or the :class:`~activemount.mounts.HydraulicMount` fields;
    optional ``load_sensor = true`` (or ``{A_r, k_r, b_r}``, the estimator's
    values): a load-sensed mount whose force estimate is the plant output
    ``<mount>_F<axis>_est`` (:mod:`activemount.mounts.load_sensing`).
``active-hydraulic``, ``active-piezo``
    ``preset`` and/or the fields of the active mount, ``actuator = {...}``.
``quasilinear``
    ``data`` (stiffness CSV), ``amplitude_mm``, ``regime``, ``A_r``: the
    quasi-linear model estimated from the file, taken at one amplitude.
``measured``
    ``data`` (stiffness CSV), ``amplitude_mm`` (needed when the file holds
    several amplitudes), optional ``order``, ``tol``, ``passive`` (default
    true), ``f_min_hz``, ``f_max_hz``: the measured spectrum at that amplitude
    as a stable, passive, minimal rational element
    (:func:`activemount.mounts.rational.fit_rational`), so a measured mount
    enters ``plant()``, ``modes()`` and the synthesis.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ..deprecation import take_renamed
from ..errors import ParameterError, SolverError, SystemFileError
from ..mounts.active import Actuator, HydraulicActiveMount, PiezoActiveMount
from ..mounts.elements import TabulatedElement, VoigtElement
from ..mounts.hydraulic import HydraulicMount
from ..mounts.presets import get_preset
from ..validation import check
from ._common import take_keys
from .files import as_path, read_csv, read_toml, resolve_relative

__all__ = [
    "MODELS",
    "RATE_TABLE_COLUMNS",
    "element_from_spec",
    "load_element",
    "read_rate_table",
    "register_model",
    "take_keys",
]

#: Registered element models: name -> factory(params, where, base_dir).
MODELS = {}

#: Columns of a tabulated element's rate table (CSV).
RATE_TABLE_COLUMNS = ("frequency_hz", "stiffness_n_per_m", "damping_n_s_per_m")


def register_model(name, factory):
    """Register an element model under ``name`` for use in files.

    Parameters
    ----------
    name : str
        The value of ``model`` in a file table.
    factory : callable
        ``factory(params, where, base_dir) -> Element`` with ``params`` the
        table without ``model`` (dict), ``where`` the file and key for
        messages, ``base_dir`` the folder of relative file names.

    Returns
    -------
    callable
        ``factory``, so the function can be used as a decorator.
    """
    if not isinstance(name, str) or not name:
        raise ParameterError(f"register_model: name must be non-empty text, got {name!r}")
    if not callable(factory):
        raise ParameterError(f"register_model: factory for {name!r} must be callable")
    MODELS[name] = factory
    return factory


def element_from_spec(spec, where="element", base_dir=None):
    """Build an element from a file table.

    Parameters
    ----------
    spec : dict
        Table with a ``model`` key (a registered model, see the module
        docstring) and its parameters.
    where : str
        File and key for messages, e.g. ``"systems/x.toml: mounts.right.axes.r"``.
    base_dir : path, optional
        Folder against which relative file names in the table are resolved.

    Returns
    -------
    Element

    Raises
    ------
    SystemFileError
        Naming ``where`` and the offending key or value.
    """
    if not isinstance(spec, dict):
        raise SystemFileError(f"{where}: must be a table with a 'model' key, got {type(spec).__name__}")
    params = dict(spec)
    model = params.pop("model", None)
    if model is None:
        raise SystemFileError(f"{where}: missing key 'model'; known models: {', '.join(sorted(MODELS))}")
    if not isinstance(model, str) or model not in MODELS:
        raise SystemFileError(f"{where}: key 'model' = {model!r} is not a known model; known models: "
                              f"{', '.join(sorted(MODELS))}")
    try:
        return MODELS[model](params, f"{where}", base_dir)
    except SystemFileError:
        raise
    except (ParameterError, TypeError) as exc:
        raise SystemFileError(f"{where}: {exc}") from None


def load_element(path):
    """Load one element from a parameter file.

    The file holds one element table at top level, e.g.::

        name = "my mount"          # optional
        model = "hydraulic"
        preset = "mount_D"         # or every parameter explicitly
        R_i = 6.0e7                # N s/m^5, overrides the preset

    Parameters
    ----------
    path : str or Path
        The parameter file (TOML); file names in it (rate tables) are relative
        to its folder.

    Returns
    -------
    name : str
        Key ``name``, default the file stem.
    element : Element
        The element built by :func:`element_from_spec`.

    Raises
    ------
    SystemFileError
        Naming the file and the offending key or value.
    """
    path = as_path(path, "load_element", "parameter file")
    spec = read_toml(path, what="parameter file")
    name = spec.pop("name", path.stem)
    if not isinstance(name, str):
        raise SystemFileError(f"{path}: key 'name' must be text, got {name!r}")
    return name, element_from_spec(spec, where=f"{path}", base_dir=path.parent)


# ----------------------------------------------------------------------------- built-in models
def _voigt(params, where, base_dir):
    take_keys(params, where, required=("k",), optional=("c",))
    return VoigtElement(k=params["k"], c=params.get("c", 0.0))


def read_rate_table(path):
    """Frequency (Hz), stiffness (N/m) and damping (N s/m) columns of a rate-table CSV.

    Parameters
    ----------
    path : str or Path
        CSV file with the columns ``frequency_hz, stiffness_n_per_m,
        damping_n_s_per_m`` (:data:`RATE_TABLE_COLUMNS`), at least two rows.

    Returns
    -------
    f_hz, k, c : ndarray
        The three columns, shape ``(n,)`` each: frequency (Hz), stiffness
        (N/m) and viscous damping (N s/m).

    Raises
    ------
    DataFileError
        Naming the file, row and column of a missing or bad value.
    """
    table = read_csv(path, RATE_TABLE_COLUMNS, min_rows=2, what="rate table")
    return tuple(table[c] for c in RATE_TABLE_COLUMNS)


def _tabulated(params, where, base_dir):
    if "file" in params:
        take_keys(params, where, required=("file",))
        if not isinstance(params["file"], str):
            raise SystemFileError(f"{where}: key 'file' must be a file name (text), got {params['file']!r}")
        try:
            f, k, c = read_rate_table(resolve_relative(base_dir, params["file"]))
        except ParameterError as exc:
            raise SystemFileError(f"{where}: key 'file': {exc}") from None
    else:
        take_keys(params, where, required=("frequency_hz", "stiffness", "damping"))
        f, k, c = params["frequency_hz"], params["stiffness"], params["damping"]
    return TabulatedElement(frequency_hz=f, stiffness=k, damping=c)


def _field_names(cls):
    return [f.name for f in dataclasses.fields(cls)]


def _required_fields(cls):
    return [f.name for f in dataclasses.fields(cls)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]


def _load_sensor(mount, value, where):
    """A :class:`LoadSensedMount` from ``load_sensor = true`` (nominal) or ``{A_r, k_r, b_r}`` (the estimator's)."""
    from ..mounts.load_sensing import LoadSensedMount, LoadSensor

    if value is True:
        return LoadSensedMount(mount)
    if value is False:
        return mount
    if not isinstance(value, dict):
        raise SystemFileError(f"{where}: must be true, false or a table with keys A_r, k_r, b_r, got {value!r}")
    take_keys(value, where, optional=("A_r", "k_r", "b_r"))
    nominal = LoadSensor.nominal(mount)
    sensor = LoadSensor(**{k: value.get(k, getattr(nominal, k)) for k in ("A_r", "k_r", "b_r")})
    return LoadSensedMount(mount, sensor)


def _hydraulic(params, where, base_dir):
    fields = _field_names(HydraulicMount)
    params = dict(params)
    sensor = params.pop("load_sensor", None)
    if "preset" in params:
        take_keys(params, where, required=("preset",), optional=fields)
        base = get_preset(params.pop("preset"), kind=HydraulicMount, where=where)
        mount = base.replace(**params) if params else base
    else:
        take_keys(params, where, required=_required_fields(HydraulicMount), optional=fields)
        mount = HydraulicMount(**params)
    return mount if sensor is None else _load_sensor(mount, sensor, f"{where}.load_sensor")


_ACTUATOR_KEYS = tuple(_field_names(Actuator))


def _actuator_from_spec(value, where):
    if not isinstance(value, dict):
        raise SystemFileError(f"{where}: must be a table with keys {', '.join(_ACTUATOR_KEYS)}, "
                              f"got {type(value).__name__}")
    # former key names (peak_force_n) are still read, with a DeprecationWarning naming the new key
    value = take_renamed(value, Actuator._renamed_fields, where, what="key", error=SystemFileError)
    take_keys(value, where, optional=_ACTUATOR_KEYS)
    return Actuator(**value)


def _active_factory(cls):
    fields = _field_names(cls)

    def factory(params, where, base_dir):
        # deprecated field names (c_r, A_T, ...) are still read, with a DeprecationWarning naming the new key
        params = take_renamed(dict(params), cls._renamed_fields, where, what="key", error=SystemFileError)
        if "actuator" in params:
            params["actuator"] = _actuator_from_spec(params["actuator"], f"{where}.actuator")
        if "preset" in params:
            take_keys(params, where, required=("preset",), optional=fields)
            base = get_preset(params.pop("preset"), kind=cls, where=where)
            return base.replace(**params) if params else base
        take_keys(params, where, required=_required_fields(cls), optional=fields)
        return cls(**params)

    return factory


@functools.lru_cache(maxsize=32)
def _cached_quasilinear(path, mtime_ns, size, regime, A_r):
    # The estimate is the slow part of loading such a file; a file changed on disk (mtime, size) is re-fitted.
    from ..mounts.quasilinear import estimate_quasilinear
    from .stiffness import read_stiffness_data

    return estimate_quasilinear(read_stiffness_data(path), regime=regime, A_r=A_r)


def _quasilinear(params, where, base_dir):
    """``{model = "quasilinear", data = "file.csv", regime = "low", amplitude_mm = 1.0[, A_r = ...]}``."""
    from ..mounts.quasilinear import REGIMES

    take_keys(params, where, required=("data", "amplitude_mm"), optional=("regime", "A_r"))
    if not isinstance(params["data"], str):
        raise SystemFileError(f"{where}: key 'data' must be a file name (text), got {params['data']!r}")
    path = resolve_relative(base_dir, params["data"])
    regime = params.get("regime", "low")
    if regime not in REGIMES:
        raise SystemFileError(f"{where}: key 'regime' = {regime!r} must be one of {', '.join(REGIMES)}")
    A_r = check("A_r", params.get("A_r"), shape=(), positive=True, allow_none=True, where=where)
    X = check("amplitude_mm", params["amplitude_mm"], shape=(), positive=True, where=where)
    try:
        st = path.stat()
    except OSError:
        raise SystemFileError(f"{where}: key 'data' = '{path}': no such file") from None
    try:
        mount = _cached_quasilinear(str(path.resolve()), st.st_mtime_ns, st.st_size, regime, A_r)
    except ParameterError as exc:
        raise SystemFileError(f"{where}: key 'data': {exc}") from None
    return mount.at(X)


@functools.lru_cache(maxsize=32)
def _cached_rational(path, mtime_ns, size, amplitude_mm, order, tol, passive, band):
    # The fit is the slow part; a file changed on disk (mtime, size) is fitted again.
    from ..mounts.rational import fit_rational
    from .stiffness import read_stiffness_data

    data = read_stiffness_data(path, min_points=1)
    amps = data.amplitudes_mm
    if amplitude_mm is None:
        if amps.size != 1:
            raise ParameterError(f"{path}: holds amplitudes {', '.join(f'{a:g}' for a in amps)} mm; "
                                 "choose one with the key 'amplitude_mm'")
        amplitude_mm = float(amps[0])
    f, K = data.select(*band).at(amplitude_mm)
    return fit_rational(f, K, order=order, tol=tol, passive=passive,
                        where=f"{path} at {amplitude_mm:g} mm, {band[0]:g}-{band[1]:g} Hz")


def _measured(params, where, base_dir):
    """``{model = "measured", data = "file.csv"[, amplitude_mm, order, tol, passive, f_min_hz, f_max_hz]}``."""
    from ..mounts.rational import DEFAULT_TOLERANCE

    take_keys(params, where, required=("data",),
              optional=("amplitude_mm", "order", "tol", "passive", "f_min_hz", "f_max_hz"))
    if not isinstance(params["data"], str):
        raise SystemFileError(f"{where}: key 'data' must be a file name (text), got {params['data']!r}")
    path = resolve_relative(base_dir, params["data"])
    X = check("amplitude_mm", params.get("amplitude_mm"), shape=(), positive=True, allow_none=True, where=where)
    order = params.get("order")
    if order is not None:
        order = int(check("order", order, shape=(), integer=True, lower=1, where=where))
    tol = check("tol", params.get("tol", DEFAULT_TOLERANCE), shape=(), positive=True, where=where)
    passive = params.get("passive", True)
    if not isinstance(passive, bool):
        raise SystemFileError(f"{where}: key 'passive' must be true or false, got {passive!r}")
    lo = check("f_min_hz", params.get("f_min_hz", 0.0), shape=(), nonnegative=True, where=where)
    hi = check("f_max_hz", params.get("f_max_hz", np.inf), shape=(), positive=True, finite=False, where=where)
    if not hi > lo:
        raise SystemFileError(f"{where}: keys 'f_min_hz' = {lo:g} and 'f_max_hz' = {hi:g} violate the rule: "
                              "f_min_hz < f_max_hz")
    try:
        st = path.stat()
    except OSError:
        raise SystemFileError(f"{where}: key 'data' = '{path}': no such file") from None
    try:
        return _cached_rational(str(path.resolve()), st.st_mtime_ns, st.st_size, X, order, tol, passive, (lo, hi))
    except (ParameterError, SolverError) as exc:
        raise SystemFileError(f"{where}: key 'data': {exc}") from None


register_model("voigt", _voigt)
register_model("tabulated", _tabulated)
register_model("hydraulic", _hydraulic)
register_model("active-hydraulic", _active_factory(HydraulicActiveMount))
register_model("active-piezo", _active_factory(PiezoActiveMount))
register_model("quasilinear", _quasilinear)
register_model("measured", _measured)
