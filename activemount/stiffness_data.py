"""Deprecated location: :class:`~activemount.mounts.StiffnessData` moved to
:mod:`activemount.mounts.stiffness_data`, the CSV reader and writer to :mod:`activemount.io.stiffness`.

``from activemount.stiffness_data import NAME`` still works and warns with the new place
(:data:`activemount.deprecation.MOVED_NAMES`); importing this module imports
nothing of the new home.
"""

from .deprecation import moved_module

__getattr__, __dir__, __all__ = moved_module(__name__)
