"""Output paths of the command line, checked before any work is done.

Commands name their outputs with the same options (``--png`` for a figure,
``--csv`` and ``--system-out`` for files); :func:`check_outputs`, called by
:func:`activemount.cli.main` before every command, checks those and the
destinations a command lists with ``set_defaults(output_files=(...),
output_dirs=(...))``.  :func:`check_figure_file`, :func:`check_output_file`
and :func:`check_output_dir` are there for anything else.
So a bad output path is one line on stderr and exit status 2 *before* a
long computation, and never after other outputs were written.

The rules: a path is not empty; its folder exists and is writable; it is not
an existing folder (or, for ``--out``, it is one or does not exist yet); it is
not one of the command's input files; a figure's extension is a format
matplotlib can write.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import ParameterError

__all__ = [
    "check_outputs",
    "check_output_file",
    "check_figure_file",
    "check_output_dir",
    "figure_formats",
    "FILE_OPTIONS",
    "FIGURE_OPTIONS",
    "INPUT_OPTIONS",
]

#: ``argparse`` destinations that hold an output file in every command that has them.
FILE_OPTIONS = ("csv", "system_out")
#: Destinations that hold a figure file in every command that has them.
FIGURE_OPTIONS = ("png",)
#: Destinations holding input files (an output must not overwrite them).
INPUT_OPTIONS = ("file", "data", "profile", "params", "system", "design")


def figure_formats():
    """File extensions (without the dot) matplotlib's ``savefig`` can write.

    Returns
    -------
    list of str
        Sorted extensions, e.g. ``["eps", "jpeg", ..., "png", "svg"]``.
    """
    from matplotlib.backend_bases import FigureCanvasBase

    return sorted(FigureCanvasBase.get_supported_filetypes())


def _inputs(args):
    found = []
    for name in INPUT_OPTIONS:
        v = getattr(args, name, None) if args is not None else None
        for item in v if isinstance(v, (list, tuple)) else [v]:
            if isinstance(item, (str, Path)) and str(item):
                p = Path(item)
                if p.is_file():
                    found.append(p.resolve())
    return found


def check_output_file(path, option, *, inputs=()):
    """Check an output file path (see the module docstring); returns it as a :class:`Path`.

    Parameters
    ----------
    path : str or Path
        The destination.
    option : str
        The option that named it, for the message.
    inputs : sequence of path
        Input files of the command, which an output may not overwrite.

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        Naming the option, the path and the rule broken.
    """
    if not isinstance(path, (str, Path)) or not str(path).strip():
        raise ParameterError(f"{option} {str(path)!r}: an output file name is required (got an empty name)")
    p = Path(path)
    if p.is_dir():
        raise ParameterError(f"{option} '{p}': is a folder; give a file name")
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise ParameterError(f"{option} '{p}': the folder '{folder}' does not exist; create it first")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ParameterError(f"{option} '{p}': the folder '{folder}' is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise ParameterError(f"{option} '{p}': the file exists and is not writable")
    if p.exists() and p.resolve() in {Path(i).resolve() for i in inputs}:
        raise ParameterError(f"{option} '{p}': is an input file of this command; writing it would destroy the input")
    return p


def check_figure_file(path, option="--png", *, inputs=()):
    """Check a figure path: an output file whose extension matplotlib can write.

    Parameters
    ----------
    path : str or Path
        The destination; its extension selects the format.
    option : str
        The option that named it, for the message.
    inputs : sequence of path
        Input files of the command, which an output may not overwrite.

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        An extension matplotlib cannot write, or a bad destination (see :func:`check_output_file`).
    """
    p = check_output_file(path, option, inputs=inputs)
    ext = p.suffix[1:].lower()
    formats = figure_formats()
    if ext not in formats:
        got = f"extension '.{ext}'" if ext else "no extension"
        raise ParameterError(f"{option} '{p}': {got} is not a figure format; use one of "
                             f"{', '.join('.' + f for f in formats)}")
    return p


def check_output_dir(path, option="--out"):
    """Check an output folder: a writable folder, or a new folder in a writable existing one.

    Nothing is created here: the command creates the folder when it writes its first file.

    Parameters
    ----------
    path : str or Path
        The folder.
    option : str
        The option that named it, for the message.

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        An empty path, a path that is a file, or a folder that cannot be written.
    """
    if not isinstance(path, (str, Path)) or not str(path).strip():
        raise ParameterError(f"{option} {str(path)!r}: an output folder name is required (an empty name would "
                             "write into the current folder); give e.g. --out my-study")
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            raise ParameterError(f"{option} '{p}': exists and is not a folder")
        if not os.access(p, os.W_OK | os.X_OK):
            raise ParameterError(f"{option} '{p}': the folder is not writable")
        return p
    parent = p.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise ParameterError(f"{option} '{p}': '{parent}' is not a folder, so '{p}' cannot be created")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ParameterError(f"{option} '{p}': cannot be created, '{parent}' is not writable")
    return p


def _option(dest):
    return "--" + dest.replace("_", "-")


def check_outputs(args):
    """Check every output option of parsed command-line ``args`` (before the command runs).

    Checks the destinations of :data:`FIGURE_OPTIONS` and :data:`FILE_OPTIONS`
    that are set, then those the command lists in ``args.output_files`` and
    ``args.output_dirs`` (``set_defaults`` of its parser).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Raises
    ------
    ParameterError
        For the first bad output path.
    """
    inputs = _inputs(args)
    for dest in FIGURE_OPTIONS:
        if getattr(args, dest, None) is not None:
            check_figure_file(getattr(args, dest), _option(dest), inputs=inputs)
    for dest in (*FILE_OPTIONS, *getattr(args, "output_files", ())):
        if getattr(args, dest, None) is not None:
            check_output_file(getattr(args, dest), _option(dest), inputs=inputs)
    for dest in getattr(args, "output_dirs", ()):
        if getattr(args, dest, None) is not None:
            check_output_dir(getattr(args, dest), _option(dest))
