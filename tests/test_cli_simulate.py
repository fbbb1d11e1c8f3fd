"""``activemount simulate``."""

from __future__ import annotations

import re

import numpy as np
import pytest

from activemount.mounts import MOUNT_D, simulate, step_excitation

from helpers import run_cli


def test_linear_step_csv_matches_library(tmp_path, capsys):
    csv = tmp_path / "r.csv"
    rc, out, err = run_cli(capsys, "simulate", "--model", "linear", "--step", "0", "3.7", "--t-end-s", "0.3",
                           "--csv", str(csv))
    assert rc == 0 and err == "" and "linear model" in out
    data = np.genfromtxt(csv, delimiter=",", names=True)
    r = simulate(MOUNT_D, step_excitation(0, 3.7, 0.01), 0.3)
    # The same simulation, written with %.9g: 5e-10 relative, rtol 1e-8 leaves 20x; atol 1e-6 N (1e-9 of the
    # ~1e3 N peak) for the samples near zero before the step.
    np.testing.assert_allclose(data["F_T_N"], r.signal("F_T"), rtol=1e-8, atol=1e-6)
    assert data["x_mm"][-1] == pytest.approx(3.7)


@pytest.mark.parametrize("kind", ["nonlinear", "ltv", "quasi-linear"])
def test_model_kinds_with_png(tmp_path, capsys, kind):
    png = tmp_path / f"{kind}.png"
    rc, out, _ = run_cli(capsys, "simulate", "--model", kind, "--step", "3.7", "0", "--t-end-s", "0.3",
                         "--png", str(png))
    assert rc == 0 and png.stat().st_size > 20_000
    assert "p_1" in out


def test_profile_file(tmp_path, capsys):
    p = tmp_path / "prof.csv"
    t = np.linspace(0, 0.5, 101)
    p.write_text("time_s,displacement_mm\n" + "".join(f"{a},{1 + 0.5 * np.sin(8 * a)}\n" for a in t))
    rc, out, _ = run_cli(capsys, "simulate", "--preset", "mount_D_free", "--profile", str(p))
    assert rc == 0 and "0.5 s" in out


@pytest.mark.parametrize("argv, match", [
    (["--step", "0", "1", "--rise-time-s", "0"], r"'--rise-time-s' = 0 .*positive"),
    (["--profile", "PROFILE"], r"no such file"),
    (["--preset", "mount_X", "--step", "0", "1"], r"preset 'mount_X' does not exist"),
    (["--sine", "0.1", "-5"], r"'--sine F_HZ' = -5 .*positive"),
], ids=["rise-zero", "no-file", "preset", "frequency"])
def test_bad_input_one_line_exit_2(tmp_path, capsys, argv, match):
    argv = [str(tmp_path / "missing.csv") if a == "PROFILE" else a for a in argv]
    rc, out, err = run_cli(capsys, "simulate", *argv)
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert re.search(match, err), err


def test_bad_profile_csv_exit_2(tmp_path, capsys):
    p = tmp_path / "bad.csv"
    p.write_text("time_s,displacement_mm\n0,0\n0.2,1\n0.1,1\n0.3,1\n")
    rc, _, err = run_cli(capsys, "simulate", "--profile", str(p))
    assert rc == 2 and "line 4, column 'time_s': 0.1 is not greater" in err
