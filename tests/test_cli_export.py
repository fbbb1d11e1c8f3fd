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


# ------------------------------------------------------------------ export controller
DESIGN = REPO / "designs" / "sdof_hinf.toml"


class _Result:
    """What run_design returns after the [implementation] table exists: the attributes the command reads."""

    def __init__(self, implementation):
        from helpers import discrete_controllers

        self.implementation = implementation
        self.name = "SDOF H-infinity"
        self.controller = discrete_controllers()["sdof-zoh"]  # never read unless --sample-rate-hz


@pytest.fixture
def implemented(monkeypatch):
    """run_design returning a result whose implementation is the Tustin-sampled single-DOF controller."""
    from helpers import discrete_controllers

    K = discrete_controllers()["sdof-tustin"]
    monkeypatch.setattr("activemount.io.design.run_design", lambda path, **kw: _Result(K))
    return K


@pytest.mark.parametrize("fmt", ["fmu", "mat", "c"])
def test_controller_of_a_design_in_each_format(tmp_path, capsys, implemented, fmt):
    from helpers import discrete_response, discrete_test_inputs, peak_rel_err

    K = implemented
    out = tmp_path / f"k.{fmt}"
    rc, text, err = run_cli(capsys, "export", "controller", str(DESIGN), "--format", fmt, "--out", str(out),
                            "--json")
    assert rc == 0 and err == ""
    d = json.loads(text)
    assert "its [implementation]" in d["controller"] and "SDOF H-infinity" in d["controller"]
    if fmt == "fmu":
        assert validate_fmu(str(out)) == [] and d["interfaces"] == ["CoSimulation"] and d["step_size_s"] == 1e-4
        U = discrete_test_inputs(K)["step"][:, :100]
        t = np.arange(U.shape[1]) * 1e-4
        sig = np.array(list(zip(t, U[0])), dtype=[("time", float), ("F_T", float)])
        res = fmpy.simulate_fmu(str(out), input=sig, output_interval=1e-4, stop_time=t[-1], output=["u"])
        _, X = discrete_response(K, U)
        expect = (np.asarray(K.C) @ X + np.asarray(K.D) @ np.hstack([U[:, :1], U[:, :-1]]))[0]
        # the recorded output after each step (fmpy's order), the recursion in double: as tests/test_io_controller
        assert peak_rel_err(res["u"], expect) < 1e-12
    elif fmt == "mat":
        m = scipy.io.loadmat(out)
        assert float(m["Ts"][0, 0]) == 1e-4 and np.array_equal(m["A"], np.asarray(K.A))
    else:
        assert (tmp_path / "k.h").is_file() and d["precision"] == "double" and d["sample_rate_hz"] == 1e4
        assert "sdof_hinf.toml), its" in (tmp_path / "k.h").read_text()  # what it is, in the first comment


def test_controller_float_c_with_a_name(tmp_path, capsys, implemented):
    rc, text, err = run_cli(capsys, "export", "controller", str(DESIGN), "--format", "c", "--precision", "float",
                            "--name", "engine_ctl", "--out", str(tmp_path / "ctl.c"))
    assert rc == 0 and err == "" and "C99 difference equations in float" in text
    assert "void engine_ctl_step(engine_ctl_state *state" in (tmp_path / "ctl.h").read_text()


def test_controller_discretised_here_keeps_the_dc_gain_and_says_what_it_is(tmp_path, capsys):
    # the real design (no [implementation] needed): the continuous controller, Tustin at 10 kHz.  The bilinear
    # map sends s = 0 to z = 1, so the discrete DC gain C (I - A)^-1 B + D is the continuous one D - C A^-1 B.
    from activemount.io.design import run_design

    out = tmp_path / "k.mat"
    rc, text, err = run_cli(capsys, "export", "controller", str(DESIGN), "--format", "mat", "--out", str(out),
                            "--sample-rate-hz", "10000")
    assert rc == 0 and err == ""
    assert "discretised here, tustin at 10000 Hz: not the design's [implementation]" in text
    m = scipy.io.loadmat(out)
    assert float(m["Ts"][0, 0]) == 1e-4 and [str(c[0]) for c in m["InputName"].ravel()] == ["F_T"]
    K = run_design(DESIGN).controller
    A, B, C, D = (np.asarray(getattr(K, k)) for k in "ABCD")
    dc = D - C @ np.linalg.solve(A, B)
    dc_d = m["D"] + m["C"] @ np.linalg.solve(np.eye(len(m["A"])) - m["A"], m["B"])
    # both solves are of well-conditioned 5 x 5 systems (cond(I - A_d) ~ 1e5): 1e-9 is round-off with margin
    assert dc_d == pytest.approx(dc, rel=1e-9)


@pytest.mark.parametrize("argv, match", [
    (["--format", "fmu", "--out", "{tmp}/k.fmu"], r"design file .*sdof_hinf.toml has no \[implementation\] table"),
    (["--out", "{tmp}/k.fmu"], r"give --format fmu, mat or c"),
    (["--format", "fmu", "--precision", "float", "--out", "{tmp}/k.fmu"], r"--precision do not apply"),
    (["--format", "mat", "--source-only", "--out", "{tmp}/k.mat"], r"--source-only do not apply"),
    (["--format", "c", "--step-size", "1e-3", "--out", "{tmp}/k.c"], r"--step-size do not apply"),
    (["--format", "c", "--discretisation", "zoh", "--out", "{tmp}/k.c"], r"--discretisation do not apply"),
    (["--format", "c", "--sample-rate-hz", "-5", "--out", "{tmp}/k.c"], r"--sample-rate-hz -5: must be a positive"),
    (["--format", "c", "--out", "{tmp}/k.fmu"], r"must end in \.c"),
    (["--format", "fmu", "--out", "{tmp}/no/k.fmu"], r"output folder '.*/no' does not exist"),
], ids=["no-implementation", "no-format", "precision-for-fmu", "source-only-for-mat", "step-size", "discretisation",
        "bad-rate", "suffix", "missing-folder"])
def test_controller_bad_input_one_line_exit_2(tmp_path, capsys, monkeypatch, argv, match):
    from helpers import assert_one_line_error

    calls = []
    monkeypatch.setattr("activemount.io.design.run_design", lambda path, **kw: calls.append(path) or _Result(None))
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    rc, out, err = run_cli(capsys, "export", "controller", str(DESIGN), *argv)
    assert_one_line_error(rc, out, err, match)
    assert list(tmp_path.iterdir()) == []
    assert calls == ([DESIGN.as_posix()] if "implementation" in match else [])  # paths checked before the design


def test_controller_read_only_header_is_refused_before_the_design_runs(tmp_path, capsys, monkeypatch):
    import os

    from helpers import assert_one_line_error

    monkeypatch.setattr("activemount.io.design.run_design", lambda path, **kw: pytest.fail("the design ran"))
    header = tmp_path / "k.h"
    header.write_text("keep\n")
    os.chmod(header, 0o444)
    if os.access(header, os.W_OK):  # root writes read-only files: the rule cannot be shown here
        pytest.skip("running as a user who can write read-only files")
    rc, out, err = run_cli(capsys, "export", "controller", str(DESIGN), "--format", "c", "--out",
                           str(tmp_path / "k.c"))
    assert_one_line_error(rc, out, err, r"k\.h': the file exists and is not writable")
    assert header.read_text() == "keep\n" and not (tmp_path / "k.c").exists()


def test_controller_option_on_a_model_export_is_refused(tmp_path, capsys):
    from helpers import assert_one_line_error

    rc, out, err = run_cli(capsys, "export", "fmu", "mount_D", "--format", "c", "--out", str(tmp_path / "m.fmu"))
    assert_one_line_error(rc, out, err, r"--format apply to 'export controller' only")
