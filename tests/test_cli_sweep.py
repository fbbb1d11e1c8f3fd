"""``activemount sweep`` and ``activemount optimize`` on the shipped spec files and on bad ones."""

import json

import pytest

from activemount.cli import main

from helpers import REPO

DESIGNS = REPO / "designs"
#: optimize calls a layout feasible when each constraint holds within 1e-6 of max(|bound|, 1)
#: (Constraint.satisfied with rtol 1e-6): SLSQP may end on a bound that close, on either side.
FEASIBLE_RTOL = 1e-6


def _within(value, lower=-float("inf"), upper=float("inf")):
    """``lower <= value <= upper`` up to the feasibility tolerance of each bound."""
    lo = lower - FEASIBLE_RTOL * max(abs(lower), 1) if lower > -float("inf") else lower
    hi = upper + FEASIBLE_RTOL * max(abs(upper), 1) if upper < float("inf") else upper
    return lo <= value <= hi


def test_optimize_shipped_spec_json_and_png(tmp_path, capsys):
    png = tmp_path / "opt.png"
    frag = tmp_path / "mounts.toml"
    rc = main(["optimize", str(DESIGNS / "layout_optimisation.toml"), "--json", "--png", str(png),
               "--system-out", str(frag), "--starts", "2"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["feasible"] and not out["violations"]
    c = out["constraints"]
    assert _within(c["frequency[z]"], 5.0, 7.0) and _within(c["frequency[roll]"], 7.0, 10.0)
    assert _within(c["tra_angle"], upper=10.0) and _within(c["static_deflection"], upper=8.0)
    # (the optimum itself depends on the starts; the requirements are what must hold)
    assert 0.0 < out["goals"]["decoupling[roll]"] <= 100.0
    assert png.stat().st_size > 10_000
    # --system-out: a complete system file with every optimised value, the hydraulic axis kept
    import activemount as am

    written = am.load_system(frag)
    original = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    engine = written.mounts[0]
    # The values go through the system file (repr: the shortest text that reads back as the same float) and the
    # JSON: exact, up to the unit conversions on the way (a product or two, 1 ulp each); rel 1e-15 is ~5 ulp.
    assert engine.elements[1].k == pytest.approx(out["variables"]["engine.stiffness.q"], rel=1e-15)
    assert engine.elements[2] == original.mounts[0].elements[2]  # the hydraulic element, unchanged
    assert written.mounts[2].orientation_deg[0] == pytest.approx(out["variables"]["front.orientation.x"], rel=1e-15)
    rc = main(["modes", str(frag), "--json"])
    modes = json.loads(capsys.readouterr().out)
    assert rc == 0 and len(modes["internal_modes"]) == 1


@pytest.mark.timeout(120)
def test_optimize_pareto_spec(tmp_path, capsys):
    png = tmp_path / "pareto.png"
    rc = main(["optimize", str(DESIGNS / "layout_pareto.toml"), "--json", "--png", str(png), "--starts", "1"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and len(out["pareto"]["values"]) >= 3 and png.stat().st_size > 10_000


@pytest.mark.slow
def test_sweep_shipped_spec(tmp_path, capsys):
    png = tmp_path / "hist.png"
    rc = main(["sweep", str(DESIGNS / "robustness_sweep.toml"), "--samples", "3000", "--json", "--png", str(png)])
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert rc == 0 and out["n"] == 3000 and len(out["requirements"]) == 3
    assert all(0.0 <= r["probability"] <= 1.0 for r in out["requirements"])
    assert "transmitted_force[26.7Hz]" in out["quantities"]
    assert "1/1 chunks" in cap.err  # the progress bar (chunk_size 10000 in the file)
    assert png.stat().st_size > 10_000


def _write(tmp_path, text, name="spec.toml"):
    p = tmp_path / name
    p.write_text(f'system = "{REPO / "systems" / "pendulum_3mount.toml"}"\n' + text)
    return p


GOOD_VAR = '[[variables]]\nmount = "right"\nparameter = "stiffness.r"\nlower = 1e5\nupper = 5e5\n'
GOOD_OBJ = '[[goals]]\nquantity = "decoupling"\nmode = "roll"\nsense = "max"\n'


@pytest.mark.parametrize("body, match", [
    ('[[variables]]\nmount = "right"\nparameter = "stiffness.r"\nlower = 5e5\nupper = 1e5\n' + GOOD_OBJ,
     r"key 'variables\[0\]'.*bounds reversed"),
    ('[[variables]]\nmount = "nose"\nparameter = "stiffness.r"\nlower = 1e5\nupper = 5e5\n' + GOOD_OBJ,
     r"key 'variables'.*unknown mount 'nose'"),
    ('[[variables]]\nmount = "right"\nparameter = "radius"\nlower = 1e5\nupper = 5e5\n' + GOOD_OBJ,
     r"parameter 'parameter' = 'radius'"),
    (GOOD_VAR + GOOD_OBJ + '[[constraints]]\nquantity = "frequency"\nmode = "z"\nlower = 5\nupper = 6\n'
     '[[constraints]]\nquantity = "frequency"\nmode = "z"\nlower = 8\n', "infeasible constraint set"),
    (GOOD_VAR + GOOD_OBJ + '[optimizer]\nmethod = "newton"\n', "method"),
    (GOOD_VAR + GOOD_OBJ + 'colour = "red"\n', "unknown key 'colour'"),
    (GOOD_VAR, "missing key 'goals'"),
], ids=["bounds-reversed", "unknown-mount", "unknown-parameter", "infeasible-set", "bad-method", "unknown-key",
        "no-goal"])
def test_bad_optimisation_files_exit_2(tmp_path, capsys, body, match):
    p = _write(tmp_path, body)
    with pytest.raises(SystemExit) as exc:
        main(["optimize", str(p)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(p) in err
    assert __import__("re").search(match, err), err


def test_infeasible_optimisation_exit_1_names_constraint(tmp_path, capsys):
    p = _write(tmp_path, GOOD_VAR + GOOD_OBJ + '[[constraints]]\nquantity = "frequency"\nmode = "z"\nupper = 1.0\n')
    rc = main(["optimize", str(p), "--starts", "1"])
    cap = capsys.readouterr()
    assert rc == 1
    assert "no feasible layout found" in cap.err and "frequency of mode z <= 1 Hz violated" in cap.err


@pytest.mark.parametrize("body, match", [
    ('[sweep]\ntype = "monte_carlo"\nsamples = 10\n', "a \\[tolerances\\] table is required"),
    ('[sweep]\ntype = "grid"\nsamples = 10\n', "sweep.type"),
    ('[sweep]\ntype = "monte_carlo"\nsamples = 0\n[tolerances]\nstiffness = 0.1\n', "sweep.samples"),
    ('[sweep]\ntype = "layout"\nsamples = 10\n', "needs at least one"),
    ('[sweep]\ntype = "monte_carlo"\nsamples = 10\n[tolerances]\nstiffness = 0.1\n'
     '[[requirements]]\nquantity = "decoupling"\nmode = "roll"\nlower = 120\n', "outside the possible range"),
], ids=["no-tolerances", "bad-type", "zero-samples", "layout-no-variables", "impossible-requirement"])
def test_bad_sweep_files_exit_2(tmp_path, capsys, body, match):
    p = _write(tmp_path, body)
    with pytest.raises(SystemExit) as exc:
        main(["sweep", str(p), "--no-progress"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert __import__("re").search(match, err), err
