"""Layout optimisation: recovers the closed-form focalised layout; Pareto front; bad specifications."""

import numpy as np
import pytest

import activemount as am
from activemount.errors import ParameterError, SolverError
from activemount.sweep import Constraint, Goal, Quantity, StaticLoad, Variable, optimize_layout
from activemount.sweep.optimize import _Problem
from activemount.sweep.quantities import LayoutModel
from activemount.system import Mount, MountingSystem, Powertrain

from helpers import REPO

# Focalisation of a symmetric pair of inclined mounts (the elastic centre on the roll axis).
#
# Four mounts at (+-a, +-b, -h) below a body whose inertia is diagonal with the crank along x, so the TRA
# is x.  Each mount has shear rate k_q and compression rate k_r along its local r axis; the mounts at
# y = +b are turned by +theta about x and those at y = -b by -theta (a "V" whose compression axes
# meet above the mounts).  The layout is symmetric about the x-z and y-z planes, so z and rz are
# uncoupled and x-ry, y-rx are the coupled pairs; roll about x is decoupled when the y-rx stiffness
# vanishes.  A roll phi moves a mount at (y_i, z_i) by (-phi z_i, phi y_i) in (y, z), so
#     K_{y,rx} = sum_i (-z_i K_yy,i + y_i K_yz,i),
#     K_yy = k_q cos^2 theta + k_r sin^2 theta,  K_yz = (k_q - k_r) sin theta cos theta (odd in theta),
# and K_{y,rx} = 0 gives, with t = tan theta and z_i = -h,
#     h (k_q + k_r t^2) = b (k_r - k_q) t,  i.e.  (h/b) t^2 - (1 - rho) t + (h/b) rho = 0,  rho = k_q/k_r,
# the classical elastic-centre condition for inclined isolator pairs (Harris' Shock and Vibration
# Handbook, ch. 3 "Vibration of a resiliently supported rigid body": the elastic centre of a pair
# inclined at theta lies at a height b (1 - rho) tan theta / (rho + tan^2 theta) above the mounts;
# focalisation puts it at the CG; cf. Jeong & Singh, J. Sound Vib. 234(1), 2000, on the torque roll axis).
# For rho = 0 it reduces to t = b/h: the compression axes intersect at the CG.
A, B, H = 0.3, 0.2, 0.1
KP, KQ, KR = 50e3, 50e3, 200e3


def focal_angle_deg(b=B, h=H, kq=KQ, kr=KR):
    rho = kq / kr
    t = np.roots([h / b, -(1 - rho), (h / b) * rho])
    return np.degrees(np.arctan(np.sort(t.real)))  # two roots: a shallow and a steep V


def v_layout(theta_deg, h=H):
    mounts = [Mount.voigt(f"m{i}", [sx * A, sy * B, -h], [KP, KQ, KR], [100.0, 100.0, 400.0], [sy * theta_deg, 0, 0])
              for i, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])]
    return MountingSystem(Powertrain(mass=100.0, inertia=np.diag([4.0, 6.0, 7.0])), mounts, name="v_layout")


ALL = ("m0", "m1", "m2", "m3")
EPS = np.finfo(float).eps
#: optimize_layout calls a layout feasible when each constraint holds within 1e-6 of max(|bound|, 1)
#: (Constraint.satisfied with rtol 1e-6): SLSQP may end on a bound that close, on either side.
FEASIBLE_RTOL = 1e-6


def _within(value, lower, upper):
    """``lower <= value <= upper`` up to the feasibility tolerance of each bound."""
    return lower - FEASIBLE_RTOL * max(abs(lower), 1) <= value <= upper + FEASIBLE_RTOL * max(abs(upper), 1)
ROLL = Goal(Quantity("decoupling", "roll"), "max")


def test_closed_form_focal_angle_decouples_roll():
    theta = focal_angle_deg()[0]
    for th in focal_angle_deg():
        r = v_layout(th).modes("real")
        # At the closed-form angle (np.roots: round-off only) K_{y,rx} vanishes to eps of its terms; the energy
        # it leaks off the TRA is second order in that, the shapes' round-off eps / gap ~1e-14: 1e-8 % is 1e-10.
        assert r.tra_ked[r.roll_mode] == pytest.approx(100.0, abs=1e-8)
        assert r.dominant_dof[r.roll_mode] == "rx"
    r = v_layout(theta + 10).modes("real")
    assert r.tra_ked[r.roll_mode] < 99.0  # off the focal angle, roll couples with lateral motion


@pytest.mark.parametrize("method", ["multistart", "global"])
def test_optimiser_recovers_focal_angle_from_perturbed_start(method):
    theta = focal_angle_deg()[0]  # 10.81 deg; the steep root (52.6 deg) is outside the bounds
    var = Variable(ALL, "orientation.x", 0.0, 30.0, factors=(1, -1, 1, -1))
    res = optimize_layout(v_layout(theta + 12.0), [var], ROLL, method=method, starts=2, maxiter=100, seed=1)
    assert res.feasible
    assert res.x[0] == pytest.approx(theta, abs=1e-3)
    # SLSQP's ftol 1e-10 on the goal normalised by its starting value (O(100 %)): the maximum, 100 %, is
    # reached to ~1e-8 %; 1e-6 % leaves 100x.  Near the optimum the loss is quadratic in the angle error.
    assert res.goal_values["decoupling[roll]"] == pytest.approx(100.0, abs=1e-6)
    # the returned system is the optimised layout: the single-design path confirms it
    r = res.system.modes("real")
    assert r.tra_ked[r.roll_mode] == pytest.approx(100.0, abs=1e-6)


def test_optimiser_recovers_focal_height_with_frequency_constraint():
    # Angle fixed at 20 deg: the focal height h = b (1 - rho) t / (rho + t^2); the mounts' z is the variable,
    # with a roll-frequency band that the focal layout meets.
    theta = 20.0
    t = np.tan(np.radians(theta))
    rho = KQ / KR
    h = B * (1 - rho) * t / (rho + t * t)
    var = Variable(ALL, "position.z", -0.3, -0.01)
    f_roll = v_layout(theta, h=h).modes("real").natural_frequency_hz
    cons = [Constraint(Quantity("frequency", "roll"), 1.0, 30.0)]
    res = optimize_layout(v_layout(theta, h=0.6 * h), [var], ROLL, cons, starts=1)
    assert res.feasible, res.violations
    # ftol 1e-10 on a goal quadratic at its optimum (curvature O(1) in the normalised variable u)
    # finds u to ~sqrt(1e-10) = 1e-5, times the range 0.29 m: 3e-6 m.  1e-5 m is 7e-5 of h = 0.143 m.
    assert res.x[0] == pytest.approx(-h, abs=1e-5)
    assert np.all(f_roll > 1.0)


def test_frequency_band_constraint_is_met_at_optimum():
    s = am.load_system(REPO / "systems" / "pendulum_3mount.toml")
    vars_ = [Variable("right", "stiffness.r", 50e3, 600e3), Variable("left", "stiffness.r", 50e3, 600e3),
             Variable("torque_rod", "stiffness.q", 20e3, 500e3)]
    cons = [Constraint(Quantity("frequency", "z"), 5.0, 7.0), Constraint(Quantity("frequency", "roll"), 7.0, 10.0)]
    res = optimize_layout(s, vars_, ROLL, cons, starts=3)
    assert res.feasible, res.violations
    r = res.system.modes("real")
    fz = r.natural_frequency_hz[int(np.argmax(r.ked[2]))]
    assert _within(fz, 5.0, 7.0)
    assert _within(r.natural_frequency_hz[r.roll_mode], 7.0, 10.0)


def test_fd_gradient_matches_eigenvalue_sensitivity():
    # d(omega_r^2)/d k_e = (g_e . phi_r)^2 for mass-normalised real modes (a rate enters K as k g g^T):
    # the batched central differences must reproduce it.
    s = am.load_system(REPO / "systems" / "pendulum_3mount.toml")
    var = Variable("right", "stiffness.r", 100e3, 500e3)
    model = LayoutModel(s, [var])
    prob = _Problem(model, [Goal(Quantity("frequency", "z"))], [])
    u = prob.to_u(model.initial())
    q0, dQ = prob.stencil(u)
    r = s.modes("real")
    mz = int(np.argmax(r.ked[2]))
    g = s.connectivity[:, s.element_names.index("right_r")]
    dw2 = (g @ r.shapes[:, mz]) ** 2
    df_dk = dw2 / (2 * (2 * np.pi) ** 2 * r.natural_frequency_hz[mz])
    # Two symmetric eigensolutions: omega_z^2 carries n eps |M^-1 K|, n eps (f_max / f_z)^2 ~ 1e-14 relative
    # (f_max / f_z = 2.5); 1e-12 leaves 100x.
    assert q0[0] == pytest.approx(r.natural_frequency_hz[mz], rel=1e-12)
    # Central differences with step h in u: truncation ~h^2 = 1e-12, round-off (f's relative error, ~40 eps,
    # over h) ~eps f / (h f'); 100 times the latter.
    fd = 100 * EPS * q0[0] / (prob.h * abs(dQ[0, 0])) + prob.h**2
    assert dQ[0, 0] / (var.upper - var.lower) == pytest.approx(df_dk, rel=fd)


@pytest.mark.timeout(120)
def test_pareto_front_is_non_dominated_and_spans_the_anchors():
    s = am.load_system(REPO / "systems" / "pendulum_3mount.toml")
    vars_ = [Variable("torque_rod", "stiffness.q", 50e3, 500e3), Variable("torque_rod", "position.z", -0.3, 0.0)]
    objs = [ROLL, Goal(Quantity("transmitted_force", frequency_hz=26.7), "min")]
    res = optimize_layout(s, vars_, objs, starts=2, pareto_points=6)
    P = res.pareto.values
    assert len(P) >= 3
    # maximise column 0, minimise column 1: along the front, better roll decoupling costs force
    order = np.argsort(P[:, 0])
    assert np.all(np.diff(P[order, 1]) >= -1e-9)
    for i in range(len(P)):
        better = (P[:, 0] >= P[i, 0]) & (P[:, 1] <= P[i, 1]) & ((P[:, 0] > P[i, 0]) | (P[:, 1] < P[i, 1]))
        assert not better.any()


def test_infeasible_optimisation_names_violated_constraints():
    # Vertical bounce of at most 2 Hz with rates bounded below: no layout in the box meets it.
    s = am.load_system(REPO / "systems" / "pendulum_3mount.toml")
    vars_ = [Variable("right", "stiffness.r", 200e3, 600e3), Variable("left", "stiffness.r", 200e3, 600e3)]
    cons = [Constraint(Quantity("frequency", "z"), upper=2.0), Constraint(Quantity("tra_angle"), upper=90.0)]
    res = optimize_layout(s, vars_, ROLL, cons, starts=2)
    assert not res.feasible
    assert len(res.violations) == 1 and "frequency of mode z <= 2 Hz violated" in res.violations[0]
    with pytest.raises(SolverError, match="no feasible layout.*frequency of mode z"):
        res.raise_if_infeasible()


@pytest.mark.parametrize("make, match", [
    (lambda: Variable("m0", "stiffness.r", 3e5, 1e5), "bounds reversed"),
    (lambda: Variable("m0", "stiffnes.r", 1e5, 3e5), "parameter 'parameter' = 'stiffnes.r'.*must be one of"),
    (lambda: Constraint(Quantity("frequency", "z"), 7.0, 5.0), "bounds reversed"),
    (lambda: Quantity("frequency"), "'mode' is required"),
    (lambda: Quantity("frequency", "yaw"), "mode.*'yaw'"),
    (lambda: Quantity("transmitted_force"), "frequency_hz"),
], ids=["bounds-reversed", "unknown-parameter", "constraint-reversed", "mode-missing", "mode-unknown",
        "force-without-frequency"])
def test_bad_specification_objects(make, match):
    with pytest.raises(ParameterError, match=match):
        make()


def test_unknown_mount_and_infeasible_constraint_sets():
    s = v_layout(10.0)
    with pytest.raises(ParameterError, match="unknown mount 'm9'"):
        optimize_layout(s, [Variable("m9", "stiffness.r", 1e5, 3e5)], ROLL)
    var = [Variable("m0", "stiffness.r", 1e5, 3e5)]
    with pytest.raises(ParameterError, match="infeasible constraint set.*5 <= frequency of mode z <= 7.*8 <= freq"):
        optimize_layout(s, var, ROLL, [Constraint(Quantity("frequency", "z"), 5, 7),
                                       Constraint(Quantity("frequency", "z"), 8, 9)])
    with pytest.raises(ParameterError, match="infeasible constraint set.*outside the possible range 0 to 100"):
        optimize_layout(s, var, ROLL, [Constraint(Quantity("decoupling", "roll"), lower=101.0)])
    with pytest.raises(ParameterError, match="one or two goals"):
        optimize_layout(s, var, [ROLL] * 3)


def test_rate_of_hydraulic_element_cannot_be_a_variable():
    s = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    with pytest.raises(ParameterError, match="engine_r is a HydraulicMount.*cannot be a variable"):
        optimize_layout(s, [Variable("engine", "stiffness.r", 1e5, 3e5)], ROLL)


def test_static_deflection_quantity_closed_form():
    # Symmetric V layout under its weight and no torque: pure bounce, each mount carries m g / 4 vertically.
    theta = 15.0
    s = v_layout(theta)
    model = LayoutModel(s, [Variable(ALL, "orientation.x", 0, 30, factors=(1, -1, 1, -1))],
                        static=StaticLoad(torque_nm=0.0))
    val = model.evaluate([[theta]], [Quantity("static_deflection")])[0, 0]
    t = np.radians(theta)
    kzz = KQ * np.sin(t) ** 2 + KR * np.cos(t) ** 2  # vertical rate of one inclined mount
    # a solve with the layout's stiffness: n eps kappa(K) (kappa ~ 30), 100 times it
    rtol = 100 * 6 * EPS * np.linalg.cond(s.matrices()[1])
    np.testing.assert_allclose(val, 1e3 * 100.0 * 9.81 / (4 * kzz), rtol=rtol)


def _complex_values(system):
    """Bounce frequency, roll frequency and TRA angle of the complex modes, picked by kinetic energy (the
    quantities' definitions), straight from the single-system eigensolution (a near-tie warning of the
    mode assignment is the study's to report, not this test's)."""
    import warnings

    from activemount.system.modes import ModeAssignmentWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModeAssignmentWarning)
        c = system.modes("complex")
    return (float(c.natural_frequency_hz[int(np.argmax(c.ked[c.dof_names.index("z")]))]),
            float(c.natural_frequency_hz[c.roll_mode]), float(c.tra_alignment_deg))


def test_feasible_means_met_on_the_complex_modes_the_study_judges():
    # Mount D stiffens with frequency and damping mixes the close bounce and roll modes, so a layout on the
    # static-rate bounds can miss them on the complex modes.  Unverified, the search calls such a layout
    # feasible; verified (the default), the returned layout meets every bound on both bases.
    from activemount.io.specs import load_optimization_spec

    spec = load_optimization_spec(REPO / "designs" / "layout_optimisation.toml")
    plain = spec.run(starts=2, verify=False)
    assert plain.feasible and plain.study_checks is None
    fz, froll, angle = _complex_values(plain.system)
    assert not (5.0 <= fz <= 7.0 and 7.0 <= froll <= 10.0 and angle <= 10.0), "the case needs a disagreement"

    res = spec.run(starts=2)
    assert res.feasible and res.study_checks.passed and "as activemount study judges it" in res.message
    fz, froll, angle = _complex_values(res.system)
    tol = 1e-9 * 10.0  # the study's own test: rtol 1e-9 of the bound (Constraint.satisfied)
    assert 5.0 - tol <= fz <= 7.0 + tol and 7.0 - tol <= froll <= 10.0 + tol and angle <= 10.0 + tol
    r = res.system.modes("real")  # and still on the static rates the search judged
    assert _within(r.tra_alignment_deg, 0.0, 10.0) and _within(r.natural_frequency_hz[r.roll_mode], 7.0, 10.0)
    assert "complex modes" in res.summary() and res.to_dict()["study_basis"]["passed"]


def test_a_layout_the_study_would_reject_is_not_called_feasible():
    # A bound on the bounce frequency half-way between its static-rate and its complex-mode value: the
    # static-rate mode meets it, the complex mode does not, and one angle moved by +-1 deg cannot close a gap of
    # several tenths of a hertz.
    from activemount.io.specs import load_optimization_spec

    spec = load_optimization_spec(REPO / "designs" / "layout_optimisation.toml")
    s = spec.system
    r = s.modes("real")
    fz_static = float(r.natural_frequency_hz[int(np.argmax(r.ked[2]))])
    fz_complex = _complex_values(s)[0]
    assert abs(fz_complex - fz_static) > 0.2, "the case needs the two bases apart"
    mid = 0.5 * (fz_static + fz_complex)
    only_real = Constraint(Quantity("frequency", "z"), **({"lower": mid} if fz_static > mid else {"upper": mid}))
    var = Variable("front", "orientation.x", 29.0, 31.0)  # too little freedom to bring the complex mode down
    res = optimize_layout(s, [var], ROLL, [only_real], static=spec.static, starts=1)
    assert res.violations == [] and not res.feasible
    assert "no layout found that meets every constraint as activemount study judges it" in res.message
    assert "not met on the complex modes" in res.message
    with pytest.raises(SolverError, match="as activemount study judges it"):
        res.raise_if_infeasible()
