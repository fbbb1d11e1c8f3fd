"""The FMI 2.0 ``modelDescription.xml`` of an exported model, and the C header of its variables.

Variables are numbered per base type (FMI 2.0: value references are unique per
type); Real variables come in the order inputs, outputs, states, state
derivatives, parameters, the layout ``csrc/am_model.h`` expects.
"""

from __future__ import annotations

import uuid
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from datetime import UTC, datetime

# Internal to the FMU writer (activemount.io.fmu.export_fmu is the public entry point).
__all__ = []

#: Units used by exported FMUs: FMI name -> SI base-unit exponents.
UNITS = {
    "m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "m/s2": {"m": 1, "s": -2}, "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1}, "rad/s2": {"rad": 1, "s": -2}, "N": {"kg": 1, "m": 1, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2}, "J": {"kg": 1, "m": 2, "s": -2},
    "s": {"s": 1},
    "1/s": {"s": -1}, "Hz": {"s": -1}, "m2": {"m": 2}, "m3/s": {"m": 3, "s": -1}, "kg": {"kg": 1},
    "kg/m4": {"kg": 1, "m": -4}, "kg/m7": {"kg": 1, "m": -7}, "N/m": {"kg": 1, "s": -2}, "N.s/m": {"kg": 1, "s": -1},
    "N.s/m5": {"kg": 1, "m": -4, "s": -1}, "m5/N": {"kg": -1, "m": 4, "s": 2},
}

#: Unit of the time derivative of a state in each unit.
_DERIVATIVE_UNITS = {"m": "m/s", "m/s": "m/s2", "rad": "rad/s", "rad/s": "rad/s2"}

#: Real-variable kinds, as numbered in csrc/am_model.h.  A discrete controller's state (``discrete_state``:
#: variability discrete, initial exact) is set like a continuous state, before initialization ends.
KINDS = {"input": 0, "output": 1, "state": 2, "state_calculated": 3, "derivative": 4, "fixed": 5, "tunable": 6,
         "discrete_state": 2}


def derivative_unit(unit, dimensionless=False):
    """Unit of ``d/dt`` of a state in ``unit`` (``"1/s"`` for a dimensionless state, ``None`` if unknown)."""
    if unit is None:
        return "1/s" if dimensionless else None
    return _DERIVATIVE_UNITS.get(unit)


@dataclass
class Variable:
    """One FMI ScalarVariable."""

    name: str
    kind: str
    """One of :data:`KINDS` (Real) or ``"fixed"``/``"tunable"`` for Integer and Boolean parameters."""
    start: float | int | bool | None = None
    unit: str | None = None
    description: str = ""
    type: str = "Real"
    """``"Real"``, ``"Integer"`` or ``"Boolean"``."""
    nominal: float | None = None
    min: float | None = None
    derivative_of: int | None = field(default=None, repr=False)
    """1-based index of the state whose derivative this is."""
    dependencies: list | None = field(default=None, repr=False)
    """1-based indices of the knowns an output depends on (``None``: all)."""
    discrete: bool = False
    """An output that changes at communication points only (variability discrete: a sampled controller's)."""

    @property
    def causality(self):
        return {"input": "input", "output": "output", "fixed": "parameter", "tunable": "parameter"}.get(
            self.kind, "local")

    @property
    def variability(self):
        if self.kind in ("fixed", "tunable"):
            return self.kind
        return "discrete" if self.discrete or self.kind == "discrete_state" else "continuous"

    @property
    def initial(self):
        return {"state": "exact", "state_calculated": "calculated", "discrete_state": "exact"}.get(self.kind)


def _num(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


def model_description(*, model_name, identifier, description, variables, sources, step_size_s, stop_time_s,
                      tolerance, version, n_states, cosimulation_only=False,
                      log_events="recomputed discretisations (debug logging)"):
    """``modelDescription.xml`` text (FMI 2.0, model exchange and co-simulation, or co-simulation only).

    Parameters
    ----------
    model_name, identifier, description : str
        Model name, C identifier (binary and source name) and one-line description.
    variables : list of Variable
        In the order of their value references per type (Real: inputs, outputs,
        states, derivatives, parameters).
    sources : list of str
        C files under ``sources/`` that build the binary.
    step_size_s, stop_time_s, tolerance : float
        The default experiment (``tolerance`` ``None``: none stated).
    version : str
        activemount's version (the model version and the generation tool).
    n_states : int
    cosimulation_only : bool
        A sampled (discrete-time) model: co-simulation only, at the fixed
        communication step ``step_size_s``, inputs held over the step (no
        variable step size, no input interpolation).
    log_events : str
        What the ``logEvents`` category reports.

    Returns
    -------
    xml : str
    guid : str
        ``{uuid}`` derived from the description's content (the same model gives the same GUID).
    """
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model_name, "guid": "@GUID@", "description": description,
        "author": "activemount",
        "version": version, "copyright": "activemount developers", "license": "BSD-3-Clause",
        "generationTool": f"activemount {version}", "variableNamingConvention": "structured",
        "numberOfEventIndicators": "0"})
    common = {"modelIdentifier": identifier, "canGetAndSetFMUstate": "false", "canSerializeFMUstate": "false",
                  "providesDirectionalDerivative": "false", "canNotUseMemoryManagementFunctions": "false"}
    interfaces = [("ModelExchange", {"completedIntegratorStepNotNeeded": "true"}),
                  ("CoSimulation", {"canHandleVariableCommunicationStepSize": "true",
                                    "canInterpolateInputs": "true", "maxOutputDerivativeOrder": "0"})]
    if cosimulation_only:
        interfaces = [("CoSimulation", {"canHandleVariableCommunicationStepSize": "false",
                                        "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0"})]
    for tag, extra in interfaces:
        el = ET.SubElement(root, tag, dict(common, **extra))
        files = ET.SubElement(el, "SourceFiles")
        for s in sources:
            ET.SubElement(files, "File", name=s)
    used = sorted({v.unit for v in variables if v.unit})
    if used:
        units = ET.SubElement(root, "UnitDefinitions")
        for u in used:
            el = ET.SubElement(units, "Unit", name=u)
            ET.SubElement(el, "BaseUnit", {k: str(e) for k, e in UNITS[u].items()})
    cats = ET.SubElement(root, "LogCategories")
    for c, text in (("logStatusError", "errors: bad calls, bad parameter values, integrator failures"),
                    ("logEvents", log_events)):
        ET.SubElement(cats, "Category", name=c, description=text)
    experiment = {"startTime": "0.0", "stopTime": _num(stop_time_s)}
    if tolerance is not None:
        experiment["tolerance"] = _num(tolerance)
    ET.SubElement(root, "DefaultExperiment", experiment, stepSize=_num(step_size_s))
    mv = ET.SubElement(root, "ModelVariables")
    counters = {"Real": 0, "Integer": 0, "Boolean": 0}
    for v in variables:
        attrs = {"name": v.name, "valueReference": str(counters[v.type]), "causality": v.causality,
                     "variability": v.variability}
        counters[v.type] += 1
        if v.initial:
            attrs["initial"] = v.initial
        if v.description:
            attrs["description"] = v.description
        el = ET.SubElement(mv, "ScalarVariable", attrs)
        tattrs = {}
        if v.unit:
            tattrs["unit"] = v.unit
        if v.derivative_of is not None:
            tattrs["derivative"] = str(v.derivative_of)
        if v.nominal is not None:
            tattrs["nominal"] = _num(v.nominal)
        if v.min is not None:
            tattrs["min"] = _num(v.min)
        if v.start is not None:
            tattrs["start"] = _num(v.start)
        ET.SubElement(el, v.type, tattrs)
    ms = ET.SubElement(root, "ModelStructure")
    index = {id(v): i + 1 for i, v in enumerate(variables)}
    outputs = [v for v in variables if v.kind == "output"]
    ders = [v for v in variables if v.kind == "derivative"]
    el = ET.SubElement(ms, "Outputs")
    for v in outputs:
        a = {"index": str(index[id(v)])}
        if v.dependencies is not None:
            a["dependencies"] = " ".join(str(d) for d in v.dependencies)
        ET.SubElement(el, "Unknown", a)
    if ders:
        el = ET.SubElement(ms, "Derivatives")
        for v in ders:
            ET.SubElement(el, "Unknown", index=str(index[id(v)]))
    initial = [v for v in variables if v.kind in ("output", "derivative", "state_calculated")]
    el = ET.SubElement(ms, "InitialUnknowns")
    for v in sorted(initial, key=lambda v: index[id(v)]):
        ET.SubElement(el, "Unknown", index=str(index[id(v)]))
    ET.indent(root)
    body = ET.tostring(root, encoding="unicode")
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"activemount-fmu:{n_states}:{body}")) + "}"
    stamp = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    body = body.replace('guid="@GUID@"', f'guid="{guid}" generationDateAndTime="{stamp}"', 1)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + body + "\n", guid


def c_array(values, kind=float):
    """C initializer ``{...}`` of a sequence (doubles written to round-trip exactly)."""
    vals = list(values)
    if not vals:
        return "{0}"
    if kind is float:
        items = [repr(float(v)) for v in vals]
    elif kind is str:
        items = ['"' + str(v).replace("\\", "\\\\").replace('"', '\\"') + '"' for v in vals]
    else:
        items = [str(int(v)) for v in vals]
    lines, line = [], []
    for it in items:
        line.append(it)
        if len(line) == 6:
            lines.append(", ".join(line))
            line = []
    if line:
        lines.append(", ".join(line))
    return "{ \\\n    " + ", \\\n    ".join(lines) + " }"


def config_header(*, guid, variables, n_u, n_y, n_x, extra=""):
    """Text of ``am_config.h``: sizes, kinds and start values of the variables, plus model-specific lines."""
    reals = [v for v in variables if v.type == "Real"]
    ints = [v for v in variables if v.type == "Integer"]
    bools = [v for v in variables if v.type == "Boolean"]
    n_p = len(reals) - n_u - n_y - 2 * n_x
    states = [v for v in reals if v.kind in ("state", "state_calculated")]
    lines = [
        "/* Generated by activemount: the variables of this FMU (see am_model.h). */",
        "#ifndef AM_CONFIG_H", "#define AM_CONFIG_H", "",
        f'#define AM_GUID "{guid}"',
        f"#define AM_NU {n_u}", f"#define AM_NY {n_y}", f"#define AM_NX {n_x}", f"#define AM_NP {n_p}",
        f"#define AM_NI {len(ints)}", f"#define AM_NB {len(bools)}", "",
        f"#define AM_R_KIND {c_array([KINDS[v.kind] for v in reals], int)}",
        f"#define AM_R_START {c_array([0.0 if v.start is None else v.start for v in reals])}",
        f"#define AM_NOMINALS {c_array([1.0 if v.nominal is None else v.nominal for v in states])}",
    ]
    lines += [f"#define AM_I_KIND {c_array([KINDS[v.kind] for v in ints], int)}",
              f"#define AM_I_START {c_array([v.start for v in ints], int)}",
              f"#define AM_B_KIND {c_array([KINDS[v.kind] for v in bools], int)}",
              f"#define AM_B_START {c_array([1 if v.start else 0 for v in bools], int)}"]
    return "\n".join(lines) + "\n" + extra + "\n#endif\n"


def matrix_parameters(variables, matrices):
    """``variables`` with the state-space matrices appended as fixed parameters, the names checked unique.

    Parameters
    ----------
    variables : list of Variable
        The signals and states of the model, in FMU order.
    matrices : dict
        Matrix name (``"A"``, ``"B"``, ...) -> 2-D array; entry ``(i, j)`` becomes parameter ``A[i+1,j+1]``.

    Returns
    -------
    list of Variable
        ``variables`` and the parameters.

    Raises
    ------
    ParameterError
        When two signals or states share a name.
    """
    import numpy as np

    from ...errors import ParameterError

    vs = list(variables)
    for mat, M in matrices.items():
        for (i, j), val in np.ndenumerate(M):
            vs.append(Variable(f"{mat}[{i + 1},{j + 1}]", "fixed", start=float(val)))
    names = [v.name for v in vs]
    if len(set(names)) != len(names):
        dup = sorted({x for x in names if names.count(x) > 1})
        raise ParameterError(f"export: signal and state names must be unique in an FMU; repeated: {', '.join(dup)}")
    return vs
