import json
import re
from pathlib import Path

import numpy as np
import pytest

from activemount import read_stiffness_data
from activemount.mounts import estimate_quasilinear

from helpers import assert_one_line_error, run_cli

DATA_FILE = Path(__file__).resolve().parents[1] / "data" / "mount_D_like_stiffness.csv"
A_R = 3.31e-3  # piston area given to the fit (m^2), a parameter
#: The command runs the same fit as the library call; the JSON carries each float as repr (exact).  Only
#: round-off may differ (summation order), and R_i = b_i / A_r^2 adds three roundings: 1e-12 is 4.5e3 eps.
SAME_FIT = 1e-12


def test_text_report(capsys):
    rc, out, err = run_cli(capsys, "fit", str(DATA_FILE))
    assert rc == 0 and err == ""
    assert "max |K| err %" in out and "poorly identified: k_2" in out
    assert "not identifiable from K(f, X) without the piston area" in out


def test_json_png_and_area(tmp_path, capsys):
    png = tmp_path / "fit.png"
    rc, out, _ = run_cli(capsys, "fit", str(DATA_FILE), "--A-r", "3.31e-3", "--json", "--png", str(png))
    assert rc == 0 and png.stat().st_size > 10_000
    d = json.loads(out)
    ref = estimate_quasilinear(read_stiffness_data(DATA_FILE), A_r=A_R)
    np.testing.assert_allclose(d["parameters"]["b_i"], ref.parameters["b_i"], rtol=SAME_FIT)
    np.testing.assert_allclose(d["fluid_parameters"]["R_i"], ref.parameters["b_i"] / A_R**2, rtol=SAME_FIT)
    assert d["regime"] == "low" and d["decoupler"] == "fixed" and d["poorly_identified"]["k_2"] == [True] * 3
    assert [q["amplitude_mm"] for q in d["quality"]] == [0.1, 0.5, 1.0]


def test_high_regime_needs_data_in_its_band(tmp_path, capsys):
    # the example data stop at 50 Hz: one point per amplitude in the 50-300 Hz band
    rc, out, err = run_cli(capsys, "fit", str(DATA_FILE), "--regime", "high")
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert re.search(r"amplitude 0.1 mm has 1 points in the 'high' band 50-300 Hz", err), err


@pytest.mark.parametrize("edit, match", [
    (lambda t: t.replace("loss_angle_deg", "loss_deg"), r"line 3, column 'loss_deg': unknown column"),
    (lambda t: t.replace("\n1,0.1,", "\n1,abc,", 1), r"line 4, column 'amplitude_mm': 'abc' is not a decimal number"),
    (lambda t: t.replace("\n1,0.1,", "\n-1,0.1,", 1), r"line 4, column 'frequency_hz': -1 .*non-negative"),
    (lambda t: t.replace("\n1,0.1,", "\n1,-0.1,", 1), r"line 4, column 'amplitude_mm': -0.1 .*positive"),
    (lambda t: t.replace("\n1.830508475,0.1,", "\n1,0.1,", 1),
     r"line 5, column 'frequency_hz': frequency 1 Hz .*repeats line 4"),
    (lambda t: "\n".join(t.splitlines()[:8]) + "\n",
     r"line 8, column 'amplitude_mm': amplitude 0.1 mm has 5 frequencies"),
], ids=["missing-column", "non-numeric", "negative-frequency", "negative-amplitude", "duplicate", "too-few"])
def test_bad_files_one_line_exit_2(tmp_path, capsys, edit, match):
    p = tmp_path / "bad.csv"
    p.write_text(edit(DATA_FILE.read_text()))
    rc, out, err = run_cli(capsys, "fit", str(p))
    assert rc == 2 and out == "" and err.count("\n") == 1, err
    assert err.startswith("activemount: error: ") and "bad.csv" in err and re.search(match, err), err


@pytest.mark.parametrize("argv, match", [
    (["fit", "/nonexistent.csv"], r"/nonexistent.csv: no such file"),
    (["fit", str(DATA_FILE), "--A-r", "-1"], r"'--A-r' = -1 violates the rule: must be positive"),
    (["fit", str(DATA_FILE), "--regime", "mid"], r"--regime: invalid choice: 'mid'"),
    (["fit"], r"required: DATA.csv"),
], ids=["missing-file", "negative-area", "bad-regime", "no-file"])
def test_bad_arguments_one_line_exit_2(capsys, argv, match):
    rc, _out, err = run_cli(capsys, *argv)
    assert rc == 2 and err.count("\n") == 1 and err.startswith("activemount"), err
    assert re.search(match, err), err


def test_rational_option_fits_one_amplitude(capsys):
    import json as _json

    from helpers import REPO

    rc, out, _ = run_cli(capsys, "fit", str(REPO / "data" / "mount_D_like_stiffness.csv"), "--rational", "0.5",
                         "--json")
    assert rc == 0
    d = _json.loads(out)
    assert d["passivity"]["passive"] is True and d["order"] >= 1 and d["rms_error"] < 0.03
    rc, _, err = run_cli(capsys, "fit", str(REPO / "data" / "mount_D_like_stiffness.csv"), "--rational", "0.7")
    assert rc == 2 and "no points at amplitude 0.7 mm" in err and err.count("\n") == 1


def _with_stiffness(text, value=None, scale=None, line=5):
    """The data file with the stiffness of one line (1-based, as an editor counts) replaced, or every one scaled."""
    lines = text.splitlines()
    for i, ln in enumerate(lines):
        if ln[:1].isdigit() and (scale is not None or i + 1 == line):
            cells = ln.split(",")
            cells[2] = repr(float(cells[2]) * scale) if scale is not None else value
            lines[i] = ",".join(cells)
    return "\n".join(lines) + "\n"


STIFFNESS_RULE = r"violates the rule: must lie within \[0\.001, 1e\+09\] N/mm \(measured dynamic stiffness"


@pytest.mark.parametrize("edit, match", [
    # 1e-300 N/mm made the fit's relative weights 1/|K| overflow: "array must not contain infs or NaNs"
    (lambda t: _with_stiffness(t, "1e-300"), r"line 5, column 'stiffness_n_per_mm': 1e-300 " + STIFFNESS_RULE),
    (lambda t: _with_stiffness(t, scale=1e-300),
     r"line 4, column 'stiffness_n_per_mm': 3\.27242e-298 " + STIFFNESS_RULE),
    (lambda t: _with_stiffness(t, "5e-324"), r"line 5, column 'stiffness_n_per_mm': 4\.94066e-324 " + STIFFNESS_RULE),
    (lambda t: _with_stiffness(t, "2.5e-308"), r"line 5, column 'stiffness_n_per_mm': 2\.5e-308 " + STIFFNESS_RULE),
    (lambda t: _with_stiffness(t, "1e-30"), r"line 5, column 'stiffness_n_per_mm': 1e-30 " + STIFFNESS_RULE),
    (lambda t: _with_stiffness(t, "1e300"), r"line 5, column 'stiffness_n_per_mm': 1e\+300 " + STIFFNESS_RULE),
    (lambda t: _with_stiffness(t, scale=1e300),
     r"line 4, column 'stiffness_n_per_mm': 3\.27242e\+302 " + STIFFNESS_RULE),
    (lambda t: _with_stiffness(t, "0"), r"line 5, column 'stiffness_n_per_mm': 0 violates the rule: must be positive"),
    (lambda t: _with_stiffness(t, "-300"), r"line 5, column 'stiffness_n_per_mm': -300 violates .*must be positive"),
    (lambda t: _with_stiffness(t, "1e999"), r"line 5, column 'stiffness_n_per_mm': '1e999' is not a finite number"),
    (lambda t: t.replace("\n1.830508475,0.1,", "\n1e300,0.1,", 1),
     r"line 5, column 'frequency_hz': 1e\+300 violates the rule: must be at most 1e\+09 Hz"),
    (lambda t: t.replace("\n1.830508475,0.1,", "\n1.830508475,1e300,", 1),
     r"line 5, column 'amplitude_mm': 1e\+300 violates the rule: must be at most 100 mm"),
], ids=["one-1e-300", "all-times-1e-300", "subnormal", "smallest-normal", "1e-30", "1e300", "all-times-1e300",
        "zero", "negative", "overflow", "frequency-1e300", "amplitude-1e300"])
@pytest.mark.parametrize("mode", [[], ["--rational", "0.1"]], ids=["quasi-linear", "rational"])
def test_implausible_stiffness_is_one_line_naming_file_line_column_and_rule(tmp_path, capsys, edit, match, mode):
    p = tmp_path / "scaled.csv"
    p.write_text(edit(DATA_FILE.read_text()))
    rc, out, err = run_cli(capsys, "fit", str(p), *mode)
    line = assert_one_line_error(rc, out, err, match)
    assert str(p) in line and out == ""


def test_soft_but_plausible_stiffness_is_fitted_like_the_original_scaled(tmp_path, capsys):
    # A soft mount (the data times 1e-4: 0.03 N/mm, 30 N/m, inside the range) is fitted, not refused, and the
    # fit is the original's with every analogous parameter (rates, dampings, the track's mass) scaled alike:
    # the residuals are relative to |K| and the starting point scales with |K|, so the optimiser takes the same
    # steps and only round-off differs: the scaling by 1e-4 (not a power of two) changes each datum by up to
    # eps, which the solution carries times the least-squares conditioning (largest for k_2, poorly
    # identified); 1e-12 (4.5e3 eps) allows a conditioning of 1e3.  A parameter not scaled with |K| is 1e4 off.
    p = tmp_path / "soft.csv"
    p.write_text(_with_stiffness(DATA_FILE.read_text(), scale=1e-4))
    rc, out, err = run_cli(capsys, "fit", str(p), "--json")
    assert rc == 0 and err == "", err
    soft = json.loads(out)["parameters"]
    ref = estimate_quasilinear(read_stiffness_data(DATA_FILE)).parameters
    for name in ("k_r", "b_r", "k_1", "k_2", "m_i", "b_i"):  # the 1e-4 of the data; rtol as said above
        np.testing.assert_allclose(soft[name], 1e-4 * np.asarray(ref[name]), rtol=1e-12, err_msg=name)
