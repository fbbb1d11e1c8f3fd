"""The 6-DOF powertrain mounting system: powertrain, mounts, base, plant.

A :class:`MountingSystem` is a rigid powertrain on tri-axial mounts, each
local axis one element (Voigt, tabulated, hydraulic, active, ...), on a rigid
base or on a compliant base (a mass-spring-damper under each mount).

Generalised coordinates ``Q = [q, b]``: the six CG coordinates ``q`` and,
for a compliant base, three reference-frame translations ``b`` of each base
mass.  Element ``(i, a)`` of mount ``i`` along local axis ``a`` deflects by
``d_ia = g_ia . Q`` with ``g_ia = [T_i^T R_i[:, a], -R_i[:, a] at b_i]``, so
the assembled stiffness is ``K = sum g k g^T`` and the element force ``F_ia``
pushes the powertrain by ``-g_ia F_ia``.  ``F_ia`` is the force the element
transmits into the base along its axis (positive with the deflection).  The
geometry, assembly and energy metrics are those of
:mod:`activemount.system.geometry`, :mod:`~activemount.system.assembly` and
:mod:`~activemount.system.metrics`, shared with the batched engine.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field

import numpy as np

from ..errors import NotRealizableError, OutOfRangeError, ParameterError, ShapeError
from ..mounts.elements import ELEMENT_INPUTS, ELEMENT_OUTPUT, Element, VoigtElement
from ..validation import check, check_plausible, check_text, control_name
from .assembly import STANDARD_GRAVITY, assemble, base_matrices, rigid_mass_matrix, static_deflection
from .geometry import (
    AXIS_NAMES,
    connectivity,
    dof_names,
    element_names,
    mount_transform,
    output_signals,
    principal_moments,
    rotation_matrix,
    tra_direction,
)

__all__ = ["Powertrain", "Base", "BaseFRF", "Mount", "MountingSystem", "WRENCH_INPUTS"]

#: Optional generalised-force inputs at the CG (N, N m), reference frame.
WRENCH_INPUTS = ("f_x", "f_y", "f_z", "m_x", "m_y", "m_z")

#: Mount names: an identifier of at most 64 characters (it becomes part of signal names such as ``engine_Fr``).
_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,63}$")


@dataclass(frozen=True)
class Powertrain:
    """Rigid powertrain.

    Examples
    --------
    >>> pt = Powertrain(mass=139.5, inertia=[[8.493, -1.187, -0.368],
    ...                  [-1.187, 3.505, 1.476], [-0.368, 1.476, 7.147]])
    """

    mass: float
    """Mass in kg (> 0)."""
    inertia: np.ndarray
    """Inertia tensor about the CG in kg m^2 (3x3, symmetric positive definite,
    reference-frame axes; off-diagonals are the tensor entries ``-int(xy dm)``)."""
    cg: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """CG position in the reference frame, m."""
    crank_axis: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    """Crankshaft (torque) axis in the reference frame (any length > 0; normalised)."""

    def __post_init__(self):
        where = "Powertrain"
        object.__setattr__(self, "mass", check("mass", self.mass, shape=(), positive=True, where=where))
        inertia = check("inertia", self.inertia, shape=(3, 3), positive_definite=True, where=where)
        inertia = 0.5 * (inertia + inertia.T)
        I1, I2, I3 = principal_moments(inertia)
        # Principal moments of a real body satisfy the triangle inequality I1 + I2 >= I3.
        if I1 + I2 < I3 * (1 - 1e-9):
            raise ParameterError(
                f"{where}: parameter 'inertia' with principal moments {I1:.6g}, {I2:.6g}, {I3:.6g} kg m^2 "
                "violates the rule: the triangle inequality I1 + I2 >= I3 (no real body has these)"
            )
        check_plausible("mass", self.mass, "powertrain_mass", where=where)
        check_plausible("principal moments of inertia", [I1, I2, I3], "principal_inertia", where=where)
        object.__setattr__(self, "inertia", _frozen(inertia))
        object.__setattr__(self, "cg", _frozen(check_plausible("cg", check("cg", self.cg, shape=(3,), where=where),
                                                               "coordinate", where=where)))
        axis = check("crank_axis", self.crank_axis, shape=(3,), where=where)
        axis = axis / max(float(np.max(np.abs(axis))), np.finfo(float).tiny)  # a direction: any length, no overflow
        n = np.linalg.norm(axis)
        if not n > 0:
            raise ParameterError(f"{where}: parameter 'crank_axis' = {axis.tolist()} violates the rule: "
                                 "must have non-zero length")
        object.__setattr__(self, "crank_axis", _frozen(axis / n))

    @property
    def mass_matrix(self):
        """6x6 rigid-body mass matrix ``blkdiag(m I_3, I)``."""
        return rigid_mass_matrix(self.mass, self.inertia)

    @functools.cached_property
    def tra_direction(self):
        """Unit torque-roll-axis direction ``I^-1 e_T / |I^-1 e_T|`` (read-only; computed once)."""
        return _frozen(tra_direction(self.inertia, self.crank_axis))


@dataclass(frozen=True)
class Base:
    """Compliant base under one mount: a point mass on springs and dampers to ground."""

    mass: float
    """Base mass in kg (> 0)."""
    stiffness: np.ndarray
    """Stiffness to ground along reference-frame x, y, z, N/m (> 0)."""
    damping: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """Damping to ground along reference-frame x, y, z, N s/m (>= 0)."""

    def __post_init__(self):
        where = "Base"
        object.__setattr__(self, "mass", check("mass", self.mass, shape=(), positive=True, where=where))
        object.__setattr__(self, "stiffness", _frozen(check("stiffness", self.stiffness, shape=(3,), positive=True,
                                                            where=where)))
        object.__setattr__(self, "damping", _frozen(check("damping", self.damping, shape=(3,), nonnegative=True,
                                                          where=where)))
        check_plausible("mass", self.mass, "base_mass", where=where)
        check_plausible("stiffness", self.stiffness, "base_stiffness", where=where)
        check_plausible("damping", self.damping, "base_damping", where=where)


@dataclass(frozen=True)
class BaseFRF:
    """Compliant base under one mount given by its measured or computed dynamic stiffness.

    ``K_b(f)`` is the 3x3 complex dynamic stiffness of the base point (N/m,
    reference-frame x, y, z): the force needed per unit displacement of the
    point, inertia of the base included (for a mass on a spring,
    ``k - (2 pi f)^2 m + j 2 pi f c``).  Values between table frequencies are
    interpolated linearly in real and imaginary parts; a frequency outside the
    table is an error.  A base given this way has no state-space realization:
    FRFs by direct inversion only.
    """

    frequency_hz: np.ndarray = field(repr=False)
    """Table frequencies in Hz, strictly increasing, >= 0."""
    stiffness: np.ndarray = field(repr=False)
    """Complex dynamic stiffness, shape (n_freq, 3, 3), N/m; or (n_freq, 3) for a diagonal one."""

    def __post_init__(self):
        where = "BaseFRF"
        f = check("frequency_hz", self.frequency_hz, shape=(None,), nonnegative=True, increasing=True, where=where)
        if f.size < 2:
            raise ParameterError(f"{where}: parameter 'frequency_hz' needs at least 2 frequencies, got {f.size}")
        K = np.asarray(self.stiffness, dtype=complex)
        if K.shape == (f.size, 3):
            K = np.einsum("fi,ij->fij", K, np.eye(3))
        if K.shape != (f.size, 3, 3):
            raise ShapeError(f"{where}: parameter 'stiffness' of shape {K.shape} violates the rule: must be "
                             f"({f.size}, 3, 3) or ({f.size}, 3)")
        if not np.all(np.isfinite(K)):
            raise ParameterError(f"{where}: parameter 'stiffness' violates the rule: must be finite")
        check_plausible("stiffness", np.abs(K), "base_stiffness", where=where)
        object.__setattr__(self, "frequency_hz", _frozen(f))
        K.setflags(write=False)
        object.__setattr__(self, "stiffness", K)

    def at(self, f_hz):
        """``K_b`` at the given frequencies, shape (n, 3, 3)."""
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        lo, hi = self.frequency_hz[0], self.frequency_hz[-1]
        if np.any((f < lo * (1 - 1e-12)) | (f > hi * (1 + 1e-12))):
            bad = f[(f < lo * (1 - 1e-12)) | (f > hi * (1 + 1e-12))][0]
            raise OutOfRangeError(f"BaseFRF: frequency {bad:.6g} Hz is outside the base FRF table [{lo:g}, {hi:g}] Hz")
        flat = self.stiffness.reshape(self.frequency_hz.size, 9)
        out = np.empty((f.size, 9), dtype=complex)
        for k in range(9):
            out[:, k] = np.interp(f, self.frequency_hz, flat[:, k].real) + 1j * np.interp(f, self.frequency_hz,
                                                                                             flat[:, k].imag)
        return out.reshape(f.size, 3, 3)


@dataclass(frozen=True)
class Mount:
    """A tri-axial mount: position, orientation and one element per local axis."""

    name: str
    """Mount name (letters, digits, underscore; starts with a letter): used in signal names."""
    position: np.ndarray
    """Elastic centre in the reference frame, m."""
    elements: tuple
    """Three elements along the local axes p, q, r."""
    orientation_deg: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """Euler "xyz" (extrinsic) angles of the local axes, degrees."""
    base: Base | BaseFRF | None = None
    """Compliant base under this mount (a mass-spring-damper or a base FRF); ``None`` for a rigid base."""

    def __post_init__(self):
        where = f"Mount {self.name!r}"
        if not isinstance(self.name, str) or not _NAME_RE.match(self.name):
            raise ParameterError(f"Mount: parameter 'name' = {self.name!r} violates the rule: "
                                 "letters, digits and underscores, starting with a letter, at most 64 characters")
        object.__setattr__(self, "position", _frozen(check_plausible(
            "position", check("position", self.position, shape=(3,), where=where), "coordinate", where=where)))
        object.__setattr__(self, "orientation_deg", _frozen(check_plausible(
            "orientation_deg", check("orientation_deg", self.orientation_deg, shape=(3,), where=where), "angle",
            where=where)))
        els = tuple(self.elements)
        if len(els) != 3 or not all(isinstance(e, Element) for e in els):
            raise ParameterError(f"{where}: parameter 'elements' violates the rule: three elements (p, q, r) required")
        object.__setattr__(self, "elements", els)
        if self.base is not None and not isinstance(self.base, (Base, BaseFRF)):
            raise ParameterError(f"{where}: parameter 'base' must be a Base, a BaseFRF or None")

    @classmethod
    def voigt(cls, name, position, stiffness, damping=(0.0, 0.0, 0.0), orientation_deg=(0.0, 0.0, 0.0), base=None):
        """Mount with Voigt elements of the given rates along p, q, r (N/m, N s/m)."""
        k = check("stiffness", stiffness, shape=(3,), nonnegative=True, where=f"Mount {name!r}")
        c = check("damping", damping, shape=(3,), nonnegative=True, where=f"Mount {name!r}")
        return cls(name=name, position=position, orientation_deg=orientation_deg,
                   elements=tuple(VoigtElement(k=ki, c=ci) for ki, ci in zip(k, c)), base=base)

    @property
    def rotation(self):
        """Local-axis matrix ``R`` (columns p, q, r)."""
        return rotation_matrix(self.orientation_deg)


#: A Voigt element's block without states: empty ``A, B, C`` and its labels (``D = [[k, c]]``).
_VOIGT_SHAPES = (np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)))
_VOIGT_LABELS = (tuple(ELEMENT_INPUTS), (ELEMENT_OUTPUT,), ())


def _frozen(a):
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class MountingSystem:
    """Rigid powertrain on tri-axial mounts.

    Parameters
    ----------
    powertrain : Powertrain
    mounts : sequence of Mount
    name : str
    """

    powertrain: Powertrain
    mounts: tuple
    name: str = "system"
    """Name for people (any text on one line, e.g. ``"powertrain v2.1"``); python-control sees
    :attr:`control_name`."""

    def __post_init__(self):
        object.__setattr__(self, "name", check_text("name", self.name, where="MountingSystem"))
        if not isinstance(self.powertrain, Powertrain):
            raise ParameterError(f"MountingSystem: parameter 'powertrain' = {self.powertrain!r:.60} violates the "
                                 "rule: must be a Powertrain")
        if isinstance(self.mounts, (str, bytes)) or not hasattr(self.mounts, "__iter__"):
            raise ParameterError(f"MountingSystem: parameter 'mounts' = {self.mounts!r:.60} violates the rule: "
                                 "must be a sequence of Mount")
        mounts = tuple(self.mounts)
        bad = [m for m in mounts if not isinstance(m, Mount)]
        if bad:
            raise ParameterError(f"MountingSystem: parameter 'mounts' holds {bad[0]!r:.60}, which violates the rule: "
                                 "every entry must be a Mount")
        if not mounts:
            raise ParameterError("MountingSystem: parameter 'mounts' violates the rule: at least one mount is "
                                 "required (a free body has six rigid-body modes at 0 Hz and no plant)")
        names = [m.name for m in mounts]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ParameterError(f"MountingSystem: mount name {dup[0]!r} is used more than once")
        object.__setattr__(self, "mounts", mounts)
        from .support import check_layout_plausible

        check_layout_plausible(self)  # mounts near the CG, element rates in physical ranges

    @property
    def control_name(self):
        """:attr:`name` made a valid python-control system name (``"powertrain.v2"`` -> ``"powertrain_v2"``)."""
        return control_name(self.name)

    # ------------------------------------------------------------ structure
    @functools.cached_property
    def _layout(self):
        """Base-DOF offsets, connectivity ``G^T`` (rows g_ia), base terms and element list."""
        n = 6
        base_index = {}
        for m in self.mounts:
            if m.base is not None:
                base_index[m.name] = n
                n += 3
        cg = self.powertrain.cg
        Gt = connectivity(rotation_matrix([m.orientation_deg for m in self.mounts]),
                          [m.position - cg for m in self.mounts], [base_index.get(m.name) for m in self.mounts], n)
        Gt.setflags(write=False)
        items = [(m, a, m.elements[a]) for m in self.mounts for a in range(3)]  # (mount, axis index, element)
        # A base given by a FRF has no constant mass, spring or damper: it enters the direct FRF only.
        base = base_matrices(n, [(base_index[m.name], m.base.mass, m.base.stiffness, m.base.damping)
                                 for m in self.mounts if isinstance(m.base, Base)])
        for X in base:
            X.setflags(write=False)
        return dict(n=n, base_index=base_index, items=items, Gt=Gt, G=Gt.T, base=base)

    @property
    def ndof(self):
        """Number of generalised coordinates (6 plus 3 per compliant base)."""
        return self._layout["n"]

    @property
    def dof_names(self):
        """Names of the generalised coordinates."""
        return dof_names(self.mount_names, self._base_mount_names)

    @property
    def mount_names(self):
        """Mount names, in order."""
        return [m.name for m in self.mounts]

    @property
    def _base_mount_names(self):
        return [m.name for m in self.mounts if m.base is not None]

    @property
    def element_names(self):
        """``<mount>_<axis>`` for every element, in assembly order."""
        return element_names(self.mount_names)

    @property
    def elements(self):
        """Elements in assembly order."""
        return [e for _, _, e in self._layout["items"]]

    @property
    def connectivity(self):
        """Matrix ``G`` (ndof x n_elements) of the vectors ``g_ia``: deflections ``d = G^T Q``."""
        return self._layout["G"].copy()

    @property
    def active_inputs(self):
        """Names of the actuator-command inputs, with their element indices."""
        out = []
        for m in self.mounts:
            act = [a for a in range(3) if getattr(m.elements[a], "is_active", False)]
            for a in act:
                nm = f"{m.name}_u" if len(act) == 1 else f"{m.name}_u{AXIS_NAMES[a]}"
                out.append((nm, self.element_names.index(f"{m.name}_{AXIS_NAMES[a]}")))
        return out

    @property
    def input_names(self):
        """Plant inputs: ``T`` then one ``<mount>_u`` per active axis."""
        return ["T"] + [nm for nm, _ in self.active_inputs]

    @property
    def tra_direction(self):
        """Unit torque-roll-axis direction (reference frame)."""
        return self.powertrain.tra_direction

    # ------------------------------------------------------------ matrices
    def mass_matrix(self):
        """Mass matrix of the generalised coordinates (kg, kg m^2)."""
        M = self._layout["base"][0].copy()
        M[:6, :6] += self.powertrain.mass_matrix
        return M

    def _base_matrices(self):
        """Compliant-base stiffness and damping to ground, ``(K_b, C_b)`` (ndof x ndof)."""
        _, Kb, Cb = self._layout["base"]
        return Kb.copy(), Cb.copy()

    def element_rates(self, f_hz=None):
        """Rates ``(k, c)`` of every element (arrays of length n_elements).

        ``f_hz=None`` takes each element's static rates: ``K(0)`` and
        ``dIm K/d omega`` at 0 for realizable elements, the first table point
        for tabulated ones.
        """
        if f_hz is None:  # the static rates need each element's block: kept (the system is frozen)
            cached = self.__dict__.get("_static_rates")
            if cached is None:
                cached = self._rates_at(None)
                for a in cached:
                    a.setflags(write=False)
                self.__dict__["_static_rates"] = cached
            return cached[0].copy(), cached[1].copy()
        return self._rates_at(f_hz)

    def _rates_at(self, f_hz):
        ks, cs = [], []
        for e in self.elements:
            if f_hz is None:
                f0 = float(e.frequency_hz[0]) if hasattr(e, "frequency_hz") else 0.0
                k, c = e.rates(f0)
            else:
                k, c = e.rates(float(f_hz))
            ks.append(float(k))
            cs.append(float(c))
        return np.array(ks), np.array(cs)

    def matrices(self, f_hz=None):
        """Constant-rate matrices ``M, K, C`` with element rates at ``f_hz``.

        Returns
        -------
        M, K, C : ndarray (ndof x ndof)
        """
        k, c = self.element_rates(f_hz)
        Gt = self._layout["Gt"]
        _, Kb, Cb = self._layout["base"]
        return self.mass_matrix(), assemble(Gt, k) + Kb, assemble(Gt, c) + Cb

    def static_deflection(self, torque_nm=0.0, gravity=STANDARD_GRAVITY):
        """Static response to the powertrain's weight and a torque about the crank axis.

        Solves ``K Q = [m g, T e_T, 0, ...]`` with the static element rates
        (see :func:`activemount.system.assembly.static_deflection`).  A base
        given by a FRF enters with the real part of its stiffness at 0 Hz.

        Parameters
        ----------
        torque_nm : float
            Static reaction torque about the crank axis, N m.
        gravity : array_like (3,)
            Gravitational acceleration in the reference frame, m/s^2.

        Returns
        -------
        Q : ndarray (ndof,)
            Static displacement of the generalised coordinates (m, rad).
        deflection : ndarray (n_mounts, 3)
            Each mount's deflection along its local p, q, r axes, m.

        Raises
        ------
        FreeBodyError
            When the mounts leave the powertrain free in some direction (a singular stiffness matrix).
        OutOfRangeError
            When a base FRF table does not start at 0 Hz.
        """
        from .support import require_supported

        require_supported(self, "static deflection")
        check_plausible("torque_nm", check("torque_nm", torque_nm, shape=()), "torque", where="static_deflection",
                        magnitude=True)
        check_plausible("gravity", check("gravity", gravity, shape=(3,)), "gravity", where="static_deflection",
                        magnitude=True)
        _, K, _ = self.matrices()
        for j, base in self.frf_bases:
            K[j:j + 3, j:j + 3] += base.at(0.0)[0].real
        pt = self.powertrain
        Q, d = static_deflection(K, self._layout["Gt"], pt.mass, pt.crank_axis, torque_nm, gravity)
        return Q, d.reshape(len(self.mounts), 3)

    @property
    def frf_bases(self):
        """``(dof offset, BaseFRF)`` of every base given by a FRF."""
        return [(self._layout["base_index"][m.name], m.base) for m in self.mounts if isinstance(m.base, BaseFRF)]

    def _require_realizable_base(self, what):
        if self.frf_bases:
            names = [m.name for m in self.mounts if isinstance(m.base, BaseFRF)]
            raise NotRealizableError(f"{what}: the base under mount(s) {', '.join(names)} is given by a FRF, which has "
                                     "no state-space realization; use frf(..., method='direct')")

    def torque_vector(self):
        """Generalised force of a unit torque about the crank axis."""
        f = np.zeros(self.ndof)
        f[3:6] = self.powertrain.crank_axis
        return f

    # ----------------------------------------------------------------- plant
    def _mechanical_block(self, wrench_inputs=False):
        """Rigid body (+ base masses): inputs T, [wrench], element forces; outputs motions, d, v."""
        import control

        n = self.ndof
        L = self._layout
        G = L["G"]
        ne = G.shape[1]
        M = self.mass_matrix()
        Minv = np.linalg.inv(M)
        Kb, Cb = self._base_matrices()
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ Kb, -Minv @ Cb]])
        Bf = [self.torque_vector()[:, None]]
        if wrench_inputs:
            W = np.zeros((n, 6))
            W[:6, :6] = np.eye(6)
            Bf.append(W)
        Bf.append(-G)
        Bf = np.hstack(Bf)
        B = np.vstack([np.zeros((n, Bf.shape[1])), Minv @ Bf])
        cg = self.powertrain.cg
        rows, names = [], []
        rows.append(np.hstack([np.eye(n), np.zeros((n, n))]))
        names += self.dof_names
        points = [s.name for s in output_signals(self.mount_names) if s.kind == "point"]
        for i, m in enumerate(self.mounts):  # mount-point motions, reference frame
            T = np.zeros((3, n))
            T[:, :6] = mount_transform(m.position - cg)
            rows.append(np.hstack([T, np.zeros((3, n))]))
            names += points[3 * i:3 * i + 3]
        rows.append(np.hstack([G.T, np.zeros((ne, n))]))
        names += [f"{nm}__d" for nm in self.element_names]
        rows.append(np.hstack([np.zeros((ne, n)), G.T]))
        names += [f"{nm}__v" for nm in self.element_names]
        C = np.vstack(rows)
        D = np.zeros((C.shape[0], B.shape[1]))
        inputs = ["T"] + (list(WRENCH_INPUTS) if wrench_inputs else []) + [f"{nm}__F" for nm in self.element_names]
        states = [f"{d}" for d in self.dof_names] + [f"{d}_dot" for d in self.dof_names]
        return control.ss(A, B, C, D, inputs=inputs, outputs=names, states=states, name="body")

    @property
    def monitors(self):
        """Elements and the internal signals the plant reports for them: ``[(element index, names)]``.

        Each active element reports its actuator displacement ``x_A`` (m) and,
        for a hydraulic-based or piezoelectric mount, its fluid pressure
        (``p_1`` or ``p``, Pa) as plant outputs ``<mount>_x_A``, ``<mount>_p_1``:
        the quantities the actuator's stroke and the fluid's cavitation limit.
        A load-sensed hydraulic mount reports its force estimate and pressure
        (``<mount>_F<axis>_est``, ``<mount>_p_1``).
        """
        return [(e, tuple(name for name, _, _ in el.monitor_signals)) for e, el in enumerate(self.elements)
                if getattr(el, "monitor_signals", ())]

    def output_signals(self):
        """The plant's outputs as :class:`~activemount.system.geometry.OutputSignal` entries, in order."""
        return output_signals(self.mount_names, self._base_mount_names, self.monitors)

    def output_names(self):
        """Plant outputs: CG motions, per mount ``_F<axis>``, ``_d<axis>``, ``_p<x|y|z>``, then monitors."""
        return [s.name for s in self.output_signals()]

    def plant(self, wrench_inputs=False):
        """Interconnected LTI plant as a :class:`control.StateSpace`.

        Assembled directly from the rigid-body matrices and one block per
        element (cost linear in the number of mounts); equal to the
        :func:`control.interconnect` of those blocks.

        Parameters
        ----------
        wrench_inputs : bool
            Also take generalised forces at the CG as inputs
            (``f_x, f_y, f_z`` in N, ``m_x, m_y, m_z`` in N m).

        Returns
        -------
        control.StateSpace
            Inputs ``T`` (N m about the crank axis), ``<mount>_u`` (actuator
            commands, m) [, wrench]; outputs ``x, y, z, rx, ry, rz`` (m, rad),
            ``<mount>_F<p|q|r>`` (N, into the base), ``<mount>_d<p|q|r>`` (m),
            ``<mount>_p<x|y|z>`` (mount-point displacement, m) and, for a
            compliant base, ``<mount>_b<x|y|z>`` among the first outputs.

        Raises
        ------
        NotRealizableError
            When an element (e.g. tabulated) has no state-space realization.

        Notes
        -----
        Built once per system and ``wrench_inputs`` (the system and its parts
        are frozen) and shared between calls: copy it before changing it in place.
        """
        key = bool(wrench_inputs)
        cache = self.__dict__.setdefault("_plant_cache", {})
        if key not in cache:
            cache[key] = self._build_plant(key)
        return cache[key]

    def _element_blocks(self):
        """State-space matrices of every element, built once (the system and its elements are frozen).

        Returns a list of ``(A, B, C, D, inputs, outputs, states)`` per element
        (``None`` for an element without a realization); monitored active
        elements are taken with their internal outputs.  A realization error
        is kept and raised by whoever needs the block.
        """
        cache = self.__dict__.get("_element_block_cache")
        if cache is None:
            monitored = {e for e, _ in self.monitors}
            cache = []
            for i, (nm, e) in enumerate(zip(self.element_names, self.elements, strict=True)):
                if type(e) is VoigtElement:  # no states, F = k x + c x_dot: no python-control system needed
                    cache.append(_VOIGT_SHAPES + (np.array([[e.k, e.c]]),) + _VOIGT_LABELS)
                    continue
                try:
                    blk = e.statespace(name=nm, internal=True) if i in monitored else e.statespace(name=nm)
                except NotRealizableError as exc:
                    cache.append(NotRealizableError(f"element {nm}: {exc}"))
                    continue
                mats = tuple(np.asarray(X, float) for X in (blk.A, blk.B, blk.C, blk.D))
                for X in mats:
                    X.setflags(write=False)
                cache.append(mats + (tuple(blk.input_labels), tuple(blk.output_labels), tuple(blk.state_labels)))
            self.__dict__["_element_block_cache"] = cache
        return cache

    def _build_plant(self, wrench_inputs):
        """The interconnected plant assembled directly from the body and the element blocks.

        With ``Q`` the generalised coordinates and ``xi`` the elements' states,
        element ``e`` sees ``d_e = g_e . Q``, ``v_e = g_e . Q'`` (and its
        command ``u``) and returns ``F_e = C_e xi_e + Dx_e d_e + Dv_e v_e +
        Du_e u``; the body obeys ``M Q'' = -K_b Q - C_b Q' + e_T T [+ w] -
        G F``.  Every element contributes a block of rows and columns, so the
        cost is linear in the number of mounts (``control.interconnect`` on
        the same blocks, :meth:`_interconnect_plant`, is the reference the
        tests compare against).  States, inputs and outputs carry the names
        the interconnection gives them.
        """
        import control

        self._require_realizable_base("plant")
        blocks = self._element_blocks()
        for blk in blocks:
            if isinstance(blk, NotRealizableError):
                raise NotRealizableError(str(blk)) from None
        n = self.ndof
        G = self._layout["G"]  # (n, ne)
        ne = G.shape[1]
        names = self.element_names
        active = self.active_inputs
        nu = len(active)
        nw = 1 + (6 if wrench_inputs else 0)  # T [, wrench]
        col_u = {idx: nw + j for j, (_, idx) in enumerate(active)}
        nstate = [blk[0].shape[0] for blk in blocks]
        off = np.concatenate([[0], np.cumsum(nstate)]).astype(int)
        ns = int(off[-1])
        N, m = 2 * n + ns, nw + nu
        # Per element: the force row of its block (F_T first) split into states and (d, v, u) feedthroughs.
        dx, dv = np.zeros(ne), np.zeros(ne)
        CF = np.zeros((ne, ns))  # force from the element states
        DF = np.zeros((ne, m))  # force from the plant inputs (commands)
        Bx, Bv = np.zeros((ns, ne)), np.zeros((ns, ne))  # element states driven by d and v
        Ae = np.zeros((ns, ns))
        Bu = np.zeros((ns, m))
        for e, (Ab, Bb, Cb, Db, inp, _out, _st) in enumerate(blocks):
            ix, iv = inp.index("x"), inp.index("x_dot")
            s = slice(off[e], off[e + 1])
            dx[e], dv[e] = Db[0, ix], Db[0, iv]
            CF[e, s] = Cb[0]
            Ae[s, s] = Ab
            Bx[s, e], Bv[s, e] = Bb[:, ix], Bb[:, iv]
            if e in col_u:
                iu = inp.index("u")
                DF[e, col_u[e]] = Db[0, iu]
                Bu[s, col_u[e]] = Bb[:, iu]
        Minv = np.linalg.inv(self.mass_matrix())
        Kb, Cb_ = self._base_matrices()
        MG = Minv @ G
        Gt = G.T
        A = np.zeros((N, N))
        A[:n, n:2 * n] = np.eye(n)
        A[n:2 * n, :n] = -(Minv @ Kb) - (MG * dx) @ Gt
        A[n:2 * n, n:2 * n] = -(Minv @ Cb_) - (MG * dv) @ Gt
        A[n:2 * n, 2 * n:] = -MG @ CF
        A[2 * n:, :n] = Bx @ Gt
        A[2 * n:, n:2 * n] = Bv @ Gt
        A[2 * n:, 2 * n:] = Ae
        Bf = np.zeros((n, m))
        Bf[:, 0] = self.torque_vector()
        if wrench_inputs:
            Bf[:6, 1:7] = np.eye(6)
        B = np.zeros((N, m))
        B[n:2 * n] = Minv @ Bf - MG @ DF
        B[2 * n:] = Bu
        # Output rows, one recipe per kind of signal (as OutputSignal describes them).
        cg = self.powertrain.cg
        Tp = mount_transform([mt.position - cg for mt in self.mounts]).reshape(-1, 6)  # mount-point rows
        signals = self.output_signals()
        C = np.zeros((len(signals), N))
        D = np.zeros((len(signals), m))
        for r, sig in enumerate(signals):
            k = sig.index
            if sig.kind == "dof":
                C[r, k] = 1.0
            elif sig.kind == "point":
                C[r, :6] = Tp[k]
            elif sig.kind == "deflection":
                C[r, :n] = Gt[k]
            elif sig.kind == "force":
                C[r, :n], C[r, n:2 * n], C[r, 2 * n:] = dx[k] * Gt[k], dv[k] * Gt[k], CF[k]
                D[r] = DF[k]
            else:  # "monitor": the element block's own output of that name
                Ab, Bb, Cb, Db, inp, out, _st = blocks[k]
                j = out.index(sig.component)
                C[r, :n] = Db[j, inp.index("x")] * Gt[k]
                C[r, n:2 * n] = Db[j, inp.index("x_dot")] * Gt[k]
                C[r, 2 * n + off[k]:2 * n + off[k + 1]] = Cb[j]
                if k in col_u:
                    D[r, col_u[k]] = Db[j, inp.index("u")]
        inputs = ["T"] + (list(WRENCH_INPUTS) if wrench_inputs else []) + [nm for nm, _ in active]
        states = ([f"body_{d}" for d in self.dof_names] + [f"body_{d}_dot" for d in self.dof_names]
                  + [f"{names[e]}_{st}" for e, blk in enumerate(blocks) for st in blk[6]])
        return control.ss(A, B, C, D, inputs=inputs, outputs=[s.name for s in signals], states=states,
                          name=self.control_name)

    def _interconnect_plant(self, wrench_inputs=False):
        """The same plant by :func:`control.interconnect` of the body and element blocks (the reference).

        Independent of :meth:`_build_plant` but for the element blocks; its
        cost grows faster than linearly with the number of mounts.
        """
        import control

        self._require_realizable_base("plant")
        body = self._mechanical_block(wrench_inputs)
        blocks, connections = [body], []
        names = self.element_names
        monitored = {e for e, _ in self.monitors}
        for i, (nm, e) in enumerate(zip(names, self.elements, strict=True)):
            try:
                blk = e.statespace(name=nm, internal=True) if i in monitored else e.statespace(name=nm)
            except NotRealizableError as exc:
                raise NotRealizableError(f"element {nm}: {exc}") from None
            blocks.append(blk)
            connections += [[f"{nm}.x", f"body.{nm}__d"], [f"{nm}.x_dot", f"body.{nm}__v"],
                            [f"body.{nm}__F", f"{nm}.F_T"]]
        inplist = ["body.T"] + [f"body.{w}" for w in WRENCH_INPUTS if wrench_inputs]
        inputs = ["T"] + (list(WRENCH_INPUTS) if wrench_inputs else [])
        for unm, idx in self.active_inputs:
            inplist.append(f"{names[idx]}.u")
            inputs.append(unm)
        signals = self.output_signals()
        # Where each output is measured: the body block for motions and deflections, the element for its force
        # and its monitored internal signals.
        where = dict(dof=lambda s: f"body.{s.name}", point=lambda s: f"body.{s.name}",
                     force=lambda s: f"{names[s.index]}.F_T", deflection=lambda s: f"body.{names[s.index]}__d",
                     monitor=lambda s: f"{names[s.index]}.{s.component}")
        outlist = [where[s.kind](s) for s in signals]
        outputs = [s.name for s in signals]
        sys = control.interconnect(blocks, connections=connections, inplist=inplist, outlist=outlist,
                                   inputs=inputs, outputs=outputs, name=self.control_name, check_unused=False)
        return control.ss(sys)

    # -------------------------------------------------------------- analyses
    def modes(self, kind="complex", f_hz=None, **kwargs):
        """Eigensolutions; see :func:`activemount.system.modes.compute_modes`."""
        from .modes import compute_modes

        self._require_realizable_base("modes")
        return compute_modes(self, kind=kind, f_hz=f_hz, **kwargs)

    def frf(self, f_hz, outputs=None, inputs=None, method="statespace"):
        """Frequency responses; see :func:`activemount.system.frf.compute_frf`."""
        from .frf import compute_frf

        return compute_frf(self, f_hz, outputs=outputs, inputs=inputs, method=method)

    def transmissibility(self, f_hz, method="direct"):
        """Base reaction wrench per unit torque; see :func:`activemount.system.frf.transmissibility`."""
        from .frf import transmissibility

        return transmissibility(self, f_hz, method=method)

    def decoupling(self, f_hz, method="direct"):
        """Response-based decoupling index; see :func:`activemount.system.modes.response_decoupling`."""
        from .modes import response_decoupling

        return response_decoupling(self, f_hz, method=method)

    def replace(self, **changes):
        """Copy with some fields changed."""
        import dataclasses

        return dataclasses.replace(self, **changes)
