"""Quasi-linear hydraulic mount: model, estimation from measured ``K(f, X)``, and its report.

He and Singh (2005) describe an amplitude-sensitive hydraulic mount by the
linear lumped fluid model whose parameters depend on the excitation
amplitude ``X``, estimated from steady-state dynamic stiffness spectra at a
few amplitudes (the data a mount vendor gives).

* :mod:`.model`: :class:`QuasiLinearMount` (parameters at the measured
  amplitudes, linear interpolation in amplitude, the linear mount at one amplitude) and
  what one spectrum can identify.
* :mod:`.fit`: :func:`estimate_quasilinear` (data-derived start, bounds, the
  joint least-squares solve over every amplitude, identifiability).
* :mod:`.report`: :class:`QuasiLinearFit`, the fit quality and
  identifiability as text and as a dict.
"""

from .fit import RESIDUAL_STD_FLOOR, data_derived_start, estimate_quasilinear
from .model import (  # noqa: F401
    REFERENCE_AREA_M2,
    REGIME_BANDS_HZ,
    REGIMES,
    QuasiLinearMount,
    _stiffness,
)
from .report import POORLY_IDENTIFIED_RSTD, QuasiLinearFit, QuasiLinearMismatchWarning

__all__ = [
    "QuasiLinearMount",
    "QuasiLinearFit",
    "QuasiLinearMismatchWarning",
    "estimate_quasilinear",
    "data_derived_start",
    "REGIMES",
    "REGIME_BANDS_HZ",
    "POORLY_IDENTIFIED_RSTD",
    "RESIDUAL_STD_FLOOR",
    "REFERENCE_AREA_M2",
]
