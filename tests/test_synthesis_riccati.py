"""Bounded solver calls and the Riccati H-infinity route (activemount.synthesis.riccati)."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest
from _synthesis_problems import dgkf_scalar

from activemount.errors import PreconditionError, SolverError, SolverTimeoutError
from activemount.synthesis import generalized_plant, hinf, run_bounded
from activemount.synthesis.examples import mass_spring_damper
from activemount.synthesis.riccati import hinf_riccati


def _sleep_then_return(seconds, value):
    time.sleep(seconds)
    return value


def _child_pid_then_sleep(path, seconds):
    with open(path, "w") as fh:
        fh.write(str(os.getpid()))
    time.sleep(seconds)


def _raise_value_error():
    raise ValueError("deliberate failure")


def _crash():
    os._exit(3)


def test_bounded_call_returns_the_value():
    assert run_bounded(_sleep_then_return, (0.0, {"a": np.arange(3)}), timeout_s=20)["a"].tolist() == [0, 1, 2]


@pytest.mark.timeout(20)
def test_bounded_call_kills_a_hung_call(tmp_path):
    pidfile = tmp_path / "pid"
    with pytest.raises(SolverTimeoutError, match=r"sleeper did not finish within the time bound of 1 s"):
        run_bounded(_child_pid_then_sleep, (str(pidfile), 600.0), timeout_s=1.0, routine="sleeper")
    pid = int(pidfile.read_text())
    # The child was terminated and reaped: the process no longer exists.
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_bounded_call_reports_errors_and_crashes():
    with pytest.raises(SolverError, match="boom failed: ValueError: deliberate failure"):
        run_bounded(_raise_value_error, timeout_s=20, routine="boom")
    with pytest.raises(SolverError, match=r"died without a result \(exit code 3\)"):
        run_bounded(_crash, timeout_s=20, routine="crasher")


def test_timeout_must_be_positive():
    with pytest.raises(ValueError, match="'timeout_s' = 0 violates the rule: must be positive"):
        run_bounded(_sleep_then_return, (0, 1), timeout_s=0)


@pytest.mark.timeout(5)
def test_d12_zero_fails_fast_with_a_clear_error():
    # docs/theory.md#numerics, item 3: sb10ad hung > 10 min with D12 = 0.  A mass-spring-damper whose
    # only performance output is the displacement (no actuator weight) has D12 = 0.
    gp = generalized_plant(mass_spring_damper(), w=["F_d"], u=["F_a"], z=["x"], y=["x"],
                           weights={"F_d": 100.0, "x": 1e4}, noise={"x": 1e-6})
    for method in ("riccati", "lmi", "auto"):
        with pytest.raises(PreconditionError, match=r"D12 \(1x1\) must have full column rank 1 but has rank 0.*"
                                                    r"Add a weight on the actuator command"):
            hinf(gp, method=method)


@pytest.mark.parametrize("a", [0.5, 1.0, 2.0], ids=lambda a: f"a={a}")
def test_sb10fd_bisection_brackets_the_known_optimum(a):
    P, gamma_opt, _ = dgkf_scalar(a)
    out = hinf_riccati(P, 1, 1, rel_tol=1e-4, timeout_s=30)
    # The bracket [lower, claim] must contain the closed-form optimum (DGKF 1989).
    assert out["gamma_lower"] <= gamma_opt * (1 + 1e-6)
    assert out["gamma"] >= gamma_opt * (1 - 1e-6)
    assert out["gamma"] <= gamma_opt * (1 + 2e-4)


def test_sb10ad_route_is_available_for_comparison():
    P, gamma_opt, _ = dgkf_scalar(1.0)
    res = hinf(P, 1, 1, method="riccati", routine="sb10ad", timeout_s=30)
    assert res.info["routine"] == "sb10ad"
    assert abs(res.achieved_norm / gamma_opt - 1) < 0.01
