"""Eigensolutions: first-order form, second-order form, KED, TRA metrics."""

import json

import numpy as np
import pytest

import activemount as am
from activemount.system import Mount, MountingSystem, Powertrain, ked

from helpers import REPO, SYSTEMS, symmetric_system

EPS = np.finfo(float).eps


def _eig_roundoff(A):
    """Eigenvalues of ``A`` and the round-off of each: a backward-stable eigensolver perturbs ``A`` by about
    n eps |A|, which moves eigenvalue i by that times its condition number 1 / |y_i^H x_i| (Wilkinson;
    unit left and right eigenvectors); ten times it for the growth factor."""
    import scipy.linalg

    A = np.asarray(A)
    ev, left, right = scipy.linalg.eig(A, left=True, right=True)
    kappa = 1.0 / np.abs(np.sum(left.conj() * right, axis=0))
    return ev, 10 * A.shape[0] * EPS * np.linalg.norm(A, 2) * kappa


@pytest.fixture(params=SYSTEMS, ids=[p.stem for p in SYSTEMS])
def shipped(request):
    return am.load_system(request.param)


def test_complex_modes_are_all_the_plant_eigenvalues(shipped):
    res = shipped.modes()
    ev, roundoff = _eig_roundoff(shipped.plant().A)
    ev, roundoff = ev[ev.imag >= 0], roundoff[ev.imag >= 0]
    ours = np.concatenate([res.eigenvalues, res.internal_eigenvalues])
    assert ours.size == ev.size
    for lam, tol in zip(ev, roundoff):
        assert np.min(np.abs(ours - lam)) <= tol


def test_voigt_modes_equal_second_order_form():
    s = am.load_system(REPO / "systems" / "pendulum_3mount.toml")
    M, K, C = s.matrices()
    n = M.shape[0]
    companion = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    ev, roundoff = _eig_roundoff(companion)
    ev, roundoff = ev[ev.imag > 0], roundoff[ev.imag > 0]
    order = np.lexsort((ev.imag, ev.real))  # np.sort_complex's order
    res = s.modes()
    # the companion's round-off, twice for the package's own (other) first-order form
    assert np.all(np.abs(np.sort_complex(res.eigenvalues) - ev[order]) <= 2 * roundoff[order])
    assert res.internal_eigenvalues.size == 0


def test_ked_columns_sum_to_100(shipped):
    for kind in ("real", "complex"):
        res = shipped.modes(kind)
        # each column is normalised by its own energy: a sum of six terms, round-off ~6 eps (1e-12 is 4.5e3 eps)
        np.testing.assert_allclose(res.ked.sum(axis=0), 100.0, rtol=1e-12)


def test_complex_ked_tends_to_real_ked_with_vanishing_damping():
    s = symmetric_system(a=0.31, b=0.17, h=0.13, c=(1e-3, 1e-3, 1e-3))
    # Non-proportional damping gives the shapes an imaginary part O(zeta), which moves the energy split and
    # |lambda| only at O(zeta^2) (zeta ~ 5e-7 here: 2.4e-13); 10 zeta^2 plus 1e3 eps of the eigenvectors'
    # round-off.  A damping-dependent error at first order (O(zeta), 5e-7) fails.
    zeta = float(np.max(s.modes().damping_ratio))
    tol = 10 * zeta**2 + 1e3 * EPS
    np.testing.assert_allclose(s.modes().ked, s.modes("real").ked, atol=100 * tol)  # percent
    np.testing.assert_allclose(s.modes().natural_frequency_hz, s.modes("real").natural_frequency_hz, rtol=tol)


def test_symmetric_system_is_decoupled():
    res = symmetric_system().modes("real")
    # bounce (z) and yaw (rz) are uncoupled: 100 % of their kinetic energy in one DOF
    pure = [d for d, idx in zip(res.dominant_dof, res.decoupling_index) if idx > 100 - 1e-9]
    assert sorted(pure) == ["rz", "z"]
    # the other four are the coupled x-ry and y-rx pairs: energy only in their own pair
    for r, d in enumerate(res.dominant_dof):
        pair = {"x": "ry", "ry": "x", "y": "rx", "rx": "y"}.get(d)
        if pair:
            i, j = res.dof_names.index(d), res.dof_names.index(pair)
            # the other DOFs are zero by symmetry, left at the eigenvectors' round-off, eps / (relative gap)
            # ~1e-14 of the energy; 1e-9 % is 1e-11 of it
            assert res.ked[i, r] + res.ked[j, r] == pytest.approx(100.0, abs=1e-9)


def test_tra_metrics_on_a_focalised_roll_mount():
    # Diagonal inertia, crank along x: the TRA is x.  Four mounts in the y-z plane symmetric about x
    # give a pure roll mode about x: 100 % of its energy about the TRA, axis at 0 degrees.
    pt = Powertrain(mass=100.0, inertia=np.diag([4.0, 6.0, 7.0]), crank_axis=[1, 0, 0])
    mounts = [Mount.voigt(f"m{i}", [sx * 0.3, sy * 0.2, 0.0], [1e5, 1e5, 2e5]) for i, (sx, sy) in
              enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])]
    res = MountingSystem(powertrain=pt, mounts=mounts).modes("real")
    r = res.roll_mode
    assert res.dominant_dof[r] == "rx"
    # as above: the energy off the TRA is round-off of the shape, 1e-11 of it at most
    assert res.tra_ked[r] == pytest.approx(100.0, abs=1e-9)
    # The angle is arccos(cos): a cos k ulp below 1 gives sqrt(2 k eps) rad, 8.5e-7 deg for one ulp.  Allow
    # k = 8 (the norm and dot product's round-off): 3.4e-6 deg.
    assert res.tra_alignment_deg == pytest.approx(0.0, abs=np.degrees(np.sqrt(16 * EPS)))


def test_ked_function_real_shape_classical():
    M = np.diag([2.0, 1.0])
    phi = np.array([1.0, 2.0])
    np.testing.assert_allclose(ked(M, phi)[:, 0], [100 * 2 / 6, 100 * 4 / 6])


def test_response_decoupling_high_frequency_limit(shipped):
    # Mass-controlled at high frequency: theta -> -I^-1 e_T T / omega^2, i.e. rotation about the TRA.
    res = shipped.decoupling([2000.0])
    assert res.tra_share[0] > 99.9


def test_mode_result_table_and_dict(shipped):
    res = shipped.modes()
    text = res.summary()
    assert "TRA direction" in text and "roll mode" in text
    d = res.to_dict()
    json.dumps(d, allow_nan=False)  # JSON data, no NaN
    f = [m["natural_frequency_hz"] for m in d["modes"]]
    assert f == sorted(f) and len(f) == res.n_modes
    # every number the table prints is in the dict (to the table's rounding)
    for _r, m in enumerate(d["modes"]):
        assert f"{m['natural_frequency_hz']:9.3f} {m['damping_ratio']:7.4f}" in text
        assert f"{m['decoupling_percent']:7.1f}% {m['tra_kinetic_energy_percent']:6.1f}" in text
    for m in d["internal_modes"]:
        assert f"{m['natural_frequency_hz']:.2f} Hz (zeta {m['damping_ratio']:.3f})" in text


def test_ked_plot(tmp_path, shipped):
    from activemount.plotting import save_figure

    for style in ("heatmap", "bars"):
        p = tmp_path / f"{style}.png"
        save_figure(shipped.modes().plot(style=style), p)
        assert p.stat().st_size > 5000


def test_tra_share_is_a_fraction(shipped):
    # the inertia-orthogonal split never gives more energy about the TRA than in total: a ratio a / b with
    # a <= b (Cauchy-Schwarz), times 100, may exceed 100 only by round-off, a few ulp (1e-12 % is 45 eps)
    for kind in ("real", "complex"):
        t = shipped.modes(kind).tra_ked
        assert np.all(t >= 0) and np.all(t <= 100 + 1e-12)
    share = shipped.decoupling(np.geomspace(0.5, 500, 200)).tra_share
    assert np.all(share >= 0) and np.all(share <= 100 + 1e-12)  # the same ratio in the response


def test_ked_plot_bad_style_names_the_choices(shipped):
    from activemount.errors import ParameterError

    with pytest.raises(ParameterError, match=r"plot_ked: parameter 'style' = 'pie' .*'heatmap', 'bars'"):
        shipped.modes("real").plot(style="pie")


# ------------------------------------------------------------------ assignment of complex modes
def _independent_macs(system):
    """Mass-MAC of every real mode with every oscillatory plant eigenvector, computed here."""
    real = system.modes(kind="real")
    M = system.mass_matrix()
    ev, V = np.linalg.eig(np.asarray(system.plant().A))
    # LAPACK gives a real matrix's real eigenvalues a zero imaginary part; the oscillatory ones of the shipped
    # plants have imag >= 0.2 of the largest |ev|: 1e-9 separates the two with room either side.
    osc = ev.imag > 1e-9 * np.abs(ev).max()
    Q = V[:6, osc]
    phi = real.shapes
    num = np.abs(phi.T @ M @ Q) ** 2
    den = np.real(np.einsum("ir,ij,jr->r", Q.conj(), M, Q))[None, :] * np.einsum("ir,ij,jr->r", phi, M, phi)[:, None]
    return real, num / den


def test_assignment_margin_is_the_mac_to_the_assigned_and_the_runner_up_eigenvector():
    system = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    modes = system.modes()
    real, mac = _independent_macs(system)
    flexible = np.abs(real.eigenvalues) > 0
    for r in np.flatnonzero(flexible):
        # the assigned eigenvector's MAC is one of the row's values; the runner-up is the best of the others
        row = np.sort(mac[r])[::-1]
        k = int(np.argmin(np.abs(row - modes.assignment_mac[r])))
        assert row[k] == pytest.approx(modes.assignment_mac[r], rel=1e-6)
        assert np.max(np.delete(row, k)) == pytest.approx(modes.assignment_runner_up_mac[r], rel=1e-6, abs=1e-9)
    m = modes.assignment_margin
    assert np.all(m[np.isfinite(m)] > 0)
    d = modes.to_dict()
    json.dumps(d, allow_nan=False)
    assert {"assignment_mac", "assignment_runner_up_mac", "assignment_margin"} <= set(d["modes"][0])
    assert "runner-up" in modes.summary()


def test_a_small_assignment_margin_warns_in_words(monkeypatch):
    from activemount.system import modes as modes_module

    system = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    least = np.nanmin(system.modes().assignment_margin)
    monkeypatch.setattr(modes_module, "ASSIGNMENT_MARGIN_WARN", least + 0.05)
    fresh = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    with pytest.warns(modes_module.ModeAssignmentWarning, match=r"near-tie"):
        result = fresh.modes()
    assert "NEAR-TIE" in result.summary()


def test_no_real_modes_where_the_hydraulic_mount_has_negative_storage_stiffness():
    # Mount D (the engine mount's r axis of the transverse layout): between its notch and its inertia-track
    # resonance the fluid column's inertia outweighs the rubber, and its storage stiffness Re K(f) is negative.
    # Found from the mount's own K(f), not from the code under test.
    import re

    from activemount.errors import NoRealModesError, SolverError
    from activemount.mounts import MOUNT_D

    s = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    assert s.elements[s.element_names.index("engine_r")] == MOUNT_D
    f = np.linspace(1.0, 60.0, 5901)
    K = MOUNT_D.dynamic_stiffness(f)
    assert np.any(K.real < 0), "Mount D's storage stiffness dips below zero below its track resonance"
    f0 = float(f[np.argmin(K.real)])
    k0 = float(MOUNT_D.dynamic_stiffness(np.array([f0]))[0].real)
    # -1.5 MN/m along one axis outweighs what the other mounts give that direction: K is indefinite
    _, Kf, _ = s.matrices(f0)
    assert np.linalg.eigvalsh(Kf).min() < 0
    with pytest.raises(NoRealModesError) as exc:
        s.modes("real", f_hz=f0)
    msg = str(exc.value)
    assert f"at {f0:.6g} Hz" in msg and "mount engine axis r" in msg and "complex modes" in msg
    assert float(re.search(r"Re K = (\S+) N/m", msg).group(1)) == pytest.approx(k0, rel=1e-3)  # printed to 4 digits
    assert isinstance(exc.value, SolverError)  # what the error was before: callers catching it still do
    f_pos = float(f[K.real > 0][0])
    assert s.modes("real", f_hz=f_pos).natural_frequency_hz.min() > 0  # where Re K > 0 the real modes exist
