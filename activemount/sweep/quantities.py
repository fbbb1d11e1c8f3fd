"""Design variables and system-level quantities evaluated on batches of layouts.

A :class:`LayoutModel` is a mounting system with some of its mount parameters
(rates, positions, orientation angles) turned into variables; it maps a batch
of variable vectors ``X`` (B x n_var) to :class:`~activemount.sweep.batch.BatchDesigns`
and evaluates :class:`Quantity` objects on them in one vectorised call.

Quantities (the field's requirements for a mounting system):

============================  =========================================================  ======
name                          meaning                                                     unit
============================  =========================================================  ======
``frequency``                 natural frequency of a named mode                           Hz
``decoupling``                KED of a named mode in its DOF; TRA share for ``roll``       %
``tra_angle``                 angle between the roll mode's rotation axis and the TRA     deg
``damping_ratio``             damping ratio of a named mode (complex modes)               \\-
``transmitted_force``         ``sqrt(sum_e |F_e|^2)`` per unit torque at ``frequency_hz`` N/(N m)
``static_deflection``         largest mount deflection under weight and static torque     mm
============================  =========================================================  ======

Named modes: a DOF name ``x, y, z, rx, ry, rz`` is the mode with the largest
KED in that DOF; ``roll`` is the mode with the largest kinetic-energy share
in rotation about the torque roll axis.  With a ``reference``
(:func:`evaluate_designs`; the Monte Carlo's default) a named mode is instead
the sampled mode that the nominal mode of that name matches by shape
(:mod:`activemount.sweep.tracking`), and its ``decoupling`` is that mode's KED
in the DOF, which may then be below that of another mode.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..mounts.elements import VoigtElement
from ..system.assembly import STANDARD_GRAVITY
from ..system.geometry import AXIS_NAMES
from ..validation import check, check_choice, check_plausible
from .batch import MODE_NAMES, BatchDesigns, designs_from_system, frf_batch, modes_batch, static_deflection_batch

__all__ = ["Variable", "Quantity", "StaticLoad", "LayoutModel", "QUANTITIES", "PARAMETERS"]

#: Quantity names with (unit, needs a mode, physical range).
QUANTITIES = {
    "frequency": ("Hz", True, (0.0, np.inf)),
    "decoupling": ("%", True, (0.0, 100.0)),
    "tra_angle": ("deg", False, (0.0, 90.0)),
    "damping_ratio": ("", True, (0.0, np.inf)),
    "transmitted_force": ("N/(N m)", False, (0.0, np.inf)),
    "static_deflection": ("mm", False, (0.0, np.inf)),
}

#: Variable parameters: ``<group>.<component>``.
PARAMETERS = tuple(f"{g}.{a}" for g in ("stiffness", "damping") for a in AXIS_NAMES) + \
    tuple(f"{g}.{c}" for g in ("position", "orientation") for c in "xyz")

_ARRAY = {"stiffness": "stiffness", "damping": "damping", "position": "positions", "orientation": "orientations_deg"}
_UNIT = {"stiffness": "N/m", "damping": "N s/m", "position": "m", "orientation": "deg"}


@dataclass(frozen=True)
class Variable:
    """One design variable: a mount parameter (or several tied together) within bounds.

    Examples
    --------
    >>> Variable("front", "stiffness.r", 50e3, 300e3)
    Variable(mount='front', parameter='stiffness.r', lower=50000.0, upper=300000.0, factors=(1.0,))
    >>> Variable(("left", "right"), "orientation.x", 0, 40, factors=(1, -1)).factors  # mirror pair
    (1.0, -1.0)
    """

    mount: object
    """Mount name, or a tuple of names moved together."""
    parameter: str
    """``stiffness.p|q|r`` (N/m), ``damping.p|q|r`` (N s/m), ``position.x|y|z`` (m) or
    ``orientation.x|y|z`` (Euler "xyz" angle, deg)."""
    lower: float
    """Lower bound, in the parameter's unit."""
    upper: float
    """Upper bound, in the parameter's unit."""
    factors: tuple | None = None
    """Multiplier per mount (default all 1): mount j gets ``factors[j] * value``, e.g. ``(1, -1)`` for
    mirror-symmetric positions or angles."""

    def __post_init__(self):
        mounts = (self.mount,) if isinstance(self.mount, str) else (
            tuple(self.mount) if isinstance(self.mount, (list, tuple)) else ())
        if not mounts or not all(isinstance(m, str) for m in mounts):
            raise ParameterError(f"Variable: parameter 'mount' = {self.mount!r} violates the rule: a mount name or a "
                                 "list of mount names")
        object.__setattr__(self, "mount", mounts[0] if len(mounts) == 1 else mounts)
        where = f"Variable {self.name}"
        if self.parameter not in PARAMETERS:
            raise ParameterError(f"{where}: parameter 'parameter' = {self.parameter!r} violates the rule: must be one "
                                 f"of {', '.join(PARAMETERS)}")
        lo = check("lower", self.lower, shape=(), where=where)
        hi = check("upper", self.upper, shape=(), where=where)
        if not lo < hi:
            raise ParameterError(f"{where}: bounds reversed or empty: lower = {lo:g} must be below upper = {hi:g}")
        fac = np.ones(len(mounts)) if self.factors is None else check("factors", self.factors, shape=(len(mounts),),
                                                                      where=where)
        if self.group in ("stiffness", "damping"):
            if not np.all(fac > 0):
                raise ParameterError(f"{where}: parameter 'factors' = {fac.tolist()} violates the rule: must be "
                                     "positive for a rate")
            if lo * min(fac) < 0:
                raise ParameterError(f"{where}: parameter 'lower' = {lo:g} violates the rule: a rate must be >= 0")
        quantity = {"stiffness": "element_rate", "damping": "element_damping", "position": "coordinate",
                    "orientation": "angle"}[self.group]
        check_plausible("lower, upper x factors", np.outer([lo, hi], fac), quantity, where=where)
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        object.__setattr__(self, "factors", tuple(float(f) for f in fac))

    @property
    def mounts(self):
        return (self.mount,) if isinstance(self.mount, str) else tuple(self.mount)

    @property
    def name(self):
        return f"{'+'.join(self.mounts)}.{self.parameter}"

    @property
    def group(self):
        return self.parameter.split(".")[0]

    @property
    def component(self):
        c = self.parameter.split(".")[1]
        return AXIS_NAMES.index(c) if c in AXIS_NAMES else "xyz".index(c)

    @property
    def unit(self):
        return _UNIT[self.group]


@dataclass(frozen=True)
class Quantity:
    """A system-level quantity (see the module table)."""

    name: str
    """One of ``frequency, decoupling, tra_angle, damping_ratio, transmitted_force, static_deflection``."""
    mode: str | None = None
    """Named mode (``x, y, z, rx, ry, rz, roll``) for modal quantities; ``tra_angle`` always uses roll."""
    frequency_hz: float | None = None
    """Excitation frequency (Hz) of ``transmitted_force`` (e.g. the idle firing frequency)."""

    def __post_init__(self):
        check_choice("quantity", self.name, tuple(QUANTITIES))
        needs_mode = QUANTITIES[self.name][1]
        if needs_mode:
            if self.mode is None:
                raise ParameterError(f"quantity {self.name!r}: parameter 'mode' is required (one of "
                                     f"{', '.join(MODE_NAMES)})")
            check_choice("mode", self.mode, MODE_NAMES, where=f"quantity {self.name!r}")
        elif self.name == "tra_angle":
            if self.mode not in (None, "roll"):
                raise ParameterError(f"quantity 'tra_angle': parameter 'mode' = {self.mode!r} violates the rule: "
                                     "the TRA angle is that of the roll mode")
        elif self.mode is not None:
            raise ParameterError(f"quantity {self.name!r}: parameter 'mode' = {self.mode!r} violates the rule: "
                                 "this quantity has no mode")
        if self.name == "transmitted_force":
            object.__setattr__(self, "frequency_hz", check("frequency_hz", self.frequency_hz, shape=(), positive=True,
                                                           where="quantity 'transmitted_force'"))
        elif self.frequency_hz is not None:
            raise ParameterError(f"quantity {self.name!r}: parameter 'frequency_hz' applies to transmitted_force only")

    @property
    def unit(self):
        return QUANTITIES[self.name][0]

    @property
    def physical_range(self):
        return QUANTITIES[self.name][2]

    @property
    def label(self):
        if self.name == "transmitted_force":
            return f"transmitted force at {self.frequency_hz:g} Hz"
        if self.mode is not None:
            return f"{self.name.replace('_', ' ')} of mode {self.mode}"
        return self.name.replace("_", " ")

    @property
    def key(self):
        """Short identifier, e.g. ``frequency[z]``, ``transmitted_force[26.7Hz]``."""
        if self.mode is not None:
            return f"{self.name}[{self.mode}]"
        if self.frequency_hz is not None:
            return f"{self.name}[{self.frequency_hz:g}Hz]"
        return self.name


@dataclass(frozen=True)
class StaticLoad:
    """Static load case for ``static_deflection``: the powertrain weight and a torque."""

    torque_nm: float = 0.0
    """Static reaction torque about the crank axis, N m (e.g. engine torque times gear ratio)."""
    gravity: tuple = STANDARD_GRAVITY
    """Gravitational acceleration in the reference frame, m/s^2."""

    def __post_init__(self):
        object.__setattr__(self, "torque_nm", check("torque_nm", self.torque_nm, shape=(), where="StaticLoad"))
        object.__setattr__(self, "gravity", tuple(check("gravity", self.gravity, shape=(3,), where="StaticLoad")))
        check_plausible("torque_nm", self.torque_nm, "torque", where="StaticLoad", magnitude=True)
        check_plausible("gravity", self.gravity, "gravity", where="StaticLoad", magnitude=True)


class LayoutModel:
    """A mounting system with variables: batches of variable vectors to designs and quantities.

    Parameters
    ----------
    system : MountingSystem
        Rigid base; each element enters with its rates at ``f_hz`` (static by default).
    variables : sequence of Variable
    kind : {"real", "complex"}
        Modes used by modal quantities.
    static : StaticLoad, optional
    f_hz : float, optional
        Frequency of the element rates.
    """

    def __init__(self, system, variables=(), kind="real", static=None, f_hz=None):
        check_choice("kind", kind, ("real", "complex"))
        self.system = system
        self.kind = kind
        self.static = static if static is not None else StaticLoad()
        self.f_hz = f_hz
        self.base = designs_from_system(system, 1, f_hz=f_hz)
        self.variables = tuple(variables)
        names = [m.name for m in system.mounts]
        seen = {}
        for v in self.variables:
            if not isinstance(v, Variable):
                raise ParameterError(f"variables: {v!r} is not a Variable")
            for mname in v.mounts:
                if mname not in names:
                    raise ParameterError(f"variable {v.name!r}: unknown mount {mname!r}; mounts: {', '.join(names)}")
                key = (mname, v.group, v.component)
                if key in seen:
                    raise ParameterError(f"variable {v.name!r}: {mname}.{v.parameter} is already set by variable "
                                         f"{seen[key]!r}")
                seen[key] = v.name
                if v.group in ("stiffness", "damping"):
                    el = system.mounts[names.index(mname)].elements[v.component]
                    if type(el) is not VoigtElement:
                        raise ParameterError(f"variable {v.name!r}: element {mname}_{AXIS_NAMES[v.component]} is a "
                                             f"{type(el).__name__}, not a Voigt element; its rate cannot be a variable")
        self._idx = [np.array([names.index(m) for m in v.mounts]) for v in self.variables]

    @property
    def n_var(self):
        return len(self.variables)

    @property
    def lower(self):
        return np.array([v.lower for v in self.variables])

    @property
    def upper(self):
        return np.array([v.upper for v in self.variables])

    @property
    def variable_names(self):
        return [v.name for v in self.variables]

    def initial(self):
        """Variable values of the system as given (first mount of each variable, divided by its factor)."""
        x = []
        for v, idx in zip(self.variables, self._idx):
            arr = getattr(self.base, _ARRAY[v.group])[0]
            x.append(arr[idx[0], v.component] / v.factors[0])
        return np.array(x)

    def designs(self, X):
        """Designs of a batch of variable vectors ``X`` (B x n_var), physical units."""
        X = np.atleast_2d(np.asarray(X, float))
        if X.shape[1] != self.n_var:
            raise ParameterError(f"LayoutModel: X has {X.shape[1]} columns, expected {self.n_var} (one per variable)")
        B = X.shape[0]
        b = self.base
        arrays = {k: np.repeat(getattr(b, k), B, axis=0) for k in _ARRAY.values()}
        for j, (v, idx) in enumerate(zip(self.variables, self._idx)):
            arr = arrays[_ARRAY[v.group]]
            arr[:, idx, v.component] = X[:, j:j + 1] * np.asarray(v.factors)[None, :]
        return BatchDesigns(mass=b.mass, inertia=b.inertia, cg=b.cg, crank_axis=b.crank_axis,
                            mount_names=b.mount_names, **arrays)

    def evaluate(self, X, quantities, designs=None):
        """Quantities (B x n_q) of a batch of variable vectors (or of given designs)."""
        d = designs if designs is not None else self.designs(X)
        return evaluate_designs(d, quantities, kind=self.kind, static=self.static)

    def system_at(self, x):
        """The :class:`MountingSystem` with variable values ``x`` (physical units)."""
        x = np.asarray(x, float)
        mounts = list(self.system.mounts)
        for v, idx, val in zip(self.variables, self._idx, x):
            for i, fac in zip(idx, v.factors):
                m = mounts[i]
                value = fac * val
                if v.group in ("position", "orientation"):
                    attr = "position" if v.group == "position" else "orientation_deg"
                    vec = np.array(getattr(m, attr), float)
                    vec[v.component] = value
                    mounts[i] = dataclasses.replace(m, **{attr: vec})
                else:
                    els = list(m.elements)
                    fld = "k" if v.group == "stiffness" else "c"
                    els[v.component] = dataclasses.replace(els[v.component], **{fld: value})
                    mounts[i] = dataclasses.replace(m, elements=tuple(els))
        return self.system.replace(mounts=tuple(mounts))


def evaluate_designs(designs, quantities, kind="real", static=None, reference=None, return_modes=False):
    """Evaluate quantities on a :class:`BatchDesigns`.

    Parameters
    ----------
    designs : BatchDesigns
        N designs.
    quantities : sequence of Quantity
        What to evaluate.
    kind : {"real", "complex"}
        Modes of the modal quantities.
    static : StaticLoad, optional
        Load case of ``static_deflection``.
    reference : ModeReference, optional
        Track the named modes by shape against these (nominal) modes
        (:mod:`activemount.sweep.tracking`); a mode without a match gives NaN.
        Default: each design's largest-KED labels.
    return_modes : bool
        Also return the :class:`~activemount.sweep.batch.BatchModes` (``None``
        when no quantity is modal).

    Returns
    -------
    values : ndarray (N, n_q)
    modes : BatchModes or None
        Only with ``return_modes=True``; its ``tracking`` is set with a ``reference``.
    """
    quantities = list(quantities)
    out = np.empty((designs.n, len(quantities)))
    modes = None
    static_res = None
    frf_cache = {}
    for j, q in enumerate(quantities):
        if q.name in ("frequency", "decoupling", "tra_angle", "damping_ratio"):
            if modes is None:
                modes = modes_batch(designs=designs, kind=kind, shapes=reference is not None)
                if reference is not None:
                    modes = reference.apply(designs, modes)
            if q.name == "frequency":
                out[:, j] = modes.frequency(q.mode)
            elif q.name == "decoupling":
                out[:, j] = modes.decoupling(q.mode)
            elif q.name == "tra_angle":
                out[:, j] = modes.tra_alignment_deg()
            else:
                if kind != "complex":
                    raise ParameterError("quantity 'damping_ratio' needs complex modes (kind = \"complex\")")
                out[:, j] = modes.damping(q.mode)
        elif q.name == "transmitted_force":
            f = q.frequency_hz
            if f not in frf_cache:
                frf_cache[f] = frf_batch(designs=designs, f_hz=[f]).force_norm()[:, 0]
            out[:, j] = frf_cache[f]
        elif q.name == "static_deflection":
            if static_res is None:
                st = static if static is not None else StaticLoad()
                _, defl = static_deflection_batch(designs, st.torque_nm, st.gravity)
                static_res = 1e3 * np.max(defl, axis=1)
            out[:, j] = static_res
    return (out, modes) if return_modes else out
