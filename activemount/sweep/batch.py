"""Vectorised engine: ``M, K, C``, eigensolutions with KED, and direct-inversion FRFs for N designs at once.

A *design* is one constant-rate (Voigt) mounting system on a rigid base: the
powertrain (mass, inertia, CG, crank axis) and, per mount, a position, an
orientation (Euler "xyz" extrinsic angles, degrees) and rates along the local
axes ``p, q, r``.  N designs are held as arrays of shape ``(N, n_mounts, 3)``
and every step is a stacked numpy operation (no Python loop over designs):

* assembly: ``g_ia = [R_i[:, a]; r_i x R_i[:, a]]`` (``T^T R[:, a]`` with
  ``T = [I, -[r]x]``), ``K = G diag(k) G^T``, ``C = G diag(c) G^T``, by the
  functions of :mod:`activemount.system.geometry` and
  :mod:`activemount.system.assembly` that the single-design model uses;
* real modes: ``K phi = omega^2 M phi`` through the Cholesky factor of ``M``
  (``L^-1 K L^-T`` is symmetric: one stacked ``eigh``), mass-normalised;
* complex modes: stacked ``eig`` of the 12x12 first-order matrix
  ``[[0, I], [-M^-1 K, -M^-1 C]]``, the six eigenvalues with positive
  imaginary part, sorted by ``|lambda|``;
* KED, torque-roll-axis share and angle by :mod:`activemount.system.metrics`,
  as in :mod:`activemount.system.modes` (so results equal
  :meth:`MountingSystem.modes` of the same Voigt system); only the
  eigen-solver drivers differ;
* FRFs per unit torque by direct inversion ``[K + j omega C - omega^2 M] Q = f_T``.

BLAS runs single-threaded inside these functions (``threadpoolctl``): the
matrices are 6x6 and 12x12, too small for BLAS threads to pay for their
synchronisation, which slows stacked small products down (as in
:mod:`activemount.system.frf`; docs/theory.md#numerics, item 6).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field

import numpy as np
import threadpoolctl

from ..errors import ParameterError, ShapeError
from ..system.assembly import STANDARD_GRAVITY, assemble, reaction_wrench, rigid_mass_matrix, static_deflection
from ..system.geometry import DOF_NAMES, connectivity, rotation_matrix, tra_direction
from ..system.metrics import shape_metrics
from ..validation import check, check_choice

__all__ = [
    "BatchDesigns",
    "BatchModes",
    "BatchFRF",
    "designs_from_system",
    "rotation_matrices",
    "assemble_batch",
    "modes_batch",
    "frf_batch",
    "static_deflection_batch",
    "single_threaded_blas",
    "MODES_BLOCK",
]

#: Names of the modes that quantities can address: the six DOFs (the mode with the largest KED in
#: that DOF) and "roll" (the mode with the largest kinetic-energy share about the TRA).
MODE_NAMES = DOF_NAMES + ("roll",)


@functools.lru_cache(maxsize=1)
def _blas_controller():
    return threadpoolctl.ThreadpoolController()


def single_threaded_blas():
    """Context manager limiting BLAS to one thread (tiny stacked matrices run faster so).

    Returns
    -------
    threadpoolctl context manager
        Use as ``with single_threaded_blas(): ...``; the previous thread
        limits are restored on exit.
    """
    return _blas_controller().limit(limits=1, user_api="blas")


# ----------------------------------------------------------------------------- designs
@dataclass(frozen=True, eq=False)
class BatchDesigns:
    """N constant-rate designs of one powertrain (arrays, validated once).

    Attributes
    ----------
    mass : float or ndarray (N,)
        Powertrain mass, kg.
    inertia : ndarray (3, 3) or (N, 3, 3)
        Inertia tensor about the CG, kg m^2.
    positions : ndarray (N, n_mounts, 3)
        Elastic centres in the reference frame, m.
    orientations_deg : ndarray (N, n_mounts, 3)
        Euler "xyz" (extrinsic) angles of the mounts' local axes, degrees.
    stiffness : ndarray (N, n_mounts, 3)
        Rates along local p, q, r, N/m (>= 0).
    damping : ndarray (N, n_mounts, 3)
        Viscous rates along local p, q, r, N s/m (>= 0).
    cg : ndarray (3,)
        CG in the reference frame, m (positions are taken relative to it).
    crank_axis : ndarray (3,)
        Unit crankshaft (torque) axis.
    mount_names : tuple of str
    """

    mass: object
    inertia: np.ndarray
    positions: np.ndarray
    orientations_deg: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    cg: np.ndarray
    crank_axis: np.ndarray
    mount_names: tuple

    @property
    def n(self):
        """Number of designs."""
        return self.positions.shape[0]

    @property
    def n_mounts(self):
        return self.positions.shape[1]

    @property
    def shared_mass(self):
        """True when every design has the same mass matrix (scalar mass, one inertia tensor)."""
        return np.ndim(self.mass) == 0 and self.inertia.ndim == 2

    def mass_matrix(self):
        """``blkdiag(m I_3, I)``: (6, 6) when shared, else (N, 6, 6)."""
        return rigid_mass_matrix(self.mass, self.inertia)

    def tra_direction(self):
        """Unit TRA direction(s): (3,) for one inertia tensor, else (N, 3)."""
        return tra_direction(self.inertia, self.crank_axis)

    def take(self, index):
        """The designs at ``index`` (slice or integer array) as a new :class:`BatchDesigns`."""
        mass = self.mass if np.ndim(self.mass) == 0 else np.asarray(self.mass)[index]
        inertia = self.inertia if self.inertia.ndim == 2 else self.inertia[index]
        return BatchDesigns(mass=mass, inertia=inertia, positions=self.positions[index],
                            orientations_deg=self.orientations_deg[index], stiffness=self.stiffness[index],
                            damping=self.damping[index], cg=self.cg, crank_axis=self.crank_axis,
                            mount_names=self.mount_names)


def make_designs(mass, inertia, positions, orientations_deg, stiffness, damping, cg=None, crank_axis=None,
                 mount_names=None, where="modes_batch"):
    """Validate and broadcast design arrays into a :class:`BatchDesigns`.

    ``positions`` sets N and the number of mounts; the other per-mount arrays
    may be ``(n_mounts, 3)`` (shared by all designs) or ``(N, n_mounts, 3)``.
    """
    pos = check("positions", positions, shape=(None, None, 3), where=where)
    n, nm = pos.shape[:2]
    if n == 0 or nm == 0:
        raise ShapeError(f"{where}: parameter 'positions' violates the rule: at least one design and one mount "
                         f"are required, got shape {pos.shape}")

    def per_mount(name, value, **rules):
        arr = check(name, value, where=where, **rules)
        if arr.shape not in ((nm, 3), (n, nm, 3)):
            raise ShapeError(f"{where}: parameter '{name}' violates the rule: must have shape ({n}, {nm}, 3) or "
                             f"({nm}, 3) like 'positions', got shape {arr.shape}")
        return np.broadcast_to(arr, (n, nm, 3))

    ori = per_mount("orientations_deg", orientations_deg)
    k = per_mount("stiffness", stiffness, nonnegative=True)
    c = per_mount("damping", damping, nonnegative=True)
    m = check("mass", mass, positive=True, where=where)
    if np.ndim(m) not in (0, 1) or (np.ndim(m) == 1 and m.shape != (n,)):
        raise ShapeError(f"{where}: parameter 'mass' violates the rule: must be a scalar or shape ({n},), "
                         f"got shape {np.shape(m)}")
    inertia = np.asarray(check("inertia", inertia, where=where), float)
    if inertia.shape == (3, 3):
        inertia = check("inertia", inertia, positive_definite=True, where=where)
        inertia = 0.5 * (inertia + inertia.T)
    elif inertia.shape == (n, 3, 3):
        inertia = 0.5 * (inertia + inertia.transpose(0, 2, 1))
        try:
            np.linalg.cholesky(inertia)
        except np.linalg.LinAlgError:
            raise ParameterError(f"{where}: parameter 'inertia' violates the rule: every tensor must be "
                                 "symmetric positive definite") from None
    else:
        raise ShapeError(f"{where}: parameter 'inertia' violates the rule: must have shape (3, 3) or ({n}, 3, 3), "
                         f"got shape {inertia.shape}")
    cg = np.zeros(3) if cg is None else check("cg", cg, shape=(3,), where=where)
    axis = np.array([1.0, 0.0, 0.0]) if crank_axis is None else check("crank_axis", crank_axis, shape=(3,),
                                                                      where=where)
    if not np.linalg.norm(axis) > 0:
        raise ParameterError(f"{where}: parameter 'crank_axis' = {axis.tolist()} violates the rule: "
                             "must have non-zero length")
    names = tuple(mount_names) if mount_names is not None else tuple(f"m{i}" for i in range(nm))
    if len(names) != nm:
        raise ShapeError(f"{where}: parameter 'mount_names' violates the rule: one name per mount ({nm})")
    return BatchDesigns(mass=m, inertia=inertia, positions=pos, orientations_deg=ori, stiffness=k, damping=c,
                        cg=cg, crank_axis=axis / np.linalg.norm(axis), mount_names=names)


def designs_from_system(system, n=1, f_hz=None):
    """Constant-rate arrays of a :class:`~activemount.system.MountingSystem`, repeated ``n`` times.

    Every element enters with its rates at ``f_hz`` (static rates by default), as in
    :meth:`MountingSystem.matrices`; a hydraulic or tabulated element therefore becomes the
    Voigt element of those rates.

    Parameters
    ----------
    system : MountingSystem
        The layout (rigid base).
    n : int
        Number of identical copies (>= 1), e.g. the nominal of a sweep.
    f_hz : float, optional
        Frequency (Hz) at which the element rates are taken; ``None`` for the static rates.

    Returns
    -------
    BatchDesigns
        ``n`` designs: positions, orientations and rates of shape ``(n, n_mounts, 3)``.

    Raises
    ------
    ParameterError
        For a compliant base (the batched engine models a rigid base only).
    """
    if any(m.base is not None for m in system.mounts):
        raise ParameterError(f"system {system.name!r}: the batched engine models a rigid base only; mounts "
                             f"{', '.join(m.name for m in system.mounts if m.base is not None)} have a compliant base")
    n = check("n", n, integer=True, lower=1)
    k, c = system.element_rates(f_hz)
    nm = len(system.mounts)
    pos = np.array([m.position for m in system.mounts])
    ori = np.array([m.orientation_deg for m in system.mounts])
    pt = system.powertrain
    tile = lambda a: np.broadcast_to(a, (n, nm, 3)).copy()  # noqa: E731
    return make_designs(pt.mass, pt.inertia, tile(pos), tile(ori), tile(k.reshape(nm, 3)), tile(c.reshape(nm, 3)),
                        cg=pt.cg, crank_axis=pt.crank_axis, mount_names=[m.name for m in system.mounts],
                        where=f"system {system.name!r}")


# ----------------------------------------------------------------------------- assembly
#: Local-axis matrices from Euler "xyz" angles, any leading shape (the shared closed form).
rotation_matrices = rotation_matrix


def connectivity_batch(designs):
    """``G^T`` of every design, shape (N, n_elements, 6): row ``3 i + a`` is ``[R_i[:, a], r_i x R_i[:, a]]``."""
    return connectivity(rotation_matrix(designs.orientations_deg), designs.positions - designs.cg)


def _stiffness_damping(designs, Gt):
    """``K`` and ``C`` (N, 6, 6) of every design from its connectivity."""
    n = designs.n
    return assemble(Gt, designs.stiffness.reshape(n, -1)), assemble(Gt, designs.damping.reshape(n, -1))


def assemble_batch(designs=None, **arrays):
    """Mass, stiffness and damping matrices of N designs.

    Parameters
    ----------
    designs : BatchDesigns, optional
        Or the arrays of :func:`modes_batch` as keywords (``mass, inertia,
        positions, orientations_deg, stiffness, damping[, cg, crank_axis]``).

    Returns
    -------
    M : ndarray (6, 6) or (N, 6, 6)
        Shared when every design has the same powertrain.
    K, C : ndarray (N, 6, 6)
    """
    d = designs if designs is not None else make_designs(where="assemble_batch", **arrays)
    with single_threaded_blas():
        return (d.mass_matrix(),) + _stiffness_damping(d, connectivity_batch(d))


# ----------------------------------------------------------------------------- modes
@dataclass
class BatchModes:
    """Eigensolutions of N designs (modes sorted by natural frequency in each design).

    Iterating gives ``natural_frequency_hz, damping_ratio, ked`` (so
    ``fn, zeta, ked = modes_batch(...)`` works).

    Attributes
    ----------
    kind : {"complex", "real"}
    eigenvalues : ndarray (N, 6), complex
        ``lambda`` (1/s); ``j omega`` for real modes.
    natural_frequency_hz : ndarray (N, 6)
    damping_ratio : ndarray (N, 6)
        ``-Re lambda / |lambda|``; 0 for real modes.
    ked : ndarray (N, 6, 6)
        Kinetic-energy distribution, percent, ``[design, dof, mode]`` (the single path's DOF x mode).
    tra_ked : ndarray (N, 6)
        Percent of each mode's kinetic energy in rotation about the TRA.
    tra_angle_deg : ndarray (N, 6)
        Angle between each mode's principal rotation axis and the TRA.
    valid : ndarray (N,), bool
        False for a design without six oscillatory modes (a free DOF, an
        overdamped mode); its rows are NaN.
    shapes : ndarray (N, 6, 6) or None
        Mode shapes ``[design, dof, mode]`` when asked for: mass-normalised,
        largest entry real and positive (the single path's scaling).
    modal_damping_estimate : ndarray (N, 6) or None
        Real modes: ``phi^T C phi / (2 omega)``.
    dof_names : tuple of str
        Names of the six DOFs, the ``dof`` axis of ``ked`` and ``shapes``.
    tracking : ModeTracking or None
        When set (:meth:`activemount.sweep.tracking.ModeReference.apply`), a named mode is the
        sampled mode tracked by shape to the nominal mode of that name (:meth:`mode_index`),
        not the design's own largest-KED mode (:meth:`label_index`).
    """

    kind: str
    eigenvalues: np.ndarray
    natural_frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    ked: np.ndarray
    tra_ked: np.ndarray
    tra_angle_deg: np.ndarray
    valid: np.ndarray
    shapes: np.ndarray | None = None
    modal_damping_estimate: np.ndarray | None = None
    dof_names: tuple = field(default=DOF_NAMES)
    tracking: object = None

    def __iter__(self):
        return iter((self.natural_frequency_hz, self.damping_ratio, self.ked))

    def __len__(self):
        return self.natural_frequency_hz.shape[0]

    @property
    def decoupling_index(self):
        """KED (percent) of each mode's dominant DOF, (N, 6)."""
        return np.max(self.ked, axis=1)

    @property
    def roll_mode(self):
        """Index of the torque-roll mode of each design (largest ``tra_ked``), (N,)."""
        return np.argmax(np.nan_to_num(self.tra_ked, nan=-np.inf), axis=1)

    def label_index(self, mode):
        """Index (N,) of a named mode by each design's own largest entry.

        A DOF name is the mode with the largest KED in that DOF, "roll" the mode with the largest TRA share.
        """
        check_choice("mode", mode, MODE_NAMES)
        if mode == "roll":
            return self.roll_mode
        k = self.dof_names.index(mode)
        return np.argmax(np.nan_to_num(self.ked[:, k, :], nan=-np.inf), axis=1)

    def mode_index(self, mode):
        """Index (N,) of a named mode: tracked by shape when ``tracking`` is set, else :meth:`label_index`.

        A tracked mode without a match is -1 (its quantities are NaN).
        """
        if self.tracking is not None:
            return self.tracking.mode_index(mode)
        return self.label_index(mode)

    def _pick(self, arr, idx):
        v = np.take_along_axis(arr, np.maximum(idx, 0)[:, None], axis=1)[:, 0]
        return np.where(idx >= 0, v, np.nan)  # -1: a tracked mode without a match

    def frequency(self, mode):
        """Natural frequency (Hz) of a named mode, (N,)."""
        return self._pick(self.natural_frequency_hz, self.mode_index(mode))

    def decoupling(self, mode):
        """Decoupling (percent) of a named mode, (N,): its KED in that DOF, or its TRA share for "roll"."""
        idx = self.mode_index(mode)
        if mode == "roll":
            return self._pick(self.tra_ked, idx)
        k = self.dof_names.index(mode)
        return self._pick(self.ked[:, k, :], idx)

    def tra_alignment_deg(self):
        """Angle (deg) between the roll mode's rotation axis and the TRA, (N,)."""
        return self._pick(self.tra_angle_deg, self.mode_index("roll"))

    def damping(self, mode):
        """Damping ratio of a named mode, (N,)."""
        return self._pick(self.damping_ratio, self.mode_index(mode))


def _finish(designs, M, kind, lam, phi, valid, shapes=False, damping_est=None):
    fn = np.abs(lam) / (2 * np.pi)
    absl = np.abs(lam)
    zeta = np.where(absl > 0, -lam.real / np.maximum(absl, 1e-300), 0.0) + 0.0
    ked, tra, ang, energy = shape_metrics(M, phi, designs.tra_direction())
    shp = None
    if shapes:
        # The single path's scaling: largest entry real and positive, unit modal mass.
        i = np.argmax(np.abs(phi), axis=1)
        piv = np.take_along_axis(phi, i[:, None, :], axis=1)
        if np.iscomplexobj(phi):
            shp = phi * np.exp(-1j * np.angle(piv)) / np.sqrt(np.maximum(energy, 1e-300))[:, None, :]
        else:
            shp = phi * np.sign(piv)
    bad = ~valid
    if bad.any():
        for arr in (fn, zeta, tra, ang):
            arr[bad] = np.nan
        ked[bad] = np.nan
        lam = lam.astype(complex)
        lam[bad] = np.nan
        if shp is not None:
            shp[bad] = np.nan
        if damping_est is not None:
            damping_est[bad] = np.nan
    return BatchModes(kind=kind, eigenvalues=lam, natural_frequency_hz=fn, damping_ratio=zeta, ked=ked,
                      tra_ked=tra, tra_angle_deg=ang, valid=valid, shapes=shp, modal_damping_estimate=damping_est)


def _real_modes(d, M, K, C, shapes):
    if M.ndim == 2:
        Linv = np.linalg.inv(np.linalg.cholesky(M))
        A = np.matmul(np.matmul(Linv, K), Linv.T)
    else:
        Linv = np.linalg.inv(np.linalg.cholesky(M))
        A = np.matmul(np.matmul(Linv, K), np.swapaxes(Linv, 1, 2))
    A = 0.5 * (A + np.swapaxes(A, 1, 2))
    w2, Y = np.linalg.eigh(A)  # ascending in every design: sorted by frequency
    phi = np.matmul(Linv.T if M.ndim == 2 else np.swapaxes(Linv, 1, 2), Y)  # mass-normalised
    scale = np.maximum(np.max(np.abs(w2), axis=1, keepdims=True), 1e-300)
    w2 = np.where(np.abs(w2) < 1e-12 * scale, 0.0, w2)
    valid = np.all(w2 > 0, axis=1)
    w = np.sqrt(np.maximum(w2, 0.0))
    Cphi = np.matmul(C, phi)
    with np.errstate(divide="ignore", invalid="ignore"):
        zest = np.sum(phi * Cphi, axis=1) / (2 * w)
    return _finish(d, M, "real", 1j * w, phi, valid, shapes=shapes, damping_est=zest)


def first_order_matrices(M, K, C):
    """Stacked first-order matrices ``[[0, I], [-M^-1 K, -M^-1 C]]`` (N, 12, 12)."""
    n = K.shape[0]
    A = np.zeros((n, 12, 12))
    A[:, :6, 6:] = np.eye(6)
    if M.ndim == 2:
        Minv = np.linalg.inv(M)
        A[:, 6:, :6] = -np.matmul(Minv, K)
        A[:, 6:, 6:] = -np.matmul(Minv, C)
    else:
        A[:, 6:, :6] = -np.linalg.solve(M, K)
        A[:, 6:, 6:] = -np.linalg.solve(M, C)
    return A


def _complex_modes(d, M, K, C, shapes):
    A = first_order_matrices(M, K, C)
    ev, V = np.linalg.eig(A)
    osc = ev.imag > 0
    valid = np.sum(osc, axis=1) == 6
    key = np.where(osc, np.abs(ev), np.inf)
    order = np.argsort(key, axis=1, kind="stable")[:, :6]
    lam = np.take_along_axis(ev, order, axis=1)
    phi = np.take_along_axis(V[:, :6, :], order[:, None, :], axis=2)
    return _finish(d, M, "complex", lam, phi, valid, shapes=shapes)


#: Designs per block of :func:`modes_batch`: temporaries (first-order matrices, eigenvectors, metrics) are
#: allocated per block, so memory is bounded by the output.  Blocks of this size cost no more time than one
#: stacked ``eig`` of all designs (smaller blocks pay per-call overhead) and keep the temporaries near
#: 100 MB; ``benchmarks/bench_sweep.py`` measures the blocked engine against that floor.
MODES_BLOCK = 10_000


def _modes_block(d, kind, shapes):
    M = d.mass_matrix()
    K, C = _stiffness_damping(d, connectivity_batch(d))
    if kind == "real":
        return _real_modes(d, M, K, C, shapes)
    return _complex_modes(d, M, K, C, shapes)


def _blocked_modes(d, kind, shapes, block):
    """:func:`_modes_block` over blocks of designs, written into output arrays allocated once."""
    out = None
    for i in range(0, d.n, block):
        part = _modes_block(d.take(slice(i, min(d.n, i + block))), kind, shapes)
        if out is None:
            out = {f.name: getattr(part, f.name) for f in dataclasses.fields(BatchModes)}
            for name, v in out.items():
                if isinstance(v, np.ndarray):
                    out[name] = np.empty((d.n,) + v.shape[1:], dtype=complex if name == "eigenvalues" else v.dtype)
        for name, v in out.items():
            if isinstance(v, np.ndarray):
                out[name][i:i + block] = getattr(part, name)
    return BatchModes(**out)


def modes_batch(mass=None, inertia=None, positions=None, orientations_deg=None, stiffness=None, damping=None, *,
                kind="complex", cg=None, crank_axis=None, shapes=False, designs=None, block=MODES_BLOCK):
    """Eigensolutions with KED of N constant-rate designs at once.

    Parameters
    ----------
    mass : float or array_like (N,)
        Powertrain mass, kg.
    inertia : array_like (3, 3) or (N, 3, 3)
        Inertia tensor about the CG, kg m^2.
    positions, orientations_deg, stiffness, damping : array_like (N, n_mounts, 3)
        Mount elastic centres (m, reference frame), Euler "xyz" angles
        (degrees), rates along local p, q, r (N/m) and viscous rates (N s/m).
        All but ``positions`` may also be (n_mounts, 3), shared by all designs.
    kind : {"complex", "real"}
        ``"complex"`` (default): damped modes of the 12x12 first-order form,
        so the damping ratios are the modes' own; ``"real"``: undamped modes
        of ``K, M`` (damping ratios 0, ``modal_damping_estimate`` filled).
    cg : array_like (3,), optional
        CG in the reference frame (default origin); positions are relative to it.
    crank_axis : array_like (3,), optional
        Torque axis (default x).
    shapes : bool
        Also return the mode shapes.
    designs : BatchDesigns, optional
        Pre-validated designs instead of the arrays.
    block : int
        Designs solved at once (:data:`MODES_BLOCK`); the results do not
        depend on it, only the temporaries' size does.

    Returns
    -------
    BatchModes
        ``natural_frequency_hz`` (N, 6), ``damping_ratio`` (N, 6), ``ked`` (N, 6, 6), ...

    Examples
    --------
    >>> I = np.diag([8.0, 4.0, 7.0])
    >>> pos = np.array([[[0.3, 0.2, -0.1], [0.3, -0.2, -0.1], [-0.3, 0.2, -0.1], [-0.3, -0.2, -0.1]]])
    >>> k = np.full((4, 3), 2e5)
    >>> fn, zeta, ked = modes_batch(139.5, I, pos, np.zeros((4, 3)), k, 0.002 * k)
    >>> fn.shape, ked.shape
    ((1, 6), (1, 6, 6))
    """
    check_choice("kind", kind, ("complex", "real"))
    d = designs if designs is not None else make_designs(mass, inertia, positions, orientations_deg, stiffness,
                                                         damping, cg=cg, crank_axis=crank_axis)
    block = check("block", block, integer=True, lower=1, where="modes_batch")
    with single_threaded_blas():
        if d.n <= block:
            return _modes_block(d, kind, shapes)
        return _blocked_modes(d, kind, shapes, block)


# ----------------------------------------------------------------------------- FRF
@dataclass
class BatchFRF:
    """Direct-inversion responses of N designs per unit torque about the crank axis.

    Attributes
    ----------
    f_hz : ndarray (n_freq,)
        Frequencies, Hz.
    displacement : ndarray (N, 6, n_freq), complex
        CG motions ``x, y, z`` (m/N m) and rotations ``rx, ry, rz`` (rad/N m).
    element_force : ndarray (N, n_elements, n_freq), complex
        Force each element transmits into the base along its axis (N/N m),
        elements ordered mount by mount, axes p, q, r (the single path's order).
    wrench : ndarray (N, 6, n_freq), complex
        Total base reaction ``F_x, F_y, F_z`` (N/N m) and moment about the CG
        ``M_x, M_y, M_z`` (N m/N m), as :func:`activemount.system.transmissibility`.
    """

    f_hz: np.ndarray
    displacement: np.ndarray
    element_force: np.ndarray
    wrench: np.ndarray

    def force_norm(self):
        """``sqrt(sum_e |F_e|^2)`` per unit torque, (N, n_freq): the transmitted-force measure."""
        F = self.element_force
        return np.sqrt(np.sum(F.real ** 2 + F.imag ** 2, axis=1))


def frf_batch(mass=None, inertia=None, positions=None, orientations_deg=None, stiffness=None, damping=None, *,
              f_hz, cg=None, crank_axis=None, designs=None, max_block=200_000):
    """Torque FRFs of N designs by direct inversion, batched over designs and frequencies.

    Solves ``[K + j omega C - omega^2 M] Q = f_T`` (``f_T`` the unit torque
    about the crank axis) for every design and frequency in stacked solves of
    at most ``max_block`` systems (memory stays bounded).

    Parameters
    ----------
    mass : float or array_like (N,)
        Powertrain mass, kg.
    inertia : array_like (3, 3) or (N, 3, 3)
        Inertia tensor about the CG, kg m^2.
    positions, orientations_deg, stiffness, damping : array_like (N, n_mounts, 3)
        Mount elastic centres (m, reference frame), Euler "xyz" angles
        (degrees), rates along local p, q, r (N/m) and viscous rates (N s/m).
        All but ``positions`` may also be (n_mounts, 3), shared by all designs.
    f_hz : array_like
        Frequencies, Hz, shape ``(n_freq,)``.
    cg : array_like (3,), optional
        CG in the reference frame (default origin).
    crank_axis : array_like (3,), optional
        Torque axis (default x).
    designs : BatchDesigns, optional
        Pre-validated designs instead of the arrays.
    max_block : int
        Most 6x6 systems solved in one stacked call (bounds the memory).

    Returns
    -------
    BatchFRF
        Responses per unit torque (1 N m): CG motion ``(N, 6, n_freq)``,
        element forces ``(N, n_elements, n_freq)`` and base wrench ``(N, 6, n_freq)``.
    """
    from ..mounts.elements import as_f_hz

    f = as_f_hz(f_hz)
    d = designs if designs is not None else make_designs(mass, inertia, positions, orientations_deg, stiffness,
                                                         damping, cg=cg, crank_axis=crank_axis, where="frf_batch")
    max_block = check("max_block", max_block, integer=True, lower=1)
    w = 2 * np.pi * f
    n = d.n
    ne = 3 * d.n_mounts
    disp = np.empty((n, 6, f.size), complex)
    force = np.empty((n, ne, f.size), complex)
    wrench = np.empty((n, 6, f.size), complex)
    rhs = np.zeros(6)
    rhs[3:] = d.crank_axis
    step = max(1, max_block // f.size)
    with single_threaded_blas():
        M = d.mass_matrix()
        for s in range(0, n, step):
            sl = slice(s, min(n, s + step))
            dd = d.take(sl)
            Gt = connectivity_batch(dd)
            K, C = _stiffness_damping(dd, Gt)
            Mb = M if M.ndim == 2 else M[sl]
            D = np.empty((K.shape[0], f.size, 6, 6), complex)
            D.real = K[:, None] - (w ** 2)[None, :, None, None] * (Mb if Mb.ndim == 2 else Mb[:, None])
            D.imag = w[None, :, None, None] * C[:, None]
            Q = np.linalg.solve(D, np.broadcast_to(rhs, D.shape[:2] + (6,))[..., None])[..., 0]  # (b, nf, 6)
            Q = np.swapaxes(Q, 1, 2)  # (b, 6, nf)
            defl = np.matmul(Gt, Q)  # (b, ne, nf)
            k_el, c_el = dd.stiffness.reshape(-1, ne, 1), dd.damping.reshape(-1, ne, 1)
            ke = k_el + 1j * w[None, None, :] * c_el
            F = ke * defl
            disp[sl], force[sl] = Q, F
            wrench[sl] = reaction_wrench(Gt, F)
    return BatchFRF(f_hz=f, displacement=disp, element_force=force, wrench=wrench)


# ----------------------------------------------------------------------------- statics
def static_deflection_batch(designs, torque_nm=0.0, gravity=STANDARD_GRAVITY):
    """Static response to the powertrain weight and a torque about the crank axis.

    Solves ``K q = [m g, T e_T]`` (:func:`activemount.system.assembly.static_deflection`).

    Parameters
    ----------
    designs : BatchDesigns
        N designs (:func:`make_designs` or :func:`designs_from_system`).
    torque_nm : float
        Static torque about the crank axis, N m.
    gravity : array_like (3,)
        Gravitational acceleration in the reference frame, m/s^2.

    Returns
    -------
    q : ndarray (N, 6)
        CG displacement (m) and rotation (rad).
    mount_deflection : ndarray (N, n_mounts)
        Magnitude of each mount's deflection vector (m).
    """
    with single_threaded_blas():
        Gt = connectivity_batch(designs)
        K = assemble(Gt, designs.stiffness.reshape(designs.n, -1))
        q, defl = static_deflection(K, Gt, designs.mass, designs.crank_axis, torque_nm, gravity)
    return q, np.linalg.norm(defl.reshape(designs.n, designs.n_mounts, 3), axis=2)
