"""Sinusoidal active input on the 6-DOF plant: least squares, actuator limits (stroke, force, cavitation), the bound."""

import json

import numpy as np
import pytest

import activemount as am
from activemount.active import (
    P_VAPOUR_PA,
    actuator_limits,
    check_actuators,
    force_outputs,
    least_squares_bound,
    optimal_sinusoidal_input,
    project_onto_discs,
    sinusoidal_response,
)
from activemount.errors import ParameterError, ShapeError
from activemount.mounts import ACTIVE_MOUNT_D, P_ATM

from helpers import REPO, frf_rel_err

F = np.linspace(5.0, 50.0, 46)
FOUR = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]


@pytest.fixture(scope="module")
def active_system():
    return am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml")


@pytest.fixture(scope="module")
def ss_frf(active_system):
    """State-space FRF of the plant (independent of the direct method the optimum uses), by output name."""
    P = active_system.plant()

    def frf(names, f):
        rows = [P.output_labels.index(n) for n in names]
        H = np.asarray(P(2j * np.pi * np.atleast_1d(f)))
        return H.reshape(P.noutputs, P.ninputs, -1)[rows]

    return frf


def test_held_actuator_is_the_passive_system(active_system):
    # K_TP of the active Mount D equals the passive Mount D: torque FRFs equal transverse_4mount's.
    passive = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    # the passive system's outputs (the active one adds its actuator monitors, engine_x_A and engine_p_1)
    a = np.asarray(active_system.frf(F, inputs=["T"], outputs=passive.output_names()).frdata)
    b = np.asarray(passive.frf(F).frdata)
    assert frf_rel_err(a, b) < 1e-9
    assert active_system.plant().input_labels == ["T", "engine_u"]


def test_unconstrained_optimum_equals_independent_least_squares(active_system, ss_frf):
    res = optimal_sinusoidal_input(active_system, F, limits=None)
    assert res.X_A.shape == (1, F.size) and res.phi_A.shape == (1, F.size)
    assert res.forces_active.shape == (12, F.size) and res.f_hz is not None
    H = ss_frf(force_outputs(active_system), F)
    for k in range(F.size):
        # one actuator: u* = -(G_u^H G_T) / (G_u^H G_u) T0
        Gu, GT = H[:, 1, k], H[:, 0, k]
        u = -(np.vdot(Gu, GT) / np.vdot(Gu, Gu))
        assert abs(res.command[0, k] - u) <= 1e-7 * abs(u)
    assert np.all(res.cost_active <= res.cost_passive * (1 + 1e-12))
    np.testing.assert_allclose(res.X_A[0], np.abs(res.command[0]), rtol=1e-12)  # ideal actuator
    assert not res.limited.any()
    # checked against the device limits: the unconstrained optimum violates them at low frequency, in words
    assert any("stroke" in v and "exceeds the 1 mm limit" in v for v in res.check.violations)


def test_weighted_single_output_is_cancelled(active_system):
    # One output, one actuator: the unconstrained optimum drives that force to zero.
    res = optimal_sinusoidal_input(active_system, F, objective=["engine_Fr"], limits=None)
    assert np.max(np.abs(res.forces_active)) < 1e-9 * np.max(np.abs(res.forces_passive))


def test_device_limits_hold_by_default_and_say_which_binds(active_system):
    res = optimal_sinusoidal_input(active_system, np.linspace(5, 50, 181), torque_nm=100.0)
    # project_onto_discs accepts a point within its own feasibility tolerance, rtol 1e-9 of the radius.
    assert np.all(res.X_A <= 1e-3 * (1 + 1e-9))
    assert res.check.ok.all() and res.feasible.all()
    assert set(res.active_limit[0]) <= {"", "stroke", "pressure", "force", "stroke+pressure"}
    k7 = int(np.argmin(np.abs(res.f_hz - 7.0)))
    assert res.active_limit[0, k7] == "stroke"
    # the figures: 3.1 dB unconstrained, 0.2 dB with the 1 mm stroke (5-50 Hz, all twelve forces)
    free = optimal_sinusoidal_input(active_system, res.f_hz, torque_nm=100.0, limits=None)
    assert free.reduction_db_band == pytest.approx(3.11, abs=0.01)
    assert res.reduction_db_band == pytest.approx(0.21, abs=0.01)
    assert free.X_A[0, k7] == pytest.approx(0.1736, rel=1e-3)


def test_stroke_limit_active_and_respected(active_system):
    free = optimal_sinusoidal_input(active_system, F, limits=None)
    limit = 0.5 * np.median(free.X_A)
    res = optimal_sinusoidal_input(active_system, F, stroke_limit_m=limit, limits=None)
    # Radial projection onto the stroke circle: on it to round-off (~10 eps).
    assert np.all(res.X_A <= limit * (1 + 1e-12))
    hit = free.X_A[0] > limit
    assert hit.any() and np.array_equal(res.stroke_limited[0], hit)
    # On the limit the phase of the unconstrained optimum is kept (radial projection) ...
    np.testing.assert_allclose(res.phi_A[0, hit], free.phi_A[0, hit], atol=1e-12)
    # ... and no point on the stroke circle does better (brute force over the phase).
    k = int(np.flatnonzero(hit)[0])
    phases = np.linspace(-np.pi, np.pi, 3601)
    trial = sinusoidal_response(active_system, [F[k]] * phases.size, limit, phases[None, :])
    assert res.cost_active[k] <= trial.cost_active.min() * (1 + 1e-6)
    # u = 0 is feasible, so the optimum is not worse than passive, up to round-off.
    assert np.all(res.cost_active <= res.cost_passive * (1 + 1e-12))


@pytest.mark.parametrize("torque, f, limits, binding", [
    (100.0, 7.0, "device", "stroke"),
    (100.0, 7.0, {"stroke_limit_m": None}, "pressure"),
    (300.0, 15.0, "device", "stroke+pressure"),
    (1000.0, 20.0, {"stroke_limit_m": 3e-3}, "stroke+pressure"),
], ids=["stroke", "pressure", "stroke+pressure", "wide-stroke+pressure"])
def test_constrained_bound_against_brute_force(active_system, ss_frf, torque, f, limits, binding):
    res = least_squares_bound(active_system, [f], outputs=FOUR, torque_nm=torque, limits=limits)
    assert res.active_limit[0, 0] == binding and res.feasible[0]
    lim = actuator_limits(active_system, limits)[0]
    H = ss_frf(FOUR, f)[:, :, 0]
    Hx, Hp = ss_frf(["engine_x_A", "engine_p_1"], f)[:, :, 0]
    # Every disc in closed form from the state-space FRFs: dense grid over the complex plane of u.
    cap_p = P_ATM + lim.static_pressure_pa - P_VAPOUR_PA  # pressure amplitude before cavitation
    c_p, r_p = -Hp[0] * torque / Hp[1], cap_p / abs(Hp[1])
    centre, half = (0.0, lim.stroke_limit_m) if lim.stroke_limit_m is not None else (c_p, r_p)
    n = 1601
    x = np.linspace(-1, 1, n) * half * 1.001
    U = centre + x[None, :] + 1j * x[:, None]
    ok = np.abs(Hp[0] * torque + Hp[1] * U) <= cap_p
    force = abs(lim.static_force_n) + ACTIVE_MOUNT_D.A_A * np.abs(Hp[0] * torque + Hp[1] * U)
    ok &= force <= lim.force_limit_n
    if lim.stroke_limit_m is not None:
        ok &= np.abs(Hx[1] * U) <= lim.stroke_limit_m
    cost = np.zeros(U.shape)
    for row in H:
        cost += np.abs(row[0] * torque + row[1] * U) ** 2
    best = cost[ok].min()
    step = 2 * half / (n - 1)
    grad = 2 * np.sqrt(best) * np.sqrt(np.sum(np.abs(H[:, 1]) ** 2))  # |d cost / d u| near the optimum
    assert res.cost_active[0] <= best * (1 + 1e-9)                       # never worse than a feasible point
    assert res.cost_active[0] >= best - 2 * grad * step                   # and the grid converges to it
    assert res.check.ok[0]                                                 # the optimum itself is feasible
    # the binding limits hold with equality
    if "stroke" in binding:
        assert res.X_A[0, 0] == pytest.approx(lim.stroke_limit_m, rel=1e-7)
    if "pressure" in binding:
        assert res.check.cavitation_margin_pa[0, 0] == pytest.approx(0.0, abs=1e-6 * P_ATM)


def test_empty_intersection_is_reported_in_words(active_system):
    # At 2000 N m and 7 Hz the passive mount itself cavitates: no input satisfies every limit.
    res = optimal_sinusoidal_input(active_system, [7.0, 60.0], objective=FOUR, torque_nm=2000.0)
    assert res.feasible.tolist() == [False, True]
    assert len(res.notes) == 1 and "7 Hz" in res.notes[0] and "(u = 0) already" in res.notes[0]
    assert "cavitates" in res.notes[0]
    assert res.X_A[0, 0] <= 1e-3 * (1 + 1e-9)                       # kept within the stroke
    assert any("cavitates" in v for v in res.check.violations)
    assert "no actuator input satisfies every limit" in res.summary()


def test_static_pressure_and_limits_closed_form(active_system):
    lim = actuator_limits(active_system)[0]
    _, d = active_system.static_deflection()
    x_s = d[0, 2]  # engine mount, axis r (the element's own sign)
    e = ACTIVE_MOUNT_D
    assert lim.static_pressure_pa == pytest.approx(e.A_r * x_s / (e.C_1 + e.C_2), rel=1e-9)
    assert lim.static_force_n == pytest.approx(e.A_A * lim.static_pressure_pa, rel=1e-9)
    assert lim.pressure_amplitude_limit_pa == pytest.approx(P_ATM + lim.static_pressure_pa - P_VAPOUR_PA)
    # Exact parameter values, not tolerances.
    assert (lim.stroke_limit_m, lim.force_limit_n, lim.min_pressure_limit_pa) == (1e-3, 200.0, P_VAPOUR_PA)
    over = actuator_limits(active_system, {"stroke_limit_m": 2e-3, "engine_u": {"force_limit_n": None}})[0]
    # Exact parameter values, not tolerances.
    assert (over.stroke_limit_m, over.force_limit_n) == (2e-3, None)
    none = actuator_limits(active_system, None)[0]
    assert (none.stroke_limit_m, none.force_limit_n, none.min_pressure_limit_pa) == (None, None, None)
    # a static torque changes the static deflection and with it the static pressure
    tq = actuator_limits(active_system, static_torque_nm=150.0)[0]
    _, d150 = active_system.static_deflection(torque_nm=150.0)
    assert tq.static_pressure_pa == pytest.approx(e.A_r * d150[0, 2] / (e.C_1 + e.C_2), rel=1e-9)


def test_check_actuators_words_and_inputs(active_system):
    chk = check_actuators(active_system, [7.0, 30.0], {"engine_x_A": [1.7e-3, 0.2e-3],
                                                       "engine_p_1": [-160e3, 10e3]})
    v = chk.violations
    assert v[0] == "engine_u: stroke 1.7 mm exceeds the 1 mm limit at 7 Hz"
    assert v[1].startswith("engine_u: upper chamber cavitates: absolute pressure -60.6 kPa, below the 2.3 kPa "
                           "vapour pressure, at 7 Hz")
    assert chk.ok.tolist() == [False, True]
    # the force on the massless piston is A_A p_1 plus its static part
    assert chk.force_n[0, 1] == pytest.approx(ACTIVE_MOUNT_D.A_A * (10e3 + abs(chk.limits[0].static_pressure_pa)))
    # an FRD with one input works the same
    import control

    frd = control.frd(np.array([[[1.7e-3, 0.2e-3]], [[-160e3, 10e3]]]), 2 * np.pi * np.array([7.0, 30.0]),
                      outputs=["engine_x_A", "engine_p_1"], inputs=["T"])
    assert check_actuators(active_system, [7.0, 30.0], frd).violations == v
    with pytest.raises(ParameterError, match=r"missing 'engine_p_1'.*displacement and fluid pressure"):
        check_actuators(active_system, [7.0], {"engine_x_A": [1e-3]})
    with pytest.raises(ShapeError, match=r"responses\['engine_x_A'\] of shape \(2,\)"):
        check_actuators(active_system, [7.0], {"engine_x_A": [1e-3, 1e-3], "engine_p_1": [0.0]})
    json.dumps(chk.to_dict(), allow_nan=False)
    assert "violations" in chk.summary()


@pytest.mark.parametrize("seed", range(6))
def test_disc_projection_against_cvxpy(seed):
    import cvxpy as cp

    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 5))
    # discs that all contain a common point (so the intersection is not empty)
    common = complex(*rng.normal(size=2))
    centers = common + rng.normal(size=n) + 1j * rng.normal(size=n)
    radii = np.abs(centers - common) + rng.uniform(0.05, 1.0, n)
    p = complex(*(3 * rng.normal(size=2)))
    z, active, ok = project_onto_discs(p, centers, radii)
    v = cp.Variable(2)
    cons = [cp.norm(v - np.array([c.real, c.imag])) <= r for c, r in zip(centers, radii)]
    cp.Problem(cp.Minimize(cp.sum_squares(v - np.array([p.real, p.imag]))), cons).solve()
    # Clarabel stops at a gap of 1e-8 of the objective (~|p|^2); the objective's Hessian is 2 I, so its minimiser is
    # only accurate to the square root: 1e-4 (1 + |p|) (a barely binding disc has a multiplier near 0).
    assert ok and abs(z - complex(*v.value)) < 1e-4 * (1 + abs(p))
    # project_onto_discs' own feasibility tolerance (rtol 1e-9 of each radius).
    assert np.all(np.abs(z - centers) <= radii * (1 + 1e-9))
    # Binding discs hold to round-off; random discs are off by far more than 1e-6 of a radius.
    np.testing.assert_array_equal(active, np.abs(np.abs(z - centers) - radii) < 1e-6 * radii)


def test_disc_projection_empty_and_degenerate():
    z, active, ok = project_onto_discs(0j, [0j, 5 + 0j], [1.0, 1.0])
    assert not ok
    z, active, ok = project_onto_discs(0.2 + 0j, [0j], [1.0])   # inside: itself, nothing binds
    assert ok and z == 0.2 and not active.any()
    with pytest.raises(ShapeError):
        project_onto_discs(0j, [0j, 1j], [1.0])


def test_two_actuators_cone_program_against_independent_optimiser(active_system):
    import scipy.optimize

    from activemount.io import system_from_dict

    data = am.io.read_toml(REPO / "systems" / "powertrain_1active_3passive.toml")
    data["mounts"][1]["axes"] = {"r": {"model": "active-hydraulic", "preset": "active_mount_D"}}
    for key in ("stiffness", "damping"):  # the active element sets axis r: Voigt rates for p and q only
        data["mounts"][1][key] = dict(zip("pq", data["mounts"][1][key][:2]))
    two = system_from_dict(data)
    assert [n for n, _ in two.active_inputs] == ["engine_u", "transmission_u"]
    f = [12.0, 30.0]
    free = least_squares_bound(two, f, outputs=FOUR, limits=None)
    H = np.asarray(two.frf(f, outputs=FOUR, inputs=two.input_names, method="statespace").frdata)
    for k in range(len(f)):
        U = np.linalg.lstsq(H[:, 1:, k], -100.0 * H[:, 0, k], rcond=None)[0]
        # Two lstsq of one 4x2 system: round-off x cond(H_u)^2 at worst; 1e-6 leaves room for near-parallel actuators.
        np.testing.assert_allclose(free.command[:, k], U, rtol=1e-6)
    cap = 0.5 * float(np.min(free.X_A))
    res = least_squares_bound(two, f, outputs=FOUR, limits={"stroke_limit_m": cap, "cavitation": False,
                                                            "force_limit_n": None})
    # The cone program's constraints hold to Clarabel's feasibility tolerance 1e-8 (scaled to 1): 1e-6 leaves margin.
    assert np.all(res.X_A <= cap * (1 + 1e-6)) and res.stroke_limited.any()
    for k in range(len(f)):
        def cost(z, k=k):
            u = (z[:2] + 1j * z[2:]) * cap
            return float(np.sum(np.abs(100.0 * H[:, 0, k] + H[:, 1:, k] @ u) ** 2))
        cons = [dict(type="ineq", fun=lambda z, j=j: 1 - z[j] ** 2 - z[2 + j] ** 2) for j in range(2)]
        best = min(scipy.optimize.minimize(cost, x0, constraints=cons, method="SLSQP",
                                           options=dict(ftol=1e-14, maxiter=500)).fun
                   for x0 in np.random.default_rng(k).uniform(-0.7, 0.7, (8, 4)))
        # Clarabel's relative gap 1e-8 and SLSQP's constraint violation (ftol 1e-14): well inside 1e-5.
        assert res.cost_active[k] <= best * (1 + 1e-5)


def test_zero_input_gives_passive_forces(active_system):
    r = sinusoidal_response(active_system, F, 0.0, 0.0)
    np.testing.assert_array_equal(r.forces_active, r.forces_passive)
    assert r.limits is None and r.check.ok.all()


def test_torque_scales_linearly(active_system):
    r1 = optimal_sinusoidal_input(active_system, F[:5], limits=None)
    r2 = optimal_sinusoidal_input(active_system, F[:5], torque_nm=50.0, limits=None)
    # The same closed-form least squares at two torques: round-off, ~1e2 eps.
    np.testing.assert_allclose(r2.X_A, 50 * r1.X_A, rtol=1e-10)
    np.testing.assert_allclose(r2.phi_A, r1.phi_A, atol=1e-10)


@pytest.mark.parametrize("kwargs, match", [
    (dict(stroke_limit_m=0.0), r"'stroke_limit_m' = 0 .*positive"),
    (dict(stroke_limit_m=-1e-3), r"'stroke_limit_m' .*positive"),
    (dict(objective=["nope_Fr"]), r"unknown output 'nope_Fr'"),
    (dict(objective={"engine_Fr": 0.0}), r"at least one weight"),
    (dict(torque_nm=-1.0), r"'torque_nm' .*positive"),
    (dict(limits="strict"), r"'limits' = 'strict' .*'device', None"),
    (dict(limits={"stroke": 1e-3}), r"limits: unknown key 'stroke'"),
    (dict(limits={"stroke_limit_m": -1.0}), r"'limits\['stroke_limit_m'\]' = -1 .*positive"),
    (dict(limits={"cavitation": "yes"}), r"'cavitation'\] = 'yes' .*true or false"),
    (dict(limits={"engine_u": 1.0}), r"limits\['engine_u'\] = 1.0 .*must be a dict"),
], ids=["zero-stroke", "negative-stroke", "unknown-output", "zero-weights", "negative-torque", "limits-word",
        "limits-key", "limits-negative", "limits-bool", "limits-input"])
def test_bad_input(active_system, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        optimal_sinusoidal_input(active_system, F, **kwargs)


def test_passive_system_has_nothing_to_optimise():
    s = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    with pytest.raises(ParameterError, match="no active mount"):
        optimal_sinusoidal_input(s, F)
    with pytest.raises(ParameterError, match="no active mount"):
        actuator_limits(s)


def test_result_protocol_and_plots(active_system, tmp_path):
    from activemount.plotting import save_figure

    res = optimal_sinusoidal_input(active_system, F, torque_nm=100.0)
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert d["excitation"] == "T" and d["excitation_unit"] == "N m" and len(d["X_A_m"]) == 1
    assert str(res) == res.summary() and "stroke limit binds" in res.summary()
    for fig, name in ((res.plot(), "s.png"), (res.check.plot(), "c.png")):
        save_figure(fig, tmp_path / name)
        assert (tmp_path / name).stat().st_size > 10_000


def test_user_input_of_wrong_shape_names_the_parameter(active_system):
    with pytest.raises(ShapeError, match=r"'X_A' of shape \(3,\) .*must broadcast to \(n_active, n_freq\) = \(1, 46\)"):
        sinusoidal_response(active_system, F, [1e-4, 2e-4, 3e-4], 0.0)


def test_user_input_on_a_passive_system():
    s = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    with pytest.raises(ParameterError, match="no active mount"):
        sinusoidal_response(s, F, 1e-4, 0.0)


def test_old_plot_names_warn_and_draw_the_one_plot(active_system):
    from activemount.errors import ActiveMountDeprecationWarning
    from activemount.plotting import plot_sinusoidal_optimum, plot_sinusoidal_optimum_system

    res = optimal_sinusoidal_input(active_system, F[:5])
    for old in (plot_sinusoidal_optimum, plot_sinusoidal_optimum_system):
        with pytest.warns(ActiveMountDeprecationWarning, match="use 'plot_sinusoidal_input'"):
            assert len(old(res).axes) == 3
