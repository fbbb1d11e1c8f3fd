"""The one path by which activemount reads a file: TOML documents and CSV tables.

Every reader of the package (system, element, design and specification files;
stiffness, rate-table and profile CSVs) goes through :func:`read_toml` or
:func:`read_csv`, so every file gets the same checks and the same error format:

* ``<file>: <problem>`` for the file as a whole, ``<file>: line <n>: <problem>``
  and ``<file>: line <n>, column '<name>': <problem>`` for a place in it;
* only regular files are opened (a named pipe or ``/dev/zero`` would block or
  never end), and never more than a stated number of bytes;
* text must be UTF-8 (a UTF-8 byte-order mark is accepted and dropped); UTF-16,
  Latin-1 and binary files get an error that says so;
* TOML nesting is bounded; CSV numbers are read strictly (``1_0`` is not a
  number, although Python's ``float`` would read it as 10) and must be finite.

TOML problems raise :class:`~activemount.errors.SystemFileError`, CSV problems
:class:`~activemount.errors.DataFileError`; both are ``ValueError``.

Files the package writes in one piece (system files, FMUs, ``.mat`` files) go
through :func:`atomic_output`: written beside the target and renamed onto it,
with the mode of any newly created file (``0o666`` less the umask).
"""

from __future__ import annotations

import contextlib
import csv
import os
import re
import secrets
import stat
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DataFileError, ParameterError, SystemFileError

__all__ = [
    "read_text",
    "as_path",
    "read_toml",
    "read_csv",
    "CsvTable",
    "resolve_relative",
    "atomic_output",
    "MAX_TOML_BYTES",
    "MAX_CSV_BYTES",
    "MAX_CSV_ROWS",
    "MAX_TOML_DEPTH",
]

#: Largest TOML file read (bytes): system and design files are a few kB.
MAX_TOML_BYTES = 4 * 2**20
#: Largest CSV file read (bytes).
MAX_CSV_BYTES = 64 * 2**20
#: Most data rows of a CSV table (callers may lower it, e.g. for a fit whose memory grows with the points).
MAX_CSV_ROWS = 1_000_000
#: Deepest nesting of tables and arrays in a TOML file.
MAX_TOML_DEPTH = 32

# A decimal number as people and spreadsheets write it: no digit separators, no hex, no "nan"/"inf".
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_NON_FINITE = ("nan", "inf", "infinity")
_UTF16_BOMS = (b"\xff\xfe", b"\xfe\xff")
_UTF32_BOMS = (b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff")


def as_path(path, who="path", what="file"):
    """``path`` as a :class:`Path`; anything but text or a path-like object is a :class:`ParameterError`.

    Parameters
    ----------
    path : str or path-like
        The path given.
    who : str
        The function or option, for the message.
    what : str
        What the file is, for the message.

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        For anything that is not text or path-like (e.g. a dict or a number).

    Examples
    --------
    >>> as_path("systems/x.toml").name
    'x.toml'
    """
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not isinstance(path, (str, os.PathLike)) or not str(path):
        raise ParameterError(f"{who}: parameter 'path' = {path!r:.60} violates the rule: must be the path of a "
                             f"{what} (text or pathlib.Path)")
    return Path(path)


def _read_bytes(path, max_bytes, what, error):
    """Bytes of a regular file, refusing pipes, devices, directories and files over ``max_bytes``."""
    path = as_path(path, what=what)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error(f"{path}: no such file") from None
    except NotADirectoryError:
        raise error(f"{path}: no such file (a part of the path is not a folder)") from None
    except PermissionError:
        raise error(f"{path}: permission denied") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{path}: is a folder, not a {what}")
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: is not a regular file (a pipe, device or socket); give a {what} on disk")
    if st.st_size > max_bytes:
        raise error(f"{path}: is {st.st_size} bytes, more than the {max_bytes} bytes allowed for a {what}")
    try:
        # O_NONBLOCK: should the path have become a pipe since stat(), open() must not wait for a writer.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except PermissionError:
        raise error(f"{path}: permission denied") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read ({exc.strerror or exc})") from None
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
            raise error(f"{path}: is not a regular file (a pipe, device or socket); give a {what} on disk")
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise error(f"{path}: is more than the {max_bytes} bytes allowed for a {what}")
    return data


def read_text(path, *, what="file", max_bytes=MAX_CSV_BYTES, error=DataFileError):
    """UTF-8 text of a regular file (a UTF-8 byte-order mark is dropped).

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for messages ("system file", "CSV file", ...).
    max_bytes : int
        Largest size read; a larger file is an error.
    error : type
        Exception class raised (a subclass of :class:`~activemount.errors.ActiveMountError`).

    Returns
    -------
    str
    """
    data = _read_bytes(path, max_bytes, what, error)
    if data.startswith(_UTF32_BOMS) or data.startswith(_UTF16_BOMS):
        raise error(f"{path}: is UTF-16 or UTF-32 encoded; save the {what} as UTF-8")
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        raise error(f"{path}: line {line}: contains a NUL byte; a {what} is text (UTF-8), not binary data")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise error(f"{path}: line {line}: byte 0x{data[exc.start]:02x} is not UTF-8 (Latin-1 or another "
                    f"legacy encoding?); save the {what} as UTF-8") from None


def _depth(value, limit, level=1):
    """Nesting depth of parsed TOML (tables and arrays), stopping once past ``limit``."""
    if level > limit:
        return level
    if isinstance(value, dict):
        return max((_depth(v, limit, level + 1) for v in value.values()), default=level)
    if isinstance(value, list):
        return max((_depth(v, limit, level + 1) for v in value), default=level)
    return level - 1


def read_toml(path, *, what="TOML file", max_bytes=MAX_TOML_BYTES, max_depth=MAX_TOML_DEPTH):
    """Parse a TOML file into a dict; every problem names the file.

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for messages ("system file", "design file", ...).
    max_bytes : int
        Largest file size read.
    max_depth : int
        Deepest nesting of tables and arrays accepted.

    Returns
    -------
    dict

    Raises
    ------
    SystemFileError
        Missing, unreadable, not a regular file, too large, not UTF-8, not
        valid TOML, or nested too deeply.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.toml"
    >>> _ = p.write_text("mass = 139.5\\n")
    >>> read_toml(p)
    {'mass': 139.5}
    """
    text = read_text(path, what=what, max_bytes=max_bytes, error=SystemFileError)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SystemFileError(f"{path}: not valid TOML ({exc})") from None
    except RecursionError:
        raise SystemFileError(f"{path}: tables or arrays nested too deeply (more than {max_depth} levels)") from None
    if _depth(data, max_depth) > max_depth:
        raise SystemFileError(f"{path}: tables or arrays nested too deeply (more than {max_depth} levels)")
    return data


def resolve_relative(base_dir, name):
    """``name`` as a path, relative names taken from ``base_dir`` (the folder of the file naming it).

    Parameters
    ----------
    base_dir : str or Path or None
        Folder of the file in which ``name`` appears; ``None`` leaves a relative
        name relative to the working directory.
    name : str or Path
        The file name as written.

    Returns
    -------
    Path
        ``name`` if absolute (or ``base_dir`` is ``None``), else ``base_dir / name``.
    """
    p = Path(name)
    return p if p.is_absolute() or base_dir is None else Path(base_dir) / p


# ----------------------------------------------------------------------------- writing
def _new_file_beside(path):
    """``(fd, name)`` of a new, empty, uniquely named file in ``path``'s folder, open for writing.

    Created with mode ``0o666`` like any file a program opens for writing, so the umask (and a folder's
    default ACL) decides its permissions; :func:`tempfile.mkstemp` would make it ``0o600``, private to the
    owner, which an atomic rename would then carry onto the output.
    """
    folder = path.parent if str(path.parent) else Path(".")
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        name = folder / f".{path.name}.{secrets.token_hex(6)}.tmp"
        try:
            return os.open(name, flags, 0o666), name
        except FileExistsError:
            continue
    raise FileExistsError(f"{folder}: no free temporary name for {path.name} after 100 tries")


@contextlib.contextmanager
def atomic_output(path):
    """Write a file in one piece: yield a new temporary path beside ``path``, rename it onto ``path`` on success.

    A reader never sees half a file, and a failed or interrupted write leaves
    ``path`` as it was and no temporary file behind.  The temporary file is
    created empty with mode ``0o666`` (the umask applies), so the output gets
    the permissions of any newly created file (``0o644`` under the usual umask
    ``022``), not the owner-only ``0o600`` of :func:`tempfile.mkstemp`.

    Parameters
    ----------
    path : str or Path
        The file to write; its folder must exist.

    Yields
    ------
    Path
        The temporary file (empty) to write to, by name; the writer may reopen
        or truncate it, which keeps its mode.

    Raises
    ------
    OSError
        When the folder cannot be written or the rename fails (the caller turns
        it into a message naming the file).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> with atomic_output(target) as tmp:
    ...     _ = tmp.write_text("done\\n")
    >>> target.read_text(), sorted(p.name for p in target.parent.iterdir())
    ('done\\n', ['out.txt'])
    """
    path = Path(path)
    fd, tmp = _new_file_beside(path)
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


# ----------------------------------------------------------------------------- CSV
@dataclass(frozen=True)
class CsvTable:
    """Numeric columns of a CSV file, with the line of every row for messages.

    Attributes
    ----------
    path : str
        The file read.
    header : tuple of str
        Column names as written in the header.
    columns : dict
        Column name -> float array (one entry per data row) for the columns asked for.
    lines : ndarray of int
        Line number (1-based) of every data row.
    header_line : int
        Line number of the header.
    """

    path: str
    header: tuple
    columns: dict = field(repr=False)
    lines: np.ndarray = field(repr=False)
    header_line: int = 1

    def __len__(self):
        return int(self.lines.size)

    def __getitem__(self, name):
        return self.columns[name]

    def fail(self, row, column, message):
        """Raise :class:`DataFileError` at data row ``row`` (index) and ``column`` (or ``None``)."""
        raise DataFileError(_where(self.path, int(self.lines[row]), column) + message)

    def check(self, column, ok, rule):
        """Fail at the first row where the boolean array ``ok`` is false: ``<value> violates the rule: <rule>``."""
        bad = np.flatnonzero(~np.asarray(ok, bool))
        if bad.size:
            i = bad[0]
            self.fail(i, column, f"{self.columns[column][i]:g} violates the rule: {rule}")


def _where(path, line, column=None):
    col = f", column '{column}'" if column else ""
    return f"{path}: line {line}{col}: "


def read_csv(path, columns, *, optional=(), allow_extra=False, min_rows=1, max_rows=MAX_CSV_ROWS,
             max_bytes=MAX_CSV_BYTES, what="CSV file"):
    """Read numeric columns of a CSV file with a header line.

    Lines whose first non-blank character is ``#`` are comments; blank lines
    are skipped.  The first other line is the header (columns in any order).

    Parameters
    ----------
    path : str or Path
    columns : sequence of str
        Required columns.
    optional : sequence of str
        Columns read when present.
    allow_extra : bool
        Accept (and ignore) columns that are neither required nor optional.
    min_rows, max_rows : int
        Fewest and most data rows accepted.
    max_bytes : int
        Largest file size read.
    what : str
        What the file is, for messages.

    Returns
    -------
    CsvTable

    Raises
    ------
    DataFileError
        Naming the file, the line and the column: a missing, unknown or
        repeated column, a row with the wrong number of cells, a cell that is
        not a finite decimal number, too few or too many rows.
    """
    text = read_text(path, what=what, max_bytes=max_bytes, error=DataFileError)
    wanted = list(columns) + [c for c in optional if c not in columns]
    lines = text.splitlines()
    numbered = ((i, ln) for i, ln in enumerate(lines, start=1) if ln.strip() and not ln.lstrip().startswith("#"))
    try:
        head_line, head_text = next(numbered)
    except StopIteration:
        raise DataFileError(f"{path}: empty file; expected a header line naming the columns "
                            f"{', '.join(columns)}") from None
    header = tuple(c.strip() for c in next(csv.reader([head_text])))
    for name in header:
        if header.count(name) > 1:
            raise DataFileError(_where(path, head_line, name) + "column named twice in the header")
        if not allow_extra and name not in wanted:
            raise DataFileError(_where(path, head_line, name) + f"unknown column; expected {', '.join(wanted)}")
    for name in columns:
        if name not in header:
            raise DataFileError(_where(path, head_line, name) + f"missing column; the header must name "
                                f"{', '.join(columns)}")
    index = {name: header.index(name) for name in wanted if name in header}
    ncell = len(header)
    values = {name: [] for name in index}
    rows = []
    for lineno, line in numbered:
        if len(rows) >= max_rows:
            raise DataFileError(f"{path}: more than {max_rows} data rows, the limit for a {what}; thin the "
                                "data or split the file")
        cells = next(csv.reader([line]))
        if len(cells) != ncell:
            raise DataFileError(_where(path, lineno) + f"expected {ncell} cells like the header, got {len(cells)}")
        for name, j in index.items():
            cell = cells[j].strip()
            if not _NUMBER.fullmatch(cell):
                kind = "finite" if cell.lower().lstrip("+-") in _NON_FINITE else "decimal"
                raise DataFileError(_where(path, lineno, name) + f"{cell!r} is not a {kind} number")
            v = float(cell)
            if not np.isfinite(v):  # an exponent beyond the float range, e.g. 1e999
                raise DataFileError(_where(path, lineno, name) + f"{cell!r} is not a finite number")
            values[name].append(v)
        rows.append(lineno)
    if len(rows) < min_rows:
        raise DataFileError(f"{path}: {len(rows)} data row(s) after the header on line {head_line}; "
                            f"a {what} needs at least {min_rows}")
    return CsvTable(path=str(path), header=header, columns={k: np.array(v, float) for k, v in values.items()},
                    lines=np.array(rows, dtype=int), header_line=head_line)
