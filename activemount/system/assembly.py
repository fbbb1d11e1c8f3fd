"""Assembly of a mounting system's mass, stiffness and damping matrices, and its static response.

With the connectivity ``G^T`` of :func:`activemount.system.geometry.connectivity`
(element deflections ``d = G^T Q``), element rates ``k_e`` and ``c_e`` give

* ``K = G diag(k) G^T = sum_e k_e g_e g_e^T`` and ``C = G diag(c) G^T``;
* ``M = blkdiag(m I_3, I)`` for the six CG coordinates, plus ``m_b I_3`` of
  each compliant base mass;
* a compliant base adds ``diag(k_b)``, ``diag(c_b)`` to ground at its three
  translations.

The element forces ``F_e`` push the base; their resultant about the CG is
``G_6 F`` (``G_6`` the six CG rows of ``G``).  All functions take stacked
arrays (leading batch dimensions), so one design and a million designs go
through the same lines.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError
from ..validation import check

__all__ = [
    "STANDARD_GRAVITY",
    "rigid_mass_matrix",
    "assemble",
    "element_outer_products",
    "base_matrices",
    "reaction_wrench",
    "static_deflection",
]

#: Default gravitational acceleration in the reference frame (z up), m/s^2.
STANDARD_GRAVITY = (0.0, 0.0, -9.81)


def rigid_mass_matrix(mass, inertia):
    """Rigid-body mass matrix ``blkdiag(m I_3, I)``.

    Parameters
    ----------
    mass : float or array_like (...)
        Mass, kg.
    inertia : array_like (..., 3, 3)
        Inertia tensor about the CG, kg m^2.

    Returns
    -------
    ndarray (..., 6, 6)
        (6, 6) when both are unbatched (one powertrain shared by every design).
    """
    m = np.asarray(mass, dtype=float)
    inertia = np.asarray(inertia, dtype=float)
    M = np.zeros(np.broadcast_shapes(m.shape, inertia.shape[:-2]) + (6, 6))
    M[..., [0, 1, 2], [0, 1, 2]] = m[..., None]
    M[..., 3:, 3:] = inertia
    return M


def assemble(Gt, rates):
    """``G diag(rates) G^T = sum_e rate_e g_e g_e^T``.

    Parameters
    ----------
    Gt : array_like (..., n_elements, ndof)
        Connectivity (rows ``g_e``).
    rates : array_like (..., n_elements)
        Element stiffnesses (N/m), dampings (N s/m) or complex dynamic
        stiffnesses ``K_e(s)``.

    Returns
    -------
    ndarray (..., ndof, ndof)
    """
    Gt = np.asarray(Gt)
    rates = np.asarray(rates)
    return np.matmul(np.swapaxes(Gt, -1, -2), Gt * rates[..., :, None])


def element_outer_products(Gt):
    """``g_e g_e^T`` of every element: the basis of which ``K`` is a rate-weighted sum.

    Parameters
    ----------
    Gt : array_like (..., n_elements, ndof)
        Transposed connectivity: row ``e`` is the element's direction vector
        ``g_e`` in generalized coordinates (metres per metre and per radian).

    Returns
    -------
    ndarray (..., n_elements, ndof, ndof)
        ``K = sum_e k_e g_e g_e^T`` for element rates ``k_e``.
    """
    Gt = np.asarray(Gt, dtype=float)
    return np.einsum("...ei,...ej->...eij", Gt, Gt)


def base_matrices(ndof, bases):
    """Compliant-base terms of ``M``, ``K`` and ``C``.

    Parameters
    ----------
    ndof : int
        Number of generalised coordinates.
    bases : iterable of (offset, mass, stiffness, damping)
        Per mass-spring-damper base: the column of its x translation, its mass
        (kg) and its stiffness (N/m) and damping (N s/m) to ground along x, y, z.

    Returns
    -------
    M_b, K_b, C_b : ndarray (ndof, ndof)
        Zero outside the base blocks ``m_b I_3``, ``diag(k_b)``, ``diag(c_b)``.
    """
    Mb, Kb, Cb = np.zeros((ndof, ndof)), np.zeros((ndof, ndof)), np.zeros((ndof, ndof))
    for j, mass, stiffness, damping in bases:
        block = slice(j, j + 3)
        Mb[block, block] = mass * np.eye(3)
        Kb[block, block] = np.diag(stiffness)
        Cb[block, block] = np.diag(damping)
    return Mb, Kb, Cb


def reaction_wrench(Gt, forces):
    """Total reaction on the base from element forces: force and moment about the CG.

    Parameters
    ----------
    Gt : array_like (..., n_elements, ndof)
    forces : array_like (..., n_elements, n)
        Force each element transmits into the base along its axis, N.

    Returns
    -------
    ndarray (..., 6, n)
        ``F_x, F_y, F_z`` (N) and ``M_x, M_y, M_z`` (N m), reference frame:
        ``sum_e g_e F_e`` over the CG rows, as ``g_e = [R[:, a]; r x R[:, a]]``
        is the direction of the element and its moment arm.
    """
    Gt = np.asarray(Gt)
    return np.matmul(np.swapaxes(Gt[..., :6], -1, -2), forces)


def static_deflection(K, Gt, mass, crank_axis, torque_nm=0.0, gravity=STANDARD_GRAVITY):
    """Static response to the powertrain's weight and a torque about the crank axis.

    Solves ``K Q = f`` with ``f = [m g, T e_T, 0, ...]``: the weight at the CG
    and the torque on the powertrain; the generalised forces of any base
    coordinates are zero (a base mass's own weight loads its springs to
    ground, not the mounts, at least when the base is statically determinate).

    Parameters
    ----------
    K : array_like (..., ndof, ndof)
        Static stiffness matrix.
    Gt : array_like (..., n_elements, ndof)
        Connectivity.
    mass : float or array_like (...)
        Powertrain mass, kg.
    crank_axis : array_like (3,) or (..., 3)
        Unit torque axis ``e_T``.
    torque_nm : float
        Static torque about the crank axis, N m.
    gravity : array_like (3,)
        Gravitational acceleration in the reference frame, m/s^2.

    Returns
    -------
    Q : ndarray (..., ndof)
        Static displacement (m) and rotation (rad).
    deflection : ndarray (..., n_elements)
        Deflection of each element along its axis, m.

    Raises
    ------
    SolverError
        When a stiffness matrix is singular (a free rigid-body DOF).
    """
    tq = check("torque_nm", torque_nm, shape=())
    g = check("gravity", gravity, shape=(3,))
    K = np.asarray(K, dtype=float)
    m = np.asarray(mass, dtype=float)
    f = np.zeros(np.broadcast_shapes(K.shape[:-2], m.shape) + (K.shape[-1],))
    f[..., :3] = m[..., None] * g
    f[..., 3:6] = tq * np.asarray(crank_axis, dtype=float)
    try:
        Q = np.linalg.solve(K, f[..., None])[..., 0]
    except np.linalg.LinAlgError:
        raise SolverError("static deflection: a stiffness matrix is singular (a free rigid-body DOF)") from None
    return Q, np.matmul(Gt, Q[..., None])[..., 0]
