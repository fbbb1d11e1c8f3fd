"""Shared assembly: K by hand for simple layouts, batched == looped, base terms, reaction wrench, statics."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from activemount.errors import FreeBodyError
from activemount.sweep import designs_from_system
from activemount.sweep.batch import static_deflection_batch
from activemount.system import Base, Mount, MountingSystem, Powertrain
from activemount.system.assembly import (
    assemble,
    base_matrices,
    element_outer_products,
    reaction_wrench,
    rigid_mass_matrix,
    static_deflection,
)
from activemount.system.geometry import connectivity, rotation_matrix

from helpers import symmetric_system

KP, KQ, KR = 1e5, 2e5, 3e5
#: Entries by hand (one or two products) vs G^T diag(k) G (sums of a few): a few eps relative (1e-14 = 45 eps) ...
RTOL_K = 1e-14
#: ... and exact zeros come out as round-off of entries ~1e5 (N/m, N m/rad): ~eps x 1e5 = 2e-11.
ATOL_K = 1e-9


def _one_mount_k(position):
    Gt = connectivity(np.eye(3)[None], np.asarray(position, float)[None])
    return assemble(Gt, [KP, KQ, KR])


def _expected_below_cg(h):
    # Mount at r = (0, 0, -h), axes along x, y, z: the mount point moves by u = t + theta x r, i.e.
    # u_x = x - h ry, u_y = y + h rx, u_z = z; K is the Hessian of (kp u_x^2 + kq u_y^2 + kr u_z^2) / 2.
    K = np.zeros((6, 6))
    K[0, 0], K[0, 4], K[4, 4] = KP, -h * KP, h * h * KP
    K[1, 1], K[1, 3], K[3, 3] = KQ, h * KQ, h * h * KQ
    K[2, 2] = KR
    return K


def _expected_on_x(a):
    # r = (a, 0, 0): u_x = x, u_y = y + a rz, u_z = z - a ry.
    K = np.zeros((6, 6))
    K[0, 0] = KP
    K[1, 1], K[1, 5], K[5, 5] = KQ, a * KQ, a * a * KQ
    K[2, 2], K[2, 4], K[4, 4] = KR, -a * KR, a * a * KR
    return K


@pytest.mark.parametrize("position, expected", [
    ([0, 0, -0.15], _expected_below_cg(0.15)),
    ([0, 0, 0.2], _expected_below_cg(-0.2)),
    ([0.3, 0, 0], _expected_on_x(0.3)),
    ([-0.25, 0, 0], _expected_on_x(-0.25)),
], ids=["below_cg", "above_cg", "on_plus_x", "on_minus_x"])
def test_one_mount_on_a_principal_axis_by_hand(position, expected):
    K = _one_mount_k(position)
    np.testing.assert_allclose(K, expected + expected.T - np.diag(np.diag(expected)), rtol=RTOL_K, atol=ATOL_K)


def test_four_symmetric_mounts_give_a_diagonal_stiffness():
    # Mounts at (+-a, +-b, 0), axes along x, y, z: every coupling term cancels between mirror pairs.
    a, b = 0.3, 0.2
    pos = [[sx * a, sy * b, 0.0] for sx in (1, -1) for sy in (1, -1)]
    K = assemble(connectivity(np.broadcast_to(np.eye(3), (4, 3, 3)), pos), np.tile([KP, KQ, KR], 4))
    expected = np.diag([4 * KP, 4 * KQ, 4 * KR, 4 * KR * b * b, 4 * KR * a * a, 4 * (KP * b * b + KQ * a * a)])
    np.testing.assert_allclose(K, expected, rtol=RTOL_K, atol=ATOL_K)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_batched_assembly_equals_looped_g_diag_k_gt(seed):
    rng = np.random.default_rng(seed)
    Gt = connectivity(rotation_matrix(rng.uniform(-180, 180, (5, 3, 3))), rng.uniform(-0.5, 0.5, (5, 3, 3)))
    k = rng.uniform(1e4, 1e6, (5, 9)) * np.exp(1j * rng.uniform(0, 0.3, (5, 9)))  # complex K_e too
    K = assemble(Gt, k)
    outer = element_outer_products(Gt)
    for n in range(5):
        ref = Gt[n].T @ np.diag(k[n]) @ Gt[n]
        # Batched vs looped sums of 9 products (complex): ~10 eps of the largest entry (atol: entries that cancel).
        np.testing.assert_allclose(K[n], ref, rtol=1e-12, atol=1e-9 * np.abs(ref).max())
        np.testing.assert_allclose(np.tensordot(k[n], outer[n], axes=1), ref, rtol=1e-12,
                                   atol=1e-9 * np.abs(ref).max())


@pytest.mark.parametrize("mass, inertia, shape", [
    (80.0, np.diag([1.0, 2.0, 3.0]), (6, 6)),
    (np.array([80.0, 90.0]), np.diag([1.0, 2.0, 3.0]), (2, 6, 6)),
    (80.0, np.stack([np.diag([1.0, 2.0, 3.0]), np.diag([2.0, 2.0, 3.0])]), (2, 6, 6)),
], ids=["shared", "per_design_mass", "per_design_inertia"])
def test_rigid_mass_matrix_blocks(mass, inertia, shape):
    M = rigid_mass_matrix(mass, inertia)
    assert M.shape == shape
    M = M.reshape(-1, 6, 6)
    m = np.broadcast_to(mass, M.shape[:1])
    I = np.broadcast_to(inertia, M.shape[:1] + (3, 3))
    for n in range(M.shape[0]):
        np.testing.assert_array_equal(M[n], np.block([[m[n] * np.eye(3), np.zeros((3, 3))],
                                                      [np.zeros((3, 3)), I[n]]]))


def test_base_matrices_place_blocks_at_offsets():
    Mb, Kb, Cb = base_matrices(12, [(6, 15.0, [1.0, 2.0, 3.0], [4.0, 5.0, 6.0]), (9, 5.0, [7, 8, 9], [0, 0, 1])])
    np.testing.assert_array_equal(np.diag(Mb), [0] * 6 + [15] * 3 + [5] * 3)
    np.testing.assert_array_equal(np.diag(Kb), [0] * 6 + [1, 2, 3, 7, 8, 9])
    np.testing.assert_array_equal(np.diag(Cb), [0] * 6 + [4, 5, 6, 0, 0, 1])
    for X in (Mb, Kb, Cb):
        np.testing.assert_array_equal(X, np.diag(np.diag(X)))


def test_reaction_wrench_of_one_element_is_force_and_moment_about_cg():
    R = rotation_matrix([[15.0, -30.0, 60.0]])
    r = np.array([[0.2, -0.1, 0.3]])
    F = np.zeros((3, 1))
    F[1, 0] = 7.0  # along local q
    W = reaction_wrench(connectivity(R, r), F)[:, 0]
    f = 7.0 * R[0][:, 1]
    np.testing.assert_allclose(W, np.concatenate([f, np.cross(r[0], f)]), atol=1e-14)


def test_static_deflection_of_a_symmetric_system_by_hand():
    # Four mounts at (+-a, +-b, 0), each kr vertically: the weight gives pure bounce m g / (4 kr), a torque
    # about x pure roll T / (4 kr b^2) (the vertical springs at +-b; K is diagonal for this layout).
    m, a, b, h, k = 100.0, 0.3, 0.2, 0.0, (1e5, 2e5, 3e5)
    s = symmetric_system(m=m, a=a, b=b, h=h, k=k)
    q, d = s.static_deflection()
    np.testing.assert_allclose(q, [0, 0, -m * 9.81 / (4 * k[2]), 0, 0, 0], atol=1e-15)
    # |q|, |d| ~ 1e-3 and K is diagonal here: 1e-15 is ~1e-12 of them, exact zeros stay at round-off.
    np.testing.assert_allclose(d, np.tile([0, 0, -m * 9.81 / (4 * k[2])], (4, 1)), atol=1e-15)
    q, _ = s.static_deflection(torque_nm=50.0, gravity=(0, 0, 0))
    np.testing.assert_allclose(q, [0, 0, 0, 50.0 / (4 * k[2] * b * b), 0, 0], atol=1e-15)


def test_static_deflection_solves_the_assembled_stiffness():
    rng = np.random.default_rng(4)
    Gt = connectivity(rotation_matrix(rng.uniform(-60, 60, (3, 4, 3))), rng.uniform(-0.4, 0.4, (3, 4, 3)))
    K = assemble(Gt, rng.uniform(1e5, 5e5, (3, 12)))
    e = np.array([0.0, 0.6, 0.8])
    q, d = static_deflection(K, Gt, 120.0, e, torque_nm=200.0, gravity=(0, 0, -9.81))
    for n in range(3):
        ref = np.linalg.solve(K[n], np.concatenate([[0, 0, -120.0 * 9.81], 200.0 * e]))
        # Solves of K with cond(K) < ~1e2: round-off ~1e2 eps; d = Gt q near 0 needs the atol (1e-12 of |d| ~ 1e-3).
        np.testing.assert_allclose(q[n], ref, rtol=1e-12)
        np.testing.assert_allclose(d[n], Gt[n] @ ref, rtol=1e-10, atol=1e-15)


def test_single_and_batched_static_deflection_agree():
    s = symmetric_system(a=0.31, b=0.17, h=0.13)
    mounts = [Mount.voigt(m.name, m.position, [1e5, 2e5, 3e5], orientation_deg=[10 * i, -5 * i, 3 * i])
              for i, m in enumerate(s.mounts)]
    s = MountingSystem(s.powertrain, mounts)
    q1, d1 = s.static_deflection(torque_nm=120.0)
    qb, db = static_deflection_batch(designs_from_system(s, 2), torque_nm=120.0)
    # Two solves of the same K (cond ~ 40), no component near 0: round-off ~1e2 eps.
    np.testing.assert_allclose(qb, np.broadcast_to(q1, (2, 6)), rtol=1e-12)
    np.testing.assert_allclose(db, np.broadcast_to(np.linalg.norm(d1, axis=1), (2, 4)), rtol=1e-12)


def test_compliant_base_static_deflection_series_springs():
    # A base spring under each mount is in series with it: the mounts carry the same load and deflect
    # m g / (4 kr), the CG sinks by m g (1 / (4 kr) + 1 / (4 kb)).
    m, kr, kb = 100.0, 3e5, 2e6
    base = Base(mass=15.0, stiffness=[1e6, 1e6, kb])
    s = symmetric_system(m=m, k=(1e5, 2e5, kr), h=0.0)
    s = MountingSystem(s.powertrain, [Mount(name=mt.name, position=mt.position, elements=mt.elements, base=base)
                                      for mt in s.mounts])
    q, d = s.static_deflection()
    # The 12-DOF K with its base (cond ~ 60) solved: round-off ~1e2 eps of the hand value.
    np.testing.assert_allclose(d[:, 2], -m * 9.81 / (4 * kr), rtol=1e-12)
    np.testing.assert_allclose(q[2], -m * 9.81 * (1 / (4 * kr) + 1 / (4 * kb)), rtol=1e-12)


def test_static_deflection_of_a_free_body_is_refused():
    s = MountingSystem(Powertrain(mass=1.0, inertia=np.eye(3)), [Mount.voigt("a", [0, 0, 0], [1e5] * 3)])
    with pytest.raises(FreeBodyError, match="static deflection: .*3 of 6 directions free.*singular"):
        s.static_deflection()
