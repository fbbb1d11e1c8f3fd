"""Eigensolutions, kinetic-energy distribution and decoupling metrics.

Real modes solve ``K phi = omega^2 M phi`` with constant rates.  Complex
modes are the eigenvalues of the first-order form: with realizable elements,
the eigenvalues of ``plant().A`` (non-proportional damping and the mounts'
internal states included); the structural modes are the eigenvectors whose
displacement part best matches the real modes (mass-weighted MAC, optimal
one-to-one assignment), and the remaining eigenvalues of ``A`` are the
mounts' internal (fluid) modes, reported separately.  With tabulated
elements (no realization), each structural mode is found by Newton's method
on the nonlinear eigenproblem ``D(lambda) v = 0``,
``D(lambda) = lambda^2 M + sum g K_e(lambda) g^T``, started from the
corresponding real mode, with ``K_e(lambda)`` the exact transfer function of
a realizable element and ``k(f) + lambda c(f)`` at ``f = |Im lambda| / 2 pi``
of a tabulated one (the iteration of "different k and c at each frequency").

Complex-mode KED: the time-averaged kinetic energy of the mode,
``KED_k = 100 Re(conj(phi_k) (M phi)_k) / Re(phi^H M phi)`` (percent; columns
sum to 100; equals the classical KED for a real shape).  KED, the TRA energy
share and the TRA angle are those of :mod:`activemount.system.metrics`,
shared with the batched engine.
"""

from __future__ import annotations

import copy
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.optimize

from ..deprecation import warn_renamed
from ..errors import ActiveMountWarning, NoRealModesError, NotRealizableError, SolverError
from ..results import Result, json_safe
from ..validation import check_choice
from .assembly import assemble
from .geometry import AXIS_NAMES
from .metrics import ked, shape_metrics, tra_share
from .support import require_supported

__all__ = ["ModeResult", "compute_modes", "ked", "response_decoupling", "DecouplingResult",
           "ModeAssignmentWarning", "ASSIGNMENT_MARGIN_WARN"]

#: Smallest mass-MAC margin (MAC to the assigned eigenvector less the runner-up's) below which
#: the split of the plant's eigenvalues into structural and mount-internal modes is called a
#: near-tie and a :class:`ModeAssignmentWarning` is issued.
ASSIGNMENT_MARGIN_WARN = 0.1


class ModeAssignmentWarning(ActiveMountWarning):
    """A structural mode's assignment to a plant eigenvector rests on a near-tie of the MAC."""


@dataclass
class ModeResult(Result):
    """Eigensolution of a mounting system (result protocol: ``summary()``, ``to_dict()``, ``plot()``).

    Attributes
    ----------
    kind : {"real", "complex"}
    eigenvalues : ndarray
        ``lambda`` (1/s); ``j omega`` for real modes.
    natural_frequency_hz : ndarray
        ``|lambda| / 2 pi``.
    damping_ratio : ndarray
        ``-Re lambda / |lambda|`` (0 for real modes).
    shapes : ndarray (ndof x nmodes)
        Mode shapes (mass-normalised for real modes, largest entry positive;
        complex modes scaled so that the largest entry is real and positive
        and ``Re(phi^H M phi) = 1``).
    ked : ndarray (ndof x nmodes)
        Kinetic-energy distribution, percent.
    dof_names : list of str
    dominant_dof : list of str
    tra_direction : ndarray (3,)
    tra_ked : ndarray
        Percent of each mode's kinetic energy in rotation about the TRA
        (inertia-orthogonal split of the rotation, so between 0 and 100).
    tra_angle_deg : ndarray
        Angle between each mode's principal rotation axis and the TRA.
    roll_mode : int
        Index of the mode with the largest ``tra_ked`` (the torque-roll mode).
    internal_eigenvalues : ndarray
        Eigenvalues of the plant that belong to the mounts' internal states.
    modal_damping_estimate : ndarray
        For real modes, ``phi^T C phi / (2 omega)`` with mass-normalised
        shapes (the proportional-damping estimate); NaN for complex modes.
    """

    kind: str
    eigenvalues: np.ndarray
    natural_frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    shapes: np.ndarray
    ked: np.ndarray
    dof_names: list
    tra_direction: np.ndarray
    tra_ked: np.ndarray
    tra_angle_deg: np.ndarray
    internal_eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    modal_damping_estimate: np.ndarray | None = None
    assignment_mac: np.ndarray | None = None
    """Complex modes from the plant: mass-MAC of each mode's eigenvector with its real mode (NaN for rigid modes)."""
    assignment_runner_up_mac: np.ndarray | None = None
    """Largest mass-MAC of the real mode with any other oscillatory eigenvector of the plant."""

    @property
    def assignment_margin(self):
        """``assignment_mac - assignment_runner_up_mac`` per mode (``None`` when not assigned by MAC)."""
        if self.assignment_mac is None:
            return None
        return self.assignment_mac - self.assignment_runner_up_mac

    @property
    def n_modes(self):
        return self.natural_frequency_hz.size

    @property
    def dominant_dof(self):
        """Name of the DOF with the largest KED in each mode."""
        return [self.dof_names[i] for i in np.argmax(self.ked, axis=0)]

    @property
    def decoupling_index(self):
        """KED-based decoupling index per mode: the KED (percent) of its dominant DOF."""
        return np.max(self.ked, axis=0)

    @property
    def roll_mode(self):
        """Index of the torque-roll mode (largest kinetic-energy share about the TRA)."""
        return int(np.argmax(self.tra_ked))

    @property
    def tra_alignment_deg(self):
        """Angle between the roll mode's rotation axis and the TRA, degrees."""
        return float(self.tra_angle_deg[self.roll_mode])

    @property
    def internal_frequency_hz(self):
        """Natural frequencies of the mounts' internal modes, Hz, ascending."""
        return np.sort(np.abs(self.internal_eigenvalues) / (2 * np.pi))

    @property
    def internal_damping_ratio(self):
        """Damping ratios of the internal modes, in the order of :attr:`internal_frequency_hz`."""
        lam = self.internal_eigenvalues[np.argsort(np.abs(self.internal_eigenvalues))]
        return -lam.real / np.maximum(np.abs(lam), 1e-300)

    def table(self):
        """Deprecated name of :meth:`summary`."""
        warn_renamed("table()", "summary()", "ModeResult", "method", stacklevel=3)
        return self.summary()

    def _display_facts(self):
        """Number and kind of modes, their frequency range (Hz) and the roll mode."""
        f = self.natural_frequency_hz
        if f.size == 0:
            return [("modes", f"0 {self.kind}")]
        r = self.roll_mode
        return [("modes", f"{f.size} {self.kind}"), ("f", f"{f.min():.4g}-{f.max():.4g} Hz"),
                ("roll mode", f"{r + 1} at {f[r]:.4g} Hz")]

    def summary(self):
        """Mode table as text: frequency, damping, dominant DOF, KED per DOF, TRA, internal modes."""
        names = self.dof_names
        head = f"{'mode':>4} {'f (Hz)':>9} {'zeta':>7} {'dominant':>9} {'decoupl.':>8} {'TRA %':>6} " + \
            " ".join(f"{n:>6}" for n in names)
        lines = [head, "-" * len(head)]
        for r in range(self.n_modes):
            lines.append(
                f"{r + 1:4d} {self.natural_frequency_hz[r]:9.3f} {self.damping_ratio[r]:7.4f} "
                f"{self.dominant_dof[r]:>9} {self.decoupling_index[r]:7.1f}% {self.tra_ked[r]:6.1f} "
                + " ".join(f"{v:6.1f}" for v in self.ked[:, r])
            )
        a = self.tra_direction
        lines.append("")
        lines.append(f"TRA direction: [{a[0]:.4f}, {a[1]:.4f}, {a[2]:.4f}]; roll mode {self.roll_mode + 1} "
                     f"at {self.natural_frequency_hz[self.roll_mode]:.3f} Hz, {self.tra_ked[self.roll_mode]:.1f}% "
                     f"of its kinetic energy about the TRA, axis {self.tra_alignment_deg:.1f} deg from the TRA")
        if self.assignment_mac is not None:
            m = self.assignment_margin
            lines.append("assignment (mass-MAC to the real mode / runner-up eigenvector / margin): " + "; ".join(
                f"{r + 1}: {self.assignment_mac[r]:.3f} / {self.assignment_runner_up_mac[r]:.3f} / {m[r]:.3f}"
                for r in range(self.n_modes) if np.isfinite(m[r])))
            small = [r + 1 for r in range(self.n_modes) if np.isfinite(m[r]) and m[r] < ASSIGNMENT_MARGIN_WARN]
            if small:
                lines.append(f"NEAR-TIE: modes {', '.join(map(str, small))} are assigned with a MAC margin below "
                             f"{ASSIGNMENT_MARGIN_WARN:g}; their split from the mount-internal modes is uncertain")
        if self.internal_eigenvalues.size:
            lines.append("mount internal modes: " + ", ".join(
                f"{f:.2f} Hz (zeta {z:.3f})" for f, z in zip(self.internal_frequency_hz, self.internal_damping_ratio)))
        return "\n".join(lines)

    def to_dict(self):
        """Everything the summary shows, as JSON data (modes sorted by natural frequency).

        Keys: ``kind``, ``dof_names``, ``modes`` (per mode: ``natural_frequency_hz``,
        ``damping_ratio``, ``dominant_dof``, ``decoupling_percent``,
        ``tra_kinetic_energy_percent``, ``tra_angle_deg``, ``kinetic_energy_percent``
        per DOF), ``tra_direction``, ``roll_mode`` (1-based number),
        ``roll_frequency_hz``, ``tra_alignment_deg``, ``internal_modes``
        (``natural_frequency_hz``, ``damping_ratio``); complex modes from the plant also give per
        mode ``assignment_mac``, ``assignment_runner_up_mac`` and ``assignment_margin`` (the
        mass-MAC of the assigned eigenvector, of the best other one, and their difference;
        ``None`` for rigid modes), and ``assignment_margin_threshold``.
        """
        r0 = self.roll_mode
        return json_safe(dict(
            kind=self.kind,
            dof_names=list(self.dof_names),
            modes=[dict(natural_frequency_hz=self.natural_frequency_hz[r], damping_ratio=self.damping_ratio[r],
                        dominant_dof=self.dominant_dof[r], decoupling_percent=self.decoupling_index[r],
                        tra_kinetic_energy_percent=self.tra_ked[r], tra_angle_deg=self.tra_angle_deg[r],
                        kinetic_energy_percent={n: self.ked[i, r] for i, n in enumerate(self.dof_names)},
                        **({} if self.assignment_mac is None else dict(
                            assignment_mac=self.assignment_mac[r],
                            assignment_runner_up_mac=self.assignment_runner_up_mac[r],
                            assignment_margin=self.assignment_margin[r])))
                   for r in range(self.n_modes)],
            assignment_margin_threshold=ASSIGNMENT_MARGIN_WARN,
            tra_direction=self.tra_direction,
            roll_mode=r0 + 1,
            roll_frequency_hz=self.natural_frequency_hz[r0],
            tra_alignment_deg=self.tra_alignment_deg,
            internal_modes=[dict(natural_frequency_hz=f, damping_ratio=z)
                            for f, z in zip(self.internal_frequency_hz, self.internal_damping_ratio)],
        ))

    def plot(self, style="heatmap", ax=None):
        """KED as a heat map (``style="heatmap"``) or stacked bars (``"bars"``)."""
        from ..plotting.modes import plot_ked

        return plot_ked(self, style=style, ax=ax)


def _finish(system, kind, lam, shapes, M, internal=None, damping_est=None, assignment=None):
    order = np.argsort(np.abs(lam))
    lam, shapes = lam[order], shapes[:, order]
    if damping_est is not None:
        damping_est = damping_est[order]
    mac_a = mac_b = None
    if assignment is not None:
        mac_a, mac_b = assignment[0][order], assignment[1][order]
    fn = np.abs(lam) / (2 * np.pi)
    zeta = np.where(np.abs(lam) > 0, -np.real(lam) / np.maximum(np.abs(lam), 1e-300), 0.0) + 0.0
    a = system.tra_direction
    met = shape_metrics(M, shapes, a)
    return ModeResult(kind=kind, eigenvalues=lam, natural_frequency_hz=fn, damping_ratio=zeta, shapes=shapes,
                      ked=met.ked, dof_names=system.dof_names, tra_direction=a, tra_ked=met.tra_share,
                      tra_angle_deg=met.tra_angle_deg,
                      internal_eigenvalues=np.zeros(0, complex) if internal is None else internal,
                      modal_damping_estimate=damping_est, assignment_mac=mac_a, assignment_runner_up_mac=mac_b)


def real_modes(system, f_hz=None):
    """Undamped modes with constant rates at ``f_hz`` (static rates by default)."""
    return copy.deepcopy(_real_modes_kept(system, f_hz))


#: Real-mode solutions kept per system (they start every complex-mode solve; the system is frozen).
_KEPT_REAL_MODES = 4


def _real_modes_kept(system, f_hz):
    """The real modes at ``f_hz``, solved once per system and frequency (do not modify the result)."""
    kept = system.__dict__.setdefault("_real_modes_kept", {})
    key = None if f_hz is None else float(f_hz)
    if key not in kept:
        if len(kept) >= _KEPT_REAL_MODES:
            kept.pop(next(iter(kept)))
        kept[key] = _solve_real_modes(system, f_hz)
    return kept[key]


def _solve_real_modes(system, f_hz):
    M, K, C = system.matrices(f_hz)
    w2, phi = scipy.linalg.eigh(K, M)
    scale = max(np.max(np.abs(w2)), 1e-300)
    w2 = np.where(np.abs(w2) < 1e-12 * scale, 0.0, w2)
    if np.any(w2 < 0):
        raise _no_real_modes(system, f_hz, w2.min())
    w = np.sqrt(w2)
    # Mass-normalised shapes; sign such that the largest entry is positive.
    for r in range(phi.shape[1]):
        i = np.argmax(np.abs(phi[:, r]))
        phi[:, r] *= np.sign(phi[i, r])
    zest = np.array([phi[:, r] @ C @ phi[:, r] / (2 * w[r]) if w[r] > 0 else np.nan for r in range(w.size)])
    return _finish(system, "real", 1j * w, phi.astype(float), M, damping_est=zest)


def _no_real_modes(system, f_hz, w2_min):
    """The :class:`NoRealModesError` of a constant-rate stiffness matrix with a negative eigenvalue."""
    k, _ = system.element_rates(f_hz)
    at = "with static rates" if f_hz is None else f"at {float(f_hz):.6g} Hz"
    neg = [(m.name, AXIS_NAMES[a], e, k[i]) for i, (m, a, e) in enumerate(system._layout["items"]) if k[i] < 0]
    what = "; ".join(f"mount {mn} axis {ax} ({getattr(e, 'model', type(e).__name__)}) has storage stiffness "
                     f"Re K = {ki:.4g} N/m" for mn, ax, e, ki in neg)
    why = (f"{what} < 0" if neg else "no element's storage stiffness is negative, but the assembled stiffness "
           "matrix is not positive semi-definite")
    return NoRealModesError(
        f"{system.name}: no real modes {at}: {why}, so the constant-rate stiffness matrix has a negative "
        f"eigenvalue ({w2_min:.3g} s^-2 with M) and a mode would have an imaginary frequency; the complex modes "
        "(modes('complex'), every element's full K(s)) exist")


def _element_stiffness_at(system, s, exact):
    """K_e(s) for every element: exact transfer or k(f) + s c(f) at f = |Im s| / 2 pi."""
    out = np.empty(len(system.elements), dtype=complex)
    for i, (e, blk) in enumerate(zip(system.elements, exact)):
        if blk is not None:
            A, B, C, D = blk
            if A.shape[0]:
                X = np.linalg.solve(s * np.eye(A.shape[0]) - A, B)
                H = C @ X + D
            else:
                H = D
            out[i] = H[0, 0] + s * H[0, 1]
        else:
            f = abs(s.imag) / (2 * np.pi)
            k, c = e.rates(f)
            out[i] = k + s * c
    return out


def _element_blocks(system):
    """``(A, B, C, D)`` of every element's ``[x, x_dot] -> F_T`` path (``None`` without a realization).

    Taken from the blocks the system builds once and keeps (:meth:`MountingSystem._element_blocks`).
    """
    return [None if isinstance(b, NotRealizableError) else (b[0], b[1][:, :2], b[2][:1], b[3][:1, :2])
            for b in system._element_blocks()]


def _newton_mode(system, lam0, v0, blocks, M, Gt, Kb, Cb, maxit=60):
    """Newton on D(lambda) v = 0, c^H v = 1 (c = starting shape)."""
    n = M.shape[0]
    c = v0 / np.linalg.norm(v0)
    v = v0 / (np.conj(c) @ v0)
    lam = complex(lam0)

    def Dmat(s):
        Ke = _element_stiffness_at(system, s, blocks)
        return s * s * M + s * Cb + Kb + assemble(Gt, Ke)

    for _ in range(maxit):
        D = Dmat(lam)
        h = 1e-7 * max(abs(lam), 1.0)
        dD = (Dmat(lam + h) - Dmat(lam - h)) / (2 * h)
        J = np.zeros((n + 1, n + 1), dtype=complex)
        J[:n, :n] = D
        J[:n, n] = dD @ v
        J[n, :n] = np.conj(c)
        r = np.concatenate([D @ v, [np.conj(c) @ v - 1]])
        step = np.linalg.solve(J, -r)
        v = v + step[:n]
        lam = lam + step[n]
        if abs(step[n]) <= 1e-13 * max(abs(lam), 1.0) and np.linalg.norm(step[:n]) <= 1e-10 * np.linalg.norm(v):
            return lam, v
    raise SolverError(f"complex mode did not converge from {abs(lam0) / (2 * np.pi):.3f} Hz")


def _mac(M, phi, Q):
    """Mass-weighted modal assurance criterion between real shapes and complex vectors."""
    num = np.abs(phi.T @ M @ Q) ** 2
    den = np.einsum("ir,ij,jr->r", phi, M, phi)[:, None] * np.real(np.einsum("ir,ij,jr->r", Q.conj(), M, Q))[None, :]
    return num / np.maximum(den, 1e-300)


def complex_modes(system, f_hz=None):
    """Complex modes (first-order form, non-proportional damping, mount internal states).

    With realizable elements: all eigenvalues of ``plant().A``; the structural
    modes are those whose displacement part best matches (mass-weighted MAC,
    optimal one-to-one assignment) the real modes, the rest are reported as
    mount internal modes.  Otherwise: Newton on ``D(lambda) v = 0`` from each
    real mode, element rates taken at the current frequency.
    """
    real = _real_modes_kept(system, f_hz)
    M = system.mass_matrix()
    n = M.shape[0]
    blocks = _element_blocks(system)
    rigid = np.abs(real.eigenvalues) == 0
    lams = np.zeros(real.n_modes, dtype=complex)
    vecs = real.shapes.astype(complex).copy()
    internal = None
    assignment = None
    if all(b is not None for b in blocks):
        P = system.plant()
        A = np.asarray(P.A)
        ev, V = np.linalg.eig(A)
        if list(P.state_labels[:n]) != [f"body_{d}" for d in system.dof_names]:
            raise SolverError("unexpected state order in the plant: body coordinates must come first")
        scale = max(np.max(np.abs(ev)), 1.0)
        osc = np.flatnonzero((ev.imag > 0) | ((ev.imag == 0) & (np.abs(ev) > 1e-9 * scale)))
        flex = np.flatnonzero(~rigid)
        mac = _mac(M, real.shapes[:, flex], V[:n, osc])
        # A pair of real eigenvalues (overdamped) cannot be a mode of a lightly damped mount system;
        # prefer oscillatory ones through the MAC and the assignment.
        rows, cols = scipy.optimize.linear_sum_assignment(-mac)
        if rows.size < flex.size:
            raise SolverError("fewer plant eigenvalues than structural modes")
        taken = set()
        assignment = (np.full(real.n_modes, np.nan), np.full(real.n_modes, np.nan))
        for r, c in zip(rows, cols):
            j = osc[c]
            lams[flex[r]] = ev[j]
            vecs[:, flex[r]] = V[:n, j]
            taken.add(j)
            # the assignment's margin: this eigenvector's MAC against the best other candidate's
            others = np.delete(mac[r], c)
            assignment[0][flex[r]] = mac[r, c]
            assignment[1][flex[r]] = others.max() if others.size else 0.0
        margin = assignment[0] - assignment[1]
        small = np.flatnonzero(np.isfinite(margin) & (margin < ASSIGNMENT_MARGIN_WARN))
        if small.size:
            r = int(small[np.argmin(margin[small])])
            warnings.warn(
                f"{system.name or 'system'}: the structural mode from the real mode at "
                f"{abs(real.eigenvalues[r]) / (2 * np.pi):.3f} Hz matches its plant eigenvector with mass-MAC "
                f"{assignment[0][r]:.3f} and another eigenvector with {assignment[1][r]:.3f} (margin "
                f"{margin[r]:.3f} < {ASSIGNMENT_MARGIN_WARN:g}): the split into structural and mount-internal "
                "modes is a near-tie; check the internal modes", ModeAssignmentWarning, stacklevel=4)
        rest = np.array([ev[j] for j in osc if j not in taken])
        internal = rest[rest.imag >= 0] if rest.size else np.zeros(0, complex)
    else:
        Gt = system.connectivity.T
        Kb, Cb = system._base_matrices()
        zest = np.nan_to_num(real.modal_damping_estimate, nan=0.0)
        for r in np.flatnonzero(~rigid):
            w = abs(real.eigenvalues[r])
            z = min(zest[r], 0.9)
            lam, v = _newton_mode(system, complex(-z * w, w * np.sqrt(1 - z * z)), vecs[:, r], blocks, M, Gt, Kb, Cb)
            if lam.imag < 0:
                lam, v = np.conj(lam), np.conj(v)
            lams[r], vecs[:, r] = lam, v
        nz = lams[~rigid]
        if np.unique(np.round(nz / max(np.abs(nz).max(), 1.0), 9)).size < nz.size:
            raise SolverError("two real modes converged to the same complex mode; the mode tracking failed")
    # Scale shapes: largest entry real and positive, unit modal mass.
    for r in range(vecs.shape[1]):
        i = np.argmax(np.abs(vecs[:, r]))
        vecs[:, r] *= np.exp(-1j * np.angle(vecs[i, r]))
        vecs[:, r] /= np.sqrt(max(np.real(np.conj(vecs[:, r]) @ M @ vecs[:, r]), 1e-300))
    return _finish(system, "complex", lams, vecs, M, internal=internal, assignment=assignment)


def compute_modes(system, kind="complex", f_hz=None):
    """Eigensolutions of a mounting system.

    Parameters
    ----------
    system : MountingSystem
    kind : {"complex", "real"}
        ``"real"``: undamped, ``K`` and ``M`` only.  ``"complex"``: first-order
        form with damping and mount dynamics.
    f_hz : float, optional
        Frequency (Hz) of the element rates for the constant-rate matrices
        (real modes, and the start of the complex ones); default: static rates.

    Returns
    -------
    ModeResult

    Raises
    ------
    FreeBodyError
        When the mounts leave the powertrain free in some direction
        (:func:`activemount.system.support.require_supported`).
    """
    check_choice("kind", kind, ("complex", "real"))
    require_supported(system, f"{kind} modes")  # a free body's 0 Hz "modes" are not results
    if kind == "real":
        return real_modes(system, f_hz)
    return complex_modes(system, f_hz)


@dataclass
class DecouplingResult(Result):
    """Response-based decoupling under torque excitation.

    Attributes
    ----------
    f_hz : ndarray
        Frequencies, Hz.
    tra_share : ndarray
        Percent of the (time-averaged) kinetic energy of the torque response
        in rotation about the TRA, per frequency.
    ked : ndarray (6 x n_freq)
        KED of the response, percent, per DOF.
    dof_names : list of str
        Names of the six DOFs, the rows of ``ked``.
    """

    f_hz: np.ndarray
    tra_share: np.ndarray
    ked: np.ndarray
    dof_names: list

    @property
    def frequency_hz(self):
        """Deprecated name of :attr:`f_hz`."""
        warn_renamed("frequency_hz", "f_hz", "DecouplingResult", "attribute", stacklevel=3)
        return self.f_hz

    def summary(self):
        """Band, and the least and largest share of the response in roll about the TRA."""
        i, j = int(np.argmin(self.tra_share)), int(np.argmax(self.tra_share))
        return (f"torque response {self.f_hz[0]:g}-{self.f_hz[-1]:g} Hz: roll about the TRA carries "
                f"{self.tra_share[i]:.1f}% (at {self.f_hz[i]:.2f} Hz) to {self.tra_share[j]:.1f}% "
                f"(at {self.f_hz[j]:.2f} Hz) of the kinetic energy")

    def to_dict(self):
        """``f_hz``, ``tra_share_percent`` and ``kinetic_energy_percent`` per DOF, as JSON data."""
        return json_safe(dict(f_hz=self.f_hz, tra_share_percent=self.tra_share,
                              kinetic_energy_percent={n: self.ked[i] for i, n in enumerate(self.dof_names)}))

    def plot(self, ax=None):
        """TRA share of the response against frequency."""
        from ..plotting.modes import plot_decoupling

        return plot_decoupling(self, ax=ax)


def response_decoupling(system, f_hz, method="direct"):
    """Share of the torque response in roll about the TRA versus frequency.

    A fully decoupled roll response has 100 % of its kinetic energy in
    rotation about the torque roll axis.

    Parameters
    ----------
    system : MountingSystem
        The system; its plant input ``T`` is the torque about the crank axis (N m).
    f_hz : array_like
        Frequencies, Hz, shape ``(n,)``.
    method : {"direct", "statespace"}
        How the FRF is computed (:meth:`MountingSystem.frf`).

    Returns
    -------
    DecouplingResult
        TRA share (percent) and KED per DOF (percent) of the response, per frequency.
    """
    frd = system.frf(f_hz, outputs=system.dof_names, inputs=["T"], method=method)
    Q = np.asarray(frd.frdata)[:, 0, :]  # (ndof, nf)
    M = system.mass_matrix()
    return DecouplingResult(f_hz=np.asarray(frd.omega) / (2 * np.pi),
                            tra_share=tra_share(M, Q, system.tra_direction), ked=ked(M, Q),
                            dof_names=system.dof_names)
