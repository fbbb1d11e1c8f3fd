"""Issue 15, class 3: work and memory are estimated before allocating; beyond a stated limit, a clear refusal.

Every message gives the estimate, the limit (a named constant or option) and how to go on.  Long FRFs are
computed in chunks; sweeps run in chunks and only their count is capped (``--max-samples`` raises it).
"""

from __future__ import annotations

import numpy as np
import pytest

import activemount as am
from activemount.errors import SizeLimitError
from activemount.io import shipped_file
from activemount.mounts import MOUNT_D
from activemount.mounts.excitation import sinusoid, step_excitation
from activemount.mounts.transient import MAX_SIMULATION_SAMPLES, simulate
from activemount.sweep import Tolerances, monte_carlo
from activemount.system import frf as frf_module

from helpers import REPO, bad_input, run_cli_process

SYSTEM = str(REPO / "systems" / "transverse_4mount.toml")
SWEEP = str(REPO / "designs" / "robustness_sweep.toml")
STIFFNESS_HEADER = "frequency_hz,amplitude_mm,stiffness_n_per_mm,loss_angle_deg\n"

#: Command lines asking for unbounded work: (id, argv, message).
CASES = [
    ("sweep-samples-1e9", ["sweep", SWEEP, "--samples", "1000000000", "--no-progress"],
     r"1e\+09 designs, more than the limit of 2000000 designs \(--max-samples\); .*--max-samples N"),
    ("sweep-samples-over-max", ["sweep", SWEEP, "--samples", "5000", "--max-samples", "1000", "--no-progress"],
     r"5000 designs, more than the limit of 1000"),
    ("sweep-png-keeps-too-many", ["sweep", SWEEP, "--samples", "1500000", "--no-progress", "--png", "h.png"],
     r"keeping the values of 1500000 designs .*MAX_KEPT_SAMPLES"),
    ("simulate-t-end-s-1e6", ["simulate", "--step", "0", "1", "--t-end-s", "1e6"],
     r"3e\+09 samples, more than the limit of 1000000 samples \(MAX_SIMULATION_SAMPLES\); shorten t_end_s"),
    ("simulate-sine-1e6-hz", ["simulate", "--sine", "1", "1e6"], r"2\.4e\+07 samples, more than the limit"),
    ("simulate-sine-1e12-hz", ["simulate", "--sine", "1", "1e12"], r"'--sine F_HZ' = 1e\+12 Hz violates the rule"),
    ("simulate-sine-5e4-hz", ["simulate", "--sine", "1", "5e4"], r"1200001 samples, more than the limit"),
    ("simulate-dt-1e-12", ["simulate", "--step", "0", "1", "--dt", "1e-12"], r"6e\+11 samples"),
    ("simulate-rise-1e-12", ["simulate", "--step", "0", "1", "--rise-time-s", "1e-12"],
     r"1\.8e\+13 samples.*longer rise time"),
    ("simulate-dt-denormal", ["simulate", "--step", "0", "1", "--dt", "5e-324"], r"an unbounded number of samples"),
    ("frf-points-1e6", ["frf", SYSTEM, "--output", "x", "--points", "1000000"], r"'--points' = 1000000 .*<= 200000"),
]


@pytest.mark.parametrize("case, argv, match", CASES, ids=[c[0] for c in CASES])
def test_unbounded_requests_are_refused_before_work(tmp_path, monkeypatch, capsys, case, argv, match):
    monkeypatch.chdir(tmp_path)
    bad_input(capsys, tmp_path, *argv, match=match, bound_s=30)


def test_sweep_sample_count_in_the_file_is_bounded(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    text = (REPO / "designs" / "robustness_sweep.toml").read_text().replace("samples = 50000", "samples = 1000000000")
    (tmp_path / "sw.toml").write_text(text.replace("../systems/", f"{REPO}/systems/"))
    bad_input(capsys, tmp_path, "sweep", "sw.toml", "--no-progress", match=r"sw\.toml: key 'sweep': .*1e\+09 designs")


def test_max_samples_raises_the_limit():
    s = am.load_system(SYSTEM)
    with pytest.raises(SizeLimitError, match="300 designs, more than the limit of 200"):
        monte_carlo(s, 300, Tolerances(stiffness=0.1), max_samples=200)
    res = monte_carlo(s, 300, Tolerances(stiffness=0.1), max_samples=300)
    assert res.n == 300


def test_fit_of_a_huge_csv_stops_reading_at_the_limit(tmp_path, monkeypatch, capsys):
    from activemount.mounts.quasilinear.fit import MAX_FIT_POINTS

    monkeypatch.chdir(tmp_path)
    rows = "".join(f"{1 + 1e-3 * i:.4f},1,200,10\n" for i in range(MAX_FIT_POINTS + 1))
    (tmp_path / "d.csv").write_text(STIFFNESS_HEADER + rows)
    bad_input(capsys, tmp_path, "fit", "d.csv", match=rf"d\.csv: more than {MAX_FIT_POINTS} data rows")


def test_fit_api_refuses_more_points_than_its_limit(monkeypatch):
    from activemount.mounts.quasilinear import fit

    data = am.read_stiffness_data(shipped_file("data", "mount_D_like_stiffness.csv"))
    monkeypatch.setattr(fit, "MAX_FIT_POINTS", len(data) - 1)
    with pytest.raises(SizeLimitError, match=rf"{len(data)} points, more than the limit of {len(data) - 1} points"):
        am.estimate_quasilinear(data)


@pytest.mark.parametrize("call, match", [
    (lambda: simulate(MOUNT_D, step_excitation(0, 1, 0.01), 1e6), r"simulate: 1e\+06 s"),
    (lambda: simulate(MOUNT_D, step_excitation(0, 1, 1e-12), 0.6), r"1\.8e\+13 samples"),
    (lambda: simulate(MOUNT_D, sinusoid(1, 1e4), 10.0), r"4000001 samples"),
    (lambda: simulate(MOUNT_D, step_excitation(0, 1, 0.01), 1.0, dt=1e-300), r"1e\+300 samples"),
], ids=["t-end", "rise-time", "sine-frequency", "dt"])
def test_simulation_size_is_estimated_before_allocating(call, match):
    with pytest.raises(SizeLimitError, match=match + r".*MAX_SIMULATION_SAMPLES"):
        call()


@pytest.mark.slow
def test_simulation_just_within_the_limit_is_accepted():
    dt = 1.0 / (MAX_SIMULATION_SAMPLES - 1)
    r = simulate(MOUNT_D, step_excitation(0, 1, 0.01), 1.0, dt=dt)
    assert r.time.size == MAX_SIMULATION_SAMPLES


def test_frf_of_1e7_points_is_refused_at_once():
    s = am.load_system(SYSTEM)
    with pytest.raises(SizeLimitError, match=r"1e\+07 frequencies, more than the limit of 200000"):
        s.frf(np.linspace(1, 100, 10_000_000), outputs=["x"], method="direct")


def test_frf_result_memory_is_bounded(monkeypatch):
    s = am.load_system(SYSTEM)
    monkeypatch.setattr(frf_module, "MAX_FRF_BYTES", 16 * 100 * 5)
    with pytest.raises(SizeLimitError, match=r"frf of 5 outputs x 1 inputs x 101 frequencies"):
        s.frf(np.linspace(1, 100, 101), outputs=["x", "y", "z", "rx", "ry"])


@pytest.mark.parametrize("method", ["statespace", "direct"])
def test_chunked_frf_equals_the_frf_in_one_piece(monkeypatch, method):
    s = am.load_system(SYSTEM)
    f = np.geomspace(0.5, 200, 257)
    whole = s.frf(f, outputs=["x", "engine_Fr"], method=method)
    monkeypatch.setattr(frf_module, "FRF_CHUNK_POINTS", 50)
    parts = s.frf(f, outputs=["x", "engine_Fr"], method=method)
    # the same arithmetic per frequency; only the products' blocking (and so the last bits) differ
    from helpers import frf_rel_err

    assert frf_rel_err(np.asarray(parts.frdata), np.asarray(whole.frdata)) < 1e-12
    np.testing.assert_array_equal(parts.omega, whole.omega)
    assert list(parts.output_labels) == ["x", "engine_Fr"]


@pytest.mark.slow
def test_hang_cases_end_within_the_bound_as_a_process(tmp_path):
    # The cases that hung before, as real processes: each ends in a few seconds with one line.
    for argv in (["simulate", "--sine", "1", "1e6"], ["simulate", "--step", "0", "1", "--t-end-s", "1e6"],
                 ["frf", SYSTEM, "--output", "x", "--points", "10000000"]):
        rc, _, err, _ = run_cli_process(argv, tmp_path, timeout=60)
        assert rc == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
