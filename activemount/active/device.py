"""The physical device behind a design's plant: actuator limits and the least-squares bound.

A controller is designed on a plant (a ``control.StateSpace``); the limits it
must respect and the bound it is judged against belong to the mounting system
the plant came from.  :class:`SystemDevice` carries that system to
:meth:`DesignResult.evaluate <activemount.synthesis.DesignResult.evaluate>`
without the synthesis core importing the system layer: ``run_design``
attaches one to every design whose plant is a system file's, and any caller
can pass ``device=SystemDevice(system)``.

It answers three questions, through :mod:`activemount.active.limits` and :mod:`activemount.active.optimum`:

* which plant outputs carry each actuator's displacement (``<mount>_x_A``) and
  fluid pressure (``<mount>_p_1``), and the limits (:func:`~activemount.actuator_limits`);
* are a closed loop's stroke, pressure and actuator force within them
  (:func:`~activemount.check_actuators`);
* what is the per-frequency least-squares bound of the forces with a stroke
  cap (:func:`~activemount.least_squares_bound`), the judging definition of
  ``docs/theory.md#judging``: the radial projection of ``u*`` onto the stroke
  disc, no other limit.
"""

from __future__ import annotations

import numpy as np

from ..deprecation import renamed_keywords
from ..errors import ParameterError
from .limits import actuator_limits, check_actuators
from .optimum import least_squares_bound

__all__ = ["SystemDevice"]


class SystemDevice:
    """Actuator limits, checks and the least-squares bound of a mounting system.

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount; the plant of the design is ``system.plant()``.
    limits : "device", None or dict
        As for :func:`activemount.actuator_limits` (default: each actuator's own).
    static_torque_nm : float
        Static torque (N m) for the static fluid pressure of the cavitation check.

    Examples
    --------
    >>> import activemount as am
    >>> dev = SystemDevice(am.load_system(am.io.shipped_file("systems", "powertrain_1active_3passive.toml")))
    >>> dev.stroke_limits_m, dev.monitor_outputs
    ({'engine_u': 0.001}, ['engine_x_A', 'engine_p_1'])
    """

    def __init__(self, system, limits="device", *, static_torque_nm=0.0):
        self.system = system
        self.limits = limits
        self.static_torque_nm = static_torque_nm
        self.actuator_limits = actuator_limits(system, limits, static_torque_nm=static_torque_nm)
        self._bounds = {}  # (grid, outputs, torque, caps) -> result: designs judged on one device share their bounds

    @property
    def inputs(self):
        """Actuator inputs (``<mount>_u``)."""
        return [lim.input for lim in self.actuator_limits]

    @property
    def stroke_limits_m(self):
        """Input -> stroke limit (m; ``None`` if unlimited)."""
        return {lim.input: lim.stroke_limit_m for lim in self.actuator_limits}

    @property
    def stroke_outputs(self):
        """Input -> plant output of its actuator displacement."""
        return {lim.input: lim.stroke_output for lim in self.actuator_limits}

    @property
    def monitor_outputs(self):
        """Plant outputs the check needs: every actuator's displacement and fluid pressure."""
        out = []
        for lim in self.actuator_limits:
            out += [lim.stroke_output] + ([lim.pressure_output] if lim.pressure_output else [])
        return out

    def check(self, f_hz, responses):
        """:class:`~activemount.ActuatorCheck` of complex responses (dict output -> amplitudes per frequency)."""
        return check_actuators(self.system, f_hz, responses, limits=self.limits,
                               static_torque_nm=self.static_torque_nm)

    @renamed_keywords(stroke_m="stroke_limit_m")
    def bound(self, f_hz, outputs, torque_nm, stroke_limit_m):
        """Least-squares bound with a stroke cap, no other limit.

        Parameters
        ----------
        f_hz : array_like
            Frequencies (Hz), a uniform grid over the band.
        outputs : list of str
            Force outputs of the objective.
        torque_nm : float
            Torque amplitude (N m).
        stroke_limit_m : float, dict or None
            Stroke limit (m) for every actuator, or input -> limit; ``None``: unconstrained
            (``stroke_m`` is its deprecated name).

        Returns
        -------
        SinusoidalInputResult
            ``reduction_db_band`` is the bound's band reduction (dB).
        """
        if stroke_limit_m is None:
            limits = None
        else:
            caps = stroke_limit_m if isinstance(stroke_limit_m, dict) else {u: stroke_limit_m for u in self.inputs}
            unknown = set(caps) - set(self.inputs)
            if unknown:
                raise ParameterError(f"bound: stroke caps for {sorted(unknown)}, which are not actuator inputs "
                                     f"({self.inputs})")
            limits = {u: dict(stroke_limit_m=caps.get(u), force_limit_n=None, cavitation=False) for u in self.inputs}
        f = np.asarray(f_hz, dtype=float)
        key = (f.tobytes(), tuple(outputs), float(torque_nm),
               None if limits is None else tuple(sorted((u, v["stroke_limit_m"]) for u, v in limits.items())))
        if key not in self._bounds:
            self._bounds[key] = least_squares_bound(self.system, f, outputs=list(outputs), torque_nm=torque_nm,
                                                    limits=limits, static_torque_nm=self.static_torque_nm)
        return self._bounds[key]

    def __repr__(self):
        return f"SystemDevice({self.system.name!r}, inputs={self.inputs})"
