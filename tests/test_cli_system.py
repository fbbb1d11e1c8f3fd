import json
import re

import numpy as np
import pytest

import activemount as am

from helpers import BAD, REPO, run_cli, ss_response_roundoff

SYS = str(REPO / "systems" / "transverse_4mount.toml")


def test_modes_json_format(capsys):
    rc, out, err = run_cli(capsys, "modes", SYS, "--json")
    assert rc == 0 and err == ""
    d = json.loads(out)
    assert {"kind", "modes", "tra_direction", "roll_mode", "roll_frequency_hz", "tra_alignment_deg",
            "internal_modes"} <= set(d)
    ref = am.load_system(SYS).modes()
    # the command reports the library's own values, through JSON (repr: exact): 1e-12 (4.5e3 eps) for
    # the summation order only
    np.testing.assert_allclose([m["natural_frequency_hz"] for m in d["modes"]], ref.natural_frequency_hz, rtol=1e-12)
    # everything the text table shows: the hydraulic mount's internal mode too
    assert len(d["internal_modes"]) == ref.internal_eigenvalues.size >= 1
    np.testing.assert_allclose([m["natural_frequency_hz"] for m in d["internal_modes"]],
                               np.sort(np.abs(ref.internal_eigenvalues)) / (2 * np.pi), rtol=1e-12)
    assert d["roll_mode"] == ref.roll_mode + 1
    for m, dom in zip(d["modes"], ref.dominant_dof):
        assert {"natural_frequency_hz", "damping_ratio", "kinetic_energy_percent", "dominant_dof",
                "decoupling_percent", "tra_kinetic_energy_percent", "tra_angle_deg"} <= set(m)
        assert m["dominant_dof"] == dom
        assert set(m["kinetic_energy_percent"]) == {"x", "y", "z", "rx", "ry", "rz"}
        assert sum(m["kinetic_energy_percent"].values()) == pytest.approx(100.0)
    assert np.linalg.norm(d["tra_direction"]) == pytest.approx(1.0)


def test_modes_undamped_table_and_png(capsys, tmp_path):
    png = tmp_path / "ked.png"
    rc, out, _ = run_cli(capsys, "modes", SYS, "--undamped", "--png", str(png))
    assert rc == 0 and "real modes" in out and png.stat().st_size > 5000
    d = json.loads(run_cli(capsys, "modes", SYS, "--undamped", "--json")[1])
    assert all(m["damping_ratio"] == 0.0 for m in d["modes"])


def test_frf_json(capsys, tmp_path):
    png = tmp_path / "frf.png"
    rc, out, _ = run_cli(capsys, "frf", SYS, "--output", "engine_Fr", "rx", "--points", "7", "--json", "--png",
                         str(png))
    d = json.loads(out)
    assert rc == 0 and [r["output"] for r in d["responses"]] == ["engine_Fr", "rx"]
    f = np.array(d["f_hz"])
    system = am.load_system(SYS)
    ref = np.asarray(system.frf(f, outputs=["engine_Fr"], method="direct").frdata)[0, 0]
    # the command's default route is the state space: its solve's round-off, n eps kappa(j w I - A)
    rtol = float(np.max(ss_response_roundoff(np.asarray(system.plant().A), 2 * np.pi * f)))
    np.testing.assert_allclose(d["responses"][0]["magnitude"], np.abs(ref), rtol=rtol)
    assert png.stat().st_size > 5000


@pytest.mark.parametrize("content, match", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_system_file_one_line_exit_2(tmp_path, capsys, content, match):
    p = tmp_path / "bad.toml"
    p.write_text(content)
    rc, out, err = run_cli(capsys, "modes", str(p))
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and str(p) in err and re.search(match, err), err


@pytest.mark.parametrize("argv", [["frf", SYS, "--output", "nope"], ["frf", SYS], ["modes"],
                                  ["frf", SYS, "--output", "x", "--f-min-hz", "0"]],
                         ids=["unknown-output", "no-output", "no-file", "zero-f"])
def test_bad_arguments(capsys, argv):
    rc, _out, err = run_cli(capsys, *argv)
    assert rc == 2 and err.count("\n") == 1, err


def test_frf_table_only_when_asked_or_nothing_else_requested(capsys, tmp_path):
    png = tmp_path / "frf.png"
    rc, out, _ = run_cli(capsys, "frf", SYS, "--output", "engine_Fr", "--points", "400", "--png", str(png))
    assert rc == 0 and png.stat().st_size > 5000
    assert out.count("\n") == 1 and str(png) in out, "with --png the 400-row table is not printed"
    rc, out, _ = run_cli(capsys, "frf", SYS, "--output", "engine_Fr", "rx", "--points", "5", "--png", str(png),
                         "--table")
    lines = out.splitlines()
    assert rc == 0 and len(lines) == 3 + 5
    # units: per N m of torque, the force in N and the rotation in rad
    assert "(N/(N m))" in lines[2] and "(rad/(N m))" in lines[2] and "T (N m)" in lines[0]
    rc, out, _ = run_cli(capsys, "frf", SYS, "--output", "engine_Fr", "--points", "5")
    assert rc == 0 and len(out.splitlines()) == 3 + 5, "no other output requested: the table"
    f = np.geomspace(0.5, 200.0, 5)  # the default band
    np.testing.assert_allclose([float(ln.split()[0]) for ln in out.splitlines()[3:]], f, atol=5e-4)
    ref = np.abs(np.asarray(am.load_system(SYS).frf(f, outputs=["engine_Fr"]).frdata)[0, 0])
    np.testing.assert_allclose([float(ln.split()[1]) for ln in out.splitlines()[3:]], ref, rtol=1e-5)


def test_frf_json_carries_units(capsys):
    rc, out, _ = run_cli(capsys, "frf", str(REPO / "systems" / "powertrain_1active_3passive.toml"), "--output",
                         "engine_Fr", "engine_x_A", "engine_p_1", "--input", "engine_u", "--points", "3", "--json")
    d = json.loads(out)
    assert rc == 0 and [r["unit"] for r in d["responses"]] == ["N/m", "m/m", "Pa/m"]


def test_frf_plot_has_one_axes_per_unit_each_labelled_with_it(capsys, tmp_path, monkeypatch):
    # N/(N m), m/(N m) and rad/(N m) are three quantities: one magnitude axis each, never one axis for all.
    import activemount.plotting as plotting

    figures = []
    real_save = plotting.save_figure

    def keep(fig, path, **kw):
        figures.append((fig, [(a.get_ylabel(), [ln.get_label() for ln in a.get_lines()]) for a in fig.axes]))
        return real_save(fig, path, **kw)

    monkeypatch.setattr(plotting, "save_figure", keep)
    png = tmp_path / "frf.png"
    rc, _, _ = run_cli(capsys, "frf", str(REPO / "systems" / "powertrain_1active_3passive.toml"), "--output",
                       "engine_Fr", "front_Fq", "x", "rx", "--points", "20", "--png", str(png))
    assert rc == 0 and png.stat().st_size > 0
    expected = {"engine_Fr": "N/(N m)", "front_Fq": "N/(N m)", "x": "m/(N m)", "rx": "rad/(N m)"}  # per T in N m
    (_, axes), = figures
    assert len(axes) == len(set(expected.values()))
    plotted = []
    for ylabel, lines in axes:
        unit = re.fullmatch(r"\|H\| \((.+)\)", ylabel)[1]
        assert lines and all(expected[ln] == unit for ln in lines), (ylabel, lines)
        plotted += lines
    assert sorted(plotted) == sorted(expected)


def test_plot_frf_refuses_an_output_without_a_unit_and_too_few_axes():
    from activemount.plotting import new_figure, plot_frf

    frd = am.load_system(SYS).frf(np.geomspace(1, 100, 5), outputs=["engine_Fr", "rx"], inputs=["T"])
    with pytest.raises(ValueError, match="no unit for output.*rx"):
        plot_frf(frd, units={"engine_Fr": "N/(N m)"})
    _, ax = new_figure()
    with pytest.raises(ValueError, match="2 units"):
        plot_frf(frd, ax=ax, units={"engine_Fr": "N/(N m)", "rx": "rad/(N m)"})
    import matplotlib.pyplot as plt

    plt.close("all")
