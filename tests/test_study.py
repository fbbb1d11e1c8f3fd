"""The main job: `activemount study` writes every promised file, valid JSON, an HTML that renders, and a
report that follows the system given (designs synthesised on it, whatever its file is called)."""

import hashlib
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import activemount as am
from activemount.study import SCHEMA_PATH, run_study

from helpers import BAD, REPO, installed_package, run_cli, softened_transverse

PROMISED = {"report.md", "report.html", "results.json", "ked.png", "decoupling.png", "forces_passive.png",
            "active_control.png", "engine_orders.png", "paths.png"}
DEFAULT = REPO / "systems" / "powertrain_1active_3passive.toml"
FOUR = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]  # the shipped designs' force outputs


@pytest.fixture(scope="module")
def default_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "default"
    return run_study(out_dir=out, quiet=True)


def _manifest_holds(folder):
    """Every file of a study folder is the one its results.json lists, byte for byte."""
    data = json.loads((folder / "results.json").read_text())
    names = {p.name for p in folder.iterdir()}
    assert names == set(data["files"]), names ^ set(data["files"])
    for name, sha in data["file_sha256"].items():
        assert hashlib.sha256((folder / name).read_bytes()).hexdigest() == sha, name
    assert data["run_id"] in (folder / "report.md").read_text()
    return data


@pytest.mark.slow
def test_writes_every_promised_file(default_study):
    files = {p.name for p in default_study.out_dir.iterdir()}
    assert PROMISED == files
    for name in PROMISED:
        assert (default_study.out_dir / name).stat().st_size > 1000, name
    _manifest_holds(default_study.out_dir)
    leftovers = [p.name for p in default_study.out_dir.parent.iterdir() if p.name.startswith(".default")]
    assert not leftovers, "no lock file or temporary folder stays behind"


def test_results_validate_against_schema(default_study):
    jsonschema = pytest.importorskip("jsonschema")
    data = json.loads((default_study.out_dir / "results.json").read_text())
    jsonschema.validate(data, json.loads(SCHEMA_PATH.read_text()))
    schema = json.loads(SCHEMA_PATH.read_text())
    assert set(schema["required"]) == set(data) == set(schema["properties"]), "schema and results.json in step"


def _lines(r):
    return {ln["name"]: ln for ln in r["active_control"]["lines"]}


def test_results_are_the_physics(default_study):
    r = default_study.results
    system = am.load_system(DEFAULT)
    # the study's own eigensolution, through JSON (repr: exact): 1e-12 (4.5e3 eps) for the summation order
    np.testing.assert_allclose([m["natural_frequency_hz"] for m in r["modes"]["complex"]["modes"]],
                               system.modes().natural_frequency_hz, rtol=1e-12)
    # two evaluations of one model: the state-space solve's round-off, n eps kappa(j w I - A), is below 1e-7 on
    # the shipped systems (tests/test_frf.py computes it with ss_response_roundoff); a modelling error is O(1)
    assert r["frf"]["max_rel_difference_statespace_vs_direct"] < 1e-6
    assert r["controllers"], "the default system has controller designs"
    for c in r["controllers"]:
        assert c["stable"] and c["achieved_norm"] > 0
    a = r["active_control"]
    # one objective and one band for every line: the shipped designs' four forces over their 15-50 Hz
    assert a["objective"] == FOUR and a["band_hz"] == [15.0, 50.0] and a["band_source"] == "designs"
    assert [ln["kind"] for ln in a["lines"]][:2] == ["passive", "bound"]
    bound = _lines(r)["bound within the limits"]
    for ln in a["lines"]:
        if ln["kind"] == "controller":
            # a controller within the limits is one feasible input at each frequency: never beyond the bound
            assert ln["violations"] == [] and ln["reduction_db"] < bound["reduction_db"]
            assert ln["peak_stroke_m"]["engine_u"] <= ln["stroke_limit_m"]["engine_u"]
            assert ln["cavitation_margin_pa"]["engine_u"] > 0


def _band_reduction(system, K, objective, band, T0, sensors=None, plant=None):
    """Band reduction of a controller from control.interconnect (independent of the study's evaluation).

    ``sensors`` (measurement -> SISO sensor model) are put in front of the controller: ``K diag(H)``; ``plant``
    the plant to close (default the system's)."""
    import control

    if sensors:
        H = control.append(*[control.ss(sensors[m]) if m in sensors else control.ss([], [], [], [[1.0]])
                             for m in K.input_labels])
        KH = control.ss(K) * H
        K = control.ss(KH.A, KH.B, KH.C, KH.D, inputs=list(K.input_labels), outputs=list(K.output_labels))

    loop = control.interconnect([system.plant() if plant is None else plant, K], inplist=["T"], outlist=objective,
                                inputs=["T"], outputs=objective, check_unused=False)
    f = np.linspace(band[0], band[1], 801)
    Hcl = np.asarray(loop(2j * np.pi * f)).reshape(len(objective), f.size) * T0
    Hol = np.asarray(system.frf(f, outputs=objective, inputs=["T"], method="direct").frdata)[:, 0, :] * T0
    return 10 * np.log10(np.sum(np.abs(Hol) ** 2) / np.sum(np.abs(Hcl) ** 2))


def test_active_control_lines_against_independent_computations(default_study):
    r = default_study.results
    a = r["active_control"]
    system = am.load_system(DEFAULT)
    T0, band = a["torque_nm"], tuple(a["band_hz"])
    lines = _lines(r)
    # the bound: the least-squares optimum within the device limits, which is the sinusoidal optimum
    f = np.linspace(*band, 801)
    ref = am.optimal_sinusoidal_input(system, f, objective=FOUR, torque_nm=T0,
                                      static_torque_nm=r["settings"]["static_torque_nm"])
    assert lines["bound within the limits"]["reduction_db"] == pytest.approx(ref.reduction_db_band, abs=1e-9)
    assert a["unconstrained"]["reduction_db"] > ref.reduction_db_band  # the limits cost something here
    assert a["unconstrained"]["violations"], "the unconstrained optimum breaks the stroke limit: said in words"
    # every feedback controller: its line is its discrete implementation on the sampled loop, as the design's own
    # evaluation judges it (the same figure: 1e-9 dB of round-off), and the continuous design beside it (the
    # line's details) is its own interconnection with the plant it was designed for, through its sensors
    for d in default_study.design_results:
        ln = lines[d.name]
        assert ln["details"]["loop"] == "sampled"
        assert ln["reduction_db"] == pytest.approx(d.evaluate().band_reduction_db[band], abs=1e-9), d.name
        if "T" in d.controller.input_labels:
            continue  # the 2-DOF controller measures the torque, a plant input: checked in test_feedforward
        ref = _band_reduction(system, d.controller, FOUR, band, T0, d.generalized_plant.sensors,
                              plant=d.generalized_plant.plant)
        # two realizations of one closed loop (interconnect against the evaluation's balanced loop): 2e-3 dB
        assert ln["details"]["continuous_reduction_db"] == pytest.approx(ref, abs=2e-3), d.name


def test_results_keep_the_spectra_the_plots_show(default_study):
    r = default_study.results
    system = am.load_system(DEFAULT)
    sp = r["frf"]["spectra"]
    f = np.array(sp["f_hz"])
    H = np.array(sp["direct_n"]["re"]) + 1j * np.array(sp["direct_n"]["im"])
    ref = np.asarray(system.frf(f, outputs=r["frf"]["outputs"], inputs=["T"], method="direct").frdata)[:, 0, :]
    # The study's own evaluations on the same grid, through JSON (repr: exact): round-off of the scaling and
    # the sums only, a few ulp (1e-12 is 4.5e3 eps).
    np.testing.assert_allclose(H, ref * r["settings"]["torque_nm"], rtol=1e-12)
    rss = np.sqrt(np.sum(np.abs(H[:3]) ** 2, axis=0))
    np.testing.assert_allclose(sp["per_mount_rss_direct_n"]["engine"], rss, rtol=1e-12)
    dec = system.decoupling(f)  # the same again; the TRA share is a ratio of quadratic forms: 1e-10
    np.testing.assert_allclose(r["decoupling"]["response"]["tra_share_percent"], dec.tra_share, rtol=1e-10)
    # the active-control figure's curves: passive from the plant, each controller's ratio to it, strokes
    a = r["active_control"]
    T0 = a["torque_nm"]
    passive = a["lines"][0]["spectra"]
    fw = np.array(passive["f_hz"])
    Hp = np.asarray(system.frf(fw, outputs=FOUR, inputs=["T"], method="direct").frdata)[:, 0, :] * T0
    np.testing.assert_allclose(passive["cost_n2"], np.sum(np.abs(Hp) ** 2, axis=0), rtol=1e-10)  # as above
    for ln in a["lines"][1:]:
        sp = ln["spectra"]
        assert len(sp["cost_n2"]) == len(sp["f_hz"]) and set(sp["stroke_m"]) == {"engine_u"}
        # the judged peak comes from its own grid, which need not hold the plotted points: a grid of spacing
        # df misses a resonant peak by about (Q df / f)^2 / 8 of it; 1e-3 covers Q df / f up to 0.09
        assert np.max(sp["stroke_m"]["engine_u"]) <= ln["peak_stroke_m"]["engine_u"] * (1 + 1e-3)
        if ln["kind"] == "controller":
            # 10 log10 of the same ratio: round-off of 10 / ln 10 x a few eps, 1e-14 dB; atol 1e-9 dB
            np.testing.assert_allclose(sp["amplification_db"],
                                       10 * np.log10(np.array(sp["cost_n2"]) / np.array(passive["cost_n2"])),
                                       atol=1e-9)
            # the judged worst amplification (refined grid) is at least what the plotted grid shows
            assert ln["worst_amplification_db"] >= np.max(sp["amplification_db"]) - 1e-9


def test_engine_orders_follow_the_engine_and_the_plant(default_study):

    r = default_study.results
    e = r["engine_orders"]
    system = am.load_system(DEFAULT)
    engine = am.active.inline_four()
    rpm = np.array(e["rpm"])
    assert rpm[0] == 600.0 and rpm[-1] == 6000.0 and e["objective"] == FOUR
    for o in e["orders"]:
        f = o["order"] * rpm / 60
        H = np.asarray(system.frf(f, outputs=FOUR, inputs=["T"], method="direct").frdata)[:, 0, :]
        H = H * engine.amplitude_nm(o["order"], rpm)
        # the study's own evaluation of the same forces: round-off only (1e-9 also covers the order amplitudes)
        np.testing.assert_allclose(o["lines"]["passive"]["cost_n2"], np.sum(np.abs(H) ** 2, axis=0), rtol=1e-9)
        bound = np.array(o["lines"]["bound within the limits"]["cost_n2"])
        # the converged FxLMS (stroke projected) is the stroke-limited bound; here no other limit binds
        np.testing.assert_allclose(o["lines"]["FxLMS (converged)"]["cost_n2"], bound, rtol=1e-6)
        for name, ln in o["lines"].items():
            assert np.all(np.array(ln["cost_n2"]) >= bound * (1 - 1e-9)), name  # nothing beats the bound
        cyc = np.array(o["convergence_cycles"], float)
        assert np.all(np.isfinite(cyc)) and np.all(cyc >= 0)
    # a controller closed at the order frequency: the same forces as the design's own evaluation of its sampled
    # loop at those frequencies, scaled by the engine's order torque (the order sweep judges the design as built)
    d = next(d for d in default_study.design_results if d.name == "powertrain H-infinity, two degrees of freedom")
    f = 2.0 * rpm / 60
    ev = d.evaluate(f_hz=f, outputs=FOUR, inputs=["T"], input_amplitude={"T": 1.0})
    Hcl = ev.closed_loop[:, 0, :] * engine.amplitude_nm(2.0, rpm)
    # the same loop on the same frequencies, through JSON (repr: exact): round-off of the scaling
    np.testing.assert_allclose(e["orders"][0]["lines"]["powertrain H-infinity, two degrees of freedom"]["cost_n2"],
                               np.sum(np.abs(Hcl) ** 2, axis=0), rtol=1e-9)


def test_figures_draw_every_line_they_name_inside_their_axes(default_study):
    # legends name only lines drawn, no two lines share a style, and no axis hides a curve
    import matplotlib.pyplot as plt

    from activemount.active.comparison import compare_active_control, compare_engine_orders

    system = am.load_system(DEFAULT)
    designs = default_study.design_results
    active = compare_active_control(system, designs, objective=FOUR, band_hz=(15.0, 50.0), static_torque_nm=150.0)
    orders = compare_engine_orders(system, am.active.inline_four(), np.linspace(600, 6000, 28), designs,
                                   objective=FOUR, static_torque_nm=150.0)
    for fig, names in ((active.plot(), [ln.name for ln in active.lines]),
                       (orders.plot(), list(orders.orders[0]["lines"]))):
        axes = fig.axes
        handles, labels = axes[0].get_legend_handles_labels()
        if not labels:
            handles, labels = fig.legends[0].legend_handles, [t.get_text() for t in fig.legends[0].get_texts()]
        assert [lab.split(" (= ")[0] for lab in labels] == names
        styles = [(h.get_color(), str(h.get_linestyle()), h.get_linewidth()) for h in handles]
        assert len(set(styles)) == len(styles), "two lines look the same"
        for ax in axes:
            lo, hi = ax.get_ylim()
            for line in ax.get_lines():
                y = np.asarray(line.get_ydata(), float)
                y = y[np.isfinite(y)]
                if y.size:  # a curve on the limit: matplotlib's margin arithmetic, a few ulp; 1e-9 relative
                    assert lo <= y.min() + 1e-9 * abs(y.min()) and y.max() <= hi + 1e-9 * abs(y.max()), ax.get_ylabel()
        plt.close(fig)


def test_distinct_controllers_are_kept_apart(default_study):
    # The retuned H2 and LQG designs have different weights: different controllers, one row and one line each.
    r = default_study.results
    assert len(default_study.design_results) == len(r["controllers"]) == 4
    assert all(c["same_as"] == [] for c in r["controllers"])
    assert [ln["name"] for ln in r["active_control"]["lines"][2:]] == [c["name"] for c in r["controllers"]]
    w = 2j * np.pi * np.geomspace(1.0, 200.0, 50)
    lqg = next(d for d in default_study.design_results if d.norm == "lqg")
    h2d = next(d for d in default_study.design_results if d.name == "powertrain H2")
    a, b = np.asarray(lqg.controller(w)).ravel(), np.asarray(h2d.controller(w)).ravel()
    assert np.max(np.abs(a - b)) > 1e-2 * np.max(np.abs(b))  # different weights: O(1) apart, far above round-off


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_identical_designs_are_designed_once_merged_and_said_so(tmp_path, monkeypatch):
    import activemount.study as study
    from activemount.io import design as design_io

    # the same design content under two names: one synthesis, one line and one row, both names in the report
    text = (REPO / "designs" / "powertrain_hinf.toml").read_text().replace("../systems/", f"{REPO}/systems/")
    (tmp_path / "a.toml").write_text(text)
    renamed = text.replace('name = "powertrain H-infinity, two degrees of freedom"', 'name = "the same, renamed"')
    assert renamed != text
    (tmp_path / "b.toml").write_text(renamed)
    calls = []
    run = design_io.Design.run
    monkeypatch.setattr(design_io.Design, "run", lambda self, *a, **k: calls.append(self.name) or run(self, *a, **k))
    monkeypatch.setattr(study, "_DESIGN_CACHE", {})
    res = run_study(DEFAULT, tmp_path / "s", designs=[tmp_path / "a.toml", tmp_path / "b.toml"], quiet=True)
    # the second design has the same content: not synthesised again
    assert calls == ["powertrain H-infinity, two degrees of freedom"]
    (c,) = res.results["controllers"]
    assert c["same_as"] == c["same_content"] == ["the same, renamed"]
    names = [ln["name"] for ln in res.results["active_control"]["lines"]]
    assert names == ["passive", "bound within the limits", "powertrain H-infinity, two degrees of freedom"]
    md = (res.out_dir / "report.md").read_text()
    assert "the same, renamed has the same design content as powertrain H-infinity, two degrees of freedom" in md
    assert "| powertrain H-infinity, two degrees of freedom = the same, renamed |" in md
    # a later study of the same system in this process reuses the design; another plant does not
    run_study(DEFAULT, tmp_path / "t", designs=[tmp_path / "a.toml"], quiet=True)
    assert len(calls) == 1
    run_study(_softer_front(tmp_path), tmp_path / "u", designs=[tmp_path / "a.toml"], quiet=True)
    assert len(calls) == 2


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_generic_designs_judge_every_transmitted_force_over_the_default_band(tmp_path):
    # an active mount no shipped design names: generic designs, whose objective is every transmitted force
    text = DEFAULT.read_text().replace('name = "engine"', 'name = "motor"', 1)
    assert text != DEFAULT.read_text()
    (tmp_path / "motor.toml").write_text(text)
    r = run_study(tmp_path / "motor.toml", tmp_path / "s", quiet=True).results
    a = r["active_control"]
    assert r["designs"]["source"] == "generic"
    assert a["objective"] == am.active.force_outputs(am.load_system(tmp_path / "motor.toml"))
    assert len(a["objective"]) == 12
    assert a["band_hz"] == [5.0, 50.0] and a["band_source"] == "default"
    assert [ln["kind"] for ln in a["lines"]].count("controller") == len(r["controllers"]) >= 1
    assert r["engine_orders"]["objective"] == a["objective"]


@pytest.mark.slow
def test_band_and_objective_are_stated_and_follow_the_options(tmp_path):
    # --band-hz given: every line on that band, said so; the objective stays the designs'
    r = run_study(DEFAULT, tmp_path / "g", band_hz=(20.0, 40.0), designs=[REPO / "designs" / "powertrain_h2.toml"],
                  quiet=True).results
    a = r["active_control"]
    assert a["band_hz"] == [20.0, 40.0] and a["band_source"] == "given" and a["objective"] == FOUR
    assert r["settings"]["band_hz"] == [20.0, 40.0]
    md = (tmp_path / "g" / "report.md").read_text()
    assert "the band 20-40 Hz (given with --band-hz)" in md
    assert "the objective is the sum of |F|^2 over engine_Fr, transmission_Fr, front_Fq, rear_Fq" in md


def test_report_has_what_a_mounting_system_designer_needs(default_study):
    md = (default_study.out_dir / "report.md").read_text()
    for needle in ("## Mounts", "## Static deflection", "## Requirements", "Eigensolutions", "TRA direction",
                   "Transmitted forces", "Active control", "achieved norm", "Default rule:",
                   "active-hydraulic (active_mount_D)"):
        assert needle in md, needle
    # the pitch mode's move from static rates to the complex mode is explained with its numbers
    r = default_study.results
    shift = next(n for n in r["notes"] if n["topic"] == "frequency shift")
    v = shift["values"]
    assert v["dominant_dof"] == "ry" and v["element"] == "engine_r"
    assert v["static_rates_hz"] == pytest.approx(r["modes"]["real"]["modes"][5]["natural_frequency_hz"])
    assert abs(v["real_at_complex_rates_hz"] - v["complex_hz"]) < 0.01 * v["complex_hz"]
    assert f"{v['static_rates_hz']:.1f} Hz with static rates but {v['complex_hz']:.1f} Hz" in md
    neg = [n for n in r["notes"] if n["topic"] == "negative kinetic energy"]
    assert neg and all(n["values"]["own_term_percent"] >= 0 for n in neg)
    html = (default_study.out_dir / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 5 and "<table>" in html
    assert not re.search(r'src="(?!data:)', html), "the HTML must be self-contained"


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


@pytest.mark.timeout(180)
def test_html_renders_in_headless_chromium(default_study, tmp_path):
    exe = _chromium()
    if exe is None:
        if os.environ.get("ACTIVEMOUNT_REQUIRE_CHROMIUM"):
            pytest.fail("chromium is required (ACTIVEMOUNT_REQUIRE_CHROMIUM is set) but not installed")
        pytest.skip("chromium not installed (.ci/run installs Debian's chromium)")
    shot = tmp_path / "shot.png"
    html = (default_study.out_dir / "report.html").resolve()
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr", "--v=0",
           "--window-size=1200,1600", f"--screenshot={shot}", html.as_uri()]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=150)
    assert r.returncode == 0, r.stderr[-2000:]
    console_errors = [ln for ln in r.stderr.splitlines() if "CONSOLE" in ln and ("ERROR" in ln or "Uncaught" in ln)]
    assert not console_errors, console_errors
    import matplotlib.image

    img = matplotlib.image.imread(shot)
    assert img.shape[0] > 500 and img.shape[1] > 500
    gray = img[..., :3].mean(axis=2)
    assert gray.std() > 0.05, "screenshot is blank"
    assert (gray < 0.5).mean() > 0.01, "no dark pixels (text, plots) on the page"


def test_cli_study_user_system_without_active_mount(tmp_path, capsys):
    rc, _out, err = run_cli(capsys, "study", str(REPO / "systems" / "pendulum_3mount.toml"), "--out",
                           str(tmp_path / "s"), "--quiet")
    assert rc == 0, err
    data = json.loads((tmp_path / "s" / "results.json").read_text())
    assert data["active_control"] is None and data["controllers"] == []
    assert data["designs"]["source"] == "none" and data["settings"]["band_source"] == "default"
    assert "active_control.png" not in data["files"] and "engine_orders.png" in data["files"]
    o2, _o4 = data["engine_orders"]["orders"]
    assert list(o2["lines"]) == ["passive"] and o2["convergence_cycles"] == []
    md = (tmp_path / "s" / "report.md").read_text()
    assert "The system has no active mount." in md and "## Engine orders" in md


@pytest.mark.parametrize("content, match", [b[1:] for b in BAD[:6]], ids=[b[0] for b in BAD[:6]])
def test_bad_user_system_fails_before_work(tmp_path, capsys, content, match):
    p = tmp_path / "bad.toml"
    p.write_text(content)
    out = tmp_path / "out"
    rc, _stdout, err = run_cli(capsys, "study", str(p), "--out", str(out), "--quiet")
    assert rc == 2 and err.count("\n") == 1 and re.search(match, err), err
    assert not out.exists(), "no work (not even the output folder) before the file is validated"


def test_default_designs_measure_the_active_axis_force_for_any_mount_name():
    # Mount names may contain underscores: the measurement must still be that mount's force
    # along its active axis (a plant output), not a name cut at the first underscore.
    import dataclasses

    from activemount.study import default_design_specs

    s = am.load_system(DEFAULT)
    s = dataclasses.replace(s, mounts=(dataclasses.replace(s.mounts[0], name="engine_right"),) + s.mounts[1:])
    (u, e), = s.active_inputs
    assert s.element_names[e] == "engine_right_r"
    for _, _, spec in default_design_specs(s, (5.0, 50.0)):
        assert spec["y"] == ["engine_right_Fr"] and spec["u"] == [u]
        assert set(spec["y"]) <= set(s.plant().output_labels)


def test_frf_grid_must_cover_the_band(tmp_path):
    with pytest.raises(am.errors.ParameterError, match=r"'f_max_hz' = 40 .*>= 50"):
        run_study(out_dir=tmp_path / "s", quiet=True, f_max_hz=40.0)
    assert not (tmp_path / "s").exists()


# ----------------------------------------------------------------- designs follow the system studied
def _softer_front(tmp_path):
    text = DEFAULT.read_text().replace("stiffness = [80e3, 80e3, 100e3]", "stiffness = [50e3, 50e3, 60e3]", 1)
    assert text != DEFAULT.read_text()
    p = tmp_path / "softer_front.toml"
    p.write_text(text)
    return p


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_design_file_is_synthesised_on_the_system_given(tmp_path):
    # The shipped H-infinity design was written for the default system; studied with a softer front mount,
    # the controlled curve must follow the softer system (roll peak lower), not the design file's own system.
    soft = _softer_front(tmp_path)
    res = run_study(soft, tmp_path / "s", designs=[REPO / "designs" / "powertrain_hinf.toml"], quiet=True)
    r = res.results
    system = am.load_system(soft)
    roll_soft = system.modes().natural_frequency_hz[system.modes().roll_mode]
    roll_default = am.load_system(DEFAULT).modes().natural_frequency_hz[0]
    assert roll_default - roll_soft > 0.5
    (d,) = res.design_results
    # designed on the softer plant: the physical plant of its implementation is that system's plant, and the
    # plant the synthesis saw is that plant with the implementation's delay approximation (its states last)
    A = np.asarray(system.plant().A)
    np.testing.assert_array_equal(np.asarray(d.implementation_result.plant.A), A)
    np.testing.assert_array_equal(np.asarray(d.generalized_plant.plant.A)[: A.shape[0], : A.shape[0]], A)
    passive_line, _bound, line = r["active_control"]["lines"]
    f = np.array(line["spectra"]["f_hz"])
    passive = np.array(passive_line["spectra"]["cost_n2"])
    controlled = np.array(line["spectra"]["cost_n2"])
    low = f < 12.0
    f_peak_passive, f_peak_controlled = f[low][np.argmax(passive[low])], f[low][np.argmax(controlled[low])]
    assert abs(f_peak_passive - roll_soft) < 0.3
    assert abs(f_peak_controlled - f_peak_passive) < 0.3 and abs(f_peak_controlled - roll_default) > 0.5
    assert r["designs"]["source"] == "files"
    assert "powertrain_hinf.toml, written for system file powertrain_1active_3passive.toml): its weights and " \
        "signals applied to" in r["designs"]["notes"][0]
    md = (res.out_dir / "report.md").read_text()
    assert "the controller synthesised on" in md


def test_design_that_does_not_fit_the_system_is_a_clear_error(tmp_path, capsys):
    out = tmp_path / "s"
    rc, _o, err = run_cli(capsys, "study", str(REPO / "systems" / "pendulum_3mount.toml"), "--design",
                          str(REPO / "designs" / "powertrain_hinf.toml"), "--out", str(out), "--quiet")
    assert rc == 2 and err.count("\n") == 1, err
    assert "cannot be applied to the system pendulum_3mount" in err and "'engine_u' (u)" in err
    assert not out.exists()
    rc, _o, err = run_cli(capsys, "study", "--design", str(REPO / "designs" / "sdof_hinf.toml"), "--out", str(out),
                          "--quiet")
    assert rc == 2 and "not a mounting system" in err and not out.exists()


def _comparable(data):
    """A study's results without what legitimately differs between runs (ids, paths, timings)."""
    data = json.loads(json.dumps(data))
    for k in ("run_id", "file_sha256"):
        data.pop(k)
    for k in ("file", "shipped", "installed_copy", "file_note"):  # which file, and where it came from
        data["system"].pop(k)
    if data["requirements"] is not None:
        data["requirements"].pop("source")  # the system file's path: its requirements are in it
    for c in data["controllers"]:
        c.pop("solve_time_s")
        c.pop("info", None)
    return data


#: Sections recomputed by long float recursions (the Monte Carlo's solves, the load check's 2400-step sampled
#: simulation): a different BLAS path (thread count) in an earlier test's process changes their last bits;
#: 1e-9 relative is far above that round-off and far below any figure they print.
ROUND_OFF_SECTIONS = ("/robustness", "/load_check")


def _differences(x, y, path=""):
    """Paths (and the two values) where two JSON-like trees differ (floats of ROUND_OFF_SECTIONS to 1e-9)."""
    if isinstance(x, dict) and isinstance(y, dict):
        return [d for k in sorted(set(x) | set(y), key=str) for d in _differences(x.get(k), y.get(k), f"{path}/{k}")]
    if isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
        return [d for i, (p, q) in enumerate(zip(x, y)) for d in _differences(p, q, f"{path}[{i}]")]
    if (isinstance(x, float) and isinstance(y, float) and path.startswith(ROUND_OFF_SECTIONS)
            and x == pytest.approx(y, rel=1e-9, abs=1e-300)):  # the reason: ROUND_OFF_SECTIONS
        return []
    return [] if x == y else [f"{path}: {str(x)[:60]} != {str(y)[:60]}"]


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_the_same_system_named_three_ways_gives_the_same_study(default_study, tmp_path, monkeypatch):
    import activemount.study as study

    # default, the repository path, an unchanged copy elsewhere: one rule for the designs, the same study
    copy = tmp_path / "elsewhere" / "my_powertrain.toml"
    copy.parent.mkdir()
    copy.write_text(DEFAULT.read_text())
    monkeypatch.setattr(study, "_DESIGN_CACHE", {})  # each study synthesises its own controllers
    by_path = run_study(DEFAULT, tmp_path / "a", quiet=True).results
    monkeypatch.setattr(study, "_DESIGN_CACHE", {})
    by_copy = run_study(copy, tmp_path / "b", quiet=True).results
    a, b, c = _comparable(default_study.results), _comparable(by_path), _comparable(by_copy)
    assert a["designs"]["source"] == b["designs"]["source"] == c["designs"]["source"] == "shipped"
    c["system"]["name"] = a["system"]["name"]  # the copy is named after its file
    c["designs"]["notes"] = [n.replace("my_powertrain", a["system"]["name"]) for n in c["designs"]["notes"]]
    diffs = _differences(a, b)
    assert not diffs, "; ".join(diffs[:12])
    c = json.loads(json.dumps(c, sort_keys=True).replace("my_powertrain", a["system"]["name"]))
    diffs = _differences(a, c)
    assert not diffs, "; ".join(diffs[:12])


# ----------------------------------------------------------------- requirements
REQUIREMENTS = """
[static]
torque_nm = 150.0

[[requirements]]
quantity = "frequency"
mode = "z"
lower = 5.0
upper = 7.0

[[requirements]]
quantity = "frequency"
mode = "roll"
lower = 7.0
upper = 10.0

[[requirements]]
quantity = "tra_angle"
upper = 10.0

[[requirements]]
quantity = "static_deflection"
upper = 8.0

[[requirements]]
quantity = "damping_ratio"
mode = "ry"
lower = 0.05
"""


@pytest.mark.timeout(300)
def test_requirements_file_is_checked_with_pass_and_fail(tmp_path, capsys):
    req = tmp_path / "req.toml"
    req.write_text(REQUIREMENTS)
    rc, out, err = run_cli(capsys, "study", str(REPO / "systems" / "transverse_4mount.toml"), "--requirements",
                           str(req), "--out", str(tmp_path / "s"), "--quiet")
    assert rc == 0, err
    data = json.loads((tmp_path / "s" / "results.json").read_text())
    checks = {c["key"]: c for c in data["requirements"]["checks"]}
    system = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    real, cplx = system.modes("real"), system.modes("complex")
    z = int(np.argmax(real.ked[2]))
    # the study's own eigensolution through JSON (repr: exact): 1e-12 (4.5e3 eps) for the summation order
    assert checks["frequency[z]"]["value_static"] == pytest.approx(real.natural_frequency_hz[z], rel=1e-12)
    assert checks["frequency[z]"]["pass_static"] is bool(5.0 <= real.natural_frequency_hz[z] <= 7.0)
    assert checks["tra_angle"]["value_complex"] == pytest.approx(cplx.tra_alignment_deg, rel=1e-12)
    assert checks["damping_ratio[ry]"]["value_static"] is None and checks["damping_ratio[ry]"]["pass_static"] is None
    assert data["settings"]["static_torque_nm"] == 150.0
    assert "requirements:" in out and "of 5 met" in out
    md = (tmp_path / "s" / "report.md").read_text()
    assert "| 5 <= frequency of mode z <= 7 Hz |" in md and ("FAIL" in md or "pass" in md)


@pytest.mark.slow
@pytest.mark.timeout(300)
@pytest.mark.parametrize("starts", [1, 2])
def test_optimised_system_file_is_studied_against_the_optimisation_constraints(tmp_path, capsys, starts):
    # optimize --system-out writes the constraints as the file's requirements; the study judges them on the real
    # modes with static rates and on the complex modes, and the optimiser judges its best layout the same way:
    # the two agree on every constraint, and the optimiser calls the layout feasible exactly when the study finds
    # every requirement met.  (One start ends infeasible, two find a feasible layout: both verdicts are tested.)
    sysfile = tmp_path / "optimised.toml"
    rc_opt, out, err = run_cli(capsys, "optimize", str(REPO / "designs" / "layout_optimisation.toml"), "--starts",
                               str(starts), "--json", "--system-out", str(sysfile))
    opt = json.loads(out)
    assert rc_opt == (0 if opt["feasible"] else 1), err
    assert opt["feasible"] == (starts == 2)
    rc, out, err = run_cli(capsys, "study", str(sysfile), "--out", str(tmp_path / "s"), "--quiet")
    assert rc == 0, err
    data = json.loads((tmp_path / "s" / "results.json").read_text())
    checks = {c["key"]: c for c in data["requirements"]["checks"]}
    judged = {c["key"]: c for c in opt["study_basis"]["checks"]}
    assert set(checks) == set(opt["constraints"]) == set(judged)
    for key, value in opt["constraints"].items():
        # static rates: the batched engine (optimiser) against single-system modes (study), two computations
        # of one eigenproblem: round-off of the eigensolvers and the FD-free evaluation, far below 1e-6
        assert checks[key]["value_static"] == pytest.approx(value, rel=1e-6, abs=1e-9), key
        # the study's basis: the same checks on the layout in memory and on the file read back (floats written
        # with repr, so the file is the same layout): equal to round-off
        for v in ("value_static", "value_complex"):
            assert checks[key][v] == pytest.approx(judged[key][v], rel=1e-9, abs=1e-12), (key, v)
        assert (checks[key]["pass_static"], checks[key]["pass_complex"]) == \
            (judged[key]["pass_static"], judged[key]["pass_complex"]), key
    met = sum(c["pass_static"] is not False and c["pass_complex"] is not False for c in checks.values())
    assert f"requirements: {met} of {len(checks)} met" in out
    assert opt["feasible"] == (met == len(checks)) == data["requirements"]["passed"]
    if not opt["feasible"] and not opt["violations"]:
        assert "as activemount study judges it" in opt["message"]
    assert data["settings"]["static_torque_nm"] == 150.0


def test_a_study_completes_where_a_note_has_no_real_modes(tmp_path):
    # The layout's engine-bounce complex mode lies where Mount D's storage stiffness is negative (the
    # assessment test builds it and checks that): no real modes exist there; the study completes and its
    # frequency-shift note says it was skipped at that frequency and why.
    from activemount.io.system import write_system

    path = write_system(softened_transverse(), tmp_path / "soft.toml")
    res = run_study(path, tmp_path / "s", quiet=True)
    skipped = [n for n in res.results["notes"] if n["values"].get("skipped")]
    assert skipped and all(n["topic"] == "frequency shift" for n in skipped)
    f = skipped[0]["values"]["complex_hz"]
    assert f"skipped at {f:.1f} Hz" in skipped[0]["text"] and "storage stiffness" in skipped[0]["text"]
    assert f"skipped at {f:.1f} Hz" in (tmp_path / "s" / "report.md").read_text()


def test_a_failing_notes_step_becomes_a_note_but_a_bug_surfaces(monkeypatch):
    from activemount.errors import SolverError
    from activemount.study import STRICT_NOTES_ENV, _note_step

    def fails(*args):
        raise SolverError("complex mode did not converge from 12.000 Hz")

    def buggy(*args):
        raise TypeError("a bug")

    monkeypatch.delenv(STRICT_NOTES_ENV, raising=False)
    (note,) = _note_step("frequency shift", fails, None)
    assert note.topic == "frequency shift" and note.values["skipped"] and note.values["step"] == "fails"
    assert "skipped" in note.text and "did not converge from 12.000 Hz" in note.text
    with pytest.raises(TypeError, match="a bug"):  # not one of the package's errors: a bug, never hidden
        _note_step("frequency shift", buggy, None)
    monkeypatch.setenv(STRICT_NOTES_ENV, "1")
    with pytest.raises(SolverError):  # the tests' setting: a failing note raises
        _note_step("frequency shift", fails, None)


# ----------------------------------------------------------------- the output folder
def test_folder_holding_other_files_is_refused_before_work(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my notes")
    rc, _o, err = run_cli(capsys, "study", str(REPO / "systems" / "pendulum_3mount.toml"), "--out", str(out),
                          "--quiet")
    assert rc == 2 and "notes.txt" in err and "which no study wrote" in err
    assert [p.name for p in out.iterdir()] == ["notes.txt"]


@pytest.mark.slow
def test_a_study_replaces_a_previous_one_completely(tmp_path):
    out = tmp_path / "s"
    first = run_study(REPO / "systems" / "transverse_4mount.toml", out, quiet=True).results
    second = run_study(REPO / "systems" / "pendulum_3mount.toml", out, quiet=True).results
    data = _manifest_holds(out)
    assert data["run_id"] == second["run_id"] != first["run_id"]
    assert data["system"]["name"] == "pendulum_3mount"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s"], "nothing left beside the folder"


def test_disk_full_names_the_path_and_keeps_the_previous_study(tmp_path, capsys, monkeypatch):
    import errno

    import activemount.plotting

    out = tmp_path / "s"
    run_study(REPO / "systems" / "pendulum_3mount.toml", out, quiet=True)
    before = _manifest_holds(out)

    def full(fig, path, dpi=130):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(activemount.plotting, "save_figure", full)
    rc, _o, err = run_cli(capsys, "study", str(REPO / "systems" / "pendulum_3mount.toml"), "--out", str(out),
                          "--quiet")
    assert rc == 2 and err.count("\n") == 1, err
    assert f"{out / 'ked.png'}: cannot write the study (No space left on device)" in err and "None" not in err
    assert _manifest_holds(out)["run_id"] == before["run_id"], "the previous study is intact"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s"], "the temporary folder is removed"


def test_unwritable_place_names_the_path(tmp_path, capsys, monkeypatch):
    import errno

    import activemount.study as study

    def denied(path, *a, **k):
        raise PermissionError(errno.EACCES, "Permission denied", str(path))

    monkeypatch.setattr(study.os, "mkdir", denied)
    rc, _o, err = run_cli(capsys, "study", str(REPO / "systems" / "pendulum_3mount.toml"), "--out",
                          str(tmp_path / "s"), "--quiet")
    assert rc == 2 and "Permission denied" in err and str(tmp_path) in err and "None" not in err


def test_a_folder_another_study_holds_is_a_clear_error(tmp_path, capsys):
    fcntl = pytest.importorskip("fcntl")
    out = tmp_path / "s"
    lock = tmp_path / ".s.lock"
    with open(lock, "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        fh.write("4242\n")
        fh.flush()
        rc, _o, err = run_cli(capsys, "study", str(REPO / "systems" / "pendulum_3mount.toml"), "--out", str(out),
                              "--quiet")
    assert rc == 2 and err.count("\n") == 1
    assert f"{out}: another study (pid 4242) is writing this folder" in err
    assert not out.exists()


def _study_process(out, system="powertrain_1active_3passive"):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.Popen([os.sys.executable, "-m", "activemount", "study", system, "--out", str(out), "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_two_concurrent_studies_into_one_folder_never_mix_files(tmp_path):
    out = tmp_path / "s"
    procs = [_study_process(out), _study_process(out, "transverse_4mount")]
    results = [(p.wait(timeout=500), p.stdout.read(), p.stderr.read()) for p in procs]
    codes = sorted(rc for rc, _, _ in results)
    assert codes in ([0, 0], [0, 2]), results
    for rc, _o, err in results:
        if rc == 2:
            assert "another study (pid" in err and err.count("\n") == 1, err
    data = _manifest_holds(out)
    assert data["system"]["name"] in ("powertrain_1active_3passive", "transverse_4mount")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s"]


def _wait_for(cond, proc, timeout=300.0):
    import time

    t0 = time.monotonic()
    while not cond():
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() - t0 < timeout, "timed out"
        time.sleep(0.05)


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_a_killed_study_leaves_the_previous_result_or_nothing(tmp_path):
    import signal

    out = tmp_path / "s"
    # nothing before: a study killed while writing its files leaves no folder that looks like a study
    # (or, had it finished just before the kill, a complete one)
    p = _study_process(out)
    _wait_for(lambda: any(tmp_path.glob(f".s.tmp-{p.pid}-*/ked.png")), p)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=60)
    assert not out.exists() or _manifest_holds(out)
    shutil.rmtree(out, ignore_errors=True)
    # a previous study: intact after a kill in the middle of the next one
    run_study(REPO / "systems" / "pendulum_3mount.toml", out, quiet=True)  # also clears the killed run's leftovers
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s"]
    before = _manifest_holds(out)
    p = _study_process(out)
    _wait_for(lambda: any(tmp_path.glob(f".s.tmp-{p.pid}-*/ked.png")), p)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=60)
    after = _manifest_holds(out)  # the previous study, or the next one complete: never a mixture
    assert after["run_id"] == before["run_id"] or after["system"]["name"] == "powertrain_1active_3passive"
    # SIGTERM while it computes: the study removes its temporary folder and leaves the folder as it was
    before = after
    p = _study_process(out)
    _wait_for(lambda: any(tmp_path.glob(f".s.tmp-{p.pid}-*")), p)  # this run's, not a killed one's leftovers
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=60) == 128 + signal.SIGTERM
    assert _manifest_holds(out)["run_id"] == before["run_id"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s"], "no temporary folder or lock left"


def test_mode_assignment_margin_is_reported(default_study):
    # the complex modes' pairing with the real modes: its MAC and margin per mode, in results.json and the report
    cx = default_study.results["modes"]["complex"]
    ref = am.load_system(DEFAULT).modes()
    np.testing.assert_allclose([m["assignment_margin"] for m in cx["modes"]], ref.assignment_margin, rtol=1e-12)
    md = (default_study.out_dir / "report.md").read_text()
    assert "| MAC to real mode | margin |" in md and "Smallest margin" in md


# ----------------------------------------------------------------- which system file, named how
def _no_local_paths(folder, *paths):
    """The report, the HTML and results.json of a study folder name none of ``paths`` (absolute, resolved too)."""
    paths = [p for p in paths if len(p.resolve().parts) > 2]  # not a home folder of "/" or "/root"-like "/x"
    assert paths
    for name in ("report.md", "report.html", "results.json"):
        text = (folder / name).read_text()
        for p in paths:
            for form in {str(p), str(p.resolve())}:
                assert form not in text, f"{name} carries the local path {form}"


def test_the_default_study_names_its_file_relative_to_the_working_directory(default_study):
    sysd = default_study.results["system"]
    md = (default_study.out_dir / "report.md").read_text()
    assert sysd["shipped"] and not sysd["installed_copy"]
    assert default_study.results["requirements"]["source"] == sysd["file"]
    if Path.cwd().resolve() == REPO:  # the suite run from the checkout: the source tree's file, relative
        assert sysd["file"] == "systems/powertrain_1active_3passive.toml"
    else:  # from elsewhere: the checkout's file, named without its absolute path
        assert sysd["file"] == "<activemount source>/systems/powertrain_1active_3passive.toml"
    assert sysd["file_note"] is None and f"System file `{sysd['file']}` (shipped with activemount" in md
    _no_local_paths(default_study.out_dir, REPO)


@pytest.mark.timeout(600)
def test_a_study_of_an_edited_examples_copy_follows_the_edit(default_study, tmp_path, monkeypatch, capsys):
    # the user's workflow: an editable copy, the mass changed in it, `activemount study systems/...` there
    ratio = 1.25
    monkeypatch.chdir(tmp_path)
    rc, _out, err = run_cli(capsys, "examples", "ex")
    assert rc == 0, err
    monkeypatch.chdir(tmp_path / "ex")
    edited = Path("systems/powertrain_1active_3passive.toml")
    text = edited.read_text()
    assert text.count("mass = 139.5\n") == 1
    edited.write_text(text.replace("mass = 139.5\n", f"mass = {139.5 * ratio!r}\n"))
    rc, out, err = run_cli(capsys, "study", str(edited), "--out", "s", "--quiet")
    assert rc == 0, err
    assert out.splitlines()[0] == "powertrain_1active_3passive: study written to s/"
    assert out.splitlines()[1] == "  system file systems/powertrain_1active_3passive.toml"
    assert "  s/report.html" in out.splitlines() and str(tmp_path) not in out
    data = json.loads(Path("s/results.json").read_text())
    sysd = data["system"]
    assert sysd["file"] == "systems/powertrain_1active_3passive.toml" and not sysd["shipped"]
    assert not sysd["installed_copy"] and sysd["mass_kg"] == 139.5 * ratio
    # static deflection of a linear system: the weight case scales with the mass, the torque's part does not.
    # Two solves with one stiffness matrix: round-off of eps cond(K) (cond(K) < 1e4 for this layout) relative,
    # so 1e-9 leaves a wide margin; the absolute 1e-15 m covers deflections that are zero by symmetry.
    new = {c["name"]: c for c in data["static_deflection"]["cases"]}
    old = {c["name"]: c for c in default_study.results["static_deflection"]["cases"]}
    for n, o in zip(new["weight"]["per_mount"], old["weight"]["per_mount"]):
        np.testing.assert_allclose(n["deflection_m"], ratio * np.array(o["deflection_m"]), rtol=1e-9, atol=1e-15)
    for n, o, w in zip(new["weight + torque"]["per_mount"], old["weight + torque"]["per_mount"],
                       old["weight"]["per_mount"]):
        np.testing.assert_allclose(n["deflection_m"], np.array(o["deflection_m"]) + (ratio - 1) * np.array(
            w["deflection_m"]), rtol=1e-9, atol=1e-15)  # the same two solves with one K, as above
    assert new["weight"]["largest_deflection_m"] == pytest.approx(ratio * old["weight"]["largest_deflection_m"],
                                                                 rel=1e-9)  # as above
    md = Path("s/report.md").read_text()
    assert "System file `systems/powertrain_1active_3passive.toml`" in md
    assert f"powertrain {139.5 * ratio:g} kg" in md
    assert "<code>systems/powertrain_1active_3passive.toml</code>" in Path("s/report.html").read_text()
    _no_local_paths(Path("s"), tmp_path, Path.home())


@pytest.mark.timeout(600)
def test_a_study_of_the_installed_copy_says_so_and_how_to_edit(default_study, tmp_path, monkeypatch, capsys):
    jsonschema = pytest.importorskip("jsonschema")
    pkg = installed_package(tmp_path, monkeypatch)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)  # no systems/ here: the default is the installed package's copy
    rc, out, err = run_cli(capsys, "study", "--out", "s", "--quiet")
    assert rc == 0, err
    note = ("this is the installed package's copy of systems/powertrain_1active_3passive.toml; run `activemount "
            "examples DIR` for an editable copy")
    assert out.splitlines()[1] == f"  system file <installed activemount>/systems/powertrain_1active_3passive.toml " \
        f"({note})"
    data = json.loads(Path("s/results.json").read_text())
    jsonschema.validate(data, json.loads(SCHEMA_PATH.read_text()))
    sysd = data["system"]
    assert sysd["installed_copy"] and sysd["shipped"] and sysd["file_note"] == note
    assert sysd["file"] == data["requirements"]["source"] == \
        "<installed activemount>/systems/powertrain_1active_3passive.toml"
    md = Path("s/report.md").read_text()
    assert f"System file `<installed activemount>/systems/powertrain_1active_3passive.toml` (shipped with " \
        f"activemount; {note})" in md
    assert "&lt;installed activemount&gt;/systems/powertrain_1active_3passive.toml" in \
        Path("s/report.html").read_text()
    _no_local_paths(Path("s"), pkg, tmp_path, Path.home())
    assert str(pkg) not in out and str(tmp_path) not in out
    # the same physics as the checkout's file
    assert data["static_deflection"] == default_study.results["static_deflection"]


def test_the_stroke_limit_keeps_one_name_from_the_system_file_to_the_report(tmp_path):
    # the system file's stroke_limit_m is the actuator's, the limits', every comparison line's and the report's
    from activemount.active import compare_active_control
    from activemount.report import _limit_words, _strokes

    text = DEFAULT.read_text().replace('preset = "active_mount_D"\n',
                                       'preset = "active_mount_D"\nactuator = {stroke_limit_m = 0.7e-3}\n', 1)
    path = tmp_path / "system.toml"
    path.write_text(text)
    system = am.load_system(path)
    element = system.elements[dict(system.active_inputs)["engine_u"]]
    assert element.stroke_limit_m == element.actuator.stroke_limit_m == 0.7e-3  # exact: the value of the file
    comparison = compare_active_control(system, [], objective=FOUR, band_hz=(15.0, 50.0)).to_dict()
    assert [lim["stroke_limit_m"] for lim in comparison["limits"]] == [0.7e-3]  # exact, as above
    bound = next(ln for ln in comparison["lines"] if ln["kind"] == "bound")
    assert bound["stroke_limit_m"] == {"engine_u": 0.7e-3}  # exact, as above
    assert "engine_u: stroke 0.7 mm" in _limit_words(comparison["limits"])
    assert _strokes(bound).endswith("/ 0.7")  # the table cell: peak stroke / stroke limit, mm
