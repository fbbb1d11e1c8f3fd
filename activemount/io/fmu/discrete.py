"""Variables and C configuration of the co-simulation FMU of a discrete-time controller.

The controller ``u = K y`` of a design, sampled with period ``dt``:
``u[k] = C x[k] + D y[k]``, ``x[k+1] = A x[k] + B y[k]`` (``csrc/am_discrete.c``).
The FMU's inputs are the measured signals ``y``, its outputs the commands
``u`` (variability discrete: they change at communication points only), its
states the controller's (variability discrete, initial exact: a master may set
the initial state before initialization ends) and its fixed parameters the
matrix entries.  It has no model-exchange interface: a sampled system has no
derivatives for an integrator, and its state changes at sample instants only,
which co-simulation with one communication step per sample expresses exactly.
"""

from __future__ import annotations

import re

from .description import Variable, config_header, matrix_parameters

# Internal to the FMU writer (activemount.io.fmu.export_fmu is the public entry point).
__all__ = []

#: C files of a discrete-controller FMU (the generated am_config.h besides).
DISCRETE_SOURCES = ("am_fmi2.c", "am_discrete.c")

#: A state name kept in the FMU when it has this form (an identifier, optionally with one index); others
#: become ``controller_<i>``.
_STATE_NAME = re.compile(r"[A-Za-z_]\w*(\[\d+\])?")


def state_names(sys):
    """The controller's state names as FMU variables: its own when all are usable and unique, else ``controller_<i>``.

    Parameters
    ----------
    sys : control.StateSpace

    Returns
    -------
    list of str
    """
    names = list(sys.state_labels)
    if len(set(names)) == len(names) and all(_STATE_NAME.fullmatch(s) for s in names):
        return names
    return [f"controller_{i}" for i in range(sys.nstates)]


def discrete_variables(spec):
    """FMI variables of a discrete controller: inputs, outputs, states, matrix entries."""
    from ..exports import discrete_matrices, signal_description, signal_unit

    sys = spec.system
    A, B, C, D, _dt = discrete_matrices(sys, "export_fmu")
    ins, outs, states = list(sys.input_labels), list(sys.output_labels), state_names(sys)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    vs = []
    for s in ins:
        text = signal_description(s) or "controller input"
        vs.append(Variable(s, "input", start=0.0, unit=signal_unit(s),
                           description=f"{text} (measured signal, sampled at each communication point)"))
    first_state = m + p + 1
    for i, s in enumerate(outs):
        deps = [first_state + j for j in range(n) if C[i, j] != 0.0] + [1 + k for k in range(m) if D[i, k] != 0.0]
        text = signal_description(s) or "controller output"
        vs.append(Variable(s, "output", unit=signal_unit(s), description=f"{text} (held over the sample period)",
                           dependencies=sorted(deps), discrete=True))
    for j, s in enumerate(states):
        vs.append(Variable(s, "discrete_state", start=0.0, description=f"controller state {j} (x[k], discrete)"))
    return matrix_parameters(vs, dict(A=A, B=B, C=C, D=D))


def discrete_sources(spec, variables, guid, step_size_s):
    """``{file name: text}`` of the generated ``am_config.h`` (no continuous states; the discrete ones lead the
    parameters)."""
    sys = spec.system
    extra = ["#define AM_COSIMULATION_ONLY 1", f"#define AM_NXD {sys.nstates}", f"#define AM_DT {step_size_s!r}"]
    return {"am_config.h": config_header(guid=guid, variables=variables, n_u=sys.ninputs, n_y=sys.noutputs, n_x=0,
                                         extra="\n".join(extra) + "\n")}
