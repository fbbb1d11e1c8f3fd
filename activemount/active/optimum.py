"""The constrained least-squares optimum of a sinusoidal input, and the stroke-limited bound.

At each frequency the optimum minimises ``sum_k w_k |F_k|^2`` over the complex
command amplitudes ``U`` (:mod:`activemount.active.sinusoidal`): a complex
weighted least-squares problem, ``U* = -(H_u^H W H_u)^-1 H_u^H W H_T T_0``
(one actuator: ``u* = -(G_u^H W G_T) / (G_u^H W G_u) T_0``), within the
limits of :mod:`activemount.active.limits` (discs in the command plane).

For one actuator the objective's level sets are circles about ``u*``, so the
constrained optimum is the Euclidean projection of ``u*`` onto the
intersection of the discs, found exactly among a few candidates (``u*``, its
projection on each disc, the pairwise intersections of the circles: the
feasible candidate nearest to ``u*``, :func:`project_onto_discs`).  For several
actuators the problem is a small second-order cone program (cvxpy).  Where the
discs do not intersect (for example the passive mount already cavitates at
``u = 0``) the result says so in words.

A cap on one output ``k`` (``caps_db={name: c}``) asks
``|F_k| <= 10^(c/20) |F_k,passive|`` at every frequency: ``|H_T,k T_0 +
H_u,k U| <= rho |H_T,k T_0|``, one more disc in the command plane (one
actuator) or one more second-order cone (several), reported as ``"cap on
<name>"`` where it binds.  A 0 dB cap forbids the optimum to move force onto
that path; where no input within the actuator limits meets a cap, the bound
without the caps is kept there and the note says so.  :func:`least_squares_bound` is the
bound every active controller is judged against (``docs/theory.md``, "How
active control is judged").
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..deprecation import renamed_keywords
from ..errors import ParameterError, ShapeError
from .limits import _ON_LIMIT_RTOL, _with_stroke, actuator_limits
from .sinusoidal import _objective, _plant_parts, _setup, _system_result

__all__ = [
    "least_squares_bound",
    "optimal_sinusoidal_input",
    "project_onto_discs",
]

_PASSIVE_WORDS = dict(stroke="exceeds the stroke limit", pressure="cavitates", force="exceeds the peak force")
#: Largest magnitude of a cap (dB): beyond it a cap asks for more reduction than any actuator gives, or for none.
CAP_LIMIT_DB = 60.0
_CAP = "cap on "


def _passive_words(kind):
    return _PASSIVE_WORDS.get(kind, f"exceeds the {kind}")


def _caps(names, caps_db, where):
    """Validated caps: ``[(objective index, output name, amplitude ratio 10^(cap/20))]``.

    A cap names an output of the objective (give it weight 0 to cap a path the objective does not minimise).
    """
    if caps_db is None:
        return []
    if not isinstance(caps_db, dict):
        raise ParameterError(f"{where}: parameter 'caps_db' = {caps_db!r:.60} violates the rule: must be a dict "
                             "output -> cap in dB")
    out = []
    for name, cap in caps_db.items():
        if name not in names:
            raise ParameterError(f"{where}: caps_db key {name!r} violates the rule: a cap names an output of the "
                                 f"objective ({', '.join(names)}); give it weight 0 to cap it without minimising it")
        if isinstance(cap, bool) or not isinstance(cap, (int, float, np.integer, np.floating)) \
                or not np.isfinite(cap) or abs(cap) > CAP_LIMIT_DB:
            raise ParameterError(f"{where}: caps_db[{name!r}] = {cap!r} violates the rule: must be a finite number "
                                 f"of dB within +-{CAP_LIMIT_DB:g} (|F| <= 10^(cap/20) |F_passive|)")
        out.append((names.index(name), name, float(10 ** (cap / 20))))
    return out


def _disc_projection(z, c, r):
    d = z - c
    n = abs(d)
    return z if n <= r else c + r * d / n


def project_onto_discs(point, centers, radii, rtol=1e-9):
    """Euclidean projection of a complex point onto the intersection of discs ``|z - c_i| <= r_i``.

    Exact: the projection onto an intersection of discs is the point itself,
    its projection onto one disc, or an intersection point of two circles; the
    feasible candidate nearest to ``point`` wins.

    Parameters
    ----------
    point : complex
    centers : sequence of complex
    radii : sequence of float
        Negative radii are empty discs.
    rtol : float
        Feasibility tolerance relative to each radius (and to the scale of the problem).

    Returns
    -------
    z : complex
        The projection; for an empty intersection, the candidate with the
        smallest largest violation ``max_i (|z - c_i| - r_i)``.
    active : ndarray of bool
        Discs whose boundary carries ``z``.
    feasible : bool
        False when the intersection is empty.

    Examples
    --------
    >>> z, active, ok = project_onto_discs(3.0 + 0j, [0j, 2 + 0j], [1.0, 2.0])
    >>> complex(round(z.real, 12), round(z.imag, 12)), active.tolist(), ok
    ((1+0j), [True, False], True)
    """
    p = complex(point)
    c = np.asarray(centers, dtype=complex).ravel()
    r = np.asarray(radii, dtype=float).ravel()
    if c.size != r.size:
        raise ShapeError(f"project_onto_discs: {c.size} centers for {r.size} radii")
    if c.size == 0:
        return p, np.zeros(0, bool), True
    scale = max(float(np.max(np.abs(r))), float(np.max(np.abs(c - p))), 1e-300)
    tol = rtol * np.maximum(np.abs(r), 1e-3 * scale)

    def violation(z):
        return np.abs(z - c) - r

    cands = [p] + [_disc_projection(p, ci, max(ri, 0.0)) for ci, ri in zip(c, r)]
    for i in range(c.size):
        for j in range(i + 1, c.size):
            cands += _circle_intersections(c[i], r[i], c[j], r[j])
    cands = np.array(cands, dtype=complex)
    V = np.abs(cands[:, None] - c[None, :]) - r[None, :]
    feasible = np.all(V <= tol[None, :], axis=1)
    if feasible.any():
        idx = np.flatnonzero(feasible)
        k = idx[np.argmin(np.abs(cands[idx] - p))]
        z, ok = cands[k], True
    else:
        k = int(np.argmin(np.max(V / np.maximum(np.abs(r), 1e-3 * scale)[None, :], axis=1)))
        z, ok = cands[k], False
    active = np.abs(violation(z)) <= np.maximum(tol, _ON_LIMIT_RTOL * np.abs(r))
    if ok and abs(z - p) <= 1e-12 * scale:
        active[:] = False  # the free optimum is feasible: nothing is binding
    return complex(z), active, bool(ok)


def _circle_intersections(c1, r1, c2, r2):
    """Intersection points of two circles (0, 1 or 2 complex points)."""
    if r1 < 0 or r2 < 0:
        return []
    d = abs(c2 - c1)
    if d == 0 or d > r1 + r2 or d < abs(r1 - r2):
        return []
    a = (r1**2 - r2**2 + d**2) / (2 * d)
    h = np.sqrt(max(r1**2 - a**2, 0.0))
    e = (c2 - c1) / d
    m = c1 + a * e
    return [m + 1j * h * e, m - 1j * h * e]


# ----------------------------------------------------------------------------- the optimum
def _constraints_at(k, limits, elements_coeffs, MA, MB):
    """Disc constraints ``|a + b U| <= c`` of every limit at frequency index ``k``.

    ``MA`` (2 n_in, n_f) and ``MB`` (2 n_in, n_in, n_f) hold the excitation and
    per-command parts of each input's ``x_A`` (row ``2 j``) and pressure (row ``2 j + 1``).
    Returns ``[(input index, kind, a, b, c)]``.
    """
    cons = []
    for j, lim in enumerate(limits):
        ax, bx = MA[2 * j, k], MB[2 * j, :, k]
        ap, bp = MA[2 * j + 1, k], MB[2 * j + 1, :, k]
        if lim.stroke_limit_m is not None:
            cons.append((j, "stroke", ax, bx, lim.stroke_limit_m))
        if lim.pressure_amplitude_limit_pa is not None:
            cons.append((j, "pressure", ap, bp, lim.pressure_amplitude_limit_pa))
        if lim.force_limit_n is not None:
            c_x, c_p = elements_coeffs[j][0][k], elements_coeffs[j][1][k]
            bpj = 0 * bp if np.isnan(ap) else bp
            apj = 0.0 if np.isnan(ap) else ap
            cons.append((j, "force", c_x * ax + c_p * apj, c_x * bx + c_p * bpj, lim.force_amplitude_limit_n))
    return cons


def _solve_one(r, H, w, cons, f_hz):
    """Minimise ``sum w |r + H U|^2`` over the discs at one frequency.

    Returns ``(U, active limit kinds per input, feasible, note)``.
    """
    nu = H.shape[1]
    sw = np.sqrt(w)
    A, b = sw[:, None] * H, sw * r
    U0 = np.linalg.lstsq(A, -b, rcond=None)[0]
    active = [[] for _ in range(nu)]
    if not cons:
        return U0, active, True, None
    ok0 = all(abs(a + bb @ U0) <= c * (1 + 1e-12) for _, _, a, bb, c in cons)
    if ok0:
        return U0, active, True, None
    if nu == 1:
        const = [(j, kind, a, c) for j, kind, a, bb, c in cons if abs(bb[0]) == 0]
        discs = [(j, kind, -a / bb[0], c / abs(bb[0])) for j, kind, a, bb, c in cons if abs(bb[0]) > 0]
        bad_const = [kind for _, kind, a, c in const if abs(a) > c]
        z, act, ok = project_onto_discs(U0[0], [d[2] for d in discs], [d[3] for d in discs])
        ok = ok and not bad_const
        if not ok:
            # Empty intersection: keep the actuator within its stroke (a mechanical stop) and report the rest.
            stroke = [d for d in discs if d[1] == "stroke"]
            if stroke:
                z = project_onto_discs(U0[0], [d[2] for d in stroke], [d[3] for d in stroke])[0]
            act = [abs(abs(z - d[2]) - d[3]) <= 1e-7 * max(d[3], 1e-300) for d in discs]
        for flag, d in zip(act, discs):
            if flag:
                active[0].append(d[1])
        U = np.array([z])
    else:
        U, act_flags, ok = _socp(A, b, cons, U0)
        for flag, (j, kind, *_rest) in zip(act_flags, cons):
            if flag:
                for jj in range(nu) if j is None else (j,):  # a cap is one constraint on all the commands
                    active[jj].append(kind)
    note = None
    if not ok:
        at0 = sorted({kind for _, kind, a, _bb, c in cons if abs(a) > c * (1 + 1e-9)})
        note = f"no actuator input satisfies every limit at {f_hz:.4g} Hz"
        if at0:
            note += f": the passive mount (u = 0) already {' and '.join(_passive_words(k) for k in at0)}"
        note += "; the stroke-limited input is reported and its violations are listed in the check"
    return U, active, ok, note


def _solve_capped(r, H, w, cons, f_hz):
    """:func:`_solve_one` with the caps; where no input within the actuator limits meets them, without the caps."""
    U, active, ok, note = _solve_one(r, H, w, cons, f_hz)
    caps = [cn for cn in cons if cn[1].startswith(_CAP)]
    if ok or not caps:
        return U, active, ok, note
    U2, active2, ok2, note2 = _solve_one(r, H, w, [cn for cn in cons if not cn[1].startswith(_CAP)], f_hz)
    if not ok2:
        return U2, active2, False, note2
    missed = [cn[1][len(_CAP):] for cn in caps if abs(cn[2] + cn[3] @ U2) > cn[4] * (1 + 1e-6)] or \
        [cn[1][len(_CAP):] for cn in caps]
    return U2, active2, False, (f"no input within the actuator limits meets the cap on {' and '.join(missed)} at "
                                f"{f_hz:.4g} Hz: the bound without the caps is kept there and exceeds them")


def _realify(a, bb):
    """``a + bb U`` (complex) as the real 2-vector ``r + M [Re U; Im U]``."""
    M = np.array([np.concatenate([bb.real, -bb.imag]), np.concatenate([bb.imag, bb.real])])
    return np.array([a.real, a.imag]), M


def _socp_solve(A, b, cons, scale):
    """``min |A U + b|^2`` s.t. ``|a_i + b_i U| <= c_i``: the optimum (or ``None`` if infeasible), in real form."""
    import cvxpy as cp

    nu = A.shape[1]
    z = cp.Variable(2 * nu)
    Ar = np.block([[A.real, -A.imag], [A.imag, A.real]]) * scale
    br = np.concatenate([b.real, b.imag])
    # Each constraint and the objective in their own scale: disc radii of 1e-4 m next to forces of 1e2 N
    # otherwise cost the interior-point solver its accuracy.
    nb = max(float(np.linalg.norm(br)), 1e-300)
    cons_cp = []
    for _, _, a, bb, c in cons:
        if c <= 0:
            return None
        r, M = _realify(a, bb * scale)
        cons_cp.append(cp.norm(r / c + (M / c) @ z) <= 1.0)
    prob = cp.Problem(cp.Minimize(cp.sum_squares((Ar / nb) @ z + br / nb)), cons_cp)
    try:
        prob.solve(solver="CLARABEL")
    except cp.error.SolverError:
        return None
    if prob.status not in ("optimal", "optimal_inaccurate") or z.value is None:
        return None
    v = np.asarray(z.value)
    return (v[:nu] + 1j * v[nu:]) * scale


def _socp(A, b, cons, U0):
    """Several actuators: ``min |A U + b|^2`` s.t. ``|a_i + b_i U| <= c_i`` as a second-order cone program (cvxpy).

    Returns ``(U, on-limit flags per constraint, feasible)``; for an empty
    intersection, the optimum within the stroke discs only.
    """
    scale = max(float(np.max(np.abs(U0))), 1e-9)
    U = _socp_solve(A, b, cons, scale)
    ok = U is not None
    if not ok:
        # Empty intersection: keep every actuator within its stroke (always feasible: x_A = 0 at U = 0).
        stroke = [cn for cn in cons if cn[1] == "stroke"]
        U = _socp_solve(A, b, stroke, scale) if stroke else None
        if U is None:
            U = np.zeros(A.shape[1], complex)
    act = [abs(a + bb @ U) >= c * (1 - 1e-5) for _, _, a, bb, c in cons]
    return U, act, ok


def _optimise(f, HT, Hu, weights, MA, MB, limits, elements, caps=()):
    """The constrained optimum at every frequency: ``(U (nu, nf), active (nu, nf) str, feasible (nf,), notes)``.

    ``caps``: ``[(objective index, name, ratio)]`` (:func:`_caps`), one disc or cone per capped output.
    """
    nu = Hu.shape[1]
    coeffs = [el.actuator_force_coefficients(f) for el in elements]
    U = np.zeros((nu, f.size), complex)
    active = np.full((nu, f.size), "", dtype=object)
    feasible = np.ones(f.size, bool)
    notes = []
    for k in range(f.size):
        cons = _constraints_at(k, limits, coeffs, MA, MB)
        cons += [(None, _CAP + name, HT[i, k], Hu[i, :, k], rho * abs(HT[i, k])) for i, name, rho in caps]
        U[:, k], act, feasible[k], note = _solve_capped(HT[:, k], Hu[:, :, k], weights, cons, f[k])
        for j in range(nu):
            active[j, k] = "+".join(act[j])
        if note:
            notes.append(note)
    return U, active.astype(str), feasible, notes


@renamed_keywords(torque="torque_nm")
def optimal_sinusoidal_input(system, f_hz, objective=None, torque_nm=1.0, stroke_limit_m=None, *,
                             limits="device", static_torque_nm=0.0, caps_db=None):
    """Actuator amplitude and phase that minimise the transmitted forces within the actuator limits.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount.
    f_hz : array_like
        Frequencies (Hz, > 0).
    objective : None, list of str or dict
        Force outputs to minimise: ``None`` weights every transmitted force
        equally; a list weights the named outputs equally; a dict maps output
        names to non-negative weights.
    torque_nm : float
        Torque amplitude ``T_0`` (N m); ``torque`` is its deprecated name.
    stroke_limit_m : float or sequence, optional
        Shorthand that replaces the stroke limit of ``limits`` (m, per input or one for all).
    limits : "device", None or dict
        The limits honoured (:func:`actuator_limits`): by default every
        actuator's stroke and peak force and the cavitation limit; ``None``
        for the unconstrained least-squares optimum.
    static_torque_nm : float
        Static torque (N m) for the static fluid pressure.
    caps_db : dict, optional
        Output of the objective -> cap in dB: ``|F_k| <= 10^(cap/20) |F_k,passive|`` at every frequency
        (0 dB: the input may not add force to that path; within +-60 dB).

    Returns
    -------
    SinusoidalInputResult
        With :attr:`~SinusoidalInputResult.active_limit` (which limit binds
        where, a cap as ``"cap on <output>"``) and :attr:`~SinusoidalInputResult.check` (stroke, pressure and
        force against the device limits; an unconstrained optimum is checked
        against the device limits too, and its violations are listed).

    Examples
    --------
    >>> import activemount as am
    >>> system = am.load_system(am.io.shipped_file("systems", "powertrain_1active_3passive.toml"))
    >>> res = optimal_sinusoidal_input(system, np.linspace(5, 50, 46), torque_nm=100.0)
    >>> res.X_A.shape, res.forces_active.shape           # (input, frequency), (output, frequency)
    ((1, 46), (12, 46))
    >>> bool(res.X_A.max() <= 1e-3 * (1 + 1e-9)), bool(res.check.ok.all())
    (True, True)
    """
    f, T0, active = _setup(system, f_hz, torque_nm)
    names, weights = _objective(system, objective)
    caps = _caps(names, caps_db, "optimal_sinusoidal_input")
    lims = _with_stroke(actuator_limits(system, limits, static_torque_nm=static_torque_nm), stroke_limit_m,
                        len(active))
    device = lims if limits is not None else _with_stroke(
        actuator_limits(system, "device", static_torque_nm=static_torque_nm), stroke_limit_m, len(active))
    HT, Hu, MA, MB = _plant_parts(system, f, names, lims, T0)
    elements = [system.elements[e] for _, e in active]
    U, act, feasible, notes = _optimise(f, HT, Hu, weights, MA, MB, lims, elements, caps)
    res = _system_result(system, f, names, weights, T0, U, (HT, Hu, MA, MB), lims, device, act, feasible, notes)
    return dataclasses.replace(res, caps_db={name: float(caps_db[name]) for _, name, _ in caps}) if caps else res


def least_squares_bound(system, f_hz, *, outputs=None, torque_nm=100.0, limits="device", static_torque_nm=0.0,
                        caps_db=None):
    """The per-frequency least-squares bound of the transmitted forces within the actuator limits.

    The same computation as :func:`optimal_sinusoidal_input` (the judging
    definition of ``docs/theory.md#judging``): at each frequency the input that
    minimises the sum of ``|F|^2`` over ``outputs`` for the torque amplitude
    ``torque_nm``, radially projected (one actuator) or cone-constrained
    (several) onto the limits.

    Parameters
    ----------
    system : MountingSystem
    f_hz : array_like
        Frequencies, Hz (> 0).
    outputs : list of str or dict, optional
        Force outputs (or output -> weight); default every transmitted force.
    torque_nm : float or array_like
        Torque amplitude (N m), or one per frequency (an engine order's amplitude at each speed).
    limits : "device", None or dict
        See :func:`actuator_limits`.
    static_torque_nm : float
        Static torque (N m) for the static fluid pressure.
    caps_db : dict, optional
        Output -> cap in dB on its force relative to passive at every frequency (see
        :func:`optimal_sinusoidal_input`).

    Returns
    -------
    SinusoidalInputResult
        ``command`` (complex u), ``forces_active`` (residual forces),
        ``reduction_db`` per frequency, ``reduction_db_band``,
        ``active_limit``, ``check``.
    """
    return optimal_sinusoidal_input(system, f_hz, objective=outputs, torque_nm=torque_nm, limits=limits,
                                    static_torque_nm=static_torque_nm, caps_db=caps_db)
