"""activemount: passive and active engine mounts and 6-DOF powertrain isolation, on python-control.

The public API is re-exported here and loaded on first use, so that
``import activemount`` and the command line start quickly::

    import activemount as am
    system = am.load_system("systems/transverse_4mount.toml")
    print(system.modes().summary())

Subpackages: :mod:`~activemount.mounts` (mount blocks), :mod:`~activemount.system`
(the 6-DOF plant and its analyses), :mod:`~activemount.active` (actuator limits,
the sinusoidal optimum, engine orders, feedforward), :mod:`~activemount.synthesis` (controllers),
:mod:`~activemount.sweep` (design at scale), :mod:`~activemount.io` (every file
format), :mod:`~activemount.plotting`, :mod:`~activemount.cli` (the command line).
Every subpackage and public module is an attribute of the package (loaded on
first use).  Names that moved keep working from their old place with an
:class:`~activemount.errors.ActiveMountDeprecationWarning`
(:mod:`activemount.deprecation`).
"""

from . import errors
from ._lazy import lazy_exports
from ._version import __version__
from .deprecation import moved_names
from .errors import *  # noqa: F403  (light: the exception hierarchy only)
from .errors import __all__ as _errors_all

__getattr__, __dir__, _lazy_all = lazy_exports(__name__, {
    ".validation": ["check"],
    ".mounts": [],
    ".system": [],
    ".synthesis": [],
    ".sweep": [],
    ".io": [],
    ".plotting": [],
    ".cli": [],
    ".deprecation": [],
    ".results": [],
    ".assessment": [],
    ".active": [],
    ".reproductions": [],
    ".report": [],
    ".mounts.stiffness_data": ["StiffnessData"],
    ".mounts.quasilinear": ["estimate_quasilinear"],
    ".mounts.rational": ["fit_rational"],
    ".system.model": ["MountingSystem", "Mount", "Powertrain", "Base", "BaseFRF"],
    ".active.optimum": ["optimal_sinusoidal_input", "least_squares_bound"],
    ".active.sinusoidal": ["sinusoidal_response"],
    ".active.limits": ["actuator_limits", "check_actuators"],
    ".active.engine": ["Engine", "SpeedProfile", "inline_four"],
    ".active.feedforward": ["simulate_fxlms", "harmonic_fxlms", "order_sweep", "run_engine_orders"],
    ".active.sdof": ["ActiveSDOF"],
    ".active.robustness": ["UncertaintySet", "robust_performance"],
    ".active.sensors": ["LoadCell", "TorqueReference"],
    ".sweep.optimize": ["optimize_layout"],
    ".io.files": ["read_toml"],
    ".io.system": ["load_system", "system_from_dict"],
    ".io.elements": ["load_element", "register_model"],
    ".io.design": ["load_design", "run_design", "register_plant_factory"],
    ".io.stiffness": ["read_stiffness_data", "write_stiffness_data"],
    ".io.profile": ["read_profile", "realistic_profile"],
    ".io.shipped": ["copy_examples"],
    ".io.fmu.export": ["export_fmu"],
    ".io.matlab": ["export_mat"],
    ".io.c_source": ["export_c"],
    ".study": ["run_study"],
}, deprecated=moved_names(__name__))

__all__ = ["__version__", "errors", *_lazy_all, *_errors_all]
