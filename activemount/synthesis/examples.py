"""Small physical plants for synthesis studies, tests and benchmarks.

These are complete models in their own right (not stand-ins): a single-DOF
mass on a Voigt mount with a parallel force actuator, a rigid bar on two
active mounts (bounce and pitch), and a mass on a hydraulic mount with a
parallel force actuator whose fluid states can be given in raw SI units
(Pa, m^3/s) to exercise the scaling of docs/theory.md#numerics (item 1).

Sign conventions: a positive displacement compresses the mount; the forces
``F_d`` (disturbance) and ``F_a`` (actuator) act on the mass along it, and the
actuator reacts on the base with ``-F_a``, so the force transmitted into the
(rigid) base is ``F_T = F_mount - F_a``.
"""

from __future__ import annotations

import numpy as np

from ..mounts.hydraulic import MOUNT_D, HydraulicMount
from ..validation import check
from .plant import _ss

__all__ = ["mass_spring_damper", "two_mount_bar", "hydraulic_mass"]


def mass_spring_damper(m=35.0, k=200e3, c=300.0, name="msd"):
    """Mass on a Voigt mount with a parallel force actuator (rigid base).

    Parameters
    ----------
    m : float
        Mass (kg).
    k : float
        Mount stiffness (N/m).
    c : float
        Mount damping (N s/m).

    Returns
    -------
    control.StateSpace
        States ``x`` (m), ``v`` (m/s).  Inputs ``F_d`` (disturbance force on
        the mass, N), ``F_a`` (actuator force, N).  Outputs ``x`` (m), ``v``
        (m/s), ``a`` (m/s^2), ``F_T`` (force into the base, N).
    """
    where = "mass_spring_damper"
    m = check("m", m, shape=(), positive=True, where=where)
    k = check("k", k, shape=(), positive=True, where=where)
    c = check("c", c, shape=(), nonnegative=True, where=where)
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    B = np.array([[0.0, 0.0], [1 / m, 1 / m]])
    C = np.array([[1.0, 0.0], [0.0, 1.0], [-k / m, -c / m], [k, c]])
    D = np.array([[0.0, 0.0], [0.0, 0.0], [1 / m, 1 / m], [0.0, -1.0]])
    return _ss(A, B, C, D, ["F_d", "F_a"], ["x", "v", "a", "F_T"], states=["x", "v"], name=name)


def two_mount_bar(m=139.5, J=8.5, a=0.35, b=0.30, k=(200e3, 250e3), c=(400.0, 500.0), name="bar"):
    """Rigid bar (bounce ``z``, pitch ``ry``) on two Voigt mounts with parallel force actuators.

    Mount ``front`` at ``x = +a``, ``rear`` at ``x = -b`` from the centre of
    gravity; small pitch angle ``ry``; mount deflection ``z + x_i ry``
    (positive compressing the mount, like ``z``).

    Parameters
    ----------
    m : float
        Mass (kg).
    J : float
        Pitch inertia about the CG (kg m^2).
    a, b : float
        Distances of the front and rear mounts from the CG (m).
    k, c : (float, float)
        Front and rear stiffness (N/m) and damping (N s/m).

    Returns
    -------
    control.StateSpace
        Inputs ``T`` (pitch torque, N m), ``F_d`` (vertical force, N),
        ``front_u``, ``rear_u`` (actuator forces, N); outputs ``z`` (m),
        ``ry`` (rad), ``front_F``, ``rear_F`` (forces into the base, N),
        ``front_d``, ``rear_d`` (deflections, m).
    """
    where = "two_mount_bar"
    m = check("m", m, shape=(), positive=True, where=where)
    J = check("J", J, shape=(), positive=True, where=where)
    a = check("a", a, shape=(), positive=True, where=where)
    b = check("b", b, shape=(), positive=True, where=where)
    k = check("k", k, shape=(2,), positive=True, where=where)
    c = check("c", c, shape=(2,), nonnegative=True, where=where)
    T = np.array([[1.0, a], [1.0, -b]])  # deflections from (z, ry)
    K = T.T @ np.diag(k) @ T
    Cm = T.T @ np.diag(c) @ T
    Minv = np.diag([1 / m, 1 / J])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ Cm]])
    # Generalized forces: T acts on ry; F_d on z; actuator i pushes the bar up at its mount.
    Bq = np.array([[0.0, 1.0, 1.0, 1.0], [1.0, 0.0, a, -b]])
    B = np.vstack([np.zeros((2, 4)), Minv @ Bq])
    Cf = np.hstack([np.diag(k) @ T, np.diag(c) @ T])
    C = np.vstack([np.hstack([np.eye(2), np.zeros((2, 2))]), Cf, np.hstack([T, np.zeros((2, 2))])])
    D = np.zeros((6, 4))
    D[2, 2] = -1.0
    D[3, 3] = -1.0
    return _ss(A, B, C, D, ["T", "F_d", "front_u", "rear_u"],
               ["z", "ry", "front_F", "rear_F", "front_d", "rear_d"], states=["z", "ry", "z_dot", "ry_dot"],
               name=name)


def hydraulic_mass(m=35.0, mount: HydraulicMount = MOUNT_D, raw_si_states=False, name="hydraulic_mass"):
    """Mass on a hydraulic mount with a parallel force actuator (rigid base).

    Parameters
    ----------
    m : float
        Mass (kg).
    mount : HydraulicMount
        The mount (default Mount D, [Review] section 3; docs/theory.md#linear-mount).
    raw_si_states : bool
        Fluid states in Pa and m^3/s (ill-conditioned ``A``, docs/theory.md#numerics item 1) instead
        of the mount block's reference units.

    Returns
    -------
    control.StateSpace
        Inputs ``F_d``, ``F_a`` (N); outputs ``x`` (m), ``a`` (m/s^2), ``F_T``
        (force into the base, N).  States ``x``, ``v`` and the mount's fluid states.
    """
    m = check("m", m, shape=(), positive=True, where="hydraulic_mass")
    blk = mount.statespace()
    Am, Bm, Cm, Dm = (np.atleast_2d(np.asarray(M, float)) for M in (blk.A, blk.B, blk.C, blk.D))
    nm = Am.shape[0]
    states = list(blk.state_labels)
    if raw_si_states:
        p_ref, q_ref = mount.state_units()
        S = np.diag([p_ref] + [q_ref] * (nm - 1))
        Si = np.linalg.inv(S)
        Am, Bm, Cm = S @ Am @ Si, S @ Bm, Cm @ Si
        states = [s.replace("_scaled", "") for s in states]
    kx, kv = Dm[0, 0], Dm[0, 1]
    A = np.zeros((2 + nm, 2 + nm))
    A[0, 1] = 1.0
    A[1, 0], A[1, 1] = -kx / m, -kv / m
    A[1, 2:] = -Cm[0] / m
    A[2:, 0], A[2:, 1] = Bm[:, 0], Bm[:, 1]
    A[2:, 2:] = Am
    B = np.zeros((2 + nm, 2))
    B[1] = [1 / m, 1 / m]
    Cx = np.zeros(2 + nm)
    Cx[0] = 1.0
    CF = np.concatenate([[kx, kv], Cm[0]])
    C = np.vstack([Cx, A[1], CF])
    D = np.array([[0.0, 0.0], [1 / m, 1 / m], [0.0, -1.0]])
    return _ss(A, B, C, D, ["F_d", "F_a"], ["x", "a", "F_T"], states=["x", "v"] + states, name=name)
