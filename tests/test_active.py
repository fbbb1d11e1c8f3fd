import dataclasses

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from activemount.errors import ParameterError, SystemFileError
from activemount.io import element_from_spec, load_element
from activemount.mounts import (
    ACTIVE_MOUNT_D,
    MOUNT_D,
    MOUNT_D_FREE,
    PIEZO_MOUNT,
    PIEZO_MOUNT_FORCE_LEVER,
    Actuator,
    HydraulicActiveMount,
    PiezoActiveMount,
    VoigtElement,
)

from helpers import RTOL_EXACT, assert_rel_close

F_BAND = np.geomspace(0.1, 500.0, 300)
FIRST_ORDER = Actuator(f_a_hz=120.0)
SECOND_ORDER = Actuator(f_a_hz=80.0, zeta=0.4, stroke_limit_m=0.5e-3)
#: One closed form evaluated two algebraically equal ways in float64 on well-conditioned data: round-off
#: ~10-100 eps (2.2e-16); 1e-12 leaves a margin of 1e1-1e2 for another BLAS or numpy.
RTOL_FORM = 1e-12

MOUNTS = {
    "hydraulic": ACTIVE_MOUNT_D,
    "hydraulic_1st_order": ACTIVE_MOUNT_D.with_actuator(FIRST_ORDER),
    "hydraulic_2nd_order": ACTIVE_MOUNT_D.with_actuator(SECOND_ORDER),
    "piezo": PIEZO_MOUNT,
    "piezo_2nd_order": PIEZO_MOUNT.with_actuator(SECOND_ORDER),
    "piezo_static": PIEZO_MOUNT.replace(b_s=0.0),
}


def ss_cross_point(sys, f_hz):
    """(K_TP, K_TU) from a [x, x_dot, u] -> F_T block."""
    w = 2 * np.pi * np.asarray(f_hz, float)
    H = np.asarray(sys(1j * w))
    return H[0, 0] + 1j * w * H[0, 1], H[0, 2]


def fluid_network_active(m, f_hz):
    """(K_TP, K_TA) by solving the un-eliminated equations of [Review] Fig. 8 (module docstring).

    Unknowns (P1, P2, Qi) for a unit deflection and for a unit actuator
    displacement; independent of the closed form and of the state elimination.
    """
    KTP, KTA = [], []
    for s in 2j * np.pi * np.asarray(f_hz):
        A = np.array([[m.C_1 * s, 0, 1], [0, m.C_2 * s, -1], [-1, 1, m.I_i * s + m.R_i]], dtype=complex)
        rhs = np.array([[m.A_r * s, m.A_A * s], [0, 0], [0, 0]], dtype=complex)
        P1 = np.linalg.solve(A, rhs)[0]
        KTP.append(m.k_r + m.b_r * s + m.A_r * P1[0])
        KTA.append(m.A_r * P1[1])
    return np.array(KTP), np.array(KTA)


def piezo_network(m, f_hz):
    """(K_TP, K_TA) of [Review] Fig. 9 by solving volume, small-piston and top equations together.

    Unknowns (P, Y, F_T) for a unit deflection and a unit free stroke; stack and
    holder combined in series by hand here.
    """
    k_e = 1 / (1 / m.k_p + 1 / m.k_h)
    out = []
    for s in 2j * np.pi * np.asarray(f_hz):
        A = np.array([
            [m.C, -m.A_s, 0],                                   # C P - A_s Y = A_L X
            [m.A_s, k_e + m.k_s + m.b_s * s, 0],                # A_s P + (k_e + k_s + b_s s) Y = k_e X_A
            [-m.A_L, 0, 1],                                     # F_T - A_L P = (k_r + k_L + (b_r + b_L) s) X
        ], dtype=complex)
        rhs = np.array([[m.A_L, 0], [0, k_e], [m.k_r + m.k_L + (m.b_r + m.b_L) * s, 0]], dtype=complex)
        out.append(np.linalg.solve(A, rhs)[2])
    out = np.array(out)
    return out[:, 0], out[:, 1]


def hautus_minimal(sys):
    A, B, C = (np.asarray(M, float) for M in (sys.A, sys.B, sys.C))
    n = A.shape[0]
    for lam in np.linalg.eigvals(A):
        M = A - lam * np.eye(n)
        # Numerical rank: eigvals and the SVD are accurate to ~eps |M|; 1e-9 |M| is far above that, below a real rank.
        if np.linalg.matrix_rank(np.hstack([M, B]), tol=1e-9 * np.linalg.norm(np.hstack([M, B]))) < n:
            return False
        if np.linalg.matrix_rank(np.vstack([M, C]), tol=1e-9 * np.linalg.norm(np.vstack([M, C]))) < n:
            return False
    return True


# ------------------------------------------------------------ hydraulic
def test_hydraulic_closed_form_equals_fluid_network():
    KTP, KTA = fluid_network_active(ACTIVE_MOUNT_D, F_BAND)
    assert_rel_close(ACTIVE_MOUNT_D.K_TP(F_BAND), KTP, RTOL_EXACT, "K_TP vs fluid network")
    assert_rel_close(ACTIVE_MOUNT_D.K_TA(F_BAND), KTA, RTOL_EXACT, "K_TA vs fluid network")


def test_hydraulic_K_TA_is_area_ratio_times_fluid_part():
    # Issue 6 closed form: K_TA = (A_A / A_r) (K_TP - k_r - b_r s)
    m = ACTIVE_MOUNT_D
    s = 2j * np.pi * F_BAND
    assert_rel_close(m.K_TA(F_BAND), m.A_A / m.A_r * (m.K_TP(F_BAND) - m.k_r - m.b_r * s), 1e-12, "K_TA")


def test_hydraulic_K_TP_is_mount_D():
    assert np.array_equal(ACTIVE_MOUNT_D.K_TP(F_BAND), MOUNT_D.dynamic_stiffness(F_BAND))
    assert ACTIVE_MOUNT_D.passive == MOUNT_D


def test_hydraulic_static_and_blocked_limits_hand_derived():
    A_r, A_A, C_1, C_2 = 3.31e-3, 0.25 * 3.31e-3, 2.5e-11, 2.4e-9
    # Static: fluid volume A_A x_A shared by both chambers, p_1 = p_2 = A_A x_A / (C_1 + C_2).
    assert complex(ACTIVE_MOUNT_D.K_TA(0.0)) == pytest.approx(A_r * A_A / (C_1 + C_2), rel=1e-12)
    assert ACTIVE_MOUNT_D.static_active_stiffness == pytest.approx(A_r * A_A / (C_1 + C_2), rel=1e-12)
    # Track blocked (high frequency): the volume stays in the upper chamber, p_1 = A_A x_A / C_1.
    assert complex(ACTIVE_MOUNT_D.K_TA(1e5)).real == pytest.approx(A_r * A_A / C_1, rel=1e-4)
    assert abs(complex(ACTIVE_MOUNT_D.K_TA(1e5)).imag) < 1e-2 * A_r * A_A / C_1


@pytest.mark.parametrize("name", list(MOUNTS), ids=list(MOUNTS))
def test_statespace_matches_cross_point_forms(name):
    m = MOUNTS[name]
    KTP, KTU = ss_cross_point(m.statespace(), F_BAND)
    assert_rel_close(KTP, m.K_TP(F_BAND), RTOL_EXACT, f"{name}: K_TP state space")
    assert_rel_close(KTU, m.K_TU(F_BAND), RTOL_EXACT, f"{name}: K_TU state space")
    # The same product K_TA * transfer computed in the element: equal to a few ulp.
    assert_rel_close(m.K_TU(F_BAND), m.K_TA(F_BAND) * m.actuator.transfer(F_BAND), 1e-14, f"{name}: K_TU")


@pytest.mark.parametrize("name", list(MOUNTS), ids=list(MOUNTS))
def test_statespace_is_minimal_and_labelled(name):
    m = MOUNTS[name]
    sys = m.statespace()
    assert sys.input_labels == ["x", "x_dot", "u"] and sys.output_labels == ["F_T"]
    core = 2 if isinstance(m, HydraulicActiveMount) else (1 if m.b_s > 0 else 0)  # (p_1*, q_i) or y_s
    assert sys.nstates == core + m.actuator.order
    if sys.nstates:
        assert hautus_minimal(sys)
        assert control.minreal(sys, verbose=False).nstates == sys.nstates
        assert np.all(np.abs(sys.poles()) > 1.0)  # no pole at s = 0 (no uncontrollable volume integrator)
        assert np.all(sys.poles().real < 0)
    internal = m.statespace(internal=True)
    assert internal.output_labels[0] == "F_T" and "x_A" in internal.output_labels
    assert internal.nstates == sys.nstates


def test_hydraulic_internal_outputs_conserve_volume():
    # C_1 p_1 + C_2 p_2 = A_r x + A_A x_A at every frequency, for both inputs.
    m = ACTIVE_MOUNT_D.with_actuator(SECOND_ORDER)
    sys = m.statespace(internal=True)
    w = 2 * np.pi * F_BAND
    H = np.asarray(sys(1j * w))
    i1, i2, ia = (sys.output_labels.index(n) for n in ("p_1", "p_2", "x_A"))
    vol_x = m.C_1 * (H[i1, 0] + 1j * w * H[i1, 1]) + m.C_2 * (H[i2, 0] + 1j * w * H[i2, 1])
    vol_u = m.C_1 * H[i1, 2] + m.C_2 * H[i2, 2]
    assert_rel_close(vol_x, np.full(w.shape, m.A_r), RTOL_EXACT, "volume per unit deflection")
    assert_rel_close(vol_u, m.A_A * H[ia, 2], RTOL_EXACT, "volume per unit command")
    assert_rel_close(H[ia, 2], SECOND_ORDER.transfer(F_BAND), RTOL_EXACT, "x_A output")


def test_zero_area_is_exactly_the_passive_mount():
    m = ACTIVE_MOUNT_D.replace(A_A=0.0)
    passive = MOUNT_D.statespace()
    active = m.statespace()
    assert np.array_equal(active.A, passive.A)
    assert np.array_equal(active.B[:, :2], passive.B) and np.all(active.B[:, 2] == 0)
    assert np.array_equal(active.C, passive.C)
    assert np.array_equal(active.D[:, :2], passive.D) and active.D[0, 2] == 0
    assert np.all(m.K_TA(F_BAND) == 0)
    assert np.array_equal(m.dynamic_stiffness(F_BAND), MOUNT_D.dynamic_stiffness(F_BAND))


def test_zero_command_response_is_the_passive_mount():
    # Any A_A: with u = 0 the time response to a deflection history is the passive mount's.
    t = np.linspace(0, 0.5, 2001)
    x = 1e-3 * np.sin(2 * np.pi * 15 * t) * (t < 0.3)
    xd = np.gradient(x, t)
    act = control.forced_response(ACTIVE_MOUNT_D.statespace(), t, np.vstack([x, xd, 0 * t])).outputs
    pas = control.forced_response(MOUNT_D.statespace(), t, np.vstack([x, xd])).outputs
    # Same A in both: the 2001-step recursion's round-off grows at most ~N eps = 4e-13 of the peak.
    assert np.max(np.abs(act - pas)) <= 1e-12 * np.max(np.abs(pas))


def test_element_interface():
    for m in (ACTIVE_MOUNT_D, PIEZO_MOUNT):
        assert m.is_active is True
        assert np.array_equal(m.dynamic_stiffness(F_BAND), m.K_TP(F_BAND))
        k, c = m.rates(F_BAND)
        assert_rel_close(k + 2j * np.pi * F_BAND * c, m.K_TP(F_BAND), RTOL_FORM, "rates")
        assert np.ndim(m.K_TA(3.0)) == 0 and m.K_TA([3.0]).shape == (1,)
    assert VoigtElement(k=1.0).is_active is False and MOUNT_D.is_active is False
    # zero-frequency damping of the actuator-held mount: the passive mount's
    assert ACTIVE_MOUNT_D.rates(0.0)[1] == pytest.approx(MOUNT_D.rates(0.0)[1], rel=1e-9)
    assert PIEZO_MOUNT.rates(0.0)[1] == pytest.approx(
        PIEZO_MOUNT.rates(1e-3)[1], rel=1e-6)


# ----------------------------------------------------------------- piezo
@pytest.mark.parametrize("name", ["piezo", "piezo_static"])
def test_piezo_closed_form_equals_network(name):
    m = MOUNTS[name]
    KTP, KTA = piezo_network(m, F_BAND)
    assert_rel_close(m.K_TP(F_BAND), KTP, RTOL_EXACT, "K_TP vs network")
    assert_rel_close(m.K_TA(F_BAND), KTA, RTOL_EXACT, "K_TA vs network")


def test_piezo_static_values_hand_derived():
    # PIEZO_MOUNT_FORCE_LEVER values: k_p = 1e8, k_h = 5e8, A_s = 3e-4, k_s = 1e5, C = 9e-11, A_L = 3e-3,
    # k_L = 5e4, k_r = 1.5e5.  Static: the seal damper carries nothing.
    k_e = 1e8 * 5e8 / 6e8
    k_fL, k_fs, k_sL = 3e-3**2 / 9e-11, 3e-4**2 / 9e-11, 3e-4 * 3e-3 / 9e-11   # 1e5, 1e3, 1e4 N/m
    a = k_e + 1e5
    KTP0 = 1.5e5 + 5e4 + k_fL * a / (a + k_fs)
    KTA0 = k_sL * k_e / (a + k_fs)
    assert PIEZO_MOUNT_FORCE_LEVER.static_stiffness == pytest.approx(KTP0, rel=RTOL_FORM)
    assert PIEZO_MOUNT_FORCE_LEVER.static_active_stiffness == pytest.approx(KTA0, rel=RTOL_FORM)
    # Round values: KTP0 neglects k_fL k_fs / a (4e-6 relative), KTA0 neglects (k_s + k_fs) / k_e (1.2e-3).
    assert KTP0 == pytest.approx(3.0e5, rel=1e-3) and KTA0 == pytest.approx(1.0e4, rel=2e-3)
    # high frequency: the seal damper locks the small piston
    f = 1e7
    K = complex(PIEZO_MOUNT_FORCE_LEVER.K_TP(f)) - 2j * np.pi * f * (150 + 50)
    assert K.real == pytest.approx(1.5e5 + 5e4 + k_fL, rel=1e-3)
    assert abs(complex(PIEZO_MOUNT_FORCE_LEVER.K_TA(f))) < 1e-2 * KTA0


def test_piezo_rigid_fluid_and_holder_give_the_lever_ratio():
    # C -> 0, k_h -> inf, soft rubbers: unloaded top moves X / X_A = -A_s / A_L.
    m = PIEZO_MOUNT_FORCE_LEVER.replace(C=1e-22, k_h=1e16, k_s=1e-3, k_L=1e-3, k_r=1e-3, b_s=1e-3, b_L=1e-3,
                                        b_r=1e-3)
    ratio = -m.K_TA(F_BAND) / m.K_TP(F_BAND)
    assert_rel_close(ratio, np.full(F_BAND.shape, -m.A_s / m.A_L), 1e-6, "lever ratio")
    # Rigid limit: the soft rubbers (1e-3 N/m) against k_e ~ 1e8 N/m leave ~1e-11; the fluid compliance ~1e-7.
    assert m.free_stroke_ratio == pytest.approx(-0.1, rel=1e-6)
    # and in the rigid limit the stack stiffness reaches the top through the lever squared
    assert m.static_stiffness == pytest.approx((3e-3 / 3e-4) ** 2 * 1e8, rel=1e-6)


@settings(max_examples=60, deadline=None)
@given(
    k_p=st.floats(1e6, 1e9), k_h=st.floats(1e6, 1e10), A_s=st.floats(1e-5, 1e-2), k_s=st.floats(0, 1e6),
    b_s=st.floats(0, 1e4), C=st.floats(1e-14, 1e-9), A_L=st.floats(1e-5, 1e-2), k_L=st.floats(0, 1e6),
    b_L=st.floats(0, 1e3), k_r=st.floats(0, 1e6), b_r=st.floats(0, 1e3),
)
def test_piezo_passivity_and_static_actuation_bound(k_p, k_h, A_s, k_s, b_s, C, A_L, k_L, b_L, k_r, b_r):
    m = PiezoActiveMount(k_p=k_p, k_h=k_h, A_s=A_s, k_s=k_s, b_s=b_s, C=C, A_L=A_L, k_L=k_L, b_L=b_L,
                         k_r=k_r, b_r=b_r)
    K = m.K_TP(np.geomspace(0.1, 1e5, 60))
    # Im K >= 0 up to the round-off of its terms, ~10 eps of |K|.
    assert np.all(K.imag >= -1e-12 * np.abs(K))
    # K_TA(0) <= (A_s / A_L) (fluid part of K_TP(0)): k_e / (k_e + k_s) <= 1
    fluid = m.replace(k_r=0.0, k_L=0.0).static_stiffness  # not a difference: k_r may dwarf it
    assert m.static_active_stiffness <= (A_s / A_L) * fluid * (1 + 1e-12)


@settings(max_examples=40, deadline=None)
@given(A_A=st.floats(0, 5e-3), R_i=st.floats(0, 1e9), b_r=st.floats(0, 2e3))
def test_hydraulic_passivity(A_A, R_i, b_r):
    m = ACTIVE_MOUNT_D.replace(A_A=A_A, R_i=R_i, b_r=b_r)
    K = m.K_TP(np.geomspace(0.1, 1e4, 60))
    # Im K >= 0 up to the round-off of its terms, ~10 eps of |K|.
    assert np.all(K.imag >= -1e-12 * np.abs(K))


# ------------------------------------------------------------- actuator
def test_actuator_models():
    f = FIRST_ORDER.f_a_hz
    H1 = complex(FIRST_ORDER.transfer(f))
    assert abs(H1) == pytest.approx(1 / np.sqrt(2), rel=RTOL_FORM)
    assert np.degrees(np.angle(H1)) == pytest.approx(-45.0, rel=RTOL_FORM)
    H2 = complex(SECOND_ORDER.transfer(SECOND_ORDER.f_a_hz))
    assert abs(H2) == pytest.approx(1 / (2 * 0.4), rel=RTOL_FORM)
    assert np.degrees(np.angle(H2)) == pytest.approx(-90.0, rel=RTOL_FORM)
    for a in (Actuator(), FIRST_ORDER, SECOND_ORDER):
        assert complex(a.transfer(0.0)) == 1.0
        sys = a.statespace()
        assert sys.nstates == a.order
        H = np.asarray(sys(2j * np.pi * F_BAND, squeeze=False))[0, 0]
        assert_rel_close(H, a.transfer(F_BAND), RTOL_FORM, f"actuator order {a.order}")


@pytest.mark.parametrize("kwargs, match", [
    (dict(stroke_limit_m=0.0), r"'stroke_limit_m' = 0 .*must be positive"),
    (dict(stroke_limit_m=-1e-3), r"'stroke_limit_m' = -0.001 .*must be positive"),
    (dict(f_a_hz=-5.0), r"'f_a_hz' = -5 .*must be positive"),
    (dict(f_a_hz=50.0, zeta=0.0), r"'zeta' = 0 .*must be positive"),
    (dict(zeta=0.5), r"'zeta' = 0.5 .*needs 'f_a_hz'"),
], ids=["stroke_zero", "stroke_negative", "bandwidth_negative", "zeta_zero", "zeta_alone"])
def test_actuator_bad_input(kwargs, match):
    with pytest.raises(ParameterError, match=rf"Actuator: .*{match}"):
        Actuator(**kwargs)


# ----------------------------------------------------------- bad input
@pytest.mark.parametrize("field, value, match", [
    ("A_r", -3.31e-3, "must be positive"),
    ("A_A", -1e-4, "must be non-negative"),
    ("A_r", 0.0, "must be positive"),
    ("C_1", float("nan"), "must be finite"),
    ("k_r", -1.0, "must be positive"),
], ids=["A_r_negative", "A_A_negative", "A_r_zero", "C_1_nan", "k_r_negative"])
def test_hydraulic_bad_input(field, value, match):
    with pytest.raises(ParameterError, match=rf"HydraulicActiveMount: parameter '{field}' = .*{match}"):
        ACTIVE_MOUNT_D.replace(**{field: value})


@pytest.mark.parametrize("field, value, match", [
    ("A_s", -3e-4, "must be positive"),
    ("A_L", -3e-3, "must be positive"),
    ("C", 0.0, "must be positive"),
    ("k_p", 0.0, "must be positive"),
    ("b_s", -1.0, "must be non-negative"),
], ids=["A_s_negative", "A_L_negative", "C_zero", "k_p_zero", "b_s_negative"])
def test_piezo_bad_input(field, value, match):
    with pytest.raises(ParameterError, match=rf"PiezoActiveMount: parameter '{field}' = .*{match}"):
        PIEZO_MOUNT.replace(**{field: value})


def test_bad_actuator_and_passive_source():
    with pytest.raises(ParameterError, match="'actuator' = .*must be an Actuator"):
        ACTIVE_MOUNT_D.replace(actuator=120.0)
    with pytest.raises(ParameterError, match="free decoupler .*with_fixed_decoupler"):
        HydraulicActiveMount.from_passive(MOUNT_D_FREE, A_A=1e-4)
    with pytest.raises(ParameterError, match="'mount' = .*must be a HydraulicMount"):
        HydraulicActiveMount.from_passive(VoigtElement(k=1.0), A_A=1e-4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        ACTIVE_MOUNT_D.A_A = 1.0


# -------------------------------------------------------------- registry
def test_registry_preset_overrides_and_actuator():
    e = element_from_spec({"model": "active-hydraulic", "preset": "active_mount_D", "A_A": 1e-3,
                           "actuator": {"f_a_hz": 80.0, "zeta": 0.4, "stroke_limit_m": 5e-4}})
    assert isinstance(e, HydraulicActiveMount) and e.A_A == 1e-3 and e.k_r == MOUNT_D.k_r
    assert e.actuator == SECOND_ORDER and e.stroke_limit_m == 5e-4
    p = element_from_spec({"model": "active-piezo", "preset": "piezo_mount", "C": 1e-11})
    assert isinstance(p, PiezoActiveMount) and p.C == 1e-11 and p.k_p == PIEZO_MOUNT.k_p
    explicit = {f: getattr(PIEZO_MOUNT, f) for f in ("k_p", "k_h", "A_s", "k_s", "b_s", "C", "A_L", "k_L",
                                                      "b_L", "k_r", "b_r")}
    assert element_from_spec({"model": "active-piezo", **explicit}) == PIEZO_MOUNT.with_actuator(None)
    limits = {"stroke_limit_m": PIEZO_MOUNT.stroke_limit_m, "force_limit_n": PIEZO_MOUNT.force_limit_n}
    assert element_from_spec({"model": "active-piezo", **explicit, "actuator": limits}) == PIEZO_MOUNT


def test_registry_rejects_bad_tables(tmp_path):
    with pytest.raises(SystemFileError, match="unknown key 'R_d'"):  # no decoupler in this model
        element_from_spec({"model": "active-hydraulic", "preset": "active_mount_D", "R_d": 1e-3}, where="w")
    with pytest.raises(SystemFileError, match=r"w.actuator: unknown key 'bandwidth'"):
        element_from_spec({"model": "active-hydraulic", "preset": "active_mount_D",
                           "actuator": {"bandwidth": 50.0}}, where="w")
    with pytest.raises(SystemFileError, match="preset 'piezo_mount' does not exist; known presets: active_mount_D"):
        element_from_spec({"model": "active-hydraulic", "preset": "piezo_mount"}, where="w")
    with pytest.raises(SystemFileError, match="missing key 'k_h'"):
        element_from_spec({"model": "active-piezo", "k_p": 1e8}, where="w")
    path = tmp_path / "bad.toml"
    path.write_text('model = "active-hydraulic"\npreset = "active_mount_D"\nA_A = -1e-4\n')
    with pytest.raises(SystemFileError, match=r"bad.toml: .*'A_A' = -0.0001 .*non-negative"):
        load_element(path)
    path.write_text('model = "active-hydraulic"\npreset = "active_mount_D"\n[actuator]\nstroke_limit_m = 0.0\n')
    with pytest.raises(SystemFileError, match=r"'stroke_limit_m' = 0 .*positive"):
        load_element(path)


# ---------------------------------------------------------------- plots
def test_cross_point_plot(tmp_path):
    fig = ACTIVE_MOUNT_D.with_actuator(SECOND_ORDER).plot_cross_point(F_BAND, label="active D", command=True)
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) == 3
    from activemount.plotting import save_figure

    save_figure(fig, tmp_path / "kt.png")
    assert (tmp_path / "kt.png").stat().st_size > 0


# -------------------------------------------------------------- monitored signals
@pytest.mark.parametrize("actuator", [None, FIRST_ORDER], ids=["ideal", "first-order"])
def test_chamber_pressure_and_stroke_monitors_closed_form(actuator):
    # p_1 = G(s) (A_r x + A_A x_A) with G = (1 + C_2 s Z) / (C_1 + C_2 + C_1 C_2 s Z), Z = I_i s + R_i:
    # the fluid sees only the displaced volume.  x_A = u times the actuator's transfer.
    m = ACTIVE_MOUNT_D.with_actuator(actuator) if actuator is not None else ACTIVE_MOUNT_D
    s = 2j * np.pi * F_BAND
    Z = m.I_i * s + m.R_i
    G = (1 + m.C_2 * s * Z) / (m.C_1 + m.C_2 + m.C_1 * m.C_2 * s * Z)
    act = np.ones_like(s) if actuator is None else actuator.transfer(F_BAND)
    per_x, per_u = m.monitor_frf(F_BAND)
    assert [n for n, _, _ in m.monitor_signals] == ["x_A", "p_1"]
    # State-space solve of the fluid block vs closed form: ~eps x cond(sI - A) (C_2 / C_1 ~ 100), well below 1e-10.
    assert_rel_close(per_x[1], m.A_r * G, 1e-10, "p_1 per deflection")
    assert_rel_close(per_u[1], m.A_A * G * act, 1e-10, "p_1 per command")
    # x_A does not depend on the deflection: a structural zero of the block (exactly 0).
    np.testing.assert_allclose(per_x[0], 0.0, atol=1e-12)
    assert_rel_close(per_u[0], act, RTOL_FORM, "x_A per command")


def test_system_monitors_agree_by_both_methods_and_with_the_element():
    import activemount as am

    from helpers import REPO

    system = am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml")
    outs = ["engine_x_A", "engine_p_1", "engine_dr"]
    assert outs[0] in system.plant().output_labels and outs[1] in system.output_names()
    f = np.geomspace(0.5, 500, 120)
    ss = np.asarray(system.frf(f, outputs=outs, method="statespace").frdata)
    di = np.asarray(system.frf(f, outputs=outs, method="direct").frdata)
    from helpers import frf_rel_err
    # Direct inversion vs state space: eps x cond(A) (~3e5 for this plant) ~ 1e-10; 1e-8 leaves margin.
    assert frf_rel_err(di, ss) < 1e-8
    # the plant's pressure is the element's: G (A_r d + A_A u) for both inputs (T, engine_u)
    per_x, per_u = system.elements[system.element_names.index("engine_r")].monitor_frf(f)
    assert_rel_close(ss[1, 0], per_x[1] * ss[2, 0], 1e-8, "pressure under torque")
    assert_rel_close(ss[1, 1], per_x[1] * ss[2, 1] + per_u[1], 1e-8, "pressure under the command")


def test_piezo_default_layout_magnifies_the_stack_stroke():
    # Stack on the large piston: A_s = 3e-3, A_L = 3e-4 (lever 10), stiff cylinder C = 7.92e-13.
    m = PIEZO_MOUNT
    assert m.A_s / m.A_L == pytest.approx(10.0)
    k_e = 1e8 * 5e8 / 6e8
    k_fL, k_fs, k_sL = 3e-4**2 / 7.92e-13, 3e-3**2 / 7.92e-13, 3e-3 * 3e-4 / 7.92e-13
    a = k_e + 1e5
    KTP0 = 1.5e5 + 5e4 + k_fL * a / (a + k_fs)
    KTA0 = k_sL * k_e / (a + k_fs)
    # C = 7.92e-13 is rounded to 3 digits so that KTP0 = 3e5: within 1e-3.
    assert m.static_stiffness == pytest.approx(KTP0, rel=RTOL_FORM) and KTP0 == pytest.approx(3.0e5, rel=1e-3)
    assert m.static_active_stiffness == pytest.approx(KTA0, rel=RTOL_FORM)
    # cancelling 0.1 mm of deflection needs less free stroke than a stack gives (0.05-0.1 mm) ...
    assert m.stroke_to_cancel(1e-4) == pytest.approx(1e-4 * KTP0 / KTA0, rel=1e-9)
    assert m.stroke_to_cancel(1e-4) < 0.05e-3
    for f in (10.0, 100.0, 300.0):
        assert m.stroke_to_cancel(1e-4, f) < 0.05e-3
    # ... while the force lever needs millimetres
    assert PIEZO_MOUNT_FORCE_LEVER.stroke_to_cancel(1e-4) > 2e-3


@pytest.mark.parametrize("mount", [PIEZO_MOUNT, PIEZO_MOUNT_FORCE_LEVER], ids=["magnifying", "force-lever"])
def test_stack_static_load_share_is_the_stack_force_of_the_static_block(mount):
    # The block's internal output F_stack per unit static deflection, over the transmitted force.
    blk = mount.statespace(internal=True)
    H = np.asarray(blk(0.0))  # (outputs, inputs) at s = 0
    i_f, i_s = list(blk.output_labels).index("F_T"), list(blk.output_labels).index("F_stack")
    assert mount.stack_static_load_share == pytest.approx(H[i_s, 0] / H[i_f, 0], rel=1e-9)
    # a rigid lever: stack share times stroke ratio is one
    rigid = mount.replace(C=1e-22, k_h=1e16, k_s=1e-3, b_s=1e-3)
    assert rigid.stack_static_load_share * rigid.stroke_to_cancel(1.0) == pytest.approx(1.0, rel=1e-6)
