"""Linear time-varying mount: stage switching on p_1, semi-analytical solution."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.integrate

from activemount.errors import ParameterError
from activemount.mounts import MOUNT_D, MOUNT_D_NONLINEAR, LTVHydraulicMount, simulate, step_excitation

THREE = LTVHydraulicMount(MOUNT_D, boundaries_pa=(-6e4, 1e5), compliances=(7.29e-11, 2.5e-11, 1.09e-11))


def maxrel(a, b):
    return float(np.max(np.abs(np.asarray(a) - b)) / np.max(np.abs(b)))


def test_equal_stages_are_one_stage():
    # switching with the same compliance on both sides must not change anything (state continuity)
    same = LTVHydraulicMount(MOUNT_D, boundaries_pa=(-2e4, 3e4), compliances=(2.5e-11,) * 3)
    exc = step_excitation(0.0, 3.7, 0.01)
    a = simulate(same, exc, 0.3, dt=1e-4)
    b = simulate(LTVHydraulicMount.single_stage(MOUNT_D), exc, 0.3, dt=1e-4)
    assert len(a.info["switch_times"]) > 4
    # Equal stages: a switch only restarts the same exponential; 3000 steps' round-off ~ N eps = 7e-13.
    assert maxrel(a.signal("F_T"), b.signal("F_T")) < 1e-11


@pytest.mark.parametrize("a, b", [(0.0, 3.7), (3.7, 0.0)], ids=["load", "unload"])
def test_semi_analytical_equals_direct_integration(a, b):
    # independent check: integrate the piecewise-constant-C_1 ODE with solve_ivp, stopping at
    # every boundary crossing (events), and compare with the matrix-exponential solution.
    exc = step_excitation(a, b, 0.01)
    r = simulate(THREE, exc, 0.3, dt=5e-5)
    m = THREE.base

    def f(t, z, k):
        p1, p2, q = z
        C1 = THREE.compliances[k]
        return [(m.A_r * exc.x_dot(t) - q) / C1, q / m.C_2, (p1 - p2 - m.R_i * q) / m.I_i]

    p0 = THREE.equilibrium_pressure(exc.x0)
    z, t0, k = np.array([p0, p0, 0.0]), 0.0, THREE.stage_of(p0)
    ts, ps, switches = [], [], []
    while t0 < 0.3:
        bnd = THREE.boundaries_pa
        evs = []
        if k < len(bnd):  # leaving upwards through the stage's upper boundary
            up = (lambda bp: (lambda t, z, k: z[0] - bp))(bnd[k])
            up.terminal, up.direction = True, 1
            evs.append(up)
        if k > 0:  # leaving downwards through its lower boundary
            dn = (lambda bp: (lambda t, z, k: z[0] - bp))(bnd[k - 1])
            dn.terminal, dn.direction = True, -1
            evs.append(dn)
        sol = scipy.integrate.solve_ivp(f, (t0, 0.3), z, args=(k,), events=evs, rtol=1e-11,
                                        atol=[1e-6, 1e-6, 1e-14], max_step=5e-4, method="DOP853",
                                        dense_output=True)
        sel = (r.time >= t0) & (r.time <= sol.t[-1])
        ts.append(r.time[sel]), ps.append(sol.sol(r.time[sel])[0])
        if sol.status != 1:
            break
        t0, z = float(sol.t[-1]), sol.y[:, -1]
        switches.append(t0)
        k = k + 1 if (k < len(bnd) and abs(z[0] - bnd[k]) < abs(z[0] - bnd[k - 1] if k > 0 else np.inf)) else k - 1
    t = np.concatenate(ts)
    p_ref = np.interp(r.time, t, np.concatenate(ps))  # segments cover the grid; interp only merges them
    # the LTV solution takes x_dot linear between samples: error ~ (h^2/12)(pi/T_r)^2 = 2e-5 here
    assert maxrel(r.signal("p_1"), p_ref) < 1e-4
    np.testing.assert_allclose(r.info["switch_times"], switches, atol=2e-6)


def test_stage_is_consistent_with_pressure_and_volume_is_conserved():
    exc = step_excitation(3.7, 0.0, 0.01)
    r = simulate(THREE, exc, 0.3, dt=1e-4)
    p1, p2, x = r.signal("p_1"), r.signal("p_2"), r.signal("x")
    assert all(THREE.stage_of(p) == k for p, k in zip(p1, r.info["stage"]))
    assert {0, 1, 2} <= set(r.info["stage"].tolist())
    V = np.array([THREE.volume(p) for p in p1]) + MOUNT_D.C_2 * p2
    # the input rate is taken linear between samples, so the displaced volume is the trapezoidal
    # integral of x_dot: relative error (h^2/12) (pi/T_r)^2 = 8.2e-5 for this raised-cosine step
    trapezoid = (1e-4) ** 2 / 12 * (np.pi / 0.01) ** 2
    assert np.max(np.abs(V - MOUNT_D.A_r * x)) < 1.2 * trapezoid * MOUNT_D.A_r * 3.7e-3


def test_from_nonlinear_uses_secant_compliances():
    ltv = LTVHydraulicMount.from_nonlinear(MOUNT_D_NONLINEAR)
    edges = [-0.98e5, -6e4, 1e5, 4e5]
    V = MOUNT_D_NONLINEAR.top.volume(np.array(edges))
    # The same secant quotient as the model's: a few ulp.
    np.testing.assert_allclose(ltv.compliances, np.diff(V) / np.diff(edges), rtol=1e-14)
    assert ltv.compliances[0] > 2.5e-11 > ltv.compliances[2]  # vacuum stage softer, loading stage stiffer
    assert not ltv.base.free_decoupler


@pytest.mark.parametrize("kw, match", [
    (dict(boundaries_pa=(1e5, -1e5), compliances=(1e-11, 2e-11, 3e-11)), r"'boundaries_pa' .*strictly increasing"),
    (dict(boundaries_pa=(0.0,), compliances=(1e-11,)), r"'compliances' .*shape \(2\)"),
    (dict(boundaries_pa=(), compliances=(-1e-11,)), r"'compliances' .*positive"),
], ids=["order", "count", "sign"])
def test_bad_stages(kw, match):
    with pytest.raises(ParameterError, match=match):
        LTVHydraulicMount(MOUNT_D, **kw)
