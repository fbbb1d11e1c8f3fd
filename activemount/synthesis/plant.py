"""Generalized plant ``[w, u] -> [z, y]`` from a named plant, with weights and scaling.

The builder takes any ``control.StateSpace`` with named inputs and outputs
(for the 6-DOF powertrain: input ``T`` and ``<mount>_u``, outputs
``<mount>_F<axis>``, ``x, ..., rz``) and forms the partitioned plant used by
every synthesis routine::

    w = [weighted exogenous inputs..., sensor noises "n:<y>"...]
    u = [control inputs...]
    z = [W_z * plant outputs..., W_u * control inputs ("u:<name>")...]
    y = [measured outputs or measured exogenous inputs (references) + W_n * noise...]

A measurement may be an exogenous plant input (a measured torque or
engine-order reference ``T``): the controller then designs feedforward from
the reference and feedback from the sensors together (two degrees of
freedom).  Controllers' inputs carry the measured signals' names (``T``,
``engine_Fr``) and their outputs the actuator inputs (``engine_u``), so
:func:`close_loop` (or ``control.interconnect``) closes the loop with the
physical plant by names.

Weights are constants or SISO ``control`` systems, one per signal, in physical
terms: an input weight maps the normalized exogenous signal to the physical one
(``T = W_T * w_T``, e.g. ``W_T = 100`` N m); an output weight maps the physical
output to the normalized performance signal (``z_F = W_F * F``, e.g. ``1/500``
per N).  The H-infinity / H2 norm of the normalized closed loop is the norm
the design minimises, so ``w`` and ``z`` are never rescaled afterwards.

Numerical scaling (docs/theory.md#numerics, item 1: hydraulic states span 1e-5 m^3/s to 1e5 Pa, the
raw ``A`` had condition ~1e17) changes only what leaves that norm
unchanged: a diagonal state similarity (slycot ``tb01id`` balancing of
``[A B; C 0]``), the units of ``u`` and of ``y``.  A controller designed on the
scaled plant maps ``y_s -> u_s``; :meth:`GeneralizedPlant.unscale_controller`
returns it in physical units (``K = S_u K_s S_y^-1``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np

from ..errors import ParameterError, ShapeError
from ..validation import check, check_choice
from .loop import SENSED_PREFIX, sensed_plant

__all__ = [
    "GeneralizedPlant",
    "generalized_plant",
    "as_generalized_plant",
    "lower_lft",
    "as_weight",
    "EFFORT_PREFIX",
    "NOISE_PREFIX",
    "PERF_PREFIX",
    "DISTURBANCE_PREFIX",
    "PLANT_INPUT_PREFIX",
    "SCALING_MODES",
]

#: Prefix of a performance output that is a control input ("u:front_u").
EFFORT_PREFIX = "u:"
#: Prefix of the exogenous input that is the noise on a measurement ("n:front_Fr").
NOISE_PREFIX = "n:"
#: Prefix of a performance output whose signal is also measured ("z:front_Fr").
PERF_PREFIX = "z:"
#: Prefix of an exogenous input added to a control input at the plant input ("d:front_u"): an input
#: disturbance, whose channel to ``"s:<u>"`` is the input sensitivity ``S`` (docs/theory.md#margins).
DISTURBANCE_PREFIX = "d:"
#: Prefix of a performance output that is the total plant input ``u + d`` of a control input ("s:front_u").
PLANT_INPUT_PREFIX = "s:"
#: Accepted ``scaling`` choices.
SCALING_MODES = ("auto", "none")

_WHERE = "generalized_plant"


def _ss(A, B, C, D, inputs, outputs, states=None, name=None):
    A, B, C, D = (np.atleast_2d(np.asarray(M, float)) for M in (A, B, C, D))
    n = A.shape[0] if A.size else 0
    A = A.reshape(n, n)
    B = B.reshape(n, len(inputs))
    C = C.reshape(len(outputs), n)
    D = D.reshape(len(outputs), len(inputs))
    kw = dict(inputs=list(inputs), outputs=list(outputs), name=name)
    if states is not None and n:
        kw["states"] = list(states)
    return control.ss(A, B, C, D, **kw)


def as_weight(value, name, where=_WHERE):
    """A weight as a SISO ``control.StateSpace`` (constants become static gains).

    Parameters
    ----------
    value : float or control.LTI
        Constant (non-zero, finite) or a stable, proper SISO system.
    name : str
        Signal name for the error message.
    where : str
        Context prefix of the message.

    Returns
    -------
    control.StateSpace
        SISO, input ``"in"``, output ``"out"``; no states for a constant.

    Raises
    ------
    ParameterError
        For a zero, improper, unstable or discrete-time weight.
    ShapeError
        For a system that is not SISO.
    """
    if isinstance(value, control.LTI):
        if value.ninputs != 1 or value.noutputs != 1:
            raise ShapeError(f"{where}: weight of '{name}' must be SISO, got {value.noutputs}x{value.ninputs}")
        if not value.isctime():
            raise ParameterError(f"{where}: weight of '{name}' must be continuous time")
        if isinstance(value, control.TransferFunction):
            num, den = value.num[0][0], value.den[0][0]
            if len(np.trim_zeros(num, "f")) > len(np.trim_zeros(den, "f")):
                raise ParameterError(f"{where}: weight of '{name}' is improper (more zeros than poles); "
                                     "add a high-frequency pole")
            sys = control.tf2ss(value, method="scipy")
        else:
            sys = control.ss(value)
        if sys.nstates and np.max(np.linalg.eigvals(sys.A).real) >= 0:
            raise ParameterError(f"{where}: weight of '{name}' must be stable (poles {np.linalg.eigvals(sys.A)}); "
                                 "move its poles into the left half plane")
        return _ss(sys.A, sys.B, sys.C, sys.D, ["in"], ["out"])
    g = check(f"weight of '{name}'", value, shape=(), where=where)
    if g == 0:
        raise ParameterError(f"{where}: parameter 'weight of {name}' = 0 violates the rule: must be non-zero")
    return _ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[g]], ["in"], ["out"])


def _blockdiag(systems):
    """Block-diagonal (parallel, unconnected) StateSpace of SISO weights."""
    As, Bs, Cs, Ds = [], [], [], []
    for s in systems:
        As.append(np.asarray(s.A).reshape(s.nstates, s.nstates))
        Bs.append(np.asarray(s.B).reshape(s.nstates, s.ninputs))
        Cs.append(np.asarray(s.C).reshape(s.noutputs, s.nstates))
        Ds.append(np.asarray(s.D).reshape(s.noutputs, s.ninputs))
    from scipy.linalg import block_diag

    return block_diag(*As), block_diag(*Bs), block_diag(*Cs), block_diag(*Ds)


def lower_lft(P, K, nmeas, ncon):
    """Closed loop of ``P = [[P11, P12], [P21, P22]]`` with ``u = K y`` (positive feedback).

    This is python-control's sign convention of ``hinfsyn``/``h2syn``.

    Parameters
    ----------
    P : control.StateSpace
        Partitioned plant ``[w, u] -> [z, y]``.
    K : control.StateSpace
        Controller ``y -> u`` (``ncon`` outputs, ``nmeas`` inputs).
    nmeas : int
        Number of measurements ``y`` (the last outputs of ``P``).
    ncon : int
        Number of control inputs ``u`` (the last inputs of ``P``).

    Returns
    -------
    A, B, C, D : ndarray
        State-space matrices of ``w -> z`` (states: plant then controller).

    Raises
    ------
    ParameterError
        When ``I - D22 Dk`` is singular (an ill-posed loop).
    """
    A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    nw, nz = B.shape[1] - ncon, C.shape[0] - nmeas
    B1, B2 = B[:, :nw], B[:, nw:]
    C1, C2 = C[:nz], C[nz:]
    D11, D12, D21, D22 = D[:nz, :nw], D[:nz, nw:], D[nz:, :nw], D[nz:, nw:]
    Ak, Bk, Ck, Dk = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
    nk = Ak.shape[0] if Ak.size else 0
    Ak, Bk, Ck = Ak.reshape(nk, nk), Bk.reshape(nk, nmeas), Ck.reshape(ncon, nk)
    Dk = Dk.reshape(ncon, nmeas)
    E = np.eye(nmeas) - D22 @ Dk
    if np.linalg.cond(E) > 1e12:
        raise ParameterError("lower_lft: I - D22 Dk is singular: the feedback loop is ill-posed")
    Ei = np.linalg.inv(E)  # y = Ei (C2 x + D21 w + D22 Ck xk)
    Fi = np.eye(ncon) + Dk @ Ei @ D22  # u = Fi (Ck xk) + Dk Ei (C2 x + D21 w)
    Ay = Ei @ C2
    Acl = np.block([[A + B2 @ Dk @ Ay, B2 @ Fi @ Ck], [Bk @ Ay, Ak + Bk @ Ei @ D22 @ Ck]])
    Bcl = np.vstack([B1 + B2 @ Dk @ Ei @ D21, Bk @ Ei @ D21])
    Ccl = np.hstack([C1 + D12 @ Dk @ Ay, D12 @ Fi @ Ck])
    Dcl = D11 + D12 @ Dk @ Ei @ D21
    return Acl, Bcl, Ccl, Dcl


@dataclass(frozen=True)
class GeneralizedPlant:
    """Partitioned plant ``[w, u] -> [z, y]`` with its scaling and provenance.

    Build it with :func:`generalized_plant` (from a named physical plant) or
    :func:`as_generalized_plant` (from a partitioned ``control.StateSpace``).
    """

    P: control.StateSpace
    """Scaled plant used by the solvers, ordered ``[w, u] -> [z, y]``.

    ``w`` and ``z`` are in design units, ``u`` and ``y`` scaled.
    """
    nmeas: int
    """Number of measurements ``y`` (last outputs)."""
    ncon: int
    """Number of control inputs ``u`` (last inputs)."""
    state_scale: np.ndarray
    """State scaling: physical state ``x = diag(state_scale) x_s``."""
    u_scale: np.ndarray
    """Control-input scaling: physical ``u = diag(u_scale) u_s`` (units of ``u``)."""
    y_scale: np.ndarray
    """Measurement scaling: ``y_s = y / y_scale`` (units of ``y``)."""
    physical: control.StateSpace
    """The same plant without numerical scaling (physical units of ``u`` and ``y``)."""
    plant: control.StateSpace | None = None
    """The original named plant (``None`` when built from a partitioned system)."""
    w_physical: tuple = ()
    """Plant input names that are exogenous (before their weights)."""
    z_physical: tuple = ()
    """Plant output names in ``z`` (effort entries excluded)."""
    y_physical: tuple = ()
    """Plant output names that are measured (sensors)."""
    y_reference: tuple = ()
    """Exogenous plant input names that are measured (references, e.g. the torque ``T``)."""
    weights: dict = field(default_factory=dict)
    """The weights as given (signal name -> constant or system), for the record."""
    sensors: dict = field(default_factory=dict)
    """Measurement name -> SISO sensor model (true signal -> measured) in series with that measurement
    (:func:`~activemount.synthesis.loop.sensed_plant`); the closed-loop evaluation uses the same."""

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "nmeas", check("nmeas", self.nmeas, shape=(), integer=True, lower=1, where=where))
        object.__setattr__(self, "ncon", check("ncon", self.ncon, shape=(), integer=True, lower=1, where=where))
        if self.nmeas >= self.P.noutputs or self.ncon >= self.P.ninputs:
            raise ParameterError(
                f"{where}: nmeas = {self.nmeas}, ncon = {self.ncon} leave no performance output or no "
                f"exogenous input in a plant with {self.P.noutputs} outputs and {self.P.ninputs} inputs")

    # --------------------------------------------------------------- names
    @property
    def w(self):
        """Names of the exogenous inputs."""
        return list(self.P.input_labels[: self.P.ninputs - self.ncon])

    @property
    def u(self):
        """Names of the control inputs."""
        return list(self.P.input_labels[self.P.ninputs - self.ncon:])

    @property
    def z(self):
        """Names of the performance outputs."""
        return list(self.P.output_labels[: self.P.noutputs - self.nmeas])

    @property
    def y(self):
        """Names of the measurements."""
        return list(self.P.output_labels[self.P.noutputs - self.nmeas:])

    @property
    def nstates(self):
        return self.P.nstates

    def blocks(self, scaled=True):
        """``dict`` of the partition ``A, B1, B2, C1, C2, D11, D12, D21, D22``."""
        S = self.P if scaled else self.physical
        A, B, C, D = (np.asarray(M, float) for M in (S.A, S.B, S.C, S.D))
        nw, nz = S.ninputs - self.ncon, S.noutputs - self.nmeas
        return dict(A=A, B1=B[:, :nw], B2=B[:, nw:], C1=C[:nz], C2=C[nz:], D11=D[:nz, :nw],
                    D12=D[:nz, nw:], D21=D[nz:, :nw], D22=D[nz:, nw:])

    # ------------------------------------------------------------ scaling
    def unscale_controller(self, K_scaled, name="controller"):
        """Controller in physical units from one designed on :attr:`P`.

        ``K_scaled`` maps scaled measurements to scaled inputs (``u_s = K_s y_s``);
        the result maps ``y`` to ``u`` (``u = K y``, positive feedback) with
        inputs named like :attr:`y` and outputs like :attr:`u`.
        """
        Ak, Bk, Ck, Dk = (np.asarray(M, float) for M in (K_scaled.A, K_scaled.B, K_scaled.C, K_scaled.D))
        nk = K_scaled.nstates
        Su, Syi = np.diag(self.u_scale), np.diag(1.0 / self.y_scale)
        Bk = Bk.reshape(nk, self.nmeas) @ Syi
        Ck = Su @ Ck.reshape(self.ncon, nk)
        Dk = Su @ Dk.reshape(self.ncon, self.nmeas) @ Syi
        return _ss(Ak.reshape(nk, nk), Bk, Ck, Dk, self.y, self.u,
                   states=[f"xk{i}" for i in range(nk)], name=name)

    def scale_controller(self, K):
        """Inverse of :meth:`unscale_controller`: ``K_s = S_u^-1 K S_y``."""
        Ak, Bk, Ck, Dk = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
        nk = K.nstates
        Sui, Sy = np.diag(1.0 / self.u_scale), np.diag(self.y_scale)
        return _ss(Ak.reshape(nk, nk), Bk.reshape(nk, self.nmeas) @ Sy, Sui @ Ck.reshape(self.ncon, nk),
                   Sui @ Dk.reshape(self.ncon, self.nmeas) @ Sy, self.y, self.u)

    def closed_loop(self, K, scaled_controller=False):
        """Closed loop ``w -> z`` (``control.StateSpace``) with the physical controller ``K``.

        Formed on the scaled plant for accuracy; the input/output map is the
        same as with the physical plant.
        """
        Ks = K if scaled_controller else self.scale_controller(K)
        Acl, Bcl, Ccl, Dcl = lower_lft(self.P, Ks, self.nmeas, self.ncon)
        return _ss(Acl, Bcl, Ccl, Dcl, self.w, self.z, name="closed_loop")

    def condition_numbers(self):
        """Condition numbers of ``A`` before and after scaling (``inf`` when singular)."""
        def cond(M):
            return float(np.linalg.cond(M)) if M.size else 1.0
        return dict(physical=cond(np.asarray(self.physical.A)), scaled=cond(np.asarray(self.P.A)))

    def __repr__(self):
        return (f"GeneralizedPlant(nstates={self.nstates}, w={self.w}, u={self.u}, z={self.z}, "
                f"y={self.y})")


# ------------------------------------------------------------------ scaling

def _balance_states(A, B, C):
    """Diagonal state scaling from slycot ``tb01id`` (bounded call), or ones."""
    n = A.shape[0]
    if n == 0:
        return np.ones(0)
    from .riccati import run_bounded

    try:
        d = run_bounded(_tb01id, (A, B, C), timeout_s=20.0, routine="slycot tb01id (balancing)")
    except ImportError:  # pragma: no cover - slycot is a dependency
        from scipy.linalg import matrix_balance

        _, (d, _) = matrix_balance(A, permute=False, separate=True)
    return np.asarray(d, float)


def _tb01id(A, B, C):
    from slycot import tb01id

    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    _, _, _, _, scale = tb01id(n, m, p, 0.0, A.copy(), B.copy(), C.copy(), job="A")
    return np.asarray(scale)


def _io_scales(M, axis):
    """Norms of columns (axis=0) or rows (axis=1); zero vectors get 1."""
    nrm = np.linalg.norm(M, axis=axis)
    nrm[nrm == 0] = 1.0
    return 2.0 ** np.round(np.log2(nrm))  # powers of two: exact scaling


def _scale(Pphys, nmeas, ncon, scaling, state_scale, u_scale, y_scale):
    A, B, C, D = (np.asarray(M, float) for M in (Pphys.A, Pphys.B, Pphys.C, Pphys.D))
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    nw, nz = m - ncon, p - nmeas
    where = _WHERE
    if state_scale is not None:
        d = check("state_scale", state_scale, shape=(n,), positive=True, where=where)
    elif scaling == "auto":
        d = _balance_states(A, B, C)
    else:
        d = np.ones(n)
    As, Bs, Cs = A * (1.0 / d)[:, None] * d[None, :], B / d[:, None], C * d[None, :]
    if u_scale is not None:
        su = check("u_scale", u_scale, shape=(ncon,), positive=True, where=where)
    elif scaling == "auto":
        su = 1.0 / _io_scales(np.vstack([Bs[:, nw:], D[:nz, nw:]]), axis=0)
    else:
        su = np.ones(ncon)
    if y_scale is not None:
        sy = check("y_scale", y_scale, shape=(nmeas,), positive=True, where=where)
    elif scaling == "auto":
        sy = _io_scales(np.hstack([Cs[nz:], D[nz:, :nw]]), axis=1)
    else:
        sy = np.ones(nmeas)
    Bs = np.hstack([Bs[:, :nw], Bs[:, nw:] * su[None, :]])
    Cs = np.vstack([Cs[:nz], Cs[nz:] / sy[:, None]])
    Ds = D.copy()
    Ds[:, nw:] = Ds[:, nw:] * su[None, :]
    Ds[nz:, :] = Ds[nz:, :] / sy[:, None]
    states = [f"{s}/{k:.3g}" for s, k in zip(Pphys.state_labels, d)] if n else None
    Ps = _ss(As, Bs, Cs, Ds, Pphys.input_labels, Pphys.output_labels, states=states,
             name="generalized_plant_scaled")
    return Ps, d, su, sy


# ------------------------------------------------------------------ builders

def _names(value, what):
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)):
        raise ParameterError(f"{_WHERE}: '{what}' = {value!r:.60} must be a signal name or a list of signal names")
    value = list(value)
    if not value:
        raise ParameterError(f"{_WHERE}: '{what}' must name at least one signal")
    for v in value:
        if not isinstance(v, str):
            raise ParameterError(f"{_WHERE}: '{what}' entries must be signal names (text), got {v!r}")
    if len(set(value)) != len(value):
        raise ParameterError(f"{_WHERE}: '{what}' = {value} names a signal twice")
    return value


def _index(labels, name, what):
    labels = list(labels)
    if name not in labels:
        raise ParameterError(f"{_WHERE}: '{what}' names '{name}', which is not a plant "
                             f"{'input' if what in ('w', 'u') else 'output'}; the plant has {labels}")
    return labels.index(name)


def _measurement(plant, name, w, u):
    """Where a measurement comes from: a plant output, or an exogenous plant input (a measured reference)."""
    outputs, inputs = list(plant.output_labels), list(plant.input_labels)
    if name in outputs and name in inputs:
        raise ParameterError(f"{_WHERE}: 'y' names '{name}', which is both a plant input and a plant output; "
                             "rename one of them")
    if name in outputs:
        return ("out", outputs.index(name))
    if name in u:
        raise ParameterError(f"{_WHERE}: 'y' names '{name}', a control input (u = {u}): the controller knows "
                             "its own command; measure a plant output or an exogenous input instead")
    if name in w:
        return ("ref", w.index(name))
    if name in inputs:
        raise ParameterError(f"{_WHERE}: 'y' names the plant input '{name}', which is not exogenous (w = {w}); "
                             "a measured reference must be one of the exogenous inputs w")
    raise ParameterError(f"{_WHERE}: 'y' names '{name}', which is neither a plant output nor an exogenous "
                         f"input; the plant has outputs {outputs} and inputs {inputs}")


def generalized_plant(plant, w, u, z, y, weights=None, noise=None, *, scaling="auto",
                      state_scale=None, u_scale=None, y_scale=None, sensors=None):
    """Build the generalized plant of a design.

    Parameters
    ----------
    plant : control.StateSpace
        Physical plant with named inputs and outputs (SI units).
    w : list of str
        Plant inputs that are exogenous (e.g. ``["T"]``, engine torque), and/or ``"d:<input>"`` for a
        disturbance added to a control input at the plant input (its channel to ``"s:<input>"`` is the
        input sensitivity).
    u : list of str
        Plant inputs driven by the controller (e.g. ``["front_u"]``).
    z : list of str
        Performance outputs: plant output names (e.g. ``"front_Fr"``) and/or
        ``"u:<input>"`` for the effort of a control input (the command), and/or
        ``"s:<input>"`` for the total plant input (command plus ``"d:<input>"``).  An output that is
        also in ``y`` is labelled ``"z:<name>"`` in the generalized plant.
    y : list of str
        Measurements (the controller's inputs, in this order): plant outputs
        (e.g. ``"engine_Fr"``, a force sensor) and/or exogenous inputs of
        ``w`` (e.g. ``"T"``, a measured torque or engine-order reference:
        its ``y`` row is that input in physical units, before its weight
        divides it, plus its own sensor noise).  A controller from
        references and outputs designs feedforward and feedback together
        (two degrees of freedom).
    weights : dict, optional
        Signal name -> constant or SISO ``control`` system.  Keys are names in
        ``w`` (input weights: normalized -> physical), names in ``z`` incl.
        ``"u:<input>"`` (output weights: physical -> normalized).  Missing
        entries weigh 1.
    noise : dict, optional
        Measurement name -> weight of its sensor noise (same unit as the
        measurement, e.g. 1.0 N).  Each adds an exogenous input ``"n:<y>"``.
    scaling : {"auto", "none"}
        ``"auto"``: balance the states (slycot ``tb01id``) and scale ``u`` and
        ``y`` to unit column/row norms (powers of two); ``"none"``: none.
    state_scale, u_scale, y_scale : array_like, optional
        Explicit scalings (physical units of states / inputs / measurements)
        overriding ``scaling`` for that part.
    sensors : dict, optional
        Measurement name -> SISO sensor model (``control`` system from the true signal to the measured
        one, e.g. a piezoelectric load cell's high-pass): the measurement is that signal through its
        sensor, so the synthesis sees the sensor's dynamics (``docs/theory.md#sensors``).

    Returns
    -------
    GeneralizedPlant
    """
    if not isinstance(plant, control.StateSpace):
        raise ParameterError(f"{_WHERE}: 'plant' must be a control.StateSpace, got {type(plant).__name__}")
    if not plant.isctime():
        raise ParameterError(f"{_WHERE}: 'plant' must be continuous time")
    check_choice("scaling", scaling, SCALING_MODES, where=_WHERE)
    w, u, z, y = _names(w, "w"), _names(u, "u"), _names(z, "z"), _names(y, "y")
    both = set(w) & set(u)
    if both:
        raise ParameterError(f"{_WHERE}: signals {sorted(both)} are in both 'w' and 'u'")
    weights = dict(weights or {})
    noise = dict(noise or {})
    sensors = dict(sensors or {})
    # input disturbances "d:<u>": exogenous, entering at the plant input of that control input
    dist = {}
    for s in w:
        if s.startswith(DISTURBANCE_PREFIX):
            name = s[len(DISTURBANCE_PREFIX):]
            if name not in u:
                raise ParameterError(f"{_WHERE}: 'w' entry '{s}' names '{name}', which is not in u = {u}")
            dist[s] = u.index(name)
    w_plant = [s for s in w if s not in dist]
    iw_plant = {s: _index(plant.input_labels, s, "w") for s in w_plant}
    iu = [_index(plant.input_labels, s, "u") for s in u]
    y_rows = [_measurement(plant, s, w, u) for s in y]  # ("out", output index) or ("ref", position in w)
    for s, (kind, _) in zip(y, y_rows):
        if kind == "ref" and s in dist:
            raise ParameterError(f"{_WHERE}: 'y' names the input disturbance '{s}', which is fictitious: "
                                 "measure a plant output or an exogenous plant input")
    for s in sensors:
        if s not in y:
            raise ParameterError(f"{_WHERE}: sensor model given for '{s}', which is not a measurement (y = {y})")
    kinds = {s: kind for s, (kind, _) in zip(y, y_rows)}
    if sensors:
        true_plant = plant
        plant = sensed_plant(plant, sensors)
        outs = list(plant.output_labels)
        y_rows = [("out", outs.index(SENSED_PREFIX + s)) if s in sensors else r for s, r in zip(y, y_rows)]
    z_rows = []  # ("out", index), ("eff", position in u) or ("tot", position in u)
    for s in z:
        if s.startswith(EFFORT_PREFIX):
            name = s[len(EFFORT_PREFIX):]
            if name not in u:
                raise ParameterError(f"{_WHERE}: 'z' entry '{s}' names '{name}', which is not in u = {u}")
            z_rows.append(("eff", u.index(name)))
        elif s.startswith(PLANT_INPUT_PREFIX):
            name = s[len(PLANT_INPUT_PREFIX):]
            if name not in u:
                raise ParameterError(f"{_WHERE}: 'z' entry '{s}' names '{name}', which is not in u = {u}")
            z_rows.append(("tot", u.index(name)))
        else:
            z_rows.append(("out", _index(plant.output_labels, s, "z")))
    for key in weights:
        if key not in w and key not in z:
            raise ParameterError(f"{_WHERE}: weight given for '{key}', which is neither in w = {w} nor in z = {z}")
    for key in noise:
        if key not in y:
            raise ParameterError(f"{_WHERE}: noise given for '{key}', which is not a measurement (y = {y})")
    noise_names = [s for s in y if s in noise]

    A = np.asarray(plant.A, float)
    B = np.asarray(plant.B, float)
    C = np.asarray(plant.C, float)
    D = np.asarray(plant.D, float)
    n = A.shape[0]
    nn = len(noise_names)
    # Extended plant: inputs [w_phys, n_phys, u], outputs [z_phys, y].  The columns of w: a plant input's,
    # or for an input disturbance "d:<u>" the column of its control input (it adds to the command).
    iw = [iu[dist[s]] if s in dist else iw_plant[s] for s in w]
    Bx = np.hstack([B[:, iw], np.zeros((n, nn)), B[:, iu]])
    Cz, Dz = [], []
    for kind, i in z_rows:
        if kind == "out":
            Cz.append(C[i])
            Dz.append(np.concatenate([D[i, iw], np.zeros(nn), D[i, iu]]))
        else:  # the command u ("eff"), or the total plant input u + d ("tot")
            Cz.append(np.zeros(n))
            row = np.zeros(len(w) + nn + len(u))
            row[len(w) + nn + i] = 1.0
            if kind == "tot":
                for s, j in dist.items():
                    if j == i:
                        row[w.index(s)] = 1.0
            Dz.append(row)
    Nsel = np.zeros((len(y), nn))
    for k, s in enumerate(noise_names):
        Nsel[y.index(s), k] = 1.0
    Cy, Dy = [], []
    for kind, i in y_rows:
        if kind == "out":
            Cy.append(C[i])
            Dy.append(np.concatenate([D[i, iw], np.zeros(nn), D[i, iu]]))
        else:  # a measured reference: the exogenous input itself (before sensor noise)
            Cy.append(np.zeros(n))
            row = np.zeros(len(w) + nn + len(u))
            row[i] = 1.0
            Dy.append(row)
    Cx = np.vstack(Cz + Cy)
    Dx = np.vstack([np.array(Dz), np.array(Dy) + np.hstack([np.zeros((len(y), len(w))), Nsel,
                                                             np.zeros((len(y), len(u)))])])

    unit = as_weight(1.0, "unit")
    Win = [as_weight(weights.get(s, 1.0), s) for s in w] + [as_weight(noise[s], NOISE_PREFIX + s)
                                                            for s in noise_names] + [unit] * len(u)
    Wout = [as_weight(weights.get(s, 1.0), s) for s in z] + [unit] * len(y)
    Ai, Bi, Ci, Di = _blockdiag(Win)
    Ao, Bo, Co, Do = _blockdiag(Wout)
    ni, no = Ai.shape[0], Ao.shape[0]
    # Series: Win -> extended plant -> Wout; state order [plant, input weights, output weights].
    A1 = np.block([[A, Bx @ Ci, np.zeros((n, no))],
                   [np.zeros((ni, n)), Ai, np.zeros((ni, no))],
                   [Bo @ Cx, Bo @ Dx @ Ci, Ao]])
    B1 = np.vstack([Bx @ Di, Bi, Bo @ Dx @ Di])
    C1 = np.hstack([Do @ Cx, Do @ Dx @ Ci, Co])
    D1 = Do @ Dx @ Di
    inputs = w + [NOISE_PREFIX + s for s in noise_names] + u
    # A signal both weighed and measured keeps its name as the measurement (the
    # controller's input); its performance output is labelled "z:<name>".
    outputs = [PERF_PREFIX + s if s in y else s for s in z] + y
    states = list(plant.state_labels)
    for s, W in zip(w + [NOISE_PREFIX + s for s in noise_names], Win):
        states += [f"W[{s}].x{k}" for k in range(W.nstates)]
    for s, W in zip(z, Wout):
        states += [f"W[{s}].x{k}" for k in range(W.nstates)]
    Pphys = _ss(A1, B1, C1, D1, inputs, outputs, states=states, name="generalized_plant")
    Ps, d, su, sy = _scale(Pphys, len(y), len(u), scaling, state_scale, u_scale, y_scale)
    return GeneralizedPlant(P=Ps, nmeas=len(y), ncon=len(u), state_scale=d, u_scale=su, y_scale=sy,
                            physical=Pphys, plant=true_plant if sensors else plant, w_physical=tuple(w_plant),
                            z_physical=tuple(s for s in z if not s.startswith((EFFORT_PREFIX, PLANT_INPUT_PREFIX))),
                            y_physical=tuple(s for s in y if kinds[s] == "out"),
                            y_reference=tuple(s for s in y if kinds[s] == "ref"),
                            weights={**weights, **{NOISE_PREFIX + k: v for k, v in noise.items()}},
                            sensors={k: sensors[k] for k in y if k in sensors})


def as_generalized_plant(P, nmeas=None, ncon=None, *, scaling="auto"):
    """Wrap a partitioned ``control.StateSpace`` (python-control convention) or pass a GeneralizedPlant.

    Parameters
    ----------
    P : GeneralizedPlant or control.StateSpace
        Plant ordered ``[w, u] -> [z, y]``.
    nmeas, ncon : int
        Required for a ``StateSpace``; must match (or be ``None``) for a GeneralizedPlant.
    scaling : {"auto", "none"}
        Numerical scaling of a ``StateSpace`` (see :func:`generalized_plant`).

    Returns
    -------
    GeneralizedPlant
        ``P`` itself when it is one; else the scaled plant with its scalings
        and the unscaled (physical) system.

    Raises
    ------
    ParameterError
        For another type, missing or contradicting ``nmeas``/``ncon``.
    """
    where = "synthesis"
    if isinstance(P, GeneralizedPlant):
        for key, val in (("nmeas", nmeas), ("ncon", ncon)):
            if val is not None and int(val) != getattr(P, key):
                raise ParameterError(f"{where}: parameter '{key}' = {val} contradicts the generalized "
                                     f"plant's {key} = {getattr(P, key)}")
        return P
    if not isinstance(P, control.StateSpace):
        raise ParameterError(f"{where}: the plant must be a GeneralizedPlant or a control.StateSpace, "
                             f"got {type(P).__name__}")
    if nmeas is None or ncon is None:
        raise ParameterError(f"{where}: a plain StateSpace needs 'nmeas' and 'ncon' "
                             "(numbers of measurements and control inputs, python-control convention)")
    nmeas = check("nmeas", nmeas, shape=(), integer=True, lower=1, upper=P.noutputs - 1, where=where)
    ncon = check("ncon", ncon, shape=(), integer=True, lower=1, upper=P.ninputs - 1, where=where)
    check_choice("scaling", scaling, SCALING_MODES, where=where)
    Pn = _ss(P.A, P.B, P.C, P.D, P.input_labels, P.output_labels,
             states=P.state_labels if P.nstates else None, name=P.name)
    Ps, d, su, sy = _scale(Pn, nmeas, ncon, scaling, None, None, None)
    return GeneralizedPlant(P=Ps, nmeas=nmeas, ncon=ncon, state_scale=d, u_scale=su, y_scale=sy, physical=Pn)

