"""``activemount export fmu|mat``: what it writes, and one-line errors with exit status 2."""

from __future__ import annotations

import json
import zipfile

import fmpy
import numpy as np
import pytest
import scipy.io
from fmpy.validation import validate_fmu

from activemount.mounts import MOUNT_D

from helpers import REPO, run_cli

STIFFNESS = REPO / "data" / "mount_D_like_stiffness.csv"


def test_fmu_of_a_preset_is_valid_and_simulates_as_the_block(tmp_path, capsys):
    out = tmp_path / "mount.fmu"
    rc, text, err = run_cli(capsys, "export", "fmu", "mount_D", "--out", str(out))
    assert rc == 0 and err == ""
    assert f"{out}: FMI 2.0 model exchange + co-simulation, binary for {fmpy.platform}" in text
    assert "inputs     x [m], x_dot [m/s]" in text and "outputs    F_T [N]" in text
    assert validate_fmu(str(out)) == []
    # static stiffness: a held 1 mm deflection settles at K(0) * 1 mm
    t = np.arange(0, 2.0 + 1e-9, 1e-3)
    sig = np.array([(ti, 1e-3, 0.0) for ti in t], dtype=[("time", float), ("x", float), ("x_dot", float)])
    res = fmpy.simulate_fmu(str(out), fmi_type="CoSimulation", input=sig, output_interval=1e-3, stop_time=2.0,
                            output=["F_T"])
    # The slowest pole (Re -6.1 1/s) leaves exp(-6.1 x 2 s) = 5e-6 of the initial transient, itself 1.4 % of
    # K(0) x: 7e-8 of the static force after 2 s; the co-simulation is the exact discretisation.  1e-6 leaves 15x.
    assert res["F_T"][-1] == pytest.approx(MOUNT_D.static_stiffness * 1e-3, rel=1e-6)


def test_source_only_json_and_quasilinear_csv(tmp_path, capsys):
    out = tmp_path / "ql.fmu"
    rc, text, err = run_cli(capsys, "export", "fmu", str(STIFFNESS), "--amplitude-mm", "0.5", "--out", str(out),
                            "--source-only", "--name", "measured", "--step-size", "1e-3", "--json")
    assert rc == 0 and err == ""
    d = json.loads(text)
    assert d["platform"] is None and d["model_name"] == "measured" and d["step_size_s"] == 1e-3
    assert "0.5 mm amplitude" in d["description"] and d["interfaces"] == ["ModelExchange", "CoSimulation"]
    with zipfile.ZipFile(out) as zf:
        names = zf.namelist()
    assert "sources/am_linear.c" in names and not any(n.startswith("binaries/") and "." in n for n in names)


def test_mat_of_a_system_file(tmp_path, capsys):
    out = tmp_path / "plant.mat"
    rc, text, err = run_cli(capsys, "export", "mat", str(REPO / "systems" / "powertrain_1active_3passive.toml"),
                            "--out", str(out))
    assert rc == 0 and err == "" and str(out) in text
    m = scipy.io.loadmat(out)
    assert m["A"].shape == (14, 14) and [str(c[0]) for c in m["InputName"].ravel()] == ["T", "engine_u"]


@pytest.mark.parametrize("argv, match", [
    (["export", "fmu", "mount_X", "--out", "{tmp}/m.fmu"], r"model 'mount_X' is not a known model .*mount_D_free"),
    (["export", "fmu", "mount_D", "--out", "{tmp}/no/m.fmu"], r"output folder '.*/no' does not exist"),
    (["export", "fmu", "mount_D", "--out", "{tmp}/m.txt"], r"must end in \.fmu"),
    (["export", "fmu", str(STIFFNESS), "--out", "{tmp}/m.fmu"], r"give amplitude_mm \(--amplitude-mm"),
    (["export", "fmu", "mount_D", "--amplitude-mm", "1", "--out", "{tmp}/m.fmu"], r"quasi-linear mount only"),
    (["export", "fmu", "mount_D", "--step-size", "-1", "--out", "{tmp}/m.fmu"], r"step_size_s.*positive"),
    (["export", "mat", "mount_D_nonlinear", "--out", "{tmp}/m.mat"], r"has no state space"),
    (["export", "mat", "mount_D", "--source-only", "--out", "{tmp}/m.mat"], r"apply to 'export fmu' only"),
    (["export", "pdf", "mount_D", "--out", "{tmp}/m.pdf"], r"invalid choice: 'pdf'"),
], ids=["unknown-model", "missing-folder", "suffix", "no-amplitude", "amplitude-not-quasilinear", "bad-step",
        "nonlinear-mat", "fmu-option-for-mat", "format"])
def test_bad_input_one_line_exit_2(tmp_path, capsys, argv, match):
    import re

    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    rc, out, err = run_cli(capsys, *argv)
    assert rc == 2 and out == "" and err.count("\n") == 1, err
    assert re.search(match, err), err
    assert list(tmp_path.iterdir()) == []


def test_missing_compiler_one_line_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    rc, out, err = run_cli(capsys, "export", "fmu", "mount_D", "--out", str(tmp_path / "m.fmu"))
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert "no C compiler found: searched $CC (not set) and cc, gcc, clang on PATH" in err and "--source-only" in err
    assert not (tmp_path / "m.fmu").exists()
