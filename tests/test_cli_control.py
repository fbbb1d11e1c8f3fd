"""``activemount control`` on the shipped engine-order file and on bad ones."""

import json

import numpy as np
import pytest

from helpers import REPO, run_cli

CONTROL = REPO / "designs" / "engine_orders.toml"
SYSTEM = (REPO / "systems" / "powertrain_1active_3passive.toml").as_posix()
pytestmark = pytest.mark.timeout(300)


def test_shipped_spec_text_json_and_png(tmp_path, capsys):
    png = tmp_path / "orders.png"
    rc, out, err = run_cli(capsys, "control", str(CONTROL), "--json", "--png", str(png))
    assert rc == 0 and err == ""
    d = json.loads(out)
    assert d["system"] == "powertrain_1active_3passive" and d["order"] == 2.0
    po = d["sweep"]["per_order"][0]
    assert po["order"] == 2.0 and len(po["f_hz"]) == 109
    assert po["f_hz"][0] == pytest.approx(20.0) and po["f_hz"][-1] == pytest.approx(200.0)
    # the harmonic FxLMS is the stroke-limited bound (exact model), and both are below the passive forces
    np.testing.assert_allclose(po["cost_db"]["FxLMS"], po["cost_db"]["bound (stroke)"], atol=1e-9)
    assert np.all(np.array(po["cost_db"]["FxLMS"]) <= np.array(po["cost_db"]["passive"]) + 1e-9)
    assert max(max(s) for s in po["stroke_fxlms_m"]) <= 1e-3 and po["stroke_limit_m"] == [1e-3]
    fx = d["fxlms"]
    assert fx["sample_rate_hz"] == 6400.0 and fx["diverged"] is False and d["simulated_s"] == 10.0
    assert png.stat().st_size > 10_000
    rc, out, _ = run_cli(capsys, "control", str(CONTROL), "--no-simulate")
    assert rc == 0 and "order 2" in out and "simulated" not in out


def _write(tmp_path, text):
    p = tmp_path / "spec.toml"
    p.write_text(f'system = "{SYSTEM}"\n' + text)
    return p


GOOD_SPEED = "[speed]\nrpm = 900.0\nt_end_s = 1.0\n"


def test_steady_speed_and_a_torque_amplitude(tmp_path, capsys):
    p = _write(tmp_path, 'outputs = ["engine_Fr", "rear_Fq"]\ntorque_nm = 100.0\n' + GOOD_SPEED
               + "[fxlms]\nstep_size = 0.2\n")
    rc, out, _ = run_cli(capsys, "control", str(p), "--phase-error-deg", "45")
    assert rc == 0 and "900 rpm" in out and "model phase error 45 deg" in out


@pytest.mark.parametrize("text, match", [
    ("torque_nm = 100.0\n[speed]\nrpm = -900.0\n", r"key 'speed': .*'rpm' = -900 .*positive"),
    ("torque_nm = 100.0\n[speed]\nt_s = [0.0, 2.0, 1.0]\nrpm = [900.0, 1000.0, 1100.0]\n",
     r"key 'speed': .*cannot go back in time"),
    ("torque_nm = 100.0\n[speed]\nrun_up_rpm = [600.0]\nduration_s = 1.0\n", r"'speed.run_up_rpm' .*\[start, end\]"),
    ('torque_nm = 100.0\noutputs = ["engine_Fz"]\n' + GOOD_SPEED, r"'engine_Fz' is not an output"),
    ("torque_nm = 100.0\norders = [-2.0]\n" + GOOD_SPEED, r"key 'orders\[0\]' = -2.0 must be a positive engine order"),
    ("torque_nm = -1.0\n" + GOOD_SPEED, r"key 'torque_nm' = -1.0 must be a positive"),
    (GOOD_SPEED, r"missing key 'engine' .*or 'torque_nm'"),
    ('[engine]\npreset = "v12"\n' + GOOD_SPEED, r"'engine.preset' = 'v12' is not a known engine; known: inline_four"),
    ('[engine]\npreset = "inline_four"\n[speed]\nrun_up_rpm = [300.0, 6000.0]\nduration_s = 5.0\n',
     r"300-6000 rpm is outside the engine's torque tables \(500-7000 rpm\)"),
    ("torque_nm = 100.0\n" + GOOD_SPEED + "[fxlms]\nstep = 0.1\n", r"key 'fxlms': unknown key 'step'"),
    ("torque_nm = 100.0\n" + GOOD_SPEED + "[fxlms]\nstep_size = 3.0\n", r"'step_size' = 3 .*at most 1"),
    ("torque_nm = 100.0\n" + GOOD_SPEED + "[limits]\nstroke_limit_m = -1.0\n", r"key 'limits': .*positive"),
    ("torque_nm = 100.0\n" + GOOD_SPEED + "[sweep]\npoints = 1\n", r"'sweep.points' = 1 must be a whole number"),
    ("torque_nm = 100.0\nspeed = 3\n", r"key 'speed' = 3 must be a table"),
    ("[engine]\norders = [{order = 2.0, rpm = [600.0, 500.0], amplitude_nm = [1.0, 1.0]}]\n" + GOOD_SPEED,
     r"key 'engine.orders\[0\]': .*strictly increasing"),
], ids=["negative-speed", "back-in-time", "run-up-pair", "unknown-output", "negative-order", "negative-torque",
        "no-excitation", "unknown-engine", "outside-tables", "unknown-fxlms-key", "step-diverges", "bad-limit",
        "sweep-points", "speed-not-table", "engine-table"])
def test_bad_files_one_line_exit_2(tmp_path, capsys, text, match):
    import re

    p = _write(tmp_path, text)
    rc, out, err = run_cli(capsys, "control", str(p))
    assert rc == 2 and out == "" and err.count("\n") == 1, err
    assert str(p) in err and re.search(match, err), err


def test_missing_file_and_passive_system(tmp_path, capsys):
    rc, _, err = run_cli(capsys, "control", str(tmp_path / "nope.toml"))
    assert rc == 2 and "nope.toml" in err and err.count("\n") == 1
    p = tmp_path / "passive.toml"
    p.write_text(f'system = "{(REPO / "systems" / "transverse_4mount.toml").as_posix()}"\ntorque_nm = 100.0\n'
                 + GOOD_SPEED)
    rc, _, err = run_cli(capsys, "control", str(p))
    assert rc == 2 and "no active mount" in err
