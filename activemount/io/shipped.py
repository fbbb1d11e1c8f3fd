"""Files that ship with activemount: system definitions, designs, example data and notebooks.

In a source checkout (or an editable install) they are the repository's
``systems/``, ``designs/``, ``data/`` and ``notebooks/`` folders.  A built
wheel carries the same files as package data under ``activemount/_shipped/``
(``pyproject.toml`` maps those folders into the package), so an installed
package finds its default system and designs without the source tree.

The installed copies are not for editing (a reinstall replaces them, and a
checkout's edits never reach them): :func:`copy_examples` (``activemount
examples DIR``) copies every shipped file into a folder of the user's, in the
same layout, so the designs' ``../systems/...`` and the notebooks'
``../data/...`` references find the copies.  :func:`resolve_system` prefers a
``systems/`` folder in the working directory (a checkout or such a copy) to the
installed files, and :func:`display_path` names a file in reports without the
absolute paths of the user's machine.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import ParameterError

__all__ = ["DEFAULT_SYSTEM", "SHIPPED_KINDS", "SHIPPED_PATTERNS", "INSTALLED_LABEL", "resolve_system", "shipped_dir",
           "shipped_file", "shipped_files", "is_installed_copy", "display_path", "source_note", "copy_examples"]

#: Name of the default system of ``activemount study``.
DEFAULT_SYSTEM = "powertrain_1active_3passive"
#: Kinds of shipped files (the repository folders of the same names).
SHIPPED_KINDS = ("systems", "designs", "data", "notebooks")
#: The files of each kind that ship (the package-data patterns of ``pyproject.toml``).
SHIPPED_PATTERNS = {"systems": "*.toml", "designs": "*.toml", "data": "*.csv", "notebooks": "*.ipynb"}
#: How reports name the installed package's folder of shipped files (never the machine's absolute path).
INSTALLED_LABEL = "<installed activemount>"

_PKG = Path(__file__).resolve().parents[1]


def shipped_dir(kind):
    """Folder of shipped files of ``kind`` ("systems", "designs", "data" or "notebooks").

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

    A name (and ``None``, the default system :data:`DEFAULT_SYSTEM`) is
    looked up among the shipped systems (:func:`shipped_dir`: the source
    tree's in a checkout, the installed package's copies after ``pip
    install``); a file in the working directory is read only when the user
    names its path (``systems/x.toml``), never by a bare name, so what is
    studied is always what was asked for (:func:`source_note` points at a
    same-named file in the working directory that was not read).  A name
    that is neither an existing path nor a shipped system is returned as a
    path, so the reader's "no such file" error names what the user typed.

    Parameters
    ----------
    arg : str or Path or None
        What the user gave (command line or function argument).

    Returns
    -------
    Path
        The path to read (not necessarily existing, see above).

    Raises
    ------
    ParameterError
        ``None`` when the default system is neither in ``systems/`` nor shipped.
    """
    if arg is None:
        return shipped_file("systems", f"{DEFAULT_SYSTEM}.toml")
    p = Path(arg)
    if p.exists() or (p.suffix == ".toml" and ("/" in str(arg) or "\\" in str(arg))):
        return p
    name = p.name if p.suffix == ".toml" else f"{p.name}.toml"
    candidate = shipped_dir("systems") / name
    return candidate if candidate.is_file() else p


def shipped_files(kind):
    """The shipped files of ``kind``: those matching its pattern in :data:`SHIPPED_PATTERNS`, sorted.

    Parameters
    ----------
    kind : str
        One of :data:`SHIPPED_KINDS`.

    Returns
    -------
    list of Path
        Existing regular files in :func:`shipped_dir` of ``kind``.

    Examples
    --------
    >>> "powertrain_1active_3passive.toml" in [p.name for p in shipped_files("systems")]
    True
    """
    folder = shipped_dir(kind)
    return sorted(p for p in folder.glob(SHIPPED_PATTERNS[kind]) if p.is_file())


def _installed_root():
    return (_PKG / "_shipped").resolve()


def is_installed_copy(path):
    """Whether ``path`` is one of the installed package's own shipped files (package data, not for editing).

    In a source checkout or an editable install the shipped files are the
    repository's, and this is ``False`` for them.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    bool

    Examples
    --------
    >>> is_installed_copy("my_system.toml")
    False
    """
    return Path(path).resolve().is_relative_to(_installed_root())


def display_path(path, given=None):
    """How reports name a file: relative to the working directory when under it, never a home folder's path.

    Parameters
    ----------
    path : str or Path
        The file (as read).
    given : str or Path, optional
        What the user typed for it; default ``path``.

    Returns
    -------
    str
        ``path`` relative to the working directory (``/`` separated) when
        the file is under it; else, for a file of the installed package,
        ``<installed activemount>/<kind>/<name>`` (:data:`INSTALLED_LABEL`);
        else, for a shipped file of a source checkout whose path the user
        did not type, ``<activemount source>/<kind>/<name>``; else what the
        user gave.

    Examples
    --------
    >>> display_path(Path.cwd() / "systems" / "x.toml")
    'systems/x.toml'
    """
    p = Path(path)
    full = p.resolve()
    # The installed package's copy first: a virtual environment inside the working directory would
    # otherwise show its site-packages path, which says nothing about what the file is.
    if full.is_relative_to(_installed_root()):
        return f"{INSTALLED_LABEL}/{full.relative_to(_installed_root()).as_posix()}"
    try:
        return full.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        pass
    if given is None or Path(given) != p:  # found by name (or the default): the user typed no path
        for kind in SHIPPED_KINDS:
            folder = shipped_dir(kind).resolve()
            if full.parent == folder:
                return f"<activemount source>/{kind}/{full.name}"
    return str(p if given is None else given)


def source_note(path, given=None):
    """Where a system file came from, when the user did not type its path: one sentence, or ``None``.

    Parameters
    ----------
    path : str or Path
        The file :func:`resolve_system` returned.
    given : str or Path, optional
        What the user gave (``None``: the default system).

    Returns
    -------
    str or None
        For the installed package's copy: that it is, how to get an editable
        one (``activemount examples DIR``) and, when the working directory
        holds a ``systems/`` file of the same name, that it was not read;
        else ``None``.

    Examples
    --------
    >>> source_note("my_system.toml", given="my_system.toml") is None
    True
    """
    p = Path(path)
    if not is_installed_copy(p):
        return None
    rel = p.resolve().relative_to(_installed_root()).as_posix()
    note = f"this is the installed package's copy of {rel}; run `activemount examples DIR` for an editable copy"
    local = Path("systems") / p.name
    if local.is_file():  # the user may expect their copy: say it was not read, and how to study it
        note += f"; {local.as_posix()} in the working directory was not read: name it to study it"
    return note


def _write_new(path, data):
    """Write ``data`` to ``path`` atomically (:func:`~activemount.io.files.atomic_output`)."""
    from .files import atomic_output  # here: this module is read for the command line's help, without numpy

    try:
        with atomic_output(path) as tmp:
            tmp.write_bytes(data)
    except OSError as exc:
        raise ParameterError(f"{path}: cannot write the example file ({exc.strerror or exc})") from None


def copy_examples(dest, force=False):
    """Copy every shipped system, design, data file and notebook into ``dest``, for editing.

    The copies keep the repository's layout (``dest/systems``,
    ``dest/designs``, ``dest/data``, ``dest/notebooks``), so the relative paths
    inside them (a design's ``system = "../systems/..."``, a notebook's
    ``../data/...``) find the copies.  ``dest`` and its subfolders are created
    when absent; each file is written atomically; nothing is ever deleted.

    Parameters
    ----------
    dest : str or Path
        The folder to copy into.
    force : bool
        Overwrite example files that exist in ``dest`` (only those: other
        files there are left alone).  Without it an existing file is an
        error, before anything is written.

    Returns
    -------
    list of Path
        The files written (``dest / kind / name``), in :data:`SHIPPED_KINDS` order.

    Raises
    ------
    ParameterError
        ``dest`` (or one of its subfolders) exists and is not a folder; an
        example file exists (without ``force``) or is a folder; a file cannot
        be written.  The message names the path.

    Examples
    --------
    >>> import tempfile
    >>> written = copy_examples(Path(tempfile.mkdtemp()) / "examples")
    >>> sorted({p.parent.name for p in written})
    ['data', 'designs', 'notebooks', 'systems']
    """
    if not isinstance(dest, (str, Path)) or not str(dest).strip():
        raise ParameterError(f"examples folder {str(dest)!r}: a folder name is required")
    dest = Path(dest)
    plan = [(src, dest / kind / src.name) for kind in SHIPPED_KINDS for src in shipped_files(kind)]
    for folder in (dest, *dict.fromkeys(out.parent for _, out in plan)):
        if os.path.lexists(folder) and not folder.is_dir():
            raise ParameterError(f"examples folder '{folder}': exists and is not a folder")
    for _, out in plan:
        if out.is_dir() or (os.path.lexists(out) and not out.is_file()):
            raise ParameterError(f"'{out}': exists and is not a regular file; move it away first")
    existing = [out for _, out in plan if os.path.lexists(out)]
    if existing and not force:
        raise ParameterError(f"'{existing[0]}' already exists ({len(existing)} of the {len(plan)} example files "
                             f"exist in '{dest}'); nothing was written; give --force (force=True) to overwrite the "
                             "example files (no other file is touched)")
    written = []
    for src, out in plan:
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ParameterError(f"examples folder '{out.parent}': cannot be created ({exc.strerror or exc})") \
                from None
        _write_new(out, src.read_bytes())
        written.append(out)
    return written
