"""Per-path honesty: every line's change of each force of the objective, the notes where a path gets worse
while the sum improves, and caps on single paths in the bound."""

import types
import warnings

import numpy as np
import pytest

import activemount as am
from activemount.active.comparison import PATH_WORSE_DB, compare_active_control, path_notes
from activemount.active.optimum import _solve_capped
from activemount.errors import ParameterError, SystemFileError
from activemount.io.design import load_design
from activemount.study import _objective_terms, run_study

from helpers import REPO

SYSTEM = REPO / "systems" / "powertrain_1active_3passive.toml"
FOUR = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]
BAND = (15.0, 50.0)
T0, STATIC = 100.0, 150.0


@pytest.fixture(scope="module")
def system():
    return am.load_system(SYSTEM)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    return run_study(out_dir=tmp_path_factory.mktemp("paths") / "study", quiet=True)


@pytest.fixture(scope="module")
def bound_only(system):
    """Passive and the bound on the shipped objective, no controller (the bound's figures alone)."""
    return compare_active_control(system, [], objective=FOUR, band_hz=BAND, torque_nm=T0, static_torque_nm=STATIC)


def _forces(system, f, u):
    """Forces (N) of the objective for the torque and the command ``u`` on ``f``, from the plant's FRF."""
    H = np.asarray(system.frf(f, outputs=FOUR, inputs=["T", "engine_u"], method="direct").frdata)
    return H[:, 0, :] * T0, H[:, 0, :] * T0 + H[:, 1, :] * u


def test_the_bounds_paths_equal_the_plant_frf_and_its_command(system, bound_only):
    f = np.linspace(*BAND, 801)
    b = am.least_squares_bound(system, f, outputs=FOUR, torque_nm=T0, static_torque_nm=STATIC)
    P, F = _forces(system, f, b.command[0])
    per = bound_only.line("bound within the limits").per_output
    for k, name in enumerate(FOUR):
        ratio = 20 * np.log10(np.abs(F[k]) / np.abs(P[k]))
        # the same grid and command; the forces through a second FRF evaluation: round-off only (1e-9 dB)
        assert per[name]["change_db"] == pytest.approx(10 * np.log10(np.sum(np.abs(P[k]) ** 2) /
                                                                     np.sum(np.abs(F[k]) ** 2)), abs=1e-9)
        assert per[name]["worst_in_band_db"] == pytest.approx(ratio.max(), abs=1e-9)
        assert per[name]["worst_in_band_hz"] == f[np.argmax(ratio)]
        assert per[name]["worst_db"] is None, "the bound is defined over the band only"


def test_the_controllers_paths_equal_their_own_interconnection(system, study):
    lines = {ln["name"]: ln for ln in study.results["active_control"]["lines"]}
    f = np.linspace(*BAND, 801)
    P = np.asarray(system.frf(f, outputs=FOUR, inputs=["T"], method="direct").frdata)[:, 0, :] * T0
    checked = 0
    for d in study.design_results:
        # the line's loop (the design's implementation on the sampled loop, through its sensors), evaluated on
        # the band's grid by the design itself; the per-path figures are aggregated here independently
        ev = d.evaluate(f_hz=f, outputs=FOUR, inputs=["T"], input_amplitude={"T": T0}, device=None)
        F = ev.closed_loop[:, 0, :]
        per = lines[d.name]["per_output"]
        for k, name in enumerate(FOUR):
            ratio = 20 * np.log10(np.abs(F[k]) / np.abs(P[k]))
            # the same loop on the same grid (the passive forces from the plant's own response): round-off
            assert per[name]["change_db"] == pytest.approx(
                10 * np.log10(np.sum(np.abs(P[k]) ** 2) / np.sum(np.abs(F[k]) ** 2)), abs=1e-9), (d.name, name)
            assert per[name]["worst_in_band_db"] == pytest.approx(ratio.max(), abs=1e-9), (d.name, name)
            assert per[name]["worst_in_band_hz"] == pytest.approx(f[np.argmax(ratio)], abs=1e-9)
            # the wide band holds the band, so its worst is at least the in-band one
            assert per[name]["worst_db"] >= per[name]["worst_in_band_db"]
        checked += 1
    assert checked >= 4


def test_the_bound_raises_the_transmission_path_near_15_db_at_29_9_hz_while_the_sum_falls(study):
    from activemount.active.comparison import PATH_WORSE_DB

    a = study.results["active_control"]
    lines = {ln["name"]: ln for ln in a["lines"]}
    bound = lines["bound within the limits"]
    v = bound["per_output"]["transmission_Fr"]
    # the peak sits between points of the 801-point grid (0.044 Hz apart); the lightly damped peak's value
    # moves by a few hundredths of a dB with the grid: 0.1 dB, and one grid step and a half in frequency
    assert v["worst_in_band_db"] == pytest.approx(14.7, abs=0.1)
    assert v["worst_in_band_hz"] == pytest.approx(29.9, abs=0.07)
    assert bound["reduction_db"] == pytest.approx(7.17, abs=0.01)  # the bound, to its printed digits
    for ln in a["lines"][1:]:
        label = "the bound" if ln["kind"] == "bound" else ln["name"]
        worse = [o for o, f in ln["per_output"].items()
                 if f["change_db"] < 0 or f["worst_in_band_db"] > PATH_WORSE_DB]
        words = [n for n in a["path_notes"] if n.startswith(label + " lowers the sum")]
        if ln["reduction_db"] > 0 and worse:  # a note exactly where a path gets worse while the sum improves
            assert len(words) == 1 and all(o in words[0] for o in worse), ln["name"]
        else:
            assert not words, ln["name"]
    assert "force moves from engine_Fr" in a["path_notes"][0]
    assert "paths.png" in study.results["files"]
    report = (study.out_dir / "report.md").read_text()
    assert "## Per path" in report and "transmission_Fr rises 14.7 dB at 29.9 Hz" in report
    assert "paths.png" in report


def test_the_engine_orders_carry_the_paths_too(study):
    e = study.results["engine_orders"]
    o2 = next(o for o in e["orders"] if o["order"] == 2)
    per = o2["per_output"]["FxLMS (converged)"]["transmission_Fr"]
    assert per["change_db"] < 0 and per["worst_in_band_db"] > PATH_WORSE_DB
    assert len(per["at_table_db"]) == len(e["table_rpm"])
    assert any(n.startswith("order 2: FxLMS (converged) lowers the sum") for n in e["path_notes"])


def _fig(change, worst, hz=30.0):
    return dict(change_db=change, worst_in_band_db=worst, worst_in_band_hz=hz, worst_db=None, worst_hz=None)


@pytest.mark.parametrize("per, reduction, expect", [
    ({"a": _fig(5.0, -1.0), "b": _fig(2.0, 0.9)}, 4.0, None),
    ({"a": _fig(5.0, -1.0), "b": _fig(0.5, 3.2, 29.9)}, 4.0, "b rises 3.2 dB at 29.9 Hz"),
    ({"a": _fig(5.0, -1.0), "b": _fig(-0.3, 0.5)}, 4.0, "b rises 0.5 dB at 30 Hz and carries 0.30 dB more force"),
    ({"a": _fig(5.0, -1.0), "b": _fig(0.5, 3.2)}, -0.2, None),
], ids=["no-path-worse", "in-band-peak", "band-energy-rises", "sum-does-not-improve"])
def test_a_note_appears_exactly_where_a_path_gets_worse_while_the_sum_improves(per, reduction, expect):
    notes = path_notes("line", reduction, per)
    if expect is None:
        assert notes == []
    else:
        assert len(notes) == 1 and expect in notes[0] and "force moves from a" in notes[0]


def test_no_note_when_every_path_is_capped_at_passive(system, bound_only):
    capped = compare_active_control(system, [], objective=FOUR, band_hz=BAND, torque_nm=T0, static_torque_nm=STATIC,
                                    caps_db={k: 0.0 for k in FOUR})
    assert capped.path_notes == []
    assert bound_only.path_notes and "transmission_Fr" in bound_only.path_notes[0]
    assert capped.to_dict()["objective_caps_db"] == {k: 0.0 for k in FOUR}


@pytest.mark.parametrize("caps", [{"transmission_Fr": 0.0}, {"transmission_Fr": 6.0}, {k: 0.0 for k in FOUR},
                                  {"front_Fq": -1.0}],
                         ids=["transmission-0dB", "transmission-6dB", "all-four-0dB", "front-minus-1dB"])
def test_a_cap_holds_at_every_frequency_and_never_beats_the_uncapped_bound(system, caps):
    f = np.linspace(*BAND, 401)
    free = am.least_squares_bound(system, f, outputs=FOUR, torque_nm=T0, static_torque_nm=STATIC)
    res = am.least_squares_bound(system, f, outputs=FOUR, torque_nm=T0, static_torque_nm=STATIC, caps_db=caps)
    P, F = _forces(system, f, res.command[0])
    ok = res.feasible
    for name, cap in caps.items():
        k = FOUR.index(name)
        # one actuator: the projection onto the discs is exact to its feasibility tolerance, 1e-9 of the radius
        assert np.all(np.abs(F[k, ok]) <= 10 ** (cap / 20) * np.abs(P[k, ok]) * (1 + 1e-8)), name
    # a cap only adds a constraint; the same solver on the same grid: round-off (1e-9 dB)
    assert res.reduction_db_band <= free.reduction_db_band + 1e-9
    assert np.all(res.reduction_db[ok] <= free.reduction_db[ok] + 1e-9)
    assert res.caps_db == caps
    if caps.get("transmission_Fr") == 0.0:
        assert any("cap on transmission_Fr" in a for a in res.active_limit[0])
        assert res.reduction_db_band < free.reduction_db_band - 1.0, "the cap costs the bound here"


def test_an_unreachable_cap_is_said_in_words_and_the_uncapped_bound_kept(system):
    f = np.linspace(25.0, 35.0, 21)
    free = am.least_squares_bound(system, f, outputs=FOUR, torque_nm=T0, static_torque_nm=STATIC)
    # one actuator can cancel one path, not two at once: 40 dB less on both is out of reach
    res = am.least_squares_bound(system, f, outputs=FOUR, torque_nm=T0, static_torque_nm=STATIC,
                                 caps_db={"transmission_Fr": -40.0, "engine_Fr": -40.0})
    assert not res.feasible.all()
    assert any("meets the cap on" in n and "bound without the caps" in n for n in res.notes)
    bad = ~res.feasible
    # where the cap is dropped the same problem is solved as without it: the same command to round-off
    np.testing.assert_allclose(res.command[:, bad], free.command[:, bad], rtol=1e-9)


def test_several_actuators_take_a_cap_as_a_cone():
    rng = np.random.default_rng(3)
    H = rng.normal(size=(4, 2)) + 1j * rng.normal(size=(4, 2))
    r = rng.normal(size=4) + 1j * rng.normal(size=4)
    w = np.ones(4)
    cons = [(None, "cap on y1", r[1], H[1], 1.0 * abs(r[1]))]
    U, active, ok, note = _solve_capped(r, H, w, cons, 10.0)
    U0 = np.linalg.lstsq(H, -r, rcond=None)[0]
    assert ok and note is None
    # the cone program (Clarabel) meets its constraint to its accuracy, about 1e-7 relative; 1e-6
    assert abs(r[1] + H[1] @ U) <= abs(r[1]) * (1 + 1e-6)
    assert np.sum(np.abs(r + H @ U) ** 2) >= np.sum(np.abs(r + H @ U0) ** 2) * (1 - 1e-9)
    if abs(r[1] + H[1] @ U0) > abs(r[1]):  # the free optimum breaks the cap: it binds, on both commands
        assert active == [["cap on y1"], ["cap on y1"]]


def test_a_weighted_objective_is_the_bounds_weighted_optimum(system):
    weights = {"engine_Fr": 1.0, "transmission_Fr": 4.0, "front_Fq": 1.0, "rear_Fq": 1.0}
    c = compare_active_control(system, [], objective=weights, band_hz=BAND, torque_nm=T0, static_torque_nm=STATIC)
    ref = am.optimal_sinusoidal_input(system, np.linspace(*BAND, 801), objective=weights, torque_nm=T0,
                                      static_torque_nm=STATIC)
    # the same computation through two entry points: round-off (1e-9 dB)
    assert c.line("bound within the limits").reduction_db == pytest.approx(ref.reduction_db_band, abs=1e-9)
    assert c.to_dict()["objective_weights"] == weights


@pytest.mark.parametrize("caps, match", [
    ([("transmission_Fr", 0.0)], "must be a dict"),
    ({"engine_u": 0.0}, "names an output of the objective"),
    ({"transmission_Fr": float("nan")}, "finite number of dB"),
    ({"transmission_Fr": True}, "finite number of dB"),
    ({"transmission_Fr": 100.0}, "within \\+-60"),
], ids=["not-a-dict", "not-in-objective", "nan", "bool", "too-large"])
def test_bad_caps_are_clear_errors(system, caps, match):
    with pytest.raises(ParameterError, match=match):
        am.least_squares_bound(system, [20.0, 30.0], outputs=FOUR, torque_nm=T0, caps_db=caps)


def test_all_zero_weights_are_a_clear_error(system):
    with pytest.raises(ParameterError, match="at least one must be positive"):
        compare_active_control(system, [], objective={k: 0.0 for k in FOUR}, band_hz=BAND)


def _design_file(tmp_path, table, extra=""):
    text = (REPO / "designs" / "powertrain_h2.toml").read_text()
    text = text.replace('system = "../systems/', f'system = "{REPO.as_posix()}/systems/')
    text = text[:text.index("[objective]")] if "[objective]" in text else text
    p = tmp_path / "d.toml"
    p.write_text(extra + text + table)
    return p


@pytest.mark.parametrize("table, match", [
    ("[objective]\nlimit = 3\n", "unknown key"),
    ("[objective]\nweights = 2.0\n", "must be a table"),
    ("[objective]\nweights = { front_Fr = 1.0 }\n", "is not a force output of \\[signals\\] z"),
    ("[objective]\nweights = { engine_Fr = -1.0 }\n", "must be a finite number >= 0"),
    ("[objective]\ncaps_db = { transmission_Fr = 70.0 }\n", "within \\+-60"),
    ("[objective]\nweights = { engine_Fr = 0.0, transmission_Fr = 0.0, front_Fq = 0.0, rear_Fq = 0.0 }\n",
     "at least one force"),
], ids=["unknown-key", "not-a-table", "not-in-z", "negative-weight", "cap-too-large", "all-zero"])
def test_bad_objective_tables_name_the_file_and_the_rule(tmp_path, table, match):
    with pytest.raises(SystemFileError, match=match) as exc:
        load_design(_design_file(tmp_path, table))
    assert str(tmp_path / "d.toml") in str(exc.value)


def test_an_objective_table_and_the_deprecated_objective_key_are_told_apart(tmp_path):
    d = load_design(_design_file(tmp_path, "[objective]\ncaps_db = { transmission_Fr = 0.0 }\n"))
    assert d.comparison_objective == dict(weights={}, caps_db={"transmission_Fr": 0.0}, given=True)
    # TOML allows one of them in a file: the text is the deprecated name of norm, and still works
    p = _design_file(tmp_path, "")
    p.write_text(p.read_text().replace('norm = "h2"', 'objective = "h2"'))
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        d = load_design(p)
    assert d.norm == "h2" and any(issubclass(x.category, DeprecationWarning) for x in w)
    assert d.comparison_objective["given"] is False


def test_the_shipped_designs_say_they_judge_the_plain_sum():
    for name in ("powertrain_h2", "powertrain_h2_2dof", "powertrain_hinf", "powertrain_lqg"):
        d = load_design(REPO / "designs" / f"{name}.toml")
        assert d.comparison_objective == dict(weights={}, caps_db={}, given=True), name


def _plan(*tables):
    designs = [types.SimpleNamespace(name=f"d{i}", comparison_objective=dict(weights=w, caps_db=c, given=True))
               for i, (w, c) in enumerate(tables)]
    return types.SimpleNamespace(source="files", designs=designs)


@pytest.mark.parametrize("tables, objective, caps, words", [
    ((({}, {}), ({}, {})), FOUR, {}, "plain sum"),
    ((({}, {"transmission_Fr": 0.0}), ({}, {"transmission_Fr": 0.0})), FOUR, {"transmission_Fr": 0.0},
     "capped at transmission_Fr +0 dB"),
    ((({"front_Fq": 2.0}, {}),), {"engine_Fr": 1.0, "transmission_Fr": 1.0, "front_Fq": 2.0, "rear_Fq": 1.0}, {},
     "weights"),
    ((({}, {"transmission_Fr": 0.0}), ({}, {})), FOUR, {}, "tables differ"),
], ids=["plain", "agreed-cap", "weights", "disagree"])
def test_the_study_takes_the_objective_table_when_the_designs_agree(tables, objective, caps, words):
    terms, got_caps, how, notes = _objective_terms(_plan(*tables), FOUR)
    assert terms == objective and got_caps == caps and words in how
    assert bool(notes) == (words == "tables differ")


def test_a_study_of_a_capped_design_caps_its_bound(tmp_path, study):
    p = _design_file(tmp_path, "[objective]\ncaps_db = { transmission_Fr = 0.0 }\n")
    r = run_study(out_dir=tmp_path / "capped", designs=[p], quiet=True).results
    a = r["active_control"]
    assert a["objective_caps_db"] == {"transmission_Fr": 0.0} and a["objective_weights"] is None
    bound = next(ln for ln in a["lines"] if ln["kind"] == "bound")
    plain = next(ln for ln in study.results["active_control"]["lines"] if ln["kind"] == "bound")
    # the cap holds on the band grid to the projection's 1e-9 relative (1e-7 dB)
    assert bound["per_output"]["transmission_Fr"]["worst_in_band_db"] <= 1e-7
    assert bound["reduction_db"] < plain["reduction_db"]
    assert "cap on transmission_Fr" in bound["details"]["binding_limits"]
    assert any("exceeds the bound's cap on transmission_Fr" in n for n in a["path_notes"])
    assert "capped at transmission_Fr +0 dB" in (tmp_path / "capped" / "report.md").read_text()
