"""Single-degree-of-freedom system with an active mount ([Review] Fig. 7).

A rigid mass ``m`` (kg) sits on one active mount; positive displacements point
from the mass towards the base, so a positive deflection compresses the
mount::

    m x'' = F - F_T                     (force excitation F on the mass, rigid base)
    m x'' = -F_T                        (base excitation x_b)
    F_T = K_TP d + K_TA x_A,  d = x - x_b

``F_T`` is the force the mount transmits to the base (N), ``d`` the mount
deflection (m), ``x_A`` the actuator displacement (m), which follows the
command ``u`` through the mount's :class:`~activemount.mounts.Actuator`.
With ``Delta(s) = m s^2 + K_TP(s)``::

    force:  F_T = (K_TP F + m s^2 K_TA x_A) / Delta
    base:   F_T = m s^2 (K_TA x_A - K_TP x_b) / Delta

The mean load ``m g`` sits on the rubber (``K_TP(0)``); the actuator carries
only the dynamic force.

Optimal sinusoidal input ([Review] section 4)
---------------------------------------------
For ``x_A = X_A e^{j(omega t + phi_A)}`` with the excitation of phase 0, the
transmitted force is ``F_T = a + b z`` with ``z = X_A e^{j phi_A}``.  Without
a stroke limit, ``z* = -a / b`` cancels it: the mass then moves as if free
(force excitation: ``X = F / (m s^2)``, hence ``z* = K_TP F / (m omega^2 K_TA)``)
or stands still (base excitation: ``z* = K_TP X_b / K_TA``).  With
``|z| <= L``: ``|F_T| = |b| |z - z*|`` is the distance from ``z`` to ``z*``, and the
point of the disc ``|z| <= L`` nearest to ``z*`` is its radial projection
``L z* / |z*|``: the optimum keeps the phase and scales the amplitude to the
limit, leaving ``|F_T| = |a| (1 - L / |z*|)``.  The fluid pressure and the
actuator force are discs in ``z`` too; with them the optimum is the projection
of ``z*`` onto the intersection of the discs
(:func:`activemount.active.optimum.project_onto_discs`), and by default every limit
of the mount's actuator and the cavitation limit are honoured.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..deprecation import renamed_keywords, warn_renamed
from ..errors import ParameterError
from ..mounts.active import ActiveElement
from ..mounts.elements import as_f_hz
from ..mounts.hydraulic import X_REF
from ..validation import check, check_choice

__all__ = ["ActiveSDOF", "STANDARD_GRAVITY"]

#: Standard gravity in m/s^2 (for the static deflection under the mean load).
STANDARD_GRAVITY = 9.80665

_EXCITATIONS = ("force", "base")
_OUTPUTS = ("x", "d", "F_T", "x_A")


@dataclass(frozen=True)
class ActiveSDOF:
    """Mass on one active mount to a rigid or moving base ([Review] Fig. 7).

    Examples
    --------
    >>> from activemount.mounts import ACTIVE_MOUNT_D
    >>> sys = ActiveSDOF(m=35.0, mount=ACTIVE_MOUNT_D)
    >>> round(sys.static_deflection_m * 1e3, 3)      # mm under m g
    1.058
    >>> sys.plant().input_labels
    ['F', 'u']
    """

    m: float
    """Mass in kg (> 0)."""
    mount: ActiveElement = field(repr=True)
    """The active mount (an :class:`~activemount.mounts.ActiveElement`)."""

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "m", check("m", self.m, shape=(), positive=True, where=where))
        if not getattr(self.mount, "is_active", False) or not isinstance(self.mount, ActiveElement):
            raise ParameterError(f"{where}: parameter 'mount' = {self.mount!r:.80} violates the rule: "
                                 "must be an active mount (HydraulicActiveMount, PiezoActiveMount)")

    # ------------------------------------------------------------ static
    @property
    def static_deflection_m(self):
        """Deflection under the mean load ``m g / K_TP(0)`` in m (carried by the rubber)."""
        return self.m * STANDARD_GRAVITY / self.mount.static_stiffness

    @property
    def static_natural_frequency_hz(self):
        """``sqrt(K_TP(0) / m) / 2 pi`` in Hz (a reference, not an eigenvalue of the frequency-dependent mount)."""
        return float(np.sqrt(self.mount.static_stiffness / self.m) / (2 * np.pi))

    # ------------------------------------------------------- state space
    def plant(self, excitation="force", internal=False, name=None):
        """The interconnected plant as a :class:`control.StateSpace`.

        Parameters
        ----------
        excitation : {"force", "base"}
            Force ``F`` (N) on the mass, or base displacement ``x_b`` (m) with
            its rate ``x_b_dot`` (m/s; both are needed because the rubber's
            damping transmits the base velocity directly).
        internal : bool
            Also output the mount's internal signals (pressures, pistons).
        name : str, optional
            System name.

        Returns
        -------
        control.StateSpace
            Inputs ``F, u`` or ``x_b, x_b_dot, u``; outputs ``x`` (mass, m),
            ``d`` (deflection, m), ``F_T`` (N), ``x_A`` (m) and, with
            ``internal``, the mount's internal outputs.  The mass states are
            ``x / X_REF`` and ``x_dot / (X_REF omega_0)`` (``X_REF = 1 mm``,
            ``omega_0`` from :attr:`static_natural_frequency_hz`).
        """
        import control

        check_choice("excitation", excitation, _EXCITATIONS, where=type(self).__name__)
        mount = self.mount.statespace(name="mount", internal=True)
        extra = [s for s in mount.output_labels if s not in ("F_T", "x_A")] if internal else []
        m = self.m
        # Mass states in reference units, x / X_REF and x_dot / (X_REF omega_0), as the mount's are:
        # raw metres next to scaled fluid states cost two to three digits in the frequency response.
        w0 = 2 * np.pi * self.static_natural_frequency_hz
        Am = [[0.0, w0], [0.0, 0.0]]
        Cm = np.diag([X_REF, X_REF * w0])
        b = 1 / (m * X_REF * w0)
        states = ["x_scaled", "x_dot_scaled"]
        if excitation == "force":
            mass = control.ss(Am, [[0.0, 0.0], [b, -b]], Cm, np.zeros((2, 2)),
                              inputs=["F", "F_T"], outputs=["x", "x_dot"], states=states, name="mass")
            blocks = [mass, mount]
            connections = [["mount.x", "mass.x"], ["mount.x_dot", "mass.x_dot"], ["mass.F_T", "mount.F_T"]]
            inplist, inputs = ["mass.F", "mount.u"], ["F", "u"]
            d_out = "mass.x"
        else:
            mass = control.ss(Am, [[0.0], [-b]], Cm, np.zeros((2, 1)),
                              inputs=["F_T"], outputs=["x", "x_dot"], states=states, name="mass")
            rel = control.ss(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((2, 0)),
                             [[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, -1.0]],
                             inputs=["x", "x_dot", "x_b", "x_b_dot"], outputs=["d", "d_dot"], name="rel")
            blocks = [mass, rel, mount]
            connections = [["rel.x", "mass.x"], ["rel.x_dot", "mass.x_dot"], ["mount.x", "rel.d"],
                           ["mount.x_dot", "rel.d_dot"], ["mass.F_T", "mount.F_T"]]
            inplist, inputs = ["rel.x_b", "rel.x_b_dot", "mount.u"], ["x_b", "x_b_dot", "u"]
            d_out = "rel.d"
        outlist = ["mass.x", d_out, "mount.F_T", "mount.x_A"] + [f"mount.{s}" for s in extra]
        unused = [f"mount.{s}" for s in mount.output_labels if s not in ("F_T", "x_A") + tuple(extra)]
        return control.interconnect(blocks, connections=connections, inplist=inplist, outlist=outlist,
                                    inputs=inputs, outputs=list(_OUTPUTS) + extra, ignore_outputs=unused,
                                    name=name or f"sdof_{excitation}")

    # -------------------------------------------------- frequency domain
    def _frf_arrays(self, f, excitation):
        """Direct formulas: ``{output: (H_excitation, H_u)}`` complex arrays on ``f`` (Hz)."""
        s = 2j * np.pi * f
        KTP = np.atleast_1d(self.mount.K_TP(f))
        KTA = np.atleast_1d(self.mount.K_TA(f))
        T = np.atleast_1d(self.mount.actuator.transfer(f))
        ms2 = self.m * s**2
        Delta = ms2 + KTP
        X_u = -KTA * T / Delta
        FT_u = ms2 * KTA * T / Delta
        if excitation == "force":
            X_e = 1 / Delta
            return dict(x=(X_e, X_u), d=(X_e, X_u), F_T=(KTP / Delta, FT_u), x_A=(np.zeros_like(s), T))
        X_e = KTP / Delta
        return dict(x=(X_e, X_u), d=(X_e - 1, X_u), F_T=(-ms2 * KTP / Delta, FT_u), x_A=(np.zeros_like(s), T))

    def frf(self, f_hz, excitation="force", name=None):
        """Frequency response by direct formulas (an independent check of :meth:`plant`).

        Returns
        -------
        control.FrequencyResponseData
            Inputs ``F`` (or ``x_b``, its rate included) and ``u``; outputs
            ``x, d, F_T, x_A``.
        """
        import control

        check_choice("excitation", excitation, _EXCITATIONS, where=type(self).__name__)
        f = as_f_hz(f_hz, where=type(self).__name__)
        H = self._frf_arrays(f, excitation)
        data = np.array([[H[o][0], H[o][1]] for o in _OUTPUTS])
        return control.frd(data, 2 * np.pi * f, inputs=["F" if excitation == "force" else "x_b", "u"],
                           outputs=list(_OUTPUTS), name=name)

    def actuator_limits(self, limits="device"):
        """The mount actuator's :class:`~activemount.active.limits.ActuatorLimits` under the static load ``m g``.

        ``limits`` as for :func:`activemount.active.limits.actuator_limits`.
        """
        from .limits import _element_limits, _limit_overrides

        override = _limit_overrides(limits, ["u"])["u"]
        return (_element_limits(self.mount, "u", "mount", "x_A", self.mount.pressure_signal, self.static_deflection_m,
                                override),)

    def optimal_sinusoidal_input(self, f_hz, amplitude=1.0, excitation="force", stroke_limit_m=None, *,
                                 limits="device"):
        """Actuator input ``x_A = X_A e^{j(omega t + phi_A)}`` minimising ``|F_T|`` within the actuator limits.

        Parameters
        ----------
        f_hz : float or array_like
            Excitation frequencies in Hz (> 0).
        amplitude : float
            ``F0`` in N (force) or ``X_b0`` in m (base excitation), phase 0.
        excitation : {"force", "base"}
        stroke_limit_m : float, optional
            Replaces the stroke limit of ``limits`` (m, > 0).
        limits : "device", None or dict
            ``"device"``: the actuator's stroke and peak force and the
            cavitation of the fluid; ``None``: unconstrained (see
            :func:`activemount.active.limits.actuator_limits`).

        Returns
        -------
        activemount.active.sinusoidal.SinusoidalInputResult
            Arrays ``(1, n_freq)``; excitation ``"F"`` (N) or ``"x_b"`` (m);
            output ``F_T``; input ``u``.

        Raises
        ------
        ParameterError
            For a non-positive frequency, amplitude or stroke limit, or a mount
            without actuator authority (``K_TA = 0``, e.g. ``A_A = 0``).
        """
        from .limits import _build_check, _with_stroke
        from .optimum import _optimise
        from .sinusoidal import SinusoidalInputResult

        where = f"{type(self).__name__}.optimal_sinusoidal_input"
        check_choice("excitation", excitation, _EXCITATIONS, where=where)
        f = np.atleast_1d(check("f_hz", f_hz, positive=True, where=where)).astype(float)
        amplitude = check("amplitude", amplitude, shape=(), positive=True, where=where)
        check("stroke_limit_m", stroke_limit_m, shape=(), positive=True, allow_none=True, where=where)
        lims = _with_stroke(self.actuator_limits(limits), stroke_limit_m, 1)
        device = lims if limits is not None else _with_stroke(self.actuator_limits("device"), stroke_limit_m, 1)
        H = self._frf_arrays(f, excitation)
        a = H["F_T"][0] * amplitude
        b = H["F_T"][1]  # per metre of command
        if np.any(b == 0):
            raise ParameterError(f"{where}: the mount has no actuator authority (K_TA = 0) at "
                                 f"{f[b == 0][0]:g} Hz; an active input cannot change F_T")
        # Monitors: x_A = (x_A / u) u; the fluid pressure from the deflection d = d_e amplitude + d_u u and u.
        MA = np.zeros((2, f.size), complex)
        MB = np.zeros((2, 1, f.size), complex)
        MB[0, 0] = H["x_A"][1]
        sig = self.mount.pressure_signal
        if sig is None:
            MA[1] = np.nan
        else:
            per_x, per_u = self.mount.monitor_frf(f)
            ip = [n for n, _, _ in self.mount.monitor_signals].index(sig)
            d_e, d_u = H["d"]
            MA[1] = per_x[ip] * d_e * amplitude
            MB[1, 0] = per_x[ip] * d_u + per_u[ip]
        HT, Hu = a[None, :], b[None, None, :]
        U, act, feasible, notes = _optimise(f, HT, Hu, np.ones(1), MA, MB, lims, [self.mount])
        mon = MA + MB[:, 0, :] * U[0]
        chk = _build_check(f, device, [self.mount], mon[0:1], mon[1:2])
        return SinusoidalInputResult(
            f_hz=f, inputs=["u"], outputs=["F_T"], weights=np.ones(1), command=U, x_A=mon[0:1],
            forces_passive=HT, forces_active=HT + b * U, excitation="F" if excitation == "force" else "x_b",
            excitation_unit="N" if excitation == "force" else "m", amplitude=amplitude, active_limit=act,
            feasible=feasible, notes=tuple(notes), limits=lims, check=chk,
        )

    @renamed_keywords(axes="ax")
    def plot_transmitted_force(self, f_hz, amplitude=1.0, excitation="force", stroke_limit_m=None, ax=None, *,
                               limits="device"):
        """Plot ``|F_T|`` with and without the optimal input (see :meth:`optimal_sinusoidal_input`)."""
        return self.optimal_sinusoidal_input(f_hz, amplitude, excitation, stroke_limit_m, limits=limits).plot(ax=ax)


def __getattr__(name):
    # one result class serves the SDOF and the 6-DOF systems
    if name == "SinusoidalOptimum":
        from .sinusoidal import SinusoidalInputResult

        warn_renamed("SinusoidalOptimum", "activemount.active.SinusoidalInputResult", __name__, "class")
        return SinusoidalInputResult
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
