"""Mode tracking by shape (mass-weighted MAC, optimal assignment) in the Monte Carlo.

The expected identities come from independent facts: continuation of the
eigenvectors along a fine path from the nominal to the sample (scipy's
generalised ``eigh``/``eig``, not the batched engine's solver), the
closed-form modes of a layout whose translational modes are the columns of a
rotation matrix, brute force over all permutations, and the symmetry of the
problem under relabelling the sampled modes.
"""

import dataclasses
import itertools
import warnings

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import activemount as am
from activemount.sweep import Constraint, Quantity, Tolerances, monte_carlo
from activemount.sweep.batch import MODE_NAMES, assemble_batch, designs_from_system, modes_batch
from activemount.sweep.tracking import MAC_THRESHOLD, ModeReference, assign_modes, mass_mac
from activemount.system import Mount, MountingSystem, Powertrain
from activemount.system.modes import ModeAssignmentWarning

from helpers import REPO

SHIPPED = REPO / "systems" / "transverse_4mount.toml"
SHIPPED_TOL = Tolerances(stiffness=0.15, position_m=0.003, orientation_deg=1.0)  # designs/robustness_sweep.toml

# ----------------------------------------------------------------------------- a veering pair
#: Rear mounts of the bounce-pitch layout at x = -C: with C = sqrt(0.06) m the mass-normalised bounce and
#: pitch stiffnesses are equal, and the two modes are 50/50 mixtures of z and ry.
C_EQUAL = np.sqrt(0.06)
C_NOMINAL, C_SAMPLE = 0.995 * C_EQUAL, 1.005 * C_EQUAL  # the rear pair moved back by 2.4 mm


def bounce_pitch_system(c):
    """Bounce and pitch close (14.2 and 14.6 Hz) and strongly coupled; the other four modes pure and apart.

    Four vertical mounts at x = +sqrt(0.06), -c (y = +-0.25) carry z, rx and ry; four horizontal mounts at
    the CG height carry x, y and rz and nothing else.  The z-ry pair's mixing angle crosses 45 degrees
    as ``c`` passes sqrt(0.06): the mode with the larger z energy changes although the shapes barely turn.
    """
    pt = Powertrain(mass=100.0, inertia=np.diag([4.0, 6.0, 5.0]))
    a = C_EQUAL
    ms = [Mount.voigt(f"v{i}", [x, y, -0.1], [0, 0, k], [0, 0, 0.004 * k]) for i, (x, y, k) in
          enumerate([(a, 0.25, 210e3), (a, -0.25, 210e3), (-c, 0.25, 200e3), (-c, -0.25, 200e3)])]
    ms += [Mount.voigt(f"h{i}", [sx * 0.3, sy * 0.2, 0.0], [150e3, 100e3, 0.0], [300, 200, 0]) for i, (sx, sy) in
           enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])]
    return MountingSystem(pt, ms, name="bounce-pitch")


def _sorted_modes(M, K, C, kind):
    """Modes by scipy (sorted by frequency): real ``eigh(K, M)`` or the displacement part of ``eig`` of the
    first-order form; shapes (6, 6)."""
    if kind == "real":
        w2, phi = scipy.linalg.eigh(K, M)
        return np.sqrt(w2), phi
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam, V = scipy.linalg.eig(A)
    keep = np.flatnonzero(lam.imag > 0)
    keep = keep[np.argsort(np.abs(lam[keep]))]
    return np.abs(lam[keep]), V[:n, keep]


def continued_identity(matrices, kind):
    """Follow every mode along a path of ``(M, K, C)``: index at the path's end of each mode of its start.

    Consecutive steps are matched by the largest ``|phi^H M psi|^2`` (each step must be unambiguous).
    """
    _, prev = _sorted_modes(*matrices[0], kind)
    ident = np.arange(6)
    for M, K, C in matrices[1:]:
        _, cur = _sorted_modes(M, K, C, kind)
        ip = np.abs(prev.conj().T @ M @ cur) ** 2
        ip /= np.outer(np.real(np.einsum("im,ij,jm->m", prev.conj(), M, prev)),
                       np.real(np.einsum("im,ij,jm->m", cur.conj(), M, cur)))
        step = np.argmax(ip, axis=1)
        # A fine path: a mode's shape turns by a few degrees per step (MAC near 1), so the match is unique.
        assert np.all(ip[np.arange(6), step] > 0.9) and len(set(step)) == 6
        ident = step[ident]
        prev = cur
    return ident


@pytest.mark.parametrize("kind", ["real", "complex"])
def test_close_coupled_pair_keeps_its_identity_where_the_largest_entry_label_flips(kind):
    nominal, sample = bounce_pitch_system(C_NOMINAL), bounce_pitch_system(C_SAMPLE)
    ref = ModeReference.from_designs(designs_from_system(nominal), kind)
    d = designs_from_system(sample)
    modes = modes_batch(designs=d, kind=kind, shapes=True)
    # the premise: the nominal's bounce (largest z energy) is a mixture near 50 %, and in the sample the
    # largest z energy belongs to the other mode of the pair
    z = ref.index["z"]
    nom_ked = modes_batch(designs=designs_from_system(nominal), kind=kind).ked[0]
    assert 50 < nom_ked[2, z] < 60
    assert modes.label_index("z")[0] != z and modes.label_index("ry")[0] == z
    # the independent identity: continuation along 201 steps of the rear mounts' position
    path = [bounce_pitch_system(c).matrices() for c in np.linspace(C_NOMINAL, C_SAMPLE, 201)]
    ident = continued_identity(path, kind)
    tracking = ref.track(d, modes)
    np.testing.assert_array_equal(tracking.index[0], ident)
    assert tracking.mode_index("z")[0] == ident[z]
    # tracked, the bounce keeps its frequency (a small shift), labelled it jumps to the pitch mode's
    tracked = ref.apply(d, modes)
    f_nom = modes_batch(designs=designs_from_system(nominal), kind=kind).natural_frequency_hz[0, z]
    assert tracked.frequency("z")[0] == modes.natural_frequency_hz[0, ident[z]]
    assert abs(tracked.frequency("z")[0] - f_nom) < abs(modes.frequency("z")[0] - f_nom)


# ----------------------------------------------------------------------------- identity
@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), kind=st.sampled_from(["real", "complex"]))
def test_mac_of_a_system_with_itself_is_the_identity(seed, kind):
    """Any perturbed shipped layout (inertia-coupled): its modes against themselves."""
    s = am.load_system(SHIPPED)
    d = SHIPPED_TOL.sample(designs_from_system(s), np.random.default_rng(seed), 1)
    modes = modes_batch(designs=d, kind=kind, shapes=True)
    mac = mass_mac(d.mass_matrix(), modes.shapes[0], modes.shapes)
    M = d.mass_matrix()
    if kind == "real":
        # mass-normalised modes of one M are M-orthonormal: MAC = I up to rounding, which the Cholesky
        # transform amplifies by cond(M) (~ 1e2 here) over 1e-16: 1e-12 leaves a wide margin
        assert np.linalg.cond(M) < 1e3
        np.testing.assert_allclose(mac[0], np.eye(6), atol=1e-12)
    else:
        # complex modes of non-proportional damping are not M-orthogonal, but each equals itself
        # (Cauchy-Schwarz with equality): the diagonal is 1 to rounding
        np.testing.assert_allclose(np.diag(mac[0]), 1.0, rtol=1e-12)
    index, pair = assign_modes(mac)
    np.testing.assert_array_equal(index[0], np.arange(6))
    np.testing.assert_allclose(pair[0], 1.0, rtol=1e-12)  # each mode with itself, as above
    ref = ModeReference(shapes=modes.shapes[0], index={m: int(modes.label_index(m)[0]) for m in MODE_NAMES},
                        frequency_hz=modes.natural_frequency_hz[0], kind=kind)
    np.testing.assert_array_equal(ref.track(d, modes).index[0], np.arange(6))


def test_doubly_stochastic_for_real_modes_of_one_mass_matrix():
    """``C = Phi^T M Psi`` is orthogonal for two M-orthonormal bases: rows and columns of MAC sum to 1."""
    s = am.load_system(SHIPPED)
    nom = designs_from_system(s)
    d = SHIPPED_TOL.sample(nom, np.random.default_rng(4), 500)
    ref = ModeReference.from_designs(nom, "real")
    mac = mass_mac(d.mass_matrix(), ref.shapes, modes_batch(designs=d, kind="real", shapes=True).shapes)
    # sums of six terms of orthonormal bases, each rounded to ~1e-15 (see the identity test's note)
    np.testing.assert_allclose(mac.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(mac.sum(axis=2), 1.0, atol=1e-12)


# ----------------------------------------------------------------------------- the assignment
def _brute_force(mac):
    """Largest total MAC over all 720 one-to-one assignments of one (6, 6) matrix."""
    return max(sum(mac[i, p[i]] for i in range(6)) for p in itertools.permutations(range(6)))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), spread=st.floats(0.05, 3.0))
def test_assignment_is_optimal_against_brute_force(seed, spread):
    """Squared orthogonal matrices near a permutation (``spread`` small: the fast path) or far (collisions)."""
    rng = np.random.default_rng(seed)
    n = 12
    Q = np.linalg.qr(np.eye(6) + spread * rng.standard_normal((n, 6, 6)))[0]
    perm = np.array([rng.permutation(6) for _ in range(n)])
    mac = np.take_along_axis(Q * Q, perm[:, None, :], axis=2)
    index, pair = assign_modes(mac, threshold=0.0)
    for i in range(n):
        assert sorted(index[i]) == list(range(6))  # one-to-one
        # totals of six numbers of order 1: equal to rounding
        assert pair[i].sum() == pytest.approx(_brute_force(mac[i]), abs=1e-12)
        np.testing.assert_array_equal(pair[i], mac[i, np.arange(6), index[i]])


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), kind=st.sampled_from(["real", "complex"]))
def test_shuffled_sampled_modes_give_the_same_tracked_result(seed, kind):
    """Relabelling the sampled modes (a different permutation per design) changes no tracked quantity."""
    s = am.load_system(SHIPPED)
    nom = designs_from_system(s)
    d = SHIPPED_TOL.sample(nom, np.random.default_rng(7), 300)  # includes designs whose labels swap
    ref = ModeReference.from_designs(nom, kind)
    modes = modes_batch(designs=d, kind=kind, shapes=True)
    rng = np.random.default_rng(seed)
    perm = np.array([rng.permutation(6) for _ in range(d.n)])

    def cols(a):
        return np.take_along_axis(a, perm if a.ndim == 2 else perm[:, None, :], axis=-1)

    shuffled = dataclasses.replace(modes, eigenvalues=cols(modes.eigenvalues),
                                   natural_frequency_hz=cols(modes.natural_frequency_hz),
                                   damping_ratio=cols(modes.damping_ratio), ked=cols(modes.ked),
                                   tra_ked=cols(modes.tra_ked), tra_angle_deg=cols(modes.tra_angle_deg),
                                   shapes=cols(modes.shapes))
    a, b = ref.apply(d, modes), ref.apply(d, shuffled)
    # shuffled column perm[i, j] is original column ... : the tracked index maps through the permutation
    np.testing.assert_array_equal(np.take_along_axis(perm, b.tracking.index, axis=1), a.tracking.index)
    for m in MODE_NAMES:
        np.testing.assert_array_equal(a.frequency(m), b.frequency(m))
        np.testing.assert_array_equal(a.decoupling(m), b.decoupling(m))
        np.testing.assert_array_equal(a.damping(m), b.damping(m))
    np.testing.assert_array_equal(a.tra_alignment_deg(), b.tra_alignment_deg())


# ----------------------------------------------------------------------------- unmatched modes
def rotated_spring_system():
    """Translational modes along the axes of one mount at the CG; rotations held by symmetric pairs.

    Mount "c" at the CG with rates (100, 200, 300) kN/m along its local axes p, q, r; three pairs of
    isotropic mounts at +-0.4 m along x, y, z add the same rate along every direction (so the
    translational block is ``R diag(k) R^T + const I``) and no translation-rotation coupling (the
    pairs are symmetric about the CG).  With the isotropic translational mass ``m I`` the
    translational modes are the columns of the mount's rotation matrix ``R``, whatever ``R`` is, at
    fixed frequencies (10.1, 11.3, 12.3 Hz); the rotational ones (11.6, 12.7, 14.2 Hz: distinct from
    them, so no eigenspace is shared) do not move with ``R``.
    """
    pt = Powertrain(mass=100.0, inertia=np.diag([4.0, 6.0, 5.0]))
    ms = [Mount.voigt("c", [0, 0, 0], [100e3, 200e3, 300e3], [0, 0, 0])]
    for ax in range(3):
        for sgn in (1, -1):
            p = np.zeros(3)
            p[ax] = sgn * 0.4
            ms.append(Mount.voigt(f"p{ax}_{'a' if sgn > 0 else 'b'}", p, [50e3, 50e3, 50e3], [0, 0, 0]))
    return MountingSystem(pt, ms, name="rotated spring")


def test_a_large_perturbation_leaves_modes_unmatched_and_counts_them():
    """Turning the centre mount mixes x, y and z: closed form MAC = R_ij^2 of its rotation matrix."""
    s = rotated_spring_system()
    n, seed, deg = 400, 3, 60.0
    tol_deg = np.zeros((7, 3))
    tol_deg[0] = deg  # only the centre mount turns, by up to 60 degrees about each axis
    tol = Tolerances(orientation_deg=tol_deg)
    req = [Constraint(Quantity("frequency", "x"), upper=100.0)]  # always met by a matched x mode
    res = monte_carlo(s, n, tol, req, seed=seed, chunk_size=n, keep_samples=True)
    # the same draws (chunk 0's stream), and the closed form of the translational MAC
    draws = tol.sample(designs_from_system(s), np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0,))), n)
    R = Rotation.from_euler("xyz", draws.orientations_deg[:, 0], degrees=True).as_matrix()  # columns p, q, r
    mac_t = R * R  # [reference axis x, y, z (the nominal's modes), sampled mode along column p, q, r]
    expected = np.zeros(3, int)  # per reference axis
    for i in range(n):  # the rotational modes match themselves (MAC 1, none with translation): a 3x3 problem
        best = max(itertools.permutations(range(3)), key=lambda p: sum(mac_t[i][j, p[j]] for j in range(3)))
        expected += np.array([mac_t[i][j, best[j]] < MAC_THRESHOLD for j in range(3)])
    ref = ModeReference.from_designs(designs_from_system(s), "real")
    t = res.mode_tracking
    got = [t["unmatched"][ref.label(ref.index[m])] for m in ("x", "y", "z")]
    assert got == expected.tolist() and sum(got) > 20  # the perturbation is large enough to matter
    # the rotations never mix: matched in every design
    assert all(t["unmatched"][ref.label(ref.index[m])] == 0 for m in ("rx", "ry", "rz"))
    # an unmatched x mode: NaN in its quantities there, the design stays valid, its requirement fails
    fx = res.values("frequency[x]")
    assert res.n_invalid == 0 and np.sum(np.isnan(fx)) == got[0]
    assert res.probability[0] == pytest.approx(1 - got[0] / n, abs=0)
    assert np.all(np.isfinite(res.values("frequency[ry]")))
    assert res.n_unmatched == sum(got)
    text = res.summary()
    assert "UNMATCHED" in text and f"{ref.label(ref.index['x'])} in {got[0]} designs" in text
    assert res.to_dict()["mode_tracking"]["unmatched"][ref.label(ref.index["x"])] == got[0]


# ----------------------------------------------------------------------------- the shipped system
def test_shipped_bounce_probability_no_longer_loses_the_label_swaps():
    """``P(frequency of mode z <= 11.5 Hz)`` of designs/robustness_sweep.toml, tracked and labelled.

    The nominal bounce (10.85 Hz, 71 % z, 19 % rz) and the yaw-bounce mode (12.12 Hz, 68 % rz, 18 % z) are
    coupled; in about 2 % of the samples the larger z energy moves to the 12 Hz mode, so the largest-entry
    label reads its frequency as the bounce's.  Every design the labels fail and tracking passes must be
    such a swap: its labelled "z" frequency is exactly its tracked rz mode's (the same eigenvalue), and
    the tracked identity is the one continuation along the path from the nominal gives.
    """
    s = am.load_system(SHIPPED)
    req = [Constraint(Quantity("frequency", "z"), upper=11.5)]
    kw = dict(seed=1, chunk_size=10_000, keep_samples=True)
    tracked = monte_carlo(s, 20_000, SHIPPED_TOL, req, **kw)
    labelled = monte_carlo(s, 20_000, SHIPPED_TOL, req, track_modes=False, **kw)
    assert labelled.settings["track_modes"] is False and not labelled.mode_tracking
    fz_t, fz_l = tracked.values("frequency[z]"), labelled.values("frequency[z]")
    rescued = (fz_l > 11.5) & (fz_t <= 11.5)
    assert rescued.mean() > 0.015  # the ~2 % the issue reports
    np.testing.assert_array_equal(fz_l[rescued], tracked.values("frequency[rz]")[rescued])
    # tracking rescues them, and fails no design that the labels pass
    assert not np.any((fz_l <= 11.5) & ~(fz_t <= 11.5))
    assert tracked.probability[0] == pytest.approx(labelled.probability[0] + rescued.mean(), abs=1e-12)
    assert tracked.probability[0] > 0.999
    assert tracked.mode_tracking["relabelled"]["z"] >= rescued.sum()
    assert "the largest-KED label would have named another mode for" in tracked.summary()
    # three rescued designs against continuation along their path from the nominal (101 steps)
    nom = designs_from_system(s)
    draws = SHIPPED_TOL.sample(nom, np.random.default_rng(np.random.SeedSequence(1, spawn_key=(0,))), 10_000)
    ref = ModeReference.from_designs(nom, "real")
    t = np.linspace(0, 1, 101)[:, None, None]
    for i in np.flatnonzero(rescued[:10_000])[:3]:
        ends = {name: (getattr(nom, name), getattr(draws, name)[i:i + 1])
                for name in ("positions", "orientations_deg", "stiffness", "damping")}
        path = dataclasses.replace(nom, **{name: a + t * (b - a) for name, (a, b) in ends.items()})
        M, K, C = assemble_batch(path)
        ident = continued_identity([(M, K[j], C[j]) for j in range(K.shape[0])], "real")
        one = draws.take(slice(i, i + 1))
        got = ref.track(one, modes_batch(designs=one, kind="real", shapes=True))
        np.testing.assert_array_equal(got.index[0], ident)


def test_a_repeated_nominal_frequency_is_warned_about():
    """Equal rates along p and q of the centre mount: the nominal x and y modes share one eigenspace."""
    s = rotated_spring_system()
    centre = s.mounts[0]
    els = (centre.elements[0], dataclasses.replace(centre.elements[1], k=centre.elements[0].k), centre.elements[2])
    s = s.replace(mounts=(dataclasses.replace(centre, elements=els),) + tuple(s.mounts[1:]))
    with pytest.warns(ModeAssignmentWarning, match="same frequency"):
        monte_carlo(s, 20, Tolerances(stiffness=0.05), seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = monte_carlo(s, 20, Tolerances(stiffness=0.05), seed=0, track_modes=False)
    assert not res.mode_tracking
