"""Design files and the ``activemount design`` command (activemount.io.design, cli.design)."""

from __future__ import annotations

import json
import textwrap

import control
import numpy as np
import pytest

from activemount.cli import main
from activemount.errors import SystemFileError
from activemount.io.design import load_design, run_design, weight_from_spec

MSD_DESIGN = """
name = "msd H-infinity"
norm = "{norm}"
method = "{method}"
band_hz = [5.0, 50.0]
timeout_s = 60
plant = "factory"
factory = "mass_spring_damper"

[plant_options]
m = 35.0
k = 200e3

[signals]
w = ["F_d"]
u = ["F_a"]
z = ["F_T", "u:F_a"]
y = ["x"]

[weights]
F_d = 100.0
F_T = {{ gain = 1e-2, poles_hz = [95.5] }}
"u:F_a" = 5e-3

[noise]
x = 1e-6
"""


def _write(tmp_path, text, name="d.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


@pytest.mark.slow
@pytest.mark.parametrize("norm, method", [("hinf", "riccati"), ("hinf", "lmi"), ("h2", "riccati"),
                                          ("lqg", "riccati")])
def test_run_design_matches_the_api(tmp_path, norm, method):
    from activemount.synthesis import generalized_plant, h2, hinf, lqg
    from activemount.synthesis.examples import mass_spring_damper

    res = run_design(_write(tmp_path, MSD_DESIGN.format(norm=norm, method=method)))
    assert res.norm == norm and res.method == method and res.name == "msd H-infinity"
    s = control.tf("s")
    gp = generalized_plant(mass_spring_damper(35.0, 200e3), w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=["x"],
                           weights={"F_d": 100.0, "F_T": 1e-2 / (s / (2 * np.pi * 95.5) + 1), "u:F_a": 5e-3},
                           noise={"x": 1e-6})
    ref = {"hinf": lambda: hinf(gp, method=method), "h2": lambda: h2(gp, method=method), "lqg": lambda: lqg(gp)}
    # the file's weights equal the API's to round-off: a Riccati route repeats its solve (the H-inf norm is refined
    # to 1e-10); an interior point moves by up to its accuracy, ~sqrt(Clarabel's 1e-8 gap) = 1e-4 (Sturm 2000)
    rel = 1e-4 if method == "lmi" else 1e-6
    assert res.achieved_norm == pytest.approx(ref[norm]().achieved_norm, rel=rel)


def test_weight_spec_is_the_documented_transfer_function():
    W = weight_from_spec({"gain": 2.0, "zeros_hz": [10.0], "poles_hz": [100.0], "pole_pairs": [[50.0, 0.5]]})
    f = np.array([0.0, 10.0, 50.0, 300.0])
    s = 2j * np.pi * f
    wn = 2 * np.pi * 50.0
    expect = 2.0 * (1 + s / (2 * np.pi * 10)) / ((1 + s / (2 * np.pi * 100)) * (s**2 / wn**2 + s / wn + 1))
    # a rational function of degree 3 evaluated two ways, little cancellation at these frequencies: ~1e2 eps
    assert np.allclose(np.asarray(W(s)).ravel(), expect, rtol=1e-12)
    assert weight_from_spec(3.0) == 3.0


@pytest.mark.parametrize("edit, match", [
    (("norm = \"hinf\"", "norm = \"mu\""), r"key 'norm' = 'mu' must be one of"),
    (("band_hz = [5.0, 50.0]", "band_hz = [50.0, 5.0]"), r"key 'band_hz' = \[50.0, 5.0\] must be \[lo, hi\]"),
    (("timeout_s = 60", "timeout_s = 60\ncolour = 1"), r"unknown key\(s\) \['colour'\]"),
    (("[weights]", "[weights]\nv = 1.0"), r"\[signals\]/\[weights\]/\[noise\]: .*weight given for 'v'"),
    (("F_d = 100.0", "F_d = { gain = 1.0, zeros_hz = [1.0] }"), r"\[weights\] key 'F_d': the weight has 1 zeros "
                                                                 r"but 0 poles \(improper\)"),
    (("F_d = 100.0", "F_d = { poles_hz = [1.0] }"), r"\[weights\] key 'F_d': key 'gain' .* is required"),
    (("y = [\"x\"]", "y = []"), r"\[signals\]: key 'y' must be a non-empty list"),
    (("factory = \"mass_spring_damper\"", "factory = \"nowhere:f\""),
     r"key 'factory' = 'nowhere:f' is not a registered plant factory .*register_plant_factory"),
    (("k = 200e3", "stiffness = 200e3"), r"\[plant_options\] do not fit"),
    (("plant = \"factory\"", "plant = \"magic\""), r"key 'plant' = 'magic' is not a known plant source"),
    # the new keys: a measured reference in y, sensor noise, the high-pass weight
    (("y = [\"x\"]", "y = [\"F_a\", \"x\"]"), r"\[signals\] key 'y' entry 'F_a' is an actuator input \(in u\)"),
    (("y = [\"x\"]", "y = [\"F_T\", \"F_T\"]"), r"\[signals\] key 'y' = \['F_T', 'F_T'\] names a measurement twice"),
    (("y = [\"x\"]", "y = [\"torque\", \"x\"]"), r"\[signals\]/\[weights\]/\[noise\]: generalized_plant: 'y' names "
                                               r"'torque', which is neither a plant output nor an exogenous input"),
    (("x = 1e-6", "x = 1e-6\nF_T = 1.0"), r"\[noise\] key 'F_T' is not a measurement \(\[signals\] y = \['x'\]\)"),
    (("F_T = { gain = 1e-2, poles_hz = [95.5] }", "F_T = { high_pass_hz = 20.0, zeta = -0.5, gain = 1e-2 }"),
     r"\[weights\] key 'F_T': key 'zeta' = -0.5 violates the rule: must be a positive damping ratio"),
    (("F_T = { gain = 1e-2, poles_hz = [95.5] }", "F_T = { high_pass_hz = 20.0, gain = 1e-2, poles_hz = [9.0] }"),
     r"\[weights\] key 'F_T': unknown key\(s\) \['poles_hz'\]; allowed \[.*\] in a high-pass weight"),
    (("F_T = { gain = 1e-2, poles_hz = [95.5] }", "F_T = { high_pass_hz = 0.0, gain = 1e-2 }"),
     r"\[weights\] key 'F_T': key 'high_pass_hz' = 0.0 violates the rule: must be a positive corner"),
    (("F_T = { gain = 1e-2, poles_hz = [95.5] }", "F_T = { high_pass_hz = 20.0, gain = 1e-2, floor = -1 }"),
     r"\[weights\] key 'F_T': key 'floor' = -1 violates the rule: must be a number >= 0"),
    (("F_T = { gain = 1e-2, poles_hz = [95.5] }", "F_T = { high_pass_hz = 20.0 }"),
     r"\[weights\] key 'F_T': key 'gain' \(the high-pass weight's gain above its corner\) is required"),
], ids=["norm", "band", "unknown_key", "stray_weight", "improper_weight", "no_gain", "empty_y",
        "bad_factory", "bad_options", "bad_source", "y_is_u", "y_twice", "y_unknown", "noise_not_measured",
        "hp_zeta", "hp_mixed_keys", "hp_corner", "hp_floor", "hp_no_gain"])
def test_design_file_errors_name_file_and_key(tmp_path, edit, match):
    text = MSD_DESIGN.format(norm="hinf", method="riccati")
    assert edit[0] in text
    p = _write(tmp_path, text.replace(edit[0], edit[1]))
    with pytest.raises(SystemFileError, match=match) as info:
        run_design(p)
    assert str(p) in str(info.value)


def test_high_pass_weight_spec_is_the_documented_transfer_function():
    W = weight_from_spec({"high_pass_hz": 20.0, "zeta": 0.5, "gain": 2e-2, "floor": 1e-3})
    f = np.array([0.0, 5.0, 20.0, 80.0, 1e5])
    s = 2j * np.pi * f
    wc = 2 * np.pi * 20.0
    expect = 2e-2 * s**2 / (s**2 + 2 * 0.5 * wc * s + wc**2) + 1e-3
    # a second-order rational function evaluated two ways: ~1e2 eps
    assert np.allclose(np.asarray(W(s)).ravel(), expect, rtol=1e-12)
    # the limits: the floor at 0 Hz, gain + floor far above the corner, 40 dB per decade in between
    assert abs(expect[0]) == pytest.approx(1e-3) and abs(expect[-1]) == pytest.approx(2.1e-2, rel=1e-6)


def test_a_measured_reference_in_a_design_file_makes_a_two_degree_of_freedom_controller(tmp_path):
    text = MSD_DESIGN.format(norm="h2", method="riccati")
    text = text.replace('y = ["x"]', 'y = ["F_d", "x"]').replace("x = 1e-6", "x = 1e-6\nF_d = 0.5")
    res = run_design(_write(tmp_path, text))
    assert list(res.controller.input_labels) == ["F_d", "x"] and list(res.controller.output_labels) == ["F_a"]
    assert res.generalized_plant.y_reference == ("F_d",)
    assert "feedforward from F_d" in res.summary()


def test_system_source_resolves_the_path_relative_to_the_design_file(tmp_path):
    text = MSD_DESIGN.format(norm="hinf", method="riccati")
    text = text.replace('plant = "factory"', 'plant = "system"\nsystem = "../systems/missing.toml"')
    (tmp_path / "designs").mkdir()
    p = _write(tmp_path, text, "designs/x.toml")
    with pytest.raises(SystemFileError, match=r"key 'system' = '../systems/missing.toml': no such file"):
        load_design(p)


def test_cli_json_and_png(tmp_path, capsys):
    p = _write(tmp_path, MSD_DESIGN.format(norm="hinf", method="lmi"))
    png = tmp_path / "d.png"
    assert main(["design", str(p), "--json", "--png", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "lmi" and out["stable"] is True
    # the LMI certifies its level to Clarabel's feasibility tolerance (1e-8 of the data's scale); the H-inf norm
    # is refined to 1e-10: 1e-5 is far above both
    assert out["achieved_norm"] <= out["claimed_norm"] * (1 + 1e-5)
    assert "5-50 Hz" in out["evaluation"]["reduction_db"]["F_T"]
    assert png.stat().st_size > 10_000


def test_cli_text_and_bad_file(tmp_path, capsys):
    p = _write(tmp_path, MSD_DESIGN.format(norm="h2", method="riccati"))
    assert main(["design", str(p)]) == 0
    out = capsys.readouterr().out
    assert "H2, method riccati" in out and "band 5-50 Hz: reduction" in out and "worst amplification" in out
    # a factory's plant has no device: the output says what is not judged
    assert "actuator limits and the least-squares bound are not judged" in out
    with pytest.raises(SystemExit) as exc:
        main(["design", str(tmp_path / "none.toml")])
    assert exc.value.code == 2
    assert "none.toml: no such file" in capsys.readouterr().err


def test_a_design_file_cannot_run_code(tmp_path, capsys):
    # A data file naming "module:function" must not import or call it: the command is never run.
    sentinel = tmp_path / "SENTINEL"
    text = MSD_DESIGN.format(norm="hinf", method="riccati").replace(
        'factory = "mass_spring_damper"', 'factory = "os:system"').replace(
        "[plant_options]\nm = 35.0\nk = 200e3", f"[plant_options]\ncommand = \"touch {sentinel}\"")
    p = _write(tmp_path, text)
    with pytest.raises(SystemFileError, match=r"'os:system' is not a registered plant factory.*--plant-factory"):
        load_design(p)
    with pytest.raises(SystemExit) as exc:
        main(["design", str(p)])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1 and "register_plant_factory" in err
    assert not sentinel.exists()


def test_plant_factory_named_on_the_command_line(tmp_path, capsys, monkeypatch):
    import activemount.io.design as design_module

    # --plant-factory registers in the module's registry: a copy, restored afterwards, keeps a second run clean
    monkeypatch.setattr(design_module, "_FACTORIES", dict(design_module._FACTORIES))
    text = MSD_DESIGN.format(norm="h2", method="riccati").replace(
        'factory = "mass_spring_damper"', 'factory = "my_msd"')
    p = _write(tmp_path, text)
    with pytest.raises(SystemExit):
        main(["design", str(p)])
    assert "'my_msd' is not a registered plant factory" in capsys.readouterr().err
    assert main(["design", str(p), "--plant-factory",
                 "my_msd=activemount.synthesis.examples:mass_spring_damper"]) == 0
    assert "H2, method riccati" in capsys.readouterr().out


def test_cli_reports_the_judging_figures_of_a_shipped_design(capsys):
    # the shipped LQG design: the device is attached, so stroke, pressure and bound are judged
    from helpers import REPO

    assert main(["design", str(REPO / "designs" / "powertrain_lqg.toml"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    ev = d["evaluation"]
    # a single-sensor design held to a modulus margin of 0.5 amplifies (the waterbed): it is reported, and
    # the margin verdict says the requirement holds
    assert ev["amplification"]["band_hz"] == [0.5, 500.0] and ev["amplification"]["worst_db"] > 0
    assert [v["met"] for v in d["margin_verdicts"]] == [True] and d["margins"]["modulus_margin"] >= 0.5
    bd = ev["bounds"]["15-50 Hz"]
    assert bd["gap_own_db"] == pytest.approx(bd["own_stroke_db"] - ev["band_reduction_db"]["15-50 Hz"])
    act = ev["actuators"]["engine_u"]
    # the 1 mm stroke limit of ACTIVE_MOUNT_D: a parameter read back (approx's default rel 1e-6)
    assert act["peak_stroke_m"] <= act["stroke_limit_m"] == pytest.approx(1e-3) and act["cavitation_margin_pa"] > 0
    assert ev["violations"] == []
    assert main(["design", str(REPO / "designs" / "powertrain_lqg.toml")]) == 0
    out = capsys.readouterr().out
    assert "least-squares bound" in out and "worst amplification" in out and "every actuator limit holds" in out
