"""Command line: ``activemount <command> ...``.

Each command lives in its own module with ``add_parser(subparsers)`` that
registers a sub-parser whose ``func(args)`` runs it.  Bad input of any kind
becomes one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import tomllib

from ..errors import ActiveMountError

__all__ = ["main", "COMMAND_MODULES"]

#: What ``activemount --help`` says first.
DESCRIPTION = ("Passive and active engine mounts and 6-DOF powertrain mounting systems: modes and decoupling, "
               "transmitted forces, controller design, layout optimisation and robustness sweeps. Start with "
               "'activemount study' (a full report on the shipped powertrain with an active mount) or "
               "'activemount study SYSTEM.toml'; 'activemount COMMAND --help' describes each command.")

#: Modules (relative to this package) that each register one or more commands.
COMMAND_MODULES = ["stiffness", "system", "fit", "design", "study", "simulate", "sweep", "control", "export"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse prints usage + message by default)
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def build_parser():
    parser = _Parser(prog="activemount", description=DESCRIPTION)
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"activemount {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for mod in COMMAND_MODULES:
        importlib.import_module(f".{mod}", __name__).add_parser(sub)
    return parser


def fail(message):
    """Print one line on stderr and exit with status 2."""
    text = " ".join(str(message).split())
    sys.stderr.write(f"activemount: error: {text}\n")
    raise SystemExit(2)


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
    try:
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
        fail(f"{getattr(exc, 'filename', '')}: {exc.strerror}")
    return int(rc or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
