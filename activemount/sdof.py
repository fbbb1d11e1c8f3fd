"""Deprecated location: the single-DOF active mount moved to :mod:`activemount.active.sdof`.

``from activemount.sdof import NAME`` still works and warns with the new place
(:data:`activemount.deprecation.MOVED_NAMES`); importing this module imports
nothing of the new home.
"""

from .deprecation import moved_module

__getattr__, __dir__, __all__ = moved_module(__name__)
