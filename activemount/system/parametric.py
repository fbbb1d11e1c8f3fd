"""Parametric studies of eigensolutions: how one mount's location, orientation or
rates move the natural frequencies and the decoupling."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, ShapeError
from ..results import Result, json_safe
from ..validation import check
from .geometry import AXIS_NAMES

__all__ = ["parametric_modes", "ParametricModes", "vary_mount"]

_COMPONENT = {"x": 0, "y": 1, "z": 2}


def vary_mount(system, mount, parameter, value):
    """Copy of ``system`` with one parameter of one mount set to ``value``.

    Parameters
    ----------
    system : MountingSystem
        The system (not modified).
    mount : str
        Name of the mount.
    parameter : str
        ``"position.x|y|z"`` (m), ``"orientation.x|y|z"`` (deg, Euler "xyz"
        angle) or ``"<axis>.<field>"`` for a field of the element on local axis
        ``p``, ``q`` or ``r`` (e.g. ``"r.k_r"`` of a hydraulic or active
        element, ``"p.k"`` of a Voigt element).
    value : float
        The new value, in that parameter's unit.

    Returns
    -------
    MountingSystem
        The modified copy (the element is rebuilt, so its own checks apply).

    Raises
    ------
    ParameterError
        For an unknown mount, axis or field, or a parameter of another form.
    """
    names = [m.name for m in system.mounts]
    if mount not in names:
        raise ParameterError(f"parametric: unknown mount {mount!r}; mounts: {', '.join(names)}")
    i = names.index(mount)
    m = system.mounts[i]
    head, _, tail = str(parameter).partition(".")
    if head in ("position", "orientation") and tail in _COMPONENT:
        attr = "position" if head == "position" else "orientation_deg"
        vec = np.array(getattr(m, attr), dtype=float)
        vec[_COMPONENT[tail]] = value
        new = dataclasses.replace(m, **{attr: vec})
    elif head in AXIS_NAMES and tail:
        a = AXIS_NAMES.index(head)
        el = m.elements[a]
        fields = [f.name for f in dataclasses.fields(el)]
        if tail not in fields:
            raise ParameterError(f"parametric: element {mount}.{head} ({type(el).__name__}) has no field "
                                 f"{tail!r}; fields: {', '.join(fields)}")
        els = list(m.elements)
        els[a] = dataclasses.replace(el, **{tail: value})
        new = dataclasses.replace(m, elements=tuple(els))
    else:
        raise ParameterError(f"parametric: parameter {parameter!r} must be 'position.x|y|z', "
                             "'orientation.x|y|z' or '<p|q|r>.<element field>'")
    mounts = list(system.mounts)
    mounts[i] = new
    return dataclasses.replace(system, mounts=tuple(mounts))


@dataclass
class ParametricModes(Result):
    """Eigensolutions against one parameter.

    Attributes
    ----------
    mount, parameter : str
        The mount varied and its parameter (``"position.x"``, ``"orientation.z"``,
        ``"r.k_r"``, ...; see :func:`vary_mount`).
    values : ndarray (n_values,)
        Parameter values, in the parameter's unit (m, deg, or the element field's unit).
    natural_frequency_hz, damping_ratio, decoupling_index, tra_ked : ndarray (n_values, n_modes)
        Modes sorted by frequency at each value: natural frequency (Hz), damping
        ratio (-), KED decoupling index (percent of the mode's kinetic energy in
        its dominant DOF) and kinetic-energy share about the TRA (percent).
    dominant_dof : list of list of str
        The dominant DOF of each mode at each value.
    roll_tra_share : ndarray (n_values,)
        Kinetic-energy share about the TRA of the roll mode (percent).
    """

    mount: str
    parameter: str
    values: np.ndarray
    natural_frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    decoupling_index: np.ndarray
    tra_ked: np.ndarray
    dominant_dof: list
    roll_tra_share: np.ndarray

    def _display_facts(self):
        """The parameter, its values, the number of modes and their frequency range (Hz)."""
        f, v = self.natural_frequency_hz, self.values
        return [("parameter", f"{self.mount}.{self.parameter}"),
                ("values", f"{v.size} from {v.min():.4g} to {v.max():.4g}"), ("modes", f"{f.shape[1]}"),
                ("f", f"{f.min():.4g}-{f.max():.4g} Hz")]

    def summary(self):
        """Natural frequencies (Hz) of every mode at each parameter value, and the roll mode's TRA share."""
        lines = [f"{self.mount}.{self.parameter}: " + " ".join(f"{'mode ' + str(r + 1):>9}"
                                                             for r in range(self.natural_frequency_hz.shape[1]))
                 + "  roll TRA %"]
        for v, fn, share in zip(self.values, self.natural_frequency_hz, self.roll_tra_share):
            lines.append(f"{v:>{len(self.mount) + len(self.parameter) + 1}.6g}: "
                         + " ".join(f"{x:9.3f}" for x in fn) + f"  {share:10.1f}")
        return "\n".join(lines)

    def to_dict(self):
        """Parameter values and, per value and mode, frequency, damping, decoupling and TRA share."""
        return json_safe(dict(mount=self.mount, parameter=self.parameter, values=self.values,
                              natural_frequency_hz=self.natural_frequency_hz, damping_ratio=self.damping_ratio,
                              decoupling_percent=self.decoupling_index, tra_kinetic_energy_percent=self.tra_ked,
                              dominant_dof=self.dominant_dof, roll_tra_share_percent=self.roll_tra_share))

    def plot(self, axes=None):
        """Natural frequencies and decoupling against the parameter."""
        from ..plotting.parametric import plot_parametric_modes

        return plot_parametric_modes(self, ax=axes)


def parametric_modes(system, mount, parameter, values, kind="complex"):
    """Natural frequencies and decoupling of ``system`` as one mount parameter varies.

    Active mounts enter with the actuator held (``u = 0``): their passive
    cross-point stiffness ``K_TP``.

    Parameters
    ----------
    system : MountingSystem
    mount : str
        Mount name.
    parameter : str
        See :func:`vary_mount`.
    values : array_like
        Parameter values.
    kind : {"complex", "real"}

    Returns
    -------
    ParametricModes
    """
    vals = np.atleast_1d(check("values", values, shape=(None,)))
    if vals.size == 0:
        raise ShapeError("parametric_modes: parameter 'values' = [] violates the rule: at least one value is required")
    res = [vary_mount(system, mount, parameter, float(v)).modes(kind) for v in vals]
    return ParametricModes(
        mount=mount, parameter=str(parameter), values=vals,
        natural_frequency_hz=np.array([r.natural_frequency_hz for r in res]),
        damping_ratio=np.array([r.damping_ratio for r in res]),
        decoupling_index=np.array([r.decoupling_index for r in res]),
        tra_ked=np.array([r.tra_ked for r in res]),
        dominant_dof=[r.dominant_dof for r in res],
        roll_tra_share=np.array([r.tra_ked[r.roll_mode] for r in res]),
    )
