"""simulate(), C_1e estimation and the asymmetry of Table 1(a) of the hydraulic-mount review ([Review])."""

from __future__ import annotations

import control
import numpy as np
import pytest

from activemount.errors import ParameterError, SolverError
from activemount.io import realistic_profile
from activemount.mounts import (
    MOUNT_D,
    MOUNT_D_NONLINEAR,
    LTVHydraulicMount,
    compare_models,
    estimate_effective_c1,
    simulate,
    sinusoid,
    step_excitation,
    transient,
)
from activemount.reproductions import table1_comparison


@pytest.fixture(scope="module")
def table1():
    # Integrator rtol 1e-5: far below the 30 % and factor-1.5 comparisons of Table 1.
    return table1_comparison(MOUNT_D_NONLINEAR, rtol=1e-5)


def test_response_is_named_time_response_data():
    r = simulate(MOUNT_D_NONLINEAR, step_excitation(0.0, 1.0, 0.01), 0.1)
    assert isinstance(r, control.TimeResponseData)
    assert r.output_labels[:4] == ["F_T", "p_1", "p_2", "q_i"] and r.input_labels == ["x", "x_dot"]
    assert r.kind == "nonlinear" and r.info["nfev"] > 0
    # at rest before the step: static force of the linear model at x = 0
    assert r.signal("F_T")[0] == 0.0


@pytest.mark.parametrize("part", ["overshoot", "decay"])
@pytest.mark.parametrize("C1", [1.2e-11, 6e-11], ids=["stiff", "soft"])
def test_estimate_recovers_the_compliance_of_a_linear_mount(part, C1):
    # a response of the quasi-linear model itself must give back its own C_1
    r = simulate(MOUNT_D.replace(C_1=C1), step_excitation(0.0, 3.7, 0.01), 0.6, dt=5e-4)
    assert estimate_effective_c1(r, part, base=MOUNT_D) == pytest.approx(C1, rel=1e-4)


@pytest.mark.timeout(120)
def test_table1_asymmetry(table1):
    # [Review] Table 1(a): C_1e(step-up overshoot) > C_1e(decay) ~ C_10 > C_1e(step-down overshoot)
    print("\n" + table1.summary())
    C10 = MOUNT_D_NONLINEAR.top.C_10
    for row in table1.rows:
        assert abs(row.decay / C10 - 1) < 0.3, row.case.label
        if row.case.loading:
            assert row.overshoot < row.decay and row.overshoot < 0.7 * C10, row.case.label
        else:
            assert row.overshoot > row.decay and row.overshoot > 2.0 * C10, row.case.label
    up_big, up_small, down_big, down_small = table1.rows
    # larger steps go deeper into the nonlinear stages ([Review] Table 1(a): 7.63 > 5.28 and 1.09 < 1.26, 1e-11)
    assert up_big.overshoot > up_small.overshoot and down_big.overshoot < down_small.overshoot
    # within a factor 1.5 of the published value (model stages are assumptions, see MOUNT_D_NONLINEAR)
    for row in table1.rows:
        assert 1 / 1.5 < row.overshoot / row.case.C1e_overshoot < 1.5, row.case.label


def test_step_up_cavitates_and_step_down_stiffens(table1):
    up, down = table1.rows[0].response, table1.rows[2].response
    assert np.min(up.signal("p_1")) < -0.95e5  # near full vacuum
    assert np.max(down.signal("p_1")) > MOUNT_D_NONLINEAR.top.p_hi  # into the stiffening stage


def test_three_models_on_one_call_and_plot(tmp_path, table1):
    fixed = MOUNT_D_NONLINEAR.with_fixed_decoupler()
    exc = step_excitation(3.7, 1.32, 0.01)
    cmp = compare_models({"quasi-linear": fixed.quasi_linear(x_m=3.7e-3, C_1e=table1.rows[1].decay),
                          "LTV": LTVHydraulicMount.from_nonlinear(fixed, x_m=3.7e-3), "nonlinear": fixed}, exc, 0.4)
    assert [r.kind for r in cmp.responses] == ["linear", "ltv", "nonlinear"]
    assert all(np.array_equal(r.time, cmp.responses[0].time) for r in cmp.responses)
    # all settle at the same static force (the LTV and linear at C_2(x_m) of the start)
    finals = [r.signal("F_T")[-1] for r in cmp.responses]
    assert np.ptp(finals) < 30.0
    fig = cmp.plot(review_sign=True)
    fig.savefig(tmp_path / "cmp.png")
    table1.plot().savefig(tmp_path / "table.png")
    assert (tmp_path / "cmp.png").stat().st_size > 20_000 and (tmp_path / "table.png").stat().st_size > 10_000


@pytest.mark.timeout(60)
def test_analytic_and_finite_difference_jacobians_give_the_same_response():
    # 2 s of the realistic profile with the free decoupler (about 40 plate impacts): the Jacobian
    # only steers the Newton iterations, so both must give the same solution to the tolerance,
    # the analytic one with fewer right-hand-side calls (no n calls per Jacobian)
    prof = realistic_profile()
    ana = simulate(MOUNT_D_NONLINEAR, prof, 2.0)
    fd = simulate(MOUNT_D_NONLINEAR, prof, 2.0, jacobian="finite-difference")
    assert ana.info["jacobian"] == "analytic" and ana.info["njev"] > 0
    F = ana.signal("F_T")
    # Each run's global error is ~rtol (default 1e-5) of the peak force; 1e-4 = 10 rtol covers both.
    assert np.max(np.abs(fd.signal("F_T") - F)) < 1e-4 * np.max(np.abs(F))
    assert ana.info["nfev"] < fd.info["nfev"] - 4 * fd.info["njev"]


@pytest.mark.slow
@pytest.mark.timeout(120)
@pytest.mark.parametrize("method", ["Radau", "BDF"])
def test_lsoda_agrees_with_radau_and_bdf_through_cavitation_and_impacts(method):
    # unloading step: the upper chamber is drawn to near vacuum and the plate slams into its cage;
    # ODEPACK's LSODA (odeint) against solve_ivp's implicit Runge-Kutta / BDF, all with the
    # analytic Jacobian
    exc = step_excitation(3.7, 0.0, 0.01)
    ref = simulate(MOUNT_D_NONLINEAR, exc, 0.1, dt=2e-4, rtol=1e-7)
    other = simulate(MOUNT_D_NONLINEAR, exc, 0.1, dt=2e-4, rtol=1e-7, method=method)
    assert other.info["njev"] > 0
    assert np.max(np.abs(ref.signal("x_d"))) > 0.5 * MOUNT_D_NONLINEAR.decoupler.gap  # it did hit the cage
    for name in ("F_T", "p_1", "p_2", "q_i"):
        y = ref.signal(name)
        assert np.max(np.abs(other.signal(name) - y)) < 1e-3 * np.max(np.abs(y)), name


def test_lsoda_step_budget_exhausted_is_a_solver_error(monkeypatch):
    monkeypatch.setattr(transient, "MAX_STEPS_PER_SAMPLE", 3)
    with pytest.raises(SolverError, match=r"LSODA failed at t = .* s \(segment ending at .* s\): Excess work"):
        simulate(MOUNT_D_NONLINEAR, step_excitation(3.7, -3.0, 0.004), 0.05)


@pytest.mark.parametrize("call, match", [
    (lambda: simulate("mount", step_excitation(0, 1, 0.01), 0.1), r"'model' = 'mount' .*HydraulicMount"),
    (lambda: simulate(MOUNT_D, 1.0, 0.1), r"'excitation' = 1.0 .*Excitation"),
    (lambda: simulate(MOUNT_D, step_excitation(0, 1, 0.01), -1.0), r"'t_end_s' = -1 .*positive"),
    (lambda: simulate(MOUNT_D_NONLINEAR, step_excitation(0, 1, 0.01), 0.1, method="RK45"), r"'method' = 'RK45'"),
    (lambda: simulate(MOUNT_D_NONLINEAR, step_excitation(0, 1, 0.01), 0.1, jacobian="exact"),
     r"'jacobian' = 'exact' .*'analytic', 'finite-difference'"),
    (lambda: simulate(MOUNT_D, step_excitation(0, 1, 0.01), 0.1, dt=float("nan")), r"'dt' = nan .*finite"),
    (lambda: estimate_effective_c1(simulate(MOUNT_D, sinusoid(0.1, 5.0), 0.3)), r"'response' .*step excitation"),
    (lambda: estimate_effective_c1(simulate(MOUNT_D, step_excitation(0, 1, 0.01), 0.3), "peak"), r"'part' = 'peak'"),
    (lambda: estimate_effective_c1(simulate(MOUNT_D, step_excitation(0, 1, 0.01), 0.1), "decay"), r"fewer than two"),
], ids=["model", "excitation", "t_end", "method", "jacobian", "dt", "not-step", "part", "short-window"])
def test_bad_calls(call, match):
    with pytest.raises(ParameterError, match=match):
        call()
