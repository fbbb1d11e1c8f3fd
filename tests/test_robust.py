"""Monte Carlo over tolerances: closed-form distributions, probabilities, reproducibility, errors."""

import numpy as np
import pytest
from scipy import stats

import activemount as am
from activemount.errors import ParameterError
from activemount.sweep import Constraint, Quantity, Tolerances, Variable, monte_carlo, sweep_layouts
from activemount.system import Mount, MountingSystem, Powertrain

from helpers import REPO

MASS, KR0 = 120.0, 240e3
EPS = np.finfo(float).eps


def bounce_system():
    """A layout whose bounce is exactly uncoupled whatever the toleranced rate.

    Mount "carrier" under the CG is the only vertical spring (f_z = sqrt(k_r / m) / 2 pi); four
    horizontal-only mounts above the CG hold x, y and the rotations, and carry no vertical rate, so
    nothing couples z to another DOF.
    """
    pt = Powertrain(mass=MASS, inertia=np.diag([5.0, 6.0, 7.0]))
    mounts = [Mount.voigt("carrier", [0.0, 0.0, -0.15], [40e3, 40e3, KR0], [50, 50, 300])]
    mounts += [Mount.voigt(f"h{i}", [sx * 0.3, sy * 0.2, 0.12], [60e3, 60e3, 0.0], [50, 50, 0])
               for i, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])]
    return MountingSystem(pt, mounts, name="bounce")


def only_carrier_r(tol):
    t = np.zeros((5, 3))
    t[0, 2] = tol
    return t


@pytest.mark.parametrize("distribution", ["uniform", "normal"])
def test_bounce_frequency_distribution_matches_closed_form(distribution):
    tol = 0.15 if distribution == "uniform" else 0.05  # the rate's manufacturing tolerance (an input)
    n = 20_000
    f_req = 7.2
    f_nom = np.sqrt(KR0 / MASS) / (2 * np.pi)
    req = [Constraint(Quantity("frequency", "z"), upper=f_req)]
    res = monte_carlo(bounce_system(), n, Tolerances(stiffness=only_carrier_r(tol), distribution=distribution), req,
                      seed=3, chunk_size=6000)
    # the uncoupled bounce's eigenvalue: n eps (f_max / f_z)^2 ~ 1e-14 relative; 1e-12 leaves 100x
    assert res.nominal[res.keys.index("frequency[z]")] == pytest.approx(f_nom, rel=1e-12)
    fz = res.values("frequency[z]")
    np.testing.assert_allclose(res.values("decoupling[z]"), 100.0, atol=1e-9)  # always uncoupled
    # f_z <= f_req  <=>  u <= ((2 pi f_req)^2 m / k_r0 - 1) / tol  for k_r = k_r0 (1 + tol u)
    u_req = ((2 * np.pi * f_req) ** 2 * MASS / KR0 - 1) / tol
    dist = stats.uniform(-1, 2) if distribution == "uniform" else stats.norm()
    p = dist.cdf(u_req)
    sigma = np.sqrt(p * (1 - p) / n)
    assert abs(res.probability[0] - p) < 4 * sigma
    lo, hi = res.probability_interval()[0]
    assert lo < res.probability[0] < hi
    # the whole distribution: Kolmogorov-Smirnov against the transformed law of u
    ks = stats.kstest(((2 * np.pi * fz) ** 2 * MASS / KR0 - 1) / tol, dist.cdf)
    assert ks.pvalue > 1e-3
    # an exact bound: the frequency never leaves sqrt(1 +- tol) f_nom for uniform tolerances
    if distribution == "uniform":
        assert fz.min() >= np.sqrt(1 - tol) * f_nom * (1 - 1e-12)
        assert fz.max() <= np.sqrt(1 + tol) * f_nom * (1 + 1e-12)


def test_zero_tolerance_reproduces_the_nominal_single_design():
    s = am.load_system(REPO / "systems" / "pendulum_3mount.toml")
    res = monte_carlo(s, 50, Tolerances(), chunk_size=20)
    r = s.modes("real")
    # The same design in batches of 20 and alone: only the summation order differs (batched BLAS); the mode
    # shapes' round-off is eps / (relative gap of omega^2: 0.006 here, 4e-14), 100 times it.
    w2 = np.sort(r.natural_frequency_hz) ** 2
    shape_rtol = 100 * EPS / np.min(np.diff(w2) / w2[-1])
    np.testing.assert_allclose(res.samples, np.broadcast_to(res.nominal, res.samples.shape), rtol=shape_rtol)
    # the spread of values equal to that: at most that of the largest
    np.testing.assert_allclose(res.std, 0.0, atol=shape_rtol * np.nanmax(np.abs(res.nominal)))
    # the batched engine's roll decoupling against the single design's TRA energy: the shapes' round-off again
    np.testing.assert_allclose(res.nominal[res.keys.index("decoupling[roll]")], r.tra_ked[r.roll_mode],
                               rtol=shape_rtol)


def test_reproducible_and_summary_without_samples_agrees():
    s = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    tol = Tolerances(stiffness=0.15, position_m=0.003, orientation_deg=1.0)
    req = [Constraint(Quantity("decoupling", "rx"), lower=85.0), Constraint(Quantity("frequency", "z"), upper=11.5)]
    a = monte_carlo(s, 3000, tol, req, seed=5, chunk_size=700)
    b = monte_carlo(s, 3000, tol, req, seed=5, chunk_size=700, keep_samples=False)
    assert b.samples is None
    np.testing.assert_array_equal(a.probability, b.probability)
    np.testing.assert_array_equal(a.mean, b.mean)
    # the reduction matches numpy on the kept samples (NaN: a tracked mode without a match in that design,
    # left out of that quantity's statistics only).  Sums of 3000 values in another order: ~1e2 eps (1e-12 is
    # 4.5e3 eps); the spread, combined over chunks (Chan's update), loses a further factor mean / std to
    # cancellation: 100 eps times that.
    np.testing.assert_allclose(a.mean, np.nanmean(a.samples, axis=0), rtol=1e-12)
    std_rtol = 100 * EPS * np.nanmax(np.abs(a.mean) / a.std)
    np.testing.assert_allclose(a.std, np.nanstd(a.samples, axis=0, ddof=1), rtol=std_rtol)
    assert np.sum(np.isnan(a.samples)) == sum(np.sum(np.isnan(a.values(f"{q}[{m}]")))
                                              for q in ("frequency", "decoupling") for m in ("x", "y"))
    ok = (a.values("decoupling[rx]") >= 85.0) & (a.values("frequency[z]") <= 11.5)
    assert a.probability_all == pytest.approx(ok.mean(), abs=0)  # exact: the same count of the same booleans
    c = monte_carlo(s, 3000, tol, req, seed=6, chunk_size=700)
    assert not np.array_equal(a.samples, c.samples)


def test_layout_sweep_stays_within_bounds():
    s = am.load_system(REPO / "systems" / "pendulum_3mount.toml")
    v = [Variable("right", "stiffness.r", 100e3, 500e3), Variable("torque_rod", "position.z", -0.3, -0.1)]
    res = sweep_layouts(s, v, 500, chunk_size=200, seed=2)
    assert res.x.shape == (500, 2)
    assert np.all((res.x >= [100e3, -0.3]) & (res.x <= [500e3, -0.1]))
    # stiffer right mount, higher bounce frequency on average (a monotone trend through the sample)
    rho = stats.spearmanr(res.x[:, 0], res.values("frequency[z]")).statistic
    assert rho > 0.5


@pytest.mark.parametrize("kw, match", [
    (dict(stiffness=1.2), "relative uniform tolerance must be below 1"),
    (dict(position_m=-0.001), "position_m.*non-negative"),
    (dict(distribution="beta"), "distribution"),
], ids=["rate-too-wide", "negative", "distribution"])
def test_bad_tolerances(kw, match):
    with pytest.raises(ParameterError, match=match):
        Tolerances(**kw)


def test_tolerance_shape_must_match_mounts():
    with pytest.raises(ParameterError, match=r"expected a number or \(3, 3\)"):
        monte_carlo(am.load_system(REPO / "systems" / "pendulum_3mount.toml"), 10, Tolerances(stiffness=np.zeros((4,
                                                                                                                  3))))
