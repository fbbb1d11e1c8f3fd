"""Rational fit of a measured dynamic stiffness (activemount.mounts.rational).

References are independent of the code under test: closed-form stiffnesses
(a fractional-derivative rubber, the lumped fluid model, a standard linear
solid), a dense-grid evaluation written here, python-control's minimal
realization and transfer-function evaluation, and the eigenvalues of the
hydraulic mount's own block.
"""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from activemount.errors import ParameterError
from activemount.mounts import MOUNT_D
from activemount.mounts.rational import RationalElement, check_passivity, fit_rational

F_BAND = np.geomspace(1.0, 200.0, 60)
F_CHECK = np.geomspace(1.0, 200.0, 997)  # between the fitted points too
F_PASSIVE = np.geomspace(1e-3, 1e5, 4001)


def fractional_hydraulic(f_hz, k0=2.0e5, tau=1.0e-3, alpha=0.4, k_1=5.0e5, k_2=1.0e4, m_i=40.0, b_i=300.0):
    """Non-rational stiffness: fractional-derivative rubber ``k0 (1 + (s tau)^alpha)`` plus a fluid path.

    The fluid path is the analogous mechanical form of the lumped fluid model,
    ``k_1 (k_2 + s z) / (k_1 + k_2 + s z)`` with ``z = m_i s + b_i``.
    """
    s = 2j * np.pi * np.asarray(f_hz, float)
    z = m_i * s + b_i
    return k0 * (1 + (s * tau) ** alpha) + k_1 * (k_2 + s * z) / (k_1 + k_2 + s * z)


def _errors(K, K_ref):
    return np.max(np.abs(np.abs(K) / np.abs(K_ref) - 1)), np.max(np.abs(np.degrees(np.angle(K / K_ref))))


@pytest.fixture(scope="module")
def frac_fit():
    return fit_rational(F_BAND, fractional_hydraulic(F_BAND))


def test_fractional_rubber_plus_fluid_path_within_1_percent_and_1_degree(frac_fit):
    e_mag, e_phi = _errors(frac_fit.dynamic_stiffness(F_CHECK), fractional_hydraulic(F_CHECK))
    assert e_mag < 0.01 and e_phi < 1.0
    # the report's per-frequency error is the error against the data
    rep = frac_fit.fit
    assert rep.magnitude_error.shape == F_BAND.shape
    # The report's error is this same expression: round-off, a few eps.
    np.testing.assert_allclose(rep.magnitude_error,
                               np.abs(frac_fit.dynamic_stiffness(F_BAND)) / np.abs(fractional_hydraulic(F_BAND)) - 1,
                               atol=1e-12)
    assert rep.rms_error <= rep.tolerance


def test_fit_is_passive_on_a_dense_grid_from_1e_3_to_1e5_hz(frac_fit):
    K = frac_fit.dynamic_stiffness(F_PASSIVE)
    assert np.all(K.imag >= 0)
    assert frac_fit.static_stiffness > 0
    assert frac_fit.is_passive()


def test_fit_is_stable_and_minimal(frac_fit):
    ss = frac_fit.statespace()
    assert np.all(np.linalg.eigvals(ss.A).real < 0)
    assert control.minreal(ss, verbose=False).nstates == ss.nstates == frac_fit.order
    # Popov-Belevitch-Hautus test at every eigenvalue (the Krylov matrix is too ill-conditioned here)
    A, B, C = np.asarray(ss.A), np.asarray(ss.B[:, :1]), np.asarray(ss.C)
    n = A.shape[0]
    for lam in np.linalg.eigvals(A):
        ctrb = np.linalg.svd(np.hstack([A - lam * np.eye(n), B]), compute_uv=False)
        obsv = np.linalg.svd(np.vstack([A - lam * np.eye(n), C]), compute_uv=False)
        # A lost mode shows as sigma_min ~ eps sigma_max; 1e-8 is far above round-off, below a genuine mode's.
        assert ctrb[-1] > 1e-8 * ctrb[0] and obsv[-1] > 1e-8 * obsv[0]


def test_state_space_equals_dynamic_stiffness(frac_fit):
    ss = frac_fit.statespace(name="m")
    assert list(ss.input_labels) == ["x", "x_dot"] and list(ss.output_labels) == ["F_T"]
    f = np.geomspace(0.01, 1e4, 300)
    w = 2 * np.pi * f
    H = np.asarray(ss(1j * w))
    # Pole-residue form vs its state space: eps x cond(sI - A) over the band, ~1e2 eps here.
    np.testing.assert_allclose(H[0, 0] + 1j * w * H[0, 1], frac_fit.dynamic_stiffness(f), rtol=1e-10)
    # and at zero frequency through python-control's DC gain
    np.testing.assert_allclose(np.ravel(control.dcgain(ss))[0], frac_fit.static_stiffness, rtol=1e-10)


def test_a_rational_stiffness_is_recovered_exactly_at_its_own_order():
    # Mount D's K(s) is rational of order 2: the fit finds order 2 and the poles of the mount's own block.
    f = np.geomspace(1, 200, 60)
    e = fit_rational(f, MOUNT_D.dynamic_stiffness(f))
    assert e.order == 2
    # Vector fitting of exact order-2 data: poles to eps x cond of the column-scaled least squares, < 1e-10.
    np.testing.assert_allclose(np.sort_complex(e.poles), np.sort_complex(np.linalg.eigvals(MOUNT_D.statespace().A)),
                               rtol=1e-7)
    # The s-term dominates only at the band's top (b_r omega / |K| ~ 0.6 at 200 Hz, ~3e-3 at 1 Hz): it is less well
    # determined than the poles; K(0) lies below the data, whose 1 Hz end is within (1 / 19)^2 = 3e-3 of it.
    np.testing.assert_allclose(e.c, MOUNT_D.b_r, rtol=1e-6)
    np.testing.assert_allclose(e.static_stiffness, MOUNT_D.static_stiffness, rtol=1e-8)


@pytest.mark.slow
def test_noisy_data_is_fitted_to_the_noise_not_beyond():
    rng = np.random.default_rng(16)
    K = fractional_hydraulic(F_BAND)
    Kn = K * np.exp(0.01 * (rng.standard_normal(F_BAND.size) + 1j * rng.standard_normal(F_BAND.size)))
    e = fit_rational(F_BAND, Kn)
    rep = e.fit
    # complex relative noise of 1 % + 0.01 rad has rms 1.4 %; the fit error to the data is of that size
    assert 0.008 < rep.rms_error < 0.025
    assert rep.noise_floor is not None and rep.rms_error <= 1.5 * rep.noise_floor + 1e-12
    # and closer to the truth than the data are
    e_mag, e_phi = _errors(e.dynamic_stiffness(F_BAND), K)
    assert e_mag < 0.02 and e_phi < 1.0
    assert e.is_passive()


def test_passivity_is_enforced_when_the_free_fit_is_not_passive():
    # An almost elastic rubber (loss factor 0.003) with noise: an order-4 free fit dips below Im K = 0.
    rng = np.random.default_rng(3)
    s = 2j * np.pi * F_BAND
    K = 3e5 * (1 + 0.003j) + 50 * s
    Kn = K * (1 + 0.01 * rng.standard_normal(F_BAND.size)) * np.exp(0.004j * rng.standard_normal(F_BAND.size))
    free = fit_rational(F_BAND, Kn, order=4, passive=False)
    assert np.min(free.dynamic_stiffness(F_PASSIVE).imag) < 0  # the dense grid sees it too
    e = fit_rational(F_BAND, Kn, order=4)
    assert e.fit.enforced
    assert np.all(e.dynamic_stiffness(F_PASSIVE).imag >= 0)
    # the enforcement costs little: still within the noise
    assert e.fit.rms_error < 1.2 * e.fit.rms_error_before_enforcement
    assert "passivity enforced" in e.fit.summary()


def test_analytic_crossover_equals_the_closed_form():
    # K = k + c s + r / (s + a) with r > 0: Im K = w (c - r / (w^2 + a^2)), zero at w* = sqrt(r/c - a^2).
    k, c, r, a = 1e5, 100.0, 4e7, 300.0
    chk = check_passivity([-a], [r], k, c)
    w_star = np.sqrt(r / c - a**2)
    np.testing.assert_allclose(chk.crossover_hz, [w_star / (2 * np.pi)], rtol=1e-8)
    assert not chk.passive
    (lo, hi), = chk.violation_bands_hz
    assert lo == 0 and np.isclose(hi, w_star / (2 * np.pi))
    # a standard linear solid (negative residue) is passive
    assert check_passivity([-a], [-r], k + r / a, 0.0).passive


def test_a_non_passive_element_is_reported_by_both_tests():
    e = RationalElement(k_inf=2e5, c=0.0, poles=[-100.0], residues=[5e6])  # stiffness softening with frequency
    chk = e.passivity()
    assert not chk.passive and chk.grid_min_loss_angle_deg < 0 and chk.violation_bands_hz


def test_report_is_json_safe_and_readable(frac_fit):
    d = frac_fit.fit.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["order"] == frac_fit.order and len(d["magnitude_error"]) == F_BAND.size
    assert d["passivity"]["passive"] is True
    assert "order" in frac_fit.fit.summary() and "passive" in frac_fit.fit.summary()


def test_plot(frac_fit):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = frac_fit.fit.plot()
    assert len(fig.axes) == 3
    plt.close(fig)


@pytest.mark.parametrize("f, K, match", [
    (F_BAND[:3], fractional_hydraulic(F_BAND[:3]), r"3 frequencies are too few"),
    (F_BAND, np.where(F_BAND > 50, np.nan, 1.0) * fractional_hydraulic(F_BAND), r"must be finite"),
    (F_BAND, np.where(F_BAND > 50, 0.0, 1.0) * fractional_hydraulic(F_BAND), r"\|K\| is > 0"),
    (np.r_[F_BAND[:5], F_BAND[4]], fractional_hydraulic(np.r_[F_BAND[:5], F_BAND[4]]), r"repeats"),
    (F_BAND, np.conj(fractional_hydraulic(F_BAND)), r"cannot be fitted passively: loss angle -"),
    (-F_BAND, fractional_hydraulic(F_BAND), r"f_hz"),
    (F_BAND, fractional_hydraulic(F_BAND)[:10], r"one complex stiffness per frequency"),
], ids=["too-few", "nan", "zero", "repeated", "active-data", "negative-f", "shape"])
def test_bad_data_raises_clear_errors(f, K, match):
    with pytest.raises(ParameterError, match=match):
        fit_rational(f, K)


def test_order_beyond_the_data_is_refused():
    with pytest.raises(ParameterError, match=r"'order' = 10.*at most order 6"):
        fit_rational(F_BAND[:8], fractional_hydraulic(F_BAND[:8]), order=10)


def test_element_checks_its_parameters():
    with pytest.raises(ParameterError, match="open left half plane"):
        RationalElement(k_inf=1e5, c=0.0, poles=[100.0], residues=[-1e6])
    with pytest.raises(ParameterError, match="conjugate pairs"):
        RationalElement(k_inf=1e5, c=0.0, poles=[-1 + 10j], residues=[1e3])
