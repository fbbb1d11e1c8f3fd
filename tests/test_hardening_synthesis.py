"""Issue 15, class 8: synthesis edge cases, one time bound for a whole design, clean stops on signals.

* ``z`` with only effort terms (the optimum is K = 0) is refused naming the design file;
* ``timeout_s`` must lie in (0, 1 day]; it bounds the whole design (both routes of ``auto``, both Riccati
  equations of LQG), not each solver call;
* a plant factory that raises or returns the wrong thing gives one line;
* SIGTERM and Ctrl-C stop the solver's child process, then print one line (exit 143 and 130).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from activemount.errors import NormMismatchWarning, SolverTimeoutError
from activemount.io.design import load_design, register_plant_factory
from activemount.synthesis import generalized_plant, hinf
from activemount.synthesis.riccati import MAX_TIMEOUT_S, remaining_time, run_bounded, time_budget

from helpers import REPO, bad_input

SDOF = (REPO / "designs" / "sdof_hinf.toml").read_text()
EFFORT_ONLY = SDOF.replace('z = ["F_T", "u:u"]', 'z = ["u:u"]').replace(
    'F_T = { gain = 1e-2, zeros_hz = [15.0], poles_hz = [60.0] }\n', "")


def _sdof_plant(m=35.0):
    from activemount.active.sdof import ActiveSDOF
    from activemount.mounts.active import get_active_preset

    return ActiveSDOF(m=m, mount=get_active_preset("active_mount_D")).plant(excitation="force")


def _design(tmp_path, text, name="d.toml"):
    (tmp_path / name).write_text(text)
    return name


@pytest.mark.parametrize("norm, method", [("hinf", "auto"), ("hinf", "riccati"), ("hinf", "lmi"),
                                               ("h2", "auto"), ("h2", "lmi"), ("lqg", "riccati")])
def test_effort_only_performance_is_refused(tmp_path, monkeypatch, capsys, norm, method):
    monkeypatch.chdir(tmp_path)
    text = EFFORT_ONLY.replace('norm = "hinf"', f'norm = "{norm}"').replace(
        'method = "auto"', f'method = "{method}"')
    bad_input(capsys, tmp_path, "design", _design(tmp_path, text),
              match=r"d\.toml: \[signals\] key 'z' = \['u:u'\] holds only actuator-effort terms .*K = 0")


def test_effort_only_through_the_api_reports_a_zero_norm_without_dividing_by_it():
    plant = _sdof_plant()
    gp = generalized_plant(plant, w=["F"], u=["u"], z=["u:u"], y=["F_T"], weights={"F": 100.0, "u:u": 1e3},
                           noise={"F_T": 1.0})
    with pytest.warns(NormMismatchWarning, match="exactly 0 achieved"):
        res = hinf(gp, method="riccati")
    assert res.achieved_norm == 0.0


@pytest.mark.parametrize("value, match", [
    ("1e300", r"key 'timeout_s' = 1e\+300 must be a positive number of seconds, at most 86400 \(one day\)"),
    ("1e5", r"key 'timeout_s' = 100000.0 must be"), ("0", r"key 'timeout_s' = 0 must be"),
    ("-5", r"key 'timeout_s' = -5 must be"), ('"60"', r"key 'timeout_s' = '60' must be"),
    ("true", r"key 'timeout_s' = True must be"), ("nan", r"key 'timeout_s' = nan must be"),
    ("inf", r"key 'timeout_s' = inf must be"),
], ids=["1e300", "1e5", "zero", "negative", "text", "boolean", "nan", "inf"])
def test_timeout_is_range_checked(tmp_path, monkeypatch, capsys, value, match):
    monkeypatch.chdir(tmp_path)
    text = SDOF.replace('band_hz = ', f"timeout_s = {value}\nband_hz = ")
    bad_input(capsys, tmp_path, "design", _design(tmp_path, text), match=r"d\.toml: " + match)


def test_api_timeouts_are_range_checked():
    for bad in (1e300, 0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="timeout_s"):
            run_bounded(time.sleep, (0.0,), timeout_s=bad)
    assert MAX_TIMEOUT_S == 86_400.0


def test_one_time_budget_bounds_every_call_inside_it():
    t0 = time.monotonic()
    with time_budget(1.0, "the test"):
        run_bounded(time.sleep, (0.5,), timeout_s=60)
        with pytest.raises(SolverTimeoutError, match=r"time bound of the test \(1 s in all\)|the test .*used up"):
            run_bounded(time.sleep, (5.0,), timeout_s=60)
        with pytest.raises(SolverTimeoutError, match=r"was not started: the time bound of the test \(1 s\) is used up"):
            run_bounded(time.sleep, (0.1,), timeout_s=60)
    assert time.monotonic() - t0 < 4.0
    assert remaining_time(7.0) == 7.0  # outside a budget each call has its own bound


def test_a_nested_budget_never_extends_the_outer_one():
    with time_budget(2.0, "outer"), time_budget(1000.0, "inner"):
        assert remaining_time(1e4) <= 2.0


def test_design_runs_inside_one_budget(tmp_path):
    seen = {}

    def factory(m=35.0):
        seen["remaining"] = remaining_time(1e6)
        return _sdof_plant(m)

    register_plant_factory("budget_probe", factory)
    text = SDOF.replace('plant = "sdof"', 'plant = "factory"\nfactory = "budget_probe"\ntimeout_s = 30.0')
    text = text.replace('mount = "active_mount_D"\nexcitation = "force"\n', "")
    p = tmp_path / "d.toml"
    p.write_text(text)
    load_design(p).run()
    assert 0 < seen["remaining"] <= 30.0


class _Boom(Exception):
    pass


def _raising_factory(**kw):
    raise _Boom("the factory's own bug")


@pytest.mark.parametrize("fn, match", [
    (_raising_factory, r"plant factory 'probe' failed: _Boom: the factory's own bug"),
    (lambda **kw: "not a plant", r"plant source 'factory' returned str, not a control\.StateSpace"),
    (lambda: None, r"\[plant_options\] do not fit plant factory 'probe'"),
    (lambda **kw: 1 / 0, r"plant factory 'probe' failed: ZeroDivisionError"),
], ids=["raises", "wrong-type", "wrong-options", "zero-division"])
def test_a_failing_factory_gives_one_line(tmp_path, monkeypatch, capsys, fn, match):
    monkeypatch.chdir(tmp_path)
    register_plant_factory("probe", fn)
    text = SDOF.replace('plant = "sdof"', 'plant = "factory"\nfactory = "probe"')
    bad_input(capsys, tmp_path, "design", _design(tmp_path, text), match=r"d\.toml: .*" + match)


def test_precondition_errors_name_the_design_file(tmp_path, monkeypatch, capsys):
    # No effort term: D12 = 0 has no full column rank, an H-infinity precondition.
    monkeypatch.chdir(tmp_path)
    text = SDOF.replace('z = ["F_T", "u:u"]', 'z = ["F_T"]').replace('"u:u" = 1000.0\n', "").replace(
        'method = "auto"', 'method = "riccati"')
    bad_input(capsys, tmp_path, "design", _design(tmp_path, text), match=r"^activemount: error: d\.toml: .*D12")


# ------------------------------------------------------------------ signals and the solver's child process
_SCRIPT = """
import os, sys, time
from activemount.synthesis import lmi, riccati

def slow(*args, **kwargs):
    with open(os.environ["AM_PIDFILE"], "a") as fh:
        fh.write(f"{os.getpid()}\\n")
    time.sleep(300)

riccati._sb10fd_bisection = slow
lmi._lmi_worker = slow
from activemount.cli import main
sys.exit(main(["design", sys.argv[1]]))
"""


def _start(tmp_path, text):
    (tmp_path / "run.py").write_text(textwrap.dedent(_SCRIPT))
    (tmp_path / "d.toml").write_text(text)
    pidfile = tmp_path / "pids"
    env = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg", AM_PIDFILE=str(pidfile))
    proc = subprocess.Popen([sys.executable, "run.py", "d.toml"], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not pidfile.exists() or not pidfile.read_text().strip():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < 120, "the solver child did not start"
        time.sleep(0.1)
    return proc, int(pidfile.read_text().split()[0])


def _gone(pid, within_s=10.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < within_s:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.1)
    return False


@pytest.mark.slow
@pytest.mark.parametrize("sig, status, words", [(signal.SIGTERM, 143, "terminated (SIGTERM)"),
                                                 (signal.SIGINT, 130, "interrupted")], ids=["sigterm", "sigint"])
def test_signals_stop_the_solver_child_and_print_one_line(tmp_path, sig, status, words):
    proc, child = _start(tmp_path, SDOF.replace('method = "auto"', 'method = "riccati"'))
    proc.send_signal(sig)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == status, err
    assert err.splitlines() == [f"activemount: stopped: design: {words}"], err
    assert _gone(child), f"solver child {child} still running"


@pytest.mark.slow
def test_auto_design_ends_within_its_one_timeout(tmp_path):
    # Both routes hang: with timeout_s = 3 the whole design (Riccati, then the LMI fallback) ends near 3 s.
    t0 = time.monotonic()
    proc, _child = _start(tmp_path, SDOF.replace('band_hz = ', "timeout_s = 3.0\nband_hz = "))
    _out, err = proc.communicate(timeout=120)
    elapsed = time.monotonic() - t0
    assert proc.returncode == 2 and len(err.splitlines()) == 1, err
    assert "d.toml: " in err and "time bound of design file d.toml (timeout_s)" in err, err
    assert elapsed < 60  # a generous bound; one solver call alone used to get the full timeout
    for pid in map(int, (tmp_path / "pids").read_text().split()):
        assert _gone(pid)
