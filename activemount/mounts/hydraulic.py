"""Linear hydraulic engine mount: the lumped fluid model of [Review] Fig. 1(b).

The model is that of Singh et al. (1992), as drawn in Fig. 1(b) of the
hydraulic-mount review ("Motion and Vibration Control Using Passive and Active
Hydraulic Mounts", ``[Review]`` in docs/references.md); see
docs/theory.md#linear-mount.

Equations (top displacement ``x`` positive into the upper chamber, rigid base)::

    C_1 dp_1/dt = A_r dx/dt - q_i - q_d
    C_2 dp_2/dt = q_i + q_d
    I_i dq_i/dt + R_i q_i = p_1 - p_2
    I_d dq_d/dt + R_d q_d = p_1 - p_2        (free decoupler; q_d = 0 when fixed)
    F_T = k_r x + b_r dx/dt + A_r p_1

and the cross-point dynamic stiffness, ``Z = I_i s + R_i`` (fixed decoupler) or
``Z = Z_i Z_d / (Z_i + Z_d)`` (free decoupler)::

    K(s) = k_r + b_r s + A_r^2 (1 + C_2 s Z) / (C_1 + C_2 + C_1 C_2 s Z)

The state-space block eliminates ``p_2 = (A_r x - C_1 p_1) / C_2`` (volume
conservation) so that no uncontrollable integrator is left, and carries its
states in physical reference units (pressure of a 1 mm blocked deflection,
flow of a 1 mm deflection at the track resonance), because raw pressures (1e5
Pa) and flows (1e-5 m^3/s) would give an ill-conditioned ``A``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from ..errors import ParameterError
from ..validation import check, checked_replace
from ._preset_lookup import deprecated_table, find_preset
from .elements import ELEMENT_INPUTS, ELEMENT_OUTPUT, Element, _ret, as_f_hz

__all__ = [
    "HydraulicMount",
    "hydraulic_dynamic_stiffness",
    "MOUNT_D",
    "MOUNT_D_FREE",
    "MOUNT_D_DECOUPLER_AREA",
    "MOUNT_D_FREE_PUBLISHED",
    "FREE_DECOUPLER_AREA",
    "FREE_DECOUPLER_DAMPING",
    "NOTCH_SEARCH_HZ",
    "get_preset",
]

#: Reference deflection (m) that sets the state units of hydraulic blocks.
X_REF = 1e-3
#: Band (Hz) searched for local minima of ``|K|`` (:meth:`HydraulicMount.stiffness_minima`).
NOTCH_SEARCH_HZ = (0.1, 2000.0)


def hydraulic_dynamic_stiffness(s, k_r, b_r, A_r, C_1, C_2, I_i, R_i, I_d=None, R_d=None):
    """Closed-form dynamic stiffness of the lumped fluid model (docs/theory.md#linear-mount).

    Parameters
    ----------
    s : complex array_like
        Laplace variable (``1j * omega`` for the frequency response).
    k_r, b_r, A_r, C_1, C_2, I_i, R_i, I_d, R_d : float
        Mount parameters in SI units (see :class:`HydraulicMount`).

    Returns
    -------
    complex ndarray
        ``K(s)`` in N/m.
    """
    s = np.asarray(s, dtype=complex)
    Z = I_i * s + R_i
    if I_d is not None:
        Zd = I_d * s + R_d
        Z = Z * Zd / (Z + Zd)
    return k_r + b_r * s + A_r**2 * (1 + C_2 * s * Z) / (C_1 + C_2 + C_1 * C_2 * s * Z)


@dataclass(frozen=True)
class HydraulicMount(Element):
    """Linear hydraulic mount with inertia track and fixed or free decoupler.

    The decoupler is free when both ``I_d`` and ``R_d`` are given, fixed
    (closed, ``q_d = 0``) when both are ``None``.

    Examples
    --------
    >>> from activemount.mounts import MOUNT_D
    >>> round(MOUNT_D.track_resonance_hz, 2)
    19.09
    >>> round(MOUNT_D.static_stiffness / 1e3, 1)   # kN/m
    324.5
    """

    k_r: float
    """Rubber (main spring) stiffness in N/m (> 0)."""
    b_r: float
    """Rubber viscous damping in N s/m (>= 0)."""
    A_r: float
    """Effective piston area in m^2 (> 0)."""
    C_1: float
    """Upper-chamber compliance in m^5/N (> 0)."""
    C_2: float
    """Lower-chamber compliance in m^5/N (> 0)."""
    I_i: float
    """Inertia-track inertance in kg/m^4 (> 0)."""
    R_i: float
    """Inertia-track resistance in N s/m^5 = kg/(s m^4) (>= 0)."""
    I_d: float | None = None
    """Decoupler inertance in kg/m^4 (> 0), ``None`` for a fixed decoupler."""
    R_d: float | None = None
    """Decoupler resistance in N s/m^5 (>= 0), ``None`` for a fixed decoupler."""

    model = "hydraulic"

    def __post_init__(self):
        where = type(self).__name__
        rules = dict(k_r="positive", b_r="nonnegative", A_r="positive", C_1="positive",
                     C_2="positive", I_i="positive", R_i="nonnegative")
        for name, rule in rules.items():
            val = check(name, getattr(self, name), shape=(), where=where, **{rule: True})
            object.__setattr__(self, name, val)
        if (self.I_d is None) != (self.R_d is None):
            raise ParameterError(
                f"{where}: parameters 'I_d' = {self.I_d!r} and 'R_d' = {self.R_d!r} violate the rule: "
                "give both (free decoupler) or neither (fixed decoupler)"
            )
        if self.I_d is not None:
            object.__setattr__(self, "I_d", check("I_d", self.I_d, shape=(), positive=True, where=where))
            object.__setattr__(self, "R_d", check("R_d", self.R_d, shape=(), nonnegative=True, where=where))

    # ------------------------------------------------------------------ basics
    @property
    def free_decoupler(self):
        """True when the decoupler is free (``I_d``, ``R_d`` given)."""
        return self.I_d is not None

    def replace(self, **changes):
        """Copy with some parameters changed (validated again)."""
        return checked_replace(self, changes)

    def with_fixed_decoupler(self):
        """The same mount with the decoupler held closed."""
        return self.replace(I_d=None, R_d=None)

    def parameters(self):
        """Parameters as a dict (SI units), decoupler entries omitted when fixed."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if not self.free_decoupler:
            d.pop("I_d"), d.pop("R_d")
        return d

    def dynamic_stiffness(self, f_hz):
        f = as_f_hz(f_hz)
        K = hydraulic_dynamic_stiffness(2j * np.pi * f, **self.parameters())
        return _ret(f_hz, K)

    # --------------------------------------------------- analogous mechanical
    def mechanical_parameters(self):
        """Analogous mechanical parameters, the combinations ``K(f)`` identifies.

        Returns a dict with ``k_r`` (N/m), ``b_r`` (N s/m), ``k_1 = A_r^2/C_1``
        and ``k_2 = A_r^2/C_2`` (N/m), ``m_i = A_r^2 I_i`` (kg), ``b_i = A_r^2 R_i``
        (N s/m) and, for a free decoupler, ``m_d = A_r^2 I_d``, ``b_d = A_r^2 R_d``.
        With these, ``K = k_r + b_r s + k_1 (k_2 + s z) / (k_1 + k_2 + s z)``,
        ``z = m_i s + b_i`` (in parallel with ``m_d s + b_d``).
        """
        A2 = self.A_r**2
        d = dict(k_r=self.k_r, b_r=self.b_r, k_1=A2 / self.C_1, k_2=A2 / self.C_2,
                 m_i=A2 * self.I_i, b_i=A2 * self.R_i)
        if self.free_decoupler:
            d.update(m_d=A2 * self.I_d, b_d=A2 * self.R_d)
        return d

    @classmethod
    def from_mechanical(cls, k_r, b_r, k_1, k_2, m_i, b_i, m_d=None, b_d=None, A_r=1.0):
        """Build from analogous mechanical parameters (see :meth:`mechanical_parameters`).

        ``A_r`` (m^2) only sets the split between fluid and area; ``K(f)`` does
        not depend on it.
        """
        where = f"{cls.__name__}.from_mechanical"
        # checked here, under the caller's names, before the divisions below
        A_r = check("A_r", A_r, shape=(), positive=True, where=where)
        k_1 = check("k_1", k_1, shape=(), positive=True, where=where)
        k_2 = check("k_2", k_2, shape=(), positive=True, where=where)
        m_i = check("m_i", m_i, shape=(), positive=True, where=where)
        b_i = check("b_i", b_i, shape=(), nonnegative=True, where=where)
        A2 = A_r**2
        kw = {}
        if m_d is not None or b_d is not None:
            kw = dict(I_d=None if m_d is None else m_d / A2, R_d=None if b_d is None else b_d / A2)
        return cls(k_r=k_r, b_r=b_r, A_r=A_r, C_1=A2 / k_1, C_2=A2 / k_2, I_i=m_i / A2, R_i=b_i / A2, **kw)

    # ----------------------------------------------------------- state space
    def state_units(self):
        """Reference units of the block's states: ``(p_ref [Pa], q_ref [m^3/s])``."""
        p_ref = self.A_r * X_REF / self.C_1
        q_ref = self.A_r * X_REF * 2 * np.pi * self.track_resonance_hz
        return p_ref, q_ref

    def _unscaled(self):
        """Unscaled matrices: states (p_1, q_i[, q_d]), inputs (x, x_dot)."""
        k_r, b_r, A, C1, C2, Ii, Ri = (self.k_r, self.b_r, self.A_r, self.C_1, self.C_2, self.I_i, self.R_i)
        g = 1 + C1 / C2
        if self.free_decoupler:
            Id, Rd = self.I_d, self.R_d
            Am = np.array([[0.0, -1 / C1, -1 / C1], [g / Ii, -Ri / Ii, 0.0], [g / Id, 0.0, -Rd / Id]])
            Bm = np.array([[0.0, A / C1], [-A / (C2 * Ii), 0.0], [-A / (C2 * Id), 0.0]])
            states = ["p_1", "q_i", "q_d"]
        else:
            Am = np.array([[0.0, -1 / C1], [g / Ii, -Ri / Ii]])
            Bm = np.array([[0.0, A / C1], [-A / (C2 * Ii), 0.0]])
            states = ["p_1", "q_i"]
        Cm = np.zeros((1, len(states)))
        Cm[0, 0] = A
        Dm = np.array([[k_r, b_r]])
        return Am, Bm, Cm, Dm, states

    def statespace(self, name=None, internal=False):
        """Minimal state-space block of the mount.

        Parameters
        ----------
        name : str, optional
            System name.
        internal : bool
            Also output the internal signals ``p_1``, ``p_2`` (Pa), ``q_i``
            (and ``q_d``) (m^3/s).

        Returns
        -------
        control.StateSpace
            Inputs ``x`` (m), ``x_dot`` (m/s); output ``F_T`` (N) first.
            States are ``p_1`` in units of ``p_ref`` and flows in units of
            ``q_ref`` (:meth:`state_units`).
        """
        import control

        Am, Bm, Cm, Dm, states = self._unscaled()
        p_ref, q_ref = self.state_units()
        S = np.diag([p_ref] + [q_ref] * (len(states) - 1))
        Sinv = np.diag(1 / np.diag(S))
        A, B, C, D = Sinv @ Am @ S, Sinv @ Bm, Cm @ S, Dm
        outputs = [ELEMENT_OUTPUT]
        if internal:
            n = len(states)
            # p_2 = (A_r x - C_1 p_1) / C_2; flows are states.
            rows = [np.eye(n)[0] * p_ref, -self.C_1 / self.C_2 * np.eye(n)[0] * p_ref]
            drows = [[0.0, 0.0], [self.A_r / self.C_2, 0.0]]
            for i in range(1, n):
                rows.append(np.eye(n)[i] * q_ref)
                drows.append([0.0, 0.0])
            C = np.vstack([C] + [np.atleast_2d(r) for r in rows])
            D = np.vstack([D, np.array(drows)])
            outputs += ["p_1", "p_2"] + states[1:]
        return control.ss(A, B, C, D, inputs=list(ELEMENT_INPUTS), outputs=outputs,
                          states=[f"{s}_scaled" for s in states], name=name)

    # ------------------------------------------------------ derived values
    @property
    def static_stiffness(self):
        """Static stiffness ``k_r + A_r^2 / (C_1 + C_2)`` in N/m."""
        return self.k_r + self.A_r**2 / (self.C_1 + self.C_2)

    def _zero_frequency_damping(self):
        # dK/ds at s = 0 of the closed form: b_r + A_r^2 C_2^2 Z(0) / (C_1 + C_2)^2 with Z(0) the flow
        # resistance (track, in parallel with the decoupler's); in closed form, so the static rates of a
        # hydraulic mount need no state space (and no python-control import).
        Z0 = self.R_i
        if self.free_decoupler:
            Z0 = self.R_i * self.R_d / (self.R_i + self.R_d) if self.R_i + self.R_d > 0 else 0.0
        return float(self.b_r + self.A_r**2 * self.C_2**2 * Z0 / (self.C_1 + self.C_2) ** 2)

    @property
    def high_frequency_stiffness(self):
        """Storage stiffness with the fluid paths blocked, ``k_r + A_r^2 / C_1`` (N/m).

        The rubber's ``b_r omega`` still adds to the loss part at high frequency.
        """
        return self.k_r + self.A_r**2 / self.C_1

    def _inertance(self):
        """Inertance of the fluid path(s): the track, or track and decoupler in parallel."""
        if self.free_decoupler:
            return self.I_i * self.I_d / (self.I_i + self.I_d)
        return self.I_i

    @property
    def track_resonance_hz(self):
        """Inertia-track resonance, decoupler closed: ``sqrt((C_1+C_2)/(C_1 C_2 I_i)) / 2 pi`` (Hz)."""
        return float(np.sqrt((self.C_1 + self.C_2) / (self.C_1 * self.C_2 * self.I_i)) / (2 * np.pi))

    @property
    def decoupler_resonance_hz(self):
        """Fluid resonance with the decoupler free (track and decoupler inertances in parallel), Hz.

        ``None`` for a fixed decoupler.
        """
        if not self.free_decoupler:
            return None
        return float(np.sqrt((self.C_1 + self.C_2) / (self.C_1 * self.C_2 * self._inertance())) / (2 * np.pi))

    def stiffness_minima(self, f_min_hz=NOTCH_SEARCH_HZ[0], f_max_hz=NOTCH_SEARCH_HZ[1]):
        """Local minima of ``|K|`` in a band: what the magnitude curve actually shows.

        Found on a dense logarithmic grid (400 points a decade) and refined by
        :func:`scipy.optimize.minimize_scalar`; the ends of the band are not minima.

        Returns
        -------
        list of (float, float)
            ``(f_hz, |K| in N/m)`` of each local minimum, by frequency.
        """
        f = np.geomspace(f_min_hz, f_max_hz, int(400 * np.log10(f_max_hz / f_min_hz)) + 1)
        mag = np.abs(self.dynamic_stiffness(f))
        out = []
        for i in np.flatnonzero((mag[1:-1] < mag[:-2]) & (mag[1:-1] <= mag[2:])) + 1:
            res = scipy.optimize.minimize_scalar(lambda lf: float(np.abs(self.dynamic_stiffness(np.exp(lf)))),
                                                 bounds=(np.log(f[i - 1]), np.log(f[i + 1])), method="bounded",
                                                 options=dict(xatol=1e-10))
            out.append((float(np.exp(res.x)), float(res.fun)))
        return out

    @property
    def notch_frequency_hz(self):
        """Frequency (Hz) of the stiffness notch that ``|K|`` shows, or ``None`` when it shows none.

        A notch is a local minimum of ``|K|`` (:meth:`stiffness_minima`) below the
        static stiffness: the mount is dynamically softer than statically there.
        The deepest one is returned.  (The zero of the undamped model,
        :attr:`undamped_notch_frequency_hz`, exists for every parameter set, but a
        damped mount need not show it.)
        """
        notches = [(m, f) for f, m in self.stiffness_minima() if m < self.static_stiffness]
        return min(notches)[1] if notches else None

    @property
    def undamped_notch_frequency_hz(self):
        """Zero of ``K`` with ``b_r = R_i = R_d = 0`` (Hz).

        ``omega_n^2 = (k_r (C_1 + C_2) + A_r^2) / (I C_2 (k_r C_1 + A_r^2))``, with
        ``I`` the fluid-path inertance; it lies below the fluid resonance.  The
        damped mount shows a notch near it only when the damping is light
        (:attr:`notch_frequency_hz`).
        """
        k, A2, C1, C2, Ie = self.k_r, self.A_r**2, self.C_1, self.C_2, self._inertance()
        return float(np.sqrt((k * (C1 + C2) + A2) / (Ie * C2 * (k * C1 + A2))) / (2 * np.pi))

    def decoupler_band_hz(self, f_min_hz=1.0, f_max_hz=NOTCH_SEARCH_HZ[1]):
        """Band above the track resonance where the free decoupler makes ``|K|`` lower than the fixed mount's.

        Returns
        -------
        (float, float) or None
            The band (Hz) from the track resonance up to the first frequency where
            ``|K|`` of the free mount reaches that of :meth:`with_fixed_decoupler`;
            ``None`` for a fixed decoupler or when the free one is not softer there.
        """
        if not self.free_decoupler:
            return None
        f = np.geomspace(max(self.track_resonance_hz * 1.5, f_min_hz), f_max_hz, 4001)
        softer = np.abs(self.dynamic_stiffness(f)) < np.abs(self.with_fixed_decoupler().dynamic_stiffness(f))
        if not softer[0]:
            return None
        end = np.flatnonzero(~softer)
        return float(f[0]), float(f[end[0] - 1] if end.size else f[-1])

    def peak_loss_angle(self, f_min_hz=0.01, f_max_hz=500.0):
        """Largest loss angle in ``[f_min_hz, f_max_hz]`` and where it occurs.

        A peak at ``f_max_hz`` means the loss angle still rises there (at high
        frequency the rubber's ``b_r omega`` drives it towards 90 degrees), i.e.
        no fluid peak inside the band, as for the overdamped free decoupler of
        :data:`MOUNT_D_FREE_PUBLISHED`.

        Returns
        -------
        phi_deg : float
            Peak loss angle in degrees.
        f_hz : float
            Frequency of the peak in Hz.
        """
        f = np.geomspace(f_min_hz, f_max_hz, 4001)
        phi = self.loss_angle_deg(f)
        i = int(np.argmax(phi))
        lo, hi = f[max(i - 1, 0)], f[min(i + 1, f.size - 1)]
        if hi > lo:
            res = scipy.optimize.minimize_scalar(
                lambda ff: -float(self.loss_angle_deg(ff)), bounds=(lo, hi), method="bounded",
                options=dict(xatol=1e-9 * hi),
            )
            if -res.fun >= phi[i]:
                return float(-res.fun), float(res.x)
        return float(phi[i]), float(f[i])

    def characteristics(self):
        """Derived quantities users look for, as a dict of numbers or ``None`` (SI units, Hz, degrees).

        Only features the magnitude curve shows: ``notch_frequency_hz`` is ``None``
        when ``|K|`` has no notch (:attr:`notch_frequency_hz`); the decoupler band
        (:meth:`decoupler_band_hz`) is ``None`` for a fixed decoupler or one that
        does not soften the mount.  All local minima: :meth:`stiffness_minima`.
        """
        phi, f_phi = self.peak_loss_angle()
        notch = self.notch_frequency_hz
        band = self.decoupler_band_hz()
        return dict(
            static_stiffness_n_per_m=self.static_stiffness,
            high_frequency_stiffness_n_per_m=self.high_frequency_stiffness,
            track_resonance_hz=self.track_resonance_hz,
            decoupler_resonance_hz=self.decoupler_resonance_hz,
            notch_frequency_hz=notch,
            notch_stiffness_n_per_m=None if notch is None else float(np.abs(self.dynamic_stiffness(notch))),
            decoupler_band_low_hz=None if band is None else band[0],
            decoupler_band_high_hz=None if band is None else band[1],
            peak_loss_angle_deg=phi,
            peak_loss_angle_frequency_hz=f_phi,
        )


MOUNT_D = HydraulicMount(
    k_r=320e3, b_r=0.5e3, A_r=3.31e-3, C_1=2.5e-11, C_2=2.4e-9, I_i=2.81e6, R_i=3.45e7,
)
"""Mount D ([Review] section 3; take-apart hydraulic mount), decoupler fixed.

Published values ([Review] section 3, docs/theory.md#mount-d), not tuned:
``k_r = 320e3 N/m``, ``b_r = 0.5e3 N s/m``, ``A_r = 3.31e-3 m^2``, ``R_i = 3.45e7 kg/(s m^4)``, ``I_i = 2.81e6 kg/m^4``
(track length 0.236 m), ``C_1 = C_10 = 2.5e-11 m^5/N``,
``C_2 = C_20 = 2.4e-9 m^5/N``.

What the linear model gives with them: static stiffness 324.5 kN/m,
track-blocked stiffness 758.2 kN/m, track resonance 19.09 Hz with a track
damping ratio ``R_i / (2 I_i omega_p)`` of only 0.051.  The resonance is therefore
sharp: ``|K|`` dips to 123 N/mm at 12.1 Hz (undamped-model notch 12.49 Hz) and
peaks above 4000 N/mm near 19 Hz, and the loss angle peaks at 143.3 degrees at
16.06 Hz, because ``Re K`` is negative from 12.6 to 18.9 Hz.  Measured mounts
show a broader peak below 90 degrees because the effective ``R_i`` grows with
amplitude; that is the quasi-linear model's job, not a reason to change these values.
"""

#: Decoupler area assumed for :data:`MOUNT_D_FREE_PUBLISHED` and the nonlinear model (m^2).
#: ASSUMPTION: the review gives ``m_d = 6e-3 kg`` and ``b_d = 100 N s/m`` but no area;
#: 5e-4 m^2 (25 mm equivalent diameter) places the free-decoupler fluid resonance near
#: 207 Hz, inside the 50-300 Hz decoupler regime.
MOUNT_D_DECOUPLER_AREA = 5.0e-4

MOUNT_D_FREE_PUBLISHED = MOUNT_D.replace(
    I_d=6e-3 / MOUNT_D_DECOUPLER_AREA**2,  # m_d / A_d^2
    R_d=100.0 / MOUNT_D_DECOUPLER_AREA**2,  # b_d / A_d^2
)
"""Mount D with the review's decoupler plate values, ``m_d = 6e-3 kg``, ``b_d = 100 N s/m``
(area :data:`MOUNT_D_DECOUPLER_AREA`): the linearization of the nonlinear model's decoupler.

These values give NO decoupler effect.  For a plate path ``I_d = m_d / A_d^2``,
``R_d = b_d / A_d^2`` the product of damping ratio and resonance frequency,
``zeta_d f_d = R_d / (4 pi I_d) = b_d / (4 pi m_d)`` = 1326 Hz, does not depend on the
area: any decoupler resonance below 1.3 kHz is overdamped (``zeta_d`` = 6.4 at
the 207 Hz this area gives).  ``K(f)`` therefore shows no decoupler dip: above
100 Hz this mount is 2-3 % *stiffer* than the fixed one (the heavily damped
path adds loss), and ``|K|`` has no notch besides the track's; use
:data:`MOUNT_D_FREE` for a decoupler that decouples.
"""

#: Decoupler area of :data:`MOUNT_D_FREE` (m^2).  REPRESENTATIVE: 1e-3 m^2, a 36 mm
#: equivalent diameter (free-decoupler plates of passenger-car hydraulic mounts are a few
#: centimetres across), which puts the decoupler resonance at 414 Hz, above the 50-300 Hz
#: band it is to soften.
FREE_DECOUPLER_AREA = 1.0e-3
#: Decoupler plate damping of :data:`MOUNT_D_FREE` (N s/m).  REPRESENTATIVE: 3 N s/m, a
#: damping ratio of 0.10 at the decoupler resonance (a lightly damped plate moving in fluid).
#: The review's 100 N s/m overdamps the plate whatever its area (:data:`MOUNT_D_FREE_PUBLISHED`).
FREE_DECOUPLER_DAMPING = 3.0

MOUNT_D_FREE = MOUNT_D.replace(
    I_d=6e-3 / FREE_DECOUPLER_AREA**2,  # m_d / A_d^2, m_d the review's 6e-3 kg
    R_d=FREE_DECOUPLER_DAMPING / FREE_DECOUPLER_AREA**2,  # b_d / A_d^2
)
"""Mount D with a free decoupler that decouples: REPRESENTATIVE decoupler values.

The plate mass is the review's ``m_d = 6e-3 kg``; the area
(:data:`FREE_DECOUPLER_AREA`, 1e-3 m^2) and plate damping
(:data:`FREE_DECOUPLER_DAMPING`, 3 N s/m) are representative, chosen so that the
small-amplitude decoupler does what it is for: with the review's ``b_d = 100 N s/m``
the plate is overdamped for any area (:data:`MOUNT_D_FREE_PUBLISHED`).

What the linear model gives: decoupler resonance 414 Hz (damping ratio 0.10);
above the track resonance the open decoupler bypasses the upper chamber, so
``|K|`` is 0.52-0.73 of the fixed mount's from 100 to 200 Hz and lower than it
from 25 Hz to 303 Hz (:meth:`~HydraulicMount.decoupler_band_hz`), peaks near the
decoupler resonance and returns to the blocked-track value above.  ``|K|``
has no notch (no local minimum below the static stiffness; the rubber's
``b_r omega`` fills the anti-resonance), so :attr:`~HydraulicMount.notch_frequency_hz`
is ``None``.
"""

# The hydraulic presets, collected with the others in activemount.mounts.presets.PRESETS.
_PRESETS = {"mount_D": MOUNT_D, "mount_D_free": MOUNT_D_FREE, "mount_D_free_published": MOUNT_D_FREE_PUBLISHED}


def get_preset(name, where=None):
    """A hydraulic preset by name: the preset of :data:`activemount.mounts.presets.PRESETS` of kind ``"hydraulic"``.

    The same as ``presets.get_preset(name, kind="hydraulic", where=where)``, except
    that the name of a preset of another kind is reported unknown rather than of
    another kind (this module knows the hydraulic presets only).

    Parameters
    ----------
    name : str
        Preset name, e.g. ``"mount_D"`` or ``"mount_D_free"``.
    where : str, optional
        File and key (or option) for the error message.

    Returns
    -------
    HydraulicMount
        The preset (immutable; change it with its ``replace()``).

    Raises
    ------
    ParameterError
        Unknown name or a preset of another kind; the message lists the hydraulic presets.
    """
    return find_preset(_PRESETS, name, kind="hydraulic", where=where)


def __getattr__(name):
    # PRESETS (deprecated): the hydraulic presets of the one preset table (presets.PRESETS).
    if name == "PRESETS":
        return deprecated_table(__name__, "PRESETS", _PRESETS)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
