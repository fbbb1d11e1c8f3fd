"""Deprecated location: the TOML reader moved to :mod:`activemount.io.files`, ``load_element`` to
:mod:`activemount.io.elements`.

``from activemount.files import NAME`` still works and warns with the new place
(:data:`activemount.deprecation.MOVED_NAMES`); importing this module imports
nothing of the new home.
"""

from .deprecation import moved_module

__getattr__, __dir__, __all__ = moved_module(__name__)
