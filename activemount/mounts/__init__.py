"""Mount blocks: elastomeric, hydraulic (linear, quasi-linear, LTV, nonlinear) and active elements,
their excitations and transients, and the named presets.

Every element gives its complex dynamic stiffness ``K(f)`` (N/m) and, where it
has one, a minimal :class:`control.StateSpace` with inputs ``x, x_dot`` (and
``u`` for an active mount) and output ``F_T``.  Names are loaded on first use.
"""

from .._lazy import lazy_exports
from ..deprecation import moved_names

_getattr, __dir__, __all__ = lazy_exports(__name__, {
    ".elements": ["Element", "VoigtElement", "TabulatedElement", "ELEMENT_INPUTS", "ELEMENT_OUTPUT"],
    ".hydraulic": ["HydraulicMount", "hydraulic_dynamic_stiffness", "MOUNT_D", "MOUNT_D_FREE",
                   "MOUNT_D_DECOUPLER_AREA", "MOUNT_D_FREE_PUBLISHED"],
    ".presets": ["PRESETS", "get_preset", "preset_names"],
    ".nonlinear": ["NonlinearHydraulicMount", "StagedTopCompliance", "MeanLoadBottomCompliance",
                   "ConstantCompliance", "TrackResistance", "Decoupler", "MOUNT_D_NONLINEAR", "P_ATM"],
    ".ltv": ["LTVHydraulicMount", "ltv_response"],
    ".excitation": ["Excitation", "StepExcitation", "SinusoidExcitation", "ProfileExcitation", "step_excitation",
                    "sinusoid"],
    ".transient": ["MountTimeResponse", "simulate", "estimate_effective_c1", "compare_models"],
    ".quasilinear": ["QuasiLinearMount", "QuasiLinearFit", "estimate_quasilinear"],
    ".stiffness_data": ["StiffnessData"],
    ".rational": ["RationalElement", "RationalFit", "fit_rational"],
    ".load_sensing": ["LoadSensor", "LoadSensedMount", "LoadSensingAccuracy"],
    ".active": ["Actuator", "ActiveElement", "HydraulicActiveMount", "PiezoActiveMount", "ACTIVE_MOUNT_D",
                "PIEZO_MOUNT", "PIEZO_MOUNT_FORCE_LEVER", "get_active_preset"],
}, deprecated=moved_names(__name__))


def __getattr__(name):
    # ACTIVE_PRESETS (deprecated): the active presets of the one preset table (presets.PRESETS).
    if name == "ACTIVE_PRESETS":
        from ._preset_lookup import deprecated_table
        from .active import _PRESETS

        return deprecated_table(__name__, "ACTIVE_PRESETS", _PRESETS)
    return _getattr(name)
