"""Batched engine: equal to the single-design path, closed forms, shapes and errors."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import activemount as am
from activemount.errors import ParameterError, ShapeError
from activemount.sweep import assemble_batch, designs_from_system, frf_batch, modes_batch, rotation_matrices
from activemount.sweep.batch import static_deflection_batch
from activemount.system import Mount, MountingSystem

from helpers import REPO, frf_rel_err

SYSTEM = REPO / "systems" / "transverse_4mount.toml"
#: Shape metrics (KED, TRA share) of modes >= 1e-3 apart in frequency (2e-3 in omega^2): eigenvector round-off
#: ~ eps (omega_max / omega_min)^2 / gap = 2.2e-16 x 21 / 2e-3 ~ 2e-12 for these layouts; 1e-8 leaves margin.
ATOL_SHAPE = 1e-8


def _random_designs(n, seed=0):
    """Perturbed layouts of the shipped 4-mount system (hydraulic element at its static rates)."""
    s = am.load_system(SYSTEM)
    d = designs_from_system(s, 1)
    rng = np.random.default_rng(seed)
    pos = d.positions + rng.uniform(-0.05, 0.05, (n, 4, 3))
    ori = d.orientations_deg + rng.uniform(-20, 20, (n, 4, 3))
    k = d.stiffness * rng.uniform(0.7, 1.3, (n, 4, 3))
    c = d.damping * rng.uniform(0.5, 1.5, (n, 4, 3))
    return s, pos, ori, k, c


def _voigt_system(s, pos, ori, k, c):
    return MountingSystem(s.powertrain, [Mount.voigt(m.name, pos[i], k[i], c[i], ori[i]) for i, m in
                                         enumerate(s.mounts)])


# Modes closer than this share a (near-)degenerate subspace: their shape metrics are not compared.
def _separated(f, rel=1e-3):
    """Modes whose frequency is at least ``rel`` (relative) from every other mode of the design."""
    gaps = np.abs(f[:, None] - f[None, :]) / f[None, :]
    np.fill_diagonal(gaps, np.inf)
    return np.min(gaps, axis=1) > rel


@pytest.mark.parametrize("angles", [[0, 0, 0], [30, 0, 0], [10, -25, 40], [90, 45, -170]], ids=str)
def test_rotation_closed_form_equals_scipy(angles):
    ref = Rotation.from_euler("xyz", angles, degrees=True).as_matrix()
    # Entries <= 1 from sines and cosines vs scipy's quaternions: each path rounds to a few eps; 1e-14 ~ 45 eps.
    np.testing.assert_allclose(rotation_matrices(angles), ref, atol=1e-14)


@pytest.mark.parametrize("kind", ["complex", "real"])
def test_batched_modes_equal_single_design_path(kind):
    s, pos, ori, k, c = _random_designs(40)
    pt = s.powertrain
    b = modes_batch(pt.mass, pt.inertia, pos, ori, k, c, kind=kind, cg=pt.cg, crank_axis=pt.crank_axis)
    assert b.valid.all()
    fn, zeta, ked = b  # the (frequencies, damping ratios, KED) triple
    assert fn.shape == (40, 6) and zeta.shape == (40, 6) and ked.shape == (40, 6, 6)
    for n in range(40):
        r = _voigt_system(s, pos[n], ori[n], k[n], c[n]).modes(kind)
        # Frequencies are compared sorted (both paths sort by frequency); KED, TRA share and angle only for
        # modes at least 0.1 % from their neighbours: for (near-)degenerate pairs the eigenvectors are any
        # rotation within the pair's subspace, so shape metrics differ while both are right.
        np.testing.assert_allclose(fn[n], r.natural_frequency_hz, rtol=1e-10)
        np.testing.assert_allclose(zeta[n], r.damping_ratio, rtol=1e-10, atol=1e-13)
        sep = _separated(r.natural_frequency_hz)
        np.testing.assert_allclose(ked[n][:, sep], r.ked[:, sep], atol=ATOL_SHAPE)
        np.testing.assert_allclose(b.tra_ked[n][sep], r.tra_ked[sep], atol=ATOL_SHAPE)
        # The angle is arccos of a cosine: an error e in the cosine becomes e / sin(angle) rad (sqrt(2 e) near
        # 0 deg); these layouts' separated modes are above 7 deg: ~8 e rad, e <= 2e-12 (ATOL_SHAPE), << 1e-6 deg.
        np.testing.assert_allclose(b.tra_angle_deg[n][sep], r.tra_angle_deg[sep], atol=1e-6)
        if kind == "real":
            np.testing.assert_allclose(b.modal_damping_estimate[n], r.modal_damping_estimate, rtol=1e-9)


def test_batched_matrices_equal_system_matrices():
    s, pos, ori, k, c = _random_designs(5, seed=3)
    pt = s.powertrain
    M, K, C = assemble_batch(mass=pt.mass, inertia=pt.inertia, positions=pos, orientations_deg=ori, stiffness=k,
                             damping=c)
    for n in range(5):
        M1, K1, C1 = _voigt_system(s, pos[n], ori[n], k[n], c[n]).matrices()
        # The mass matrix is the inputs copied (exact); K and C are sums over 4 mounts in another order: round-off
        # ~10 eps of the largest entry (hence the atol for off-diagonal entries that cancel).
        np.testing.assert_allclose(M, M1, rtol=1e-14)
        np.testing.assert_allclose(K[n], K1, rtol=1e-12, atol=1e-10 * np.abs(K1).max())
        np.testing.assert_allclose(C[n], C1, rtol=1e-12, atol=1e-10 * np.abs(C1).max())


def test_per_design_inertia_broadcast_equals_shared():
    s, pos, ori, k, c = _random_designs(6, seed=5)
    pt = s.powertrain
    a = modes_batch(pt.mass, pt.inertia, pos, ori, k, c)
    b = modes_batch(np.full(6, pt.mass), np.broadcast_to(pt.inertia, (6, 3, 3)), pos, ori, k, c)
    # Same eigenproblems with broadcast inputs: eigenvalues to eps (f_max/f_min)^2 (~20 eps); the modes of these
    # designs are ~1 % or more apart, so the eigenvectors to eps x 20 / 0.02 ~ 2e-13.
    np.testing.assert_allclose(a.natural_frequency_hz, b.natural_frequency_hz, rtol=1e-12)
    np.testing.assert_allclose(a.ked, b.ked, atol=1e-9)
    np.testing.assert_allclose(a.tra_ked, b.tra_ked, atol=1e-9)


def test_batched_frf_equals_direct_inversion_and_transmissibility():
    s, pos, ori, k, c = _random_designs(3, seed=7)
    pt = s.powertrain
    f = np.geomspace(0.5, 200, 60)
    # max_block small so that the design chunking is exercised too
    r = frf_batch(pt.mass, pt.inertia, pos, ori, k, c, f_hz=f, max_block=100)
    for n in range(3):
        sysn = _voigt_system(s, pos[n], ori[n], k[n], c[n])
        names = [f"{m.name}_F{a}" for m in sysn.mounts for a in "pqr"]
        ref = np.asarray(sysn.frf(f, outputs=list(sysn.dof_names) + names, inputs=["T"], method="direct").frdata)
        # cond(K - w^2 M + j w C) < ~300 over the band for these designs: eps x cond ~ 1e-13.
        assert frf_rel_err(r.displacement[n][:, None], ref[:6]) < 1e-10
        assert frf_rel_err(r.element_force[n][:, None], ref[6:]) < 1e-10
        W = np.asarray(sysn.transmissibility(f).frdata)[:, 0]
        assert frf_rel_err(r.wrench[n][:, None], W[:, None]) < 1e-10


def test_frf_static_limit_reacts_the_torque():
    # At 0 Hz the mounts react the whole torque: base moment about the crank axis 1, force 0.
    s, pos, ori, k, c = _random_designs(4, seed=9)
    pt = s.powertrain
    r = frf_batch(pt.mass, pt.inertia, pos, ori, k, c, f_hz=[0.0])
    np.testing.assert_allclose(r.wrench[:, :3, 0], 0.0, atol=1e-12)
    # K q = T with cond(K) < ~50: round-off ~1e-14.
    np.testing.assert_allclose(r.wrench[:, 3:, 0].real @ pt.crank_axis, 1.0, rtol=1e-10)


def test_static_deflection_single_mount_closed_form():
    # One mount under the CG: the weight compresses it by m g / k_r.
    m, kr = 80.0, 2e5
    d = am.sweep.make_designs(m, np.diag([2.0, 2.0, 2.0]), [[[0.0, 0.0, -0.1], [0.3, 0.0, 0.0], [-0.3, 0, 0]]],
                              np.zeros((3, 3)), [[1e5, 1e5, kr], [1e5, 1e5, 1e5], [1e5, 1e5, 1e5]], np.zeros((3, 3)))
    q, defl = static_deflection_batch(d, 0.0)
    # three mounts in parallel vertically: total 4e5; the layout is symmetric in x, so pure bounce
    np.testing.assert_allclose(q[0, 2], -m * 9.81 / (kr + 2e5), rtol=1e-12)
    np.testing.assert_allclose(defl[0], m * 9.81 / (kr + 2e5), rtol=1e-10)


@settings(max_examples=20, deadline=None)
@given(scale=st.floats(0.1, 10.0), seed=st.integers(0, 1000))
def test_scaling_all_rates_scales_frequencies_by_sqrt(scale, seed):
    # K -> s K: omega -> sqrt(s) omega, shapes and KED unchanged (real modes).
    s, pos, ori, k, c = _random_designs(3, seed=seed)
    pt = s.powertrain
    a = modes_batch(pt.mass, pt.inertia, pos, ori, k, c, kind="real")
    b = modes_batch(pt.mass, pt.inertia, pos, ori, scale * k, c, kind="real")
    # Eigenvalues of the scaled problem: round-off ~ eps (f_max/f_min)^2 ~ 20 eps.
    np.testing.assert_allclose(b.natural_frequency_hz, np.sqrt(scale) * a.natural_frequency_hz, rtol=1e-10)
    for n in range(3):
        sep = _separated(a.natural_frequency_hz[n])
        np.testing.assert_allclose(b.ked[n][:, sep], a.ked[n][:, sep], atol=ATOL_SHAPE)


def test_free_dof_design_is_flagged_invalid():
    s, pos, ori, k, c = _random_designs(2)
    k = k.copy()
    k[1] = 0.0  # no stiffness at all: six rigid-body modes
    pt = s.powertrain
    for kind in ("real", "complex"):
        b = modes_batch(pt.mass, pt.inertia, pos, ori, k, c, kind=kind)
        assert b.valid.tolist() == [True, False]
        assert np.isnan(b.natural_frequency_hz[1]).all() and np.isfinite(b.natural_frequency_hz[0]).all()


def test_compliant_base_is_rejected():
    s = am.load_system(SYSTEM)
    base = am.system.Base(mass=20.0, stiffness=[1e6, 1e6, 1e6])
    sc = s.replace(mounts=tuple(m.__class__(m.name, m.position, m.elements, m.orientation_deg, base)
                                for m in s.mounts))
    with pytest.raises(ParameterError, match="rigid base only"):
        designs_from_system(sc)


@pytest.mark.parametrize("kw, exc, match", [
    (dict(positions=np.zeros((2, 4))), ShapeError, "positions"),
    (dict(stiffness=-np.ones((4, 3))), ParameterError, "stiffness.*non-negative"),
    (dict(stiffness=np.ones((3, 4, 3))), ShapeError, "stiffness.*shape"),
    (dict(inertia=np.diag([1.0, -1.0, 1.0])), ParameterError, "inertia.*positive definite"),
    (dict(mass=0.0), ParameterError, "mass.*positive"),
], ids=["positions-shape", "negative-rate", "rate-shape", "inertia-indefinite", "mass-zero"])
def test_bad_arrays_named_errors(kw, exc, match):
    args = dict(mass=100.0, inertia=np.eye(3), positions=np.zeros((2, 4, 3)), orientations_deg=np.zeros((4, 3)),
                stiffness=np.ones((4, 3)), damping=np.zeros((4, 3)))
    args.update(kw)
    with pytest.raises(exc, match=match):
        modes_batch(**args)


@pytest.mark.parametrize("kind", ["complex", "real"])
@pytest.mark.parametrize("block", [1, 7, 40, 41])
def test_blocked_modes_equal_one_block(kind, block):
    # Blocks bound the temporaries; every design is solved on its own, so the results are the same bits.
    s, pos, ori, k, c = _random_designs(40, seed=5)
    k[3, 0] = 0.0  # a free design among them: flagged invalid in whichever block it falls
    k[3, 1:] = 0.0
    pt = s.powertrain
    args = (pt.mass, pt.inertia, pos, ori, k, c)
    one = modes_batch(*args, kind=kind, shapes=True, block=10**9)
    blocked = modes_batch(*args, kind=kind, shapes=True, block=block)
    assert not one.valid[3] and one.valid.sum() == 39
    for f in ("eigenvalues", "natural_frequency_hz", "damping_ratio", "ked", "tra_ked", "tra_angle_deg", "valid",
              "shapes", "modal_damping_estimate"):
        a, b = getattr(one, f), getattr(blocked, f)
        if a is None:
            assert b is None
        else:
            assert a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True), f
