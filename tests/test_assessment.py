"""The assessment of a mounting system: mounts table, static deflection, requirements, notes."""

import numpy as np
import pytest

import activemount as am
from activemount.assessment import (
    check_requirements,
    frequency_shift_notes,
    mount_table,
    negative_energy_notes,
    static_deflection,
)
from activemount.sweep.optimize import Constraint
from activemount.sweep.quantities import Quantity, StaticLoad

from helpers import REPO, softened_transverse, symmetric_system

ACTIVE = REPO / "systems" / "powertrain_1active_3passive.toml"
#: The table reports the element's own evaluation: the same arithmetic, so round-off only (1e-12 is 4.5e3 eps).
SAME_EVALUATION = 1e-12


@pytest.fixture(scope="module")
def active():
    s = am.load_system(ACTIVE)
    return s, s.modes("real"), s.modes("complex")


def test_mount_table_rates_are_the_elements(active):
    s = active[0]
    t = mount_table(s, f_hz=(5.0, 50.0))
    assert len(t.rows) == 3 * len(s.mounts)
    for row, e in zip(t.rows, s.elements):
        assert row["k_static_n_per_m"] == pytest.approx(e.static_stiffness, rel=SAME_EVALUATION)
        K = e.dynamic_stiffness(50.0)
        assert row["dynamic"][1]["stiffness_n_per_m"] == pytest.approx(abs(K), rel=SAME_EVALUATION)
    v = t.rows[3]  # transmission p: Voigt, |K| = sqrt(k^2 + (omega c)^2) in closed form
    assert v["model"] == "voigt" and v["preset"] is None
    assert v["dynamic"][1]["stiffness_n_per_m"] == pytest.approx(np.hypot(120e3, 2 * np.pi * 50.0 * 240.0))
    engine_r = t.rows[2]
    assert engine_r["model"] == "active-hydraulic" and engine_r["preset"] == "active_mount_D" and engine_r["active"]
    # active_mount_D's track resonance sqrt((C_1 + C_2) / (C_1 C_2 I_i)) / 2 pi, quoted to its two decimals
    assert engine_r["track_resonance_hz"] == pytest.approx(19.09, abs=0.01)


def test_static_deflection_of_a_symmetric_layout_in_closed_form():
    # four equal mounts at one height, symmetric about the CG: each carries a quarter of the weight on its r axis
    m, kr = 100.0, 3e5
    s = symmetric_system(m=m, h=0.1, k=(1e5, 2e5, kr))
    st = static_deflection(s, torque_nm=0.0, gravity=(0.0, 0.0, -9.8))
    # A 6x6 solve with a well-conditioned stiffness (rates within 3x, lever arms 0.1-0.3 m): ~1e2 eps relative;
    # rtol 1e-12 is 4.5e3 eps.  The components zero by symmetry are round-off of the largest one: atol 1e-12 of
    # it (8e-4 m, 245 N) is 1e-15 m and 1e-9 N (rounded up).
    for pm in st.cases[0]["per_mount"]:
        np.testing.assert_allclose(pm["deflection_m"], [0.0, 0.0, -m * 9.8 / (4 * kr)], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(pm["force_n"], [0.0, 0.0, -m * 9.8 / 4], rtol=1e-12, atol=1e-9)


def test_static_loads_balance_the_weight_and_the_torque(active):
    s = active[0]
    T = 150.0
    st = static_deflection(s, torque_nm=T, gravity=(0.0, 0.0, -9.81))
    weight = s.powertrain.mass * np.array([0.0, 0.0, -9.81])
    moments = []
    for case in st.cases:
        # Force balance is the residual of a backward-stable solve, ~n eps |K| |x| whatever the conditioning:
        # ~1e-12 of the mount forces (1e3 N); 1e-9 (N and relative) leaves 1e3 for the sum over the mounts.
        np.testing.assert_allclose(case["mount_forces_sum_n"], weight, rtol=1e-9, atol=1e-9)
        F = [m.rotation @ np.array(pm["force_n"]) for m, pm in zip(s.mounts, case["per_mount"])]
        moments.append(sum(np.cross(m.position - s.powertrain.cg, f) for m, f in zip(s.mounts, F)))
    # the torque cases differ from the weight case by the reaction torque about the crank axis, either sign
    for sign, M in ((1, moments[1]), (-1, moments[2])):
        np.testing.assert_allclose(M - moments[0], sign * T * s.powertrain.crank_axis, atol=1e-8)
    assert st.largest_deflection_mm == pytest.approx(1e3 * max(pm["deflection_norm_m"]
                                                             for pm in st.cases[1]["per_mount"]))


def test_requirement_values_with_static_rates_agree_with_the_batched_engine(active):
    # two computations of the optimiser's quantities: the single system's modes here, the batched engine there
    from activemount.sweep.batch import designs_from_system
    from activemount.sweep.quantities import evaluate_designs

    s, real, cplx = active
    qs = [Quantity("frequency", mode="z"), Quantity("frequency", mode="roll"), Quantity("decoupling", mode="roll"),
          Quantity("decoupling", mode="ry"), Quantity("tra_angle"), Quantity("static_deflection"),
          Quantity("transmitted_force", frequency_hz=26.7)]
    cons = [Constraint(q, upper=1e9) for q in qs]
    st = static_deflection(s, torque_nm=120.0)
    checks = check_requirements(s, cons, real, cplx, st)
    batch = evaluate_designs(designs_from_system(s, 1), qs, kind="real", static=StaticLoad(torque_nm=120.0))[0]
    # Two eigensolver routes: mode shapes (decoupling, TRA) carry round-off ~ eps / (relative gap of the
    # eigenvalues omega^2); 1e4 times that allows for the LAPACK driver and BLAS order.  A wrong quantity is O(1).
    w2 = np.sort(real.natural_frequency_hz) ** 2
    bound = 1e4 * np.finfo(float).eps / np.min(np.diff(w2) / w2[-1])
    for c, ref in zip(checks.checks, batch):
        assert c.value_static == pytest.approx(ref, rel=bound), c.key
        assert c.pass_static and c.pass_complex


def test_requirement_pass_and_fail_and_complex_values(active):
    s, real, cplx = active
    roll = cplx.roll_mode
    f_roll = cplx.natural_frequency_hz[roll]
    # a band too narrow for the static-rate roll frequency (7.249 Hz) but holding the complex one (7.241 Hz)
    cons = [Constraint(Quantity("frequency", mode="roll"), lower=f_roll - 0.004, upper=f_roll + 0.004),
            Constraint(Quantity("damping_ratio", mode="roll"), lower=0.5)]
    checks = check_requirements(s, cons, real, cplx, static_deflection(s))
    band, damping = checks.checks
    assert band.value_complex == pytest.approx(f_roll) and band.pass_complex is True
    assert band.value_static == pytest.approx(real.natural_frequency_hz[real.roll_mode]) and band.pass_static is False
    assert damping.value_static is None and damping.pass_static is None
    assert damping.value_complex == pytest.approx(cplx.damping_ratio[roll]) and damping.pass_complex is False
    assert not checks.passed and "FAIL" in checks.summary()


def test_frequency_shift_note_explains_the_pitch_mode(active):
    s, real, cplx = active
    (note,) = frequency_shift_notes(s, real, cplx)
    v = note.values
    assert v["dominant_dof"] == "ry" and v["element"] == "engine_r"
    # the pitch mode at the static rates and with the complex (frequency-dependent) rates, quoted to 0.1 Hz
    assert v["static_rates_hz"] == pytest.approx(24.0, abs=0.1) and v["complex_hz"] == pytest.approx(35.5, abs=0.1)
    # the hydraulic element stiffens above its track resonance: the rates at the complex frequency explain the mode
    assert v["k_at_complex_hz_n_per_m"] > 2 * v["k_static_n_per_m"] and v["complex_hz"] > v["track_resonance_hz"]
    assert v["real_at_complex_rates_hz"] == pytest.approx(v["complex_hz"], rel=0.01)


def test_constant_rate_system_has_no_frequency_shift_note():
    s = am.load_system(REPO / "systems" / "pendulum_3mount.toml")
    assert frequency_shift_notes(s, s.modes("real"), s.modes("complex")) == []


def test_negative_energy_note_splits_own_and_coupling_terms(active):
    s, real, cplx = active
    notes = negative_energy_notes(s, [real, cplx])
    assert {n.values["kind"] for n in notes} == {"real", "complex"}
    M = s.mass_matrix()
    for n, modes in zip(notes, (real, cplx)):
        v = n.values
        i, r = s.dof_names.index(v["dof"]), v["mode"] - 1
        assert v["ked_percent"] == pytest.approx(modes.ked[i, r]) and v["ked_percent"] < 0 <= v["own_term_percent"]
        # The note leaves out coupling terms below 0.005 %; a rotational DOF has at most two partners (products
        # of inertia), so the listed terms sum to the entry within 2 x 0.005 = 0.01 %.
        assert v["own_term_percent"] + sum(v["coupling_terms_percent"].values()) == pytest.approx(v["ked_percent"],
                                                                                              abs=0.01)
        # only the products of inertia couple (the CG frame's translational block is diagonal)
        assert set(v["coupling_terms_percent"]) <= {"rx", "ry", "rz"} - {v["dof"]}
        assert all(M[i, s.dof_names.index(d)] != 0 for d in v["coupling_terms_percent"])
    c = next(n for n in notes if n.values["kind"] == "complex").values
    # the entry as the note prints it, to two decimals
    assert c["mode"] == 6 and c["dof"] == "rx" and c["ked_percent"] == pytest.approx(-0.68, abs=0.01)


def test_principal_inertia_gives_no_negative_energy():
    s = symmetric_system()
    assert negative_energy_notes(s, [s.modes("real"), s.modes("complex")]) == []


def test_frequency_shift_note_is_skipped_in_words_where_there_are_no_real_modes():
    # A complex mode whose frequency lies where Mount D's storage stiffness is negative: no real modes with the
    # rates at that frequency exist, so that mode's note says it was skipped and why; the others are computed.
    from activemount.mounts import MOUNT_D

    s = softened_transverse()
    real, cplx = s.modes("real"), s.modes("complex")
    K = MOUNT_D.dynamic_stiffness(cplx.natural_frequency_hz)
    shifted = np.abs(cplx.natural_frequency_hz - real.natural_frequency_hz) > 0.1 * real.natural_frequency_hz
    assert np.any(shifted & (K.real < 0)), "the case needs a shifted mode where Re K < 0"
    notes = frequency_shift_notes(s, real, cplx)
    skipped = [n for n in notes if n.values.get("skipped")]
    assert len(skipped) == int(np.sum(shifted & (K.real < 0)))
    for n in skipped:
        f = n.values["complex_hz"]
        assert float(MOUNT_D.dynamic_stiffness(np.array([f]))[0].real) < 0
        assert f"skipped at {f:.1f} Hz" in n.text and "mount engine axis r" in n.text and "N/m" in n.text

