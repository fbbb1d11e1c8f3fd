import json
import re
import subprocess
import sys

import numpy as np
import pytest

from activemount.mounts import MOUNT_D

from helpers import run_cli


def test_default_table(capsys):
    rc, out, err = run_cli(capsys, "stiffness")
    assert rc == 0 and err == ""
    # closed form sqrt((C_1 + C_2) / (C_1 C_2 I_i)) / 2 pi with Mount D's published values
    # ([Review] section 3) = 19.0874 Hz
    f_p = np.sqrt((2.5e-11 + 2.4e-9) / (2.5e-11 * 2.4e-9 * 2.81e6)) / (2 * np.pi)
    assert re.search(rf"track_resonance_hz\s+{f_p:.6g}\n", out), out


def test_json_and_png(tmp_path, capsys):
    png = tmp_path / "k.png"
    rc, out, _ = run_cli(capsys, "stiffness", "--json", "--png", str(png), "--points", "11")
    data = json.loads(out)
    assert rc == 0 and png.stat().st_size > 10_000
    f = np.array(data["f_hz"])
    K = MOUNT_D.dynamic_stiffness(f)
    # the command evaluates the same K(f) and writes repr (exact): 1e-12 (4.5e3 eps) for the units only
    np.testing.assert_allclose(data["stiffness_n_per_mm"], np.abs(K) / 1e3, rtol=1e-12)
    assert data["characteristics"]["static_stiffness_n_per_m"] == pytest.approx(MOUNT_D.static_stiffness)


def test_parameter_file(tmp_path, capsys):
    p = tmp_path / "m.toml"
    p.write_text('model = "hydraulic"\npreset = "mount_D"\nR_i = 6.9e7\n')
    _rc, out, _ = run_cli(capsys, "stiffness", "--params", str(p), "--json")
    data = json.loads(out)
    expected = MOUNT_D.replace(R_i=6.9e7).dynamic_stiffness(np.array(data["f_hz"]))
    # as above: the same evaluation
    np.testing.assert_allclose(data["stiffness_n_per_mm"], np.abs(expected) / 1e3, rtol=1e-12)


@pytest.mark.parametrize("content, match", [
    ('model = "hydraulic"\npreset = "mount_D"\nk_r = -1.0\n',
     r"m.toml: HydraulicMount: parameter 'k_r' = -1 .*positive"),
    ('model = "hydraulic"\npreset = "mount_X"\n', r"m.toml: preset 'mount_X' does not exist"),
    ('model = "hydraulic"\npreset = "mount_D"\nk_rr = 1.0\n', r"m.toml: unknown key 'k_rr'"),
    ('model = "voigt"\n', r"m.toml: missing key 'k'"),
    ('model = "foam"\nk = 1\n', r"m.toml: key 'model' = 'foam' is not a known model"),
    ('model = "voigt"\nk = "stiff"\n', r"'k' = 'stiff' .*not text"),
    ('model = = 1\n', r"m.toml: not valid TOML"),
], ids=["negative", "no-preset", "unknown-key", "missing-key", "unknown-model", "text", "bad-toml"])
def test_bad_parameter_file_one_line_exit_2(tmp_path, capsys, content, match):
    p = tmp_path / "m.toml"
    p.write_text(content)
    rc, out, err = run_cli(capsys, "stiffness", "--params", str(p))
    assert rc == 2 and out == ""
    assert err.count("\n") == 1, err
    assert re.search(match, err), err


@pytest.mark.parametrize("argv, match", [
    (["stiffness", "--f-max-hz", "-3"], r"'--f-max-hz' = -3 violates the rule: must be positive"),
    (["stiffness", "--preset", "nope"], r"preset 'nope' does not exist; known presets: mount_D"),
    (["stiffness", "--params", "/nonexistent.toml"], r"/nonexistent.toml: no such file"),
    (["stiffness", "--points", "abc"], r"--points: invalid int value: 'abc'"),
    (["stiffnes"], r"invalid choice: 'stiffnes'"),
], ids=["negative-f", "no-preset", "missing-file", "bad-int", "unknown-command"])
def test_bad_arguments_one_line_exit_2(capsys, argv, match):
    rc, _out, err = run_cli(capsys, *argv)
    assert rc == 2 and err.count("\n") == 1 and err.startswith("activemount"), err
    assert re.search(match, err), err


def test_console_script_installed():
    r = subprocess.run([sys.executable, "-m", "activemount", "stiffness", "--points", "3"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "f (Hz)" in r.stdout
