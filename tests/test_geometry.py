"""Shared geometry: rotations against scipy, transforms against cross products, TRA closed form, signal names."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

import activemount as am
from activemount.system import Base, Mount, MountingSystem
from activemount.system.geometry import (
    connectivity,
    dof_names,
    force_output_names,
    mount_transform,
    output_names,
    output_signals,
    principal_moments,
    rotation_matrix,
    skew,
    tra_direction,
)

from helpers import SYSTEMS, symmetric_system

finite = st.floats(-1e3, 1e3, allow_nan=False)
vec3 = arrays(float, 3, elements=st.floats(-2.0, 2.0))
angles = arrays(float, (5, 3), elements=st.floats(-360.0, 360.0))

EPS = np.finfo(float).eps
#: Rotation entries (<= 1) by two routes (products of cos/sin here; scipy's quaternion product and its
#: squares): each within ~10 eps; 1e-14 (45 eps) leaves room for another libm or FMA.
ATOL_ROTATION = 1e-14
#: Products of entries <= 2 and a sum (terms <= 4) by two routes: each within ~2 ulp of 8, 4e-15; 1e-12 is well above.
ATOL_CROSS = 1e-12


@pytest.mark.parametrize("angles_deg", [[0, 0, 0], [30, 0, 0], [0, -45, 0], [0, 0, 120], [10, -25, 40],
                                        [90, 45, -170]], ids=lambda a: "_".join(map(str, a)))
def test_rotation_matrix_equals_scipy(angles_deg):
    ref = Rotation.from_euler("xyz", angles_deg, degrees=True).as_matrix()
    np.testing.assert_allclose(rotation_matrix(angles_deg), ref, atol=ATOL_ROTATION)


@settings(max_examples=40, deadline=None)
@given(a=angles)
def test_stacked_rotations_equal_scipy_and_are_proper_orthonormal(a):
    R = rotation_matrix(a.reshape(5, 1, 3))  # extra batch axis: any leading shape
    assert R.shape == (5, 1, 3, 3)
    R = R[:, 0]
    np.testing.assert_allclose(R, Rotation.from_euler("xyz", a, degrees=True).as_matrix(), atol=ATOL_ROTATION)
    np.testing.assert_allclose(np.swapaxes(R, 1, 2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=ATOL_ROTATION)
    # the determinant of a matrix orthonormal to ~10 eps: 1 to a few times that
    np.testing.assert_allclose(np.linalg.det(R), 1.0, rtol=10 * ATOL_ROTATION)


@settings(max_examples=40, deadline=None)
@given(r=vec3, v=vec3)
def test_skew_is_the_cross_product(r, v):
    np.testing.assert_allclose(skew(r) @ v, np.cross(r, v), atol=ATOL_CROSS)
    np.testing.assert_allclose(skew(r[None])[0], skew(r), atol=0)  # the same entries assigned: exact


@settings(max_examples=40, deadline=None)
@given(r=vec3, t=vec3, theta=vec3)
def test_mount_transform_is_rigid_body_point_motion(r, t, theta):
    # A point at r of a body translating by t and rotating by the small angle theta moves by t + theta x r.
    q = np.concatenate([t, theta])
    np.testing.assert_allclose(mount_transform(r) @ q, t + np.cross(theta, r), atol=ATOL_CROSS)


def test_connectivity_rows_are_transform_transposed_times_axis():
    rng = np.random.default_rng(1)
    ori = rng.uniform(-90, 90, (3, 3))
    pos = rng.uniform(-0.4, 0.4, (3, 3))
    R = rotation_matrix(ori)
    Gt = connectivity(R, pos)
    assert Gt.shape == (9, 6)
    for i in range(3):
        for a in range(3):
            # terms <= 0.4: each route (np.cross; a matmul, maybe with FMA) within ~2 ulp of 0.8, 2e-16
            np.testing.assert_allclose(Gt[3 * i + a], mount_transform(pos[i]).T @ R[i][:, a], atol=1e-15)


def test_connectivity_with_compliant_base_columns():
    # Mount 1 stands on a base whose translations are columns 6..8: the base point moving along the mount
    # axis shortens the mount, so those entries are -R[:, a]; mount 0 (rigid base) has none.
    R = rotation_matrix([[0, 0, 0], [20, -10, 30]])
    pos = [[0.1, 0.2, -0.1], [-0.3, 0.1, 0.0]]
    Gt = connectivity(R, pos, [None, 6], ndof=9)
    # copies, negated copies and zeros of the same arithmetic: exact
    np.testing.assert_allclose(Gt[:, :6], connectivity(R, pos), atol=0)
    np.testing.assert_allclose(Gt[:3, 6:], 0.0)
    np.testing.assert_allclose(Gt[3:, 6:], -R[1].T, atol=0)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_batched_connectivity_equals_looped(seed):
    rng = np.random.default_rng(seed)
    R = rotation_matrix(rng.uniform(-180, 180, (4, 2, 3)))
    pos = rng.uniform(-0.5, 0.5, (4, 2, 3))
    Gt = connectivity(R, pos)
    for n in range(4):
        # elementwise products and sums (np.cross, no BLAS) on each slice: bit-identical
        np.testing.assert_allclose(Gt[n], connectivity(R[n], pos[n]), atol=0)


@pytest.mark.parametrize("inertia, axis, expected", [
    (np.diag([2.0, 3.0, 4.0]), [1, 0, 0], [1, 0, 0]),
    (np.diag([2.0, 3.0, 4.0]), [1, 1, 0], [1 / 2, 1 / 3, 0]),
    (np.diag([2.0, 3.0, 4.0]), [-1, 0, 0], [-1, 0, 0]),
    (np.diag([5.0, 1.0, 5.0]), [0, 1, 1], [0, 1, 1 / 5]),
], ids=["principal_axis", "between_principal_axes", "reversed_crank_axis", "light_y"])
def test_tra_direction_closed_form_for_diagonal_inertia(inertia, axis, expected):
    # Diagonal inertia: I^-1 e_T has components e_i / I_i; the sign follows the crank axis.
    a = np.asarray(expected, float)
    np.testing.assert_allclose(tra_direction(inertia, axis), a / np.linalg.norm(a), rtol=1e-14)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_batched_tra_direction_equals_looped_and_is_acute(seed):
    rng = np.random.default_rng(seed)
    Q = Rotation.random(4, random_state=seed).as_matrix()
    inertia = Q @ np.diag(rng.uniform(1, 5, 3)) @ np.swapaxes(Q, 1, 2)
    e = rng.normal(size=3)
    a = tra_direction(inertia, e)
    for n in range(4):
        # a 3x3 solve of condition <= 5 (moments 1 to 5), normalised: round-off ~eps cond
        np.testing.assert_allclose(a[n], tra_direction(inertia[n], e), atol=100 * EPS * np.linalg.cond(inertia[n]))
        assert a[n] @ e > 0
        # I a is parallel to e_T: the defining property of the TRA
        Ia = inertia[n] @ a[n]
        np.testing.assert_allclose(np.cross(Ia, e), 0.0, atol=1e-12 * np.linalg.norm(Ia) * np.linalg.norm(e))


def test_principal_moments_of_rotated_tensor():
    Q = Rotation.from_euler("xyz", [10, 20, 30], degrees=True).as_matrix()
    # symmetric eigenvalues are perfectly conditioned: error ~ few eps ||I|| = 5, ~1e-15 relative to 2
    np.testing.assert_allclose(principal_moments(Q @ np.diag([5.0, 2.0, 4.0]) @ Q.T), [2.0, 4.0, 5.0], rtol=1e-13)


def _compliant_system():
    base = Base(mass=15.0, stiffness=[2e6, 2e6, 3e6], damping=[300.0, 300.0, 300.0])
    s = symmetric_system(c=(200, 200, 400))
    mounts = [Mount(name=m.name, position=m.position, elements=m.elements, base=base if i % 2 else None)
              for i, m in enumerate(s.mounts)]
    return MountingSystem(powertrain=s.powertrain, mounts=mounts, name="half_compliant")


@pytest.mark.parametrize("system", [pytest.param(p, id=p.stem) for p in SYSTEMS]
                         + [pytest.param("compliant", id="half_compliant_base")])
def test_output_names_are_the_plants_labels(system):
    s = _compliant_system() if system == "compliant" else am.load_system(system)
    P = s.plant()
    names = [m.name for m in s.mounts]
    bases = [m.name for m in s.mounts if m.base is not None]
    assert output_names(names, bases, s.monitors) == list(P.output_labels) == s.output_names()
    # active elements add their monitored signals at the end, named <mount>_<signal>
    n_mon = sum(len(sig) for _, sig in s.monitors)
    assert output_names(names, bases) == list(P.output_labels)[:len(P.output_labels) - n_mon]
    if n_mon:
        assert list(P.output_labels)[-n_mon:] == ["engine_x_A", "engine_p_1"]
    assert dof_names(names, bases) == s.dof_names == list(P.output_labels[:s.ndof])
    forces = [sig.name for sig in output_signals(names, bases) if sig.kind == "force"]
    assert forces == force_output_names(names) == [f"{m}_F{a}" for m in names for a in "pqr"]


def test_output_signal_indices_address_elements_and_points():
    names = ["front", "rear"]
    sig = {s.name: s for s in output_signals(names, ["rear"])}
    assert sig["rear_bz"].kind == "dof" and sig["rear_bz"].index == 8
    assert (sig["rear_Fq"].kind, sig["rear_Fq"].index, sig["rear_Fq"].mount, sig["rear_Fq"].component) == \
        ("force", 4, 1, 1)
    assert (sig["front_dr"].kind, sig["front_dr"].index) == ("deflection", 2)
    assert (sig["rear_px"].kind, sig["rear_px"].mount, sig["rear_px"].component) == ("point", 1, 0)
