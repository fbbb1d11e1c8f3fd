"""Active mounts: hydraulic-based and piezoelectric (Figs. 8 and 9 of the review of hydraulic mounts).

Both mounts transmit to the rigid base the cross-point force (the review's section 4)::

    F_T(s) = K_TP(s) X(s) + K_TA(s) X_A(s)

with ``X`` the deflection of the mount (positive in compression, as for every element) and ``X_A``
the actuator displacement.  ``K_TP`` is the dynamic stiffness with the actuator held (``x_A = 0``), so
passive analyses see an active mount as the passive element ``K_TP``; the static load is carried by
the rubber and ``x_A`` is a dynamic (zero-mean) signal.  The command ``u`` (m) reaches ``x_A``
through an optional :class:`Actuator` model of unit DC gain (ideal, first or second order), which also
carries the stroke and force limits: a linear block cannot enforce them, so they are checked wherever a
stroke is reported.  The actuator force (on the actuator's moving part) is linear in the two monitored
signals, ``F_A = c_x x_A + c_p p`` (:meth:`ActiveElement.actuator_force_coefficients`,
``docs/theory.md#actuator-limits``).

:class:`HydraulicActiveMount` is :class:`~activemount.mounts.HydraulicMount` (the same parameter names,
``k_r, b_r, A_r``, ...) with an actuator piston of area ``A_A`` in the upper chamber;
:class:`PiezoActiveMount` is a piezo stack driving a fluid lever, in the displacement-magnifying layout
(:data:`PIEZO_MOUNT`) or as a force lever (:data:`PIEZO_MOUNT_FORCE_LEVER`).  Deprecated field names
(``c_r, A_T``, and ``c_s, c_L`` of the piezoelectric mount) are accepted with a
:class:`DeprecationWarning`.  The equations, the realizations, the lever and the static load path:
``docs/theory.md#active-mounts`` (section 8); the review is ``[Review]`` of ``docs/references.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..deprecation import deprecated_alias, renamed_fields, take_renamed
from ..errors import ParameterError
from ..validation import check, checked_replace
from . import hydraulic
from ._preset_lookup import deprecated_table, find_preset
from .elements import ELEMENT_INPUTS, ELEMENT_OUTPUT, Element, _ret, as_f_hz
from .hydraulic import MOUNT_D, X_REF, HydraulicMount, hydraulic_dynamic_stiffness

__all__ = [
    "Actuator",
    "ActiveElement",
    "HydraulicActiveMount",
    "PiezoActiveMount",
    "ACTIVE_MOUNT_D",
    "ACTIVE_MOUNT_D_AREA_RATIO",
    "ACTIVE_MOUNT_D_ACTUATOR",
    "PIEZO_MOUNT",
    "PIEZO_MOUNT_FORCE_LEVER",
    "PIEZO_ACTUATOR",
    "get_active_preset",
    "ACTIVE_INPUTS",
]

#: Input names of every active element block: deflection (m), its rate (m/s), command (m).
ACTIVE_INPUTS = (*ELEMENT_INPUTS, "u")


# ----------------------------------------------------------------- actuator
@renamed_fields(peak_force_n="force_limit_n")
@dataclass(frozen=True)
class Actuator:
    """Actuator dynamics from the command ``u`` (m) to the displacement ``x_A`` (m).

    Unit DC gain.  ``f_a_hz = None``: ideal, ``x_A = u``.  ``f_a_hz`` alone:
    first order ``1 / (1 + s / omega_a)``.  ``f_a_hz`` and ``zeta``: second
    order ``omega_a^2 / (s^2 + 2 zeta omega_a s + omega_a^2)``, with
    ``omega_a = 2 pi f_a_hz``.

    Examples
    --------
    >>> a = Actuator(f_a_hz=100.0)
    >>> round(float(abs(a.transfer(100.0))), 4)    # -3 dB at the bandwidth
    0.7071
    """

    f_a_hz: float | None = None
    """Bandwidth (first order) or natural frequency (second order) in Hz (> 0); ``None`` for ideal."""
    zeta: float | None = None
    """Damping ratio of the second-order model (> 0); ``None`` for first order or ideal."""
    stroke_limit_m: float | None = None
    """Largest actuator displacement amplitude ``|x_A|`` in m (> 0); ``None`` for unlimited."""
    force_limit_n: float | None = None
    """Largest force on the actuator's moving part in N (> 0), mean and dynamic parts together; ``None`` for
    unlimited.  Hydraulic-based mount: the piston force ``A_A p_1``; piezoelectric mount: the stack force."""

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "f_a_hz", check("f_a_hz", self.f_a_hz, shape=(), positive=True,
                                                 allow_none=True, where=where))
        object.__setattr__(self, "zeta", check("zeta", self.zeta, shape=(), positive=True,
                                               allow_none=True, where=where))
        object.__setattr__(self, "stroke_limit_m", check("stroke_limit_m", self.stroke_limit_m, shape=(),
                                                         positive=True, allow_none=True, where=where))
        object.__setattr__(self, "force_limit_n", check("force_limit_n", self.force_limit_n, shape=(),
                                                        positive=True, allow_none=True, where=where))
        if self.zeta is not None and self.f_a_hz is None:
            raise ParameterError(f"{where}: parameter 'zeta' = {self.zeta:g} violates the rule: "
                                 "needs 'f_a_hz' (the natural frequency of the second-order model)")

    @property
    def order(self):
        """Number of actuator states: 0 (ideal), 1 or 2."""
        if self.f_a_hz is None:
            return 0
        return 1 if self.zeta is None else 2

    def transfer(self, f_hz):
        """Frequency response ``x_A / u`` (dimensionless, complex)."""
        f = as_f_hz(f_hz)
        s = 2j * np.pi * f
        if self.order == 0:
            H = np.ones_like(s)
        else:
            w = 2 * np.pi * self.f_a_hz
            H = 1 / (1 + s / w) if self.order == 1 else w**2 / (s**2 + 2 * self.zeta * w * s + w**2)
        return _ret(f_hz, H)

    def _matrices(self):
        """Scaled ``(A, B, C, D, states)``: states ``x_A / X_REF`` (and ``x_A' / (X_REF omega_a)``)."""
        if self.order == 0:
            return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1)), []
        w = 2 * np.pi * self.f_a_hz
        if self.order == 1:
            return (np.array([[-w]]), np.array([[w / X_REF]]), np.array([[X_REF]]), np.zeros((1, 1)),
                    ["x_A_scaled"])
        z = self.zeta
        A = np.array([[0.0, w], [-w, -2 * z * w]])
        B = np.array([[0.0], [w / X_REF]])
        C = np.array([[X_REF, 0.0]])
        return A, B, C, np.zeros((1, 1)), ["x_A_scaled", "x_A_dot_scaled"]

    def statespace(self, name=None):
        """Block ``u -> x_A`` (m to m)."""
        import control

        A, B, C, D, states = self._matrices()
        return control.ss(A, B, C, D, inputs=["u"], outputs=["x_A"], states=states or None, name=name)


IDEAL_ACTUATOR = Actuator()


def _actuator(value, where):
    if value is None:
        return IDEAL_ACTUATOR
    if not isinstance(value, Actuator):
        raise ParameterError(f"{where}: parameter 'actuator' = {value!r:.80} violates the rule: "
                             "must be an Actuator (or None for an ideal actuator)")
    return value


# ----------------------------------------------------------- common base
class ActiveElement(Element):
    """Common interface of active mount elements (mixin for frozen dataclasses).

    Subclasses provide ``_K_TP_s(s)``, ``_K_TA_s(s)`` (closed forms in the
    Laplace variable) and ``_core()``: the scaled block with inputs
    ``(x, x_dot, x_A)``.  This class adds the actuator and the public API.
    """

    #: True for elements with an actuator command input ``u``.
    is_active = True

    #: Internal signals of the block that a mounting-system plant reports for this element:
    #: (name of the block output, unit, what it is).  Subclasses list theirs.
    monitor_signals: ClassVar[tuple] = (("x_A", "m", "actuator displacement"),)

    #: Name of the monitored fluid pressure (Pa) and what it is called in messages; ``None`` if there is none.
    pressure_signal: ClassVar[str | None] = None
    pressure_name: ClassVar[str] = "fluid"

    # The dataclass field ``actuator`` is declared in each subclass.

    #: Deprecated field name -> current name (set by :func:`~activemount.deprecation.renamed_fields`).
    _renamed_fields: ClassVar[dict] = {}

    def replace(self, **changes):
        """Copy with some parameters changed (validated again); deprecated field names are accepted, with a warning."""
        changes = take_renamed(changes, self._renamed_fields, f"{type(self).__name__}.replace")
        return checked_replace(self, changes)

    def with_actuator(self, actuator):
        """The same mount with another :class:`Actuator`."""
        return self.replace(actuator=actuator)

    @property
    def stroke_limit_m(self):
        """The actuator's stroke limit in m, ``None`` when unlimited."""
        return self.actuator.stroke_limit_m

    @property
    def force_limit_n(self):
        """The actuator's force limit in N, ``None`` when unlimited."""
        return self.actuator.force_limit_n

    # deprecated alias of force_limit_n
    peak_force_n = deprecated_alias("peak_force_n", "force_limit_n", "ActiveElement")

    def actuator_force_coefficients(self, f_hz):
        """Coefficients of the actuator force ``F_A = c_x x_A + c_p p`` in the monitored signals.

        Parameters
        ----------
        f_hz : array_like
            Frequencies, Hz (0 allowed: the static relation).

        Returns
        -------
        c_x, c_p : ndarray, complex, shape (n_freq,)
            N per m of actuator displacement and N per Pa of the monitored
            pressure :attr:`pressure_signal` (``c_p = 0`` without one).
        """
        f = as_f_hz(f_hz)
        c_x, c_p = self._force_coefficients_s(2j * np.pi * f)
        return np.broadcast_to(c_x, f.shape).astype(complex), np.broadcast_to(c_p, f.shape).astype(complex)

    def _force_coefficients_s(self, s):  # pragma: no cover - interface
        raise NotImplementedError

    def static_monitors(self, deflection_m):
        """Monitored signals under a static deflection (m, the element's sign) with the actuator at rest.

        Returns
        -------
        dict
            Monitor name -> static value in its unit (``x_A`` is 0: the
            actuator carries only the dynamic force).
        """
        x = check("deflection_m", deflection_m, shape=())
        per_x, _ = self.monitor_frf(0.0)
        return {name: float(per_x[i, 0].real * x) for i, (name, _, _) in enumerate(self.monitor_signals)}

    # ----------------------------------------------------- frequency domain
    def K_TP(self, f_hz):
        """Passive cross-point stiffness ``F_T / X`` with ``x_A = 0``, complex N/m."""
        f = as_f_hz(f_hz)
        return _ret(f_hz, self._K_TP_s(2j * np.pi * f))

    def K_TA(self, f_hz):
        """Active cross-point stiffness ``F_T / X_A`` with ``x = 0``, complex N/m."""
        f = as_f_hz(f_hz)
        return _ret(f_hz, self._K_TA_s(2j * np.pi * f))

    def K_TU(self, f_hz):
        """Transfer from the command, ``F_T / U = K_TA * (x_A / u)`` with ``x = 0``, complex N/m."""
        f = as_f_hz(f_hz)
        return _ret(f_hz, self._K_TA_s(2j * np.pi * f) * np.atleast_1d(self.actuator.transfer(f)))

    def dynamic_stiffness(self, f_hz):
        """``K_TP``: passive analyses see the mount with its actuator held."""
        return self.K_TP(f_hz)

    def plot_cross_point(self, f_hz, label=None, **kwargs):
        """Plot ``K_TP`` and ``K_TA``; see :func:`activemount.plotting.active.plot_cross_point`."""
        from ..plotting.active import plot_cross_point

        return plot_cross_point([self], f_hz, labels=[label] if label else None, **kwargs)

    def transmitted_force(self, f_hz, X, X_A):
        """``F_T = K_TP X + K_TA X_A`` for complex amplitudes ``X``, ``X_A`` (m), in N."""
        return self.K_TP(f_hz) * np.asarray(X) + self.K_TA(f_hz) * np.asarray(X_A)

    # ---------------------------------------------------------- state space
    def statespace(self, name=None, internal=False):
        """Minimal state-space block of the mount.

        Parameters
        ----------
        name : str, optional
            System name.
        internal : bool
            Also output the internal signals (pressures, piston and actuator
            displacements; see the class docstring), after ``F_T``.

        Returns
        -------
        control.StateSpace
            Inputs ``x`` (m), ``x_dot`` (m/s), ``u`` (actuator command, m);
            output ``F_T`` (N) first.  States are in physical reference units
            (pressure of a 1 mm deflection, 1 mm), named ``*_scaled``.
        """
        import control

        Ac, Bc, Cc, Dc, states, outputs = self._core()
        Aa, Ba, Ca, Da, act_states = self.actuator._matrices()
        nc, na = Ac.shape[0], Aa.shape[0]
        # Cascade u -> actuator -> x_A (third core input).
        bA = Bc[:, [2]]
        A = np.block([[Ac, bA @ Ca], [np.zeros((na, nc)), Aa]])
        B = np.block([[Bc[:, :2], bA @ Da], [np.zeros((na, 2)), Ba]])
        C = np.hstack([Cc, Dc[:, [2]] @ Ca])
        D = np.hstack([Dc[:, :2], Dc[:, [2]] @ Da])
        # The last core output is x_A itself.
        if not internal:
            C, D, outputs = C[:1], D[:1], outputs[:1]
        return control.ss(A, B, C, D, inputs=list(ACTIVE_INPUTS), outputs=list(outputs),
                          states=(states + act_states) or None, name=name)


# ------------------------------------------------ hydraulic-based active
@renamed_fields(c_r="b_r", A_T="A_r")
@dataclass(frozen=True)
class HydraulicActiveMount(ActiveElement):
    """Hydraulic-based active mount (Fig. 8 of the review): equations in ``docs/theory.md#active-mounts`` (section 8.2).

    Examples
    --------
    >>> from activemount.mounts import ACTIVE_MOUNT_D, MOUNT_D
    >>> bool(abs(ACTIVE_MOUNT_D.K_TP(10.0) - MOUNT_D.dynamic_stiffness(10.0)) == 0)
    True
    >>> round(float(ACTIVE_MOUNT_D.K_TA(0.0).real) / 1e3, 2)      # A_r A_A / (C_1 + C_2), kN/m
    1.13
    """

    k_r: float
    """Rubber stiffness in N/m (> 0)."""
    b_r: float
    """Rubber viscous damping in N s/m (>= 0); deprecated alias ``c_r``."""
    A_r: float
    """Effective piston area of the rubber in m^2 (> 0), as :attr:`HydraulicMount.A_r`; deprecated alias ``A_T``."""
    A_A: float
    """Actuator piston area in m^2 (>= 0; 0 gives the passive mount)."""
    C_1: float
    """Upper-chamber compliance in m^5/N (> 0)."""
    C_2: float
    """Lower-chamber compliance in m^5/N (> 0)."""
    I_i: float
    """Inertia-track inertance in kg/m^4 (> 0)."""
    R_i: float
    """Inertia-track resistance in N s/m^5 (>= 0)."""
    actuator: Actuator | None = None
    """Actuator dynamics and stroke limit; ``None`` for an ideal, unlimited actuator."""

    model = "active-hydraulic"
    monitor_signals: ClassVar[tuple] = (("x_A", "m", "actuator displacement"),
                                        ("p_1", "Pa", "upper-chamber gauge pressure"))
    pressure_signal: ClassVar[str] = "p_1"
    pressure_name: ClassVar[str] = "upper chamber"

    def __post_init__(self):
        where = type(self).__name__
        rules = dict(k_r="positive", b_r="nonnegative", A_r="positive", A_A="nonnegative",
                     C_1="positive", C_2="positive", I_i="positive", R_i="nonnegative")
        for name, rule in rules.items():
            object.__setattr__(self, name, check(name, getattr(self, name), shape=(), where=where, **{rule: True}))
        object.__setattr__(self, "actuator", _actuator(self.actuator, where))

    @classmethod
    def from_passive(cls, mount, A_A, actuator=None):
        """Active mount from a :class:`HydraulicMount` (decoupler fixed) and a piston area ``A_A`` (m^2)."""
        if not isinstance(mount, HydraulicMount):
            raise ParameterError(f"{cls.__name__}.from_passive: parameter 'mount' = {mount!r:.80} "
                                 "violates the rule: must be a HydraulicMount")
        if mount.free_decoupler:
            raise ParameterError(f"{cls.__name__}.from_passive: parameter 'mount' has a free decoupler "
                                 f"(I_d = {mount.I_d:g}), which violates the rule: the model of the review's Fig. 8 "
                                 "has none; use mount.with_fixed_decoupler()")
        return cls(k_r=mount.k_r, b_r=mount.b_r, A_r=mount.A_r, A_A=A_A, C_1=mount.C_1, C_2=mount.C_2,
                   I_i=mount.I_i, R_i=mount.R_i, actuator=actuator)

    @property
    def passive(self):
        """The passive hydraulic mount with the actuator held: ``K_TP`` of this mount."""
        return HydraulicMount(k_r=self.k_r, b_r=self.b_r, A_r=self.A_r, C_1=self.C_1, C_2=self.C_2,
                              I_i=self.I_i, R_i=self.R_i)

    def _K_TP_s(self, s):
        return hydraulic_dynamic_stiffness(s, self.k_r, self.b_r, self.A_r, self.C_1, self.C_2, self.I_i, self.R_i)

    def _K_TA_s(self, s):
        s = np.asarray(s, dtype=complex)
        Z = self.I_i * s + self.R_i
        G = (1 + self.C_2 * s * Z) / (self.C_1 + self.C_2 + self.C_1 * self.C_2 * s * Z)
        return self.A_r * self.A_A * G

    def _force_coefficients_s(self, s):
        # Massless actuator piston: the fluid force on it is all the actuator pushes against.
        return 0.0, self.A_A

    @property
    def static_stiffness(self):
        """``K_TP(0) = k_r + A_r^2 / (C_1 + C_2)`` in N/m."""
        return self.passive.static_stiffness

    @property
    def static_active_stiffness(self):
        """``K_TA(0) = A_r A_A / (C_1 + C_2)`` in N/m."""
        return self.A_r * self.A_A / (self.C_1 + self.C_2)

    @property
    def track_resonance_hz(self):
        """Inertia-track resonance (Hz), the same as the passive mount's."""
        return self.passive.track_resonance_hz

    def state_units(self):
        """Reference units of the fluid states ``(p_ref [Pa], q_ref [m^3/s])``, as the passive mount's."""
        return self.passive.state_units()

    def _core(self):
        k_r, b_r, Ar, AA, C1, C2, Ii, Ri = (self.k_r, self.b_r, self.A_r, self.A_A, self.C_1, self.C_2,
                                            self.I_i, self.R_i)
        g = 1 + C1 / C2
        # States (p_1*, q_i), inputs (x, x_dot, x_A); docs/theory.md section 8.2.
        Am = np.array([[0.0, -1 / C1], [g / Ii, -Ri / Ii]])
        Bm = np.array([[0.0, Ar / C1, 0.0], [-Ar / (C2 * Ii), 0.0, AA / (C1 * Ii)]])
        Cm = np.array([
            [Ar, 0.0],            # F_T
            [1.0, 0.0],           # p_1 = p_1* + A_A x_A / C_1
            [-C1 / C2, 0.0],      # p_2 = (A_r x - C_1 p_1*) / C_2
            [0.0, 1.0],           # q_i
            [0.0, 0.0],           # x_A
        ])
        Dm = np.array([
            [k_r, b_r, Ar * AA / C1],
            [0.0, 0.0, AA / C1],
            [Ar / C2, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
        ])
        p_ref, q_ref = self.state_units()
        S = np.diag([p_ref, q_ref])
        Sinv = np.diag([1 / p_ref, 1 / q_ref])
        return (Sinv @ Am @ S, Sinv @ Bm, Cm @ S, Dm, ["p_1star_scaled", "q_i_scaled"],
                [ELEMENT_OUTPUT, "p_1", "p_2", "q_i", "x_A"])


#: Actuator piston area of :data:`ACTIVE_MOUNT_D` as a fraction of ``A_r``.
#: REPRESENTATIVE value, not from the review (which gives no ``A_A``): a piston of
#: a quarter of the rubber's equivalent area (33 mm diameter against 65 mm),
#: the size of the electromagnetic actuator pistons of production active
#: hydraulic mounts.
ACTIVE_MOUNT_D_AREA_RATIO = 0.25

#: Actuator of :data:`ACTIVE_MOUNT_D`: ideal dynamics, 1 mm stroke, 200 N peak force.
#: REPRESENTATIVE values, not from the review (which gives no actuator data): the
#: electromagnetic (moving-magnet or voice-coil) actuators built into production
#: active hydraulic engine mounts move their piston by the order of +-1 mm and push
#: with peak forces of the order of 100-300 N; the project takes 1 mm and 200 N
#: (``docs/theory.md#representative-values``).  With ``A_A = 8.3 cm^2`` the piston
#: force ``A_A p_1`` reaches 200 N at 240 kPa, beyond the roughly 100 kPa of
#: pressure swing below which the upper chamber cavitates: the fluid, not the
#: actuator's force, is the binding limit after the stroke.
ACTIVE_MOUNT_D_ACTUATOR = Actuator(stroke_limit_m=1.0e-3, force_limit_n=200.0)

ACTIVE_MOUNT_D = HydraulicActiveMount.from_passive(MOUNT_D, A_A=ACTIVE_MOUNT_D_AREA_RATIO * MOUNT_D.A_r,
                                                   actuator=ACTIVE_MOUNT_D_ACTUATOR)
"""Hydraulic-based active mount built on the review's mount D (decoupler fixed).

The review's values: ``k_r = 320e3 N/m``, ``b_r = 0.5e3 N s/m``,
``A_r = 3.31e-3 m^2``, ``C_1 = 2.5e-11``, ``C_2 = 2.4e-9 m^5/N``,
``I_i = 2.81e6 kg/m^4``, ``R_i = 3.45e7 N s/m^5``.  Representative values:
``A_A = 0.25 A_r = 8.275e-4 m^2`` (:data:`ACTIVE_MOUNT_D_AREA_RATIO`) and the
actuator :data:`ACTIVE_MOUNT_D_ACTUATOR` (ideal dynamics, stroke limit 1 mm,
peak force 200 N); give another with :meth:`~ActiveElement.with_actuator`.

``K_TP`` is Mount D's stiffness; ``K_TA(0) = A_r A_A / (C_1 + C_2) = 1.13 kN/m``
and, above the track resonance, ``|K_TA| -> A_r A_A / C_1 = 109.6 kN/m``: a
fluid-volume actuator acts through the stiff upper chamber, so it is strong
only where the track is blocked.
"""


# ---------------------------------------------------------------- piezo
@renamed_fields(c_s="b_s", c_L="b_L", c_r="b_r")
@dataclass(frozen=True)
class PiezoActiveMount(ActiveElement):
    """Piezoelectric active mount (Fig. 9 of the review): equations in ``docs/theory.md#active-mounts`` (section 8.3).

    Examples
    --------
    >>> from activemount.mounts import PIEZO_MOUNT
    >>> round(PIEZO_MOUNT.static_stiffness / 1e3, 1)        # kN/m
    300.0
    """

    k_p: float
    """Piezo stack stiffness in N/m (> 0)."""
    k_h: float
    """Holder stiffness in N/m (> 0), in series with the stack."""
    A_s: float
    """Area of the small piston, driven by the stack, in m^2 (> 0)."""
    k_s: float
    """Small-piston rubber stiffness in N/m (>= 0)."""
    b_s: float
    """Small-piston rubber viscous damping in N s/m (>= 0; 0 gives a static block); deprecated alias ``c_s``."""
    C: float
    """Compliance of the fluid cylinder in m^5/N (> 0)."""
    A_L: float
    """Area of the large piston, fixed to the top, in m^2 (> 0)."""
    k_L: float
    """Large-piston rubber stiffness in N/m (>= 0)."""
    b_L: float
    """Large-piston rubber viscous damping in N s/m (>= 0); deprecated alias ``c_L``."""
    k_r: float
    """Main (cushion) rubber stiffness in N/m (>= 0)."""
    b_r: float
    """Main (cushion) rubber viscous damping in N s/m (>= 0); deprecated alias ``c_r``."""
    actuator: Actuator | None = None
    """Dynamics from the command to the stack's free stroke; ``None`` for ideal, unlimited."""

    model = "active-piezo"
    monitor_signals: ClassVar[tuple] = (("x_A", "m", "free stroke of the stack (actuator displacement)"),
                                        ("p", "Pa", "gauge pressure of the lever cylinder"))
    pressure_signal: ClassVar[str] = "p"
    pressure_name: ClassVar[str] = "lever cylinder"

    def __post_init__(self):
        where = type(self).__name__
        rules = dict(k_p="positive", k_h="positive", A_s="positive", k_s="nonnegative", b_s="nonnegative",
                     C="positive", A_L="positive", k_L="nonnegative", b_L="nonnegative",
                     k_r="nonnegative", b_r="nonnegative")
        for name, rule in rules.items():
            object.__setattr__(self, name, check(name, getattr(self, name), shape=(), where=where, **{rule: True}))
        object.__setattr__(self, "actuator", _actuator(self.actuator, where))

    @property
    def k_e(self):
        """Stack and holder in series, ``k_p k_h / (k_p + k_h)`` in N/m."""
        return self.k_p * self.k_h / (self.k_p + self.k_h)

    @property
    def lever_ratio(self):
        """Displacement ratio of the rigid fluid lever, ``A_s / A_L``."""
        return self.A_s / self.A_L

    def _K_TP_s(self, s):
        s = np.asarray(s, dtype=complex)
        a = self.k_e + self.k_s + self.b_s * s
        # k_fL a / (a + k_fs) written as A_L^2 a / (C a + A_s^2): finite as C -> 0.
        return (self.k_r + self.k_L + (self.b_r + self.b_L) * s
                + self.A_L**2 * a / (self.C * a + self.A_s**2))

    def _K_TA_s(self, s):
        s = np.asarray(s, dtype=complex)
        a = self.k_e + self.k_s + self.b_s * s
        return self.A_s * self.A_L * self.k_e / (self.C * a + self.A_s**2)

    def _force_coefficients_s(self, s):
        # Stack force k_e (x_A - y_s) with y_s = (k_e x_A - A_s p) / a from the small-piston balance.
        s = np.asarray(s, dtype=complex)
        a = self.k_e + self.k_s + self.b_s * s
        return self.k_e * (self.k_s + self.b_s * s) / a, self.k_e * self.A_s / a

    @property
    def static_stiffness(self):
        """``K_TP(0)`` in N/m."""
        return float(np.real(self._K_TP_s(0.0)))

    @property
    def static_active_stiffness(self):
        """``K_TA(0)`` in N/m (blocked-top force per metre of free stroke)."""
        return float(np.real(self._K_TA_s(0.0)))

    @property
    def stack_static_load_share(self):
        """Fraction of the static load the stack carries (``F_stack / F_T`` at 0 Hz, ``x_A = 0``).

        ``k_e k_sL / ((k_e + k_s + k_fs) K_TP(0))`` with ``k_sL = A_s A_L / C``,
        ``k_fs = A_s^2 / C``; above 1 when the lever magnifies the stroke.
        """
        kfs, ksL = self.A_s**2 / self.C, self.A_s * self.A_L / self.C
        return float(self.k_e * ksL / ((self.k_e + self.k_s + kfs) * self.static_stiffness))

    def stroke_to_cancel(self, deflection_m, f_hz=0.0):
        """Free stroke (m) that cancels the force of a deflection amplitude: ``|K_TP / K_TA| |x|``."""
        return float(abs(self.K_TP(f_hz) / self.K_TA(f_hz)) * abs(deflection_m))

    @property
    def free_stroke_ratio(self):
        """Static ``X / X_A`` of the unloaded top (``F_T = 0``), ``-K_TA(0) / K_TP(0)``."""
        return -self.static_active_stiffness / self.static_stiffness

    def _core(self):
        ke, ks, bs, C, As, AL = self.k_e, self.k_s, self.b_s, self.C, self.A_s, self.A_L
        kfL, kfs, ksL = AL**2 / C, As**2 / C, As * AL / C
        D0 = ke + ks + kfs
        k_top, b_top = self.k_r + self.k_L + kfL, self.b_r + self.b_L
        outputs = [ELEMENT_OUTPUT, "p", "y_s", "F_stack", "x_A"]
        if bs == 0.0:
            # y_s = (k_e x_A - k_sL x) / D0 is algebraic: a static block.
            y = np.array([-ksL / D0, 0.0, ke / D0])
            rows = [
                np.array([k_top, b_top, 0.0]) + ksL * y,
                np.array([AL / C, 0.0, 0.0]) + As / C * y,
                y,
                np.array([0.0, 0.0, ke]) - ke * y,
                np.array([0.0, 0.0, 1.0]),
            ]
            return np.zeros((0, 0)), np.zeros((0, 3)), np.zeros((5, 0)), np.vstack(rows), [], outputs
        y_ref = X_REF
        A = np.array([[-D0 / bs]])
        B = np.array([[-ksL, 0.0, ke]]) / (bs * y_ref)
        Cm = np.array([[ksL], [As / C], [1.0], [-ke], [0.0]]) * y_ref
        D = np.array([
            [k_top, b_top, 0.0],
            [AL / C, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, ke],
            [0.0, 0.0, 1.0],
        ])
        return A, B, Cm, D, ["y_s_scaled"], outputs


#: Actuator of :data:`PIEZO_MOUNT` and :data:`PIEZO_MOUNT_FORCE_LEVER`: ideal dynamics, 80 um free stroke,
#: 8 kN peak (blocking) force.
#: REPRESENTATIVE values: a multilayer piezo stack extends by about 0.1-0.15 % of
#: its length, so a 60-80 mm stack gives a free stroke of the order of 0.05-0.1 mm;
#: its blocking force is its stiffness times its free stroke (100 N/um times 80 um).
PIEZO_ACTUATOR = Actuator(stroke_limit_m=80e-6, force_limit_n=8.0e3)

PIEZO_MOUNT_FORCE_LEVER = PiezoActiveMount(
    k_p=1.0e8, k_h=5.0e8, A_s=3.0e-4, k_s=1.0e5, b_s=2.0e3, C=9.0e-11, A_L=3.0e-3,
    k_L=5.0e4, b_L=50.0, k_r=1.5e5, b_r=150.0, actuator=PIEZO_ACTUATOR,
)
"""Piezoelectric active mount with the stack on the SMALL piston (a force lever), REPRESENTATIVE values.

A multilayer stack of
``k_p = 100 N/um`` in a holder five times stiffer (``k_h = 500 N/um``); pistons of
20 mm and 62 mm diameter (``A_s = 3e-4``, ``A_L = 3e-3 m^2``, lever ratio 1/10);
small-piston seal ``k_s = 1e5 N/m``, ``b_s = 2e3 N s/m``; large-piston rubber
``k_L = 5e4 N/m``, ``b_L = 50 N s/m``; cushion ``k_r = 1.5e5 N/m``, ``b_r = 150 N s/m``;
a rubber-walled fluid cylinder ``C = 9e-11 m^5/N``; static stiffness 300 kN/m.

This layout cannot do the job of an active mount: the fluid reduces the
stack's stroke tenfold, ``K_TA(0) = 10 kN/m``, and cancelling 0.1 mm of
deflection needs 3.0 mm of free stroke (:meth:`~PiezoActiveMount.stroke_to_cancel`),
against the 0.05-0.1 mm a stack gives.  The stack carries 3.3 % of the static
load (:attr:`~PiezoActiveMount.stack_static_load_share`), through the fluid.
One pole (small-piston seal) at 6.6 kHz.  Actuator :data:`PIEZO_ACTUATOR` (80 um free stroke,
8 kN blocking force; representative).
"""

PIEZO_MOUNT = PiezoActiveMount(
    k_p=1.0e8, k_h=5.0e8, A_s=3.0e-3, k_s=1.0e5, b_s=2.0e3, C=7.92e-13, A_L=3.0e-4,
    k_L=5.0e4, b_L=50.0, k_r=1.5e5, b_r=150.0, actuator=PIEZO_ACTUATOR,
)
"""Piezoelectric active mount in the displacement-magnifying layout, REPRESENTATIVE values (the review gives none).

The stack (``k_p = 100 N/um``, holder ``k_h = 500 N/um``) drives the LARGE
piston (62 mm, ``A_s = 3e-3 m^2``) and the top carries the small one (20 mm,
``A_L = 3e-4 m^2``): the fluid magnifies the stack stroke tenfold.  The fluid
cylinder is stiff, ``C = 7.92e-13 m^5/N`` (a short steel cylinder with a thin
diaphragm; about 1/30 of Mount D's rubber-walled upper chamber), chosen so
that the static stiffness is 300 kN/m like Mount D; seal, rubbers and cushion
as :data:`PIEZO_MOUNT_FORCE_LEVER`.

What it gives: ``K_TA(0) = 1.0 MN/m``, so cancelling 0.1 mm of deflection takes
0.030 mm of free stroke (within a stack's 0.05-0.1 mm); the unloaded top moves
3.3 times the free stroke.  The price is the static load path: the stack
carries 3.3 times the static load (:attr:`~PiezoActiveMount.stack_static_load_share`;
the lever multiplies the fluid path's share of the load by ``A_s / A_L``), so it
must be preloaded for it (a 1200 N load puts about 4 kN on the stack).  One pole (the
driven piston's seal) at 7.5 kHz.  Actuator :data:`PIEZO_ACTUATOR` (80 um free stroke, 8 kN
blocking force; representative).
"""

# The active presets, collected with the others in activemount.mounts.presets.PRESETS.
_PRESETS = {"active_mount_D": ACTIVE_MOUNT_D, "piezo_mount": PIEZO_MOUNT,
            "piezo_mount_force_lever": PIEZO_MOUNT_FORCE_LEVER}


def get_active_preset(name, cls=None, where=None):
    """An active preset by name: the preset of :data:`activemount.mounts.presets.PRESETS` of kind ``cls``.

    The same as ``presets.get_preset(name, kind=cls or ActiveElement, where=where)``,
    except that a nonlinear preset's name is reported unknown rather than of another kind.

    Parameters
    ----------
    name : str
        Preset name, e.g. ``"active_mount_D"``.
    cls : type, optional
        Accept only presets of this class (default any :class:`ActiveElement`).
    where : str, optional
        File and key (or option) for the error message.

    Returns
    -------
    ActiveElement
        The preset (immutable; change it with its ``replace()``).

    Raises
    ------
    ParameterError
        Unknown name or a preset of another kind; the message lists the active presets.
    """
    # the hydraulic presets too, so that a passive name is refused as one of another kind
    return find_preset({**hydraulic._PRESETS, **_PRESETS}, name, kind=cls or ActiveElement, where=where)


def __getattr__(name):
    # ACTIVE_PRESETS (deprecated): the active presets of the one preset table (presets.PRESETS).
    if name == "ACTIVE_PRESETS":
        return deprecated_table(__name__, "ACTIVE_PRESETS", _PRESETS)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
