"""Files that ship with activemount: system definitions, designs and example data.

In a source checkout (or an editable install) they are the repository's
``systems/``, ``designs/`` and ``data/`` folders.  A built wheel carries the
same files as package data under ``activemount/_shipped/`` (``pyproject.toml``
maps those folders into the package), so an installed package finds its
default system and designs without the source tree.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ParameterError

__all__ = ["DEFAULT_SYSTEM", "SHIPPED_KINDS", "resolve_system", "shipped_dir", "shipped_file"]

#: Name of the default system of ``activemount study``.
DEFAULT_SYSTEM = "powertrain_1active_3passive"
#: Kinds of shipped files (the repository folders of the same names).
SHIPPED_KINDS = ("systems", "designs", "data")

_PKG = Path(__file__).resolve().parents[1]


def shipped_dir(kind):
    """Folder of shipped files of ``kind`` ("systems", "designs" or "data").

    Parameters
    ----------
    kind : str
        One of :data:`SHIPPED_KINDS`.

    Returns
    -------
    Path
        The repository folder in a source checkout, else the package data
        folder ``activemount/_shipped/<kind>``.

    Examples
    --------
    >>> shipped_dir("systems").name
    'systems'
    """
    if kind not in SHIPPED_KINDS:
        raise ParameterError(f"shipped files: kind {kind!r} must be one of {', '.join(SHIPPED_KINDS)}")
    repo = _PKG.parent / kind
    if repo.is_dir() and (_PKG.parent / "pyproject.toml").is_file():
        return repo
    return _PKG / "_shipped" / kind


def shipped_file(kind, name):
    """Path of one shipped file; a clear error lists what ships.

    Parameters
    ----------
    kind : str
        One of :data:`SHIPPED_KINDS`.
    name : str
        File name inside that folder, e.g. ``"realistic_profile.csv"``.

    Returns
    -------
    Path
        The existing file.

    Raises
    ------
    ParameterError
        When no such file ships; the message lists the shipped files of ``kind``.
    """
    folder = shipped_dir(kind)
    path = folder / name
    if not path.is_file():
        have = sorted(p.name for p in folder.glob("*") if p.is_file()) if folder.is_dir() else []
        raise ParameterError(f"no shipped {kind} file {name!r}; shipped: {', '.join(have) or 'none'}")
    return path


def resolve_system(arg):
    """A system argument: an existing path, or the name of a shipped system (with or without .toml).

    ``None`` is the default system.  A name that is neither an existing path
    nor a shipped system is returned as a path, so the reader's "no such
    file" error names what the user typed.

    Parameters
    ----------
    arg : str or Path or None
        What the user gave (command line or function argument).

    Returns
    -------
    Path
        The path to read (not necessarily existing, see above).
    """
    if arg is None:
        return shipped_file("systems", f"{DEFAULT_SYSTEM}.toml")
    p = Path(arg)
    if p.exists() or (p.suffix == ".toml" and ("/" in str(arg) or "\\" in str(arg))):
        return p
    name = p.name if p.suffix == ".toml" else f"{p.name}.toml"
    candidate = shipped_dir("systems") / name
    return candidate if candidate.is_file() else p
