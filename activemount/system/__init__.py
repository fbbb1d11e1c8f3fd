"""The 6-DOF powertrain mounting system: model, eigensolutions, FRFs, parametric studies.

System files are read by :func:`activemount.load_system` (:mod:`activemount.io.system`).
Names are loaded on first use.
"""

from .._lazy import lazy_exports
from ..deprecation import moved_names

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".model": ["Powertrain", "Base", "BaseFRF", "Mount", "MountingSystem", "WRENCH_INPUTS"],
    ".modes": ["compute_modes", "ModeResult", "ked", "response_decoupling", "DecouplingResult"],
    ".frf": ["compute_frf", "direct_response", "transmissibility", "frd_to_dict"],
    ".parametric": ["parametric_modes", "ParametricModes", "vary_mount"],
    ".geometry": ["DOF_NAMES", "AXIS_NAMES", "mount_transform", "rotation_matrix", "skew", "tra_direction"],
}, deprecated=moved_names(__name__))
