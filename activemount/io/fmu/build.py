"""Writing an FMU: the folder tree, the platform binary (built with fmpy's CMake project) and the archive.

The binary is compiled from the FMU's own ``sources/`` with the FMI headers and
the CMake project that ship with fmpy (:func:`fmpy.build.create_cmake_settings`
writes the build settings; CMake and the system C compiler do the build).  The
sources stay in the archive, so another platform can build its binary from it
(``python -m fmpy compile model.fmu``, or any FMI tool).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from ...errors import ActiveMountError, ParameterError
from ..files import atomic_output

# Public: the errors a user may catch and the toolchain check; the rest serves export_fmu.
__all__ = ["BuildError", "ToolchainError", "find_toolchain"]

#: Folder of the fixed C sources of every exported FMU.
CSRC = Path(__file__).resolve().parent / "csrc"

#: C compilers looked for on ``PATH`` when ``$CC`` is not set, in this order.
COMPILERS = ("cc", "gcc", "clang")


class ToolchainError(ActiveMountError, RuntimeError):
    """CMake or a C compiler, needed to build an FMU's binary, is not available."""


class BuildError(ActiveMountError, RuntimeError):
    """Compiling an FMU's binary failed (the message carries the compiler's last lines)."""


def platform():
    """FMI 2.0 platform folder of this machine's binaries (``linux64``, ``darwin64``, ``win64``)."""
    import fmpy

    return fmpy.platform


def find_toolchain():
    """Paths of CMake and of the C compiler a build would use.

    The compiler is ``$CC`` when set, else the first of :data:`COMPILERS` on ``PATH``.

    Returns
    -------
    cmake, cc : str

    Raises
    ------
    ToolchainError
        Naming what was searched and where.
    """
    path = os.environ.get("PATH", "")
    cc_env = os.environ.get("CC")
    if cc_env:
        cc = shutil.which(cc_env)
        if cc is None:
            raise ToolchainError(f"no C compiler found: $CC = {cc_env!r} is not an executable on PATH ({path}); "
                                 "unset CC or point it to a compiler, or export a source-only FMU (compile=False, "
                                 "--source-only)")
    else:
        cc = next((c for c in map(shutil.which, COMPILERS) if c), None)
        if cc is None:
            raise ToolchainError(f"no C compiler found: searched $CC (not set) and {', '.join(COMPILERS)} on PATH "
                                 f"({path}); install one (e.g. Debian's gcc) or export a source-only FMU "
                                 "(compile=False, --source-only)")
    folders = _cmake_folders()
    cmake = next((c for c in (shutil.which("cmake", path=f) for f in folders) if c), None)
    if cmake is None:
        raise ToolchainError(f"CMake not found: searched {os.pathsep.join(folders)}; the FMU binary is built with "
                             "fmpy's CMake project: install CMake (fmpy's dependency 'cmake' from PyPI, or Debian's "
                             "cmake) or export a source-only FMU (compile=False, --source-only)")
    return cmake, cc


def _cmake_folders():
    """Where CMake is looked for: ``PATH``, then this interpreter's scripts folder (a virtual environment that
    is not on ``PATH`` still has the ``cmake`` that fmpy depends on)."""
    import sysconfig

    folders = [f for f in os.environ.get("PATH", "").split(os.pathsep) if f]
    scripts = sysconfig.get_path("scripts")
    if scripts and scripts not in folders:
        folders.append(scripts)
    return folders


def check_output_path(path, suffix):
    """The output file as a Path, after checking that its folder exists and can be written.

    Raises
    ------
    ParameterError
        Wrong suffix, missing folder, a folder that is a file, or one that cannot be written.
    """
    out = Path(path)
    if out.suffix.lower() != suffix:
        raise ParameterError(f"output {str(out)!r} must end in {suffix}")
    folder = out.parent if str(out.parent) else Path(".")
    if out.is_dir():
        raise ParameterError(f"output {str(out)!r} is a folder; give a file name ending in {suffix}")
    if not folder.exists():
        raise ParameterError(f"output folder {str(folder)!r} does not exist")
    if not folder.is_dir():
        raise ParameterError(f"output folder {str(folder)!r} is not a folder")
    try:  # the only reliable test (permissions, read-only mounts, root): write something there
        fd, probe = tempfile.mkstemp(prefix=".activemount-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ParameterError(f"output folder {str(folder)!r} cannot be written ({exc.strerror})") from None
    return out


def _run(cmd, timeout_s, env, what):
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, env=env, check=False)
    except subprocess.TimeoutExpired:
        raise BuildError(f"{what} did not finish within {timeout_s:g} s") from None
    if res.returncode != 0:
        tail = " | ".join(line.strip() for line in (res.stdout + res.stderr).strip().splitlines()[-12:])
        raise BuildError(f"{what} failed (exit status {res.returncode}): {tail}")


def _compile(unzipdir, timeout_s):
    import fmpy
    from fmpy.build import create_cmake_settings

    cmake, cc = find_toolchain()
    env = dict(os.environ, CC=cc)
    with tempfile.TemporaryDirectory(prefix="activemount-build-") as build:
        # Only the FMI functions are exported from the binary (fmi2Functions.h marks them visible), so two
        # FMUs loaded into one process never see each other's model code.
        create_cmake_settings(unzipdir, build, cmake_options={"CMAKE_C_VISIBILITY_PRESET:STRING": "hidden"})
        source = Path(fmpy.__file__).resolve().parent / "c-code"
        _run([cmake, "-S", str(source), "-B", build], timeout_s, env, f"CMake configuration (C compiler {cc})")
        _run([cmake, "--build", build, "--target", "install", "--config", "Release"], timeout_s, env,
             f"compiling the FMU's C sources with {cc}")


def write_fmu(out, files, identifier, *, compile=True, timeout_s=600.0):
    """Write the FMU archive ``out``.

    Parameters
    ----------
    out : Path
        Checked output file (:func:`check_output_path`).
    files : dict
        ``{path inside the FMU: text}`` (``modelDescription.xml``, ``sources/...``).
    identifier : str
        Model identifier (the binary's name).
    compile : bool
        Build the binary for this platform (else a source-only FMU).
    timeout_s : float
        Bound of each build command.

    Returns
    -------
    str or None
        The platform folder of the binary, ``None`` for a source-only FMU.
    """
    from fmpy.util import create_zip_archive

    with tempfile.TemporaryDirectory(prefix="activemount-fmu-") as tmp:
        root = Path(tmp) / "fmu"
        for rel, text in files.items():
            p = root / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text, encoding="utf-8")
        plat = None
        if compile:
            _compile(root, timeout_s)
            plat = platform()
            built = list((root / "binaries" / plat).glob(f"{identifier}.*"))
            if not built:
                raise BuildError(f"the build wrote no binary {identifier}.* under binaries/{plat}")
        # Build into the output folder, then rename: a failed or interrupted export leaves no broken file,
        # and the FMU gets the mode of any new file (0o666 less the umask).
        with atomic_output(out) as partial:
            create_zip_archive(str(partial), root)
    return plat
