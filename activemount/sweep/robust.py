"""Robustness and design sweeps: Monte Carlo over tolerances, random layout variants.

:func:`monte_carlo` perturbs a nominal system's mount rates, positions and
angles within production tolerances (e.g. +/-15 % on rates) and returns the
distributions of natural frequencies, decoupling and any other
:class:`~activemount.sweep.Quantity`, and the probability of meeting each
requirement.  Its named modes are tracked by shape against the nominal's
(mass-weighted MAC, optimal one-to-one assignment; :mod:`activemount.sweep.tracking`),
so coupled modes do not trade labels between samples.  :func:`sweep_layouts`
samples layout variants uniformly within the bounds of
:class:`~activemount.sweep.Variable` objects (largest-KED labels per design).

Both run in chunks (see :mod:`activemount.sweep.distributed`): chunk ``i``
draws its designs from ``numpy.random.SeedSequence(seed, spawn_key=(i,))``,
so the numbers do not depend on the backend, the number of workers or the
order in which chunks finish.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..deprecation import warn_renamed
from ..errors import FreeBodyError, ParameterError
from ..results import Result, json_safe
from ..system.support import free_direction_count, require_supported
from ..validation import check, check_choice, check_plausible, check_size
from .batch import MODE_NAMES, BatchDesigns, assemble_batch, designs_from_system
from .distributed import run_chunks
from .optimize import Constraint, check_constraint_set
from .quantities import LayoutModel, Quantity, StaticLoad, evaluate_designs
from .tracking import MAC_THRESHOLD, ModeReference

__all__ = ["Tolerances", "SweepResult", "monte_carlo", "sweep_layouts", "default_quantities", "INVALID_REASONS",
           "MAX_SWEEP_SAMPLES", "MAX_KEPT_SAMPLES"]


def default_quantities():
    """Frequency and decoupling of every named mode, and the roll mode's TRA angle.

    Returns
    -------
    list of Quantity
        ``frequency`` (Hz) and ``decoupling`` (percent) of each mode of
        :data:`MODE_NAMES`, then ``tra_angle`` (deg).
    """
    qs = [Quantity("frequency", m) for m in MODE_NAMES]
    qs += [Quantity("decoupling", m) for m in MODE_NAMES]
    qs.append(Quantity("tra_angle"))
    return qs


@dataclass(frozen=True)
class Tolerances:
    """Production tolerances of a mount layout.

    With ``distribution="uniform"`` each value is the half-width of a uniform
    distribution about the nominal; with ``"normal"`` it is the standard deviation.
    Rate tolerances may be one number or an array (n_mounts, 3) per mount and axis.
    """

    stiffness: object = 0.0
    """Relative tolerance of the rates along p, q, r (0.15 for +/-15 %)."""
    damping: object = 0.0
    """Relative tolerance of the viscous rates."""
    position_m: object = 0.0
    """Tolerance of each position coordinate, m."""
    orientation_deg: object = 0.0
    """Tolerance of each Euler angle, degrees."""
    distribution: str = "uniform"
    """``"uniform"`` or ``"normal"``."""

    def __post_init__(self):
        for name in ("stiffness", "damping", "position_m", "orientation_deg"):
            v = check(name, getattr(self, name), nonnegative=True, where="Tolerances")
            if name in ("stiffness", "damping") and np.any(np.asarray(v) > 10):
                raise ParameterError(f"Tolerances: parameter '{name}' = {np.max(v):g} violates the rule: a relative "
                                     "tolerance is at most 10 (1000 %)")
            if name == "position_m":
                check_plausible(name, v, "displacement", where="Tolerances")
            if name == "orientation_deg":
                check_plausible(name, v, "angle", where="Tolerances")
            if name in ("stiffness", "damping") and np.any(np.asarray(v) >= 1) and self.distribution == "uniform":
                raise ParameterError(f"Tolerances: parameter '{name}' = {np.max(v):g} violates the rule: a relative "
                                     "uniform tolerance must be below 1 (rates stay positive)")
            object.__setattr__(self, name, v)
        check_choice("distribution", self.distribution, ("uniform", "normal"), where="Tolerances")

    def sample(self, nominal, rng, n):
        """``n`` perturbed copies of a one-design :class:`BatchDesigns`."""
        nm = nominal.n_mounts
        draw = (lambda size: rng.uniform(-1.0, 1.0, size)) if self.distribution == "uniform" else \
            (lambda size: rng.standard_normal(size))
        shape = (n, nm, 3)

        def tol(v):
            return np.broadcast_to(np.asarray(v, float), (nm, 3)) if np.ndim(v) else float(v)

        # Always draw all four so that changing one tolerance does not reshuffle the others.
        ek, ec, ep, eo = draw(shape), draw(shape), draw(shape), draw(shape)
        k = nominal.stiffness[0] * np.maximum(1.0 + tol(self.stiffness) * ek, 0.0)
        c = nominal.damping[0] * np.maximum(1.0 + tol(self.damping) * ec, 0.0)
        pos = nominal.positions[0] + tol(self.position_m) * ep
        ori = nominal.orientations_deg[0] + tol(self.orientation_deg) * eo
        return BatchDesigns(mass=nominal.mass, inertia=nominal.inertia, positions=pos, orientations_deg=ori,
                            stiffness=k, damping=c, cg=nominal.cg, crank_axis=nominal.crank_axis,
                            mount_names=nominal.mount_names)


class _ToleranceSampler:
    def __init__(self, nominal, tolerances):
        self.nominal, self.tolerances = nominal, tolerances

    def __call__(self, rng, n):
        return self.tolerances.sample(self.nominal, rng, n)


class _VariableSampler:
    def __init__(self, model):
        self.model = model

    def __call__(self, rng, n):
        lo, hi = self.model.lower, self.model.upper
        X = lo + rng.random((n, lo.size)) * (hi - lo)
        return self.model.designs(X), X


#: Why a design is left out of a sweep's statistics (keys of ``SweepResult.invalid_reasons``).
INVALID_REASONS = {
    "free": "free body or mechanism (singular static stiffness)",
    "nonfinite": "a quantity without a finite value (e.g. an overdamped mode)",
}


def _invalid(d, V, unmatched=None):
    """Per design: the key of :data:`INVALID_REASONS` that makes it invalid, or ``""``.

    ``unmatched`` (N, n_q) marks values that are NaN because their tracked mode has no
    match: they leave that quantity's statistics, not the design's.
    """
    M, K, _ = assemble_batch(d)
    free = free_direction_count(M, K) > 0
    ok = np.isfinite(V) if unmatched is None else np.isfinite(V) | unmatched
    nonfinite = ~np.all(ok, axis=1)
    return np.where(free, "free", np.where(nonfinite, "nonfinite", ""))


def _mode_name(q):
    """The named mode a quantity addresses (``tra_angle``: the roll mode), or ``None``."""
    return "roll" if q.name == "tra_angle" else q.mode


def _unmatched_values(reference, quantities, modes):
    """(N, n_q) bool: the value is NaN because its tracked mode has no match in that design."""
    matched = modes.tracking.matched
    unmatched = np.zeros((matched.shape[0], len(quantities)), bool)
    for j, q in enumerate(quantities):
        name = _mode_name(q)
        if name is not None:  # a design without six modes is invalid for its own reason
            unmatched[:, j] = modes.valid & ~matched[:, reference.index[name]]
    return unmatched


def _chunk(sampler, quantities, requirements, kind, static, seed, index, n, keep, reference=None):
    """One task: draw ``n`` designs, evaluate, reduce.  Module level so Dask can pickle it.

    A design that is a free body or a mechanism, or has a quantity without a
    finite value, is *invalid*: it is counted by reason, left out of every
    statistic (all its values become NaN) and fails every requirement.  With a
    ``reference`` (mode tracking), a quantity of a mode without a match is NaN
    in that design only: it leaves that quantity's statistics and fails the
    requirements on it; the unmatched modes are counted.
    """
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
    drawn = sampler(rng, n)
    d, X = drawn if isinstance(drawn, tuple) else (drawn, None)
    V, modes = evaluate_designs(d, quantities, kind=kind, static=static, reference=reference, return_modes=True)
    tracked = reference is not None and modes is not None
    why = _invalid(d, V, _unmatched_values(reference, quantities, modes) if tracked else None)
    V[why != ""] = np.nan
    keyidx = {q.key: j for j, q in enumerate(quantities)}
    ok = np.stack([c.satisfied(V[:, keyidx[c.quantity.key]]) for c in requirements], axis=1) if requirements \
        else np.zeros((n, 0), bool)
    finite = np.isfinite(V)
    Vz = np.where(finite, V, 0.0)
    nf = finite.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(nf > 0, Vz.sum(axis=0) / np.maximum(nf, 1), 0.0)
    # Sum of squared deviations about the chunk mean (combined across chunks by Chan's formula;
    # a raw sum of squares loses the variance to cancellation when the spread is small).
    m2 = np.sum(np.where(finite, (V - mean) ** 2, 0.0), axis=0)
    valid = why == ""
    out = dict(n=n, n_finite=nf, mean=mean, m2=m2,
               min=np.where(finite, V, np.inf).min(axis=0), max=np.where(finite, V, -np.inf).max(axis=0),
               passed=ok.sum(axis=0),
               passed_all=int(np.all(ok, axis=1).sum()) if requirements else int(valid.sum()),
               invalid={k: int(np.sum(why == k)) for k in INVALID_REASONS})
    if tracked:
        tr = modes.tracking
        names = sorted({_mode_name(q) for q in quantities} - {None}, key=MODE_NAMES.index)
        kept = valid[:, None] & tr.matched
        out["tracking"] = dict(
            unmatched=np.sum(valid[:, None] & ~tr.matched, axis=0),
            smallest_mac=np.where(valid[:, None], tr.pair_mac, np.inf).min(axis=0),
            relabelled={m: int(np.sum(kept[:, reference.index[m]] & (tr.mode_index(m) != modes.label_index(m))))
                        for m in names})
    if keep:
        out["samples"] = V
        out["x"] = X
    return out


def _designs(c):
    return f"{c} design" + ("" if c == 1 else "s")


@dataclass
class SweepResult(Result):
    """Distributions of quantities over a sweep (Monte Carlo or layout variants).

    Attributes
    ----------
    kind : {"monte_carlo", "layout"}
    quantities : list of Quantity
    requirements : list of Constraint
    n : int
        Designs evaluated (valid and invalid).
    nominal : ndarray (n_q,)
        Quantities of the nominal system.
    mean, std, min, max : ndarray (n_q,)
        Over the valid designs (``n_valid``).
    probability : ndarray (n_req,)
        Share of all ``n`` designs meeting each requirement (an invalid design meets none).
    probability_all : float
        Share meeting every requirement at once.
    n_invalid : int
        Designs left out of the statistics: free bodies or mechanisms, or
        with a quantity that has no finite value.
    invalid_reasons : dict
        Reason (text) -> number of designs, for the reasons that occurred.
    samples : ndarray (n, n_q) or None
        Per-design values when kept.
    x : ndarray (n, n_var) or None
        Variable values of a layout sweep, when kept.
    variable_names : list of str
        Names of the columns of ``x`` (layout sweeps).
    settings : dict
        How the sweep ran: random-number ``seed``, ``chunk_size``, ``modes``, ``n_chunks`` and
        ``track_modes`` (named modes tracked by shape, or each design's largest-KED labels).
    mode_tracking : dict
        With mode tracking (:mod:`activemount.sweep.tracking`; empty otherwise): ``method``,
        ``threshold`` (smallest MAC of a match), and per nominal mode (keyed by its label, e.g.
        ``"z (10.85 Hz)"``) the valid designs where it has no match (``unmatched``; its quantities
        are NaN there and its requirements fail) and the ``smallest_mac`` of its assigned pairs;
        ``relabelled``: per named mode, the designs whose largest-KED label would have named another
        mode than the tracked one (the label swaps tracking removes).
    """

    kind: str
    quantities: list
    requirements: list
    n: int
    nominal: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    min: np.ndarray
    max: np.ndarray
    probability: np.ndarray
    probability_all: float
    samples: np.ndarray | None = None
    x: np.ndarray | None = None
    variable_names: list = field(default_factory=list)
    settings: dict = field(default_factory=dict)
    n_invalid: int = 0
    invalid_reasons: dict = field(default_factory=dict)
    mode_tracking: dict = field(default_factory=dict)

    @property
    def n_valid(self):
        """Designs that enter the statistics."""
        return self.n - self.n_invalid

    @property
    def keys(self):
        return [q.key for q in self.quantities]

    @property
    def n_unmatched(self):
        """Unmatched (nominal mode, design) pairs of mode tracking (0 without tracking)."""
        return int(sum(self.mode_tracking.get("unmatched", {}).values()))

    def _tracking_lines(self):
        t = self.mode_tracking
        if not t:
            return []
        lines = [f"named modes tracked by shape: {t['method']}, a match at MAC >= {t['threshold']:g}"]
        swaps = {m: c for m, c in t["relabelled"].items() if c}
        if swaps:
            lines.append("  the largest-KED label would have named another mode for "
                         + ", ".join(f"{m} in {_designs(c)} ({100 * c / self.n:.2f} %)" for m, c in swaps.items()))
        lost = {m: c for m, c in t["unmatched"].items() if c}
        if lost:
            lines.append("  UNMATCHED (no sampled mode resembles the nominal one; its quantities are left out of "
                         "the statistics there and its requirements count as failed): "
                         + ", ".join(f"{m} in {_designs(c)}" for m, c in lost.items()))
        else:
            low = min(t["smallest_mac"].items(), key=lambda kv: kv[1], default=None)
            lines.append("  every mode matched in every valid design" +
                         (f" (smallest MAC {low[1]:.3f}, {low[0]})" if low and np.isfinite(low[1]) else ""))
        return lines

    def values(self, key):
        """Per-design values of one quantity (needs kept samples)."""
        if self.samples is None:
            raise ParameterError("SweepResult: samples were not kept (keep_samples=False)")
        return self.samples[:, self.keys.index(key)]

    def probability_interval(self, z=1.96):
        """Wilson score interval (default 95 %) of each requirement's probability, (n_req, 2)."""
        p = np.asarray(self.probability, float)
        n = self.n
        den = 1 + z * z / n
        centre = (p + z * z / (2 * n)) / den
        half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
        return np.stack([centre - half, centre + half], axis=-1)

    def table(self):
        """Deprecated name of :meth:`summary`."""
        warn_renamed("table()", "summary()", "SweepResult", "method", stacklevel=3)
        return self.summary()

    def summary(self):
        """Distribution of every quantity and the probability of each requirement (Wilson 95 % interval)."""
        lines = [f"{self.kind} sweep of {self.n} designs"]
        if self.n_invalid:
            why = ", ".join(f"{k} {why}" for why, k in self.invalid_reasons.items())
            lines[0] += (f"; {self.n_invalid} invalid ({why}): left out of the statistics below and counted as "
                         "failing every requirement")
        lines += self._tracking_lines()
        lines += [f"{'quantity':<28} {'nominal':>10} {'mean':>10} {'std':>10} {'min':>10} {'max':>10}"]
        for j, q in enumerate(self.quantities):
            lines.append(f"{q.key:<28} {self.nominal[j]:10.4g} {self.mean[j]:10.4g} {self.std[j]:10.4g} "
                         f"{self.min[j]:10.4g} {self.max[j]:10.4g}")
        if self.requirements:
            lines.append("")
            ci = self.probability_interval()
            for c, p, (a, b) in zip(self.requirements, self.probability, ci):
                lines.append(f"P({c.describe()}) = {100 * p:.2f} %  (95 % CI {100 * a:.2f} to {100 * b:.2f} %)")
            lines.append(f"P(all requirements) = {100 * self.probability_all:.2f} %")
        return "\n".join(lines)

    def to_dict(self, samples=False):
        """Distributions and probabilities (and the per-design values with ``samples=True``), as JSON data."""
        out = dict(kind=self.kind, n=int(self.n), quantities=self.keys,
                   nominal=dict(zip(self.keys, map(float, self.nominal))),
                   mean=dict(zip(self.keys, map(float, self.mean))), std=dict(zip(self.keys, map(float, self.std))),
                   min=dict(zip(self.keys, map(float, self.min))), max=dict(zip(self.keys, map(float, self.max))),
                   requirements=[dict(requirement=c.describe(), probability=float(p))
                                 for c, p in zip(self.requirements, self.probability)],
                   probability_all=float(self.probability_all), settings=self.settings,
                   n_valid=int(self.n_valid), n_invalid=int(self.n_invalid), invalid_reasons=self.invalid_reasons,
                   mode_tracking=self.mode_tracking)
        if samples and self.samples is not None:
            out["samples"] = self.samples
        return json_safe(out)

    def plot(self, keys=None, bins=40):
        """Histograms of the quantities with the requirement bands and the nominal value."""
        from ..plotting.sweep import plot_sweep_histograms

        return plot_sweep_histograms(self, keys=keys, bins=bins)


def _tracking_summary(parts, reference):
    """The ``mode_tracking`` of a result from the chunks' counts (empty without tracking)."""
    parts = [p["tracking"] for p in parts if "tracking" in p]
    if reference is None or not parts:
        return {}
    labels = [reference.label(j) for j in range(reference.shapes.shape[1])]
    unmatched = sum(p["unmatched"] for p in parts)
    low = np.min([p["smallest_mac"] for p in parts], axis=0)
    return dict(method=f"mass-weighted MAC against the nominal {reference.kind} modes, optimal one-to-one assignment",
                threshold=float(reference.threshold),
                unmatched={lab: int(c) for lab, c in zip(labels, unmatched)},
                smallest_mac={lab: float(v) if np.isfinite(v) else None for lab, v in zip(labels, low)},
                relabelled={m: sum(p["relabelled"][m] for p in parts) for m in parts[0]["relabelled"]})


def _reduce(kind, parts, quantities, requirements, nominal, keep, variable_names, settings, reference=None):
    n = sum(p["n"] for p in parts)
    nf = np.zeros_like(parts[0]["n_finite"])
    mean = np.zeros_like(parts[0]["mean"])
    m2 = np.zeros_like(parts[0]["m2"])
    for p in parts:  # Chan et al.'s pairwise update, in chunk order (backend independent)
        nb = p["n_finite"]
        tot = nf + nb
        with np.errstate(invalid="ignore", divide="ignore"):
            delta = p["mean"] - mean
            w = np.where(tot > 0, nb / np.maximum(tot, 1), 0.0)
            mean = mean + delta * w
            m2 = m2 + p["m2"] + delta * delta * nf * w
        nf = tot
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(nf > 0, mean, np.nan)
        var = np.where(nf > 1, m2 / np.maximum(nf - 1, 1), np.nan)
    invalid = {k: sum(p["invalid"][k] for p in parts) for k in INVALID_REASONS}
    n_invalid = sum(invalid.values())
    if n_invalid == n:
        why = ", ".join(f"{c} {INVALID_REASONS[k]}" for k, c in invalid.items() if c)
        raise FreeBodyError(f"{kind} sweep: none of the {n} designs is valid ({why}); no statistic can be given. "
                            "Narrow the tolerances or the variables' bounds")
    mn = np.min([p["min"] for p in parts], axis=0)
    mx = np.max([p["max"] for p in parts], axis=0)
    mn, mx = np.where(np.isfinite(mn), mn, np.nan), np.where(np.isfinite(mx), mx, np.nan)
    prob = (sum(p["passed"] for p in parts) / n) if requirements else np.zeros(0)
    pall = sum(p["passed_all"] for p in parts) / n
    samples = np.concatenate([p["samples"] for p in parts]) if keep else None
    X = np.concatenate([p["x"] for p in parts]) if keep and parts[0].get("x") is not None else None
    return SweepResult(kind=kind, quantities=list(quantities), requirements=list(requirements), n=n, nominal=nominal,
                       mean=mean, std=np.sqrt(var), min=mn, max=mx, probability=np.asarray(prob, float),
                       probability_all=float(pall), samples=samples, x=X, variable_names=variable_names,
                       settings=settings, n_invalid=int(n_invalid),
                       invalid_reasons={INVALID_REASONS[k]: c for k, c in invalid.items() if c},
                       mode_tracking=_tracking_summary(parts, reference))


#: Most designs of one sweep unless ``max_samples`` (``--max-samples``) says more: the sweep runs in chunks,
#: so memory stays bounded, but time grows with the count (some microseconds per design and core).
MAX_SWEEP_SAMPLES = 2_000_000
#: Most designs whose values are kept (for histograms): ``n x quantities`` floats in memory.
MAX_KEPT_SAMPLES = 1_000_000


def _run(kind, sampler, nominal_designs, n, quantities, requirements, kind_modes, static, seed, chunk_size,
         backend, scheduler, n_workers, progress, keep_samples, variable_names, client=None, processes=True,
         max_samples=MAX_SWEEP_SAMPLES, track_modes=False, mac_threshold=MAC_THRESHOLD):
    max_samples = check("max_samples", max_samples, shape=(), integer=True, lower=1)
    n = check("n", n, shape=(), integer=True, lower=1)
    check_size(f"a {kind} sweep of {n} designs", n, max_samples, unit="designs",
               limit_name="max_samples, --max-samples", hint="ask for fewer samples, or raise the limit with "
               "--max-samples N (max_samples=N) if the time is worth it: memory stays bounded by chunk_size")
    chunk_size = check("chunk_size", chunk_size, shape=(), integer=True, lower=1, upper=1_000_000)
    seed = check("seed", seed, integer=True, lower=0)
    quantities = list(quantities) if quantities is not None else default_quantities()
    requirements = list(requirements or [])
    for c in requirements:
        if not isinstance(c, Constraint):
            raise ParameterError(f"requirements: {c!r} is not a Constraint")
    check_constraint_set(requirements)
    keys = [q.key for q in quantities]
    for c in requirements:
        if c.quantity.key not in keys:
            quantities.append(c.quantity)
            keys.append(c.quantity.key)
    static = static if static is not None else StaticLoad()
    modal = any(_mode_name(q) is not None for q in quantities)
    reference = ModeReference.from_designs(nominal_designs, kind_modes, mac_threshold) if track_modes and modal \
        else None
    nominal = evaluate_designs(nominal_designs, quantities, kind=kind_modes, static=static, reference=reference)[0]
    keep = (n <= 200_000) if keep_samples is None else bool(keep_samples)
    if keep:
        check_size(f"keeping the values of {n} designs", n, MAX_KEPT_SAMPLES, unit="designs",
                   limit_name="MAX_KEPT_SAMPLES", hint="histograms (--png) and per-design values need them all in "
                   "memory: sweep fewer designs for the plot, or leave the plot out")
    sizes = [min(chunk_size, n - s) for s in range(0, n, chunk_size)]
    args = [(sampler, quantities, requirements, kind_modes, static, seed, i, m, keep, reference)
            for i, m in enumerate(sizes)]
    parts = run_chunks(_chunk, args, backend=backend, scheduler=scheduler, client=client, n_workers=n_workers,
                       progress=progress, label=kind, processes=processes)
    settings = dict(seed=int(seed), chunk_size=int(chunk_size), modes=kind_modes, n_chunks=len(sizes),
                    track_modes=reference is not None)
    return _reduce(kind, parts, quantities, requirements, nominal, keep, variable_names, settings, reference)


def monte_carlo(system, n, tolerances, requirements=(), quantities=None, *, kind="real", static=None, f_hz=None,
                seed=0, chunk_size=20_000, backend="inprocess", scheduler=None, client=None, n_workers=None,
                processes=True, progress=False, keep_samples=None, max_samples=MAX_SWEEP_SAMPLES, track_modes=True,
                mac_threshold=MAC_THRESHOLD):
    """Monte Carlo over production tolerances of a mounting system.

    Named modes (``frequency[z]``, ``decoupling[rz]``, ``roll``, ...) are
    tracked by shape (default): each sampled mode carries the label of the
    nominal mode it matches by the mass-weighted MAC with an optimal one-to-one
    assignment (:mod:`activemount.sweep.tracking`), so two strongly coupled
    modes do not trade labels between samples.  A nominal mode without a
    match (MAC below ``mac_threshold``) is counted in ``mode_tracking``; its
    quantities are NaN in that design and its requirements fail there.

    Parameters
    ----------
    system : MountingSystem
        Nominal layout (rigid base; elements at their rates at ``f_hz``).
    n : int
        Number of samples.
    tolerances : Tolerances
    requirements : sequence of Constraint
        Requirements whose probability is estimated.
    quantities : sequence of Quantity, optional
        Default: frequency and decoupling of every named mode and the TRA angle.
    kind : {"real", "complex"}
    static : StaticLoad, optional
    seed : int
    chunk_size : int
        Designs per task.
    backend : {"inprocess", "dask"}
    scheduler : str, optional
        Dask scheduler address (a local cluster of ``n_workers`` otherwise).
    progress : bool
        Progress bar on stderr.
    keep_samples : bool, optional
        Keep per-design values (default: when ``n <= 200000``; at most :data:`MAX_KEPT_SAMPLES`).
    max_samples : int
        Largest ``n`` accepted (default :data:`MAX_SWEEP_SAMPLES`); raise it for a longer run.
    track_modes : bool
        Track the named modes by shape against the nominal's (default); ``False``
        labels each design's modes by their own largest KED (TRA share for roll).
    mac_threshold : float
        Smallest mass-weighted MAC of a tracked pair (default 0.5, above which the
        match is the unique best of both modes).

    Returns
    -------
    SweepResult
    """
    if not isinstance(tolerances, Tolerances):
        raise ParameterError(f"monte_carlo: parameter 'tolerances' must be a Tolerances, got {tolerances!r}")
    require_supported(system, "monte_carlo")  # the nominal layout must hold the powertrain
    nominal = designs_from_system(system, 1, f_hz=f_hz)
    for name in ("stiffness", "damping", "position_m", "orientation_deg"):
        v = getattr(tolerances, name)
        if np.ndim(v) and np.shape(v) != (nominal.n_mounts, 3):
            raise ParameterError(f"Tolerances: parameter '{name}' has shape {np.shape(v)}; expected a number or "
                                 f"({nominal.n_mounts}, 3) for the {nominal.n_mounts} mounts")
    res = _run("monte_carlo", _ToleranceSampler(nominal, tolerances), nominal, n, quantities, requirements, kind,
               static, seed, chunk_size, backend, scheduler, n_workers, progress, keep_samples, [], client=client,
               processes=processes, max_samples=max_samples, track_modes=bool(track_modes), mac_threshold=mac_threshold)
    res.settings["tolerances"] = dict(stiffness=np.asarray(tolerances.stiffness).tolist(),
                                      damping=np.asarray(tolerances.damping).tolist(),
                                      position_m=np.asarray(tolerances.position_m).tolist(),
                                      orientation_deg=np.asarray(tolerances.orientation_deg).tolist(),
                                      distribution=tolerances.distribution)
    return res


def sweep_layouts(system, variables, n, requirements=(), quantities=None, *, kind="real", static=None, f_hz=None,
                  seed=0, chunk_size=20_000, backend="inprocess", scheduler=None, client=None, n_workers=None,
                  processes=True, progress=False, keep_samples=None, max_samples=MAX_SWEEP_SAMPLES):
    """Layout variants drawn uniformly within the variables' bounds; see :func:`monte_carlo`.

    Parameters
    ----------
    system : MountingSystem
        Nominal layout (rigid base; elements at their rates at ``f_hz``).
    variables : sequence of Variable
        What varies (rates, positions, angles) and its bounds, in the
        parameter's unit (N/m, N s/m, m, deg).
    n : int
        Number of layouts drawn.
    requirements : sequence of Constraint
        Requirements whose probability is estimated.
    quantities : sequence of Quantity, optional
        Default: frequency and decoupling of every named mode and the TRA angle.
    kind : {"real", "complex"}
        Undamped or damped modes.
    static : StaticLoad, optional
        Load case of static-deflection quantities.
    f_hz : float, optional
        Frequency (Hz) of the element rates; ``None`` for the static rates.
    seed : int
        Random-number seed; chunk ``i`` draws from ``SeedSequence(seed, spawn_key=(i,))``.
    chunk_size : int
        Designs per task.
    backend : {"inprocess", "dask"}
        Where the chunks run.
    scheduler : str, optional
        Dask scheduler address (a local cluster of ``n_workers`` otherwise).
    client : dask.distributed.Client, optional
        An existing client instead of ``scheduler``.
    n_workers : int, optional
        Workers of the local Dask cluster.
    processes : bool
        Local Dask workers as processes (True) or threads.
    progress : bool
        Progress bar on stderr.
    keep_samples : bool, optional
        Keep per-design values (default: when ``n <= 200000``).

    Returns
    -------
    SweepResult
        With ``x`` (variable values per design) when samples are kept.
    """
    require_supported(system, "layout sweep")  # the nominal layout must hold the powertrain
    model = LayoutModel(system, variables, kind=kind, static=static, f_hz=f_hz)
    if not model.n_var:
        raise ParameterError("sweep_layouts: at least one variable is required")
    nominal = model.designs(np.clip(model.initial(), model.lower, model.upper)[None])
    return _run("layout", _VariableSampler(model), nominal, n, quantities, requirements, kind, static, seed,
                chunk_size, backend, scheduler, n_workers, progress, keep_samples, model.variable_names,
                client=client, processes=processes, max_samples=max_samples)
