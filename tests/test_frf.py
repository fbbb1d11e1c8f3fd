"""FRFs: state space against direct inversion, static and high-frequency limits, reciprocity."""

import numpy as np
import pytest

import activemount as am
from activemount.system import Base, Mount, MountingSystem

from helpers import REPO, SYSTEMS, frf_rel_err, rel_err, ss_response_roundoff, symmetric_system

F_BAND = np.geomspace(0.5, 200.0, 400)
EPS = np.finfo(float).eps


@pytest.fixture
def hydraulic_system():
    return am.load_system(REPO / "systems" / "transverse_4mount.toml")


def _resp(frd):
    return np.asarray(frd.frdata)


@pytest.mark.parametrize("path", SYSTEMS, ids=[p.stem for p in SYSTEMS])
def test_statespace_equals_direct_inversion(path):
    s = am.load_system(path)
    a = _resp(s.frf(F_BAND, method="statespace"))
    b = _resp(s.frf(F_BAND, method="direct"))
    err = frf_rel_err(a, b)
    # two evaluations of one model: the state-space solve's round-off, n eps kappa(j w I - A), bounds both
    bound = float(np.max(ss_response_roundoff(np.asarray(s.plant().A), 2 * np.pi * F_BAND)))
    assert err < bound, f"state space vs direct inversion: {err:.3g} (round-off bound {bound:.3g})"


def test_frf_named_signals(hydraulic_system):
    frd = hydraulic_system.frf(F_BAND[:5], outputs=["engine_Fr", "rx"], method="direct")
    assert frd.output_labels == ["engine_Fr", "rx"] and frd.input_labels == ["T"]
    with pytest.raises(ValueError, match="unknown output 'nope'"):
        hydraulic_system.frf(F_BAND[:5], outputs=["nope"])


def test_static_response_is_K_inverse(hydraulic_system):
    s = hydraulic_system
    _M, K, _C = s.matrices()
    q0 = np.linalg.solve(K, s.torque_vector())
    # the state-space route at w = 0 solves with A (n eps kappa(A), the larger), the direct one with K
    bound = max(float(ss_response_roundoff(np.asarray(s.plant().A), [0.0])[0]), 10 * 6 * EPS * np.linalg.cond(K))
    for method in ("statespace", "direct"):
        q = _resp(s.frf([0.0], outputs=list(am.system.DOF_NAMES), method=method))[:, 0, 0]
        # at w = 0 every matrix is real: the imaginary part is a complex solve's round-off of a zero, 1e-12
        # (4.5e3 eps) of the response
        assert rel_err(q.real, q0) < bound and np.max(np.abs(q.imag)) < 1e-12 * np.max(np.abs(q0))


@pytest.mark.parametrize("method", ["statespace", "direct"])
def test_transmissibility_limits(hydraulic_system, method):
    tr = _resp(hydraulic_system.transmissibility([0.0, 5000.0], method=method))[:, 0, :]
    e = hydraulic_system.powertrain.crank_axis
    # statics: the mounts react the whole torque and no net force, to the static solve's round-off
    static = float(ss_response_roundoff(np.asarray(hydraulic_system.plant().A), [0.0])[0])
    assert abs(e @ tr[3:, 0] - 1.0) < static
    assert np.max(np.abs(tr[:3, 0])) < static
    # high frequency: the body is mass-controlled and the mounts transmit little
    assert np.max(np.abs(tr[:, 1])) < 0.05


def test_reciprocity_of_receptance(hydraulic_system):
    P = hydraulic_system.plant(wrench_inputs=True)
    w = 2 * np.pi * F_BAND[::20]
    H = np.asarray(P(1j * w))
    iq = [P.output_labels.index(d) for d in am.system.DOF_NAMES]
    iw = [P.input_labels.index(n) for n in am.system.WRENCH_INPUTS]
    R = H[np.ix_(iq, iw, range(w.size))]
    roundoff = ss_response_roundoff(np.asarray(P.A), w)  # symmetric up to the solve's round-off
    for k in range(w.size):
        Rk = R[:, :, k]
        assert np.linalg.norm(Rk - Rk.T) <= roundoff[k] * np.linalg.norm(Rk)


def test_compliant_base_methods_agree_and_stiff_base_limit():
    base = Base(mass=15.0, stiffness=[2e6, 2e6, 3e6], damping=[300.0, 300.0, 300.0])
    s_rigid = symmetric_system(c=(200, 200, 400))
    mounts = [Mount(name=m.name, position=m.position, elements=m.elements, base=base) for m in s_rigid.mounts]
    s = MountingSystem(powertrain=s_rigid.powertrain, mounts=mounts)
    a = _resp(s.frf(F_BAND, method="statespace"))
    b = _resp(s.frf(F_BAND, method="direct"))
    assert frf_rel_err(a, b) < np.max(ss_response_roundoff(np.asarray(s.plant().A), 2 * np.pi * F_BAND))
    assert "m0_bz" in s.plant().output_labels and s.ndof == 6 + 12
    # a very stiff base approaches the rigid base
    stiff = Base(mass=15.0, stiffness=[1e12, 1e12, 1e12])
    s_stiff = MountingSystem(powertrain=s_rigid.powertrain,
                             mounts=[Mount(name=m.name, position=m.position, elements=m.elements, base=stiff)
                                     for m in s_rigid.mounts])
    outs = ["x", "rx", "m0_Fr"]
    r1 = _resp(s_stiff.frf(F_BAND, outputs=outs, method="direct"))
    r0 = _resp(s_rigid.frf(F_BAND, outputs=outs, method="direct"))
    # The base's own effect: its compliance in series with the mounts, k / k_base (3e-7), magnified near
    # resonance by Q = 1 / (2 zeta) of the least damped mode, and its mass loading (w_max^2 m_b / k_base,
    # 2.4e-5 at 200 Hz); three times their sum.  A base rate added in parallel instead of in series is O(1).
    q = 1 / (2 * np.min(s_rigid.modes().damping_ratio))
    effect = q * 3e5 / 1e12 + (2 * np.pi * F_BAND[-1]) ** 2 * 15.0 / 1e12
    assert frf_rel_err(r1, r0) < 3 * effect


@pytest.mark.timeout(60)
def test_direct_inversion_many_frequencies(hydraulic_system):
    f = np.linspace(0.5, 200, 2000)
    frd = hydraulic_system.frf(f, method="direct")
    assert _resp(frd).shape[2] == 2000


def _msd_base_frf(base, f):
    """Dynamic stiffness of a mass-spring-damper base point, k - omega^2 m + j omega c (diagonal)."""
    w = 2 * np.pi * np.asarray(f)[:, None]
    return base.stiffness[None, :] - w**2 * base.mass + 1j * w * base.damping[None, :]


def test_base_frf_equals_the_mass_spring_damper_it_tabulates():
    # The MSD base and a base FRF holding that MSD's dynamic stiffness are the same physics:
    # identical responses at the table frequencies (two independent code paths).
    from activemount.system import BaseFRF

    base = Base(mass=15.0, stiffness=[2e6, 2e6, 3e6], damping=[300.0, 300.0, 300.0])
    s0 = symmetric_system(c=(200, 200, 400))
    msd = MountingSystem(powertrain=s0.powertrain, mounts=[
        Mount(name=m.name, position=m.position, elements=m.elements, base=base) for m in s0.mounts])
    frf_base = BaseFRF(frequency_hz=F_BAND, stiffness=_msd_base_frf(base, F_BAND))
    tab = MountingSystem(powertrain=s0.powertrain, mounts=[
        Mount(name=m.name, position=m.position, elements=m.elements, base=frf_base) for m in s0.mounts])
    outs = ["x", "rx", "m0_Fr", "m2_Fp", "m1_bz"]
    a = _resp(tab.frf(F_BAND, outputs=outs, method="direct"))
    b = _resp(msd.frf(F_BAND, outputs=outs, method="statespace"))
    # m2_Fp is zero by symmetry: its round-off (about 1e-15 of the 8.4 N/N m force peak) is skipped by the
    # relative floor.  The two routes agree to round-off amplified by the dynamic stiffness's condition
    # number (below 1e5 here): 1e-8 leaves that margin and still fails on any modelling difference.
    assert frf_rel_err(a, b) < 1e-8


def test_base_frf_errors():
    from activemount.errors import NotRealizableError, OutOfRangeError, ShapeError
    from activemount.system import BaseFRF

    fb = BaseFRF(frequency_hz=[1.0, 100.0], stiffness=np.full((2, 3), 1e7 + 0j))
    s0 = symmetric_system()
    s = MountingSystem(powertrain=s0.powertrain, mounts=[
        Mount(name=m.name, position=m.position, elements=m.elements, base=fb) for m in s0.mounts])
    with pytest.raises(NotRealizableError, match="base under mount.*FRF.*method='direct'"):
        s.plant()
    with pytest.raises(NotRealizableError, match="modes"):
        s.modes()
    with pytest.raises(OutOfRangeError, match=r"150 Hz is outside the base FRF table \[1, 100\]"):
        s.frf([50.0, 150.0], method="direct")
    with pytest.raises(ShapeError, match="stiffness"):
        BaseFRF(frequency_hz=[1.0, 2.0], stiffness=np.zeros((2, 2)))


def test_base_frf_in_a_system_file(tmp_path):
    from helpers import GOOD

    # [base] must come before the [[mounts]] array of tables
    p = tmp_path / "s.toml"
    head, rest = GOOD.split("[[mounts]]", 1)
    p.write_text(head + '[base]\nmodel = "frf"\nfrequency_hz = [0.0, 500.0]\n'
                 'stiffness_re = [[1e12, 1e12, 1e12], [1e12, 1e12, 1e12]]\n'
                 'stiffness_im = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]\n\n[[mounts]]' + rest)
    s = am.load_system(p)
    rigid_text = head + "[[mounts]]" + rest
    (tmp_path / "r.toml").write_text(rigid_text)
    r = am.load_system(tmp_path / "r.toml")
    f = np.geomspace(1, 200, 50)
    a = _resp(s.frf(f, outputs=["x", "rx", "a_Fr"], method="direct"))
    b = _resp(r.frf(f, outputs=["x", "rx", "a_Fr"], method="direct"))
    assert frf_rel_err(a, b) < 1e-5  # a very stiff measured base is the rigid base
