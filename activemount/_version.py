"""The package's version, the one place it is written (pyproject.toml reads it from here).

A module of the base layer: the files the package writes name the version, and
their writers import it from here rather than from the package ``__init__``,
which re-exports every layer.
"""

__all__ = ["__version__"]

__version__ = "0.1.0"
