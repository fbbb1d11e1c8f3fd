"""The engineering assessment of a mounting system: mounts, static deflection, requirements, notes.

What a person designing a mounting system reads before the dynamics:

* :func:`mount_table`: every mount's position, orientation and, per local
  axis, the element model (and preset), static rates and the dynamic
  stiffness at chosen frequencies;
* :func:`static_deflection`: each mount's deflection and load under the
  powertrain's weight alone and with a static reaction torque of either sign;
* :func:`check_requirements`: frequency bands, decoupling, torque-roll-axis
  alignment and deflection requirements
  (:class:`~activemount.sweep.optimize.Constraint`) against the real modes
  with static rates *and* the complex modes, pass or fail for each;
* :func:`frequency_shift_notes` and :func:`negative_energy_notes`: why a
  mode's frequency moves between static rates and complex modes, and why a
  kinetic-energy entry can be negative, each with the numbers of this system.

Named modes and quantities mean what they mean in the optimiser and the
sweeps (:mod:`activemount.sweep.quantities`): a DOF name is the mode with the
largest kinetic energy in that DOF, ``roll`` the mode with the largest share
about the torque roll axis, ``static_deflection`` the largest mount
deflection magnitude (vector over p, q, r) under the weight and the static
torque.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import NoRealModesError
from .results import Result, json_safe
from .system.assembly import STANDARD_GRAVITY
from .system.geometry import AXIS_NAMES
from .validation import check

__all__ = ["MountTable", "mount_table", "StaticDeflection", "static_deflection", "RequirementCheck",
           "RequirementChecks", "check_requirements", "quantity_values", "Note", "frequency_shift_notes",
           "negative_energy_notes"]


# ----------------------------------------------------------------------------- mounts
def _preset_name(element):
    from .mounts.presets import PRESETS

    return next((n for n, e in PRESETS.items() if type(e) is type(element) and e == element), None)


@dataclass
class MountTable(Result):
    """The mounts of a system: position, orientation and, per axis, model and rates.

    Attributes
    ----------
    rows : list of dict
        One per mount and local axis: ``mount``, ``axis``, ``position_m``,
        ``orientation_deg``, ``model`` (file model name), ``preset`` (name or
        ``None``), ``active``, ``k_static_n_per_m``, ``c_static_n_s_per_m``,
        ``dynamic`` (per frequency of :attr:`f_hz`: ``stiffness_n_per_m`` =
        ``|K|`` and ``loss_angle_deg``), and for a hydraulic element its
        ``track_resonance_hz``.
    f_hz : list of float
        Frequencies of the dynamic columns, Hz.
    """

    rows: list
    f_hz: list

    def to_dict(self):
        """``f_hz`` and the rows, as JSON data."""
        return json_safe(dict(f_hz=self.f_hz, rows=self.rows))

    def summary(self):
        """One line per mount axis."""
        lines = []
        for r in self.rows:
            dyn = ", ".join(f"|K| {d['stiffness_n_per_m'] / 1e3:.4g} kN/m at {f:g} Hz"
                            for f, d in zip(self.f_hz, r["dynamic"]))
            lines.append(f"{r['mount']}_{r['axis']}: {r['model']}{' ' + r['preset'] if r['preset'] else ''}, "
                         f"k {r['k_static_n_per_m'] / 1e3:.4g} kN/m, c {r['c_static_n_s_per_m']:.4g} N s/m static; "
                         f"{dyn}")
        return "\n".join(lines)


def mount_table(system, f_hz=(5.0, 50.0)):
    """The mounts of ``system`` with their elements' static and dynamic rates.

    Parameters
    ----------
    system : MountingSystem
    f_hz : sequence of float
        Frequencies (Hz) of the dynamic stiffness columns, e.g. the band edges.

    Returns
    -------
    MountTable
    """
    f = [float(v) for v in np.atleast_1d(check("f_hz", f_hz, nonnegative=True, where="mount_table"))]
    k0, c0 = system.element_rates(None)
    rows = []
    for i, m in enumerate(system.mounts):
        for a, (ax, e) in enumerate(zip(AXIS_NAMES, m.elements)):
            K = np.atleast_1d(e.dynamic_stiffness(np.array(f)))
            row = dict(mount=m.name, axis=ax, position_m=m.position, orientation_deg=m.orientation_deg,
                       model=getattr(e, "model", type(e).__name__), preset=_preset_name(e),
                       active=bool(getattr(e, "is_active", False)), k_static_n_per_m=k0[3 * i + a],
                       c_static_n_s_per_m=c0[3 * i + a],
                       dynamic=[dict(stiffness_n_per_m=abs(Kf), loss_angle_deg=np.degrees(np.angle(Kf))) for Kf in K])
            if hasattr(e, "track_resonance_hz"):
                row["track_resonance_hz"] = e.track_resonance_hz
            rows.append(json_safe(row))
    return MountTable(rows=rows, f_hz=f)


# ----------------------------------------------------------------------------- static deflection
@dataclass
class StaticDeflection(Result):
    """Static deflection and load of every mount under the weight and a static torque.

    Attributes
    ----------
    torque_nm : float
        Static reaction torque about the crank axis (N m) of the torque cases.
    gravity : ndarray (3,)
        Gravitational acceleration, m/s^2, reference frame.
    cases : list of dict
        ``name`` ("weight", "weight + torque", "weight - torque"),
        ``torque_nm``, ``cg_displacement`` (``x, y, z`` in m, ``rx, ry, rz``
        in rad), per mount ``deflection_m`` (p, q, r: the motion of the
        powertrain-side end along each local axis, so negative along an
        upward axis under the weight), ``deflection_norm_m`` and ``force_n``
        (p, q, r: static rate times deflection, the element force along each
        axis with the deflection's sign), ``mount_forces_sum_n`` (the sum of
        the mounts' forces in the reference frame, which balances the weight)
        and ``largest_deflection_m``.
    mounts : list of str
    """

    torque_nm: float
    gravity: np.ndarray
    cases: list
    mounts: list

    @property
    def largest_deflection_mm(self):
        """The ``static_deflection`` quantity: largest mount deflection under weight + torque, mm."""
        return 1e3 * self.cases[1]["largest_deflection_m"]

    def to_dict(self):
        """Load cases with CG displacement and per-mount deflections and loads, as JSON data."""
        return json_safe(dict(torque_nm=self.torque_nm, gravity=self.gravity, mounts=self.mounts, cases=self.cases,
                              largest_deflection_mm=self.largest_deflection_mm))

    def summary(self):
        """Largest deflection of each load case."""
        return "; ".join(f"{c['name']}: largest mount deflection {1e3 * c['largest_deflection_m']:.3g} mm"
                         for c in self.cases)


def static_deflection(system, torque_nm=0.0, gravity=STANDARD_GRAVITY):
    """Static response of every mount to the weight, and to the weight with a torque of either sign.

    Uses :meth:`MountingSystem.static_deflection` (static element rates).

    Parameters
    ----------
    system : MountingSystem
    torque_nm : float
        Static reaction torque about the crank axis, N m (e.g. engine torque
        times the gear ratio, as the mounts see it).
    gravity : array_like (3,)
        m/s^2, reference frame.

    Returns
    -------
    StaticDeflection
    """
    T = float(check("torque_nm", torque_nm, shape=(), where="static_deflection"))
    g = check("gravity", gravity, shape=(3,), where="static_deflection")
    k0, _ = system.element_rates(None)
    cases = []
    for name, tq in (("weight", 0.0), ("weight + torque", T), ("weight - torque", -T)):
        Q, d = system.static_deflection(torque_nm=tq, gravity=g)
        norms = np.linalg.norm(d, axis=1)
        forces = k0.reshape(-1, 3) * d
        total = sum(m.rotation @ forces[i] for i, m in enumerate(system.mounts))
        cases.append(json_safe(dict(
            name=name, torque_nm=tq, cg_displacement=dict(zip(("x", "y", "z", "rx", "ry", "rz"), Q[:6])),
            per_mount=[dict(mount=m.name, deflection_m=d[i], deflection_norm_m=norms[i],
                            force_n=forces[i]) for i, m in enumerate(system.mounts)],
            mount_forces_sum_n=total, largest_deflection_m=float(norms.max()))))
    return StaticDeflection(torque_nm=T, gravity=np.asarray(g, float), cases=cases, mounts=system.mount_names)


# ----------------------------------------------------------------------------- requirements
def _mode_index(modes, mode):
    if mode == "roll":
        return modes.roll_mode
    return int(np.argmax(modes.ked[modes.dof_names.index(mode)]))


def _transmitted_force(system, f_hz, dynamic):
    """``sqrt(sum_e |F_e|^2)`` per unit torque at ``f_hz``: frequency-dependent rates, or static ones."""
    from .active.limits import force_outputs

    if dynamic:
        H = np.asarray(system.frf([f_hz], outputs=force_outputs(system), inputs=["T"], method="direct").frdata)
        return float(np.sqrt(np.sum(np.abs(H[:, 0, 0]) ** 2)))
    M, K, C = system.matrices()
    w = 2 * np.pi * f_hz
    Q = np.linalg.solve(K - w * w * M + 1j * w * C, system.torque_vector())
    k, c = system.element_rates(None)
    d = system.connectivity.T @ Q
    return float(np.sqrt(np.sum(np.abs((k + 1j * w * c) * d) ** 2)))


def quantity_values(system, quantity, real, complex_, static):
    """A quantity of ``system`` with static rates (real modes) and with the complex modes.

    Parameters
    ----------
    system : MountingSystem
    quantity : Quantity
    real, complex_ : ModeResult
        Real modes (static rates) and complex modes of ``system``.
    static : StaticDeflection

    Returns
    -------
    (float or None, float or None)
        The value from the real modes (static rates), and from the complex
        modes (frequency-dependent elements); ``None`` where the quantity has
        no such value (damping ratio of a real mode).  A static deflection is
        the same in both.
    """
    name = quantity.name
    out = []
    for modes in (real, complex_):
        if name == "static_deflection":
            out.append(static.largest_deflection_mm)
        elif name == "transmitted_force":
            out.append(_transmitted_force(system, quantity.frequency_hz, dynamic=modes is complex_))
        elif name == "tra_angle":
            out.append(float(modes.tra_alignment_deg))
        else:
            r = _mode_index(modes, quantity.mode)
            if name == "frequency":
                out.append(float(modes.natural_frequency_hz[r]))
            elif name == "damping_ratio":
                out.append(None if modes is real else float(modes.damping_ratio[r]))
            elif quantity.mode == "roll":
                out.append(float(modes.tra_ked[r]))
            else:
                out.append(float(modes.ked[modes.dof_names.index(quantity.mode), r]))
    return tuple(out)


@dataclass
class RequirementCheck:
    """One requirement checked on a system."""

    requirement: str
    """The requirement in words, e.g. ``5 <= frequency of mode z <= 7 Hz``."""
    key: str
    """The quantity's key (``frequency[z]``)."""
    unit: str
    """The quantity's unit (``Hz``, ``%``, ``deg``, ``mm``, ...)."""
    lower: float | None
    """Lower bound (the quantity's unit), ``None`` when there is none."""
    upper: float | None
    """Upper bound (the quantity's unit), ``None`` when there is none."""
    value_static: float | None
    """Value with static rates (real modes), the quantity's unit."""
    value_complex: float | None
    """Value from the complex modes (frequency-dependent elements, damping), the quantity's unit."""
    pass_static: bool | None
    """Whether :attr:`value_static` meets the requirement (``None`` without a value)."""
    pass_complex: bool | None
    """Whether :attr:`value_complex` meets the requirement (``None`` without a value)."""


@dataclass
class RequirementChecks(Result):
    """Requirements of a system, each checked on the real and on the complex modes."""

    checks: list
    """The :class:`RequirementCheck` of each requirement, in the order given."""
    source: str
    """Where the requirements came from (a file)."""
    torque_nm: float
    """Static torque of the static-deflection requirement, N m."""

    @property
    def passed(self):
        """True when every requirement holds for both kinds of modes (where it has a value)."""
        return all(v is not False for c in self.checks for v in (c.pass_static, c.pass_complex))

    def to_dict(self):
        """Source, static torque and each check, as JSON data."""
        return json_safe(dict(source=self.source, static_torque_nm=self.torque_nm, passed=self.passed,
                              checks=[c.__dict__ for c in self.checks]))

    def summary(self):
        """One line per requirement with both values and pass/fail."""
        def mark(ok):
            return "-" if ok is None else ("pass" if ok else "FAIL")

        def num(v):
            return "-" if v is None else f"{v:.4g}"

        return "\n".join(f"{c.requirement}: static rates {num(c.value_static)} ({mark(c.pass_static)}), complex "
                         f"modes {num(c.value_complex)} ({mark(c.pass_complex)})" for c in self.checks)


def check_requirements(system, constraints, real, complex_, static, source=""):
    """Check requirements on the real modes (static rates) and on the complex modes.

    Parameters
    ----------
    system : MountingSystem
    constraints : sequence of Constraint
    real, complex_ : ModeResult
    static : StaticDeflection
        Its weight + torque case is the load case of ``static_deflection``.
    source : str
        Where the requirements came from (for the report).

    Returns
    -------
    RequirementChecks
    """
    checks = []
    for c in constraints:
        vs, vc = quantity_values(system, c.quantity, real, complex_, static)
        checks.append(RequirementCheck(
            requirement=c.describe(), key=c.quantity.key, unit=c.quantity.unit, lower=c.lower, upper=c.upper,
            value_static=vs, value_complex=vc, pass_static=None if vs is None else bool(c.satisfied(vs)),
            pass_complex=None if vc is None else bool(c.satisfied(vc))))
    return RequirementChecks(checks=checks, source=str(source), torque_nm=static.torque_nm)


# ----------------------------------------------------------------------------- notes
@dataclass
class Note:
    """A short explanation of something a figure or table shows, with its numbers."""

    topic: str
    """What the note explains (``"frequency shift"``, ``"negative kinetic energy"``)."""
    text: str
    """The explanation, with the numbers."""
    values: dict = field(default_factory=dict)
    """The numbers of the note by name (SI units, frequencies in Hz, percentages)."""

    def to_dict(self):
        """``topic``, ``text`` and ``values`` as JSON data."""
        return json_safe(dict(topic=self.topic, text=self.text, values=self.values))


def frequency_shift_notes(system, real, complex_, threshold=0.10):
    """Why a mode's frequency differs between static rates (real modes) and the complex modes.

    For each structural mode whose complex frequency differs from its real
    (static-rate) frequency by more than ``threshold`` (relative), the real
    modes are computed again with every element's rates taken at the complex
    frequency: when they land on it, the shift is the elements' frequency
    dependence (a hydraulic mount stiffens above its track resonance), and
    the note names the element whose stiffness changes most.

    Parameters
    ----------
    system : MountingSystem
    real, complex_ : ModeResult
        Real modes (static rates) and complex modes of ``system``.
    threshold : float
        Relative frequency difference above which a mode gets a note.

    Returns
    -------
    list of Note
        A mode whose real modes at its complex frequency do not exist (an
        element's storage stiffness is negative there,
        :class:`~activemount.errors.NoRealModesError`) gets a note saying it
        was skipped and why (``values["skipped"]`` true).
    """
    notes = []
    fr, fc = real.natural_frequency_hz, complex_.natural_frequency_hz
    k0, _ = system.element_rates(None)
    for r in np.flatnonzero(np.abs(fc - fr) > threshold * np.maximum(fr, 1e-300)):
        f = float(fc[r])
        dof = complex_.dominant_dof[r]
        try:
            again = float(system.modes("real", f_hz=f).natural_frequency_hz[r])
        except NoRealModesError as exc:
            # an element's storage stiffness is negative at f: there are no real modes to compare with
            notes.append(Note(topic="frequency shift", text=(
                f"The frequency-shift note of mode {r + 1} ({dof}, {fr[r]:.1f} Hz with static rates, {f:.1f} Hz as a "
                f"complex mode) was skipped at {f:.1f} Hz: the real modes with every element's rates taken at that "
                f"frequency, which the note compares with, do not exist there ({exc}).  The complex modes above "
                "are unaffected and are the ones to design to."),
                values=dict(mode=r + 1, dominant_dof=dof, static_rates_hz=fr[r], complex_hz=f, skipped=True,
                            reason=str(exc))))
            continue
        k1, _ = system.element_rates(f)
        ratio = k1 / np.maximum(k0, 1e-300)
        e = int(np.argmax(np.abs(np.log(np.maximum(ratio, 1e-300)))))
        el = system.elements[e]
        name = system.element_names[e]
        track = getattr(el, "track_resonance_hz", None)
        why = (f"above its inertia-track resonance at {track:.1f} Hz the fluid column no longer flows, so the "
               "mount is stiffer than its static rate says" if track is not None and f > track else
               "its stiffness depends on frequency")
        text = (f"Mode {r + 1} ({dof}) is at {fr[r]:.1f} Hz with static rates but {f:.1f} Hz as a complex mode: "
                f"element {name} ({getattr(el, 'model', type(el).__name__)}) has {k0[e] / 1e3:.0f} kN/m static and "
                f"{k1[e] / 1e3:.0f} kN/m at {f:.1f} Hz ({why}).  Real modes with every element's rates taken at "
                f"{f:.1f} Hz put the mode at {again:.1f} Hz, so the shift is the elements' frequency dependence, "
                "not damping; the complex modes (which include it) are the ones to design to.")
        notes.append(Note(topic="frequency shift", text=text, values=dict(
            mode=r + 1, dominant_dof=dof, static_rates_hz=fr[r], complex_hz=f, real_at_complex_rates_hz=again,
            element=name, k_static_n_per_m=k0[e], k_at_complex_hz_n_per_m=k1[e], track_resonance_hz=track)))
    return notes


def negative_energy_notes(system, modes_list, threshold=-0.05):
    """Why a kinetic-energy entry (percent) is negative, with the split that shows it.

    A mode's KED entry of DOF ``k`` is ``Re(conj(phi_k) (M phi)_k)`` over
    the mode's kinetic energy: the DOF's own term ``M_kk |phi_k|^2`` (never
    negative) plus the coupling terms ``Re(conj(phi_k) M_kj phi_j)``, which
    the products of inertia (off-diagonal ``M`` in the CG frame) make
    negative where DOF ``k`` moves against its partner.  The note gives, for
    the most negative entry, the own term and each coupling term.

    Parameters
    ----------
    system : MountingSystem
    modes_list : sequence of ModeResult
    threshold : float
        Entries below this (percent) count as negative.

    Returns
    -------
    list of Note
        One per kind of modes with a negative entry.
    """
    M = system.mass_matrix()
    names = system.dof_names
    notes = []
    for modes in modes_list:
        if not np.any(modes.ked < threshold):
            continue
        phi = modes.shapes
        E = np.real(np.einsum("ir,ij,jr->r", phi.conj(), M, phi))
        i, r = np.unravel_index(np.argmin(modes.ked), modes.ked.shape)
        terms = 100 * np.real(np.conj(phi[i, r]) * M[i, :] * phi[:, r]) / E[r]
        own = float(terms[i])
        partners = {names[j]: float(terms[j]) for j in np.argsort(terms) if j != i and abs(terms[j]) >= 0.005}
        neg = [(names[a], int(b) + 1, float(modes.ked[a, b])) for a, b in zip(*np.nonzero(modes.ked < threshold))]
        coupling = ", ".join(f"{v:+.2f} % through M[{names[i]}, {n}]" for n, v in partners.items())
        entries = "entry is" if len(neg) == 1 else "entries are"
        listed = ", ".join(f"mode {b} {a} {v:.2f} %" for a, b, v in neg)
        text = (f"{modes.kind.capitalize()} modes: {len(neg)} kinetic-energy {entries} negative ({listed}). "
                f"The most negative, mode {r + 1} {names[i]} at {modes.ked[i, r]:.2f} %, is its own term "
                f"{own:+.2f} % (M_kk |phi_k|^2, never negative) plus the coupling terms {coupling}: the products of "
                "inertia (off-diagonal inertia tensor in the CG frame) couple this DOF to one that moves against "
                "it.  A negative entry is a DOF that hardly moves in the mode, where the coupling outweighs its own "
                "small term; the entries of each mode still sum to 100 %.")
        notes.append(Note(topic="negative kinetic energy", text=text, values=dict(
            kind=modes.kind, mode=int(r) + 1, dof=names[i], ked_percent=float(modes.ked[i, r]), own_term_percent=own,
            coupling_terms_percent=partners, negative_entries=[dict(dof=a, mode=b, ked_percent=v) for a, b, v in neg])))
    return notes
