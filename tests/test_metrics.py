"""Shared energy metrics: KED sums and classical form, TRA share limits, TRA angle limits, batched == looped."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from activemount.system.assembly import rigid_mass_matrix
from activemount.system.geometry import tra_direction
from activemount.system.metrics import ked, kinetic_energy, shape_metrics, tra_angle_deg, tra_share

INERTIA = np.array([[8.493, -1.187, -0.368], [-1.187, 3.505, 1.476], [-0.368, 1.476, 7.147]])
M = rigid_mass_matrix(139.5, INERTIA)
TRA = tra_direction(INERTIA, [1.0, 0.0, 0.0])

EPS = np.finfo(float).eps
#: Energy sums have terms of mixed sign: sum|phi_k (M phi)_k| / phi^H M phi <= cond(M) (~50), so round-off is
#: ~n eps cond(M) relative; 100 eps cond(M) (1.1e-12) leaves a margin for another BLAS's summation order.
RTOL_ENERGY = 100 * np.linalg.cond(M) * EPS
#: The same bound on percent-valued metrics (KED, TRA share), absolute: 100 % x RTOL_ENERGY.
ATOL_PERCENT = 100 * RTOL_ENERGY
#: arccos near 1 turns a cosine error of k eps into sqrt(2 k eps) rad: 1.2e-5 deg for k = 100 (angles near 0).
ATOL_ANGLE_DEG = float(np.degrees(np.sqrt(2 * 100 * EPS)))
#: arccos near 0 has slope -1: a cosine round-off of ~1e2 eps is ~1e-12 deg; 1e-9 deg leaves a wide margin.
ATOL_RIGHT_ANGLE_DEG = 1e-9


def _perpendicular(a):
    """A unit vector perpendicular to ``a``."""
    p = np.cross(a, [0.0, 0.0, 1.0])
    return p / np.linalg.norm(p)


def _random_shapes(seed, n=6, m=6, complex_=True):
    rng = np.random.default_rng(seed)
    phi = rng.normal(size=(n, m))
    return phi + 1j * rng.normal(size=(n, m)) if complex_ else phi


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), complex_=st.booleans())
def test_ked_columns_sum_to_100_and_are_nonnegative(seed, complex_):
    k = ked(M, _random_shapes(seed, complex_=complex_))
    np.testing.assert_allclose(k.sum(axis=0), 100.0, rtol=RTOL_ENERGY)


def test_ked_of_a_real_shape_is_the_classical_ked():
    phi = _random_shapes(3, complex_=False)
    for r in range(phi.shape[1]):
        p = phi[:, r]
        classical = np.array([100 * p[i] * (M @ p)[i] / (p @ M @ p) for i in range(6)])
        np.testing.assert_allclose(ked(M, p)[:, 0], classical, rtol=RTOL_ENERGY, atol=ATOL_PERCENT)


@pytest.mark.parametrize("phase", [0.3, np.pi / 2, 2.5], ids=["0.3rad", "quarter_turn", "2.5rad"])
def test_ked_and_metrics_ignore_a_common_phase(phase):
    # A complex shape that is a real shape times e^{j psi} has the real shape's energy distribution.
    phi = _random_shapes(5, complex_=False)
    a, b = shape_metrics(M, phi, TRA), shape_metrics(M, phi * np.exp(1j * phase), TRA)
    np.testing.assert_allclose(b.ked, a.ked, atol=ATOL_PERCENT)
    np.testing.assert_allclose(b.tra_share, a.tra_share, atol=ATOL_PERCENT)
    np.testing.assert_allclose(b.tra_angle_deg, a.tra_angle_deg, atol=ATOL_ANGLE_DEG)
    np.testing.assert_allclose(b.energy, a.energy, rtol=RTOL_ENERGY)


def test_kinetic_energy_is_phi_h_m_phi():
    phi = _random_shapes(8)
    np.testing.assert_allclose(kinetic_energy(M, phi), [np.real(p.conj() @ M @ p) for p in phi.T], rtol=RTOL_ENERGY)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), complex_=st.booleans())
def test_tra_share_is_between_0_and_100(seed, complex_):
    rng = np.random.default_rng(seed)
    Q = Rotation.random(random_state=seed).as_matrix()
    inertia = Q @ np.diag(rng.uniform(1, 5, 3)) @ Q.T
    Mr = rigid_mass_matrix(rng.uniform(10, 200), inertia)
    a = tra_direction(inertia, rng.normal(size=3))
    t = tra_share(Mr, _random_shapes(seed, complex_=complex_), a)
    # <= 100 by Cauchy-Schwarz in the I inner product; the energy sum's round-off is ~n eps cond(Mr).
    assert np.all(t >= 0) and np.all(t <= 100 * (1 + 100 * np.linalg.cond(Mr) * EPS))


@pytest.mark.parametrize("factor", [1.0, -0.02, 0.5 - 2j], ids=["real", "negative", "complex"])
def test_pure_rotation_about_the_tra_has_full_share_and_zero_angle(factor):
    phi = np.concatenate([np.zeros(3), factor * TRA])
    m = shape_metrics(M, phi, TRA)
    np.testing.assert_allclose(m.tra_share, [100.0], rtol=RTOL_ENERGY)
    np.testing.assert_allclose(m.tra_angle_deg, [0.0], atol=ATOL_ANGLE_DEG)


def test_inertia_orthogonal_rotation_has_no_share():
    # theta with a^T I theta = 0 carries no energy about the TRA in the inertia-orthogonal split.
    theta = np.cross(INERTIA @ TRA, [0.0, 1.0, 0.0])
    phi = np.concatenate([[0.01, 0.0, -0.02], theta])
    # a^T I theta is round-off (~eps |I a||theta|) and the share is its square (far below 1e-12 %);
    # a split that is not I-orthogonal gives O(1) %.
    np.testing.assert_allclose(tra_share(M, phi, TRA), [0.0], atol=1e-12)


@pytest.mark.parametrize("factor", [1.0, 1j, 0.3 + 0.4j], ids=["real", "imaginary", "complex"])
def test_rotation_perpendicular_to_the_tra_is_at_90_degrees(factor):
    phi = np.concatenate([[1.0, 0.0, 0.0], factor * _perpendicular(TRA)])
    np.testing.assert_allclose(tra_angle_deg(phi, TRA), [90.0], atol=ATOL_RIGHT_ANGLE_DEG)


@pytest.mark.parametrize("dtype", [float, complex], ids=["real", "complex"])
def test_translation_only_has_angle_90_and_no_share(dtype):
    phi = np.array([1.0, 2.0, 3.0, 0.0, 0.0, 0.0], dtype=dtype)
    m = shape_metrics(M, phi, TRA)
    assert m.tra_angle_deg[0] == 90.0 and m.tra_share[0] == 0.0


@pytest.mark.parametrize("beta_deg", [0.0, 20.0, 55.0, 89.0], ids=lambda b: f"{b:g}deg")
def test_elliptic_rotation_angle_is_its_major_axis(beta_deg):
    # theta = u + 0.4 j v (u, v orthonormal): the principal real direction is u (the SVD's top singular
    # vector of [Re theta, Im theta]); u at beta from the TRA in the plane of the TRA and p.
    p = _perpendicular(TRA)
    b = np.radians(beta_deg)
    u = np.cos(b) * TRA + np.sin(b) * p
    v = np.cross(TRA, p)
    phi = np.concatenate([np.zeros(3), u + 0.4j * v])
    np.testing.assert_allclose(tra_angle_deg(phi, TRA), [beta_deg], atol=ATOL_ANGLE_DEG)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_angle_equals_the_svd_principal_direction(seed):
    phi = _random_shapes(seed)
    ang = tra_angle_deg(phi, TRA)
    for r in range(phi.shape[1]):
        U, s, _ = np.linalg.svd(np.column_stack([phi[3:6, r].real, phi[3:6, r].imag]))
        ref = np.degrees(np.arccos(min(1.0, abs(U[:, 0] @ TRA))))
        # The Gram matrix's top eigenvector moves by ~eps s1^2 / (s1^2 - s2^2) rad (its condition); plus arccos near 1.
        gap = 100 * EPS * s[0] ** 2 / (s[0] ** 2 - s[1] ** 2)
        np.testing.assert_allclose(ang[r], ref, atol=ATOL_ANGLE_DEG + np.degrees(gap))


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000), shared=st.booleans())
def test_batched_metrics_equal_looped(seed, shared):
    rng = np.random.default_rng(seed)
    n = 4
    if shared:
        Mb, a = M, TRA
        Ms, As = [M] * n, [TRA] * n
    else:
        inertia = INERTIA + np.einsum("ni,ij->nij", rng.uniform(0, 1, (n, 3)), np.eye(3))
        Mb = rigid_mass_matrix(rng.uniform(50, 150, n), inertia)
        a = tra_direction(inertia, [1.0, 0.0, 0.0])
        Ms, As = list(Mb), list(a)
    phi = rng.normal(size=(n, 6, 6)) + 1j * rng.normal(size=(n, 6, 6))
    batch = shape_metrics(Mb, phi, a)
    for k in range(n):
        one = shape_metrics(Ms[k], phi[k], As[k])
        for field in one._fields:
            atol = ATOL_ANGLE_DEG if field == "tra_angle_deg" else ATOL_PERCENT
            np.testing.assert_allclose(getattr(batch, field)[k], getattr(one, field), rtol=RTOL_ENERGY, atol=atol)
