"""Shared test helpers: named tolerances, comparisons, the repository's files, small systems.

Tests import them with ``from helpers import ...`` (never from ``conftest`` or from one another)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from activemount.system import Mount, MountingSystem, Powertrain

#: Relative tolerance for two exact evaluations of the same linear model.
RTOL_EXACT = 1e-9


def rel_err(a, b):
    """Largest elementwise relative error of ``a`` against reference ``b``."""
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), np.finfo(float).tiny)))


def assert_rel_close(actual, expected, rtol, what=""):
    """Assert elementwise relative closeness with a readable message."""
    err = rel_err(actual, expected)
    assert err <= rtol, f"{what}: relative error {err:.3g} exceeds {rtol:.3g}"


def ss_dynamic_stiffness(sys, f_hz, out=0):
    """Frequency response of a ``[x, x_dot] -> F_T`` block combined to ``K(j omega)``."""
    w = 2 * np.pi * np.asarray(f_hz, float)
    H = np.asarray(sys(1j * w))
    return H[out, 0] + 1j * w * H[out, 1]


def frf_rel_err(a, b, floor=1e-15):
    """Largest error of FRF array ``a`` against ``b`` (outputs x inputs x freq), relative to each
    output/input pair's peak magnitude over the band.  Pairs whose peak is below ``floor`` are zero
    by symmetry (round-off only) and are skipped."""
    a, b = np.asarray(a), np.asarray(b)
    peak = np.max(np.abs(b), axis=2, keepdims=True)
    mask = np.broadcast_to(peak > floor, b.shape)
    return float(np.max(np.abs(a - b)[mask] / np.broadcast_to(peak, b.shape)[mask]))


def run_cli(capsys, *argv):
    """Run the command line in-process: ``(exit status, stdout, stderr)``."""
    from activemount.cli import main

    try:
        rc = main(list(argv))
    except SystemExit as exc:
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


# ----------------------------------------------------------------- repository files
#: Root of the repository.
REPO = Path(__file__).resolve().parents[1]
#: The shipped system files.
SYSTEMS = sorted((REPO / "systems").glob("*.toml"))


def installed_package(root, monkeypatch):
    """Make :mod:`activemount.io.shipped` see a wheel's layout: the package at ``root/site-packages/activemount``
    with the shipped files as package data under ``_shipped/<kind>/`` and no checkout beside it.  Returns that
    package folder."""
    import shutil
    import tomllib

    from activemount.io import shipped

    cfg = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    pkg = Path(root) / "site-packages" / "activemount"
    for name, folder in cfg["package-dir"].items():
        if name.startswith("activemount._shipped."):
            target = pkg / "_shipped" / name.rsplit(".", 1)[1]
            target.mkdir(parents=True)
            for pattern in cfg["package-data"][name]:
                for p in (REPO / folder).glob(pattern):
                    shutil.copyfile(p, target / p.name)
    monkeypatch.setattr(shipped, "_PKG", pkg)
    return pkg


# ----------------------------------------------------------------- small systems
def symmetric_system(m=100.0, I=(5.0, 4.0, 3.0), a=0.3, b=0.2, h=0.1, k=(1e5, 2e5, 3e5), c=(0, 0, 0)):
    pt = Powertrain(mass=m, inertia=np.diag(I))
    mounts = [Mount.voigt(f"m{i}", [sx * a, sy * b, -h], k, c) for i, (sx, sy) in
              enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])]
    return MountingSystem(powertrain=pt, mounts=mounts, name="sym")


#: A valid three-mount system file (one hydraulic axis; mount "c" keeps the layout from being a
#: mechanism: two tri-axial mounts leave the rotation about the line through them free).
GOOD = """
name = "t"
[powertrain]
mass = 100.0
inertia = [[5.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 3.0]]
[[mounts]]
name = "a"
position = [0.3, 0.2, -0.1]
stiffness = [1e5, 1e5, 2e5]
damping = [100.0, 100.0, 200.0]
[[mounts]]
name = "b"
position = [-0.3, -0.2, -0.1]
stiffness = {p = 1e5, q = 1e5}
damping = {p = 100.0, q = 100.0}
[mounts.axes.r]
model = "hydraulic"
preset = "mount_D"
[[mounts]]
name = "c"
position = [-0.3, 0.2, -0.1]
stiffness = [1e5, 1e5, 2e5]
damping = [100.0, 100.0, 200.0]
"""

#: Broken variants of GOOD: (id, file text, message regex).
BAD = [
    ("missing-key", GOOD.replace("mass = 100.0\n", ""), r"key 'powertrain': missing key 'mass'"),
    ("unknown-key", GOOD.replace('name = "t"', 'name = "t"\ncolour = "red"'), r"unknown key 'colour'"),
    ("wrong-shape", GOOD.replace("position = [0.3, 0.2, -0.1]", "position = [0.3, 0.2]"),
     r"'mounts\[0\] \(a\)\.position' .*shape \(3\)"),
    ("non-finite", GOOD.replace("damping = [100.0, 100.0, 200.0]", "damping = [100.0, nan, 200.0]", 1),
     r"'mounts\[0\] \(a\)\.damping' .*finite"),
    ("non-positive-mass", GOOD.replace("mass = 100.0", "mass = 0.0"), r"'powertrain\.mass' = 0 .*positive"),
    ("inertia-not-spd", GOOD.replace("[0.0, 0.0, 3.0]]", "[0.0, 0.0, -3.0]]"),
     r"'powertrain\.inertia' .*positive definite"),
    ("inertia-asymmetric", GOOD.replace("[[5.0, 0.0, 0.0], [0.0, 4.0", "[[5.0, 1.0, 0.0], [0.0, 4.0"),
     r"'powertrain\.inertia' .*symmetric"),
    ("triangle-inequality", GOOD.replace("[[5.0, 0.0, 0.0]", "[[10.0, 0.0, 0.0]"),
     r"'powertrain'.*'inertia'.*triangle"),
    ("zero-crank-axis", GOOD.replace("mass = 100.0", "mass = 100.0\ncrank_axis = [0.0, 0.0, 0.0]"),
     r"'powertrain\.crank_axis' .*non-zero length"),
    ("duplicate-names", GOOD.replace('name = "b"', 'name = "a"'), r"'mounts\[1\]\.name' = 'a' duplicates"),
    ("no-preset", GOOD.replace('preset = "mount_D"', 'preset = "mount_Q"'),
     r"key 'mounts\[1\] \(b\)\.axes\.r': preset 'mount_Q' does not exist"),
    ("bad-axis", GOOD.replace("[mounts.axes.r]", "[mounts.axes.w]"), r"unknown key 'w'"),
    ("not-toml", "mass = = 3", r"not valid TOML"),
    ("no-mounts", GOOD.split("[[mounts]]")[0], r"missing key 'mounts'"),
    ("bad-mount-name", GOOD.replace('name = "a"', 'name = "front left"'), r"'name' = 'front left'"),
]


# ----------------------------------------------------------------- bad input
#: Generous bound (s) on one command's wall time on bad input.  It catches a hang or an unbounded run;
#: it does not measure speed (the checks answer in well under a second once the package is imported).
BAD_INPUT_BOUND_S = 60.0


def tree(folder):
    """Every path under ``folder`` (relative), to compare before and after a command."""
    folder = Path(folder)
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def assert_one_line_error(rc, out, err, match=None):
    """Exit status 2 and exactly one line on stderr, ``activemount: error: ...`` (matching ``match``)."""
    import re

    lines = err.splitlines()
    assert rc == 2, f"exit status {rc}, stderr {err[-2000:]!r}"
    assert "Traceback" not in err, err[-2000:]
    assert len(lines) == 1 and lines[0].startswith("activemount: error: "), f"stderr was {err[-2000:]!r}"
    if match is not None:
        assert re.search(match, lines[0]), f"{lines[0]!r} does not match {match!r}"
    return lines[0]


def bad_input(capsys, folder, *argv, match=None, bound_s=BAD_INPUT_BOUND_S):
    """Run the command line in-process in ``folder`` (the current folder) on bad input.

    Asserts: exit 2, one line on stderr naming the problem (``match``), no traceback, no file left behind
    in ``folder``, and a wall time within ``bound_s``.  Returns the error line.
    """
    import time

    before = tree(folder)
    t0 = time.monotonic()
    rc, out, err = run_cli(capsys, *argv)
    elapsed = time.monotonic() - t0
    line = assert_one_line_error(rc, out, err, match)
    assert tree(folder) == before, f"files left behind: {sorted(set(tree(folder)) - set(before))}"
    assert elapsed < bound_s, f"took {elapsed:.1f} s on bad input (bound {bound_s:g} s)"
    return line


def run_cli_process(argv, cwd, timeout=BAD_INPUT_BOUND_S, env=None):
    """Run ``python -m activemount ARGV`` as a child process: ``(exit status, stdout, stderr, seconds)``.

    For the cases where a hang, a signal or process clean-up is the point; the child is killed (and the
    test fails) after ``timeout`` seconds.
    """
    import os
    import subprocess
    import sys
    import time

    full_env = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg", **(env or {}))
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "activemount", *map(str, argv)], cwd=cwd, env=full_env,
                       capture_output=True, text=True, timeout=timeout)
    return r.returncode, r.stdout, r.stderr, time.monotonic() - t0


def system_text(mounts, powertrain=None, name="t"):
    """A system file from ``(name, position, stiffness, damping)`` tuples (Voigt mounts)."""
    text = [f'name = "{name}"', powertrain or "[powertrain]\nmass = 100.0\n"
            "inertia = [[5.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 3.0]]"]
    for mname, pos, k, c in mounts:
        text.append(f'[[mounts]]\nname = "{mname}"\nposition = {list(pos)}\nstiffness = {list(k)}\n'
                    f"damping = {list(c)}")
    return "\n".join(text) + "\n"
