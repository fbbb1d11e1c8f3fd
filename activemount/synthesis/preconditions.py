"""Preconditions of H2 / H-infinity synthesis, checked before any solver runs.

The standard assumptions (Doyle, Glover, Khargonekar & Francis 1989; the
``sb10ad``/``sb10fd``/``sb10hd`` documentation, assumptions A1-A4)::

    (A1) (A, B2) stabilisable and (C2, A) detectable
    (A2) D12 full column rank, D21 full row rank
    (A3) [A - jwI, B2; C1, D12] full column rank for every real w
    (A4) [A - jwI, B1; C2, D21] full row rank for every real w
    (H2) D11 = 0 (otherwise every closed loop has an infinite H2 norm)

With a measured reference (an exogenous input among the measurements, a
two-degree-of-freedom design) the same conditions apply: its ``y`` row of
``D21`` holds the input's own weight (and its sensor noise, if any), so A2
holds even for an exact reference unless the rows are dependent (the same
reference measured twice), and the message then names it.

Violations made slycot hang (docs/theory.md#numerics, item 3: ``D12 = 0``), so each one is a
:class:`~activemount.errors.PreconditionError` that names the condition, the
signals involved and the usual fix.  Rank decisions use singular values
relative to the norm of the tested matrix (tolerances are relative because
the scaled plant still mixes N, m and m/s).

A3/A4 are tested without a frequency sweep: with ``D12`` of full column rank,
``[A - sI, B2; C1, D12]`` loses rank exactly at the unobservable modes of
``(C1r, A - B2 D12^+ C1)``, ``C1r = (I - D12 D12^+) C1``; those are
eigenvalues of ``A - B2 D12^+ C1``, so only its eigenvalues on the imaginary
axis need a Hautus test (dually for A4).
"""

from __future__ import annotations

import numpy as np

from ..deprecation import moved_getattr, renamed_keywords
from ..errors import PreconditionError
from ..validation import check, check_choice

__all__ = ["check_preconditions", "RANK_RTOL", "AXIS_RTOL", "NORMS"]

#: Relative singular-value threshold of the rank tests.
RANK_RTOL = 1e-9
#: An eigenvalue ``lam`` counts as on the imaginary axis if ``|Re lam| <= AXIS_RTOL * max(1, |lam|)``.
AXIS_RTOL = 1e-8
#: Closed-loop norms whose preconditions are known: ``"hinf"`` (H-infinity), ``"h2"``, ``"lqg"`` (the H2 norm of
#: the LQG cost).  ``OBJECTIVES`` is its deprecated name.
NORMS = ("hinf", "h2", "lqg")


def _fmt_s(lam):
    lam = complex(lam)
    if abs(lam.imag) <= 1e-12 * max(1.0, abs(lam)):
        return f"s = {lam.real:.6g}"
    sign = "+" if lam.imag >= 0 else "-"
    return f"s = {lam.real:.4g} {sign} {abs(lam.imag):.6g}j ({abs(lam.imag) / (2 * np.pi):.4g} Hz)"


def _rank_deficient(M, rtol):
    if M.size == 0:
        return False
    s = np.linalg.svd(M, compute_uv=False)
    scale = max(np.linalg.norm(M, 2), np.finfo(float).tiny)
    return s.size < min(M.shape) or s[-1] <= rtol * scale


def _rank(M, rtol):
    """Numerical rank with the relative tolerance of :func:`_rank_deficient`."""
    return int(np.linalg.matrix_rank(M, tol=rtol * np.linalg.norm(M, 2))) if np.any(M) else 0


def _mode_names(vec, labels, k=3):
    """The states that carry most of a mode (for the message)."""
    mag = np.abs(vec)
    order = np.argsort(mag)[::-1][:k]
    return ", ".join(str(labels[i]) for i in order if mag[i] > 1e-3 * mag.max())


def _uncontrollable_modes(A, B, rtol, stable_too=False):
    """Eigenvalues with Re >= 0 (all if ``stable_too``) that fail the Hautus test ``[A - lam I, B]``."""
    n = A.shape[0]
    lam, V = np.linalg.eig(A)
    bad = []
    scale = max(np.linalg.norm(A, 2), np.linalg.norm(B, 2) if B.size else 0.0, 1e-300)
    for k, l in enumerate(lam):
        if not stable_too and l.real < -AXIS_RTOL * max(1.0, abs(l)):
            continue
        M = np.hstack([A - l * np.eye(n), B])
        s = np.linalg.svd(M, compute_uv=False)
        if s[-1] <= rtol * max(scale, abs(l)):
            bad.append((l, V[:, k]))
    return bad


@renamed_keywords(objective="norm")
def check_preconditions(gp, norm="hinf", *, rtol=RANK_RTOL):
    """Raise :class:`PreconditionError` if the plant violates a synthesis precondition.

    Parameters
    ----------
    gp : GeneralizedPlant
        The (scaled) problem; see :func:`activemount.synthesis.as_generalized_plant`.
    norm : {"hinf", "h2", "lqg"}
        The closed-loop norm minimised: ``"hinf"`` (H-infinity), ``"h2"``, or
        ``"lqg"`` (the H2 norm of the LQG cost).  ``"h2"`` and ``"lqg"`` also
        require ``D11 = 0``.  ``objective`` is its deprecated name.
    rtol : float
        Relative rank tolerance.

    Returns
    -------
    dict
        The smallest relative singular values found in each test (diagnostics).
    """
    check_choice("norm", norm, NORMS, where="check_preconditions")
    rtol = check("rtol", rtol, shape=(), positive=True, upper=1e-2, where="check_preconditions")
    b = gp.blocks(scaled=True)
    A, B1, B2, C1, C2 = b["A"], b["B1"], b["B2"], b["C1"], b["C2"]
    D11, D12, D21 = b["D11"], b["D12"], b["D21"]
    n = A.shape[0]
    w, u, z, y = gp.w, gp.u, gp.z, gp.y
    states = list(gp.P.state_labels) if n else []
    diag = {}

    # A1: stabilisable / detectable.
    for lam, vec in _uncontrollable_modes(A, B2, rtol):
        raise PreconditionError(
            f"(A, B2) is not stabilisable: the mode at {_fmt_s(lam)} (not stable; states "
            f"{_mode_names(vec, states)}) cannot be moved by the control inputs {u}. Make an actuator act on "
            "that mode, or remove it from the plant (e.g. a rigid-body mode: add a support stiffness; "
            "an unstable or integrating weight: move its pole into the left half plane)")
    for lam, _vec in _uncontrollable_modes(A.T, C2.T, rtol):
        raise PreconditionError(
            f"(C2, A) is not detectable: the mode at {_fmt_s(lam)} (not stable) is not seen by the "
            f"measurements {y}. Measure a signal that sees it (another sensor or axis), or remove the mode "
            "(an unstable or integrating weight: move its pole into the left half plane)")

    # A2: rank of D12, D21.
    if _rank_deficient(D12, rtol) or D12.shape[0] < D12.shape[1] or not np.any(D12):
        r = _rank(D12, rtol)
        raise PreconditionError(
            f"D12 ({D12.shape[0]}x{D12.shape[1]}) must have full column rank {D12.shape[1]} but has rank {r}: "
            f"the control inputs {u} do not all reach the performance outputs {z} directly, so the "
            "optimal controller would have unbounded gain. Add a weight on the actuator command "
            "(a z entry 'u:<input>' with a weight, e.g. 'u:" + u[0] + "')")
    if _rank_deficient(D21, rtol) or D21.shape[1] < D21.shape[0] or not np.any(D21):
        r = _rank(D21, rtol)
        scale = max(np.linalg.norm(D21, 2), np.finfo(float).tiny)
        clean = [y[i] for i in range(len(y)) if np.linalg.norm(D21[i]) <= rtol * scale] or y
        refs = [s for s in y if s in getattr(gp, "y_reference", ())]
        why = (f" A measured reference ({', '.join(refs)}) is the exogenous input itself, so its row holds that "
               "input's weight; measured twice, or with a sensor that sees only that input, the rows are "
               "dependent: give the reference its own sensor noise." if refs else "")
        raise PreconditionError(
            f"D21 ({D21.shape[0]}x{D21.shape[1]}) must have full row rank {D21.shape[0]} but has rank {r}: "
            f"the measurements {clean} are not corrupted directly by an exogenous input (noise), so the optimal "
            f"estimator would have unbounded gain.{why} Add sensor noise on each measurement "
            "(noise={'" + clean[0] + "': <noise level in the measurement's unit>})")
    diag["D12_sv_min"] = float(np.linalg.svd(D12, compute_uv=False)[-1] / np.linalg.norm(D12, 2))
    diag["D21_sv_min"] = float(np.linalg.svd(D21, compute_uv=False)[-1] / np.linalg.norm(D21, 2))

    # A3: P12 has no zeros on the imaginary axis.
    if n:
        Dp = np.linalg.pinv(D12)
        Ar = A - B2 @ Dp @ C1
        Cr = C1 - D12 @ (Dp @ C1)
        _axis_zero_check(np.linalg.eigvals(Ar), lambda l: np.vstack([Ar - l * np.eye(n), Cr]), rtol,
                         "P12 = [A - jwI, B2; C1, D12]",
                         f"the performance outputs {z} do not see the control inputs {u} at that frequency "
                         "(typically an undamped mode or an integrator in the plant or an output weight). "
                         "Add damping, move the weight's pole off the axis, or weigh an output that sees "
                         "that mode")
        Dq = np.linalg.pinv(D21)
        Aq = A - B1 @ Dq @ C2
        Bq = B1 - (B1 @ Dq) @ D21
        _axis_zero_check(np.linalg.eigvals(Aq), lambda l: np.hstack([Aq - l * np.eye(n), Bq]), rtol,
                         "P21 = [A - jwI, B1; C2, D21]",
                         f"the exogenous inputs {w} do not excite the measurements {y} at that frequency "
                         "(typically an undamped mode or an integrator in the plant or an input weight). "
                         "Add damping, move the weight's pole off the axis, or add an exogenous input there")

    # H2: strictly proper w -> z.
    if norm in ("h2", "lqg") and np.any(np.abs(D11) > rtol * max(1.0, np.abs(b["D12"]).max())):
        i, j = np.unravel_index(np.argmax(np.abs(D11)), D11.shape)
        raise PreconditionError(
            f"D11 is not zero (largest entry {D11[i, j]:.3g} from '{w[j]}' to '{z[i]}'): every closed loop "
            "has an infinite H2 norm. Make the path from that exogenous input to that performance output "
            "strictly proper (e.g. a low-pass input/noise weight), or use the H-infinity norm")
    return diag


def _axis_zero_check(lam, M_of, rtol, what, why):
    for l in lam:
        if abs(l.real) > AXIS_RTOL * max(1.0, abs(l)):
            continue
        l_axis = 1j * l.imag
        M = M_of(l_axis)
        s = np.linalg.svd(M, compute_uv=False)
        scale = max(np.linalg.norm(M_of(0.0), 2), abs(l), 1e-300)
        if s[-1] <= max(rtol * scale, 1e-7 * scale):
            raise PreconditionError(
                f"{what} loses rank at {_fmt_s(l_axis)}: a zero on the imaginary axis; {why}")


#: Deprecated names (activemount.deprecation.RENAMED_NAMES) resolve with a warning.
__getattr__ = moved_getattr(__name__)
