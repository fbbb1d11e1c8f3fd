import json
import re
from pathlib import Path

import numpy as np
import pytest

from activemount import read_stiffness_data
from activemount.mounts import estimate_quasilinear

from helpers import run_cli

DATA_FILE = Path(__file__).resolve().parents[1] / "data" / "mount_D_like_stiffness.csv"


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
    ref = estimate_quasilinear(read_stiffness_data(DATA_FILE), A_r=3.31e-3)
    np.testing.assert_allclose(d["parameters"]["b_i"], ref.parameters["b_i"], rtol=1e-12)
    np.testing.assert_allclose(d["fluid_parameters"]["R_i"], ref.parameters["b_i"] / 3.31e-3**2, rtol=1e-12)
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
