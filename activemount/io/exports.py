"""What can leave the package as an FMU or a MATLAB file (a model argument resolved), and the signals' units.

:func:`exportable` turns a model argument into an :class:`Exportable`: a linear
``control.StateSpace`` with named signals (element blocks, the quasi-linear
mount at an amplitude, the 6-DOF plant, the closed loop of a design, or any
continuous-time StateSpace) or the nonlinear hydraulic mount.  The model
argument is a Python object or, as on the command line, a preset name or a file:

``mount_D``, ``mount_D_free``, ``active_mount_D``, ``piezo_mount``, ``mount_D_nonlinear``
    the package's presets (:mod:`activemount.mounts`);
a parameter (element) file ``*.toml`` with a ``model`` key
    :func:`activemount.io.load_element`;
a system file ``*.toml`` (``[powertrain]``, ``[[mounts]]``)
    its 6-DOF plant :meth:`MountingSystem.plant`;
a design file ``*.toml`` (``[signals]``)
    the closed loop of the designed controller (:func:`design_closed_loop`);
a measured-stiffness file ``*.csv``
    the quasi-linear mount estimated from it (:func:`activemount.estimate_quasilinear`),
    taken at ``amplitude_mm``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from .._version import __version__
from ..errors import NotRealizableError, ParameterError, SystemFileError

# The signal-unit and version helpers below serve the FMU and .mat writers; they are not public API.
__all__ = ["PRESET_NAMES", "Exportable", "design_closed_loop", "discrete_matrices", "exportable"]

#: Preset names accepted as a model, and the :mod:`activemount.mounts` attribute each stands for.
PRESET_NAMES = {
    "mount_D": "MOUNT_D",
    "mount_D_free": "MOUNT_D_FREE",
    "active_mount_D": "ACTIVE_MOUNT_D",
    "piezo_mount": "PIEZO_MOUNT",
    "mount_D_nonlinear": "MOUNT_D_NONLINEAR",
}

_KNOWN = ("a preset (" + ", ".join(PRESET_NAMES) + "), a parameter, system or design file (.toml) "
          "or a measured-stiffness file (.csv, with an amplitude)")

# (pattern, unit, description) of element-block and of plant signals; the first match decides.  Units are
# names of the FMI unit table (activemount.io.fmu.description.UNITS).
_ELEMENT_SIGNALS = [
    (r"x", "m", "mount deflection, positive in compression"),
    (r"x_dot", "m/s", "mount deflection rate"),
    (r"u", "m", "actuator command (the actuator displacement at unit DC gain)"),
    (r"F_T", "N", "force transmitted to the base, positive with the deflection"),
    (r"p_1", "Pa", "upper-chamber gauge pressure"),
    (r"p_2", "Pa", "lower-chamber gauge pressure"),
    (r"q_i", "m3/s", "inertia-track flow"),
    (r"q_d", "m3/s", "decoupler flow"),
    (r"x_d", "m", "decoupler plate position"),
    (r"x_m", "m", "mean displacement (first-order filtered deflection)"),
]
_PLANT_SIGNALS = [
    (r"T", "N.m", "engine torque about the crank axis"),
    (r"[xyz]", "m", "translation {0} of the powertrain CG (6-DOF plant) or of the mass (single-DOF system)"),
    (r"r([xyz])", "rad", "powertrain rotation about the reference {0} axis"),
    (r"f_([xyz])", "N", "generalised force at the CG along {0}"),
    (r"m_([xyz])", "N.m", "generalised moment at the CG about {0}"),
    (r"(\w+)_u", "m", "actuator command of mount {0}"),
    (r"(\w+)_F([pqr])", "N", "force of mount {0} along its {1} axis, into the base"),
    (r"(\w+)_d([pqr])", "m", "deflection of mount {0} along its {1} axis"),
    (r"(\w+)_p([xyz])", "m", "displacement of the mount-{0} point along reference {1}"),
    (r"(\w+)_b([xyz])", "m", "displacement of the base mass under mount {0} along reference {1}"),
    (r"body_([xyz])", "m", "powertrain CG translation {0}"),
    (r"body_r([xyz])", "rad", "powertrain rotation about {0}"),
    (r"body_([xyz])_dot", "m/s", "powertrain CG velocity {0}"),
    (r"body_r([xyz])_dot", "rad/s", "powertrain angular velocity about {0}"),
    (r"controller_(\d+)", None, "controller state {0}"),
    # single-DOF systems (activemount.active.sdof) and the synthesis examples
    (r"F", "N", "force on the mass"),
    (r"F_d", "N", "disturbance force on the mass"),
    (r"F_a", "N", "actuator force on the mass"),
    (r"F_T", "N", "force transmitted to the base"),
    (r"u", "m", "actuator command"),
    (r"x_A", "m", "actuator displacement"),
    (r"x_b", "m", "base displacement"),
    (r"d", "m", "mount deflection"),
    (r"v", "m/s", "velocity of the mass"),
    (r"a", "m/s2", "acceleration of the mass"),
    (r"(\w+)_F", "N", "force of mount {0}"),
    (r"(\w+)_d", "m", "deflection of mount {0}"),
]


def _match(name, element):
    for pattern, unit, text in (_ELEMENT_SIGNALS if element else []) + _PLANT_SIGNALS:
        mt = re.fullmatch(pattern, name)
        if mt:
            return unit, text.format(*mt.groups(), name)
    return None, ""


def package_version():
    """activemount's version, for the files it writes.

    Returns
    -------
    str
        :data:`activemount._version.__version__`.
    """
    return __version__


def signal_unit(name, element=False):
    """Unit of a package signal or state name (an FMI unit name), ``None`` when it has none.

    ``element`` selects the element-block signals (``x``, ``x_dot``, ``u``,
    ``F_T``, pressures, flows) over the plant's.

    Examples
    --------
    >>> signal_unit("engine_Fr"), signal_unit("T"), signal_unit("p_1", element=True), signal_unit("p_1_scaled")
    ('N', 'N.m', 'Pa', None)
    """
    return _match(name, element)[0]


def signal_description(name, element=False):
    """One-line description of a package signal or state name (empty when unknown)."""
    if name.endswith("_scaled"):
        return f"state {name[:-7]} in the reference units of the package's state-space block (dimensionless)"
    return _match(name, element)[1]


@dataclass(frozen=True)
class Exportable:
    """A model ready to be written: a linear StateSpace or the nonlinear hydraulic mount."""

    kind: str
    """``"linear"`` (continuous time), ``"discrete"`` (a sampled controller, ``dt > 0``) or ``"nonlinear"``."""
    name: str
    """Short name (the FMU's model name, file names)."""
    description: str
    """What the model is and where it came from (one line)."""
    system: object = field(default=None, repr=False)
    """The ``control.StateSpace`` (linear and discrete kinds)."""
    mount: object = field(default=None, repr=False)
    """The :class:`~activemount.mounts.NonlinearHydraulicMount` (nonlinear kind)."""
    element: bool = False
    """True for a mount block (signals ``x``, ``x_dot``, ``u``, ``F_T``), False for a plant or closed loop."""
    stroke_limits: dict = field(default_factory=dict)
    """Actuator command input -> stroke limit (m) of its actuator, which a linear block cannot enforce."""


def design_closed_loop(result, name="closed_loop"):
    """Closed loop of a design's controller on its physical plant, noise inputs left out.

    The plant's exogenous inputs ``w`` drive the plant closed by ``u = K y``
    (positive feedback, the convention of :class:`~activemount.synthesis.DesignResult`),
    through the design's sensor models, by signal names
    (:func:`activemount.synthesis.close_loop`, as :meth:`DesignResult.evaluate` forms the
    continuous loop).

    Parameters
    ----------
    result : DesignResult
    name : str
        System name.

    Returns
    -------
    control.StateSpace
        Inputs the physical exogenous inputs (e.g. ``T``); outputs every plant
        output, then the control inputs ``u`` (e.g. ``engine_u``, the actuator
        command); states the plant's, the sensors' (``sensor_<signal>_x<i>``), then ``controller_<i>``.
    """
    import control

    from ..synthesis.loop import close_loop

    gp = result.generalized_plant
    G = getattr(gp, "plant", None)
    if G is None:
        raise ParameterError(f"design {result.name!r}: its generalized plant was given partitioned, without the "
                             "physical plant; a closed loop with named physical signals cannot be formed")
    outs, u = list(G.output_labels), list(gp.u)
    sensors = dict(getattr(gp, "sensors", None) or {})
    # the loop as built: the design's plant (with the implementation's delay approximation, if any) and the
    # continuous controller reading its sensor models, by signal names
    cl = close_loop(G, result.controller, inputs=list(gp.w_physical), outputs=outs + u, sensors=sensors)
    nk = result.controller.nstates
    # the plant's and the sensors' states keep their names, the controller's are numbered
    states = ([x.removeprefix("plant.") for x in cl.state_labels[:cl.nstates - nk]]
              + [f"controller_{i}" for i in range(nk)])
    return control.ss(cl.A, cl.B, cl.C, cl.D, inputs=list(gp.w_physical), outputs=outs + u, states=states, name=name)


def discrete_matrices(sys, where):
    """``(A, B, C, D, dt)`` of a discrete-time state space, checked for export.

    The difference equations ``x[k+1] = A x[k] + B y[k]``, ``u[k] = C x[k] + D y[k]``
    of a sampled controller with its inputs ``y`` (measured signals) and outputs
    ``u`` (commands) held over each sample period ``dt``.

    Parameters
    ----------
    sys : control.StateSpace
        Discrete time with a numeric sample period (``dt > 0``; python-control's
        ``dt=True``, a sample period left unspecified, cannot be exported).
    where : str
        The caller, for messages.

    Returns
    -------
    A, B, C, D : ndarray
        Float arrays of shapes ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``.
    dt : float
        The sample period (s).

    Raises
    ------
    ParameterError
        Continuous time, an unspecified or non-positive sample period,
        non-finite matrices, repeated signal names, no inputs or no outputs.
    """
    import numpy as np

    dt = sys.dt
    if dt is None or dt is True or isinstance(dt, bool) or not float(dt) > 0.0 or not np.isfinite(float(dt)):
        what = f"dt = {dt!r}" if dt is None or isinstance(dt, bool) or dt != 0 else "continuous time (dt = 0)"
        raise ParameterError(f"{where}: a discrete controller needs a sample period dt > 0 in seconds; the "
                             f"StateSpace {sys.name!r} has {what}")
    n, m, p = sys.nstates, sys.ninputs, sys.noutputs
    if m == 0 or p == 0:
        raise ParameterError(f"{where}: the discrete controller {sys.name!r} has {m} inputs and {p} outputs; it "
                             "needs at least one of each")
    mats = (np.asarray(sys.A, float).reshape(n, n), np.asarray(sys.B, float).reshape(n, m),
            np.asarray(sys.C, float).reshape(p, n), np.asarray(sys.D, float).reshape(p, m))
    for key, M in zip("ABCD", mats):
        if not np.all(np.isfinite(M)):
            raise ParameterError(f"{where}: matrix {key} of the discrete controller {sys.name!r} is not finite")
    names = list(sys.input_labels) + list(sys.output_labels)
    dup = sorted({s for s in names if names.count(s) > 1})
    if dup:
        raise ParameterError(f"{where}: the discrete controller {sys.name!r} repeats the signal names "
                             f"{', '.join(dup)}; inputs and outputs must be named uniquely")
    return (*mats, float(dt))


def _preset(name):
    # from the defining modules: the mounts package resolves its moved names in io, so io imports below it
    from ..mounts import active, hydraulic, nonlinear

    attr = PRESET_NAMES[name]
    return next(getattr(m, attr) for m in (hydraulic, active, nonlinear) if hasattr(m, attr))


def _toml_kind(path):
    from .files import read_toml

    spec = read_toml(path, what="model file")
    if "signals" in spec:
        return "design"
    if "powertrain" in spec or "mounts" in spec:
        return "system"
    if "model" in spec:
        return "element"
    raise SystemFileError(f"{path}: neither a parameter file (key 'model'), a system file ([powertrain], "
                          "[[mounts]]) nor a design file ([signals])")


def _from_path(path, amplitude_mm, regime):
    path = Path(path)
    if not path.is_file():
        raise ParameterError(f"model {str(path)!r} is not a known model nor an existing file; a model is {_KNOWN}")
    if path.suffix.lower() == ".csv":
        from ..mounts.quasilinear import estimate_quasilinear
        from .stiffness import read_stiffness_data

        if amplitude_mm is None:
            raise ParameterError(f"{path}: a quasi-linear mount is exported at one amplitude: give amplitude_mm "
                                 "(--amplitude-mm on the command line)")
        mount = estimate_quasilinear(read_stiffness_data(path), regime=regime)
        return mount, f"quasi-linear mount fitted to {path.name} ({regime} regime)", path.stem
    if path.suffix.lower() != ".toml":
        raise ParameterError(f"model file {str(path)!r}: unknown kind (suffix {path.suffix or 'none'}); a model is "
                             f"{_KNOWN}")
    kind = _toml_kind(path)
    if kind == "design":
        from .design import run_design

        result = run_design(path)
        return result, f"closed loop of design file {path.name}", path.stem
    if kind == "system":
        from .system import load_system

        system = load_system(path)
        return system, f"6-DOF plant of system file {path.name}", path.stem
    from .elements import load_element

    name, element = load_element(path)
    return element, f"{type(element).__name__} of parameter file {path.name}", name


def _identifier(text):
    s = re.sub(r"[^A-Za-z0-9_]", "_", str(text))
    return s if re.match(r"[A-Za-z_]", s) else f"m_{s}"


def exportable(model, *, amplitude_mm=None, regime="low", name=None):
    """Resolve a model argument into an :class:`Exportable`.

    Parameters
    ----------
    model : str, path or object
        A preset name or a file (see the module docstring), or an element
        with a state-space block (Voigt, hydraulic, active, rational fit, ...),
        a :class:`~activemount.mounts.QuasiLinearMount` (with ``amplitude_mm``),
        a :class:`~activemount.mounts.NonlinearHydraulicMount`, a
        :class:`~activemount.system.MountingSystem` (its plant), a
        :class:`~activemount.synthesis.DesignResult` (its closed loop), a
        continuous-time ``control.StateSpace`` with named signals, or a
        discrete-time one (``dt > 0``: a sampled controller ``u = K y``, kind
        ``"discrete"``); an :class:`Exportable` is returned as it is.
    amplitude_mm : float, optional
        Amplitude (mm) at which a quasi-linear mount is taken; refused for
        every other model.
    regime : {"low", "high", "both"}
        Fit regime of a quasi-linear mount estimated from a CSV file.
    name : str, optional
        Model name (default: from the preset, the file or the object).

    Returns
    -------
    Exportable

    Raises
    ------
    ParameterError
        Unknown preset or file kind (the message lists the known ones), an
        amplitude where none applies, a model without a finite state-space
        realization.
    """
    import control

    from ..mounts.elements import Element
    from ..mounts.nonlinear import NonlinearHydraulicMount
    from ..mounts.quasilinear import QuasiLinearMount
    from ..synthesis.result import DesignResult
    from ..system.model import MountingSystem
    from ..validation import check

    if isinstance(model, Exportable):
        return model
    description, default_name = None, None
    if isinstance(model, (str, Path)):
        if str(model) in PRESET_NAMES:
            default_name = str(model)
            model = _preset(default_name)
            description = f"activemount preset {default_name} ({type(model).__name__})"
        else:
            model, description, default_name = _from_path(model, amplitude_mm, regime)
    if amplitude_mm is not None:
        amplitude_mm = check("amplitude_mm", amplitude_mm, shape=(), positive=True, where="exportable")
        if not isinstance(model, QuasiLinearMount):
            raise ParameterError(f"exportable: parameter 'amplitude_mm' = {amplitude_mm:g} applies to a quasi-linear "
                                 f"mount only, not to {type(model).__name__}")
    if isinstance(model, QuasiLinearMount):
        if amplitude_mm is None:
            raise ParameterError("exportable: a QuasiLinearMount is exported at one amplitude: give amplitude_mm")
        description = f"{description or 'quasi-linear mount'} at {amplitude_mm:g} mm amplitude"
        model = model.at(amplitude_mm)
    label = _identifier(name or default_name or type(model).__name__)
    if isinstance(model, NonlinearHydraulicMount):
        dec = "decoupler in its cage" if model.decoupler is not None else "decoupler fixed"
        return Exportable("nonlinear", label, description or f"nonlinear hydraulic mount ({dec})", mount=model,
                          element=True)
    if isinstance(model, Element):
        try:
            sys = model.statespace()
        except NotRealizableError as exc:
            raise ParameterError(f"exportable: {type(model).__name__} cannot be exported: {exc}") from None
        desc = description or f"{type(model).__name__} element block"
        limit = getattr(model, "stroke_limit_m", None) if model.is_active else None
        return Exportable("linear", label, f"{desc}: {', '.join(sys.input_labels)} -> F_T", system=sys, element=True,
                          stroke_limits={"u": limit} if limit else {})
    if isinstance(model, MountingSystem):
        limits = {f"{m.name}_u": e.stroke_limit_m for m in model.mounts for e in m.elements
                  if e.is_active and e.stroke_limit_m}
        return Exportable("linear", label, description or f"6-DOF plant of system {model.name!r}",
                          system=model.plant(), stroke_limits=limits)
    if isinstance(model, DesignResult):
        return Exportable("linear", label, description or f"closed loop of design {model.name!r}",
                          system=design_closed_loop(model))
    if isinstance(model, control.StateSpace):
        if model.isctime(strict=True):
            return Exportable("linear", label, description or f"state space {model.name}", system=model)
        _, _, _, _, dt = discrete_matrices(model, "exportable")
        if not (name or default_name):  # the system's own name, unless python-control made it up (sys[3])
            label = _identifier(model.name if model.name and not re.fullmatch(r"sys\[\d+\].*", model.name)
                                else "controller")
        return Exportable("discrete", label, description or (
            f"discrete-time controller {model.name} (sample period {dt:.17g} s): "
            f"{', '.join(model.input_labels)} -> {', '.join(model.output_labels)}"), system=model)
    raise ParameterError(f"exportable: model {model!r:.80} cannot be exported; a model is {_KNOWN}, or an "
                         "element, QuasiLinearMount, NonlinearHydraulicMount, MountingSystem, DesignResult or "
                         "control.StateSpace")
