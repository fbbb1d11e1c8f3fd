"""Lazy re-exports for package ``__init__`` modules (PEP 562).

A package lists its public names and the submodule that defines each; the
submodule is imported the first time one of its names is looked up.  So
``import activemount`` (and the ``activemount`` command's ``--help``) does not
pay for python-control, SciPy or matplotlib, and ``import activemount.mounts``
does not pull in the plotting stack.

A package may also keep names that moved elsewhere (``deprecated``, from
:func:`activemount.deprecation.moved_names`): they resolve at their new home
with a :class:`DeprecationWarning` on every look-up, and are in neither
``__all__`` nor ``dir()``.
"""

from __future__ import annotations

import importlib

__all__ = ["lazy_exports"]


def lazy_exports(package, table, deprecated=None):
    """Module ``__getattr__`` and ``__dir__`` for lazily re-exported names.

    Parameters
    ----------
    package : str
        ``__name__`` of the package doing the re-export.
    table : dict
        ``{submodule: [name, ...]}`` with ``submodule`` relative to ``package``
        (``".io.system"``).  A direct submodule (``".io"``) is exported
        itself too, under its own name; a listed name equal to it is an error
        (importing the submodule would rebind the name to the module).
    deprecated : dict, optional
        ``{old name: new dotted name}`` of names that moved out of ``package``
        (:func:`activemount.deprecation.moved_names`); resolved by
        :func:`activemount.deprecation.resolve_moved`, never cached, not exported.

    Returns
    -------
    getattr_, dir_ : callable
        Assign them to the package's ``__getattr__`` and ``__dir__``.
    all_ : list of str
        Every exported name, for ``__all__``.
    """
    where = {}
    for sub, names in table.items():
        for name in names:
            if name in where:
                raise ValueError(f"{package}: name {name!r} is exported twice")
            where[name] = (sub, name)
    for sub in table:
        if sub.count(".") != 1:
            continue
        if sub[1:] in where:
            # Importing the submodule would rebind the package attribute to the module, so the name would
            # mean the function or the module depending on what was imported first.
            raise ValueError(f"{package}: exported name {sub[1:]!r} is also the name of its submodule")
        where[sub[1:]] = (sub, None)
    deprecated = dict(deprecated or {})
    if both := sorted(set(deprecated) & set(where)):
        raise ValueError(f"{package}: names {both} are both exported and deprecated")

    def getattr_(name):
        if name not in where:
            if name in deprecated:
                from .deprecation import resolve_moved

                return resolve_moved(package, name, deprecated[name])
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        sub, attr = where[name]
        module = importlib.import_module(sub, package)
        value = module if attr is None else getattr(module, attr)
        # Cache on the package so the next look-up is a plain attribute access.
        importlib.import_module(package).__dict__[name] = value
        return value

    def dir_():
        # a former submodule imported by its old path is in the package's __dict__, but not listed
        return sorted((set(where) | set(importlib.import_module(package).__dict__)) - set(deprecated))

    return getattr_, dir_, list(where)
