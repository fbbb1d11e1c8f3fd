"""Test problems for the synthesis tests (imported by tests/test_synthesis_*.py).

Each problem carries its known optimum and the source of that value.
"""

from __future__ import annotations

import control
import numpy as np

from activemount.synthesis import generalized_plant
from activemount.synthesis.examples import hydraulic_mass, mass_spring_damper, two_mount_bar


def dgkf_scalar(a):
    """Scalar standard problem of Doyle, Glover, Khargonekar & Francis (1989).

    ``x' = a x + w1 + u``, ``z = [x; u]``, ``y = x + w2``, i.e. A = a,
    B1 = [1 0], B2 = 1, C1 = [1; 0], D12 = [0; 1], C2 = 1, D21 = [0 1]: the
    normalized problem ("simple case") of Zhou, Doyle & Glover, *Robust and
    Optimal Control* (1996), Ch. 14, and of DGKF 1989, IEEE TAC 34(8):831-847.

    H-infinity: the Riccati equations for X_inf and Y_inf coincide here,
    ``(gamma^-2 - 1) X^2 + 2 a X + 1 = 0``; with beta = 1 - gamma^-2 > 0 the
    stabilizing root is ``X = (a + sqrt(a^2 + beta)) / beta > 0``, so X exists
    for every gamma > 1 and the binding condition is the coupling condition
    ``rho(X Y) = X^2 < gamma^2``.  At the optimum ``X = gamma``:
    ``gamma beta - a = sqrt(a^2 + beta)``  =>  ``gamma^2 beta - 2 a gamma = 1``
    =>  ``gamma^2 - 2 a gamma - 2 = 0``  =>  ``gamma_opt = a + sqrt(a^2 + 2)``
    (valid while gamma_opt > 1, i.e. a > -1/2).

    H2: ``X2 = Y2 = a + sqrt(a^2 + 1)`` (the LQR and Kalman AREs
    ``2 a X - X^2 + 1 = 0``), ``F2 = -X2``, and the optimal cost
    ``||G_c B1||_2^2 + ||F2 G_f||_2^2 = X2 + F2^2 Y2 = X2 + X2^3`` (ZDG Ch. 14,
    H2 optimal control; DGKF 1989, the H2 theorem).
    """
    A = np.array([[a]])
    B = np.array([[1.0, 0.0, 1.0]])
    C = np.array([[1.0], [0.0], [1.0]])
    D = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    P = control.ss(A, B, C, D, inputs=["w1", "w2", "u"], outputs=["z1", "z2", "y"])
    gamma_opt = a + np.sqrt(a * a + 2.0)
    X2 = a + np.sqrt(a * a + 1.0)
    h2_opt = np.sqrt(X2 + X2**3)
    return P, gamma_opt, h2_opt


def skogestad_plant():
    """Physical loop of the S/KS mixed-sensitivity example of Skogestad & Postlethwaite.

    *Multivariable Feedback Control* (1st ed. 1996, Example 2.11; the test
    earlier cited the 2nd ed. 2005, Sec. 2.8.3): G = 200 / ((10 s + 1)(0.05 s + 1)^2)
    with Wp = (s/M + wB) / (s + wB A), M = 1.5, wB = 10, A = 1e-4, Wu = 1.
    The plant and weights are confirmed by python-control's
    ``examples/robust_siso.py`` ("Based on Example 2.11 from Multivariable
    Feedback Control, Skogestad and Postlethwaite, 1st Edition"), which uses
    exactly these values.  The optimum gamma_min = 1.37 was quoted from
    memory of the book's text and could NOT be confirmed against the book
    (nor the 2nd-edition section number); treat it as an unverified
    reference value.  The tests therefore also compare with an independent
    solver, :func:`mixsyn_gamma`.  Returns the plant with inputs ``r``
    (reference) and ``u``, output ``e = r - G u``, the weight Wp and 1.37.
    """
    s = control.tf("s")
    G = control.ss(200 / ((10 * s + 1) * (0.05 * s + 1) ** 2))
    A, B, C, D = (np.asarray(M, float) for M in (G.A, G.B, G.C, G.D))
    n = A.shape[0]
    phys = control.ss(A, np.hstack([np.zeros((n, 1)), B]), -C, np.hstack([[[1.0]], -D]),
                      inputs=["r", "u"], outputs=["e"])
    M, wB, Aa = 1.5, 10.0, 1e-4
    Wp = (s / M + wB) / (s + wB * Aa)
    return phys, Wp, 1.37


def mixsyn_gamma():
    """Closed-loop H-infinity norm of ``control.mixsyn`` on the same S/KS problem.

    An independent route: python-control builds its own augmented plant
    (``augw``, negative feedback) and solves it with slycot ``sb10ad``; the
    norm is measured from its closed loop with ``control.linfnorm``.  That
    is an upper bound on the optimum (a stabilising controller attains it).
    """
    import warnings

    s = control.tf("s")
    G = control.ss(200 / ((10 * s + 1) * (0.05 * s + 1) ** 2))
    Wp = control.ss((s / 1.5 + 10.0) / (s + 10.0 * 1e-4))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)  # augw's use of the deprecated connect()
        _, cl, _ = control.mixsyn(G, Wp, control.ss([], [], [], [[1.0]]))
    return float(control.linfnorm(cl)[0])


# ----------------------------------------------------------------- design problems of the package
def msd_problem(y="x"):
    """Mass on a Voigt mount with a force actuator, measuring ``y`` (``x``, ``a`` or ``F_T``)."""
    s = control.tf("s")
    noise = {"x": 1e-6, "a": 1e-2, "F_T": 1.0}[y]
    return generalized_plant(mass_spring_damper(), w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=[y],
                             weights={"F_d": 100.0, "F_T": 1e-2 / (s / (2 * np.pi * 100) + 1), "u:F_a": 5e-3},
                             noise={y: noise})


def bar_problem():
    """Rigid bar on two active mounts with second-order weights (12 states)."""
    # Two active mounts; second-order weights (weights of order 2).
    s = control.tf("s")
    wc = 2 * np.pi * 60
    Wf = 2e-3 / (s**2 / wc**2 + 2 * 0.7 * s / wc + 1)
    Wu = 2e-3 * (s / (2 * np.pi * 20) + 1) ** 2 / (s / (2 * np.pi * 400) + 1) ** 2
    return generalized_plant(
        two_mount_bar(), w=["T", "F_d"], u=["front_u", "rear_u"],
        z=["front_F", "rear_F", "u:front_u", "u:rear_u"], y=["front_F", "rear_F"],
        weights={"T": 50.0, "F_d": 100.0, "front_F": Wf, "rear_F": Wf, "u:front_u": Wu, "u:rear_u": Wu},
        noise={"front_F": 1.0, "rear_F": 1.0})


def hydraulic_problem(raw):
    """Mass on Mount D, force actuator; ``raw``: fluid states in raw SI units."""
    return generalized_plant(hydraulic_mass(raw_si_states=raw), w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"],
                             y=["F_T"], weights={"F_d": 100.0, "F_T": 1e-2, "u:F_a": 5e-3}, noise={"F_T": 1.0})


PROBLEMS = {
    "msd_position": lambda: msd_problem("x"),
    "msd_acceleration_D22": lambda: msd_problem("a"),
    "bar_two_active_order2": bar_problem,
    "hydraulic_raw_si": lambda: hydraulic_problem(True),
}
