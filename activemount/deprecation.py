"""Old names kept working: renamed keywords, fields and attributes, with a :class:`DeprecationWarning`.

One quantity has one name in the package (``b_r`` for a rubber damping,
``torque_nm`` for a torque amplitude, ``ax`` for matplotlib axes).  Where an
old name was public it is still accepted for a while: the call works as with
the new name and a :class:`DeprecationWarning` names the new one.  Giving both
the old and the new name is an error, never a silent choice.
"""

from __future__ import annotations

import functools
import warnings

from .errors import ActiveMountDeprecationWarning, ParameterError

__all__ = ["warn_renamed", "take_renamed", "renamed_keywords", "renamed_fields", "deprecated_alias",
           "RenamedKeyDict"]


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
    read as deprecated attributes, and ``cls._renamed_fields`` holds the map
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
