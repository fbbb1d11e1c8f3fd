"""``activemount examples DIR``: an editable copy of the shipped systems, designs, data and notebooks."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path


def add_parser(sub):
    p = sub.add_parser(
        "examples", help="copy the shipped systems, designs, data files and notebooks into DIR for editing",
        description="Copy every file that ships with activemount (systems/*.toml, designs/*.toml, data/*.csv, "
        "notebooks/*.ipynb) into DIR, in the same layout, so the designs' and notebooks' relative paths find the "
        "copies. The installed package's own copies are not for editing; study an edited copy by naming it, "
        "'activemount study DIR/systems/powertrain_1active_3passive.toml'. DIR is created if absent; an existing "
        "file is an error unless --force, which overwrites the example files only. Nothing is deleted.")
    p.add_argument("dir", metavar="DIR", help="folder to copy into (created if absent)")
    p.add_argument("--force", action="store_true",
                   help="overwrite example files that already exist in DIR (other files in DIR are left alone)")
    p.set_defaults(func=run)


def run(args):
    from ..io.shipped import DEFAULT_SYSTEM, copy_examples, display_path

    written = copy_examples(args.dir, force=args.force)
    w = sys.stdout.write
    w(f"wrote {len(written)} example files to {display_path(args.dir, given=args.dir)}/:\n")
    for p in written:
        w(f"  {display_path(p, given=p)}\n")
    w(f"edit them there and name the file to study it, e.g. activemount study "
      f"{shlex.quote(str(Path(args.dir) / 'systems' / f'{DEFAULT_SYSTEM}.toml'))}\n")
    return 0
