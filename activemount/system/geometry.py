"""Rigid-body geometry of a mounting system: coordinates, rotations, mount transforms, TRA, signal names.

Conventions: coordinates ``q = [x, y, z, rx, ry, rz]`` are CG translations
(m) and small rotations (rad) in the reference frame.  A mount at ``r``
(relative to the CG) moves by ``u = T q`` with ``T = [I_3, -[r]x]``; its
local axes ``(p, q, r)`` are the columns of the Euler "xyz" (extrinsic)
rotation matrix ``R = R_z(gamma) R_y(beta) R_x(alpha)`` of its angles.  The
element along local axis ``a`` deflects by ``R[:, a] . u = g . q`` with
``g = T^T R[:, a] = [R[:, a]; r x R[:, a]]``.

Every function takes stacked arrays: leading dimensions are designs (or any
batch), the trailing ones are the single-design shapes given below.  The
same functions serve the single-design model, the batched engine, the
optimiser and the FRFs, so each convention is written once.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "DOF_NAMES",
    "AXIS_NAMES",
    "POINT_NAMES",
    "skew",
    "mount_transform",
    "rotation_matrix",
    "connectivity",
    "tra_direction",
    "principal_moments",
    "OutputSignal",
    "dof_names",
    "element_names",
    "force_output_names",
    "output_signals",
    "output_names",
    "monitor_name",
]

#: Names of the six rigid-body coordinates.
DOF_NAMES = ("x", "y", "z", "rx", "ry", "rz")
#: Names of a mount's local axes.
AXIS_NAMES = ("p", "q", "r")
#: Reference-frame components of a mount-point or base-mass displacement.
POINT_NAMES = ("x", "y", "z")


def skew(r):
    """Cross-product matrix ``[r]x`` with ``[r]x v = r x v``.

    Parameters
    ----------
    r : array_like (..., 3)

    Returns
    -------
    ndarray (..., 3, 3)
    """
    r = np.asarray(r, dtype=float)
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    S = np.zeros(r.shape[:-1] + (3, 3))
    S[..., 0, 1], S[..., 0, 2] = -z, y
    S[..., 1, 0], S[..., 1, 2] = z, -x
    S[..., 2, 0], S[..., 2, 1] = -y, x
    return S


def mount_transform(r):
    """``T = [I_3, -[r]x]``: mount-point displacement from ``q``.

    Parameters
    ----------
    r : array_like (..., 3)
        Mount position relative to the CG, m.

    Returns
    -------
    ndarray (..., 3, 6)
    """
    S = skew(r)
    return np.concatenate([np.broadcast_to(np.eye(3), S.shape), -S], axis=-1)


def rotation_matrix(angles_deg):
    """Local-axis matrix (columns p, q, r) from Euler "xyz" extrinsic angles in degrees.

    ``R = R_z(gamma) R_y(beta) R_x(alpha)`` in closed form, equal to
    ``scipy.spatial.transform.Rotation.from_euler("xyz", angles_deg,
    degrees=True).as_matrix()`` but for any leading shape without building
    Rotation objects (the batched engine calls it on millions of mounts).

    Parameters
    ----------
    angles_deg : array_like (..., 3)
        ``alpha, beta, gamma`` about the reference x, y, z axes, degrees.

    Returns
    -------
    ndarray (..., 3, 3)
    """
    a = np.radians(np.asarray(angles_deg, dtype=float))
    ca, cb, cc = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    sa, sb, sc = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    R = np.empty(a.shape[:-1] + (3, 3))
    R[..., 0, 0] = cb * cc
    R[..., 0, 1] = sa * sb * cc - ca * sc
    R[..., 0, 2] = ca * sb * cc + sa * sc
    R[..., 1, 0] = cb * sc
    R[..., 1, 1] = sa * sb * sc + ca * cc
    R[..., 1, 2] = ca * sb * sc - sa * cc
    R[..., 2, 0] = -sb
    R[..., 2, 1] = sa * cb
    R[..., 2, 2] = ca * cb
    return R


def connectivity(rotations, positions, base_offsets=None, ndof=6):
    """``G^T``: element deflections ``d = G^T Q`` from the generalised coordinates.

    Row ``3 i + a`` (mount ``i``, local axis ``a``) is ``[R_i[:, a], r_i x
    R_i[:, a]]`` in the six CG coordinates and, when mount ``i`` stands on a
    compliant base whose translations start at column ``j``, ``-R_i[:, a]``
    in columns ``j:j+3`` (the base point moving with the mount shortens it).

    Parameters
    ----------
    rotations : array_like (..., n_mounts, 3, 3)
        Local-axis matrices (columns p, q, r).
    positions : array_like (..., n_mounts, 3)
        Mount positions relative to the CG, m.
    base_offsets : sequence of (int or None), optional
        Per mount, the column of its base's x translation, or ``None`` for a
        rigid base.  Default: every base rigid.
    ndof : int
        Number of generalised coordinates (6 plus 3 per compliant base).

    Returns
    -------
    ndarray (..., 3 n_mounts, ndof)
    """
    R = np.asarray(rotations, dtype=float)
    r = np.asarray(positions, dtype=float)
    axes = np.swapaxes(R, -1, -2)  # (..., nm, a, 3): local axis a as a row
    axes, r = np.broadcast_arrays(axes, r[..., None, :])
    Gt = np.concatenate([axes, np.cross(r, axes)], axis=-1)  # (..., nm, 3, 6)
    if ndof > 6:
        full = np.zeros(Gt.shape[:-1] + (ndof,))
        full[..., :6] = Gt
        for i, j in enumerate(base_offsets or ()):
            if j is not None:
                full[..., i, :, j:j + 3] = -axes[..., i, :, :]
        Gt = full
    return Gt.reshape(Gt.shape[:-3] + (-1, ndof))


def tra_direction(inertia, crank_axis):
    """Torque roll axis ``I^-1 e_T / |I^-1 e_T|``, oriented with the crank axis.

    Parameters
    ----------
    inertia : array_like (..., 3, 3)
        Inertia tensor about the CG, kg m^2.
    crank_axis : array_like (..., 3)
        Torque axis ``e_T`` (any length > 0).

    Returns
    -------
    ndarray (..., 3)
        Unit vectors, at an acute angle to the crank axis: ``a . e_T`` is
        proportional to ``e_T^T I^-1 e_T > 0`` for a positive definite inertia.
    """
    inertia = np.asarray(inertia, dtype=float)
    e = np.asarray(crank_axis, dtype=float)
    e = e / np.linalg.norm(e, axis=-1, keepdims=True)
    batch = np.broadcast_shapes(inertia.shape[:-2], e.shape[:-1])
    e = np.broadcast_to(e, batch + (3,))
    a = np.linalg.solve(np.broadcast_to(inertia, batch + (3, 3)), e[..., None])[..., 0]
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def principal_moments(inertia):
    """Principal moments of inertia, ascending (kg m^2), of (..., 3, 3) tensors.

    Parameters
    ----------
    inertia : array_like (..., 3, 3)
        Inertia tensors, kg m^2 (symmetrised before the eigenvalues are taken).

    Returns
    -------
    ndarray (..., 3)
        Eigenvalues, ascending, kg m^2.
    """
    inertia = np.asarray(inertia, float)
    return np.linalg.eigvalsh(0.5 * (inertia + np.swapaxes(inertia, -1, -2)))


# ----------------------------------------------------------------------------- signal names
class OutputSignal(NamedTuple):
    """One output of the mounting-system plant and what it measures.

    ``kind`` is ``"dof"`` (generalised coordinate ``index``), ``"force"``
    (force of element ``index`` into the base, N), ``"deflection"``
    (deflection of element ``index``, m), ``"point"`` (reference-frame
    component ``component`` of mount ``mount``'s point displacement, m) or
    ``"monitor"`` (the internal block output named ``component`` of active
    element ``index``, e.g. the actuator displacement ``x_A``, m, or a chamber
    pressure ``p_1``, Pa).
    Elements are numbered mount by mount, axes p, q, r: ``index = 3 mount + axis``;
    a point output's ``index`` is ``3 mount + component`` likewise.
    """

    name: str
    kind: str
    index: int
    mount: int | None = None
    component: int | None = None


def dof_names(mount_names, base_mounts=()):
    """Generalised coordinates: ``x..rz``, then ``<mount>_b<x|y|z>`` of each compliant base, in mount order.

    Parameters
    ----------
    mount_names : sequence of str
        Mount names, in the system's order.
    base_mounts : collection of str
        Mounts on a compliant base (each adds three base DOFs).

    Returns
    -------
    list of str
        ``["x", "y", "z", "rx", "ry", "rz", ...]`` (m and rad).
    """
    base = set(base_mounts)
    return list(DOF_NAMES) + [f"{m}_b{c}" for m in mount_names if m in base for c in POINT_NAMES]


def element_names(mount_names):
    """``<mount>_<p|q|r>`` for every element, mount by mount.

    Parameters
    ----------
    mount_names : sequence of str
        Mount names, in the system's order.

    Returns
    -------
    list of str
        Three names per mount (local axes p, q, r).
    """
    return [f"{m}_{a}" for m in mount_names for a in AXIS_NAMES]


def force_output_names(mount_names):
    """Transmitted-force outputs ``<mount>_F<p|q|r>``, mount by mount.

    Parameters
    ----------
    mount_names : sequence of str
        Mount names, in the system's order.

    Returns
    -------
    list of str
        Three names per mount (forces in N along the local axes).
    """
    return [f"{m}_F{a}" for m in mount_names for a in AXIS_NAMES]


def output_signals(mount_names, base_mounts=(), monitors=()):
    """The plant's outputs, in order, as :class:`OutputSignal` entries.

    Parameters
    ----------
    mount_names : sequence of str
        Mount names, in the system's order.
    base_mounts : collection of str
        Mounts on a compliant base (each adds three base DOFs, after ``x..rz``).
    monitors : sequence of (int, sequence of str)
        Elements with monitored signals (index ``3 mount + axis``: active
        elements, load-sensed mounts) and the internal signals each reports
        (e.g. ``("x_A", "p_1")``, ``("F_T_est", "p_1")``), see :func:`monitor_name`.

    Returns
    -------
    list of OutputSignal
        The generalised coordinates (:func:`dof_names`), then per mount its
        three element forces ``<m>_F<p|q|r>``, deflections ``<m>_d<p|q|r>``
        and mount-point displacements ``<m>_p<x|y|z>``, then the monitored
        signals of the active elements.
        Each entry gives the name, the kind (``"dof"``, ``"force"``,
        ``"deflection"``, ``"point"``, ``"monitor"``) and the indices.
    """
    mount_names = list(mount_names)
    out = [OutputSignal(nm, "dof", i) for i, nm in enumerate(dof_names(mount_names, base_mounts))]
    for i, m in enumerate(mount_names):
        out += [OutputSignal(f"{m}_F{a}", "force", 3 * i + k, i, k) for k, a in enumerate(AXIS_NAMES)]
        out += [OutputSignal(f"{m}_d{a}", "deflection", 3 * i + k, i, k) for k, a in enumerate(AXIS_NAMES)]
        out += [OutputSignal(f"{m}_p{c}", "point", 3 * i + k, i, k) for k, c in enumerate(POINT_NAMES)]
    active_per_mount = {}
    for e, _ in monitors:
        active_per_mount[e // 3] = active_per_mount.get(e // 3, 0) + 1
    for e, signals in monitors:
        one = active_per_mount[e // 3] == 1
        axis = AXIS_NAMES[e % 3]
        out += [OutputSignal(monitor_name(mount_names[e // 3], sig, axis if sig in AXIS_MONITORS or not one else None),
                             "monitor", e, e // 3, sig) for sig in signals]
    return out


#: Monitored signals whose plant name always carries the axis, in the place of the force's:
#: the load-sensing force estimate ``F_T_est`` of element ``r`` of mount ``engine`` is ``engine_Fr_est``.
AXIS_MONITORS = {"F_T_est": "F{axis}_est"}


def monitor_name(mount, signal, axis=None):
    """Plant output name of an active element's internal signal: ``<mount>_<signal>`` (``engine_x_A``).

    With more than one active axis on the mount the axis follows
    (``engine_x_A_r``), as the command inputs ``<mount>_u<axis>`` do.  A
    force estimate is named like the force it estimates, ``<mount>_F<axis>_est``
    (:data:`AXIS_MONITORS`).

    Parameters
    ----------
    mount : str
        Mount name.
    signal : str
        Name of the element block's internal output (``x_A``, ``p_1``, ``F_T_est``, ...).
    axis : str, optional
        Local axis (``p``, ``q``, ``r``) when the mount has several active axes.

    Returns
    -------
    str
    """
    if signal in AXIS_MONITORS:
        return f"{mount}_" + AXIS_MONITORS[signal].format(axis=axis)
    return f"{mount}_{signal}" if axis is None else f"{mount}_{signal}_{axis}"


def output_names(mount_names, base_mounts=(), monitors=()):
    """Names of the plant's outputs (see :func:`output_signals`).

    Parameters
    ----------
    mount_names : sequence of str
        Mount names, in the system's order.
    base_mounts : collection of str
        Mounts on a compliant base (each adds three base DOFs).
    monitors : sequence of (int, sequence of str)
        Monitored internal signals of active elements (see :func:`output_signals`).

    Returns
    -------
    list of str
        Output names in plant order.
    """
    return [s.name for s in output_signals(mount_names, base_mounts, monitors)]
