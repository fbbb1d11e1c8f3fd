"""Linear time-varying hydraulic mount: ``C_1(t)`` switching between stages ([Review] section 3).

``[Review]`` is the hydraulic-mount review ("Motion and Vibration Control Using
Passive and Active Hydraulic Mounts", docs/references.md; see also He and Singh
(2007)); the model and its limits are in docs/theory.md#ltv.

Within a stage the mount is linear with a constant top-chamber compliance
``C_k``; the stage changes when the upper-chamber gauge pressure ``p_1``
crosses a stage boundary.  The response is built *semi-analytically*: on
each output interval the input rate ``x_dot`` is taken linear (first-order
hold) and the state is propagated exactly with the matrix exponential of the
stage's system augmented by the input and its slope; when ``p_1`` leaves the
stage during an interval, the crossing instant is found by root finding on
that same exponential solution, the state (pressures and flows) is carried
over unchanged (continuity), and the rest of the interval is propagated with
the next stage's exponential.

States are ``p_1``, ``p_2``, ``q_i`` (and ``q_d`` for a free decoupler), in
the physical reference units of :meth:`HydraulicMount.state_units`; ``p_2``
is kept as a state (rather than eliminated by volume balance) because the
volume stored in the upper chamber, ``integral C_1(p) dp``, changes form at
every switch.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from ..errors import ParameterError
from ..validation import check, checked_replace
from .hydraulic import HydraulicMount

__all__ = ["LTVHydraulicMount", "LTVSolution", "ltv_response"]


@dataclass(frozen=True)
class LTVHydraulicMount:
    """Hydraulic mount whose ``C_1`` switches between stages of ``p_1``.

    Stage ``k`` holds for ``b_{k-1} <= p_1 < b_k`` (``b_{-1} = -inf``,
    ``b_n = +inf``) with compliance ``compliances[k]``; every other parameter
    is the base mount's (its own ``C_1`` is not used).

    Examples
    --------
    >>> from activemount.mounts import MOUNT_D
    >>> m = LTVHydraulicMount(MOUNT_D, boundaries_pa=(-6e4, 1e5), compliances=(6e-11, 2.5e-11, 1e-11))
    >>> m.stage_of(0.0), m.stage_of(2e5)
    (1, 2)
    """

    base: HydraulicMount
    """Linear mount supplying ``k_r, b_r, A_r, C_2, I_i, R_i`` (and ``I_d, R_d``)."""
    boundaries_pa: tuple = ()
    """Stage boundaries of the gauge pressure ``p_1`` in Pa, strictly increasing (may be empty)."""
    compliances: tuple = (2.5e-11,)
    """Top-chamber compliance of each stage in m^5/N (> 0), one more than boundaries."""

    model = "hydraulic_ltv"

    def __post_init__(self):
        where = type(self).__name__
        if not isinstance(self.base, HydraulicMount):
            raise ParameterError(f"{where}: parameter 'base' = {self.base!r} violates the rule: "
                                 "must be a HydraulicMount")
        b = check("boundaries_pa", np.asarray(self.boundaries_pa, dtype=float), shape=(None,), increasing=True,
                  where=where)
        c = check("compliances", np.asarray(self.compliances, dtype=float), shape=(b.size + 1,), positive=True,
                  where=where)
        object.__setattr__(self, "boundaries_pa", tuple(float(v) for v in b))
        object.__setattr__(self, "compliances", tuple(float(v) for v in c))

    @classmethod
    def single_stage(cls, base):
        """One stage with the base mount's ``C_1``: the linear model itself."""
        return cls(base, (), (base.C_1,))

    @classmethod
    def from_nonlinear(cls, model, boundaries_pa=(-6e4, 1e5), x_m=0.0, vacuum_floor_pa=-0.98e5,
                       stiff_ceiling_pa=4e5):
        """Stages approximating a nonlinear ``C_1(p_1)`` law by secant compliances.

        Stage ``k`` gets ``(V_1(hi) - V_1(lo)) / (hi - lo)`` of the nonlinear
        law over its pressure interval; the open end stages are closed at
        ``vacuum_floor_pa`` (near full vacuum) and ``stiff_ceiling_pa``.

        Parameters
        ----------
        model : NonlinearHydraulicMount
            Source of the law and of the other parameters (fixed decoupler,
            small-signal track, ``C_2`` at ``x_m``).
        boundaries_pa : tuple of float
            Stage boundaries (Pa gauge).
        x_m : float
            Mean displacement (m) at which ``C_2`` is taken.
        """
        where = f"{cls.__name__}.from_nonlinear"
        b = check("boundaries_pa", np.asarray(boundaries_pa, dtype=float), shape=(None,), increasing=True, where=where)
        lo = check("vacuum_floor_pa", vacuum_floor_pa, shape=(), upper=float(b[0]) if b.size else np.inf, where=where)
        hi = check("stiff_ceiling_pa", stiff_ceiling_pa, shape=(), lower=float(b[-1]) if b.size else -np.inf,
                   where=where)
        edges = np.concatenate([[lo], b, [hi]])
        V = model.top.volume(edges)
        comp = tuple(float(c) for c in np.diff(V) / np.diff(edges))
        return cls(model.quasi_linear(x_m=x_m, fixed_decoupler=True), tuple(b), comp)

    def replace(self, **changes):
        """Copy with some parameters changed (validated again)."""
        return checked_replace(self, changes)

    @property
    def n_stages(self):
        """Number of stages."""
        return len(self.compliances)

    def stage_of(self, p_1):
        """Index of the stage that holds at gauge pressure ``p_1`` (Pa)."""
        return bisect.bisect_right(self.boundaries_pa, float(p_1))

    def compliance(self, p_1):
        """Piecewise-constant ``C_1(p_1)`` in m^5/N."""
        return self.compliances[self.stage_of(p_1)]

    def volume(self, p_1):
        """Stored volume ``integral_0^p_1 C_1 dp`` in m^3 (piecewise linear)."""
        edges = (-np.inf,) + self.boundaries_pa + (np.inf,)

        def integ(p):  # integral from 0 to p
            total, a, sgn = 0.0, 0.0, 1.0
            if p < 0:
                a, p, sgn = p, 0.0, -1.0
            for k, C in enumerate(self.compliances):
                lo, hi = max(edges[k], a), min(edges[k + 1], p)
                if hi > lo:
                    total += C * (hi - lo)
            return sgn * total

        return integ(float(p_1))

    def stage_mount(self, k):
        """The linear mount of stage ``k``."""
        return self.base.replace(C_1=self.compliances[k])

    def equilibrium_pressure(self, x0):
        """Static gauge pressure (Pa) at displacement ``x0`` (m): ``V_1(p) + C_2 p = A_r x0``."""
        V = self.base.A_r * float(x0)
        if V == 0.0:
            return 0.0
        f = lambda p: self.volume(p) + self.base.C_2 * p - V  # noqa: E731
        span = abs(V) / self.base.C_2 * 2 + 1.0
        return float(scipy.optimize.brentq(f, -span, span, xtol=1e-12, rtol=1e-14))

    # -------------------------------------------------------------- matrices
    def state_units(self):
        """Reference units ``(p_ref, q_ref)`` of the scaled states (those of the base mount)."""
        return self.base.state_units()

    def _matrices(self, k):
        """Scaled ``A`` and ``B`` (input ``x_dot`` in m/s) of stage ``k``."""
        m, C1 = self.base, self.compliances[k]
        C2, Ii, Ri, A = m.C_2, m.I_i, m.R_i, m.A_r
        if m.free_decoupler:
            Id, Rd = m.I_d, m.R_d
            Am = np.array([[0, 0, -1 / C1, -1 / C1], [0, 0, 1 / C2, 1 / C2],
                           [1 / Ii, -1 / Ii, -Ri / Ii, 0], [1 / Id, -1 / Id, 0, -Rd / Id]])
            Bm = np.array([A / C1, 0.0, 0.0, 0.0])
        else:
            Am = np.array([[0, 0, -1 / C1], [0, 0, 1 / C2], [1 / Ii, -1 / Ii, -Ri / Ii]])
            Bm = np.array([A / C1, 0.0, 0.0])
        p_ref, q_ref = self.state_units()
        s = np.array([p_ref, p_ref] + [q_ref] * (Am.shape[0] - 2))
        return Am * s[None, :] / s[:, None], Bm / s, s

    def _augmented(self, k):
        """Generator of ``[z, u, u']`` with ``u = x_dot`` (scaled by 1 m/s)."""
        A, B, _ = self._matrices(k)
        n = A.shape[0]
        M = np.zeros((n + 2, n + 2))
        M[:n, :n], M[:n, n], M[n, n + 1] = A, B, 1.0
        return M


@dataclass
class LTVSolution:
    """Raw result of :func:`ltv_response`: physical states on the time grid and the switches."""

    time: np.ndarray
    """Time grid in s."""
    states: np.ndarray
    """Physical states ``(p_1, p_2, q_i[, q_d])``, shape ``(n, len(time))``."""
    stage: np.ndarray
    """Stage index at each time."""
    switch_times: list
    """Instants (s) at which ``p_1`` crossed a stage boundary."""
    switch_stages: list
    """``(from, to)`` stage pair of each switch."""


def ltv_response(model, time, x_dot, x0=0.0, max_switches_per_step=8):
    """Response of an LTV mount on a uniform time grid (semi-analytical).

    Parameters
    ----------
    model : LTVHydraulicMount
    time : 1-D array
        Uniform, increasing time grid in s.
    x_dot : 1-D array
        Displacement rate (m/s) at the grid times (linear in between).
    x0 : float
        Displacement (m) at ``time[0]``; the mount starts at rest in static equilibrium there.
    max_switches_per_step : int
        Bound on stage changes inside one interval (guards against chattering).

    Returns
    -------
    LTVSolution
    """
    time = check("time", time, shape=(None,), increasing=True, where="ltv_response")
    u = check("x_dot", x_dot, shape=(time.size,), where="ltv_response")
    h = float(time[1] - time[0]) if time.size > 1 else 0.0
    if time.size > 2 and not np.allclose(np.diff(time), h, rtol=1e-9, atol=0):
        raise ParameterError("ltv_response: parameter 'time' violates the rule: must be uniformly spaced")
    n = 4 if model.base.free_decoupler else 3
    gens = [model._augmented(k) for k in range(model.n_stages)]
    steps = [scipy.linalg.expm(M * h) for M in gens]
    scale = model._matrices(0)[2]
    bnd = model.boundaries_pa
    p_ref = scale[0]

    p0 = model.equilibrium_pressure(x0)
    z = np.zeros(n)
    z[0] = z[1] = p0 / p_ref
    k = model.stage_of(p0)
    out = np.empty((n, time.size))
    stage = np.empty(time.size, dtype=int)
    out[:, 0], stage[0] = z, k
    sw_t, sw_k = [], []
    for i in range(time.size - 1):
        slope = (u[i + 1] - u[i]) / h
        Z = np.concatenate([z, [u[i], slope]])
        Zn = steps[k] @ Z
        t0, rem, count = 0.0, h, 0
        while True:
            p_end = Zn[0] * p_ref
            lo = bnd[k - 1] if k > 0 else -np.inf
            hi = bnd[k] if k < len(bnd) else np.inf
            if lo <= p_end < hi:
                break
            count += 1
            if count > max_switches_per_step:
                raise ParameterError(f"ltv_response: more than {max_switches_per_step} stage switches in one "
                                     f"interval at t = {time[i]:g} s; refine the time grid")
            target, k_new = (hi, k + 1) if p_end >= hi else (lo, k - 1)
            M = gens[k]
            g = lambda tau: (scipy.linalg.expm(M * tau) @ Z)[0] * p_ref - target  # noqa: E731, B023 (used here)
            # the start of the sub-interval lies inside stage k (or on its boundary): bracket (0, rem]
            g0 = Z[0] * p_ref - target
            if g0 == 0.0 or np.sign(g0) == np.sign(g(rem)):
                tau = 0.0
            else:
                tau = scipy.optimize.brentq(g, 0.0, rem, xtol=1e-14 * max(h, 1e-300), rtol=1e-12)
            Z = scipy.linalg.expm(M * tau) @ Z
            t0 += tau
            rem = h - t0
            sw_t.append(float(time[i] + t0))
            sw_k.append((k, k_new))
            k = k_new
            if rem <= 1e-12 * h:  # crossing at the end of the interval: the next one starts in stage k
                Zn = Z
                break
            Zn = scipy.linalg.expm(gens[k] * rem) @ Z
        z = Zn[:n]
        out[:, i + 1], stage[i + 1] = z, k
    return LTVSolution(time=time, states=out * scale[:, None], stage=stage, switch_times=sw_t, switch_stages=sw_k)
