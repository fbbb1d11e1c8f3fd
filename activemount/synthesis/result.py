"""Design results with independently computed norms, margins and a closed-loop evaluation.

Nothing here trusts a solver's claim: the closed loop is formed again from the
plant and the returned controller, its poles are checked, and its norm is
computed by a second route:

* H-infinity: Hamiltonian bisection (slycot ``ab13dd`` through
  ``control.linfnorm``-equivalent arguments, in a bounded child process),
  cross-checked against a dense frequency grid refined around its peaks.
* H2: the controllability Gramian (``scipy.linalg.solve_continuous_lyapunov``),
  cross-checked against the observability Gramian.

The solver's claim is kept as ``claimed_norm``; a :class:`NormMismatchWarning`
is issued when it differs from the achieved norm by more than 1 %.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import control
import numpy as np
import scipy.linalg

from ..deprecation import RenamedKeyDict, deprecated_alias, renamed_fields, renamed_keywords, warn_renamed
from ..errors import NormMismatchWarning, SynthesisError
from ..results import Result, json_safe
from ._statespace import abcd, grid_hinf_norm, is_stable
from .evaluation import AMPLIFICATION_BAND_HZ, TORQUE_NM, ClosedLoopEvaluation, evaluate_design
from .margins import input_loop, judge_margins, loop_margins
from .plant import _ss, lower_lft

__all__ = [
    "DesignResult",
    "ClosedLoopEvaluation",  # from .evaluation, kept importable here
    "hinf_norm",
    "grid_hinf_norm",
    "h2_norm",
    "is_stable",
    "CLAIM_RTOL",
    "GRID_RTOL",
]

#: Relative claim/achieved difference above which NormMismatchWarning is issued.
CLAIM_RTOL = 0.01
#: Relative Hamiltonian/grid difference above which NormMismatchWarning is issued.
GRID_RTOL = 0.005


def hinf_norm(sys, *, timeout_s=30.0, return_details=False):
    """H-infinity norm of a stable system: Hamiltonian bisection, checked on a dense grid.

    Parameters
    ----------
    sys : control.StateSpace
    timeout_s : float
        Bound of the ``ab13dd`` call.
    return_details : bool
        Also return a dict with both values and the peak frequency.

    Returns
    -------
    float (and dict)
        ``inf`` for an unstable system.  The larger of the two values (the
        grid value is a lower bound, so a smaller Hamiltonian value is an error
        of that routine); a :class:`NormMismatchWarning` when they differ by
        more than 0.5 %.
    """
    from .riccati import _ab13dd, run_bounded

    if not is_stable(sys):
        det = dict(hamiltonian=np.inf, grid=np.inf, peak_hz=np.nan)
        return (np.inf, det) if return_details else np.inf
    A, B, C, D = abcd(sys)
    grid, peak_hz = grid_hinf_norm(sys)
    if A.size:
        ham, wpk = run_bounded(_ab13dd, (A, B, C, D), timeout_s=timeout_s, routine="slycot ab13dd (H-inf norm)")
    else:
        ham, wpk = float(np.linalg.norm(D, 2)), 0.0
    if abs(ham - grid) > GRID_RTOL * max(ham, grid):
        warnings.warn(f"H-infinity norm: Hamiltonian bisection gives {ham:.6g} (at {wpk / 2 / np.pi:.4g} Hz), "
                      f"the dense grid {grid:.6g} (at {peak_hz:.4g} Hz); reporting the larger",
                      NormMismatchWarning, stacklevel=2)
    value = max(ham, grid)
    det = dict(hamiltonian=ham, grid=grid, peak_hz=peak_hz if grid >= ham else wpk / (2 * np.pi))
    return (value, det) if return_details else value


def h2_norm(sys, return_details=False):
    """H2 norm from the controllability Gramian (``inf`` if unstable or ``D != 0``).

    The observability-Gramian value is computed too; with ``return_details``
    both are returned.

    Parameters
    ----------
    sys : control.StateSpace or LTI
    return_details : bool
        Also return both Gramian values.

    Returns
    -------
    norm : float
    details : dict, only with ``return_details``
        ``{"controllability": ..., "observability": ...}``.
    """
    A, B, C, D = abcd(sys)
    if not is_stable(sys) or np.any(np.abs(D) > 0):
        det = dict(controllability=np.inf, observability=np.inf)
        return (np.inf, det) if return_details else np.inf
    if A.size == 0:
        return (0.0, dict(controllability=0.0, observability=0.0)) if return_details else 0.0
    Wc = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    Wo = scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C)
    hc = float(np.sqrt(max(np.trace(C @ Wc @ C.T), 0.0)))
    ho = float(np.sqrt(max(np.trace(B.T @ Wo @ B), 0.0)))
    return (hc, dict(controllability=hc, observability=ho)) if return_details else hc


# ------------------------------------------------------------------ result

@renamed_fields(objective="norm")
@dataclass
class DesignResult(Result):
    """A controller design with honest, independently computed figures of merit.

    ``achieved_norm`` is computed from the closed loop formed again from the
    plant and ``controller``; ``claimed_norm`` is what the solver said (``None``
    when it says nothing, e.g. ``sb10hd``).
    """

    controller: control.StateSpace
    """Controller in physical units, ``u = K y`` (positive feedback), inputs named as ``y``, outputs as ``u``."""
    closed_loop: control.StateSpace
    """Closed loop ``w -> z`` (design units)."""
    generalized_plant: object
    """The :class:`~activemount.synthesis.GeneralizedPlant` designed for (scalings, physical plant, names).

    ``plant`` is a deprecated alias of this attribute; the plain state space is
    :attr:`physical_generalized_plant`."""
    nmeas: int
    """Number of measurements (controller inputs)."""
    ncon: int
    """Number of control inputs (controller outputs)."""
    norm: str
    """The closed-loop norm minimised: ``"hinf"`` (H-infinity), ``"h2"``, or ``"lqg"`` (the H2 norm of the LQG
    cost).  ``objective`` is its deprecated alias."""
    method: str
    """``"riccati"`` or ``"lmi"`` (the one that produced the controller)."""
    achieved_norm: float
    """Closed-loop norm computed here (H-infinity or H2 by :attr:`norm`; LQG reports H2)."""
    claimed_norm: float | None
    """The solver's claim (gamma or certified bound), for comparison only."""
    solve_time_s: float
    """Wall time of the synthesis call (s)."""
    norm_details: dict = field(default_factory=dict)
    """Both norm computations (Hamiltonian and grid, or the two Gramians), peak frequency."""
    closed_loop_poles: np.ndarray = None
    """Closed-loop poles (rad/s)."""
    margins: dict = field(default_factory=dict)
    """Stability margins of the loop broken at the plant input."""
    info: dict = field(default_factory=dict)
    """Solver diagnostics (routine, status, iterations, conditioning)."""
    band_hz: tuple | None = None
    """Design band (Hz) used for the default evaluation."""
    name: str = ""
    """Name of the design (the design file's ``name``)."""
    device: object = None
    """The physical device behind the plant (:class:`~activemount.active.SystemDevice`: actuator
    limits and the least-squares bound), attached by ``run_design`` for a system file's plant; ``None``
    otherwise (then :meth:`evaluate` judges no limit)."""
    implementation_result: object = None
    """The discrete implementation and its sampled loop
    (:class:`~activemount.synthesis.implementation.ImplementationResult`), attached for a design file with an
    ``[implementation]`` table; ``None`` otherwise."""

    robustness: object = None
    """Robust performance over a stated uncertainty set (:class:`~activemount.active.RobustPerformance`:
    worst case and percentiles of the reduction and amplification, the fraction unstable, the disk-margin
    check), filled by ``run_design`` for a design file with an ``[uncertainty]`` table; ``None`` otherwise."""

    requirements: object = None
    """The margins the design requires (:class:`~activemount.synthesis.margins.MarginRequirements`, the
    design file's ``[requirements]``), or ``None``; their verdict is :attr:`margin_verdicts`."""
    static_figures: dict = field(default_factory=dict)
    """What slow and static signals make the actuator do, judged against the targets
    (:func:`activemount.active.sensors.static_figures`), attached by ``run_design``; empty otherwise."""

    plant = deprecated_alias("plant", "generalized_plant", "DesignResult")
    # deprecated alias of norm
    objective = deprecated_alias("objective", "norm", "DesignResult")

    @property
    def physical_generalized_plant(self):
        """The generalized plant ``[w, u] -> [z, y]`` without numerical scaling, a :class:`control.StateSpace`
        (physical units of ``u`` and ``y``); ``lft`` with :attr:`controller` gives :attr:`closed_loop`."""
        return self.generalized_plant.physical

    @property
    def implementation(self):
        """The discrete controller an ECU runs (``control.StateSpace`` with ``dt``, the computation delay in its
        states, named like :attr:`controller`); ``None`` without an implementation."""
        impl = self.implementation_result
        return None if impl is None else impl.controller

    @property
    def margin_verdicts(self):
        """The verdict of each required margin (list of
        :class:`~activemount.synthesis.margins.MarginVerdict`; empty without requirements)."""
        return judge_margins(self.margins, self.requirements)

    @property
    def stable(self):
        """True when every closed-loop pole is in the open left half plane."""
        return bool(np.all(self.closed_loop_poles.real < 0))

    @property
    def claim_mismatch(self):
        """Relative difference between claim and achieved norm (``None`` without a claim)."""
        if self.claimed_norm is None or not np.isfinite(self.achieved_norm):
            return None
        return abs(self.claimed_norm - self.achieved_norm) / self.achieved_norm

    # ------------------------------------------------------------ evaluation
    def evaluate(self, f_hz=None, outputs=None, inputs=None, bands_hz=None, input_amplitude=None, *,
                 torque_nm=TORQUE_NM, amplification_band_hz=AMPLIFICATION_BAND_HZ, device=None, loop=None):
        """Judge the closed loop with the physical plant (``docs/theory.md#judging``).

        The loop is closed by signal names (noise left out); see
        :func:`activemount.synthesis.evaluation.evaluate_design` for the steps.

        Parameters
        ----------
        f_hz : array_like, optional
            Frequencies (Hz) of the stored spectra; default a log grid around the bands.
        outputs : list of str, optional
            Plant outputs (default: the plant outputs in ``z`` and ``y``; the objective is those in ``z``).
            With a plant given as a partitioned system, the names of ``z``.
        inputs : list of str, optional
            Exogenous plant inputs (default: those in ``w``).
        bands_hz : list of (lo, hi), optional
            Bands of the reduction figures (default ``[band_hz]`` or 5-50 Hz).
        input_amplitude : dict, optional
            Input name -> amplitude its responses are multiplied by (default: ``T`` at ``torque_nm``, others 1).
        torque_nm : float
            Torque amplitude (N m) of the stroke, pressure and bound figures (default 100).
        amplification_band_hz : (float, float)
            Band of the worst amplification and of the actuator check (default 0.5-500 Hz).
        device : SystemDevice, optional
            The physical device's limits and bound (default :attr:`device`).
        loop : {"continuous", "sampled"}, optional
            The continuous controller, or the discrete :attr:`implementation` on the ZOH-sampled plant
            (default: sampled when the design has an implementation).

        Returns
        -------
        ClosedLoopEvaluation
        """
        return evaluate_design(self, f_hz=f_hz, outputs=outputs, inputs=inputs, bands_hz=bands_hz,
                               input_amplitude=input_amplitude, torque_nm=torque_nm,
                               amplification_band_hz=amplification_band_hz, device=device, loop=loop)

    def plot(self, ax=None, *, f_hz=None, outputs=None, **kwargs):
        """Plot :meth:`evaluate` (forces with and without control, amplification, stroke); returns the Figure.

        ``ax``: three Axes (or ``None`` for a new figure).  The frequencies once given first
        (``plot(f_hz)``) are accepted with a deprecation warning; use ``f_hz=``.
        """
        if ax is not None and not hasattr(np.ravel(np.asarray(ax, dtype=object))[0], "figure"):
            warn_renamed("the first positional argument (frequencies)", "f_hz=", "DesignResult.plot", "use of")
            ax, f_hz = None, ax
        return self.evaluate(f_hz=f_hz, outputs=outputs).plot(ax=ax, title=self.name or None, **kwargs)

    # -------------------------------------------------------------- reports
    def to_dict(self, evaluation=True):
        """JSON data (non-finite numbers as ``None``); with ``evaluation``, the default :meth:`evaluate` too."""
        gp = self.generalized_plant
        d = dict(
            name=self.name, norm=self.norm, method=self.method,
            achieved_norm=self.achieved_norm, claimed_norm=self.claimed_norm, claim_mismatch=self.claim_mismatch,
            norm_details={k: v for k, v in self.norm_details.items() if isinstance(v, (int, float, np.floating))},
            stable=self.stable, max_pole_real=float(np.max(self.closed_loop_poles.real)),
            controller_order=int(self.controller.nstates), nmeas=self.nmeas, ncon=self.ncon,
            w=gp.w, u=gp.u, z=gp.z, y=gp.y, references=list(getattr(gp, "y_reference", ())),
            controller_inputs=list(self.controller.input_labels),
            controller_outputs=list(self.controller.output_labels),
            margins={k: v for k, v in self.margins.items() if isinstance(v, (int, float, np.floating, str))},
            solve_time_s=self.solve_time_s, band_hz=None if self.band_hz is None else list(self.band_hz),
            info={k: v for k, v in self.info.items() if isinstance(v, (str, int, float, np.floating, bool))},
            requirements=None if not self.requirements else dict(self.requirements.required),
            margin_verdicts=[v.to_dict() for v in self.margin_verdicts],
            sensors=sorted(getattr(gp, "sensors", {}) or {}),
            static_figures=dict(self.static_figures),
        )
        if self.implementation_result is not None:
            d["implementation"] = self.implementation_result.to_dict()
        if self.robustness is not None:
            d["robustness"] = self.robustness.to_dict()
        if evaluation:
            d["evaluation"] = self.evaluate().to_dict()
        return RenamedKeyDict(json_safe(d), {"objective": "norm"}, "DesignResult.to_dict")

    def _display_facts(self):
        """Name, norm and method, the achieved norm, the controller's order and the loop's stability."""
        kind = {"hinf": "H-infinity", "h2": "H2", "lqg": "LQG"}[self.norm]
        return [(None, f"{self.name or 'design'}"), (None, f"{kind} by {self.method}"),
                ("norm", f"{self.achieved_norm:.4g}"), ("controller order", f"{self.controller.nstates}"),
                ("closed loop", "stable" if self.stable else "UNSTABLE")]

    def summary(self):
        """Human-readable multi-line summary."""
        kind = {"hinf": "H-infinity", "h2": "H2", "lqg": "LQG (H2 norm)"}[self.norm]
        claim = "-" if self.claimed_norm is None else f"{self.claimed_norm:.6g}"
        lines = [
            f"{self.name or 'design'}: {kind}, method {self.method}",
            f"  achieved norm      {self.achieved_norm:.6g}  (computed from the closed loop)",
            f"  solver claim       {claim}",
            f"  closed loop        {'stable' if self.stable else 'UNSTABLE'}, "
            f"max Re(pole) {np.max(self.closed_loop_poles.real):.4g} rad/s",
            f"  controller order   {self.controller.nstates}",
            f"  controller         {list(self.controller.input_labels)} -> {list(self.controller.output_labels)}"
            + (f" (feedforward from {', '.join(self.generalized_plant.y_reference)})"
               if getattr(self.generalized_plant, "y_reference", ()) else ""),
            f"  solve time         {self.solve_time_s:.3f} s",
        ]
        lines += self._margin_lines()
        lines += [f"  {line}" for line in self.static_figures.get("lines", [])]
        if self.implementation_result is not None:
            lines.append(self.implementation_result.summary())
        if self.robustness is not None:
            lines.append(self.robustness.summary())
        return "\n".join(lines)

    def _margin_lines(self):
        """The margins at the plant input in words, then the verdict of each requirement."""
        m = self.margins
        lines = []
        sensors = sorted(getattr(self.generalized_plant, "sensors", {}) or {})
        if sensors:
            lines.append(f"  sensor models      {', '.join(sensors)} (inside the synthesis plant)")
        if "modulus_margin" in m:
            at = m.get("modulus_margin_hz")
            lines.append(f"  modulus margin     {m['modulus_margin']:.4g} (1/max|S| at the plant input"
                         + (f", max|S| at {at:.4g} Hz)" if at is not None and np.isfinite(at) else ")"))
        if "disk_margin" in m and "disk_gain_margin_db" in m:
            lines.append(f"  disk margin        {m['disk_margin']:.4g} (gain {m['disk_gain_margin_db']:.3g} dB, "
                         f"phase {m['disk_phase_margin_deg']:.3g} deg)")
        if "gain_margin_db" in m:
            lines.append(f"  gain margin        {m['gain_margin_db']:.4g} dB at {m['phase_crossover_hz']:.4g} Hz; "
                         f"phase margin {m['phase_margin_deg']:.4g} deg at {m['gain_crossover_hz']:.4g} Hz")
        for k in ("margins_note", "margin_error"):
            if k in m:
                lines.append(f"  {k.replace('_', ' '):18s} {m[k]}")
        verdicts = self.margin_verdicts
        if verdicts:
            for v in verdicts:
                lines.append(f"  requirement        {v.text()}")
        else:
            lines.append("  requirements       none set ([requirements] of the design file)")
        return lines


def _margins(gp, K):
    """Margins of the loop broken at the plant input, ``L = -K G22`` (physical units; :mod:`.margins`)."""
    try:
        return loop_margins(input_loop(gp, K))
    except Exception as exc:  # a margin that cannot be computed is reported, never invented
        return {"margin_error": f"{type(exc).__name__}: {str(exc)[:200]}"}


@renamed_keywords(objective="norm")
def make_result(gp, K_scaled, *, norm, method, claimed, solve_time_s, info, name="", band_hz=None):
    """Assemble a :class:`DesignResult` from a controller designed on the scaled plant.

    Forms the closed loop again, checks its poles, computes the achieved norm
    independently and warns when the claim differs by more than 1 %.
    """
    K = gp.unscale_controller(K_scaled)
    Acl, Bcl, Ccl, Dcl = lower_lft(gp.P, K_scaled, gp.nmeas, gp.ncon)
    cl = _ss(Acl, Bcl, Ccl, Dcl, gp.w, gp.z, name="closed_loop")
    poles = np.linalg.eigvals(Acl) if Acl.size else np.zeros(0, complex)
    if not is_stable(cl):
        worst = poles[np.argmax(poles.real)]
        raise SynthesisError(
            f"{norm} design by {method}: the controller does not stabilise the plant (closed-loop pole "
            f"at {worst:.6g} rad/s); the solver's result is not usable (claimed norm {claimed})")
    if norm == "hinf":
        achieved, det = hinf_norm(cl, return_details=True)
    else:
        achieved, det = h2_norm(cl, return_details=True)
    if claimed is not None and np.isfinite(achieved) and abs(claimed - achieved) > CLAIM_RTOL * achieved:
        # an achieved norm of exactly 0 (no performance channel left) has no relative difference
        apart = f"{100 * abs(claimed - achieved) / achieved:.2f} % apart" if achieved > 0 else "exactly 0 achieved"
        warnings.warn(f"{norm} by {method}: the solver claims {claimed:.6g} but the closed loop achieves "
                      f"{achieved:.6g} ({apart}); the achieved value is reported", NormMismatchWarning, stacklevel=3)
    margins = _margins(gp, K)
    return DesignResult(controller=K, closed_loop=cl, generalized_plant=gp, nmeas=gp.nmeas,
                        ncon=gp.ncon, norm=norm, method=method, achieved_norm=float(achieved),
                        claimed_norm=None if claimed is None else float(claimed), solve_time_s=float(solve_time_s),
                        norm_details=det, closed_loop_poles=poles, margins=margins, info=dict(info),
                        band_hz=band_hz, name=name)
