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
limit, leaving ``|F_T| = |a| (1 - L / |z*|)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .deprecation import renamed_keywords
from .errors import ParameterError
from .mounts.active import ActiveElement
from .mounts.elements import as_f_hz
from .mounts.hydraulic import X_REF
from .validation import check, check_choice

__all__ = ["ActiveSDOF", "SinusoidalOptimum", "STANDARD_GRAVITY"]

#: Standard gravity in m/s^2 (for the static deflection under the mean load).
STANDARD_GRAVITY = 9.80665

_EXCITATIONS = ("force", "base")
_OUTPUTS = ("x", "d", "F_T", "x_A")


@dataclass(frozen=True)
class SinusoidalOptimum:
    """Actuator input minimising ``|F_T|`` at each frequency (:meth:`ActiveSDOF.optimal_sinusoidal_input`).

    Every array has one entry per frequency (1-D, also for a scalar query).
    """

    f_hz: np.ndarray
    """Frequencies in Hz."""
    X_A: np.ndarray
    """Actuator displacement amplitude in m."""
    phi_A: np.ndarray
    """Phase of ``x_A`` relative to the excitation, rad, in ``(-pi, pi]``."""
    U: np.ndarray
    """Command amplitude in m (``X_A`` divided by the actuator's gain)."""
    phi_U: np.ndarray
    """Phase of the command relative to the excitation, rad."""
    F_T_passive: np.ndarray
    """Complex transmitted force without input (N)."""
    F_T: np.ndarray
    """Complex transmitted force with the optimal input (N)."""
    limited: np.ndarray
    """True where the stroke limit is active."""
    stroke_limit_m: float | None
    """Stroke limit used (m), ``None`` for unconstrained."""
    excitation: str
    """``"force"`` or ``"base"``."""
    amplitude: float
    """Excitation amplitude: ``F0`` in N (force) or ``X_b0`` in m (base)."""

    @property
    def X_A_complex(self):
        """Complex actuator displacement ``X_A e^{j phi_A}`` (m)."""
        return self.X_A * np.exp(1j * self.phi_A)

    @property
    def reduction_db(self):
        """``20 log10(|F_T passive| / |F_T|)`` in dB (``inf`` where cancelled exactly)."""
        with np.errstate(divide="ignore"):
            return 20 * np.log10(np.abs(self.F_T_passive) / np.abs(self.F_T))

    @renamed_keywords(axes="ax")
    def plot(self, ax=None, title=None, xscale="linear"):
        """``|F_T|`` with and without input, and ``X_A``, ``phi_A`` (see ``plotting.plot_sinusoidal_optimum``)."""
        from .plotting.active import plot_sinusoidal_optimum

        return plot_sinusoidal_optimum(self, ax=ax, title=title, xscale=xscale)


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

    def optimal_sinusoidal_input(self, f_hz, amplitude=1.0, excitation="force", stroke_limit_m=None):
        """Actuator input ``x_A = X_A e^{j(omega t + phi_A)}`` minimising ``|F_T|``.

        Parameters
        ----------
        f_hz : float or array_like
            Excitation frequencies in Hz (> 0).
        amplitude : float
            ``F0`` in N (force) or ``X_b0`` in m (base excitation), phase 0.
        excitation : {"force", "base"}
        stroke_limit_m : float, optional
            ``|X_A| <= stroke_limit_m`` (m, > 0); by default the mount
            actuator's limit, unconstrained if it has none.

        Returns
        -------
        SinusoidalOptimum

        Raises
        ------
        ParameterError
            For a non-positive frequency, amplitude or stroke limit, or a mount
            without actuator authority (``K_TA = 0``, e.g. ``A_A = 0``).
        """
        where = f"{type(self).__name__}.optimal_sinusoidal_input"
        check_choice("excitation", excitation, _EXCITATIONS, where=where)
        f = np.atleast_1d(check("f_hz", f_hz, positive=True, where=where)).astype(float)
        amplitude = check("amplitude", amplitude, shape=(), positive=True, where=where)
        limit = check("stroke_limit_m", stroke_limit_m, shape=(), positive=True, allow_none=True, where=where)
        if limit is None:
            limit = self.mount.stroke_limit_m
        H = self._frf_arrays(f, excitation)
        T = H["x_A"][1]  # actuator transfer x_A / u
        a = H["F_T"][0] * amplitude
        b = H["F_T"][1] / T  # per metre of x_A
        if np.any(b == 0):
            raise ParameterError(f"{where}: the mount has no actuator authority (K_TA = 0) at "
                                 f"{f[b == 0][0]:g} Hz; an active input cannot change F_T")
        z = -a / b
        limited = np.zeros(f.shape, dtype=bool)
        if limit is not None:
            limited = np.abs(z) > limit
            z = np.where(limited, limit * z / np.abs(z), z)
        F_T = a + b * z
        U = z / T
        return SinusoidalOptimum(
            f_hz=f, X_A=np.abs(z), phi_A=np.angle(z), U=np.abs(U), phi_U=np.angle(U),
            F_T_passive=a, F_T=F_T, limited=limited, stroke_limit_m=limit,
            excitation=excitation, amplitude=amplitude,
        )

    @renamed_keywords(axes="ax")
    def plot_transmitted_force(self, f_hz, amplitude=1.0, excitation="force", stroke_limit_m=None, ax=None):
        """Plot ``|F_T|`` with and without the optimal input (see :meth:`optimal_sinusoidal_input`)."""
        return self.optimal_sinusoidal_input(f_hz, amplitude, excitation, stroke_limit_m).plot(ax=ax)
