"""Does the layout hold the powertrain?  The rank of the static stiffness, and the free directions by name.

A powertrain on mounts whose static stiffness ``K`` is singular is a free
body (no rate at all) or a mechanism (a single tri-axial mount, all mounts at
one point, mounts on one line): it can move without deflecting any mount.
Its "modes" at 0 Hz, its infinite static deflection and its decoupling
figures are not results, so the analyses refuse such a layout with
:class:`~activemount.errors.FreeBodyError` naming the free directions.

The test is relative and unit-consistent: the generalised eigenvalues
``omega^2`` of ``K phi = omega^2 M phi`` (rad^2/s^2, whatever the mix of
metres and radians in ``Q``) below ``FREE_RTOL`` times the largest are free
directions; ``FREE_RTOL = 1e-8`` means a mode more than 1e4 times lower in
frequency than the stiffest one (0.002 Hz against 20 Hz), far below any
rate a real mount has and far above round-off (1e-16 relative).

A free direction ``Q = [t, theta]`` of the powertrain is named in the
reference frame: a translation along ``t`` when ``theta = 0``, otherwise a
rotation about the axis ``theta`` through the point ``cg + theta x t /
|theta|^2`` (with the pitch ``theta . t / |theta|^2`` when it is a screw).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..errors import FreeBodyError, ParameterError
from ..validation import PLAUSIBLE_RANGES, check_plausible

__all__ = ["FREE_RTOL", "free_direction_count", "free_directions", "describe_free_directions", "require_supported",
           "check_layout_plausible", "PROBE_FREQUENCIES_HZ"]

#: Frequencies (Hz) at which :func:`check_layout_plausible` probes each element's dynamic stiffness.
PROBE_FREQUENCIES_HZ = (0.0, 1.0, 10.0, 100.0, 1000.0)

#: Relative tolerance on ``omega^2`` below which a direction counts as free (see the module docstring).
FREE_RTOL = 1e-8


def free_direction_count(M, K, rtol=FREE_RTOL):
    """Number of free directions of stacked ``(M, K)`` pairs (``(..., n, n)``; ``M`` may be shared).

    Parameters
    ----------
    M : array_like (n, n) or (..., n, n)
        Mass matrices (symmetric positive definite).
    K : array_like (..., n, n)
        Static stiffness matrices (symmetric positive semi-definite).
    rtol : float
        Relative tolerance on ``omega^2`` (module docstring).

    Returns
    -------
    ndarray of int (...)
        0 where the layout holds the body.
    """
    M = np.asarray(M, dtype=float)
    K = np.asarray(K, dtype=float)
    Linv = np.linalg.inv(np.linalg.cholesky(M))
    A = Linv @ K @ np.swapaxes(Linv, -1, -2)
    w2 = np.linalg.eigvalsh(0.5 * (A + np.swapaxes(A, -1, -2)))
    top = np.max(np.abs(w2), axis=-1, keepdims=True)
    # a matrix of zeros (no rate at all) frees every direction
    return np.sum((w2 <= rtol * top) | (top <= 0), axis=-1)


def _static_matrices(system):
    """Powertrain mass matrix and static stiffness, compliant bases condensed out (springs in series)."""
    _, K, _ = system.matrices()
    for j, base in system.frf_bases:  # a measured base: its stiffness at the first table frequency
        K[j:j + 3, j:j + 3] += np.real(base.stiffness[0])
    K = 0.5 * (K + K.T)
    if K.shape[0] > 6:  # Schur complement: the bases' coordinates take the static position the powertrain sets
        Kpb, Kbb = K[:6, 6:], K[6:, 6:]
        K = K[:6, :6] - Kpb @ np.linalg.pinv(Kbb, hermitian=True) @ Kpb.T
    return system.powertrain.mass_matrix, 0.5 * (K + K.T)


def free_directions(system, rtol=FREE_RTOL):
    """Orthonormal basis of the powertrain's free directions, ``(6, n_free)`` in ``x..rz`` (m, rad).

    A compliant base enters as a spring in series with its mounts (its
    coordinates condensed out of the static stiffness).

    Parameters
    ----------
    system : MountingSystem
    rtol : float
        Relative tolerance on the eigenvalues of ``M^-1 K`` (a direction whose
        stiffness is below ``rtol`` times the largest is free).

    Returns
    -------
    ndarray
        ``(6, n_free)`` orthonormal columns; ``(6, 0)`` for a supported body.
    """
    M, K = _static_matrices(system)
    w2, phi = scipy.linalg.eigh(K, M)
    top = max(float(np.max(np.abs(w2))), 0.0)
    free = (w2 <= rtol * top) | (top <= 0)
    if not free.any():
        return np.zeros((6, 0))
    Q, _ = np.linalg.qr(phi[:, free])
    return Q


def _fmt(v):
    v = np.where(np.abs(v) < 5e-4, 0.0, v) + 0.0
    return "[" + ", ".join(f"{x:.3f}" for x in v) + "]"


def _canonical(B):
    """Orthonormal basis of span(B) (3 x r) closest to the coordinate axes: Gram-Schmidt on the projected x, y, z."""
    r = B.shape[1]
    out = []
    for e in np.eye(3):
        v = B @ (B.T @ e)
        for u in out:
            v = v - (u @ v) * u
        if np.linalg.norm(v) > 1e-6 and len(out) < r:
            out.append(v / np.linalg.norm(v))
    return np.array(out).T.reshape(3, len(out))


def describe_free_directions(basis, cg=(0.0, 0.0, 0.0)):
    """Words for a basis of free directions (:func:`free_directions`): translations, then rotations.

    Within a subspace of several free directions the words use the basis
    closest to the reference axes (x first), so a layout with only vertical
    rates reads "free translation along [1, 0, 0]", "... [0, 1, 0]".

    Parameters
    ----------
    basis : ndarray
        ``(6, n_free)`` free directions.
    cg : array_like
        Centre of gravity in the reference frame, m (rotation axes pass through it).

    Returns
    -------
    list of str

    Examples
    --------
    >>> import numpy as np
    >>> for words in describe_free_directions(np.eye(6)[:, [0, 3]]):
    ...     print(words)
    free translation along [1.000, 0.000, 0.000]
    free rotation about [1.000, 0.000, 0.000] through [0.000, 0.000, 0.000] m
    """
    N = np.asarray(basis, dtype=float)
    k = N.shape[1]
    if k == 0:
        return []
    if k == 6:
        return ["a free body: no mount rate holds any of the six directions"]
    cg = np.asarray(cg, dtype=float)
    # Split the subspace: vectors without rotation are translations; the rest are rotations (or screws).
    U, s, Vt = np.linalg.svd(N[3:], full_matrices=True)
    rank = int(np.sum(s > 1e-9))
    trans = N[:3] @ Vt[rank:].T  # (3, k - rank): the translation subspace
    if trans.size:
        trans = _canonical(np.linalg.qr(trans)[0])
    out = [f"free translation along {_fmt(t)}" for t in trans.T]
    for theta in _canonical(U[:, :rank]).T:
        a = Vt[:rank].T @ ((U[:, :rank].T @ theta) / s[:rank])  # coefficients with rotation part theta
        t = N[:3] @ a
        if trans.size:  # the canonical screw: no component along a free translation
            t = t - trans @ (trans.T @ t)
        point = cg + np.cross(theta, t)
        pitch = float(theta @ t)
        text = f"free rotation about {_fmt(theta)} through {_fmt(point)} m"
        if abs(pitch) > 1e-6 * max(1.0, float(np.linalg.norm(point))):
            text += f" (a screw of pitch {pitch:.3g} m/rad)"
        out.append(text)
    return out


def require_supported(system, what="analysis"):
    """Raise :class:`FreeBodyError` when the mounts leave the powertrain free in some direction.

    The result is cached on the system (systems are frozen).

    Parameters
    ----------
    system : MountingSystem
    what : str
        The analysis asking, for the message.

    Returns
    -------
    MountingSystem
        ``system``, when supported.

    Raises
    ------
    FreeBodyError
        Naming the free directions.
    """
    # What the checks read of a system, not an isinstance test: the model module calls this one, and its
    # analyses (modes, frf) import this module, not the model.
    if not (hasattr(system, "powertrain") and callable(getattr(system, "matrices", None))):
        raise ParameterError(f"{what}: parameter 'system' = {system!r:.60} violates the rule: must be a MountingSystem")
    cache = system.__dict__.setdefault("_support_cache", {})
    if "free" not in cache:
        cache["free"] = free_directions(system)
    N = cache["free"]
    if N.shape[1]:
        words = "; ".join(describe_free_directions(N, system.powertrain.cg))
        source = system.__dict__.get("source")  # the system file, recorded by activemount.io.system
        where = f"{source}: system {system.name!r}" if source else f"system {system.name!r}"
        raise FreeBodyError(
            f"{where}: {what}: the mounts do not hold the powertrain ({N.shape[1]} of 6 directions "
            f"free: {words}); its static stiffness is singular, so there are 0 Hz modes and no static position. "
            "Give the mounts rates, and place them at three or more points not on one line")
    return system


def check_layout_plausible(system):
    """Check a system's layout against :data:`activemount.validation.PLAUSIBLE_RANGES`.

    Each mount within ``mount_offset`` of the CG; every element other than
    Voigt and tabulated ones (which check their rates when they are made)
    with ``|K(f)|`` at :data:`PROBE_FREQUENCIES_HZ` below the largest
    ``element_rate`` (an internal parameter far off, e.g. a piston area of
    1000 m^2, shows there).  Raises :class:`~activemount.errors.ImplausibleValueError`, or
    warns :class:`~activemount.errors.PlausibilityWarning`, naming the mount
    and axis.

    Parameters
    ----------
    system : MountingSystem

    Returns
    -------
    MountingSystem
        ``system``, when plausible.
    """
    from ..mounts.elements import TabulatedElement, VoigtElement
    from .geometry import AXIS_NAMES

    cg = system.powertrain.cg
    where = f"MountingSystem {system.name!r}"
    for m in system.mounts:
        check_plausible(f"{m.name}.position - cg", m.position - cg, "mount_offset", where=where, magnitude=True,
                        stacklevel=3)
        for a, e in zip(AXIS_NAMES, m.elements):
            label = f"{m.name}.{a}"
            if isinstance(e, (VoigtElement, TabulatedElement)):
                continue  # their rates are checked when they are made
            k = np.abs(np.atleast_1d(e.dynamic_stiffness(np.asarray(PROBE_FREQUENCIES_HZ))))
            if not np.all(np.isfinite(k)) or np.max(k) > PLAUSIBLE_RANGES["element_rate"].upper:
                check_plausible(f"{label} |K(f)| at {list(PROBE_FREQUENCIES_HZ)} Hz", np.nan_to_num(k, nan=np.inf),
                                "element_rate", where=where, stacklevel=3)
    return system
