"""Stability margins of the loop at the plant input, margin requirements and their verdict.

The loop is broken at the plant input (the actuator command), where a gain or phase error of the
actuator acts.  With the package's positive-feedback convention ``u = K y`` and the plant from the
command to the measurements ``G`` (sensor dynamics included), the loop transfer function is
``L = -K G`` and the input sensitivity ``S = (I + L)^-1 = (I - K G)^-1`` (``docs/theory.md#margins``):

* modulus margin ``1 / max_w |S(jw)|``: the smallest distance of the Nyquist curve from ``-1``
  (Skogestad and Postlethwaite 2005, sec. 2.4); for a loop with several actuators, the loop-at-a-time
  minimum ``min_i 1 / ||S_ii||_inf`` (``S_ii`` is the sensitivity of loop ``i`` broken with the others
  closed);
* balanced disk margin ``alpha = 1 / max_w |S - 1/2|`` (skew 0), with its gain and phase ranges
  ``20 log10((2 + alpha) / (2 - alpha))`` dB and ``2 atan(alpha / 2)`` (Seiler, Packard and Gahinet 2020),
  loop at a time as above;
* the classical gain and phase margins of each loop (``control.stability_margins`` on its frequency
  data).

Every peak is found on a log grid that holds the loop's pole frequencies and refined by a bounded
scalar search (:func:`~activemount.synthesis.result.grid_hinf_norm` on the state space of ``S_ii``).

A design can require margins (:class:`MarginRequirements`, the ``[requirements]`` table of a design
file); :func:`judge_margins` gives the verdict of each (:class:`MarginVerdict`) and
:func:`require_margins` raises :class:`~activemount.errors.RequirementError` naming the one that failed,
the value reached, the value required and the shortfall.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import control
import numpy as np

from ..errors import ParameterError, RequirementError
from ..validation import check
from ._statespace import abcd, grid_hinf_norm, is_stable
from .plant import _ss

__all__ = ["loop_margins_on_grid",
    "MarginRequirements",
    "MarginVerdict",
    "input_loop",
    "loop_margins",
    "judge_margins",
    "require_margins",
    "verdict_text",
    "MARGIN_NAMES",
]

#: Requirement field -> (margin key, words, unit) of the margins dict.
MARGIN_NAMES = {
    "modulus_margin_min": ("modulus_margin", "modulus margin", ""),
    "disk_margin_min": ("disk_margin", "disk margin", ""),
    "gain_margin_db_min": ("gain_margin_db", "gain margin", " dB"),
    "phase_margin_deg_min": ("phase_margin_deg", "phase margin", " deg"),
}
#: Margin key -> key of the frequency (Hz) where it is reached.
_WHERE_HZ = {"modulus_margin": "modulus_margin_hz", "disk_margin": "disk_margin_hz",
             "gain_margin_db": "phase_crossover_hz", "phase_margin_deg": "gain_crossover_hz"}


@dataclass(frozen=True)
class MarginRequirements:
    """Margins a feedback design must have at the plant input (each optional: ``None`` requires nothing)."""

    modulus_margin_min: float | None = None
    """Smallest modulus margin ``1 / max |S|`` (dimensionless, 0 < value <= 1)."""
    disk_margin_min: float | None = None
    """Smallest balanced disk margin ``alpha`` (dimensionless, 0 < value < 2)."""
    gain_margin_db_min: float | None = None
    """Smallest classical gain margin (dB, > 0)."""
    phase_margin_deg_min: float | None = None
    """Smallest classical phase margin (degrees, 0 < value < 180)."""

    def __post_init__(self):
        where = type(self).__name__
        rules = dict(modulus_margin_min=(0.0, 1.0, "0 < value <= 1 (|S| >= 1 somewhere in every loop)"),
                     disk_margin_min=(0.0, 2.0, "0 < value < 2"),
                     gain_margin_db_min=(0.0, np.inf, "value > 0 dB"),
                     phase_margin_deg_min=(0.0, 180.0, "0 < value < 180 degrees"))
        for name, (lo, hi, rule) in rules.items():
            v = getattr(self, name)
            if v is None:
                continue
            v = check(name, v, shape=(), where=where)
            ok = lo < v <= hi if name == "modulus_margin_min" else lo < v < hi
            if not ok:
                raise ParameterError(f"{where}: parameter '{name}' = {v!r} violates the rule: {rule}")
            object.__setattr__(self, name, float(v))

    @property
    def required(self):
        """``{field: value}`` of the requirements that are set."""
        return {k: getattr(self, k) for k in MARGIN_NAMES if getattr(self, k) is not None}

    def __bool__(self):
        return bool(self.required)


@dataclass(frozen=True)
class MarginVerdict:
    """One margin requirement judged on a design."""

    requirement: str
    """The requirement's field name (``"modulus_margin_min"``, ...)."""
    value: float
    """The margin reached (its unit: dimensionless, dB or degrees; ``nan`` when it could not be computed)."""
    required: float
    """The smallest value required (same unit)."""
    met: bool
    """True when ``value >= required``."""
    shortfall: float
    """``required - value`` when not met (same unit), else 0."""
    f_hz: float | None = None
    """Frequency (Hz) where the margin is reached, when known."""

    def text(self):
        """The verdict in words, e.g. ``"modulus margin 0.52 at 31 Hz (required >= 0.5): met"``.

        Returns
        -------
        str
        """
        _, words, unit = MARGIN_NAMES[self.requirement]
        at = f" at {self.f_hz:.3g} Hz" if self.f_hz is not None and np.isfinite(self.f_hz) else ""
        val = "not computable" if not np.isfinite(self.value) else f"{self.value:.3g}{unit}"
        tail = "met" if self.met else f"NOT MET, short by {self.shortfall:.3g}{unit}"
        return f"{words} {val}{at} (required >= {self.required:g}{unit}): {tail}"

    def to_dict(self):
        """JSON data of the verdict.

        Returns
        -------
        dict
        """
        return dict(requirement=self.requirement, value=float(self.value), required=float(self.required),
                    met=bool(self.met), shortfall=float(self.shortfall), f_hz=self.f_hz, text=self.text())


def input_loop(gp, K):
    """The loop ``L = -K G`` broken at the plant input, in physical units of ``u``.

    Formed from the scaled blocks of the generalized plant (the physical realization may be
    ill-conditioned) and brought to physical input units, ``L = S_u L_s S_u^-1``.

    Parameters
    ----------
    gp : GeneralizedPlant
        The design's generalized plant (``G`` = its block ``u -> y``, sensors included).
    K : control.StateSpace
        The controller in physical units, ``u = K y``.

    Returns
    -------
    control.StateSpace
        ``L``, inputs and outputs named after ``gp.u``.
    """
    b = gp.blocks(scaled=True)
    Gs = _ss(b["A"], b["B2"], b["C2"], b["D22"], gp.u, gp.y)
    A, B, C, D = abcd(-(gp.scale_controller(K) * Gs))
    Su, Sui = np.diag(gp.u_scale), np.diag(1.0 / gp.u_scale)
    return _ss(A, B @ Sui, Su @ C, Su @ D @ Sui, gp.u, gp.u)


def _sensitivity(L):
    """``S = (I + L)^-1`` as a state space (exact: ``A - B (I + D)^-1 C``)."""
    A, B, C, D = abcd(L)
    m = D.shape[0]
    E = np.eye(m) + D
    if np.linalg.cond(E) > 1e12:
        raise ParameterError("loop_margins: I + L(inf) is singular: the loop is ill-posed")
    Ei = np.linalg.inv(E)
    return _ss(A - B @ Ei @ C, B @ Ei, -Ei @ C, Ei, list(L.input_labels), list(L.output_labels))


def _grid(A, points=2000):
    lam = np.linalg.eigvals(A) if A.size else np.array([1.0])
    mags = np.abs(lam[np.abs(lam) > 0]) if np.any(np.abs(lam) > 0) else np.array([1.0])
    w = np.geomspace(mags.min() / 100, mags.max() * 100, points)
    return np.unique(np.concatenate([w, np.abs(lam.imag[np.abs(lam.imag) > 0])]))


def loop_margins(L, *, points=2000):
    """Modulus, disk and classical margins of a loop ``L`` broken at the plant input.

    Parameters
    ----------
    L : control.StateSpace
        The loop transfer function (square: one input and output per actuator), e.g.
        :func:`input_loop`, or that loop in series with a delay (``control.pade``).
    points : int
        Points of the log grid before refinement.

    Returns
    -------
    dict
        ``modulus_margin`` (``1 / max |S|``, loop-at-a-time minimum), ``modulus_margin_hz`` (where
        ``max |S|`` is), ``disk_margin``, ``disk_margin_hz``, ``disk_gain_margin_db``,
        ``disk_phase_margin_deg`` (balanced disk, loop at a time), ``gain_margin_db``,
        ``phase_margin_deg``, ``phase_crossover_hz``, ``gain_crossover_hz``, ``stability_margin``
        (classical, the smallest over the loops); ``loops`` the number of loops and ``margins_note`` how
        a loop with several actuators is reported.  ``modulus_margin`` is 0 when ``S`` is unstable.
    """
    if not isinstance(L, control.StateSpace) or L.ninputs != L.noutputs:
        raise ParameterError("loop_margins: L must be a square control.StateSpace (one loop per actuator)")
    S = _sensitivity(L)
    m = L.ninputs
    out = dict(loops=m)
    if not is_stable(S):
        out.update(modulus_margin=0.0, modulus_margin_hz=float("nan"), disk_margin=0.0,
                   disk_margin_hz=float("nan"), margins_note="the closed loop is unstable: no margin")
        return out
    A, B, C, D = abcd(S)
    mm, mm_hz, dm, dm_hz = np.inf, np.nan, np.inf, np.nan
    for i in range(m):
        Sii = _ss(A, B[:, [i]], C[[i]], D[[i]][:, [i]], ["in"], ["out"])
        peak, f = grid_hinf_norm(Sii, points=points)
        if 1.0 / peak < mm:
            mm, mm_hz = 1.0 / peak, f
        # balanced disk: alpha = 1 / max |S_ii - 1/2|
        Sh = _ss(A, B[:, [i]], C[[i]], D[[i]][:, [i]] - 0.5, ["in"], ["out"])
        peak, f = grid_hinf_norm(Sh, points=points)
        if 1.0 / peak < dm:
            dm, dm_hz = 1.0 / peak, f
    out.update(modulus_margin=float(mm), modulus_margin_hz=float(mm_hz), disk_margin=float(dm),
               disk_margin_hz=float(dm_hz),
               disk_gain_margin_db=float(20 * np.log10((2 + dm) / (2 - dm))) if dm < 2 else float("inf"),
               disk_phase_margin_deg=float(np.degrees(2 * np.arctan(dm / 2))))
    if m > 1:
        out["margins_note"] = (f"{m} actuator loops: each margin is the smallest of the loops broken one at a "
                               "time with the others closed")
    # classical margins per loop: l_i = 1 / S_ii - 1 on frequency data (the transfer-function route
    # overflows its polynomials on high-order loops); the grid holds the refined peaks
    w = np.unique(np.concatenate([_grid(np.asarray(L.A, float) if L.nstates else np.zeros((0, 0)), points),
                                  2 * np.pi * np.array([mm_hz, dm_hz])]))
    Sw = np.asarray(S(1j * w)).reshape(m, m, -1)
    best = None
    for i in range(m):
        li = 1.0 / Sw[i, i] - 1.0
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                gm, pm, sm, wpc, wgc, _ = control.stability_margins(control.frd(li, w))
        except Exception as exc:  # python-control on odd frequency data: say so, keep the rest
            out["margin_error"] = str(exc)[:200]
            continue
        gm_db = float(20 * np.log10(gm)) if np.isfinite(gm) and gm > 0 else float("inf")
        entry = dict(gain_margin_db=gm_db, phase_margin_deg=float(pm) if np.isfinite(pm) else float("inf"),
                     stability_margin=float(sm), phase_crossover_hz=float(wpc) / (2 * np.pi),
                     gain_crossover_hz=float(wgc) / (2 * np.pi))
        if best is None:
            best = entry
        else:
            if entry["gain_margin_db"] < best["gain_margin_db"]:
                best.update(gain_margin_db=entry["gain_margin_db"], phase_crossover_hz=entry["phase_crossover_hz"])
            if entry["phase_margin_deg"] < best["phase_margin_deg"]:
                best.update(phase_margin_deg=entry["phase_margin_deg"], gain_crossover_hz=entry["gain_crossover_hz"])
            best["stability_margin"] = min(best["stability_margin"], entry["stability_margin"])
    if best is not None:
        out.update(best)
    return out


def judge_margins(margins, requirements):
    """The verdict of each requirement on a design's margins.

    Parameters
    ----------
    margins : dict
        As from :func:`loop_margins` (``DesignResult.margins``).
    requirements : MarginRequirements or dict or None
        The requirements (a dict of the :class:`MarginRequirements` fields is accepted).

    Returns
    -------
    list of MarginVerdict
        One per requirement set, in the order of :data:`MARGIN_NAMES`; empty without requirements.
    """
    if requirements is None:
        return []
    if isinstance(requirements, dict):
        requirements = MarginRequirements(**requirements)
    out = []
    for name, req in requirements.required.items():
        key = MARGIN_NAMES[name][0]
        v = margins.get(key)
        v = float(v) if isinstance(v, (int, float, np.floating)) else float("nan")
        met = bool(np.isfinite(v) and v >= req) or v == np.inf
        f = margins.get(_WHERE_HZ[key])
        f = float(f) if isinstance(f, (int, float, np.floating)) and np.isfinite(f) else None
        out.append(MarginVerdict(requirement=name, value=v, required=req, met=met,
                                 shortfall=0.0 if met else (float(req - v) if np.isfinite(v) else float("inf")),
                                 f_hz=f))
    return out


def verdict_text(verdicts):
    """One line: every requirement's verdict, or that none is set.

    Parameters
    ----------
    verdicts : list of MarginVerdict

    Returns
    -------
    str
    """
    if not verdicts:
        return "no margin required"
    return "; ".join(v.text() for v in verdicts)


def require_margins(margins, requirements, where="design"):
    """Raise :class:`~activemount.errors.RequirementError` when a required margin is not reached.

    Parameters
    ----------
    margins : dict
        The design's margins (:func:`loop_margins`).
    requirements : MarginRequirements or dict or None
    where : str
        Prefix of the message (the design file).

    Returns
    -------
    list of MarginVerdict
        The verdicts, all met.

    Raises
    ------
    RequirementError
        Naming each failed requirement, the value reached, the value required and the shortfall.
    """
    verdicts = judge_margins(margins, requirements)
    failed = [v for v in verdicts if not v.met]
    if failed:
        raise RequirementError(f"{where}: the design does not meet its [requirements]: "
                               + "; ".join(f"'{v.requirement}': {v.text()}" for v in failed))
    return verdicts

def loop_margins_on_grid(L, omega, siso=None):
    """Margins of a loop transfer ``L`` (``S = (I + L)^-1``) on a given grid: a sampled loop's, up to Nyquist.

    Continuous or discrete (``L`` evaluated at ``exp(j omega dt)``); the grid is the caller's choice
    (up to the Nyquist frequency for a discrete loop).

    Parameters
    ----------
    L : control.StateSpace
        Square loop transfer, the loop broken at the plant input.
    omega : array_like
        Angular frequencies (rad/s).
    siso : bool, optional
        Also the classical gain and phase margins and crossovers (default: when ``L`` is 1 x 1).

    Returns
    -------
    dict
        ``disk_margin``, ``disk_gain_margin_db``, ``disk_phase_margin_deg`` (``control.disk_margins``, skew 0);
        ``modulus_margin`` (``1 / max_omega sigma_max(S)``) and ``modulus_margin_hz`` (where); for a SISO loop
        ``gain_margin_db``, ``phase_margin_deg``, ``stability_margin``, ``phase_crossover_hz``,
        ``gain_crossover_hz``.  A figure that cannot be computed leaves its reason under ``*_error``.
    """
    omega = np.asarray(omega, float)
    siso = (L.ninputs == 1 and L.noutputs == 1) if siso is None else bool(siso)
    out = {}
    try:
        dm, dgm, dpm = control.disk_margins(L, omega)
        out.update(disk_margin=float(dm), disk_gain_margin_db=float(dgm), disk_phase_margin_deg=float(dpm))
    except Exception as exc:
        out["disk_margin_error"] = str(exc)[:200]
    H = np.moveaxis(np.asarray(L.frequency_response(omega).complex).reshape(L.noutputs, L.ninputs, omega.size),
                    -1, 0)
    S = np.linalg.inv(np.eye(L.noutputs)[None] + H)
    smax = np.linalg.norm(S, ord=2, axis=(1, 2))
    k = int(np.argmax(smax))
    out.update(modulus_margin=float(1.0 / smax[k]), modulus_margin_hz=float(omega[k] / (2 * np.pi)))
    if siso:
        try:
            # On frequency data: the transfer-function route overflows its polynomials on high-order loops.
            gm, pm, sm, wpc, wgc, _wms = control.stability_margins(control.frd(L, omega))
            out.update(gain_margin_db=float(20 * np.log10(gm)) if np.isfinite(gm) and gm > 0 else float(gm),
                       phase_margin_deg=float(pm), stability_margin=float(sm),
                       phase_crossover_hz=float(wpc) / (2 * np.pi), gain_crossover_hz=float(wgc) / (2 * np.pi))
        except Exception as exc:
            out["margin_error"] = str(exc)[:200]
    return out
