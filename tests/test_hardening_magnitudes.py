"""Issue 15, class 7: magnitudes are checked against stated plausible ranges; JSON never holds NaN or infinity.

Outside the possible range (``activemount.validation.PLAUSIBLE_RANGES``) a value is an error naming the
file, key, value, range and its reason; outside the usual range it is a warning naming the value (the
command line prints it as one ``activemount: warning:`` line and goes on).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import activemount as am
from activemount.errors import ImplausibleValueError, PlausibilityWarning
from activemount.mounts import MOUNT_D
from activemount.mounts.excitation import sinusoid, step_excitation
from activemount.results import dumps
from activemount.sweep import StaticLoad, Tolerances, Variable
from activemount.validation import PLAUSIBLE_RANGES, check_plausible

from helpers import GOOD, REPO, bad_input, run_cli

INERTIA = "[[5.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, 3.0]]"

#: System files with an impossible value: (id, edit of GOOD, message).
IMPOSSIBLE = [
    ("mass-1e-300", ("mass = 100.0", "mass = 1e-300"), r"'mass' = 1e-300 kg .*within \[0\.001, 1e\+06\] kg"),
    ("mass-1e300", ("mass = 100.0", "mass = 1e300"), r"'mass' = 1e\+300 kg"),
    ("inertia-1e300", (INERTIA, INERTIA.replace(".0,", "e300,").replace(".0]", "e300]")),
     r"principal moments of inertia' = .*e\+300 kg m\^2"),
    ("inertia-1e-300", (INERTIA, "[[5e-300, 0.0, 0.0], [0.0, 4e-300, 0.0], [0.0, 0.0, 3e-300]]"),
     r"(principal moments of inertia' = .*e-300|positive definite)"),
    ("rate-1e300", ("stiffness = [1e5, 1e5, 2e5]", "stiffness = [1e300, 1e5, 2e5]"),
     r"'mounts\[0\] \(a\)\.stiffness': VoigtElement: parameter 'k' = 1e\+300 N/m"),
    ("damping-1e300", ("damping = [100.0, 100.0, 200.0]", "damping = [1e300, 100.0, 200.0]"),
     r"'mounts\[0\] \(a\)\.stiffness': VoigtElement: parameter 'c' = 1e\+300 N s/m"),
    ("position-1e200", ("position = [0.3, 0.2, -0.1]", "position = [1e200, 0.2, -0.1]"),
     r"'position' = 1e\+200 m .*within \[-10000, 10000\] m"),
    ("cg-1000-km", ("mass = 100.0", "mass = 100.0\ncg = [1e6, 0.0, 0.0]"), r"'cg' = 1e\+06 m"),
    ("mount-200-m-away", ("position = [0.3, 0.2, -0.1]", "position = [200.0, 0.2, -0.1]"),
     r"'\|a\.position - cg\|' = 200(\.\d+)? m violates the rule: must lie at most 100 m"),
    ("angle-1e9-deg", ("position = [0.3, 0.2, -0.1]", "position = [0.3, 0.2, -0.1]\norientation_deg = [1e9, 0, 0]"),
     r"'orientation_deg' = 1e\+09 deg"),
    ("hydraulic-area-1000-m2", ('preset = "mount_D"', 'preset = "mount_D"\nA_r = 1e3'),
     r"'b\.r \|K\(f\)\| at \[0\.0, 1\.0, 10\.0, 100\.0, 1000\.0\] Hz' = .* N/m violates"),
]
#: Possible but unusual: (id, edit, warning).
UNUSUAL = [
    ("mass-20-t", ("mass = 100.0", "mass = 2e4"), r"'mass' = 20000 kg is unusual \(usual range 1 to 10000 kg"),
    ("rate-5e9", ("stiffness = [1e5, 1e5, 2e5]", "stiffness = [5e9, 1e5, 2e5]"),
     r"'mounts\[0\] \(a\)\.stiffness': VoigtElement: parameter 'k' = 5e\+09 N/m is unusual"),
    ("mount-20-m-away", ("position = [0.3, 0.2, -0.1]", "position = [20.0, 0.2, -0.1]"),
     r"'\|a\.position - cg\|' = 20\.\d+ m is unusual"),
]


@pytest.mark.parametrize("command", [["modes", "--json"], ["frf", "--output", "x", "--json"]], ids=["modes", "frf"])
@pytest.mark.parametrize("case, edit, match", IMPOSSIBLE, ids=[c[0] for c in IMPOSSIBLE])
def test_impossible_values_in_a_system_file(tmp_path, monkeypatch, capsys, case, edit, match, command):
    monkeypatch.chdir(tmp_path)
    assert edit[0] in GOOD
    (tmp_path / "s.toml").write_text(GOOD.replace(*edit, 1))
    bad_input(capsys, tmp_path, command[0], "s.toml", *command[1:], match=r"s\.toml: key .*" + match)


def _strict_json(text):
    def refuse(name):
        raise AssertionError(f"non-finite number {name} in JSON")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("case, edit, match", UNUSUAL, ids=[c[0] for c in UNUSUAL])
def test_unusual_values_warn_in_one_line_and_go_on(tmp_path, monkeypatch, capsys, case, edit, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(GOOD.replace(*edit, 1))
    rc, out, err = run_cli(capsys, "modes", "s.toml", "--json")
    assert rc == 0, err
    # every warning is one line; the plausibility warning names the file and the key (a layout this odd may
    # also draw other warnings, e.g. a near-tie in the mode assignment, each on its own line)
    lines = err.splitlines()
    assert lines and all(ln.startswith("activemount: warning: ") for ln in lines), err
    plaus = [ln for ln in lines if ln.startswith("activemount: warning: s.toml: key ")]
    assert len(plaus) == 1 and __import__("re").search(match, plaus[0]), err
    data = _strict_json(out)
    assert all(np.isfinite(m["natural_frequency_hz"]) for m in data["modes"])


@pytest.mark.parametrize("argv, match", [
    (["simulate", "--sine", "1e6", "10", "--model", "linear"], r"--sine AMPLITUDE_MM \(in m\)\|' = 1000 m"),
    (["simulate", "--step", "0", "1e5"], r"--step TO_MM \(in m\)\|' = 100 m"),
    (["simulate", "--step", "-150", "0"], r"--step FROM_MM \(in m\)\|' = 0\.15 m"),
    (["simulate", "--sine", "1", "10", "--mean-mm", "1e6"], r"--mean-mm \(in m\)\|' = 1000 m"),
    (["stiffness", "--f-max-hz", "1e300", "--json"], r"'--f-max-hz' = 1e\+300 Hz"),
    (["frf", str(REPO / "systems" / "transverse_4mount.toml"), "--output", "x", "--f-max-hz", "1e300"],
     r"'--f-max-hz' = 1e\+300 Hz"),
    (["study", "--torque-nm", "1e300", "--out", "o"], r"'--torque-nm' = 1e\+300 N m"),
    (["study", "--band-hz", "5", "1e300", "--out", "o"], r"'--band-hz' = 1e\+300 Hz"),
], ids=["sine-1-km", "step-100-m", "step-from-150-mm", "mean-1-km", "stiffness-f-max", "frf-f-max", "torque",
        "band"])
def test_impossible_command_line_values(tmp_path, monkeypatch, capsys, argv, match):
    monkeypatch.chdir(tmp_path)
    bad_input(capsys, tmp_path, *argv, match=match + r" violates the rule: must lie")


def test_every_json_output_is_strict(tmp_path, monkeypatch, capsys):
    # Python's json writes NaN and -Infinity, which are not JSON; every command writes through results.dumps.
    monkeypatch.chdir(tmp_path)
    for argv in (["modes", str(REPO / "systems" / "transverse_4mount.toml"), "--json"],
                 ["frf", str(REPO / "systems" / "transverse_4mount.toml"), "--output", "x", "--json"],
                 ["stiffness", "--json"], ["fit", str(REPO / "data" / "mount_D_like_stiffness.csv"), "--json"],
                 ["design", str(REPO / "designs" / "sdof_hinf.toml"), "--json"]):
        rc, out, err = run_cli(capsys, *argv)
        assert rc == 0, err
        _strict_json(out)
    assert dumps({"a": float("nan"), "b": [float("-inf"), 1.0]}) == '{"a": null, "b": [null, 1.0]}'


def _unusual_too(fn, *args, **kwargs):
    """``fn`` on values that are also unusual one by one (their warnings expected)."""
    with pytest.warns(PlausibilityWarning):
        return fn(*args, **kwargs)


@pytest.mark.parametrize("call, match", [
    (lambda: am.Powertrain(mass=1e-300, inertia=np.eye(3)), r"Powertrain: parameter 'mass' = 1e-300 kg"),
    (lambda: am.Powertrain(mass=100.0, inertia=np.eye(3) * 1e300), r"principal moments of inertia"),
    (lambda: am.Powertrain(mass=100.0, inertia=np.eye(3), cg=[0, 0, 1e5]), r"'cg' = 100000 m"),
    (lambda: am.Mount.voigt("a", [1e200, 0, 0], [1e5] * 3), r"Mount 'a': parameter 'position' = 1e\+200 m"),
    (lambda: am.Base(mass=1e-300, stiffness=[1e6] * 3), r"Base: parameter 'mass' = 1e-300 kg"),
    (lambda: am.Base(mass=10.0, stiffness=[1e300] * 3), r"Base: parameter 'stiffness' = 1e\+300 N/m"),
    (lambda: MOUNT_D.dynamic_stiffness(1e300), r"'f_hz' = 1e\+300 Hz"),
    (lambda: step_excitation(0, 1e5, 0.01), r"StepExcitation: parameter '\|x_to\|' = 100 m"),
    (lambda: sinusoid(1e6, 10), r"SinusoidExcitation: parameter 'amplitude' = 1000 m"),
    (lambda: _unusual_too(sinusoid, 60, 10, mean_mm=60), r"'mean\| \+ \|amplitude' = 0\.12 m"),
    (lambda: StaticLoad(torque_nm=1e9), r"StaticLoad: parameter '\|torque_nm\|' = 1e\+09 N m"),
    (lambda: StaticLoad(gravity=(0, 0, -1e6)), r"'\|gravity\|' = 1e\+06 m/s\^2"),
    (lambda: Variable("front", "stiffness.r", 1e3, 1e300), r"Variable front\.stiffness\.r: .*1e\+300 N/m"),
    (lambda: Variable("front", "position.x", 0.0, 1e9), r"Variable front\.position\.x: .*1e\+09 m"),
    (lambda: Tolerances(position_m=5.0), r"Tolerances: parameter 'position_m' = 5 m"),
    (lambda: Tolerances(stiffness=50.0, distribution="normal"), r"Tolerances: parameter 'stiffness' = 50"),
    (lambda: am.StiffnessData([1.0, 2.0], [1e6, 1e6], [2e5, 2e5]), r"'amplitude_mm / 1000' = 1000 m"),
], ids=["mass", "inertia", "cg", "position", "base-mass", "base-stiffness", "frequency", "step", "sine", "peak",
        "torque", "gravity", "variable-rate", "variable-position", "tolerance-position", "tolerance-rate",
        "stiffness-data-amplitude"])
def test_impossible_values_in_the_python_api(call, match):
    with pytest.raises((ImplausibleValueError, am.errors.ParameterError), match=match):
        call()


def test_unusual_api_value_warns_naming_it():
    with pytest.warns(PlausibilityWarning, match=r"Powertrain: parameter 'mass' = 20000 kg is unusual"):
        am.Powertrain(mass=2e4, inertia=np.eye(3) * 100)


def test_every_range_states_its_reason_and_is_ordered():
    for name, r in PLAUSIBLE_RANGES.items():
        assert len(r.reason) > 40, name
        bounds = [b for b in (r.lower, r.warn_lower, r.warn_upper, r.upper) if b is not None]
        assert bounds == sorted(bounds), name
    # the shipped systems lie inside the usual ranges: loading them warns about nothing
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", PlausibilityWarning)
        for p in sorted((REPO / "systems").glob("*.toml")):
            am.load_system(p)
    assert check_plausible("x", 0.02, "displacement") == 0.02
