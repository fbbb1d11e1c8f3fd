"""Shared test helpers: named tolerances, comparisons, the repository's files, small systems.

Tests import them with ``from helpers import ...`` (never from ``conftest`` or from one another)."""

from __future__ import annotations

import dataclasses
import functools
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


#: Relative floor (to an input's largest response) below which an output/input pair is round-off only.
#: A pair that is zero by symmetry is computed as a cancellation of terms no larger than the input's
#: largest response, so what is left is a few eps (2.2e-16) of that response, amplified at most by the
#: conditioning of the solve; 1e-10 leaves a factor of about 1e5 for both.  Genuine pairs of the test
#: systems are 1e-8 of it or more (displacements in m per N m beside forces in N per N m), so none is skipped.
FRF_ZERO_FLOOR_REL = 1e-10


def frf_rel_err(a, b, floor_rel=FRF_ZERO_FLOOR_REL):
    """Largest error of FRF array ``a`` against ``b`` (outputs x inputs x freq), relative to each
    output/input pair's peak magnitude over the band.

    Pairs whose peak is below ``floor_rel`` times the largest response of the same input (over every output
    and frequency) are zero up to round-off (zero by symmetry) and are skipped: an absolute floor would
    depend on the units and size of the system, a relative one on the arithmetic only."""
    a, b = np.asarray(a), np.asarray(b)
    peak = np.max(np.abs(b), axis=2, keepdims=True)
    column = np.max(peak, axis=0, keepdims=True)
    genuine = (peak > floor_rel * column) & (peak > 0)
    # A pair skipped as zero in the reference must be zero in the response under test too.
    peak_a = np.max(np.abs(a), axis=2, keepdims=True)
    wrong = ~genuine & (peak_a > floor_rel * column)
    if np.any(wrong):
        o, i, _ = np.argwhere(wrong)[0]
        raise AssertionError(f"pair (output {o}, input {i}) is zero in the reference but {peak_a[o, i, 0]:.3g} "
                             f"in the response under test")
    mask = np.broadcast_to(genuine, b.shape)
    return float(np.max(np.abs(a - b)[mask] / np.broadcast_to(peak, b.shape)[mask]))


def resolvent_condition(A, w_rad_s):
    """Condition number of ``j w I - A`` at each frequency (rad/s): what a state-space FRF's round-off is
    amplified by."""
    A = np.asarray(A)
    eye = np.eye(A.shape[0])
    return np.array([np.linalg.cond(1j * w * eye - A) for w in np.atleast_1d(w_rad_s)])


def ss_response_roundoff(A, w_rad_s):
    """Relative round-off of a state-space frequency response ``C (j w I - A)^-1 B + D`` per frequency.

    Solving with ``j w I - A`` by LU carries a relative error of about ``n eps kappa`` (Higham 2002,
    ch. 9: backward error ``n eps`` with a modest growth factor, times the condition number ``kappa`` of
    ``j w I - A``, :func:`resolvent_condition`); two evaluations of one system in different state coordinates
    can differ by that much of the response's size.  Tests allow ten times it (the growth factor, the
    multiplication by ``C`` and ``B``), far below any modelling error.
    """
    return 10.0 * np.asarray(A).shape[0] * np.finfo(float).eps * resolvent_condition(A, w_rad_s)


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


def softened_transverse():
    """The transverse layout with soft roll restrictors (a layout an optimiser once returned): its engine-bounce
    complex mode sits at 15.5 Hz, where Mount D's storage stiffness is negative."""
    import activemount as am

    s = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    engine, transmission, front, rear = s.mounts

    def rate(m, axis, k):
        els = list(m.elements)
        els[axis] = dataclasses.replace(els[axis], k=k)
        return dataclasses.replace(m, elements=tuple(els))

    engine = rate(engine, 1, 30e3)
    transmission = rate(transmission, 2, 300e3)
    front = dataclasses.replace(rate(front, 2, 22451.5), orientation_deg=[40.5653, 0.0, 0.0])
    rear = dataclasses.replace(rate(rear, 1, 20e3), orientation_deg=[45.0, 0.0, 0.0])
    return s.replace(mounts=(engine, transmission, front, rear))


# ----------------------------------------------------------------- discrete controllers
def discrete_response(sys, U, x0=None):
    """Outputs and states of ``x[k+1] = A x[k] + B y[k]``, ``u[k] = C x[k] + D y[k]`` by direct recursion (numpy).

    ``U`` holds the inputs ``y[k]`` as columns; returns ``(outputs, states)`` with one column per sample
    (``states[:, k]`` is ``x[k]``, from ``x0``, zero by default).
    """
    n, m, p = sys.nstates, sys.ninputs, sys.noutputs
    A, B = np.asarray(sys.A, float).reshape(n, n), np.asarray(sys.B, float).reshape(n, m)
    C, D = np.asarray(sys.C, float).reshape(p, n), np.asarray(sys.D, float).reshape(p, m)
    U = np.atleast_2d(np.asarray(U, float))
    X = np.zeros((n, U.shape[1]))
    Y = np.zeros((p, U.shape[1]))
    x = np.zeros(n) if x0 is None else np.asarray(x0, float)
    for k in range(U.shape[1]):
        X[:, k] = x
        Y[:, k] = C @ x + D @ U[:, k]
        x = A @ x + B @ U[:, k]
    return Y, X


def peak_rel_err(actual, reference):
    """Largest error over outputs, each relative to its reference's peak (rows are outputs)."""
    a, r = np.atleast_2d(actual), np.atleast_2d(reference)
    peak = np.max(np.abs(r), axis=1)
    return float(np.max(np.max(np.abs(a - r), axis=1) / peak))


@functools.cache
def discrete_controllers():
    """Discrete controllers to export, by id: the shipped single-DOF H-infinity design's controller sampled at
    10 kHz (zero-order hold: no feedthrough; Tustin: a feedthrough D), a 2 x 2 controller with named plant
    signals (4 states, 5 kHz, poles inside radius 0.97) and a static gain (no state)."""
    import control

    from activemount.io.design import run_design

    K = run_design(REPO / "designs" / "sdof_hinf.toml").controller
    out = {}
    for method in ("zoh", "tustin"):
        Kd = control.c2d(K, 1e-4, method)
        out[f"sdof-{method}"] = control.ss(Kd.A, Kd.B, Kd.C, Kd.D, 1e-4, inputs=["F_T"], outputs=["u"],
                                           name=f"sdof_{method}")
    rng = np.random.default_rng(24)
    Q = rng.normal(size=(4, 4))
    radius, angle = np.array([0.97, 0.9]), np.array([0.05, 0.3])
    blocks = np.zeros((4, 4))
    for i, (r, a) in enumerate(zip(radius, angle)):
        blocks[2 * i:2 * i + 2, 2 * i:2 * i + 2] = r * np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    A = Q @ blocks @ np.linalg.inv(Q)
    out["mimo"] = control.ss(A, rng.normal(size=(4, 2)), rng.normal(size=(2, 4)) * 1e-3,
                             rng.normal(size=(2, 2)) * 1e-4, 2e-4, inputs=["engine_Fr", "front_Fr"],
                             outputs=["engine_u", "front_u"], name="mimo")
    out["static"] = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[-2.5e-5]], 1e-3,
                               inputs=["F_T"], outputs=["u"], name="static")
    return out


def discrete_test_inputs(sys, n_samples=400, seed=7):
    """Test inputs of a discrete controller, by id: a unit step of 100 N on every input, a random sequence."""
    t = np.arange(n_samples)
    step = np.where(t >= 3, 100.0, 0.0) * np.ones((sys.ninputs, 1))
    rand = np.random.default_rng(seed).normal(scale=100.0, size=(sys.ninputs, n_samples))
    return {"step": step, "random": rand}
def first_order_high_pass(f_c_hz):
    """A piezoelectric load cell: the first-order high-pass ``s / (s + 2 pi f_c)`` from the true to the measured
    force, as a ``control.StateSpace`` with input and output ``signal``."""
    import control

    a = 2 * np.pi * float(f_c_hz)
    return control.ss([[-a]], [[1.0]], [[-a]], [[1.0]], inputs=["signal"], outputs=["signal"])


@functools.cache
def single_sensor_design_as_before(norm):
    """The single-sensor feedback design on the transmission load cell as it was shipped before the margin,
    sensor and implementation requirements: a DC-passing cell, a command weight flat below 40 Hz, no input
    disturbance, the continuous controller (``norm``: ``"h2"``, ``"hinf"`` or ``"lqg"``).

    The issue's findings (several millimetres of stroke from the static weight, road loads that saturate the
    actuator) are reproduced on it; the shipped designs are checked against the limits elsewhere.
    """
    import dataclasses
    import warnings

    from activemount.io.design import load_design, weight_from_spec

    d = load_design(REPO / "designs" / ("powertrain_lqg.toml" if norm == "lqg" else "powertrain_h2.toml"))
    weights = {k: v for k, v in d.weights.items() if not k.startswith("d:")}
    weights["u:engine_u"] = weight_from_spec({"gain": 1200.0 if norm == "lqg" else 500.0, "zeros_hz": [40.0, 40.0],
                                              "poles_hz": [400.0, 400.0]})
    signals = dict(d.signals, w=[s for s in d.signals["w"] if not s.startswith("d:")])
    d = dataclasses.replace(d, norm=norm, signals=signals, weights=weights, noise={"transmission_Fr": 1.0},
                            sensors={}, requirements=None, implementation=None, uncertainty=None)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return d.run()
