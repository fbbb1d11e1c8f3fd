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


# ----------------------------------------------------------------- small systems
def symmetric_system(m=100.0, I=(5.0, 4.0, 3.0), a=0.3, b=0.2, h=0.1, k=(1e5, 2e5, 3e5), c=(0, 0, 0)):
    pt = Powertrain(mass=m, inertia=np.diag(I))
    mounts = [Mount.voigt(f"m{i}", [sx * a, sy * b, -h], k, c) for i, (sx, sy) in
              enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])]
    return MountingSystem(powertrain=pt, mounts=mounts, name="sym")


#: A valid two-mount system file (one hydraulic axis).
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
    ("triangle-inequality", GOOD.replace("[[5.0, 0.0, 0.0]", "[[10.0, 0.0, 0.0]"), r"powertrain\.inertia.*triangle"),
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
