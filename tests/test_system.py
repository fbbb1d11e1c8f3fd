"""MountingSystem model and system files: closed forms, invariances, validation."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import activemount as am
from activemount.errors import FreeBodyError, NotRealizableError, ParameterError
from activemount.mounts import TabulatedElement, VoigtElement
from activemount.system import Mount, MountingSystem, Powertrain

from helpers import REPO, SYSTEMS, symmetric_system

EPS = np.finfo(float).eps


def freqs_2x2(K, M):
    return np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * np.pi)


def test_point_mass_on_one_mount():
    m, k = 50.0, 2e5
    s = MountingSystem(powertrain=Powertrain(mass=m, inertia=np.eye(3)), mounts=[Mount.voigt("a", [0, 0, 0], [k] * 3)])
    M, K, _ = s.matrices()
    f = np.sqrt(np.abs(np.linalg.eigvalsh(np.linalg.solve(M, K)))) / (2 * np.pi)
    # three translations at sqrt(k/m)/2pi; the three rotations are unrestrained, so modes are refused
    np.testing.assert_allclose(np.sort(f)[3:], np.sqrt(k / m) / (2 * np.pi), rtol=1e-12)
    with pytest.raises(FreeBodyError, match=r"3 of 6 directions free: free rotation about \[1.000, 0.000, 0.000\]"):
        s.modes("real")


def test_four_symmetric_mounts_uncoupled_subproblems():
    m, I, a, b, h, (kp, kq, kr) = 100.0, (5.0, 4.0, 3.0), 0.3, 0.2, 0.1, (1e5, 2e5, 3e5)
    s = symmetric_system(m, I, a, b, h, (kp, kq, kr))
    f = s.modes("real").natural_frequency_hz
    f_z = np.sqrt(4 * kr / m) / (2 * np.pi)
    f_rz = np.sqrt(4 * (kp * b**2 + kq * a**2) / I[2]) / (2 * np.pi)
    # x couples with ry through the mount height (u_x = x - h ry); y with rx (u_y = y + h rx)
    f_xry = freqs_2x2(np.array([[4 * kp, -4 * kp * h], [-4 * kp * h, 4 * (kp * h**2 + kr * a**2)]]), np.diag([m, I[1]]))
    f_yrx = freqs_2x2(np.array([[4 * kq, 4 * kq * h], [4 * kq * h, 4 * (kq * h**2 + kr * b**2)]]), np.diag([m, I[0]]))
    expected = np.sort(np.concatenate([[f_z, f_rz], f_xry, f_yrx]))
    np.testing.assert_allclose(f, expected, rtol=1e-10)


def test_no_mounts_is_an_error():
    with pytest.raises(ParameterError, match="at least one mount"):
        MountingSystem(powertrain=Powertrain(mass=1.0, inertia=np.eye(3)), mounts=[])


@pytest.mark.parametrize("path", SYSTEMS, ids=[p.stem for p in SYSTEMS])
def test_matrices_symmetric_definite(path):
    s = am.load_system(path)
    M, K, C = s.matrices()
    for name, X in (("M", M), ("K", K), ("C", C)):
        # sums of G^T k G products: any asymmetry is round-off, ~n eps ||X|| (n ~ 10 terms)
        assert np.linalg.norm(X - X.T) <= 1e-12 * np.linalg.norm(X), name
    assert np.linalg.eigvalsh(M).min() > 0
    ev = np.linalg.eigvalsh(K)
    # eigvalsh is backward stable: eigenvalues to ~n eps ||K||, so a semidefinite K has none below that
    assert ev.min() >= -1e-12 * ev.max()


def _rotated(system, Q):
    pt = system.powertrain
    mounts = []
    for m in system.mounts:
        R = Rotation.from_matrix(Q @ m.rotation).as_euler("xyz", degrees=True)
        mounts.append(Mount(name=m.name, position=Q @ m.position, orientation_deg=R, elements=m.elements))
    pt2 = Powertrain(mass=pt.mass, inertia=Q @ pt.inertia @ Q.T, cg=Q @ pt.cg, crank_axis=Q @ pt.crank_axis)
    return MountingSystem(powertrain=pt2, mounts=mounts, name="rotated")


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("path", SYSTEMS, ids=[p.stem for p in SYSTEMS])
def test_rotation_invariance(path, seed):
    s = am.load_system(path)
    Q = Rotation.random(random_state=seed).as_matrix()
    r = _rotated(s, Q)
    f = s.modes("real").natural_frequency_hz
    # symmetric-definite problem: w^2 to ~eps w_max^2, relative eps (f_max / f_min)^2 at the lowest mode (x100)
    np.testing.assert_allclose(r.modes("real").natural_frequency_hz, f, rtol=100 * EPS * (f.max() / f.min()) ** 2)
    # non-normal state matrix: eigenvalues to ~eps ||A|| cond(V) (Bauer-Fike), relative to the smallest (x10)
    lam, V = np.linalg.eig(s.plant().A)
    rtol = 10 * EPS * np.linalg.norm(s.plant().A, 2) * np.linalg.cond(V) / np.abs(lam).min()
    np.testing.assert_allclose(np.abs(r.modes().eigenvalues), np.abs(s.modes().eigenvalues), rtol=rtol)
    # a 3x3 solve, normalised: ~eps cond(I) (x100)
    atol = 100 * EPS * np.linalg.cond(s.powertrain.inertia)
    np.testing.assert_allclose(r.tra_direction, Q @ s.tra_direction, atol=atol)


def test_tra_closed_form():
    pt = Powertrain(mass=1.0, inertia=np.diag([2.0, 3.0, 4.0]), crank_axis=[1.0, 1.0, 0.0])
    a = np.array([1 / 2.0, 1 / 3.0, 0.0])
    # a diagonal solve and a normalisation: a few roundings (~5 eps); the zero stays exact
    np.testing.assert_allclose(pt.tra_direction, a / np.linalg.norm(a), rtol=1e-14)


def test_plant_signal_names_and_minimal():
    s = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    P = s.plant()
    assert P.input_labels == ["T"]
    assert P.output_labels[:6] == ["x", "y", "z", "rx", "ry", "rz"]
    for name in ("engine_Fr", "front_Fq", "rear_dp", "transmission_pz"):
        assert name in P.output_labels
    assert P.nstates == 12 + 2  # rigid body + the Mount D element's two states
    import control

    assert control.minreal(P, verbose=False).nstates == P.nstates


def test_tabulated_system_direct_only():
    f = np.array([0.0, 20.0, 100.0, 300.0])
    tab = TabulatedElement(frequency_hz=f, stiffness=[2e5, 2.1e5, 2.3e5, 2.4e5], damping=[400, 300, 250, 200])
    mounts = [Mount(name=f"m{i}", position=p, elements=(VoigtElement(1e5, 100), VoigtElement(1e5, 100), tab))
              for i, p in enumerate([[0.3, 0.2, -0.1], [0.3, -0.2, -0.1], [-0.3, 0.2, -0.1], [-0.3, -0.2, -0.1]])]
    s = MountingSystem(powertrain=Powertrain(mass=100.0, inertia=np.diag([5.0, 4.0, 3.0])), mounts=mounts)
    with pytest.raises(NotRealizableError, match="m0_r"):
        s.plant()
    frd = s.frf([1.0, 10.0, 100.0], outputs=["z"], method="direct")
    assert np.all(np.isfinite(np.asarray(frd.frdata)))


def test_constant_table_equals_voigt_complex_modes():
    # A flat table is a Voigt element: the iterative complex modes must equal the state-space ones.
    tab = TabulatedElement(frequency_hz=[0.0, 500.0], stiffness=[3e5, 3e5], damping=[600.0, 600.0])
    base = symmetric_system(c=(200.0, 300.0, 600.0))
    mounts = [Mount(name=m.name, position=m.position, elements=(m.elements[0], m.elements[1],
                                                                tab)) for m in base.mounts]
    s_tab = MountingSystem(powertrain=base.powertrain, mounts=mounts)
    lam_tab = s_tab.modes().eigenvalues
    lam_ss = symmetric_system(c=(200.0, 300.0, 600.0)).modes().eigenvalues
    # Newton stops at a step of 1e-13 |lambda| (quadratic: the error is below it); the state-space eigenvalues
    # are good to ~eps ||A|| cond(V) / |lambda| (4e-11 here, Bauer-Fike); 1e-9 is above both
    np.testing.assert_allclose(lam_tab, lam_ss, rtol=1e-9)
