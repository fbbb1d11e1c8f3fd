"""Deprecated location: actuator limits, sinusoidal input and bound moved to :mod:`activemount.active`.

``from activemount.active_input import NAME`` still works and warns with the new place
(:data:`activemount.deprecation.MOVED_NAMES`); importing this module imports
nothing of the new home.
"""

from .deprecation import moved_module

__getattr__, __dir__, __all__ = moved_module(__name__)
