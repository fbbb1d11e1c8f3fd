"""Measured dynamic stiffness spectra ``K(f, X)`` of one mount (the data a supplier gives).

:class:`StiffnessData` holds complex dynamic stiffness at several frequencies
and excitation amplitudes.  Files in the vendor CSV format are read and
written by :func:`activemount.read_stiffness_data` and
:func:`activemount.write_stiffness_data` (:mod:`activemount.io.stiffness`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..deprecation import warn_renamed
from ..errors import DataFileError, ShapeError
from ..validation import check, check_plausible

__all__ = ["StiffnessData", "MIN_POINTS_PER_AMPLITUDE"]

#: Fewest frequencies per amplitude a file may hold: the six analogous
#: mechanical parameters of the smallest quasi-linear model (fixed decoupler,
#: :func:`activemount.mounts.estimate_quasilinear`).
MIN_POINTS_PER_AMPLITUDE = 6


@dataclass(frozen=True)
class StiffnessData:
    """Dynamic stiffness measured at several frequencies and excitation amplitudes.

    Points are stored sorted by amplitude, then frequency.
    """

    frequency_hz: np.ndarray = field(repr=False)
    """Excitation frequency of each point in Hz (>= 0)."""
    amplitude_mm: np.ndarray = field(repr=False)
    """Displacement excitation amplitude of each point in mm (> 0)."""
    stiffness: np.ndarray = field(repr=False)
    """Complex dynamic stiffness ``K`` of each point in N/m."""
    source: str | None = None
    """File the data were read from (for messages), or ``None``."""

    def __post_init__(self):
        where = type(self).__name__ if self.source is None else f"{self.source}"
        f = check("frequency_hz", self.frequency_hz, shape=(None,), nonnegative=True, where=where)
        n = f.size
        if n == 0:
            raise ShapeError(f"{where}: parameter 'frequency_hz' = [] violates the rule: at least one measured point "
                             "is required")
        check_plausible("frequency_hz", f, "frequency", where=where)
        X = check("amplitude_mm", self.amplitude_mm, shape=(n,), positive=True, where=where)
        check_plausible("amplitude_mm / 1000", X * 1e-3, "displacement", where=where)
        K = np.asarray(self.stiffness, dtype=complex)
        if K.shape != (n,):
            check("stiffness", np.abs(K), shape=(n,), where=where)
        check("stiffness", np.abs(K), positive=True, where=where)
        check_plausible("|stiffness|", np.abs(K), "measured_stiffness", where=where)
        order = np.lexsort((f, X))
        f, X, K = f[order], X[order], K[order]
        for a in np.unique(X):
            fa = f[X == a]
            if fa.size > 1 and np.any(np.diff(fa) == 0):
                check(f"frequency_hz at amplitude {a:g} mm", fa, increasing=True, where=where)
        for name, val in (("frequency_hz", f), ("amplitude_mm", X), ("stiffness", K)):
            val = np.array(val)
            val.setflags(write=False)
            object.__setattr__(self, name, val)

    def __repr__(self):
        amps = ", ".join(f"{a:g}" for a in self.amplitudes_mm)
        src = f", from {self.source}" if self.source else ""
        return f"StiffnessData({self.frequency_hz.size} points, amplitudes [{amps}] mm{src})"

    def __len__(self):
        return int(self.frequency_hz.size)

    # ------------------------------------------------------------ views
    @property
    def amplitudes_mm(self):
        """Distinct excitation amplitudes in mm, increasing."""
        return np.unique(self.amplitude_mm)

    @property
    def stiffness_n_per_mm(self):
        """``|K|`` of each point in N/mm."""
        return np.abs(self.stiffness) / 1e3

    @property
    def loss_angle_deg(self):
        """Loss angle ``atan2(Im K, Re K)`` of each point in degrees."""
        return np.degrees(np.angle(self.stiffness))

    def at(self, amplitude_mm):
        """Spectrum at one measured amplitude: ``(frequency_hz, K)`` sorted by frequency."""
        sel = np.isclose(self.amplitude_mm, amplitude_mm, rtol=1e-9, atol=0)
        if not np.any(sel):
            amps = ", ".join(f"{a:g}" for a in self.amplitudes_mm)
            raise DataFileError(
                f"{self.source or 'StiffnessData'}: no points at amplitude {amplitude_mm:g} mm; "
                f"measured amplitudes: {amps} mm"
            )
        return self.frequency_hz[sel], self.stiffness[sel]

    def select(self, f_min_hz=0.0, f_max_hz=np.inf):
        """Points with ``f_min_hz <= f <= f_max_hz`` (both inclusive) as new data."""
        sel = (self.frequency_hz >= f_min_hz) & (self.frequency_hz <= f_max_hz)
        return StiffnessData(self.frequency_hz[sel], self.amplitude_mm[sel], self.stiffness[sel], self.source)

    # ------------------------------------------------------ construction
    @classmethod
    def from_model(cls, stiffness_of, f_hz, amplitudes_mm, noise=0.0, seed=None):
        """Synthetic measurement of a model: ``K(f, X)`` with multiplicative noise.

        Parameters
        ----------
        stiffness_of : callable
            ``stiffness_of(f_hz, amplitude_mm) -> K`` (complex N/m), e.g. the
            ``dynamic_stiffness`` of a :class:`~activemount.mounts.QuasiLinearMount`.
        f_hz : array_like
            Frequencies in Hz, the same at every amplitude.
        amplitudes_mm : array_like
            Excitation amplitudes in mm.
        noise : float
            Standard deviation of the relative error: ``|K|`` is multiplied by
            ``exp(noise n_1)`` and the loss angle shifted by ``noise n_2``
            radians, ``n_1, n_2`` standard normal.  ``0.01`` is 1 % on ``|K|``
            and 0.57 degrees on the loss angle.
        seed : int, optional
            Seed of :func:`numpy.random.default_rng`.
        """
        f = check("f_hz", f_hz, shape=(None,), nonnegative=True, where="StiffnessData.from_model")
        X = check("amplitudes_mm", amplitudes_mm, shape=(None,), positive=True, where="StiffnessData.from_model")
        noise = check("noise", noise, shape=(), nonnegative=True, where="StiffnessData.from_model")
        rng = np.random.default_rng(seed)
        ff, XX, KK = [], [], []
        for a in X:
            K = np.asarray(stiffness_of(f, float(a)), dtype=complex)
            if noise:
                K = K * np.exp(noise * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)))
            ff.append(f), XX.append(np.full(f.size, a)), KK.append(K)
        return cls(np.concatenate(ff), np.concatenate(XX), np.concatenate(KK))

    def write_csv(self, path, comment=None):
        """Deprecated: write the data with :func:`activemount.io.write_stiffness_data`.

        Parameters
        ----------
        path : str or Path
            The file to write (overwritten).
        comment : str, optional
            Provenance text written as ``#`` lines before the header.

        Returns
        -------
        Path
            The file written.
        """
        # The one import of the io layer from this module, at call time and for a deprecated method only
        # (tests/test_layering.py DEPRECATED_UPWARD_IMPORTS).
        from ..io.stiffness import write_stiffness_data

        warn_renamed("write_csv", "activemount.io.write_stiffness_data(path, data)", "StiffnessData", "method")
        return write_stiffness_data(path, self, comment=comment)
