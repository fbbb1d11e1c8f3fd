"""Old names kept working: renamed keywords, fields and attributes, and moved names and modules.

One quantity has one name in the package (``b_r`` for a rubber damping,
``torque_nm`` for a torque amplitude, ``ax`` for matplotlib axes).  Where an
old name was public it is still accepted for a while: the call works as with
the new name and a :class:`DeprecationWarning` names the new one.  Giving both
the old and the new name is an error, never a silent choice.

Public names that moved to another module, and modules that moved, are listed
in :data:`MOVED_NAMES` and :data:`MOVED_MODULES` (the one inventory); public
names renamed in place, in :data:`RENAMED_NAMES`.  The old
location resolves them on first use through a PEP 562 module ``__getattr__``
(:func:`moved_getattr`, :func:`moved_module`, or the ``deprecated`` table of
:func:`activemount._lazy.lazy_exports`), so importing it imports nothing of
the new home, and each look-up warns with the new place.  Old names are in no
``__all__`` and no ``dir()``.
"""

from __future__ import annotations

import functools
import importlib
import sys
import warnings

from .errors import ActiveMountDeprecationWarning, ParameterError

__all__ = ["warn_renamed", "take_renamed", "renamed_keywords", "renamed_fields", "deprecated_alias",
           "RenamedKeyDict", "MOVED_NAMES", "RENAMED_NAMES", "MOVED_MODULES", "moved_names", "resolve_moved",
           "moved_getattr", "moved_module"]

#: Public names that moved, old dotted name -> new dotted name (the module that defines the name, or the
#: package that re-exports it): every file format lives in :mod:`activemount.io`, the Table 1(a)
#: reproduction in :mod:`activemount.reproductions`, active control (actuator limits, the sinusoidal
#: optimum, engines, feedforward, comparison) in :mod:`activemount.active`.  Names are unchanged.
MOVED_NAMES = {
    # modules that no longer exist (shims: see MOVED_MODULES)
    "activemount.files.load_element": "activemount.io.load_element",
    "activemount.files.read_toml": "activemount.io.read_toml",
    "activemount.shipped.DEFAULT_SYSTEM": "activemount.io.DEFAULT_SYSTEM",
    "activemount.shipped.resolve_system": "activemount.io.resolve_system",
    "activemount.shipped.shipped_dir": "activemount.io.shipped_dir",
    "activemount.shipped.shipped_file": "activemount.io.shipped_file",
    "activemount.stiffness_data.COLUMNS": "activemount.io.stiffness.COLUMNS",
    "activemount.stiffness_data.MIN_POINTS_PER_AMPLITUDE": "activemount.mounts.stiffness_data.MIN_POINTS_PER_AMPLITUDE",
    "activemount.stiffness_data.StiffnessData": "activemount.mounts.StiffnessData",
    "activemount.stiffness_data.read_stiffness_data": "activemount.io.read_stiffness_data",
    "activemount.stiffness_data.write_stiffness_data": "activemount.io.write_stiffness_data",
    "activemount.mounts.registry.MODELS": "activemount.io.MODELS",
    "activemount.mounts.registry.element_from_spec": "activemount.io.element_from_spec",
    "activemount.mounts.registry.register_model": "activemount.io.register_model",
    "activemount.mounts.registry.take_keys": "activemount.io.elements.take_keys",
    "activemount.system.loader.load_system": "activemount.io.load_system",
    "activemount.system.loader.system_from_dict": "activemount.io.system_from_dict",
    "activemount.sweep.spec.OptimizationSpec": "activemount.io.OptimizationSpec",
    "activemount.sweep.spec.SweepSpec": "activemount.io.SweepSpec",
    "activemount.sweep.spec.load_optimization_spec": "activemount.io.load_optimization_spec",
    "activemount.sweep.spec.load_sweep_spec": "activemount.io.load_sweep_spec",
    "activemount.synthesis.design.Design": "activemount.io.Design",
    "activemount.synthesis.design.OBJECTIVES": "activemount.io.design.NORMS",
    "activemount.synthesis.design.PLANT_SOURCES": "activemount.io.design.PLANT_SOURCES",
    "activemount.synthesis.design.load_design": "activemount.io.load_design",
    "activemount.synthesis.design.register_plant_source": "activemount.io.register_plant_source",
    "activemount.synthesis.design.run_design": "activemount.io.run_design",
    "activemount.synthesis.design.weight_from_spec": "activemount.io.weight_from_spec",
    # activemount.active_input -> activemount.active
    "activemount.active_input.P_VAPOUR_PA": "activemount.active.P_VAPOUR_PA",
    "activemount.active_input.ActuatorLimits": "activemount.active.ActuatorLimits",
    "activemount.active_input.ActuatorCheck": "activemount.active.ActuatorCheck",
    "activemount.active_input.SinusoidalInputResult": "activemount.active.SinusoidalInputResult",
    "activemount.active_input.actuator_limits": "activemount.active.actuator_limits",
    "activemount.active_input.check_actuators": "activemount.active.check_actuators",
    "activemount.active_input.least_squares_bound": "activemount.active.least_squares_bound",
    "activemount.active_input.optimal_sinusoidal_input": "activemount.active.optimal_sinusoidal_input",
    "activemount.active_input.sinusoidal_response": "activemount.active.sinusoidal_response",
    "activemount.active_input.project_onto_discs": "activemount.active.project_onto_discs",
    "activemount.active_input.force_outputs": "activemount.active.force_outputs",
    # activemount.feedforward -> activemount.active
    "activemount.feedforward.simulate_fxlms": "activemount.active.feedforward.simulate_fxlms",
    "activemount.feedforward.harmonic_fxlms": "activemount.active.feedforward.harmonic_fxlms",
    "activemount.feedforward.order_sweep": "activemount.active.feedforward.order_sweep",
    "activemount.feedforward.order_amplitudes": "activemount.active.feedforward.order_amplitudes",
    "activemount.feedforward.convergence_cycles": "activemount.active.feedforward.convergence_cycles",
    "activemount.feedforward.harmonic_convergence_cycles": "activemount.active.feedforward.harmonic_convergence_cycles",
    "activemount.feedforward.sample_rate_rule": "activemount.active.feedforward.sample_rate_rule",
    "activemount.feedforward.FxLMSInfo": "activemount.active.feedforward.FxLMSInfo",
    "activemount.feedforward.HarmonicFxLMSResult": "activemount.active.feedforward.HarmonicFxLMSResult",
    "activemount.feedforward.OrderSweepResult": "activemount.active.feedforward.OrderSweepResult",
    "activemount.feedforward.EngineOrderResult": "activemount.active.feedforward.EngineOrderResult",
    "activemount.feedforward.run_engine_orders": "activemount.active.feedforward.run_engine_orders",
    "activemount.feedforward.FxLMSDivergenceError": "activemount.active.feedforward.FxLMSDivergenceError",
    "activemount.feedforward.FxLMSDivergenceWarning": "activemount.active.feedforward.FxLMSDivergenceWarning",
    "activemount.feedforward.DEFAULT_STEP_SIZE": "activemount.active.feedforward.DEFAULT_STEP_SIZE",
    "activemount.feedforward.SAMPLES_PER_CYCLE": "activemount.active.feedforward.SAMPLES_PER_CYCLE",
    # activemount.sdof -> activemount.active
    "activemount.sdof.ActiveSDOF": "activemount.active.ActiveSDOF",
    "activemount.sdof.STANDARD_GRAVITY": "activemount.active.sdof.STANDARD_GRAVITY",
    # activemount.engine -> activemount.active
    "activemount.engine.OrderTorque": "activemount.active.OrderTorque",
    "activemount.engine.Engine": "activemount.active.Engine",
    "activemount.engine.SpeedProfile": "activemount.active.SpeedProfile",
    "activemount.engine.order_frequency_hz": "activemount.active.order_frequency_hz",
    "activemount.engine.demodulate": "activemount.active.demodulate",
    "activemount.engine.order_track": "activemount.active.order_track",
    "activemount.engine.slider_crank_order_torques": "activemount.active.slider_crank_order_torques",
    "activemount.engine.inline_four": "activemount.active.inline_four",
    "activemount.engine.with_orders": "activemount.active.with_orders",
    # activemount.comparison -> activemount.active
    "activemount.comparison.ComparisonLine": "activemount.active.ComparisonLine",
    "activemount.comparison.ActiveControlComparison": "activemount.active.ActiveControlComparison",
    "activemount.comparison.EngineOrderComparison": "activemount.active.EngineOrderComparison",
    "activemount.comparison.compare_active_control": "activemount.active.compare_active_control",
    "activemount.comparison.compare_engine_orders": "activemount.active.compare_engine_orders",
    "activemount.comparison.AMPLIFICATION_BAND_HZ": "activemount.active.comparison.AMPLIFICATION_BAND_HZ",
    "activemount.comparison.BAND_POINTS": "activemount.active.comparison.BAND_POINTS",
    "activemount.comparison.PLOT_POINTS": "activemount.active.comparison.PLOT_POINTS",
    "activemount.comparison.TABLE_RPM": "activemount.active.comparison.TABLE_RPM",
    # activemount.synthesis.device -> activemount.active
    "activemount.synthesis.device.SystemDevice": "activemount.active.SystemDevice",
    # activemount.cli.outputs -> activemount.io.outputs
    "activemount.cli.outputs.check_outputs": "activemount.io.outputs.check_outputs",
    "activemount.cli.outputs.check_output_file": "activemount.io.outputs.check_output_file",
    "activemount.cli.outputs.check_figure_file": "activemount.io.outputs.check_figure_file",
    "activemount.cli.outputs.check_output_dir": "activemount.io.outputs.check_output_dir",
    "activemount.cli.outputs.figure_formats": "activemount.io.outputs.figure_formats",
    "activemount.cli.outputs.FILE_OPTIONS": "activemount.io.outputs.FILE_OPTIONS",
    "activemount.cli.outputs.FIGURE_OPTIONS": "activemount.io.outputs.FIGURE_OPTIONS",
    "activemount.cli.outputs.INPUT_OPTIONS": "activemount.io.outputs.INPUT_OPTIONS",
    # packages and modules that remain
    "activemount.mounts.MODELS": "activemount.io.MODELS",
    "activemount.mounts.element_from_spec": "activemount.io.element_from_spec",
    "activemount.mounts.register_model": "activemount.io.register_model",
    "activemount.mounts.read_profile": "activemount.io.read_profile",
    "activemount.mounts.realistic_profile": "activemount.io.realistic_profile",
    "activemount.mounts.TABLE1_RISE_TIME_S": "activemount.reproductions.TABLE1_RISE_TIME_S",
    "activemount.mounts.TABLE1_STEPS": "activemount.reproductions.TABLE1_STEPS",
    "activemount.mounts.table1_comparison": "activemount.reproductions.table1_comparison",
    "activemount.mounts.excitation.REALISTIC_PROFILE_PATH": "activemount.io.profile.REALISTIC_PROFILE_PATH",
    "activemount.mounts.excitation.read_profile": "activemount.io.read_profile",
    "activemount.mounts.excitation.realistic_profile": "activemount.io.realistic_profile",
    "activemount.mounts.excitation.TABLE1_RISE_TIME_S": "activemount.reproductions.TABLE1_RISE_TIME_S",
    "activemount.mounts.excitation.TABLE1_STEPS": "activemount.reproductions.TABLE1_STEPS",
    "activemount.mounts.excitation.Table1Case": "activemount.reproductions.Table1Case",
    "activemount.mounts.transient.Table1Comparison": "activemount.reproductions.Table1Comparison",
    "activemount.mounts.transient.Table1Row": "activemount.reproductions.Table1Row",
    "activemount.mounts.transient.table1_comparison": "activemount.reproductions.table1_comparison",
    "activemount.system.load_system": "activemount.io.load_system",
    "activemount.system.system_from_dict": "activemount.io.system_from_dict",
    "activemount.sweep.OptimizationSpec": "activemount.io.OptimizationSpec",
    "activemount.sweep.SweepSpec": "activemount.io.SweepSpec",
    "activemount.sweep.load_optimization_spec": "activemount.io.load_optimization_spec",
    "activemount.sweep.load_sweep_spec": "activemount.io.load_sweep_spec",
    "activemount.synthesis.load_design": "activemount.io.load_design",
    "activemount.synthesis.register_plant_source": "activemount.io.register_plant_source",
    "activemount.synthesis.run_design": "activemount.io.run_design",
    "activemount.synthesis.weight_from_spec": "activemount.io.weight_from_spec",
    "activemount.synthesis.SystemDevice": "activemount.active.SystemDevice",
}

#: Public names renamed where they are (issue 23, one name per quantity), old dotted name -> new dotted name.
#: They resolve like :data:`MOVED_NAMES` (the old name at its place, with a warning naming the new one).
RENAMED_NAMES = {
    "activemount.mounts.load_sensing.LoadSensingError": "activemount.mounts.load_sensing.LoadSensingAccuracy",
    "activemount.synthesis.preconditions.OBJECTIVES": "activemount.synthesis.preconditions.NORMS",
    "activemount.io.design.OBJECTIVES": "activemount.io.design.NORMS",
    "activemount.sweep.optimize.Objective": "activemount.sweep.optimize.Goal",
    "activemount.sweep.Objective": "activemount.sweep.Goal",
}

#: Modules that moved, old module -> the module(s) that hold its names now.  Each old path is a shim
#: (:func:`moved_module`) that resolves the names of :data:`MOVED_NAMES` under it, and is a deprecated
#: attribute of its package.
MOVED_MODULES = {
    "activemount.files": ("activemount.io.files", "activemount.io.elements"),
    "activemount.shipped": ("activemount.io.shipped",),
    "activemount.stiffness_data": ("activemount.io.stiffness", "activemount.mounts.stiffness_data"),
    "activemount.mounts.registry": ("activemount.io.elements",),
    "activemount.system.loader": ("activemount.io.system",),
    "activemount.sweep.spec": ("activemount.io.specs",),
    "activemount.synthesis.design": ("activemount.io.design",),
    "activemount.active_input": ("activemount.active.limits", "activemount.active.sinusoidal",
                                 "activemount.active.optimum"),
    "activemount.feedforward": ("activemount.active.feedforward",),
    "activemount.sdof": ("activemount.active.sdof",),
    "activemount.engine": ("activemount.active.engine",),
    "activemount.comparison": ("activemount.active.comparison",),
    "activemount.synthesis.device": ("activemount.active.device",),
    "activemount.cli.outputs": ("activemount.io.outputs",),
}

#: Modules whose frames are the look-up machinery, not the caller a warning should point at.
_MACHINERY = ("activemount.deprecation", "activemount._lazy")


def warn_renamed(old, new, where, what="keyword", stacklevel=3):
    """Issue the :class:`DeprecationWarning` of one renamed name.

    Parameters
    ----------
    old, new : str
        The deprecated and the current name.
    where : str
        The function, class or file the name belongs to.
    what : str
        ``"keyword"``, ``"attribute"``, ``"key"``, ... (the message's noun).
    stacklevel : int
        Passed to :func:`warnings.warn`; the default points at the caller's caller.
    """
    warnings.warn(f"{where}: {what} '{old}' is deprecated; use '{new}'", ActiveMountDeprecationWarning,
                  stacklevel=stacklevel)


def take_renamed(kwargs, renames, where, what="keyword", stacklevel=4, error=ParameterError):
    """``kwargs`` with deprecated names replaced by the current ones (one warning per old name).

    Parameters
    ----------
    kwargs : dict
        Keyword arguments (or file-table keys) as given; not modified.
    renames : dict
        Old name -> new name.
    where : str
        Named in the warning and in the error.
    what : str
        The noun of the messages (``"keyword"``, ``"key"``).
    stacklevel : int
        Of the warning; the default points at the caller of a function that calls this one.
    error : type
        The exception raised when both names are given.

    Returns
    -------
    dict
        A new dict in which every old key is replaced by its new name.

    Raises
    ------
    ParameterError
        (or ``error``) when an old name and its new name are both given.
    """
    if not any(old in kwargs for old in renames):
        return kwargs
    out = dict(kwargs)
    for old, new in renames.items():
        if old not in out:
            continue
        if new in out:
            raise error(f"{where}: {what}s '{old}' (deprecated) and '{new}' name the same quantity; "
                                 f"give only '{new}'")
        warn_renamed(old, new, where, what, stacklevel=stacklevel)
        out[new] = out.pop(old)
    return out


def renamed_keywords(**renames):
    """Decorator: a function keeps accepting the old keyword names ``old=new``, with a warning.

    Parameters
    ----------
    **renames : str
        Old keyword name -> new keyword name.

    Returns
    -------
    callable
        A decorator; the function it returns takes the same arguments as the
        decorated one, replaces each old keyword by its new name (warning once
        per old name) and raises :class:`~activemount.errors.ParameterError`
        when an old name and its new name are both given.

    Examples
    --------
    >>> @renamed_keywords(axes="ax")
    ... def draw(data, ax=None):
    ...     return ax
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     draw(1, axes="A"), w[0].category.__name__
    ('A', 'ActiveMountDeprecationWarning')
    """

    def decorate(fn):
        where = fn.__qualname__

        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            return fn(*args, **take_renamed(kwargs, renames, where))

        return wrapper

    return decorate


def deprecated_alias(old, new, where):
    """A read-only property ``old`` that returns attribute ``new`` with a :class:`DeprecationWarning`.

    Parameters
    ----------
    old : str
        The deprecated attribute name (named in the warning).
    new : str
        The attribute the property reads.
    where : str
        The class the attribute belongs to, named in the warning.

    Returns
    -------
    property
        To be set on the class under the name ``old``.
    """

    def get(self):
        warn_renamed(old, new, where, "attribute")
        return getattr(self, new)

    return property(get, doc=f"Deprecated name of :attr:`{new}`.")


def renamed_fields(**renames):
    """Class decorator for a dataclass whose fields were renamed ``old=new``.

    The constructor accepts the old keywords (with a warning), the old names
    read as deprecated attributes (unless the class defines the old name
    itself), and ``cls._renamed_fields`` holds the map
    for :meth:`replace` and file readers.

    Parameters
    ----------
    **renames : str
        Old field name -> new field name.

    Returns
    -------
    callable
        The class decorator; it modifies the class in place and returns it.
    """

    def decorate(cls):
        init = cls.__init__
        where = cls.__name__

        @functools.wraps(init)
        def __init__(self, *args, **kwargs):
            init(self, *args, **take_renamed(kwargs, renames, where))

        cls.__init__ = __init__
        cls._renamed_fields = dict(renames)
        for old, new in renames.items():
            if old not in cls.__dict__:  # an alias the class defines itself is kept
                setattr(cls, old, deprecated_alias(old, new, where))
        return cls

    return decorate


class RenamedKeyDict(dict):
    """A result dict whose renamed keys still read, with a :class:`DeprecationWarning`.

    It is a plain :class:`dict` for everything else (JSON, pandas, equality):
    only ``d[old]`` of a missing former key falls back to the new key and
    warns.  ``old in d`` and ``d.get(old)`` see the new keys only.

    Parameters
    ----------
    data : dict or iterable of pairs
        The entries, under their current keys.
    renames : dict
        Former key -> current key.
    where : str
        The function that made the dict, named in the warning.

    Examples
    --------
    >>> import warnings
    >>> d = RenamedKeyDict({"new": 1.0}, {"old": "new"}, "f")
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     d["old"], str(w[0].message)
    (1.0, "f: key 'old' is deprecated; use 'new'")
    """

    def __init__(self, data, renames, where):
        super().__init__(data)
        self._renames = dict(renames)
        self._where = where

    def __missing__(self, key):
        new = self._renames.get(key)
        if new is None or new not in self:
            raise KeyError(key)
        warn_renamed(key, new, self._where, "key", stacklevel=3)
        return self[new]


# ------------------------------------------------------------------ moved names and modules
def moved_names(module):
    """The names that moved out of ``module``, and its former submodules.

    Parameters
    ----------
    module : str
        Dotted module name (``"activemount.synthesis"``).

    Returns
    -------
    dict
        Old name (relative to ``module``) -> new dotted name, from :data:`MOVED_NAMES` and :data:`RENAMED_NAMES`;
        a former submodule (:data:`MOVED_MODULES`) maps to its own old dotted path (the shim).
    """
    prefix = module + "."
    out = {old[len(prefix):]: new for old, new in {**MOVED_NAMES, **RENAMED_NAMES}.items()
           if old.startswith(prefix) and "." not in old[len(prefix):]}
    out.update({old[len(prefix):]: old for old in MOVED_MODULES
                if old.startswith(prefix) and "." not in old[len(prefix):]})
    return out


def _caller():
    """``(stacklevel, frame)`` of :func:`resolve_moved`'s caller outside the look-up machinery (module
    ``__getattr__`` functions, this module, :mod:`activemount._lazy`); ``stacklevel`` is for
    :func:`warn_renamed` called by :func:`resolve_moved`.  importlib's own frames are passed over
    without counting them: :func:`warnings.warn` skips them too."""
    frame, level = sys._getframe(2), 3  # 1: warn_renamed, 2: resolve_moved, 3: resolve_moved's caller
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            if frame.f_code.co_name == "_handle_fromlist":
                return level, frame
        elif frame.f_globals.get("__name__") in _MACHINERY or frame.f_code.co_name == "__getattr__":
            level += 1
        else:
            break
        frame = frame.f_back
    return level, frame


def resolve_moved(module, name, new):
    """The object a deprecated name stands for, with an :class:`~activemount.errors.ActiveMountDeprecationWarning`.

    Parameters
    ----------
    module : str
        The old location (a package or module), named in the warning.
    name : str
        The old name in ``module``.
    new : str
        Dotted name of the object now; when it is the old dotted path of a moved
        module (:data:`MOVED_MODULES`), the shim module is returned and the
        warning names the module(s) that replace it.

    Returns
    -------
    object
        ``new``, imported on this call (its module is imported only now).
    """
    level, frame = _caller()
    # ``from package import name`` asks hasattr() in importlib first, then looks the name up: one warning,
    # at the look-up.  A former submodule is set on its package by the import, so it warns at the first.
    probe = frame is not None and frame.f_code.co_name == "_handle_fromlist"
    if new in MOVED_MODULES:
        warn_renamed(name, "' or '".join(MOVED_MODULES[new]), module, "module", stacklevel=level)
        return importlib.import_module(new)
    if not probe:
        warn_renamed(name, new, module, "name", stacklevel=level)
    home, attr = new.rsplit(".", 1)
    return getattr(importlib.import_module(home), attr)


def moved_getattr(module):
    """Module ``__getattr__`` (PEP 562) that resolves the names moved out of ``module``.

    Parameters
    ----------
    module : str
        ``__name__`` of the module; its entries of :data:`MOVED_NAMES` and
        :data:`MOVED_MODULES` are read once, here.

    Returns
    -------
    callable
        Assign it to the module's ``__getattr__``: a moved name resolves at its
        new home with a warning (:func:`resolve_moved`); any other name raises
        :class:`AttributeError`.
    """
    names = moved_names(module)

    def __getattr__(name):
        try:
            new = names[name]
        except KeyError:
            raise AttributeError(f"module {module!r} has no attribute {name!r}") from None
        return resolve_moved(module, name, new)

    return __getattr__


def moved_module(module):
    """``__getattr__``, ``__dir__`` and ``__all__`` of a shim at the path of a moved module.

    Parameters
    ----------
    module : str
        ``__name__`` of the shim, a key of :data:`MOVED_MODULES`.

    Returns
    -------
    getattr_, dir_ : callable
        The shim's ``__getattr__`` (:func:`moved_getattr`) and a ``__dir__``
        that lists the shim's own attributes only (no deprecated name).
    all_ : list
        Empty: a shim exports nothing (its names are documented at their new home).

    Raises
    ------
    ValueError
        When ``module`` is not in :data:`MOVED_MODULES`.
    """
    if module not in MOVED_MODULES:
        raise ValueError(f"{module}: not a moved module (activemount.deprecation.MOVED_MODULES)")

    def dir_():
        return sorted(sys.modules[module].__dict__)

    return moved_getattr(module), dir_, []
