"""Mode tracking by shape: each sampled mode is the nominal mode it resembles (mass-weighted MAC).

A named mode of a sweep (``z``, ``rz``, ``roll``, ...) is, without tracking,
the mode with the largest KED in that DOF (or the largest TRA share) *in each
design on its own*.  Two modes that are close and strongly coupled (the
shipped transverse system's bounce at 10.9 Hz is 71 % z and 19 % rz, its
yaw-bounce mode at 12.1 Hz 68 % rz and 18 % z) then trade labels between
samples although neither changes its character: the bounce "frequency" jumps
to the other mode's.

Tracking compares every sampled mode with the nominal system's modes by the **mass-weighted modal
assurance criterion** [Allemang1982] (weighted by the kinetic energy, so that it does not depend on
units or the reference point, and the MAC matrix of two systems with the same powertrain is doubly
stochastic), then assigns each nominal mode one sampled mode by the optimal one-to-one assignment
(``scipy.optimize.linear_sum_assignment`` on ``1 - MAC``, vectorised where the row maxima are
distinct).  An assigned pair with MAC below :data:`MAC_THRESHOLD` (0.5) is *unmatched* (above one half
a MAC is the unique largest of its row and column): it has no label and its quantities are NaN in that
design.  A tracked mode carries the nominal mode's label.  The nominal layout is expected to have
distinct modes (a repeated frequency has no defined shapes to track).  The derivation and the shipped
sweep's numbers: ``docs/theory.md#design-at-scale`` (section 14.1).
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from ..errors import ParameterError
from ..system.modes import ModeAssignmentWarning
from ..validation import check, check_choice
from .batch import MODE_NAMES, modes_batch

__all__ = ["MAC_THRESHOLD", "mass_mac", "assign_modes", "ModeReference", "ModeTracking"]

#: Smallest mass-weighted MAC of an assigned pair that counts as the same mode (see the module docstring).
MAC_THRESHOLD = 0.5
#: Relative frequency gap of two nominal modes below which they share an eigenspace to rounding (then their
#: shapes are an arbitrary basis of it and tracking them is arbitrary: a warning).
REPEATED_GAP = 1e-6


def mass_mac(M, reference, shapes):
    """Mass-weighted MAC between reference shapes and (stacks of) shapes.

    Parameters
    ----------
    M : array_like (ndof, ndof) or (N, ndof, ndof)
        Mass matrix (symmetric positive definite).
    reference : array_like (ndof, n_ref) or (N, ndof, n_ref)
        Reference shapes, one per column (real or complex).
    shapes : array_like (ndof, n) or (N, ndof, n)
        Shapes to compare, one per column (real or complex; for complex modes
        the displacement part of the eigenvector).

    Returns
    -------
    ndarray (n_ref, n) or (N, n_ref, n)
        ``|phi_r^H M psi_s|^2 / (Re(phi_r^H M phi_r) Re(psi_s^H M psi_s))``,
        between 0 and 1; NaN where a shape is not finite or vanishes.
    """
    M = np.asarray(M, float)
    ref = np.asarray(reference)
    phi = np.asarray(shapes)
    Mphi = np.matmul(M, phi)
    Mref = np.matmul(M, ref)
    cross = np.matmul(np.swapaxes(np.conj(ref), -1, -2), Mphi)
    e_ref = np.sum(np.real(np.conj(ref) * Mref), axis=-2)
    e_phi = np.sum(np.real(np.conj(phi) * Mphi), axis=-2)
    num = cross.real ** 2 + cross.imag ** 2 if np.iscomplexobj(cross) else cross * cross
    den = e_ref[..., :, None] * e_phi[..., None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)


def assign_modes(mac, threshold=MAC_THRESHOLD):
    """Optimal one-to-one assignment of shapes to reference shapes, per design, with a threshold.

    Maximises the sum of the MAC of the assigned pairs (``linear_sum_assignment``
    on ``1 - MAC``).  Where every reference mode's best match is a different
    shape, that choice is taken directly (it maximises every term, so it is an
    optimum); the other designs are solved one by one.

    Parameters
    ----------
    mac : array_like (N, n_ref, n)
        MAC of every reference mode (rows) with every shape (columns), ``n >= n_ref``;
        NaN counts as 0 (no resemblance).
    threshold : float
        Pairs with a MAC below it are unmatched.

    Returns
    -------
    index : ndarray (N, n_ref), int
        Column assigned to each reference mode, -1 when unmatched.
    pair_mac : ndarray (N, n_ref)
        MAC of each assigned pair (also of those below the threshold).
    """
    mac = np.nan_to_num(np.asarray(mac, float), nan=0.0)
    if mac.ndim != 3 or mac.shape[2] < mac.shape[1]:
        raise ParameterError(f"assign_modes: parameter 'mac' has shape {mac.shape}; expected (N, n_ref, n) with "
                             "n >= n_ref")
    threshold = check("threshold", threshold, shape=(), lower=0.0, upper=1.0, where="assign_modes")
    best = np.argmax(mac, axis=2)
    srt = np.sort(best, axis=1)
    collide = np.any(srt[:, 1:] == srt[:, :-1], axis=1)
    for i in np.flatnonzero(collide):  # two reference modes prefer one shape: the full assignment
        rows, cols = scipy.optimize.linear_sum_assignment(1.0 - mac[i])
        best[i, rows] = cols
    pair = np.take_along_axis(mac, best[:, :, None], axis=2)[:, :, 0]
    return np.where(pair >= threshold, best, -1), pair


@dataclass(frozen=True, eq=False)
class ModeTracking:
    """Which sampled mode is which nominal mode, in each of N designs (from :meth:`ModeReference.track`).

    Attributes
    ----------
    reference : ModeReference
        The nominal modes and their labels.
    index : ndarray (N, 6), int
        Sampled mode (column of the design's modes) of each nominal mode; -1 when unmatched.
    pair_mac : ndarray (N, 6)
        Mass-weighted MAC of each nominal mode with its assigned sampled mode.
    """

    reference: ModeReference
    index: np.ndarray
    pair_mac: np.ndarray

    @property
    def matched(self):
        """``(N, 6)`` bool: the nominal mode has a counterpart (MAC at or above the threshold)."""
        return self.index >= 0

    def mode_index(self, mode):
        """Sampled mode (N,) carrying a named mode's nominal label; -1 where it is unmatched.

        Parameters
        ----------
        mode : str
            One of :data:`~activemount.sweep.batch.MODE_NAMES`.

        Returns
        -------
        ndarray (N,), int
        """
        check_choice("mode", mode, MODE_NAMES)
        return self.index[:, self.reference.index[mode]]


@dataclass(frozen=True, eq=False)
class ModeReference:
    """The nominal modes that sampled modes are tracked against, and their labels.

    Attributes
    ----------
    shapes : ndarray (6, 6)
        Nominal mode shapes ``[dof, mode]`` (real or complex, as ``kind``).
    index : dict
        Mode name (:data:`~activemount.sweep.batch.MODE_NAMES`) -> nominal mode number: the
        nominal's own largest-KED (largest TRA share for ``roll``) label.
    frequency_hz : ndarray (6,)
        Nominal natural frequencies, Hz.
    kind : {"real", "complex"}
        The modes compared.
    threshold : float
        Smallest MAC of a matched pair (:data:`MAC_THRESHOLD`).
    """

    shapes: np.ndarray
    index: dict
    frequency_hz: np.ndarray
    kind: str
    threshold: float = MAC_THRESHOLD

    @classmethod
    def from_designs(cls, designs, kind="real", threshold=MAC_THRESHOLD):
        """The reference of a one-design :class:`~activemount.sweep.batch.BatchDesigns` (the nominal).

        Parameters
        ----------
        designs : BatchDesigns
            One design.
        kind : {"real", "complex"}
            Modes compared (the sweep's).
        threshold : float
            Smallest MAC of a matched pair, between 0 and 1.

        Returns
        -------
        ModeReference

        Raises
        ------
        ParameterError
            When the nominal has not six oscillatory modes (nothing to track against).
        """
        check_choice("kind", kind, ("real", "complex"))
        threshold = check("threshold", threshold, shape=(), lower=0.0, upper=1.0, where="mode tracking")
        if designs.n != 1:
            raise ParameterError(f"ModeReference: the nominal is one design, got {designs.n}")
        modes = modes_batch(designs=designs, kind=kind, shapes=True)
        if not modes.valid[0]:
            raise ParameterError(f"mode tracking: the nominal system has not six oscillatory {kind} modes, so there "
                                 "is nothing to track the samples' modes against; track_modes=False labels each "
                                 "design's modes by their largest KED")
        f = modes.natural_frequency_hz[0]
        close = np.flatnonzero(np.diff(f) <= REPEATED_GAP * f[-1])
        if close.size:
            j = int(close[0])
            warnings.warn(f"mode tracking: nominal modes {j + 1} and {j + 2} have the same frequency "
                          f"({f[j]:.6g} Hz, e.g. a symmetric layout): their shapes are any basis of one eigenspace, "
                          "so tracking them by shape is arbitrary and many samples may leave them unmatched; "
                          "track_modes=False labels each design's modes by their largest KED",
                          ModeAssignmentWarning, stacklevel=4)
        return cls(shapes=modes.shapes[0], index={m: int(modes.label_index(m)[0]) for m in MODE_NAMES},
                   frequency_hz=modes.natural_frequency_hz[0].copy(), kind=kind, threshold=float(threshold))

    def names(self, j):
        """The named modes that nominal mode ``j`` carries (e.g. ``["rx", "roll"]``), possibly none."""
        return [m for m in MODE_NAMES if self.index[m] == j]

    def label(self, j):
        """Text label of nominal mode ``j``: its names, or ``mode <j+1>``, with its frequency."""
        names = self.names(j)
        return f"{'/'.join(names) if names else f'mode {j + 1}'} ({self.frequency_hz[j]:.4g} Hz)"

    def track(self, designs, modes):
        """Tracking of the modes of N designs (with ``shapes``) against this reference.

        Parameters
        ----------
        designs : BatchDesigns
            The N designs (their mass matrix weights the MAC).
        modes : BatchModes
            Their modes, computed with ``shapes=True`` and this reference's ``kind``.

        Returns
        -------
        ModeTracking
        """
        if modes.shapes is None:
            raise ParameterError("mode tracking: the modes need their shapes (modes_batch(..., shapes=True))")
        if modes.kind != self.kind:
            raise ParameterError(f"mode tracking: {modes.kind} modes against a {self.kind} reference")
        index, pair = assign_modes(mass_mac(designs.mass_matrix(), self.shapes, modes.shapes), self.threshold)
        return ModeTracking(reference=self, index=index, pair_mac=pair)

    def apply(self, designs, modes):
        """``modes`` with their named modes tracked (``BatchModes.tracking`` set).

        Parameters
        ----------
        designs : BatchDesigns
            The N designs.
        modes : BatchModes
            Their modes with shapes.

        Returns
        -------
        BatchModes
            A copy whose ``frequency``, ``decoupling``, ``damping`` and
            ``tra_alignment_deg`` address the tracked modes (NaN where unmatched).
        """
        return dataclasses.replace(modes, tracking=self.track(designs, modes))
