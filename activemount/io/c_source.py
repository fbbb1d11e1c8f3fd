"""``export_c``: plain C99 source of a discrete-time controller's difference equations.

The controller ``u = K y`` sampled with period ``dt`` (a ``control.StateSpace``
with ``dt > 0``, inputs the measured signals ``y``, outputs the commands ``u``)
is written as a header and a source file with the same stem::

    controller.h    sizes, dt and the sample rate, signal indices, the state type, two functions
    controller.c    the matrices as const arrays, the two functions

For a name ``k`` (the prefix of every identifier)::

    k_state s;
    k_init(&s, NULL);            /* zero state; or k_init(&s, x0) from a given state */
    each sample:  k_step(&s, y, u);   /* u[k] = C x[k] + D y[k], then x[k+1] = A x[k] + B y[k] */

``k_step`` takes the inputs of sample ``k`` and writes the outputs of the same
sample (the direct feedthrough ``D`` included), then advances the state: the
order in which a real-time loop reads its sensors, writes its actuators and
waits for the next sample.  The code allocates nothing, keeps no state outside
the caller's ``k_state``, has no globals but the const matrices, calls no
library function (no libm) and is C99 without extensions.  Arithmetic is in
``double`` or in ``float`` (``precision``); the matrices are written with 17
significant digits for double and 9 for float, enough to round-trip the binary
value of each (IEEE Std 754-2008: IEEE 2008).
"""

from __future__ import annotations

import dataclasses
import re
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ParameterError

__all__ = ["PRECISIONS", "CExport", "export_c"]

#: Arithmetic types of the generated code, and the significant digits that round-trip each (IEEE 754
#: binary64: 17, binary32: 9).
PRECISIONS = {"double": 17, "float": 9}

_C_KEYWORDS = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline int long "
    "register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while "
    "_Bool _Complex _Imaginary".split())


@dataclass(frozen=True)
class CExport:
    """What :func:`export_c` wrote."""

    source: Path
    """The ``.c`` file."""
    header: Path
    """The ``.h`` file beside it."""
    name: str
    """Prefix of the generated identifiers (``<name>_init``, ``<name>_step``, ``<name>_state``)."""
    precision: str
    """``"double"`` or ``"float"``."""
    dt_s: float
    """Sample period (s)."""
    n_states: int
    """Number of controller states."""
    inputs: list = field(default_factory=list)
    """``(name, unit)`` of each input (measured signal), in the order of ``y``."""
    outputs: list = field(default_factory=list)
    """``(name, unit)`` of each output (command), in the order of ``u``."""

    def to_dict(self):
        """JSON-ready summary.

        Returns
        -------
        dict
        """
        return {"source": str(self.source), "header": str(self.header), "name": self.name, "format": "c",
                "precision": self.precision, "dt_s": self.dt_s, "sample_rate_hz": 1.0 / self.dt_s,
                "n_states": self.n_states, "inputs": [list(x) for x in self.inputs],
                "outputs": [list(x) for x in self.outputs]}

    def summary(self):
        """What was written, in a few lines.

        Returns
        -------
        str
        """
        def sig(xs):
            return ", ".join(f"{n} [{u}]" if u else n for n, u in xs)
        return "\n".join([
            f"{self.source}, {self.header}: C99 difference equations in {self.precision}",
            f"  functions  {self.name}_init, {self.name}_step (state type {self.name}_state)",
            f"  inputs     {sig(self.inputs)}",
            f"  outputs    {sig(self.outputs)}",
            f"  states     {self.n_states}, sample period {self.dt_s:.17g} s ({1.0 / self.dt_s:.10g} Hz)",
        ])

    def __str__(self):
        return self.summary()


def _literal(value, precision, where, what):
    import numpy as np

    if precision == "float":
        largest = float(np.finfo(np.float32).max)
        if abs(float(value)) > largest:
            raise ParameterError(f"{where}: {what} = {float(value)!r} overflows float (largest {largest:.9g}); "
                                 "export in double precision")
        text = format(float(np.float32(value)), ".9g")
    else:
        text = format(float(value), ".17g")
    if not re.search(r"[.eEn]", text):  # an integer-looking literal: make it floating (inf/nan cannot occur)
        text += ".0"
    return text + ("f" if precision == "float" else "")


def _matrix(prefix, key, M, precision, where):
    rows = []
    for i, row in enumerate(M):
        items = [_literal(v, precision, where, f"{key}[{i}][{j}]") for j, v in enumerate(row)]
        lines, line = [], []
        for it in items:
            line.append(it)
            if len(line) == 4:
                lines.append(", ".join(line))
                line = []
        if line:
            lines.append(", ".join(line))
        rows.append("    {" + ",\n     ".join(lines) + "}")
    return f"static const {prefix}_real {prefix}_{key}[{M.shape[0]}][{M.shape[1]}] = {{\n" + ",\n".join(rows) + "\n};"


def _signal_lines(names, what, letter):
    from .exports import signal_description, signal_unit

    out = []
    for i, s in enumerate(names):
        unit = signal_unit(s)
        text = signal_description(s) or what
        out.append(f" *   {letter}[{i}]  {s}" + (f" [{unit}]" if unit else "") + f": {text}")
    return out


def _index_macros(upper, names, kind):
    lines, seen = [], set()
    for i, s in enumerate(names):
        ident = re.sub(r"[^A-Za-z0-9_]", "_", s)
        if ident in seen:
            continue
        seen.add(ident)
        lines.append(f"#define {upper}_{kind}_{ident} {i}")
    return lines


def _c_name(name, where):
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) or name in _C_KEYWORDS:
        raise ParameterError(f"{where}: parameter 'name' = {name!r} must be a C identifier (letters, digits, "
                             "underscores, not starting with a digit, not a C keyword): it prefixes the generated "
                             "functions and types")
    if len(name) > 40:
        raise ParameterError(f"{where}: parameter 'name' = {name!r} is {len(name)} characters long; give at most 40 "
                             "(C99 guarantees 31 significant characters of external names; with the suffixes _init "
                             "and _step the name stays readable)")
    return name


def header_text(prefix, spec, A, B, C, D, dt, precision, version, header_name):
    """Text of the header (see the module docstring)."""
    upper = prefix.upper()
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    sys = spec.system
    lines = [
        f"/* {header_name}: discrete-time controller, C99, generated by activemount {version}.",
        " *",
        *(f" * {line}" for line in textwrap.wrap(spec.description.replace("*/", "* /"), 100)),
        " *",
        f" * Difference equations with sample period {dt:.17g} s ({1.0 / dt:.10g} Hz), once per sample k:",
        " *     u[k]   = C x[k] + D y[k]     outputs of sample k from its inputs (direct feedthrough D)",
        " *     x[k+1] = A x[k] + B y[k]     the state for the next sample",
        f" * {prefix}_step does both, in this order.  Arithmetic in {precision}.",
        " *",
        " * Inputs y (the measured signals, sampled at t_k):",
        *_signal_lines(list(sys.input_labels), "controller input", "y"),
        " * Outputs u (the commands, held until the next sample):",
        *_signal_lines(list(sys.output_labels), "controller output", "u"),
        " *",
        " * No allocation, no global state (the caller owns the state), no library calls.",
        " */",
        f"#ifndef {upper}_H",
        f"#define {upper}_H",
        "",
        f"#define {upper}_N_STATES {n}",
        f"#define {upper}_N_INPUTS {m}",
        f"#define {upper}_N_OUTPUTS {p}",
        "/* sample period (s) and sample rate (Hz) the matrices hold for */",
        f"#define {upper}_DT_S {float(dt)!r}",
        f"#define {upper}_SAMPLE_RATE_HZ {1.0 / float(dt)!r}",
        "",
        "/* index of each signal in y (inputs) and u (outputs) */",
        *_index_macros(upper, list(sys.input_labels), "IN"),
        *_index_macros(upper, list(sys.output_labels), "OUT"),
        "",
        f"typedef {precision} {prefix}_real;",
        "",
        "/* The controller's state x[k]"
        + (" (one unused element: the controller has no state, and C has no empty arrays)" if n == 0 else "")
        + ". */",
        f"typedef struct {{\n    {prefix}_real x[{max(n, 1)}];\n}} {prefix}_state;",
        "",
        f"/* Set the state to x0 ({upper}_N_STATES values), or to zero when x0 is a null pointer. */",
        f"void {prefix}_init({prefix}_state *state, const {prefix}_real *x0);",
        "",
        f"/* One sample: read y ({upper}_N_INPUTS values), write u ({upper}_N_OUTPUTS values) =",
        " * C x + D y, then advance the state to A x + B y.  y and u may not overlap. */",
        f"void {prefix}_step({prefix}_state *state, const {prefix}_real *y, {prefix}_real *u);",
        "",
        f"#endif /* {upper}_H */",
        "",
    ]
    return "\n".join(lines)


def source_text(prefix, spec, A, B, C, D, dt, precision, version, header_name, source_name):
    """Text of the source file (see the module docstring)."""
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    where = "export_c"
    mats = []
    for key, M, text in (("A", A, "state to next state"), ("B", B, "inputs to next state"),
                         ("C", C, "state to outputs"), ("D", D, "inputs to outputs (direct feedthrough)")):
        if M.size:
            mats += [f"/* {key}: {text}, {M.shape[0]} x {M.shape[1]} */", _matrix(prefix, key, M, precision, where),
                     ""]
    zero = "0.0f" if precision == "float" else "0.0"
    body = [
        f"/* {source_name}: discrete-time controller, C99, generated by activemount {version} (see {header_name}). */",
        f'#include "{header_name}"',
        "",
        *mats,
        f"void {prefix}_init({prefix}_state *state, const {prefix}_real *x0) {{",
        "    int i;",
        f"    for (i = 0; i < {max(n, 1)}; i++) state->x[i] = {zero};",
    ]
    if n:
        body += ["    if (x0)", f"        for (i = 0; i < {n}; i++) state->x[i] = x0[i];"]
    else:
        body += ["    (void)x0;"]
    body += ["}", "",
             f"void {prefix}_step({prefix}_state *state, const {prefix}_real *y, {prefix}_real *u) {{"]
    if n:
        body += [f"    {prefix}_real x_next[{n}];"]
    body += ["    int i, j;",
             "    /* u[k] = C x[k] + D y[k] */",
             f"    for (i = 0; i < {p}; i++) {{",
             f"        {prefix}_real s = {zero};"]
    if n:
        body += [f"        for (j = 0; j < {n}; j++) s += {prefix}_C[i][j] * state->x[j];"]
    body += [f"        for (j = 0; j < {m}; j++) s += {prefix}_D[i][j] * y[j];",
             "        u[i] = s;",
             "    }"]
    if n:
        body += ["    /* x[k+1] = A x[k] + B y[k] */",
                 f"    for (i = 0; i < {n}; i++) {{",
                 f"        {prefix}_real s = {zero};",
                 f"        for (j = 0; j < {n}; j++) s += {prefix}_A[i][j] * state->x[j];",
                 f"        for (j = 0; j < {m}; j++) s += {prefix}_B[i][j] * y[j];",
                 "        x_next[i] = s;",
                 "    }",
                 f"    for (i = 0; i < {n}; i++) state->x[i] = x_next[i];"]
    else:
        body += ["    (void)state;"]
    body += ["}", ""]
    return "\n".join(body)


def export_c(controller, path, *, precision="double", name=None, description=None):
    """Write a discrete-time controller as C99 source: ``<stem>.h`` and ``<stem>.c``.

    Parameters
    ----------
    controller : control.StateSpace
        Discrete time (``dt > 0``), inputs the measured signals ``y`` and
        outputs the commands ``u`` (the controller ``u = K y`` of a design).
    path : str or Path
        The source file, ending in ``.c``; the header is written beside it with
        the suffix ``.h``.  The folder must exist.
    precision : {"double", "float"}
        Arithmetic type of the generated code.
    name : str, optional
        C identifier prefixing the generated functions and types (default: the
        controller's name, else the file's stem).
    description : str, optional
        What the controller is, for the header's first comment (default: its
        name, sample period and signals).

    Returns
    -------
    CExport

    Raises
    ------
    ParameterError
        Not a discrete-time controller, a bad name or precision, a matrix entry
        beyond float's range (with ``precision="float"``), a bad output path.

    Examples
    --------
    >>> import pathlib, tempfile, control
    >>> K = control.ss([[0.5]], [[1.0]], [[0.2]], [[0.1]], dt=1e-3, inputs=["F_T"], outputs=["u"])
    >>> res = export_c(K, pathlib.Path(tempfile.mkdtemp()) / "k.c", name="k")
    >>> res.header.name, res.inputs, res.outputs
    ('k.h', [('F_T', 'N')], [('u', 'm')])
    """
    import control

    from .exports import discrete_matrices, exportable, package_version, signal_unit
    from .files import atomic_output
    from .fmu.build import check_output_path
    from .outputs import check_output_file

    if precision not in PRECISIONS:
        raise ParameterError(f"export_c: parameter 'precision' = {precision!r} must be one of "
                             f"{', '.join(PRECISIONS)}")
    if not isinstance(controller, control.StateSpace):
        raise ParameterError(f"export_c: the controller must be a discrete-time control.StateSpace, not "
                             f"{type(controller).__name__}")
    A, B, C, D, dt = discrete_matrices(controller, "export_c")
    source = check_output_path(path, ".c")
    check_output_file(source, "export_c: output")
    header = source.with_suffix(".h")
    check_output_file(header, "export_c: header")
    spec = exportable(controller, name=name)
    if description is not None:
        spec = dataclasses.replace(spec, description=" ".join(str(description).split()))
    prefix = _c_name(name if name is not None else (spec.name if spec.name != "controller" else source.stem),
                     "export_c")
    version = package_version()
    h_text = header_text(prefix, spec, A, B, C, D, dt, precision, version, header.name)
    c_text = source_text(prefix, spec, A, B, C, D, dt, precision, version, header.name, source.name)
    # Both written beside their destinations and renamed at the end: a failure leaves neither half-written.
    with atomic_output(header) as tmp_h, atomic_output(source) as tmp_c:
        tmp_h.write_text(h_text, encoding="utf-8")
        tmp_c.write_text(c_text, encoding="utf-8")
    ins, outs = list(controller.input_labels), list(controller.output_labels)
    return CExport(source=source, header=header, name=prefix, precision=precision, dt_s=dt,
                   n_states=A.shape[0], inputs=[(s, signal_unit(s)) for s in ins],
                   outputs=[(s, signal_unit(s)) for s in outs])
