"""Command line: ``activemount <command> ...``.

Each command lives in its own module with ``add_parser(subparsers)`` that
registers a sub-parser whose ``func(args)`` runs it.  Bad input of any kind
becomes one line on stderr and exit status 2; output paths are checked before
the command runs (:mod:`activemount.io.outputs`).  The package's warnings are
one line each (``activemount: warning: ...``).  Ctrl-C ends a command with one
line and exit status 130, SIGTERM with one line and 143; either way solver
child processes are stopped first.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import sys
import threading
import tomllib
import warnings

from ..deprecation import moved_getattr
from ..errors import ActiveMountError, ActiveMountWarning

__all__ = ["main", "fail", "COMMAND_MODULES", "EXIT_BAD_INPUT", "EXIT_INTERRUPTED", "EXIT_TERMINATED"]

#: ``activemount.cli.outputs`` moved to :mod:`activemount.io.outputs` (resolved with a warning)
__getattr__ = moved_getattr(__name__)

#: Exit status of bad input (and of every error the package raises on purpose).
EXIT_BAD_INPUT = 2
#: Exit status after Ctrl-C (128 + SIGINT, the shell's convention).
EXIT_INTERRUPTED = 130
#: Exit status after SIGTERM (128 + SIGTERM).
EXIT_TERMINATED = 143

#: What ``activemount --help`` says first.
DESCRIPTION = ("Passive and active engine mounts and 6-DOF powertrain mounting systems: modes and decoupling, "
               "transmitted forces, controller design, layout optimisation and robustness sweeps. Start with "
               "'activemount study' (a full report on the shipped powertrain with an active mount) or "
               "'activemount study SYSTEM.toml'; 'activemount examples DIR' copies the shipped systems, designs, "
               "data and notebooks for editing; 'activemount COMMAND --help' describes each command.")

#: Modules (relative to this package) that each register one or more commands.
COMMAND_MODULES = ["stiffness", "system", "fit", "design", "study", "simulate", "sweep", "control", "export",
                   "examples"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse prints usage + message by default)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def build_parser():
    parser = _Parser(prog="activemount", description=DESCRIPTION)
    from .._version import __version__

    parser.add_argument("--version", action="version", version=f"activemount {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for mod in COMMAND_MODULES:
        importlib.import_module(f".{mod}", __name__).add_parser(sub)
    return parser


def fail(message, status=EXIT_BAD_INPUT, kind="error"):
    """Print one line on stderr (``activemount: error: ...``) and exit with ``status``.

    Parameters
    ----------
    message : str or Exception
        The text; line breaks and runs of blanks become single blanks.
    status : int
        Exit status (2 for bad input).
    kind : str
        ``"error"`` or ``"warning"``, after ``activemount:``.
    """
    text = " ".join(str(message).split())
    sys.stderr.write(f"activemount: {kind}: {text}\n")
    sys.stderr.flush()
    raise SystemExit(status)


class Terminated(BaseException):
    """Raised in the main thread by SIGTERM, so that ``finally`` blocks stop child processes.

    A ``BaseException`` like ``KeyboardInterrupt``: ``except Exception`` around
    user code (plant factories) must not swallow it.
    """


def _show_warning(message, category, filename, lineno, file=None, line=None):
    name = "warning" if issubclass(category, ActiveMountWarning) else f"warning ({category.__name__})"
    text = " ".join(str(message).split())
    sys.stderr.write(f"activemount: {name}: {text}\n")


@contextlib.contextmanager
def _command_context():
    """One-line warnings, and SIGTERM raised as :class:`Terminated` (main thread only) while a command runs."""
    with warnings.catch_warnings():
        warnings.simplefilter("default", ActiveMountWarning)
        warnings.showwarning = _show_warning
        previous = None
        if threading.current_thread() is threading.main_thread():
            def on_sigterm(signum, frame):
                raise Terminated()

            previous = signal.signal(signal.SIGTERM, on_sigterm)
        try:
            yield
        finally:
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)


def main(argv=None):
    """Entry point of the ``activemount`` console script.

    A package error, invalid TOML or a missing file is reported as one line on
    stderr with exit status 2 (:func:`fail`).

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 on success, or the subcommand's status (1 when, e.g., an
        optimisation finds no feasible layout).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    from ..io.outputs import check_outputs

    try:
        with _command_context():
            try:
                check_outputs(args)  # before any work: a bad --png must not cost a computation
                rc = args.func(args)
            except ActiveMountError as exc:
                fail(exc)
            except tomllib.TOMLDecodeError as exc:
                fail(f"{getattr(args, 'file', '')}: not valid TOML ({exc})")
            except BrokenPipeError:  # output piped into e.g. `head`
                sys.stderr.close()
                return 0
            except FileNotFoundError as exc:
                fail(f"{exc.filename}: no such file")
            except OSError as exc:
                fail(f"{getattr(exc, 'filename', '') or args.command}: {exc.strerror or exc}")
            except MemoryError:
                fail(f"{args.command}: ran out of memory; ask for less (fewer points, samples or a shorter time)")
    except KeyboardInterrupt:
        fail(f"{args.command}: interrupted", EXIT_INTERRUPTED, kind="stopped")
    except Terminated:
        fail(f"{args.command}: terminated (SIGTERM)", EXIT_TERMINATED, kind="stopped")
    return int(rc or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
