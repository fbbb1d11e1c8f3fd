"""Report of a quasi-linear estimation: fit quality, parameters against amplitude, identifiability.

:class:`QuasiLinearFit` is what :func:`~activemount.mounts.estimate_quasilinear`
attaches to the mount it returns (``mount.fit``): the data fitted, the fit
quality per amplitude, the relative standard deviation of every parameter and
of the identifiable characteristics, as text (:meth:`QuasiLinearFit.report`)
and as a JSON-ready dict (:meth:`QuasiLinearFit.to_dict`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...deprecation import warn_renamed
from ...errors import ActiveMountWarning
from ...results import Result, json_safe
from ..stiffness_data import StiffnessData
from .model import _UNITS, QuasiLinearMount

__all__ = ["QuasiLinearFit", "POORLY_IDENTIFIED_RSTD", "QuasiLinearMismatchWarning"]


class QuasiLinearMismatchWarning(ActiveMountWarning):
    """The residuals of a quasi-linear fit show what the model cannot represent (e.g. an amplitude-dependent rubber)."""

#: Relative standard deviation above which a parameter is reported as poorly identified.
POORLY_IDENTIFIED_RSTD = 0.1


@dataclass(frozen=True, eq=False)
class QuasiLinearFit(Result):
    """Outcome of :func:`.estimate_quasilinear`: the data, fit quality and identifiability.

    Result protocol: :meth:`summary` (text), :meth:`to_dict` (JSON data), :meth:`plot`.
    """

    model: QuasiLinearMount = field(repr=False)
    """The estimated mount."""
    data: StiffnessData = field(repr=False)
    """The points fitted (the regime's band of the input data)."""
    regime: str
    """``"low"``, ``"high"`` or ``"both"``."""
    f_band_hz: tuple
    """Frequency band fitted (Hz, inclusive)."""
    amplitude_dependent: tuple
    """Parameters fitted separately at each amplitude; the others are shared."""
    relative_std: dict = field(repr=False)
    """Relative standard deviation of each parameter, name -> array over amplitudes."""
    correlation: np.ndarray = field(repr=False)
    """Correlation matrix of the fitted log-parameters (order :attr:`fitted_labels`)."""
    fitted_labels: tuple = field(repr=False)
    """Labels of the fitted log-parameters, e.g. ``"k_r"`` (shared) or ``"k_1@0.5mm"``."""
    characteristics: dict = field(repr=False)
    """Identifiable combinations per amplitude, name -> array; see :func:`.model._characteristics`."""
    characteristics_relative_std: dict = field(repr=False)
    """Relative standard deviation of each characteristic (delta method, identifiable directions)."""
    residual_std: float
    """RMS of the relative complex residual over all points."""
    n_evaluations: int
    """Model evaluations used by the optimiser (residual plus Jacobian evaluations)."""
    success: bool
    """Whether the optimiser reported convergence."""
    message: str
    """The optimiser's message."""
    start: dict = field(repr=False)
    """The data-derived starting parameters, name -> array over amplitudes."""
    low_frequency_residual: np.ndarray | None = field(default=None, repr=False)
    """Mean relative residual of ``Re K`` over the lowest third of each amplitude's band (per amplitude)."""
    mismatch: str | None = None
    """What the residuals show that the model cannot represent, in words; ``None`` when nothing."""

    @property
    def amplitudes_mm(self):
        return self.model.amplitudes_mm

    @property
    def parameters(self):
        return self.model.parameters

    @property
    def poorly_identified(self):
        """Parameters whose relative std exceeds :data:`POORLY_IDENTIFIED_RSTD`: name -> bool array."""
        return {k: np.asarray(v) > POORLY_IDENTIFIED_RSTD for k, v in self.relative_std.items()}

    @property
    def poorly_identified_names(self):
        """Names of parameters poorly identified at one amplitude or more."""
        return [k for k, v in self.poorly_identified.items() if np.any(v)]

    @property
    def fluid_identifiable(self):
        """False without ``A_r``: ``K(f, X)`` alone does not give the fluid parameters."""
        return self.model.A_r is not None

    def fluid_parameters(self):
        """Fluid parameters per amplitude (name -> array), or ``None`` without ``A_r``."""
        if not self.fluid_identifiable:
            return None
        rows = [self.model.fluid_parameters_at(a) for a in self.amplitudes_mm]
        return {k: np.array([r[k] for r in rows]) for k in rows[0]}

    def quality(self):
        """Fit quality per amplitude.

        Returns
        -------
        list of dict
            ``amplitude_mm``, ``n_points``, ``max_rel_error_abs_K`` and
            ``rms_rel_error_abs_K`` (relative error of ``|K|``),
            ``max_loss_angle_error_deg``, ``rms_loss_angle_error_deg``.
        """
        out = []
        for a in self.amplitudes_mm:
            f, K = self.data.at(a)
            Km = self.model.dynamic_stiffness(f, a)
            e_mag = np.abs(Km) / np.abs(K) - 1
            e_phi = np.degrees(np.angle(Km / K))
            out.append(dict(amplitude_mm=float(a), n_points=int(f.size),
                            max_rel_error_abs_K=float(np.max(np.abs(e_mag))),
                            rms_rel_error_abs_K=float(np.sqrt(np.mean(e_mag**2))),
                            max_loss_angle_error_deg=float(np.max(np.abs(e_phi))),
                            rms_loss_angle_error_deg=float(np.sqrt(np.mean(e_phi**2)))))
        return out

    def to_dict(self):
        """JSON-ready summary (SI units, Hz, degrees)."""
        fluid = self.fluid_parameters()
        return json_safe(dict(
            regime=self.regime,
            f_band_hz=[float(self.f_band_hz[0]), None if np.isinf(self.f_band_hz[1]) else float(self.f_band_hz[1])],
            amplitudes_mm=self.amplitudes_mm.tolist(),
            decoupler="free" if self.model.free_decoupler else "fixed",
            amplitude_dependent=list(self.amplitude_dependent),
            parameters={k: v.tolist() for k, v in self.parameters.items()},
            parameter_units={k: _UNITS[k] for k in self.parameters},
            relative_std={k: np.asarray(v).tolist() for k, v in self.relative_std.items()},
            poorly_identified={k: np.asarray(v).tolist() for k, v in self.poorly_identified.items()},
            poorly_identified_threshold=POORLY_IDENTIFIED_RSTD,
            characteristics={k: v.tolist() for k, v in self.characteristics.items()},
            characteristics_relative_std={k: v.tolist() for k, v in self.characteristics_relative_std.items()},
            A_r=self.model.A_r,
            fluid_parameters=None if fluid is None else {k: v.tolist() for k, v in fluid.items()},
            fluid_note=None if fluid is not None else
            "fluid parameters (C_1, C_2, I_i, R_i, ...) are not identifiable from K(f, X) without A_r",
            quality=self.quality(),
            residual_std=self.residual_std,
            n_evaluations=self.n_evaluations,
            success=self.success,
            message=self.message,
            low_frequency_residual=self.low_frequency_residual,
            model_mismatch=self.mismatch,
        ))

    def report(self):
        """Deprecated name of :meth:`summary`."""
        warn_renamed("report()", "summary()", "QuasiLinearFit", "method", stacklevel=3)
        return self.summary()

    def summary(self):
        """Plain-text report: fit quality, parameters against amplitude, identifiability, model mismatch."""
        amps = self.amplitudes_mm
        lines = [
            f"quasi-linear fit, regime '{self.regime}' (decoupler {'free' if self.model.free_decoupler else 'fixed'}), "
            f"band {self.f_band_hz[0]:g}-{self.f_band_hz[1]:g} Hz, {len(self.data)} points",
            f"optimiser: {'converged' if self.success else 'NOT converged'} ({self.message}); "
            f"{self.n_evaluations} model evaluations; residual rms {100 * self.residual_std:.3g} %",
            "",
            f"{'X (mm)':>8} {'points':>6} {'max |K| err %':>14} {'rms |K| err %':>14} "
            f"{'max angle err deg':>18} {'rms angle err deg':>18}",
        ]
        for q in self.quality():
            lines.append(f"{q['amplitude_mm']:8.4g} {q['n_points']:6d} {100 * q['max_rel_error_abs_K']:14.3f} "
                         f"{100 * q['rms_rel_error_abs_K']:14.3f} {q['max_loss_angle_error_deg']:18.3f} "
                         f"{q['rms_loss_angle_error_deg']:18.3f}")
        head = "".join(f"{f'X = {a:g} mm':>24}" for a in amps)
        lines += ["", "analogous mechanical parameters (value, relative std; * = poorly identified, "
                  f"std > {100 * POORLY_IDENTIFIED_RSTD:g} %):", f"{'':16}{head}"]
        for name, vals in self.parameters.items():
            shared = "" if name in self.amplitude_dependent else " (shared)"
            cells = ""
            for v, r, bad in zip(vals, self.relative_std[name], self.poorly_identified[name]):
                rs = ">1e3 %" if r > 10 else f"{100 * r:.3g} %"
                cells += f"{f'{v:.4g} +-{rs}' + ('*' if bad else ' '):>24}"
            lines.append(f"{name + ' (' + _UNITS[name] + ')':16}{cells}{shared}")
        lines += ["", "identifiable characteristics (value, relative std):", f"{'':34}{head}"]
        for name, vals in self.characteristics.items():
            cells = "".join(f"{f'{v:.4g} +-{100 * r:.2g} %':>24}"
                            for v, r in zip(vals, self.characteristics_relative_std[name]))
            lines.append(f"{name:34}{cells}")
        bad = self.poorly_identified_names
        lines.append("")
        lines.append("poorly identified: " + (", ".join(bad) if bad else "none"))
        if self.mismatch:
            lines.append("MODEL MISMATCH: " + self.mismatch)
        fluid = self.fluid_parameters()
        if fluid is None:
            lines.append("fluid parameters: not identifiable from K(f, X) without the piston area A_r (--A-r)")
        else:
            lines.append(f"fluid parameters with A_r = {self.model.A_r:g} m^2:")
            for k, v in fluid.items():
                lines.append(f"  {k:6}" + "".join(f"{x:24.4g}" for x in v))
        return "\n".join(lines)

    def plot(self, **kwargs):
        """Measured (points) against fitted (lines) spectra; see :func:`activemount.plotting.plot_estimation`."""
        from ...plotting.estimation import plot_estimation

        return plot_estimation(self, **kwargs)

    def plot_parameters(self, **kwargs):
        """Parameters against amplitude; see :func:`activemount.plotting.plot_estimated_parameters`."""
        from ...plotting.estimation import plot_estimated_parameters

        return plot_estimated_parameters(self, **kwargs)

