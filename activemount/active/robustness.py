"""Robust performance of a feedback design: a stated uncertainty set, sampled and, where one exists, guaranteed.

The controller is fixed; the car is not.  :class:`UncertaintySet` states what
varies between the design model and the vehicle (``docs/theory.md#robust-performance``):

* the actuator's gain and phase (a complex factor ``g e^{j phi}`` on every
  control input, the same for all actuators: one amplifier, one supply);
* the rubber rates with temperature (one factor on every mount's rubber
  stiffness and damping together);
* the inertia-track (fluid) resistance (one factor on every hydraulic mount's
  ``R_i`` and, with a free decoupler, ``R_d``);
* extra delay, ``0..n`` samples at a sample rate, ``e^{-j w n dt}`` at the
  actuator input.

:func:`robust_performance` evaluates a design over it.  Each sample rebuilds
the perturbed :class:`~activemount.system.MountingSystem` (every element
through :func:`~activemount.system.parametric.vary_mount`, so the element's own
checks apply) and its plant, closes the loop with the fixed controller by
signal names on frequency responses, with the actuator factor on the control
input, and judges it by the figures of :func:`~activemount.synthesis.evaluation.evaluate_design`:
the band reduction of the objective (passive of the *same* perturbed system over
controlled), the worst amplification over the wide band and the peak stroke
against the limit.  Stability: the loop with the mount perturbation and the
actuator gain is a state space, whose closed-loop poles decide; the phase and
the delay are frequency-wise factors (as in the disk margin), handled by
continuity from that loop: rotating the factor from ``g`` to
``g e^{j(phi - w n dt)}`` can destabilise the loop only by passing a
characteristic root across the imaginary axis, i.e. only where an eigenvalue
of ``g L(jw)`` has magnitude one and the rotation reaches it.  A sample whose
rotation reaches such a point is counted unstable (conservative: a second
crossing that restores stability is not credited).

The sampled part runs in chunks like the package's robustness sweep
(:func:`activemount.sweep.distributed.run_chunks`; chunk ``i`` draws from
``numpy.random.SeedSequence(seed, spawn_key=(i,))``), so the numbers do not
depend on the backend.  Statistics: distribution-free order-statistic
intervals for the percentiles and Clopper-Pearson intervals for the
probabilities (:func:`quantile_interval`, :func:`clopper_pearson`).

The guaranteed part (:func:`disk_check`) uses the disk margin ``alpha`` with
skew ``sigma`` of the nominal loop broken at the actuator (Seiler, Packard and
Gahinet 2020): every simultaneous gain and phase variation inside the disk
keeps the loop stable; the check says whether the stated gain/phase box (and
with the delay, the box rotated by ``w n dt`` at each frequency) lies inside.
The mount-parameter part is covered by sampling only.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import control
import numpy as np
import scipy.optimize
import scipy.stats

from .._threads import one_blas_thread
from ..errors import ParameterError
from ..results import Result, json_safe
from ..synthesis._statespace import abcd, freqresp
from ..synthesis.evaluation import AMPLIFICATION_BAND_HZ, BAND_POINTS, TORQUE_NM, _wide_grid
from ..synthesis.implementation import delay_inputs, effective_delay_s
from ..synthesis.loop import close_loop
from ..system.geometry import AXIS_NAMES
from ..system.parametric import vary_mount
from ..validation import check

__all__ = [
    "UncertaintySet",
    "DEFAULT_UNCERTAINTY",
    "RUBBER_FIELDS",
    "FLUID_FIELDS",
    "DEFAULT_SAMPLES",
    "MAX_SAMPLES",
    "RobustPerformance",
    "robust_performance",
    "perturbed_system",
    "disk_check",
    "clopper_pearson",
    "quantile_interval",
]

#: Fields scaled by the rubber-rate factor, per element class: the elastomer's stiffness and damping.
RUBBER_FIELDS = {
    "VoigtElement": ("k", "c"),
    "HydraulicMount": ("k_r", "b_r"),
    "HydraulicActiveMount": ("k_r", "b_r"),
    "PiezoActiveMount": ("k_r", "b_r"),
}
#: Fields scaled by the fluid-resistance factor, per element class (``None`` values are left alone).
FLUID_FIELDS = {
    "HydraulicMount": ("R_i", "R_d"),
    "HydraulicActiveMount": ("R_i",),
}
#: Samples of :func:`robust_performance` by default (about 25 ms each for the shipped powertrain designs).
DEFAULT_SAMPLES = 200
#: Most samples of one call unless ``max_samples`` says more (each rebuilds and judges a plant).
MAX_SAMPLES = 100_000
#: Percentiles reported (percent).
PERCENTILES = (5.0, 50.0, 95.0)
#: Skews of the disks tried by :func:`disk_check` (the one covering most of the box is reported).
SKEWS = tuple(np.round(np.linspace(-0.8, 0.8, 9), 3))
#: Points per side of the gain/phase box grid of :func:`disk_check`.
BOX_POINTS = 41


def _range(name, value, where, lower, upper, unit):
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ParameterError(f"{where}: parameter '{name}' = {value!r} violates the rule: must be [low, high] "
                             f"({unit})") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lower <= lo <= hi <= upper):
        raise ParameterError(f"{where}: parameter '{name}' = [{lo:g}, {hi:g}] violates the rule: needs "
                             f"{lower:g} <= low <= high <= {upper:g} ({unit})")
    return (lo, hi)


@dataclass(frozen=True)
class UncertaintySet:
    """What varies between the design model and the car (``docs/theory.md#robust-performance``).

    Every range is ``(low, high)``; a factor of 1 (phase 0, delay 0) is the
    design model.  Samples draw the factors log-uniformly (a factor and its
    inverse are equally likely), the phase uniformly and the delay uniformly
    among ``0..delay_samples`` whole samples.
    """

    actuator_gain: tuple = (0.75, 1.33)
    """Actuator gain factor (dimensionless, > 0): amplifier, coil and supply spread."""
    actuator_phase_deg: tuple = (-20.0, 20.0)
    """Actuator phase error in degrees (within +-90)."""
    rubber_rate: tuple = (0.8, 1.5)
    """Factor on every mount's rubber stiffness and damping together (dimensionless, > 0); the default spans
    -20 to +80 degC (representative: natural-rubber mounts stiffen by roughly 1.5 at -20 degC and soften by
    about 0.8 at +80 degC against 23 degC)."""
    fluid_resistance: tuple = (0.7, 1.5)
    """Factor on every inertia track's (and free decoupler's) resistance (dimensionless, > 0): the glycol's
    viscosity with temperature and the track's production spread."""
    delay_samples: int = 1
    """Most extra delay in whole samples (>= 0): samples draw ``0..delay_samples``."""
    sample_rate_hz: float = 2000.0
    """Sample rate of the controller's implementation in Hz (> 0): one sample is ``1 / sample_rate_hz``."""

    def __post_init__(self):
        where = "UncertaintySet"
        object.__setattr__(self, "actuator_gain", _range("actuator_gain", self.actuator_gain, where, 1e-3, 1e3,
                                                         "a positive factor"))
        object.__setattr__(self, "actuator_phase_deg", _range("actuator_phase_deg", self.actuator_phase_deg, where,
                                                              -90.0, 90.0, "degrees"))
        object.__setattr__(self, "rubber_rate", _range("rubber_rate", self.rubber_rate, where, 0.05, 20.0,
                                                       "a positive factor"))
        object.__setattr__(self, "fluid_resistance", _range("fluid_resistance", self.fluid_resistance, where, 0.0,
                                                            100.0, "a factor >= 0"))
        d = self.delay_samples
        if isinstance(d, bool) or not isinstance(d, (int, np.integer)) or not 0 <= d <= 100:
            raise ParameterError(f"{where}: parameter 'delay_samples' = {d!r} violates the rule: a whole number of "
                                 "samples from 0 to 100")
        object.__setattr__(self, "delay_samples", int(d))
        object.__setattr__(self, "sample_rate_hz", check("sample_rate_hz", self.sample_rate_hz, shape=(),
                                                         positive=True, where=where))

    @property
    def sample_time_s(self):
        """One sample, s."""
        return 1.0 / self.sample_rate_hz

    def draw(self, rng, n):
        """``n`` samples: a dict of arrays ``actuator_gain``, ``actuator_phase_deg``, ``delay_samples``,
        ``rubber_rate``, ``fluid_resistance``.

        All five are always drawn, in this order, so that narrowing one range does not reshuffle the others.
        """
        def log_uniform(r):
            u = rng.random(n)
            if r[0] <= 0:  # a zero factor has no logarithm: uniform
                return r[0] + u * (r[1] - r[0])
            return np.exp(np.log(r[0]) + u * (np.log(r[1]) - np.log(r[0])))

        g = log_uniform(self.actuator_gain)
        ph = self.actuator_phase_deg[0] + rng.random(n) * (self.actuator_phase_deg[1] - self.actuator_phase_deg[0])
        de = rng.integers(0, self.delay_samples + 1, n)
        rr = log_uniform(self.rubber_rate)
        fr = log_uniform(self.fluid_resistance)
        return dict(actuator_gain=g, actuator_phase_deg=ph, delay_samples=de, rubber_rate=rr, fluid_resistance=fr)

    def to_dict(self):
        """JSON data: every range and the sample rate."""
        return json_safe(dataclasses.asdict(self))


#: The default set (``docs/theory.md#robust-performance``).
DEFAULT_UNCERTAINTY = UncertaintySet()

_PARAMS = ("actuator_gain", "actuator_phase_deg", "delay_samples", "rubber_rate", "fluid_resistance")


# ------------------------------------------------------------------ statistics
def clopper_pearson(k, n, confidence=0.95):
    """Exact (Clopper and Pearson 1934) interval of a probability from ``k`` events in ``n`` trials.

    Parameters
    ----------
    k, n : int
        Events and trials (``0 <= k <= n``, ``n >= 1``).
    confidence : float
        Two-sided confidence level (default 0.95).

    Returns
    -------
    (float, float)
        Lower and upper bound; at least ``confidence`` coverage for every true probability.
    """
    k = int(check("k", k, shape=(), integer=True, lower=0, where="clopper_pearson"))
    n = int(check("n", n, shape=(), integer=True, lower=1, where="clopper_pearson"))
    if k > n:
        raise ParameterError(f"clopper_pearson: parameter 'k' = {k} violates the rule: at most n = {n}")
    a = 1.0 - check("confidence", confidence, shape=(), lower=0.5, upper=0.999999, where="clopper_pearson")
    lo = 0.0 if k == 0 else float(scipy.stats.beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(scipy.stats.beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def quantile_interval(x, q, confidence=0.95):
    """A percentile and its distribution-free confidence interval from order statistics.

    The interval ``[x_(l), x_(u)]`` between two order statistics covers the
    true ``q``-quantile with probability ``F(u - 1) - F(l - 1)`` of the
    binomial ``B(n, q)`` (Hahn and Meeker 1991, section 5.2), whatever the
    distribution; ``l`` and ``u`` are the tightest ranks about ``n q`` with at
    least ``confidence``.  When even the extremes do not reach it (too few
    samples), the missing side is unbounded (``-inf`` or ``inf``).

    Parameters
    ----------
    x : array_like
        Samples (``-inf`` and ``inf`` allowed: e.g. an unstable sample's reduction).
    q : float
        Quantile in (0, 1).
    confidence : float
        Two-sided confidence level (default 0.95).

    Returns
    -------
    estimate, low, high : float
        The sample quantile (order statistic ``ceil(n q)``) and the interval.
    """
    x = np.sort(np.asarray(x, float).ravel())
    if x.size == 0 or np.any(np.isnan(x)):
        raise ParameterError("quantile_interval: parameter 'x' needs at least one sample and no NaN")
    q = check("q", q, shape=(), lower=1e-9, upper=1 - 1e-9, where="quantile_interval")
    a = 1.0 - check("confidence", confidence, shape=(), lower=0.5, upper=0.999999, where="quantile_interval")
    n = x.size
    est = x[min(max(int(np.ceil(n * q)) - 1, 0), n - 1)]
    # ranks l (1-based) with P(X_(l) <= Q) = 1 - F(l - 1) >= 1 - a/2, u with P(X_(u) >= Q) = F(u - 1) >= 1 - a/2
    ranks = np.arange(0, n + 1)
    cdf = scipy.stats.binom.cdf(ranks, n, q)  # cdf[j] = P(B <= j)
    ok_lo = np.nonzero(cdf <= a / 2)[0]  # l - 1 = j with P(B <= j) <= a/2
    ok_hi = np.nonzero(cdf >= 1 - a / 2)[0]  # u - 1 = j with P(B <= j) >= 1 - a/2
    lo = x[ok_lo[-1]] if ok_lo.size else -np.inf  # l = j + 1 -> index j
    hi = x[ok_hi[0]] if ok_hi.size and ok_hi[0] < n else np.inf
    return float(est), float(lo), float(hi)


# ------------------------------------------------------------------ the perturbed system
def perturbed_system(system, rubber_rate=1.0, fluid_resistance=1.0):
    """Copy of ``system`` with every rubber rate and every fluid resistance scaled.

    Every element is rebuilt through
    :func:`~activemount.system.parametric.vary_mount` (its own checks apply).

    Parameters
    ----------
    system : MountingSystem
        The nominal system (not modified).
    rubber_rate : float
        Factor on the fields of :data:`RUBBER_FIELDS` (> 0).
    fluid_resistance : float
        Factor on the fields of :data:`FLUID_FIELDS` (>= 0).

    Returns
    -------
    system : MountingSystem
        The perturbed copy.
    untouched : list of str
        ``"<mount>.<axis> (<element class>)"`` for the elements neither factor applies to.
    """
    rubber_rate = check("rubber_rate", rubber_rate, shape=(), positive=True, where="perturbed_system")
    fluid_resistance = check("fluid_resistance", fluid_resistance, shape=(), nonnegative=True,
                             where="perturbed_system")
    out, untouched = system, []
    for m in system.mounts:
        for a, el in enumerate(m.elements):
            kind = type(el).__name__
            fields = [(f, rubber_rate) for f in RUBBER_FIELDS.get(kind, ())] + \
                [(f, fluid_resistance) for f in FLUID_FIELDS.get(kind, ())]
            if not fields:
                untouched.append(f"{m.name}.{AXIS_NAMES[a]} ({kind})")
            for f, factor in fields:
                v = getattr(el, f)
                if v is not None and factor != 1.0:
                    out = vary_mount(out, m.name, f"{AXIS_NAMES[a]}.{f}", v * factor)
    return out, untouched


# ------------------------------------------------------------------ one design's loop, in frequency
class _Loop:
    """The pieces of one design's loop: signal indices, the fixed controller, the nominal state scaling."""

    def __init__(self, result, system, plant_options, torque_nm, band_hz, wide_hz):
        gp = result.generalized_plant
        if gp.plant is None:
            raise ParameterError("robust_performance: the design has no physical plant (a partitioned problem): "
                                 "nothing to perturb")
        self.result, self.system, self.plant_options = result, system, dict(plant_options or {})
        self.controller = result.controller
        self.u = list(gp.u)
        self.k_in = list(self.controller.input_labels)
        self.ins = list(gp.w_physical)
        self.outs = list(dict.fromkeys(gp.z_physical + gp.y_physical))
        self.objective = list(gp.z_physical)
        device = result.device
        self.static_torque_nm = getattr(device, "static_torque_nm", 0.0)
        self.monitors = list(device.monitor_outputs) if device is not None else []
        self.amp = np.array([float(torque_nm) if s == "T" else 1.0 for s in self.ins])
        self.torque_nm = float(torque_nm) if "T" in self.ins else None
        self.band_hz, self.wide_hz = tuple(band_hz), tuple(wide_hz)
        self.n_plant = gp.plant.nstates
        self.state_scale = np.asarray(gp.state_scale[: self.n_plant]) if self.n_plant else None
        self.Kabcd = abcd(self.controller)
        # the loop as built: the design's sensors in series with what the controller reads, and the delay of its
        # discrete implementation (the computation delay and half a sample for the hold, as the synthesis saw it)
        self.sensors = dict(getattr(gp, "sensors", None) or {})
        impl = getattr(result, "implementation_result", None)
        self.base_delay_s = 0.0 if impl is None else effective_delay_s(impl.sample_rate_hz, impl.delay_samples)
        self.controller_poles = np.linalg.eigvals(self.Kabcd[0]) if self.Kabcd[0].size else np.zeros(0, complex)

    def plant(self, system):
        P = system.plant(**self.plant_options)
        if self.base_delay_s > 0:
            P = delay_inputs(P, self.u, self.base_delay_s)
        labels_in, labels_out = list(P.input_labels), list(P.output_labels)
        A, B, C, D = abcd(P)
        d = self.state_scale if self.state_scale is not None and A.shape[0] == self.state_scale.size else None
        if d is not None:
            A, B, C = A * (1 / d)[:, None] * d[None, :], B / d[:, None], C * d[None, :]
        rows = self.outs + self.monitors
        sensors = [s for s in self.k_in if s in labels_out]
        io = [labels_out.index(s) for s in rows + sensors]
        iu = [labels_in.index(s) for s in self.ins + self.u]
        return P, d, (A, B[:, iu], C[io], D[np.ix_(io, iu)]), sensors

    def responses(self, parts, f_hz, factor):
        """Open- and closed-loop responses at ``f_hz`` with the actuator factor ``factor(f_hz)`` (complex)."""
        (A, B, C, D), sensors = parts
        w = 2 * np.pi * np.asarray(f_hz, float)
        H = freqresp(A, B, C, D, w)  # (f, rows + sensors, ins + u)
        nw, nu, nr = len(self.ins), len(self.u), len(self.outs) + len(self.monitors)
        K = freqresp(*self.Kabcd, w)  # (f, u, k_in)
        ny = len(self.k_in)
        Gyw = np.zeros((w.size, ny, nw), complex)
        Gyu = np.zeros((w.size, ny, nu), complex)
        for k, s in enumerate(self.k_in):
            if s in sensors:
                j = nr + sensors.index(s)
                Gyw[:, k], Gyu[:, k] = H[:, j, :nw], H[:, j, nw:]
            else:  # a measured reference: the exogenous input itself
                Gyw[:, k, self.ins.index(s)] = 1.0
            if s in self.sensors:  # what the controller reads: the signal through its sensor
                Hs = freqresp(*abcd(self.sensors[s]), w)[:, 0, 0]
                Gyw[:, k] *= Hs[:, None]
                Gyu[:, k] *= Hs[:, None]
        delta = np.asarray(factor, complex).reshape(-1, 1, 1) * np.ones((w.size, 1, 1))
        M = np.eye(ny)[None] - Gyu @ (delta * K)
        Y = np.linalg.solve(M, Gyw)  # y = (I - Gyu delta K)^-1 Gyw w
        Uc = K @ Y
        Zcl = H[:, :nr, :nw] + H[:, :nr, nw:] @ (delta * Uc)
        Zol = H[:, :nr, :nw]
        L = K @ Gyu  # (f, u, u): the loop at the actuator input, positive feedback
        s = self.amp[None, None, :]
        return Zol * s, Zcl * s, Uc * s, L

    def gain_loop_poles(self, P, d, gain):
        """Closed-loop poles (rad/s) of the perturbed plant with the actuator gain, and the plant's poles."""
        Ak, Bk, Ck, Dk = self.Kabcd
        K = control.ss(Ak, Bk, Ck * float(gain), Dk * float(gain), inputs=self.k_in, outputs=self.u)
        if self.sensors and d is not None:
            d = None  # the sensors' states come after the plant's: close the loop unscaled
        cl = close_loop(P, K, inputs=self.ins, outputs=self.outs, state_scale=d, sensors=self.sensors)
        Acl = abcd(cl)[0]
        Ap = abcd(P)[0]
        return (np.linalg.eigvals(Acl) if Acl.size else np.zeros(0, complex),
                np.linalg.eigvals(Ap) if Ap.size else np.zeros(0, complex), Ap, Acl)


def _factor(gain, phase_deg, delay_s):
    return lambda f: gain * np.exp(1j * (np.deg2rad(phase_deg) - 2 * np.pi * np.asarray(f, float) * delay_s))


def _loop_grid(poles_list, lo_hz=None, hi_hz=None, points=3000):
    """Log grid two decades beyond the poles, with every pole's damped frequency (Hz)."""
    lam = np.concatenate([p for p in poles_list if p.size] or [np.array([2 * np.pi])])
    mags = np.abs(lam[np.abs(lam) > 0]) if np.any(np.abs(lam) > 0) else np.array([2 * np.pi])
    lo = lo_hz if lo_hz is not None else mags.min() / 100 / (2 * np.pi)
    hi = hi_hz if hi_hz is not None else mags.max() * 100 / (2 * np.pi)
    f = np.concatenate([np.geomspace(lo, hi, points), np.abs(lam.imag) / (2 * np.pi)])
    return np.unique(f[(f >= lo) & (f <= hi)])


def _rotation_reaches(loop, parts, gain, phase_deg, delay_s, f_grid):
    """Whether rotating the actuator factor from ``gain`` to ``gain e^{j(phi - w tau)}`` reaches a characteristic
    root on the imaginary axis; returns ``(reached, crossing_hz)`` (the first frequency where it does).

    The crossings ``|g lambda_i(L(jw))| = 1`` are bracketed on ``f_grid`` and refined by a few secant steps
    on ``log |g lambda_i|`` against ``log f``.
    """
    if phase_deg == 0 and delay_s == 0:
        return False, None

    def gl(f):
        L = loop.responses(parts, np.atleast_1d(f), np.ones(np.size(f)))[3]
        return gain * np.linalg.eigvals(L)  # (f, u)

    lam = gl(f_grid)
    out = (False, None)
    for i in range(lam.shape[1]):
        m = np.log(np.abs(lam[:, i]) + 1e-300)
        idx = np.nonzero(np.sign(m[:-1]) != np.sign(m[1:]))[0]
        for k in idx:
            xa, xb, ma, mb = np.log(f_grid[k]), np.log(f_grid[k + 1]), m[k], m[k + 1]
            lc = lam[k, i]
            for _ in range(4):  # regula falsi on log|g lambda| against log f
                x = xa - ma * (xb - xa) / (mb - ma) if mb != ma else xa
                lc = gl(np.exp(x))[0, i]
                mx = np.log(abs(lc) + 1e-300)
                if abs(mx) < 1e-10:
                    break
                if np.sign(mx) == np.sign(ma):
                    xa, ma = x, mx
                else:
                    xb, mb = x, mx
            fc = float(np.exp(x))
            rho = np.mod(-np.angle(lc), 2 * np.pi)  # rotation that puts gL e^{j psi} on +1
            psi = np.deg2rad(phase_deg) - 2 * np.pi * fc * delay_s
            reached = (rho <= psi) if psi >= 0 else (rho > 0 and 2 * np.pi - rho <= -psi)
            if reached:
                return True, fc
        if delay_s > 0 and abs(lam[-1, i]) >= 1:  # the loop does not roll off within the grid: a delay reaches it
            out = (True, float(f_grid[-1]))
    return out


def _sample(loop, system, gain, phase_deg, delay_n, dt_s, f_band, wide, untouched_out=None):
    """One sample's figures (dict) and, when asked, the elements left alone."""
    from ..synthesis.evaluation import _db

    P, d, parts4, sensors = loop.plant(system)
    parts = (parts4, sensors)
    cl_poles, p_poles, Ap, Acl = loop.gain_loop_poles(P, d, gain)
    tol = 1e-12 * np.maximum(1.0, np.abs(cl_poles))
    stable_gain = bool(np.all(cl_poles.real < -tol))
    delay_s = delay_n * dt_s
    out = dict(stable=stable_gain, max_pole_real=float(np.max(cl_poles.real)) if cl_poles.size else -np.inf,
               crossing_hz=None)
    if stable_gain:
        grid = _loop_grid([p_poles, loop.controller_poles], points=800)
        reached, fc = _rotation_reaches(loop, parts, gain, phase_deg, delay_s, grid)
        out["stable"], out["crossing_hz"] = not reached, fc
    no = len(loop.outs)
    io = [loop.outs.index(o) for o in loop.objective]
    if not out["stable"]:
        out.update(reduction_db=-np.inf, amplification_db=np.inf, amplification_hz=None, peak_stroke_m=np.inf,
                   stroke_ok=False)
        return out
    factor = _factor(gain, phase_deg, delay_s)
    Zol, Zcl, _, _ = loop.responses(parts, f_band, factor(f_band))
    e_ol = np.sum(np.abs(Zol[:, io]) ** 2)
    e_cl = np.sum(np.abs(Zcl[:, io]) ** 2)
    out["reduction_db"] = float(_db(e_ol, e_cl))
    fw = _wide_grid(wide, [(Ap * 1.0 if d is None else Ap * (1 / d)[:, None] * d[None, :], None), (Acl, None)])

    def ratio(Zo, Zc):
        return _db(np.sum(np.abs(Zc[:, io]) ** 2, axis=(1, 2)), np.sum(np.abs(Zo[:, io]) ** 2, axis=(1, 2)))

    Zol_w, Zcl_w, Uc_w, _ = loop.responses(parts, fw, factor(fw))
    amp = ratio(Zol_w, Zcl_w)
    k = int(np.argmax(amp))
    best, best_f = float(amp[k]), float(fw[k])
    a, b = fw[max(k - 1, 0)], fw[min(k + 1, fw.size - 1)]
    if b > a:
        res = scipy.optimize.minimize_scalar(lambda x: -ratio(*loop.responses(parts, [x], factor([x]))[:2])[0],
                                             bounds=(a, b), method="bounded", options=dict(xatol=1e-9 * b))
        if -res.fun > best:
            best, best_f = float(-res.fun), float(res.x)
    out.update(amplification_db=best, amplification_hz=best_f)
    if loop.monitors and loop.result.device is not None:
        from .device import SystemDevice

        dev = SystemDevice(system, static_torque_nm=loop.static_torque_nm)
        responses = {n: Zcl_w[:, no + i, 0] for i, n in enumerate(loop.monitors)}
        chk = dev.check(fw, responses)
        out["peak_stroke_m"] = float(np.max(chk.stroke_m))
        out["stroke_ok"] = bool(np.all(chk.stroke_ok))
        out["violations"] = list(chk.violations)
    else:
        out["peak_stroke_m"] = float(np.max(np.abs(Uc_w)))
        out["stroke_ok"] = True
    return out


def _chunk(loop, uncertainty, seed, index, n, f_band, wide):
    """One task: draw ``n`` samples from ``SeedSequence(seed, spawn_key=(index,))`` and judge each."""
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
    params = uncertainty.draw(rng, n)
    rows = []
    for i in range(n):
        system, _ = perturbed_system(loop.system, params["rubber_rate"][i], params["fluid_resistance"][i])
        rows.append(_sample(loop, system, params["actuator_gain"][i], params["actuator_phase_deg"][i],
                            int(params["delay_samples"][i]), uncertainty.sample_time_s, f_band, wide))
    return params, rows


# ------------------------------------------------------------------ the guaranteed check
def _disk_delta(f, sigma):
    """``delta`` of the disk parametrisation ``f = (1 + (1 - sigma)/2 delta) / (1 - (1 + sigma)/2 delta)``."""
    a, b = (1 - sigma) / 2, (1 + sigma) / 2
    return (f - 1) / (a + b * f)


def disk_check(result, uncertainty, *, f_hz=None):
    """Whether the stated actuator gain/phase box lies inside the disk margin's guaranteed region.

    The disk margin ``alpha(w)`` with skew ``sigma`` of the loop broken at the
    actuator input (``L = -K G_yu`` in negative feedback) is
    ``1 / |S(jw) + (sigma - 1)/2|`` with ``S = (1 + L)^-1``, and ``alpha = min_w alpha(w)``
    (Seiler, Packard and Gahinet 2020).  Every factor
    ``f = (1 + (1 - sigma)/2 delta) / (1 - (1 + sigma)/2 delta)`` with ``|delta| < alpha``, at every
    frequency, keeps the loop stable.  The box ``g e^{j phi}`` is checked on a
    grid of :data:`BOX_POINTS` per side; with an extra delay the box is rotated
    by ``-w n dt`` at each frequency and checked against ``alpha(w)``.  Of the
    skews :data:`SKEWS` the one covering most of the box is reported.

    Parameters
    ----------
    result : DesignResult
        The design (its nominal plant).
    uncertainty : UncertaintySet
    f_hz : array_like, optional
        Frequencies (Hz) of the margins (default: two decades beyond the loop's poles).

    Returns
    -------
    dict
        ``alpha``, ``skew``, ``disk_gain_range`` (the disk's real-axis interval), ``disk_phase_deg`` (its largest
        phase at gain 1), ``box_inside`` (the gain/phase box inside the disk), ``box_fraction`` (share of the
        box's grid inside), ``with_delay_inside`` (also with every delay of the set),
        ``covers`` (what is guaranteed, in words).
    """
    if not isinstance(uncertainty, UncertaintySet):
        raise ParameterError(f"disk_check: parameter 'uncertainty' must be an UncertaintySet, got {uncertainty!r}")
    gp = result.generalized_plant
    loop = _Loop(result, result.device.system if result.device is not None else None, None, TORQUE_NM,
                 result.band_hz or (15.0, 50.0), AMPLIFICATION_BAND_HZ)
    if gp.plant is None:
        raise ParameterError("disk_check: the design has no physical plant")
    if len(loop.u) != 1:
        raise ParameterError(f"disk_check: the loop has {len(loop.u)} actuators; the check is for one actuator "
                             "input (a scalar disk margin)")
    P = gp.plant
    labels_in, labels_out = list(P.input_labels), list(P.output_labels)
    A, B, C, D = abcd(P)
    d = loop.state_scale
    if d is not None:
        A, B, C = A * (1 / d)[:, None] * d[None, :], B / d[:, None], C * d[None, :]
    rows = loop.outs + loop.monitors
    sensors = [s for s in loop.k_in if s in labels_out]
    io = [labels_out.index(s) for s in rows + sensors]
    iu = [labels_in.index(s) for s in loop.ins + loop.u]
    parts = ((A, B[:, iu], C[io], D[np.ix_(io, iu)]), sensors)
    if f_hz is None:
        f_hz = _loop_grid([np.linalg.eigvals(A) if A.size else np.zeros(0),
                           loop.controller_poles], points=2000)
    f_hz = check("f_hz", f_hz, shape=(None,), positive=True, where="disk_check")
    Lpos = loop.responses(parts, f_hz, np.ones(f_hz.size))[3][:, 0, 0]
    S = 1.0 / (1.0 - Lpos)  # negative-feedback loop -Lpos
    glog = np.linspace(np.log(uncertainty.actuator_gain[0]), np.log(uncertainty.actuator_gain[1]), BOX_POINTS)
    ph = np.deg2rad(np.linspace(*uncertainty.actuator_phase_deg, BOX_POINTS))
    F = np.exp(glog)[:, None] * np.exp(1j * ph)[None, :]
    # |delta(f)| is the modulus of a function holomorphic on the box (an annular sector of the f-plane): its
    # largest value is on the boundary (maximum modulus principle), so the rotated boxes need only their edges.
    edge = np.concatenate([F[0], F[-1], F[:, 0], F[:, -1]])
    tau = [n * uncertainty.sample_time_s for n in range(uncertainty.delay_samples + 1)]
    best = None
    for sigma in SKEWS:
        a_w = 1.0 / np.abs(S + (sigma - 1) / 2)
        alpha = float(np.min(a_w))
        inside = np.abs(_disk_delta(F, sigma)) < alpha
        frac = float(np.mean(inside))
        ok = True
        for t in tau[1:]:
            rot = np.exp(-2j * np.pi * f_hz * t)
            dd = np.abs(_disk_delta(edge[None] * rot[:, None], sigma))  # (f, edge)
            ok &= bool(np.all(dd < a_w[:, None]))
        cand = dict(alpha=alpha, skew=float(sigma), box_fraction=frac, box_inside=bool(np.all(inside)),
                    with_delay_inside=bool(ok and np.all(inside)))
        key = (cand["with_delay_inside"], cand["box_inside"], frac, -abs(sigma))
        if best is None or key > best[0]:
            best = (key, cand)
    out = best[1]
    a, s = out["alpha"], out["skew"]
    lo = max((1 - (1 - s) / 2 * a) / (1 + (1 + s) / 2 * a), 0.0)  # 0: the disk holds every gain reduction
    hi = (1 + (1 - s) / 2 * a) / (1 - (1 + s) / 2 * a) if (1 + s) / 2 * a < 1 else np.inf
    # largest phase at unit gain: the disk's boundary crossing |f| = 1
    th = np.linspace(0, np.pi, 2001)
    fb = (1 + (1 - s) / 2 * a * np.exp(1j * th)) / (1 - (1 + s) / 2 * a * np.exp(1j * th))
    k = int(np.argmin(np.abs(np.abs(fb) - 1)))
    out.update(disk_gain_range=[float(lo), float(hi)],
               disk_phase_deg=float(np.degrees(abs(np.angle(fb[k])))) if np.isfinite(hi) else 180.0,
               covers="the actuator gain and phase (and the delay with with_delay_inside) at the nominal mount "
                      "parameters; the mount parameters are covered by sampling only")
    return out


# ------------------------------------------------------------------ the result
@dataclass
class RobustPerformance(Result):
    """A design judged over an uncertainty set: per-sample figures, worst case, percentiles with intervals.

    An unstable sample has reduction ``-inf``, amplification and stroke ``inf``: it enters every percentile
    as the worst value, and :attr:`fraction_unstable` counts it.
    """

    name: str
    """Name of the design."""
    uncertainty: UncertaintySet
    """The set sampled."""
    n: int
    """Samples."""
    seed: int
    """Random-number seed of the samples."""
    parameters: dict
    """Per sample: ``actuator_gain``, ``actuator_phase_deg``, ``delay_samples``, ``rubber_rate``,
    ``fluid_resistance`` (arrays of ``n``)."""
    stable: np.ndarray
    """Per sample: the closed loop is stable."""
    reduction_db: np.ndarray
    """Per sample: band reduction of the objective, perturbed passive over perturbed controlled (dB)."""
    amplification_db: np.ndarray
    """Per sample: worst amplification over the wide band (dB; + = more force than passive)."""
    amplification_hz: np.ndarray
    """Per sample: where it is (Hz; NaN when unstable)."""
    peak_stroke_m: np.ndarray
    """Per sample: largest actuator stroke over the wide band at ``torque_nm`` (m)."""
    stroke_ok: np.ndarray
    """Per sample: every actuator limit holds."""
    nominal: dict
    """The nominal sample's figures (every factor 1, no delay): ``reduction_db``, ``amplification_db``,
    ``peak_stroke_m``."""
    band_hz: tuple
    """Band of the reduction (Hz)."""
    amplification_band_hz: tuple
    """Band of the worst amplification and the stroke (Hz)."""
    torque_nm: float
    """Torque amplitude of the stroke figures (N m)."""
    target_db: float
    """Reduction target whose miss probability is estimated (dB)."""
    guaranteed: dict = field(default_factory=dict)
    """:func:`disk_check` of the actuator gain/phase box (empty when not available, see :attr:`notes`)."""
    confidence: float = 0.95
    """Level of the intervals."""
    notes: list = field(default_factory=list)
    """What was not perturbed or judged, and why."""

    @property
    def n_unstable(self):
        """Unstable samples."""
        return int(np.sum(~self.stable))

    @property
    def fraction_unstable(self):
        """Share of unstable samples."""
        return self.n_unstable / self.n

    def probability_interval(self, k):
        """Clopper-Pearson interval of a probability estimated from ``k`` of the :attr:`n` samples."""
        return clopper_pearson(k, self.n, self.confidence)

    @property
    def n_missed(self):
        """Samples below :attr:`target_db` (unstable ones included)."""
        return int(np.sum(~(self.reduction_db >= self.target_db)))

    @property
    def worst_index(self):
        """Index of the worst sample: unstable first (largest pole real part), else the smallest reduction."""
        if self.n_unstable:
            return int(np.nonzero(~self.stable)[0][0])
        return int(np.argmin(self.reduction_db))

    def worst_parameters(self, index=None):
        """The parameters of one sample (default the worst), a dict."""
        i = self.worst_index if index is None else int(index)
        return {k: (int(v[i]) if k == "delay_samples" else float(v[i])) for k, v in self.parameters.items()}

    def percentiles(self):
        """Per figure and percentile (:data:`PERCENTILES`): ``(estimate, low, high)`` at :attr:`confidence`."""
        figs = dict(reduction_db=self.reduction_db, amplification_db=self.amplification_db,
                    peak_stroke_m=self.peak_stroke_m)
        return {k: {f"p{p:g}": quantile_interval(v, p / 100, self.confidence) for p in PERCENTILES}
                for k, v in figs.items()}

    def worst(self):
        """Worst case over the samples: the smallest reduction, the largest amplification and stroke, with the
        parameters of each."""
        def at(i):
            return self.worst_parameters(i)
        ir, ia, isk = int(np.argmin(self.reduction_db)), int(np.argmax(self.amplification_db)), \
            int(np.argmax(self.peak_stroke_m))
        return dict(reduction_db=float(self.reduction_db[ir]), reduction_parameters=at(ir),
                    amplification_db=float(self.amplification_db[ia]), amplification_parameters=at(ia),
                    peak_stroke_m=float(self.peak_stroke_m[isk]), peak_stroke_parameters=at(isk))

    def table(self):
        """The figures of the study's robustness table (dict)."""
        p = self.percentiles()
        w = self.worst()
        return dict(name=self.name, samples=self.n, seed=self.seed, target_db=self.target_db,
                    nominal_reduction_db=self.nominal["reduction_db"],
                    worst_reduction_db=w["reduction_db"], p5_reduction_db=p["reduction_db"]["p5"][0],
                    p5_reduction_interval_db=list(p["reduction_db"]["p5"][1:]),
                    median_reduction_db=p["reduction_db"]["p50"][0],
                    worst_amplification_db=w["amplification_db"], p95_amplification_db=p["amplification_db"]["p95"][0],
                    p95_amplification_interval_db=list(p["amplification_db"]["p95"][1:]),
                    worst_peak_stroke_m=w["peak_stroke_m"],
                    fraction_unstable=self.fraction_unstable,
                    fraction_unstable_interval=list(self.probability_interval(self.n_unstable)),
                    fraction_missed=self.n_missed / self.n,
                    fraction_missed_interval=list(self.probability_interval(self.n_missed)),
                    fraction_stroke_exceeded=float(np.mean(~self.stroke_ok)),
                    guaranteed=self.guaranteed.get("box_inside"),
                    guaranteed_with_delay=self.guaranteed.get("with_delay_inside"),
                    guaranteed_fraction=self.guaranteed.get("box_fraction"),
                    disk_margin=self.guaranteed.get("alpha"), disk_skew=self.guaranteed.get("skew"))

    def to_dict(self):
        """JSON data: the set, the table, percentiles with intervals, the worst case, every sample."""
        return json_safe(dict(
            name=self.name, uncertainty=self.uncertainty.to_dict(), n=self.n, seed=self.seed,
            band_hz=list(self.band_hz), amplification_band_hz=list(self.amplification_band_hz),
            torque_nm=self.torque_nm, confidence=self.confidence, table=self.table(),
            percentiles={k: {p: dict(estimate=v[0], low=v[1], high=v[2]) for p, v in d.items()}
                         for k, d in self.percentiles().items()},
            worst=self.worst(), worst_sample=self.worst_parameters(), nominal=self.nominal,
            guaranteed=self.guaranteed, notes=self.notes,
            samples=dict(self.parameters, stable=self.stable, reduction_db=self.reduction_db,
                         amplification_db=self.amplification_db, amplification_hz=self.amplification_hz,
                         peak_stroke_m=self.peak_stroke_m, stroke_ok=self.stroke_ok)))

    def _display_facts(self):
        t = self.table()
        return [(None, self.name or "design"), ("samples", str(self.n)),
                ("worst reduction", f"{t['worst_reduction_db']:.3g} dB"),
                ("worst amplification", f"{t['worst_amplification_db']:+.3g} dB"),
                ("unstable", f"{100 * self.fraction_unstable:.3g} %")]

    def summary(self):
        """The robust-performance figures in words, the worst case named."""
        u, t, c = self.uncertainty, self.table(), 100 * self.confidence
        lo, hi = self.band_hz

        def db(v):
            return "UNSTABLE" if not np.isfinite(v) else f"{v:+.2f} dB"

        fu = t["fraction_unstable_interval"]
        fm = t["fraction_missed_interval"]
        lines = [
            f"robust performance of {self.name or 'design'}: {self.n} samples (seed {self.seed}), "
            f"{c:g} % intervals",
            f"  set: actuator gain x{u.actuator_gain[0]:g}-{u.actuator_gain[1]:g}, phase "
            f"{u.actuator_phase_deg[0]:+g} to {u.actuator_phase_deg[1]:+g} deg, delay 0-{u.delay_samples} samples at "
            f"{u.sample_rate_hz:g} Hz, rubber rates x{u.rubber_rate[0]:g}-{u.rubber_rate[1]:g}, fluid resistance "
            f"x{u.fluid_resistance[0]:g}-{u.fluid_resistance[1]:g}",
            f"  reduction {lo:g}-{hi:g} Hz: nominal {self.nominal['reduction_db']:.2f} dB, worst "
            f"{db(t['worst_reduction_db'])}, 5 % {db(t['p5_reduction_db'])} "
            f"[{db(t['p5_reduction_interval_db'][0])}, {db(t['p5_reduction_interval_db'][1])}], median "
            f"{db(t['median_reduction_db'])}",
            f"  amplification: nominal {self.nominal['amplification_db']:+.2f} dB, worst "
            f"{db(t['worst_amplification_db'])}, 95 % {db(t['p95_amplification_db'])} "
            f"[{db(t['p95_amplification_interval_db'][0])}, {db(t['p95_amplification_interval_db'][1])}]",
            f"  unstable: {self.n_unstable} of {self.n} ({100 * self.fraction_unstable:.3g} %, "
            f"{100 * fu[0]:.3g}-{100 * fu[1]:.3g} %); below {self.target_db:g} dB (or unstable): {self.n_missed} "
            f"({100 * fm[0]:.3g}-{100 * fm[1]:.3g} %)",
        ]
        if np.isfinite(t["worst_peak_stroke_m"]):
            lines.append(f"  peak stroke at {self.torque_nm:g} N m: worst {1e3 * t['worst_peak_stroke_m']:.3g} mm; "
                         f"limit exceeded in {100 * t['fraction_stroke_exceeded']:.3g} % of the samples")
        wp = self.worst_parameters()
        lines.append(f"  worst sample: gain x{wp['actuator_gain']:.3g}, phase {wp['actuator_phase_deg']:+.3g} deg, "
                     f"delay {wp['delay_samples']}, rubber x{wp['rubber_rate']:.3g}, "
                     f"fluid x{wp['fluid_resistance']:.3g} -> {db(self.reduction_db[self.worst_index])}")
        g = self.guaranteed
        if g:
            lines.append(f"  guaranteed (disk margin {g['alpha']:.3g}, skew {g['skew']:+.2g}: gain "
                         f"x{g['disk_gain_range'][0]:.3g}-{g['disk_gain_range'][1]:.3g}, "
                         f"phase +-{g['disk_phase_deg']:.3g} deg): the gain/phase box is "
                         f"{'INSIDE' if g['box_inside'] else 'NOT inside'} "
                         f"({100 * g['box_fraction']:.3g} % of it), with the delay "
                         f"{'inside' if g['with_delay_inside'] else 'NOT inside'}; mount parameters: sampled only")
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)

    def plot(self, ax=None, **kwargs):
        """Reduction and amplification against the actuator gain, unstable samples marked; returns the Figure."""
        from ..plotting.robustness import plot_robust_performance

        return plot_robust_performance(self, ax=ax, **kwargs)


# ------------------------------------------------------------------ driver
@one_blas_thread
def robust_performance(result, uncertainty=DEFAULT_UNCERTAINTY, *, samples=DEFAULT_SAMPLES, seed=0, system=None,
                       plant_options=None, band_hz=None, amplification_band_hz=AMPLIFICATION_BAND_HZ,
                       torque_nm=TORQUE_NM, target_db=4.0, confidence=0.95, chunk_size=50, backend="inprocess",
                       scheduler=None, client=None, n_workers=None, progress=False, max_samples=MAX_SAMPLES,
                       timeout_s=None):
    """Judge a fixed controller over an uncertainty set (see the module docstring).

    Parameters
    ----------
    result : DesignResult
        The design; its device's system (``result.device.system``) is perturbed unless ``system`` is given.
    uncertainty : UncertaintySet
        What varies (default :data:`DEFAULT_UNCERTAINTY`).
    samples : int
        Monte Carlo samples (default :data:`DEFAULT_SAMPLES`; at most ``max_samples``).
    seed : int
        Random-number seed (chunk ``i`` draws from ``SeedSequence(seed, spawn_key=(i,))``).
    system : MountingSystem, optional
        The nominal system whose plant the design was made for.
    plant_options : dict, optional
        Keyword arguments of ``system.plant`` (a design file's ``[plant_options]``).
    band_hz : (float, float), optional
        Band of the reduction (default the design's band).
    amplification_band_hz : (float, float)
        Band of the worst amplification and the stroke (Hz).
    torque_nm : float
        Torque amplitude of the stroke (N m).
    target_db : float
        Reduction target whose miss probability is reported (dB).
    confidence : float
        Level of the intervals.
    chunk_size : int
        Samples per task.
    backend, scheduler, client, n_workers, progress
        Where the chunks run (:func:`activemount.sweep.distributed.run_chunks`).
    max_samples : int
        Largest ``samples`` accepted.
    timeout_s : float, optional
        Give up after this many seconds.

    Returns
    -------
    RobustPerformance
    """
    from ..sweep.distributed import run_chunks

    where = "robust_performance"
    if not isinstance(uncertainty, UncertaintySet):
        raise ParameterError(f"{where}: parameter 'uncertainty' must be an UncertaintySet, got {uncertainty!r}")
    max_samples = int(check("max_samples", max_samples, shape=(), integer=True, lower=1, where=where))
    samples = int(check("samples", samples, shape=(), integer=True, lower=1, upper=max_samples, where=where))
    seed = int(check("seed", seed, shape=(), integer=True, lower=0, where=where))
    chunk_size = int(check("chunk_size", chunk_size, shape=(), integer=True, lower=1, upper=10_000, where=where))
    target_db = check("target_db", target_db, shape=(), where=where)
    confidence = check("confidence", confidence, shape=(), lower=0.5, upper=0.999999, where=where)
    system = system if system is not None else getattr(result.device, "system", None)
    if system is None:
        raise ParameterError(f"{where}: the design has no system to perturb (result.device is None); give system=")
    band = tuple(check("band_hz", band_hz if band_hz is not None else (result.band_hz or (15.0, 50.0)), shape=(2,),
                       positive=True, increasing=True, where=where))
    wide = tuple(check("amplification_band_hz", amplification_band_hz, shape=(2,), positive=True, increasing=True,
                       where=where))
    torque_nm = check("torque_nm", torque_nm, shape=(), positive=True, where=where)
    loop = _Loop(result, system, plant_options, torque_nm, band, wide)
    notes = []
    if len(loop.u) != 1 and (uncertainty.actuator_phase_deg != (0.0, 0.0) or uncertainty.delay_samples):
        raise ParameterError(f"{where}: the design drives {len(loop.u)} actuators; the phase and delay samples are "
                             "for one actuator input: set actuator_phase_deg = [0, 0] and delay_samples = 0")
    f_band = np.linspace(band[0], band[1], BAND_POINTS)
    _, untouched = perturbed_system(system, 1.0, 1.0)
    if untouched:
        notes.append("not perturbed (no rubber rate or fluid resistance known for the element): "
                     + ", ".join(untouched))
    nominal = _sample(loop, system, 1.0, 0.0, 0, uncertainty.sample_time_s, f_band, wide)
    sizes = [min(chunk_size, samples - s) for s in range(0, samples, chunk_size)]
    args = [(loop, uncertainty, seed, i, m, f_band, wide) for i, m in enumerate(sizes)]
    parts = run_chunks(_chunk, args, backend=backend, scheduler=scheduler, client=client, n_workers=n_workers,
                       progress=progress, label="robust performance", timeout_s=timeout_s)
    params = {k: np.concatenate([p[0][k] for p in parts]) for k in _PARAMS}
    rows = [r for p in parts for r in p[1]]

    def col(key, default=np.nan):
        return np.array([np.nan if r.get(key, default) is None else r.get(key, default) for r in rows], float)

    guaranteed = {}
    if len(loop.u) == 1:
        guaranteed = disk_check(result, uncertainty)
    else:
        notes.append("no guaranteed check: the disk margin here is for one actuator input")
    notes.append("phase and delay: frequency-wise factors on the actuator input; stability by continuity from the "
                 "loop with the actuator gain (its poles), a sample whose rotation reaches a characteristic root on "
                 "the imaginary axis counted unstable")
    return RobustPerformance(
        name=result.name, uncertainty=uncertainty, n=samples, seed=seed, parameters=params,
        stable=np.array([r["stable"] for r in rows], bool), reduction_db=col("reduction_db"),
        amplification_db=col("amplification_db"), amplification_hz=col("amplification_hz"),
        peak_stroke_m=col("peak_stroke_m"), stroke_ok=np.array([r["stroke_ok"] for r in rows], bool),
        nominal={k: nominal[k] for k in ("reduction_db", "amplification_db", "amplification_hz", "peak_stroke_m")},
        band_hz=band, amplification_band_hz=wide, torque_nm=float(torque_nm), target_db=float(target_db),
        guaranteed=guaranteed, confidence=float(confidence), notes=notes)
