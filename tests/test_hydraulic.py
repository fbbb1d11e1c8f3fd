import dataclasses

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from activemount.errors import ParameterError, ShapeError
from activemount.mounts import MOUNT_D, MOUNT_D_DECOUPLER_AREA, MOUNT_D_FREE, MOUNT_D_FREE_PUBLISHED, HydraulicMount

from helpers import RTOL_EXACT, assert_rel_close, ss_dynamic_stiffness

F_BAND = np.geomspace(0.1, 1000.0, 400)
#: One closed form evaluated two algebraically equal ways in float64: round-off ~10-100 eps (2.2e-16).
RTOL_FORM = 1e-12


def fluid_network_stiffness(m, f_hz):
    """K(j omega) by solving the un-eliminated fluid equations at each frequency.

    The equations are those of Singh et al. (1992), docs/theory.md#linear-mount.

    Unknowns (P1, P2, Qi, Qd) for a unit top displacement; independent of the
    package's closed form and of its state elimination.
    """
    out = []
    for s in 2j * np.pi * np.asarray(f_hz):
        free = m.I_d is not None
        Zd = (m.I_d * s + m.R_d) if free else None
        A = np.array([
            [m.C_1 * s, 0, 1, 1],
            [0, m.C_2 * s, -1, -1],
            [-1, 1, m.I_i * s + m.R_i, 0],
            [-1, 1, 0, Zd] if free else [0, 0, 0, 1],
        ], dtype=complex)
        b = np.array([m.A_r * s, 0, 0, 0], dtype=complex)
        P1 = np.linalg.solve(A, b)[0]
        out.append(m.k_r + m.b_r * s + m.A_r * P1)
    return np.array(out)


def test_closed_form_equals_fluid_network_and_statespace(mount_d):
    K = mount_d.dynamic_stiffness(F_BAND)
    assert_rel_close(K, fluid_network_stiffness(mount_d, F_BAND), RTOL_EXACT, "closed form vs fluid network")
    assert_rel_close(ss_dynamic_stiffness(mount_d.statespace(), F_BAND), K, RTOL_EXACT, "state space vs closed form")


def test_static_limit():
    # Hand value from Mount D's published values ([Review] section 3): k_r + A_r^2 / (C_1 + C_2)
    expected = 320e3 + 3.31e-3**2 / (2.5e-11 + 2.4e-9)
    assert MOUNT_D.static_stiffness == pytest.approx(expected, rel=1e-12)
    assert complex(MOUNT_D.dynamic_stiffness(0.0)) == pytest.approx(expected, rel=1e-12)
    assert complex(MOUNT_D_FREE.dynamic_stiffness(0.0)) == pytest.approx(expected, rel=1e-12)
    assert MOUNT_D.rates(0.0)[0] == pytest.approx(expected, rel=RTOL_FORM)


def test_zero_frequency_damping_rate_hand_derived():
    # dK/ds at 0 = b_r + A_r^2 C_2^2 R_i / (C_1 + C_2)^2 (expand K(s) to first order)
    m = MOUNT_D
    expected = m.b_r + m.A_r**2 * m.C_2**2 * m.R_i / (m.C_1 + m.C_2) ** 2
    assert m.rates(0.0)[1] == pytest.approx(expected, rel=1e-9)
    # and matches Im K / omega at a very low frequency
    assert m.rates(1e-4)[1] == pytest.approx(expected, rel=1e-6)


def test_high_frequency_limit(mount_d):
    f = 1e5
    K = complex(mount_d.dynamic_stiffness(f)) - 1j * 2 * np.pi * f * mount_d.b_r
    blocked = 320e3 + 3.31e-3**2 / 2.5e-11
    assert mount_d.high_frequency_stiffness == pytest.approx(blocked, rel=RTOL_FORM)
    # At 1e5 Hz the decoupler's (f_d / f)^2 ~ 2e-5 and the track's ~1e-8 of residual flow remain.
    assert K.real == pytest.approx(blocked, rel=1e-3)


def test_track_resonance_mount_d():
    # docs/theory.md#mount-d: 19.09 Hz for Mount D
    assert MOUNT_D.track_resonance_hz == pytest.approx(19.1, abs=0.05)
    undamped = MOUNT_D.replace(R_i=0.0, b_r=0.0)
    poles = undamped.statespace().poles()
    assert np.allclose(poles.real, 0, atol=1e-9 * abs(poles).max())
    # Eigenvalue of the scaled 2x2 block vs its closed form: a few ulp.
    assert abs(poles[0].imag) / (2 * np.pi) == pytest.approx(MOUNT_D.track_resonance_hz, rel=RTOL_FORM)


def test_decoupler_resonance_is_a_pole_of_the_undamped_free_mount():
    undamped = MOUNT_D_FREE.replace(R_i=0.0, R_d=0.0, b_r=0.0)
    w = np.sort(np.abs(np.linalg.eigvals(undamped._unscaled()[0])))
    assert w[0] == pytest.approx(0.0, abs=1e-6 * w[-1])  # relative track/decoupler flow: no stiffness
    assert w[-1] / (2 * np.pi) == pytest.approx(MOUNT_D_FREE.decoupler_resonance_hz, rel=1e-9)
    # the representative decoupler resonates above the band it softens; the published-area one inside it
    assert 300 < MOUNT_D_FREE.decoupler_resonance_hz < 600
    assert 50 < MOUNT_D_FREE_PUBLISHED.decoupler_resonance_hz < 300
    assert MOUNT_D_FREE_PUBLISHED.I_d == pytest.approx(6e-3 / MOUNT_D_DECOUPLER_AREA**2)


def test_notch_is_a_zero_of_the_undamped_model(mount_d):
    undamped = mount_d.replace(R_i=0.0, b_r=0.0, **({"R_d": 0.0} if mount_d.free_decoupler else {}))
    K = complex(undamped.dynamic_stiffness(mount_d.undamped_notch_frequency_hz))
    # Round-off of the cancelling terms (~k_r), amplified near the track pole by 1/|1 - (f/f_t)^2|: far below 1e-8.
    assert abs(K) < 1e-8 * mount_d.k_r


def test_zero_damping_limit_is_lossless():
    undamped = MOUNT_D.replace(R_i=0.0, b_r=0.0)
    f = np.linspace(0.5, 200, 300)
    f = f[np.abs(f - undamped.track_resonance_hz) > 0.5]
    K = undamped.dynamic_stiffness(f)
    # Lossless: Im K is round-off of terms at most ~20 |K| (0.5 Hz from the pole): far below 1e-9.
    assert np.max(np.abs(K.imag)) < 1e-9 * np.max(np.abs(K))


def test_peak_loss_angle_matches_dense_grid():
    phi, f_phi = MOUNT_D.peak_loss_angle()
    f = np.linspace(10, 25, 150001)
    dense = MOUNT_D.loss_angle_deg(f)
    # Grid h = 1e-4 Hz: its maximum is within phi''(h/2)^2/2 = 7e-9 deg and h/2 = 5e-5 Hz of the true peak.
    assert phi == pytest.approx(dense.max(), abs=1e-6)
    assert f_phi == pytest.approx(f[np.argmax(dense)], abs=2e-4)
    assert phi > 90  # the sharp linear resonance of docs/theory.md#mount-d (3.3)


def test_mechanical_parameters_round_trip(mount_d):
    mech = mount_d.mechanical_parameters()
    other = HydraulicMount.from_mechanical(**mech, A_r=2.0 * mount_d.A_r)
    assert_rel_close(other.dynamic_stiffness(F_BAND), mount_d.dynamic_stiffness(F_BAND), RTOL_EXACT, "mechanical")


@pytest.mark.parametrize("field, value, rule", [
    ("k_1", 0.0, "positive"), ("A_r", 0.0, "positive"), ("m_i", -1.0, "positive"), ("b_i", -1.0, "non-negative"),
], ids=["k_1-zero", "area-zero", "m_i-negative", "b_i-negative"])
def test_from_mechanical_names_the_mechanical_parameter(mount_d, field, value, rule):
    # the error names the caller's (mechanical) parameter, not the fluid one derived from it
    kw = dict(mount_d.mechanical_parameters(), A_r=mount_d.A_r)
    kw[field] = value
    with pytest.raises(ParameterError, match=rf"from_mechanical: parameter '{field}' = .*must be {rule}"):
        HydraulicMount.from_mechanical(**kw)


def _hautus_rank_deficit(A, B, C):
    n = A.shape[0]
    bad = []
    for lam in np.linalg.eigvals(A):
        M = np.hstack([A - lam * np.eye(n), B])
        N = np.vstack([A - lam * np.eye(n), C])
        # Numerical rank: eigvals and the SVD are accurate to ~eps |M|; 1e-9 |M| is far above that, below a real rank.
        if np.linalg.matrix_rank(M, tol=1e-9 * np.linalg.norm(M)) < n or \
           np.linalg.matrix_rank(N, tol=1e-9 * np.linalg.norm(N)) < n:
            bad.append(lam)
    return bad


def test_statespace_minimal(mount_d):
    ss = mount_d.statespace()
    assert ss.input_labels == ["x", "x_dot"] and ss.output_labels == ["F_T"]
    # A pole at 0 would come out at ~eps |A| (~1e-12); the slowest real pole is above 1 rad/s.
    assert np.all(np.abs(ss.poles()) > 1e-6), "pole at s = 0 (uncontrollable volume integrator)"
    assert not _hautus_rank_deficit(ss.A, ss.B, ss.C)
    assert control.minreal(ss, verbose=False).nstates == ss.nstates


def test_internal_outputs_conserve_volume(mount_d):
    ss = mount_d.statespace(internal=True)
    assert ss.output_labels[:3] == ["F_T", "p_1", "p_2"]
    w = 2 * np.pi * F_BAND
    H = np.asarray(ss(1j * w))
    P1 = H[1, 0] + 1j * w * H[1, 1]
    P2 = H[2, 0] + 1j * w * H[2, 1]
    # C_1 p_1 + C_2 p_2 = A_r x for a unit displacement
    assert_rel_close(mount_d.C_1 * P1 + mount_d.C_2 * P2, np.full(w.shape, mount_d.A_r), RTOL_EXACT, "volume")


def log_uniform(lo, hi):
    return st.floats(np.log10(lo), np.log10(hi)).map(lambda e: 10.0**e)


@settings(max_examples=60, deadline=None)
@given(
    k_r=log_uniform(1e4, 1e7), b_r=log_uniform(1e-1, 1e4), A_r=log_uniform(1e-4, 1e-2),
    C_1=log_uniform(1e-12, 1e-9), C_2=log_uniform(1e-11, 1e-7), I_i=log_uniform(1e4, 1e8),
    R_i=log_uniform(1e5, 1e10), free=st.booleans(), I_d=log_uniform(1e2, 1e6), R_d=log_uniform(1e4, 1e10),
)
def test_passivity_random_parameters(k_r, b_r, A_r, C_1, C_2, I_i, R_i, free, I_d, R_d):
    kw = dict(I_d=I_d, R_d=R_d) if free else {}
    m = HydraulicMount(k_r=k_r, b_r=b_r, A_r=A_r, C_1=C_1, C_2=C_2, I_i=I_i, R_i=R_i, **kw)
    K = m.dynamic_stiffness(np.geomspace(0.01, 2000, 300))
    # Im K >= 0 up to the round-off of its terms, ~10 eps of |K|.
    assert np.all(K.imag >= -1e-12 * np.abs(K))


FIELDS = [f.name for f in dataclasses.fields(HydraulicMount)]
NONZERO = {"k_r", "A_r", "C_1", "C_2", "I_i"}


@pytest.mark.parametrize("field", [f for f in FIELDS if f not in ("I_d", "R_d")])
@pytest.mark.parametrize("value", [-1.0, np.nan, np.inf, [1.0, 2.0]], ids=["negative", "nan", "inf", "shape"])
def test_invalid_parameter_named(field, value):
    exc = ShapeError if isinstance(value, list) else ParameterError
    with pytest.raises(exc, match=rf"HydraulicMount: parameter '{field}'"):
        MOUNT_D.replace(**{field: value})


@pytest.mark.parametrize("field", sorted(NONZERO))
def test_zero_not_allowed(field):
    with pytest.raises(ParameterError, match=rf"'{field}' = 0 .*must be positive"):
        MOUNT_D.replace(**{field: 0.0})


def test_decoupler_needs_both_parameters():
    with pytest.raises(ParameterError, match="'I_d' .* 'R_d' .*give both"):
        MOUNT_D.replace(I_d=1e4)
    with pytest.raises(ParameterError, match="'I_d' = -1 .*positive"):
        MOUNT_D.replace(I_d=-1.0, R_d=1.0)


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        MOUNT_D.k_r = 1.0


F_DENSE = np.geomspace(0.1, 2000.0, 20001)


def _dense_minima(mount):
    mag = np.abs(mount.dynamic_stiffness(F_DENSE))
    i = np.flatnonzero((mag[1:-1] < mag[:-2]) & (mag[1:-1] <= mag[2:])) + 1
    return F_DENSE[i], mag[i]


@pytest.mark.parametrize("mount", [MOUNT_D, MOUNT_D_FREE, MOUNT_D_FREE_PUBLISHED], ids=["fixed", "free", "published"])
def test_notch_and_minima_are_what_the_magnitude_shows(mount):
    f_min, m_min = _dense_minima(mount)
    found = mount.stiffness_minima()
    # F_DENSE steps by 5e-4 (relative): its minima are within 2.5e-4 of the refined ones.
    np.testing.assert_allclose([f for f, _ in found], f_min, rtol=1e-3)
    below = f_min[m_min < mount.static_stiffness]
    if below.size:  # the notch on the same grid: within its half step, 2.5e-4
        assert mount.notch_frequency_hz == pytest.approx(below[np.argmin(m_min[m_min < mount.static_stiffness])],
                                                         rel=1e-3)
    else:
        assert mount.notch_frequency_hz is None
    assert mount.characteristics()["notch_frequency_hz"] == mount.notch_frequency_hz


def test_mount_d_notch_and_the_representative_decoupler():
    # Mount D's damped notch is near (below) its undamped zero; the free decoupler shows none but softens
    # the mount from above the track resonance to 300 Hz, which the review's plate damping cannot do.
    assert 11.5 < MOUNT_D.notch_frequency_hz < MOUNT_D.undamped_notch_frequency_hz
    assert MOUNT_D_FREE.notch_frequency_hz is None
    f = np.geomspace(100, 300, 201)
    free, fixed = np.abs(MOUNT_D_FREE.dynamic_stiffness(f)), np.abs(MOUNT_D.dynamic_stiffness(f))
    assert np.all(free < fixed)
    assert np.max(free / fixed) < 1.0 and np.min(free / fixed) < 0.6
    lo, hi = MOUNT_D_FREE.decoupler_band_hz()
    assert lo < 100 and hi > 300
    # the published plate damping: zeta_d f_d = b_d / (4 pi m_d) = 1326 Hz whatever the area
    pub = MOUNT_D_FREE_PUBLISHED
    zeta_f = pub.R_d / (4 * np.pi * pub.I_d)
    assert zeta_f == pytest.approx(100.0 / (4 * np.pi * 6e-3), rel=1e-12)
    assert np.all(np.abs(pub.dynamic_stiffness(f)) > fixed)  # stiffer than the fixed mount above 100 Hz


def test_zero_frequency_damping_closed_form_equals_the_state_space_derivative(mount_d):
    # c(0) = dIm K/d omega at 0: the closed form of HydraulicMount against the generic dK/ds of its block
    from activemount.mounts.elements import Element

    for m in (mount_d, mount_d.replace(R_i=0.0), mount_d.replace(b_r=0.0, R_i=2 * mount_d.R_i)):
        assert m._zero_frequency_damping() == pytest.approx(Element._zero_frequency_damping(m), rel=1e-12)
    # and the limit of Im K / omega
    w = 2 * np.pi * 1e-4
    assert mount_d.rates(0.0)[1] == pytest.approx(mount_d.dynamic_stiffness(1e-4).imag / w, rel=1e-7)
