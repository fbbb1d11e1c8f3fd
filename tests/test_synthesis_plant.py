"""Generalized plant builder and scaling (activemount.synthesis.plant)."""

from __future__ import annotations

import control
import numpy as np
import pytest

from activemount.errors import ParameterError
from activemount.synthesis import as_generalized_plant, generalized_plant
from activemount.synthesis.examples import hydraulic_mass, mass_spring_damper, two_mount_bar

from helpers import resolvent_condition

EPS = np.finfo(float).eps
#: Well-conditioned FRFs (4-state loops: cond(sI - A) <= 14, |1 - K P| >= 1; a constant feedthrough): ~eps cond, x300.
RTOL_LOOP = 1e-12


def _fr(sys, w):
    H = np.asarray(sys(1j * np.asarray(w)))
    return H.reshape(sys.noutputs, sys.ninputs, -1)


def _max_cond(sys, w):
    """Largest condition number of ``j w I - A`` over ``w``: what an FRF evaluation's round-off is amplified by."""
    return float(np.max(resolvent_condition(sys.A, w)))


def test_signals_weights_noise_and_effort_are_placed():
    G = mass_spring_damper()
    s = control.tf("s")
    Wf = 1e-2 / (s / 600.0 + 1)
    gp = generalized_plant(G, w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=["x"],
                           weights={"F_d": 100.0, "F_T": Wf, "u:F_a": 5e-3}, noise={"x": 1e-6})
    assert gp.w == ["F_d", "n:x"] and gp.u == ["F_a"] and gp.z == ["F_T", "u:F_a"] and gp.y == ["x"]
    assert (gp.nmeas, gp.ncon, gp.nstates) == (1, 1, 3)
    w = np.geomspace(1.0, 1e4, 30)
    P = _fr(gp.physical, w)
    Gf = _fr(G, w)
    iF, ix = list(G.output_labels).index("F_T"), list(G.output_labels).index("x")
    wf = _fr(Wf, w)[0, 0]
    # the weighted plant's FRF against the product of FRFs: round-off up to eps cond(jwI - A) (3e6 here); atol=0,
    # since np.allclose's default atol 1e-8 exceeds the smallest responses (3e-8)
    rtol = EPS * _max_cond(gp.physical, w)
    # z_F = Wf * F_T, with F_T driven by 100 * w_F and by u.
    assert np.allclose(P[0, 0], wf * Gf[iF, 0] * 100.0, rtol=rtol, atol=0)
    assert np.allclose(P[0, 2], wf * Gf[iF, 1], rtol=rtol, atol=0)
    # Effort output: 5e-3 * u, no dependence on w.
    assert np.allclose(P[1, 2], 5e-3) and np.allclose(P[1, :2], 0.0)
    # Measurement: x + 1e-6 * n.
    assert np.allclose(P[2, 0], 100.0 * Gf[ix, 0], rtol=rtol, atol=0)
    assert np.allclose(P[2, 1], 1e-6, rtol=RTOL_LOOP, atol=0) and np.allclose(P[2, 2], Gf[ix, 1], rtol=rtol, atol=0)


def test_scaling_keeps_w_to_z_and_rescales_u_and_y():
    gp = generalized_plant(hydraulic_mass(raw_si_states=True), w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"],
                           y=["F_T"], weights={"F_d": 100.0, "F_T": 1e-2, "u:F_a": 5e-3}, noise={"F_T": 1.0})
    w = np.geomspace(0.5, 5e3, 40)
    Ps, Pp = _fr(gp.P, w), _fr(gp.physical, w)
    nw, nz = len(gp.w), len(gp.z)
    # the raw-SI realization has cond(jwI - A) up to 1e17 (the scaled one ~1e2), so its FRF is trusted relative
    # to each block's peak only (dynamic range 3e5); 1e-7 of the peak catches a wrong scale factor
    def close(a, b):
        return np.allclose(a, b, rtol=1e-7, atol=1e-7 * np.abs(b).max())

    assert close(Ps[:nz, :nw], Pp[:nz, :nw])
    Su, Sy = gp.u_scale[0], gp.y_scale[0]
    assert close(Ps[:nz, nw:], Pp[:nz, nw:] * Su)
    assert close(Ps[nz:, :nw], Pp[nz:, :nw] / Sy)
    c = gp.condition_numbers()
    assert c["physical"] > 1e15 and c["scaled"] < 1e3


def test_unscale_controller_round_trip():
    gp = generalized_plant(two_mount_bar(), w=["T"], u=["front_u", "rear_u"],
                           z=["front_F", "rear_F", "u:front_u", "u:rear_u"], y=["front_d", "rear_d"],
                           weights={"u:front_u": 1e-3, "u:rear_u": 1e-3}, noise={"front_d": 1e-6, "rear_d": 1e-6})
    rng = np.random.default_rng(1)
    K = control.ss(-np.eye(2) * 10, rng.normal(size=(2, 2)), rng.normal(size=(2, 2)), rng.normal(size=(2, 2)),
                   inputs=gp.y, outputs=gp.u)
    K2 = gp.unscale_controller(gp.scale_controller(K))
    w = np.geomspace(1, 100, 5)
    # the scales are powers of two (exact) and jwI + 10 I has cond 1: round-off of a few operations
    assert np.allclose(_fr(K2, w), _fr(K, w), rtol=1e-12)
    assert list(K2.input_labels) == ["front_d", "rear_d"]


def test_partitioned_statespace_needs_nmeas_and_ncon():
    P = control.ss(-1.0, [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(ParameterError, match="needs 'nmeas' and 'ncon'"):
        as_generalized_plant(P)
    gp = as_generalized_plant(P, nmeas=1, ncon=1)
    assert gp.plant is None and gp.w == list(P.input_labels[:1])


@pytest.mark.parametrize("kwargs, match", [
    (dict(w=["T"]), r"'w' names 'T', which is not a plant input"),
    (dict(z=["u:F_d"]), r"'z' entry 'u:F_d' names 'F_d', which is not in u"),
    (dict(y=["nope"]), r"'y' names 'nope', which is neither a plant output nor an exogenous input"),
    (dict(y=["F_a"]), r"'y' names 'F_a', a control input .* the controller knows its own command"),
    (dict(u=["F_d"]), r"signals \['F_d'\] are in both 'w' and 'u'"),
    (dict(weights={"v": 2.0}), r"weight given for 'v', which is neither in w"),
    (dict(weights={"F_T": 0.0}), r"'weight of F_T' = 0 violates the rule: must be non-zero"),
    (dict(weights={"F_T": control.tf([1.0, 0.0], [1.0])}), r"weight of 'F_T' is improper"),
    (dict(weights={"F_T": control.tf([1.0], [1.0, -1.0])}), r"weight of 'F_T' must be stable"),
    (dict(noise={"F_T": 1.0}), r"noise given for 'F_T', which is not a measurement"),
], ids=["bad_w", "bad_effort", "bad_y", "y_is_u", "w_and_u", "stray_weight", "zero_weight", "improper", "unstable",
        "noise_not_measured"])
def test_bad_definitions_are_named(kwargs, match):
    args = dict(w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=["x"])
    args.update(kwargs)
    with pytest.raises(ParameterError, match=match):
        generalized_plant(mass_spring_damper(), **args)


def test_a_measured_reference_is_the_exogenous_input_plus_its_noise():
    # y = [F_d (the disturbance itself, a measured reference), x]: the reference row is the
    # physical input (100 * w_F), not passed through the plant, with its own sensor noise.
    G = mass_spring_damper()
    gp = generalized_plant(G, w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=["F_d", "x"],
                           weights={"F_d": 100.0, "u:F_a": 5e-3}, noise={"F_d": 0.5, "x": 1e-6})
    assert gp.y == ["F_d", "x"] and gp.w == ["F_d", "n:F_d", "n:x"]
    assert gp.y_reference == ("F_d",) and gp.y_physical == ("x",)
    w = np.geomspace(1.0, 1e4, 20)
    P = _fr(gp.physical, w)
    ix = list(G.output_labels).index("x")
    iy = len(gp.z)  # first measurement row
    assert np.allclose(P[iy, 0], 100.0) and np.allclose(P[iy, 1], 0.5) and np.allclose(P[iy, 2:], 0.0)
    assert np.allclose(P[iy + 1, 0], 100.0 * _fr(G, w)[ix, 0], rtol=EPS * _max_cond(gp.physical, w), atol=0)
    # the scaled problem keeps w -> z and makes the reference row of unit size
    Ps = _fr(gp.P, w)
    assert np.allclose(Ps[iy, 0], 100.0 / gp.y_scale[0])


def test_close_loop_by_names_is_the_feedback_loop_even_through_both_feedthroughs():
    # u = K y (positive feedback) with D != 0 in the plant's y/u path and in K: an algebraic loop that
    # control.interconnect refuses; close_loop must equal control.feedback on the same loop, and
    # control.interconnect where there is no algebraic loop.
    from activemount.synthesis.loop import close_loop

    rng = np.random.default_rng(3)
    A = -np.diag([1.0, 2.0, 5.0]) + 0.3 * rng.standard_normal((3, 3))
    P = control.ss(A, rng.standard_normal((3, 2)), rng.standard_normal((2, 3)), [[0.0, 0.4], [0.2, 0.0]],
                   inputs=["T", "u"], outputs=["y", "F"])
    K = control.ss([[-3.0]], [[1.0]], [[0.7]], [[-0.5]], inputs=["y"], outputs=["u"])
    cl = close_loop(P, K, inputs=["T"], outputs=["F", "y", "u"])
    assert cl.input_labels == ["T"] and cl.output_labels == ["F", "y", "u"]
    # control.feedback: y/u loop of P with K (sign +1), then F from the same loop, as transfer functions
    s = 1j * np.array([0.3, 1.0, 4.0, 20.0])
    Pf = np.asarray(P(s))  # (out, in, f)
    Kf = np.asarray(K(s)).ravel()
    Pyu_cl = np.asarray(control.feedback(P[0, 1], K, sign=1)(s)).ravel()  # y/u with the loop closed
    u = Kf * Pf[0, 0] / (1 - Kf * Pf[0, 1])
    assert np.allclose(Pyu_cl, Pf[0, 1] / (1 - Kf * Pf[0, 1]))
    H = np.asarray(cl(s))[:, 0, :]
    # atol=0: every entry here is >= 0.03, no zero for an absolute floor to cover
    assert np.allclose(H[2], u, rtol=RTOL_LOOP, atol=0)
    assert np.allclose(H[1], Pf[0, 0] + Pf[0, 1] * u, rtol=RTOL_LOOP, atol=0)
    assert np.allclose(H[0], Pf[1, 0] + Pf[1, 1] * u, rtol=RTOL_LOOP, atol=0)
    # a strictly proper controller with a measured reference: interconnect agrees by names
    K2 = control.ss([[-3.0]], [[1.0, 2.0]], [[0.7]], [[0.0, 0.0]], inputs=["T", "y"], outputs=["u"])
    ic = control.interconnect([P, K2], inplist=["T"], outlist=["F", "u"], inputs=["T"], outputs=["F", "u"])
    assert np.allclose(np.asarray(ic(s)), np.asarray(close_loop(P, K2, inputs=["T"], outputs=["F", "u"])(s)),
                       rtol=RTOL_LOOP, atol=0)


def test_close_loop_names_what_does_not_fit():
    from activemount.synthesis.loop import close_loop

    P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], inputs=["T", "u"], outputs=["F"])
    with pytest.raises(ParameterError, match=r"controller input 'x' names no plant output or input"):
        close_loop(P, control.ss([], [], [], [[1.0]], inputs=["x"], outputs=["u"]))
    with pytest.raises(ParameterError, match=r"controller outputs \['v'\] are not plant inputs"):
        close_loop(P, control.ss([], [], [], [[1.0]], inputs=["F"], outputs=["v"]))
    with pytest.raises(ParameterError, match=r"measures the references \['T'\], which are not among"):
        close_loop(P, control.ss([], [], [], [[1.0]], inputs=["T"], outputs=["u"]), inputs=[])
