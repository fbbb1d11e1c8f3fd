"""Output paths, checked before any work is done, and the atomic output folder.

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

:class:`OutputFolder` is the study's folder: written into a temporary folder
beside it and put in place in one rename, under a lock, so a failed or
interrupted run leaves the previous folder as it was.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import sys
import threading
import uuid
from pathlib import Path

from ..errors import ActiveMountError, ParameterError, StudyOutputError

__all__ = [
    "check_outputs",
    "check_output_file",
    "check_figure_file",
    "check_output_dir",
    "figure_formats",
    "FILE_OPTIONS",
    "FIGURE_OPTIONS",
    "INPUT_OPTIONS",
    "OutputFolder",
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


# ------------------------------------------------------------------ output folder
def _write_error(path, exc):
    reason = exc.strerror or str(exc)
    return StudyOutputError(f"{path}: cannot write the study ({reason})")


class OutputFolder:
    """An output folder (the study's), written atomically under a lock.

    Files go into a temporary folder beside ``out`` (same file system); when
    all are written, the temporary folder replaces ``out`` in one rename
    (an atomic exchange where the kernel offers it).  A lock file beside
    ``out`` (``.<name>.lock``, ``flock``) keeps a second study out; a signal
    (SIGTERM, SIGHUP) or an error removes the temporary folder and leaves
    ``out`` as it was.

    Parameters
    ----------
    out : str or path-like
        The folder to write (``--out``); a new folder, or one a previous run wrote.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> folder = OutputFolder(root / "run")
    >>> folder.check()
    >>> with folder:
    ...     _ = folder.write("a.txt", lambda p: p.write_text("done"))
    ...     folder.commit()
    >>> sorted(p.name for p in (root / "run").iterdir())
    ['a.txt']
    >>> import shutil; shutil.rmtree(root)
    """

    def __init__(self, out):
        self.given = out
        self.out = Path(out).absolute()
        self.parent = self.out.parent
        self.name = self.out.name
        self.lock_path = self.parent / f".{self.name}.lock"
        self.tmp = None
        self._fd = None
        self._handlers = {}

    # -- before any work
    def check(self):
        """Refuse an ``out`` that is not a folder, or a folder that holds anything but a previous study."""
        out = self.out
        check_output_dir(self.given, "--out")
        if not self.name or out == Path(out.anchor):
            raise ParameterError(f"--out: '{out}' cannot be a study folder")
        if out.exists() and not out.is_dir():
            raise ParameterError(f"--out: '{out}' exists and is not a folder")
        if out.is_dir():
            extra = self._foreign_entries()
            if extra:
                raise ParameterError(f"--out: '{out}' holds {', '.join(sorted(extra)[:3])}, which no study wrote; "
                                     "the study replaces the whole folder, so give a new or a study folder")
        parent = next((p for p in [self.parent, *self.parent.parents] if p.exists()), None)
        if parent is None or not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
            raise StudyOutputError(f"{parent}: cannot write the study (permission denied or not a folder)")

    def _foreign_entries(self):
        entries = {p.name for p in self.out.iterdir()}
        if not entries:
            return set()
        try:
            previous = json.loads((self.out / "results.json").read_text())
            listed = set(previous.get("files", [])) if isinstance(previous, dict) and "activemount_version" in \
                previous else None
        except (OSError, ValueError):
            listed = None
        if listed is None:
            return entries
        return entries - listed - {"results.json"}

    # -- the run
    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
                if sig is not None:
                    self._handlers[sig] = signal.signal(sig, _raise_exit)
        try:
            self.parent.mkdir(parents=True, exist_ok=True)
            self._lock()
            self._clean_stale()
            # os.mkdir (not mkdtemp): the folder gets the permissions any folder the user makes gets
            self.tmp = self.parent / f".{self.name}.tmp-{os.getpid()}-{uuid.uuid4().hex[:8]}"
            os.mkdir(self.tmp)
        except StudyOutputError:
            self._release()
            raise
        except OSError as exc:
            self._release()
            raise _write_error(Path(exc.filename) if exc.filename else self.parent, exc) from None
        return self

    def __exit__(self, exc_type, exc, tb):
        self._release()
        if isinstance(exc, OSError) and not isinstance(exc, ActiveMountError):
            raise _write_error(Path(exc.filename) if exc.filename else self.out, exc) from None
        return False

    def _release(self):
        """Remove the temporary folder (if any), unlock, restore the signal handlers."""
        if self.tmp is not None and self.tmp.exists():
            shutil.rmtree(self.tmp, ignore_errors=True)
        self._unlock()
        for sig, handler in self._handlers.items():
            signal.signal(sig, handler)
        self._handlers = {}

    def path(self, name):
        """Where to write file ``name`` now (inside the temporary folder)."""
        return self.tmp / name

    def write(self, name, writer):
        """Run ``writer(path)`` for file ``name``; an ``OSError`` becomes a :class:`StudyOutputError` naming it."""
        p = self.path(name)
        try:
            writer(p)
        except OSError as exc:
            raise _write_error(self.out / name, exc) from None
        return self.out / name

    def commit(self):
        """Put the complete temporary folder in place of ``out``."""
        try:
            if not self.out.exists():
                os.rename(self.tmp, self.out)
            elif _exchange(self.tmp, self.out):
                shutil.rmtree(self.tmp, ignore_errors=True)  # the previous study, now in the temporary name
            else:
                backup = self.parent / f".{self.name}.old-{os.getpid()}"
                os.rename(self.out, backup)
                os.rename(self.tmp, self.out)
                shutil.rmtree(backup, ignore_errors=True)
        except OSError as exc:
            raise _write_error(self.out, exc) from None
        self.tmp = None

    # -- lock
    def _lock(self):
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: an exclusive lock file
            try:
                self._fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                raise StudyOutputError(f"{self.out}: another study is writing this folder (lock file "
                                       f"{self.lock_path}; remove it if no study runs)") from None
        else:
            while True:
                fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except OSError as exc:
                    if exc.errno not in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                        os.close(fd)
                        raise
                    holder = os.read(fd, 64).decode("ascii", "replace").strip() or "?"
                    os.close(fd)
                    raise StudyOutputError(f"{self.out}: another study (pid {holder}) is writing this folder; wait "
                                           "for it to finish or give another --out") from None
                # The holder before us may have removed the file after we opened it: lock the file on disk.
                try:
                    same = os.path.samestat(os.fstat(fd), os.stat(self.lock_path))
                except FileNotFoundError:
                    same = False
                if same:
                    self._fd = fd
                    break
                os.close(fd)
        os.ftruncate(self._fd, 0)
        os.write(self._fd, f"{os.getpid()}\n".encode())

    def _unlock(self):
        if self._fd is not None:
            try:
                os.unlink(self.lock_path)  # while still holding it, so no one locks a removed file
            except OSError:
                pass
            os.close(self._fd)
            self._fd = None

    def _clean_stale(self):
        """Leftovers of a study killed outright (we hold the lock, so no one else is writing them)."""
        for p in self.parent.glob(f".{self.name}.old-*"):
            if not self.out.exists():  # killed between the two renames: the backup is the previous study
                os.rename(p, self.out)
            else:
                shutil.rmtree(p, ignore_errors=True)
        for p in self.parent.glob(f".{self.name}.tmp-*"):
            shutil.rmtree(p, ignore_errors=True)


def _raise_exit(signum, frame):
    raise SystemExit(128 + signum)


def _exchange(a, b):
    """Swap two paths atomically (Linux ``renameat2(RENAME_EXCHANGE)``); ``False`` where not available."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(str(a)), at_fdcwd, os.fsencode(str(b)), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EXDEV):
        return False
    raise OSError(err, os.strerror(err), str(b))
