"""Excitations: non-ideal steps, sinusoids, CSV profiles and the shipped synthetic profile."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from activemount.errors import DataFileError, OutOfRangeError, ParameterError
from activemount.io import read_profile, realistic_profile
from activemount.mounts import (
    MOUNT_D,
    simulate,
    sinusoid,
    step_excitation,
)
from activemount.reproductions import TABLE1_STEPS


def central_difference(exc, t, h=1e-7):
    return (exc.x(t + h) - exc.x(t - h)) / (2 * h)


@pytest.mark.parametrize("exc", [step_excitation(-1.0, 2.5, 0.02), sinusoid(0.3, 17.0, mean_mm=1.0, phase_rad=0.4)],
                         ids=["step", "sinusoid"])
def test_rate_is_derivative_of_displacement(exc):
    t = np.linspace(0.002, 0.2, 97)
    # Central difference, h = 1e-7 s: truncation (h omega)^2 / 6 ~ 2e-11, round-off eps |x| / h ~ 1e-11 m/s.
    np.testing.assert_allclose(exc.x_dot(t), central_difference(exc, t), rtol=1e-5, atol=1e-7)


def test_step_end_values_and_continuity():
    e = step_excitation(0.0, 3.7, 0.01, t_start_s=0.02)
    # Values, not tolerances: approx's default rel 1e-6 covers the raised cosine's round-off at its ends and middle.
    assert e.x(0.0) == 0.0 and e.x(0.03) == pytest.approx(3.7e-3) and e.x(1.0) == pytest.approx(3.7e-3)
    assert e.x(0.025) == pytest.approx(1.85e-3)
    assert e.x_dot(0.02) == 0.0 and abs(e.x_dot(0.03)) < 1e-12  # rate continuous (zero at both ends)
    assert e.x_dot(0.025) == pytest.approx(3.7e-3 * np.pi / (2 * 0.01))


def test_table1_cases_in_package_sign():
    # the review's sign: negative mean displacement under load; package: positive compresses
    up, _, down, _ = TABLE1_STEPS
    assert up.label == "step-up -3.7 -> 0 mm" and not up.loading
    assert up.excitation().x0 == pytest.approx(3.7e-3) and up.excitation().x(1.0) == 0.0
    assert down.loading and down.excitation().x(1.0) == pytest.approx(3.7e-3)
    assert [c.C1e_overshoot for c in TABLE1_STEPS] == [7.63e-11, 5.28e-11, 1.09e-11, 1.26e-11]  # [Review] Table 1(a)
    assert [c.C1e_decay for c in TABLE1_STEPS] == [2.99e-11, 2.45e-11, 2.39e-11, 2.17e-11]


def test_profile_interpolates_samples_with_continuous_rate(tmp_path):
    t = np.linspace(0, 1, 201)
    x = 1.5 + 0.4 * np.sin(2 * np.pi * 3 * t)
    p = tmp_path / "p.csv"
    p.write_text("# comment\ntime_s,displacement_mm\n" + "".join(f"{a},{b}\n" for a, b in zip(t, x)))
    e = read_profile(p)
    # At its own samples the spline returns them, to round-off of the mm -> m conversion.
    np.testing.assert_allclose(e.x(t), x * 1e-3, rtol=1e-12)
    tt = np.linspace(0.1, 0.9, 33)
    # Cubic-spline rate, h = 5 ms: error ~ (omega h)^3 / 24 = 3.5e-5 of the 7.5e-3 m/s amplitude, inside atol and rtol.
    np.testing.assert_allclose(e.x_dot(tt), 0.4e-3 * 6 * np.pi * np.cos(6 * np.pi * tt), rtol=2e-3, atol=2e-6)
    with pytest.raises(OutOfRangeError, match=r"t_end_s = 2 s lies beyond the profile's last sample \(1 s\)"):
        simulate(MOUNT_D, e, 2.0)


@pytest.mark.parametrize("body, match", [
    ("time_s,displacement_mm\n0,0\n0.1,1\n0.05,2\n0.2,3\n0.3,3\n", r"line 4, column 'time_s': 0.05 is not greater"),
    ("time_s,displacement_mm\n0,0\n0.1,0\n0.1,1\n0.2,1\n0.3,1\n",
     r"line 4, column 'time_s': .*time must increase strictly"),
    ("time_s,displacement_mm\n0,0\n0.1,nan\n0.2,1\n0.3,1\n",
     r"line 3, column 'displacement_mm': 'nan' is not a finite number"),
    ("time_s,displacement_mm\n0,0\n0.1,abc\n0.2,1\n0.3,1\n",
     r"line 3, column 'displacement_mm': 'abc' is not a decimal number"),
    ("time_s,x\n0,0\n0.1,1\n", r"line 1, column 'displacement_mm': missing column"),
    ("time_s,displacement_mm\n0,0\n0.1,1\n",
     r"2 data row\(s\) after the header on line 1; a profile file needs at least 4"),
    ("", r"empty file"),
], ids=["decreasing", "repeated", "nan", "text", "column", "short", "empty"])
def test_bad_profile_files(tmp_path, body, match):
    p = tmp_path / "bad.csv"
    p.write_text(body)
    with pytest.raises(DataFileError, match=match):
        read_profile(p)


def test_missing_profile_file(tmp_path):
    with pytest.raises(DataFileError, match=r"nope.csv: no such file"):
        read_profile(tmp_path / "nope.csv")


@pytest.mark.parametrize("make, match", [
    (lambda: step_excitation(0, 1, 0.0), r"'rise_time_s' = 0 violates the rule: must be positive"),
    (lambda: step_excitation(0, float("nan"), 0.01), r"'to_mm' = nan .*finite"),
    (lambda: sinusoid(0.1, 0.0), r"'f_hz' = 0 .*positive"),
    (lambda: sinusoid(-0.1, 10.0), r"'amplitude_mm' = -0.1 .*non-negative"),
], ids=["rise-zero", "nan", "f-zero", "amplitude"])
def test_bad_excitation_parameters(make, match):
    with pytest.raises(ParameterError, match=match):
        make()


def test_shipped_profile_is_the_documented_synthetic_one():
    e = realistic_profile()
    assert e.t_last == pytest.approx(10.0)
    path = Path(__file__).resolve().parents[1] / "data"
    assert "SYNTHETIC" in (path / "realistic_profile.csv").read_text()[:200]
    spec = importlib.util.spec_from_file_location("make_profile", path / "scripts" / "make_realistic_profile.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    t, x = mod.profile()  # fixed random seed: regenerating gives the shipped file (to its 1e-6 mm rounding)
    np.testing.assert_allclose(e.x(t), x * 1e-3, atol=1e-9)
    # mean load between the review's load levels 1.32 and 3.7 mm (package sign; [Review] section 3)
    assert 1.0e-3 < np.min(e.displacement) and np.max(e.displacement) < 4.5e-3
