"""Issue 15, class 2: free bodies and mechanisms are refused (naming the free directions), never reported.

A layout whose static stiffness is singular lets the powertrain move without deflecting a mount.  Every
analysis refuses it with one clear error; a sweep counts such designs as invalid instead of averaging NaN.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import scipy.stats

from activemount.errors import FreeBodyError
from activemount.io.specs import load_sweep_spec
from activemount.sweep import Constraint, Quantity, Tolerances, monte_carlo
from activemount.system import Mount, MountingSystem, Powertrain
from activemount.system.support import describe_free_directions, free_direction_count, free_directions

from helpers import REPO, bad_input, system_text

K3, C3 = (1e5, 1e5, 2e5), (100.0, 100.0, 200.0)
ZERO = (0.0, 0.0, 0.0)

#: Layouts that do not hold the powertrain: (id, mounts, number of free directions, words in the message).
MECHANISMS = [
    ("all-rates-zero", [("a", (0.3, 0.2, -0.1), ZERO, ZERO), ("b", (-0.3, -0.2, -0.1), ZERO, ZERO)], 6,
     "a free body"),
    ("one-tri-axial-mount", [("a", (0.3, 0.2, -0.1), K3, C3)], 3, "free rotation about"),
    ("all-mounts-at-one-point", [(n, (0.3, 0.2, -0.1), K3, C3) for n in "abc"], 3, "free rotation about"),
    ("collinear-mounts", [("a", (0.3, 0.0, 0.0), K3, C3), ("b", (-0.3, 0.0, 0.0), K3, C3),
                          ("c", (0.0, 0.0, 0.0), K3, C3)], 1, r"free rotation about \[1.000, 0.000, 0.000\]"),
    ("two-mounts", [("a", (0.3, 0.2, -0.1), K3, C3), ("b", (-0.3, -0.2, -0.1), K3, C3)], 1, "free rotation"),
    ("vertical-rates-only", [(n, p, (0.0, 0.0, 2e5), C3) for n, p in
                             (("a", (0.3, 0.2, 0.0)), ("b", (0.3, -0.2, 0.0)), ("c", (-0.3, 0.0, 0.0)))], 3,
     r"free translation along \[1.000, 0.000, 0.000\]"),
]
COMMANDS = [("modes", []), ("modes-undamped", ["--undamped"]), ("modes-json", ["--json"]),
            ("frf", ["--output", "x", "rx"]), ("frf-direct", ["--output", "x", "--method", "direct"])]


def _system(mounts, cg=(0.0, 0.0, 0.0)):
    pt = Powertrain(mass=100.0, inertia=np.diag([5.0, 4.0, 3.0]), cg=cg)
    return MountingSystem(pt, [Mount.voigt(n, p, k, c) for n, p, k, c in mounts], name="m")


@pytest.mark.parametrize("command, extra", COMMANDS, ids=[c[0] for c in COMMANDS])
@pytest.mark.parametrize("case, mounts, n_free, words", MECHANISMS, ids=[m[0] for m in MECHANISMS])
def test_command_refuses_a_mechanism(tmp_path, monkeypatch, capsys, case, mounts, n_free, words, command, extra):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(system_text(mounts))
    cmd = command.split("-")[0]
    line = bad_input(capsys, tmp_path, cmd, "s.toml", *extra,
                     match=rf"s\.toml: system 't': .*{n_free} of 6 directions free: .*{words}")
    assert "0 Hz modes" in line and "nan" not in line.lower()


@pytest.mark.parametrize("case, mounts, n_free, words", MECHANISMS, ids=[m[0] for m in MECHANISMS])
def test_study_refuses_a_mechanism_and_leaves_no_folder(tmp_path, monkeypatch, capsys, case, mounts, n_free, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(system_text(mounts))
    bad_input(capsys, tmp_path, "study", "s.toml", "--out", "o", "--quiet", match=rf"{n_free} of 6 directions free")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("case, mounts, n_free, words", MECHANISMS, ids=[m[0] for m in MECHANISMS])
def test_every_analysis_refuses_a_mechanism(case, mounts, n_free, words):
    s = _system(mounts)
    f = np.geomspace(1, 100, 20)
    for call in (lambda: s.modes("real"), lambda: s.modes("complex"), s.static_deflection,
                 lambda: s.frf(f, outputs=["x"]), lambda: s.decoupling(f), lambda: s.transmissibility(f)):
        with pytest.raises(FreeBodyError, match=rf"{n_free} of 6 directions free: .*{words}"):
            call()


def test_a_held_layout_passes():
    s = _system([("a", (0.3, 0.2, -0.1), K3, C3), ("b", (-0.3, -0.2, -0.1), K3, C3), ("c", (0.3, -0.2, -0.1), K3, C3)])
    assert free_directions(s).shape == (6, 0)
    assert s.modes("real").natural_frequency_hz.min() > 1.0


#: Axes and points are printed to 3 decimals: each component within 5e-4, a vector within sqrt(3) x 5e-4 = 8.7e-4;
#: the printed direction's error on a lever of <= 0.5 m adds 4.4e-4 to a distance.
PRINTED_TOL = 2e-3


def _distance_to_axis(point, axis, through):
    d = np.asarray(point) - np.asarray(through)
    return float(np.linalg.norm(d - (d @ axis) * axis))


def test_rotations_of_a_single_mount_are_about_axes_through_it():
    # A tri-axial mount holds its point: the powertrain can only rotate about axes through that point.
    mount, cg = np.array([0.3, 0.2, -0.1]), np.array([0.05, -0.02, 0.01])
    s = _system([("a", mount, K3, C3)], cg=cg)
    words = describe_free_directions(free_directions(s), cg)
    assert len(words) == 3
    for w in words:
        m = re.match(r"free rotation about \[(.*)\] through \[(.*)\] m$", w)
        assert m, w
        axis, through = (np.array([float(v) for v in g.split(",")]) for g in m.groups())
        assert _distance_to_axis(mount, axis / np.linalg.norm(axis), through) < PRINTED_TOL


def test_collinear_mounts_leave_the_rotation_about_their_line():
    a, b = np.array([0.4, 0.1, -0.2]), np.array([-0.2, -0.3, 0.1])
    s = _system([("a", a, K3, C3), ("b", b, K3, C3), ("c", 0.5 * (a + b), K3, C3)])
    (word,) = describe_free_directions(free_directions(s))
    axis = np.array([float(v) for v in re.search(r"about \[(.*?)\]", word).group(1).split(",")])
    line = (a - b) / np.linalg.norm(a - b)
    assert abs(abs(axis @ line) - 1) < PRINTED_TOL
    through = np.array([float(v) for v in re.search(r"through \[(.*?)\]", word).group(1).split(",")])
    assert _distance_to_axis(a, line, through) < PRINTED_TOL


def test_relative_tolerance_ignores_units_and_scale():
    # The same geometry scaled in stiffness by 1e-3 or 1e3 has the same free directions (relative test).
    for scale in (1e-3, 1.0, 1e3):
        mounts = [(n, p, tuple(scale * k for k in K3), C3) for n, p, _, _ in MECHANISMS[3][1]]
        M, K, _ = _system(mounts).matrices()
        assert int(free_direction_count(M, K)) == 1


def test_monte_carlo_of_a_free_body_is_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(system_text(MECHANISMS[1][1]))
    spec = (REPO / "designs" / "robustness_sweep.toml").read_text()
    spec = spec.replace('system = "../systems/transverse_4mount.toml"', 'system = "s.toml"')
    (tmp_path / "sw.toml").write_text(spec)
    bad_input(capsys, tmp_path, "sweep", "sw.toml", "--samples", "100", "--no-progress",
              match=r"s\.toml: system 't': the nominal layout .*3 of 6 directions free")


def _carrier_system():
    """Only mount "carrier" has a vertical rate: with it at zero, the vertical translation is free."""
    pt = Powertrain(mass=80.0, inertia=np.diag([5.0, 6.0, 7.0]))
    mounts = [Mount.voigt("carrier", [0.0, 0.0, -0.15], [40e3, 40e3, 1.6e5], [50, 50, 300])]
    mounts += [Mount.voigt(f"h{i}", [sx * 0.3, sy * 0.2, 0.12], [60e3, 60e3, 0.0], [50, 50, 0])
               for i, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])]
    return MountingSystem(pt, mounts, name="carrier")


def test_sweep_counts_invalid_designs_instead_of_averaging_nan():
    # A normal tolerance of sigma on the carrier's vertical rate clips k_r to 0 (a free vertical translation)
    # with probability Phi(-1 / sigma): those designs are counted, left out of the statistics, and fail.
    sigma, n = 0.8, 4000
    tol = np.zeros((5, 3))
    tol[0, 2] = sigma
    req = [Constraint(Quantity("frequency", "z"), lower=0.0)]
    res = monte_carlo(_carrier_system(), n, Tolerances(stiffness=tol, distribution="normal"), req, seed=5,
                      chunk_size=1500)
    p = scipy.stats.norm.cdf(-1.0 / sigma)
    assert abs(res.n_invalid / n - p) < 4 * np.sqrt(p * (1 - p) / n)
    assert res.invalid_reasons == {"free body or mechanism (singular static stiffness)": res.n_invalid}
    assert np.all(np.isfinite(res.mean)) and np.all(np.isfinite(res.std))
    assert np.all(np.isfinite(res.min)) and np.all(np.isfinite(res.max))
    assert res.min[res.keys.index("frequency[z]")] > 0
    # every valid design meets "f_z >= 0"; an invalid one meets nothing
    assert res.probability[0] == pytest.approx(res.n_valid / n, abs=0)
    d = res.to_dict()
    assert d["n_invalid"] == res.n_invalid and d["n_valid"] == n - res.n_invalid
    assert f"{res.n_invalid} invalid (" in res.summary()
    assert "NaN" not in res.to_json() and "Infinity" not in res.to_json()


def test_sweep_where_no_design_is_valid_is_an_error():
    tol = np.zeros((5, 3))
    tol[0, 2] = 0.99
    s = _carrier_system()
    s = s.replace(mounts=(Mount.voigt("carrier", [0.0, 0.0, -0.15], [40e3, 40e3, 0.0], [50, 50, 300]),
                          *s.mounts[1:]))
    with pytest.raises(FreeBodyError, match="free translation along"):
        monte_carlo(s, 100, Tolerances(stiffness=tol))


def test_shipped_sweep_reports_no_invalid_design():
    spec = load_sweep_spec(REPO / "designs" / "robustness_sweep.toml")
    res = spec.run(samples=2000)
    assert res.n_invalid == 0 and res.invalid_reasons == {}
