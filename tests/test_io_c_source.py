"""C99 export of a discrete controller: compiled with gcc in strict C99, it reproduces the difference equations.

A driver written here feeds a step and a random sequence (as hexadecimal floating literals, so the inputs reach
the C code exactly) and prints the outputs in hexadecimal; the reference is the numpy recursion
(:func:`helpers.discrete_response`).  ``nm`` shows what the object file needs and holds: no undefined symbol
(no malloc, no libm, no libc at all) and no writable data (no globals but the const matrices).
"""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from activemount.errors import ParameterError
from activemount.io.c_source import export_c

from helpers import REPO, discrete_controllers, discrete_response, discrete_test_inputs, peak_rel_err

CC = shutil.which("gcc") or shutil.which("cc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (gcc or cc) on PATH to compile the exported C code")
KEYS = ["sdof-zoh", "sdof-tustin", "mimo", "static"]
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]

#: double: the same sums as numpy's in another order; per dot product ~(n + m) eps, carried for the memory of the
#: recursion (550 samples for the slowest pole, radius 0.9982): ~7e-13 of the peak at worst.  Measured below 1e-14.
EXACT_DOUBLE = 1e-12


def _run(cmd, cwd):
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=60, check=False)
    assert res.returncode == 0, f"{' '.join(map(str, cmd))}: {res.stdout}{res.stderr}"
    return res.stdout


def _driver(prefix, header, U, x0=None):
    """A C program that steps the controller over the inputs ``U`` (from ``x0``) and prints each output."""
    rows = ",\n".join("{" + ", ".join(float(v).hex() for v in col) + "}" for col in U.T)
    init = "0"
    lines = [f'#include <stdio.h>\n#include "{header}"\n',
             f"static const {prefix}_real y_in[{U.shape[1]}][{U.shape[0]}] = {{\n{rows}\n}};"]
    if x0 is not None:
        lines.append(f"static const {prefix}_real x0[{len(x0)}] = {{{', '.join(float(v).hex() for v in x0)}}};")
        init = "x0"
    lines.append(f"""
int main(void) {{
    {prefix}_state s;
    {prefix}_real u[{prefix.upper()}_N_OUTPUTS];
    int k, i;
    {prefix}_init(&s, {init});
    for (k = 0; k < {U.shape[1]}; k++) {{
        {prefix}_step(&s, y_in[k], u);
        for (i = 0; i < {prefix.upper()}_N_OUTPUTS; i++) printf("%a ", (double)u[i]);
        printf("\\n");
    }}
    return 0;
}}
""")
    return "\n".join(lines)


def _compile_and_run(folder, K, precision, U, x0=None):
    """Export, compile (strict C99, no libm), check the object file's symbols, run; the outputs as columns."""
    res = export_c(K, folder / "controller.c", precision=precision, name="ctl")
    _run([CC, *FLAGS, "-c", "controller.c", "-o", "controller.o"], folder)
    undefined = _run(["nm", "-u", "controller.o"], folder).split()
    assert undefined == [], f"the controller calls {undefined}"
    kinds = {line.split()[-2] for line in _run(["nm", "controller.o"], folder).splitlines() if line.strip()}
    assert kinds <= {"T", "r", "R", "t"}, f"symbol kinds {kinds}: writable data or common symbols"
    (folder / "driver.c").write_text(_driver("ctl", res.header.name, U, x0))
    _run([CC, *FLAGS, "driver.c", "controller.o", "-o", "driver"], folder)
    out = _run([str(folder / "driver")], folder)
    return np.array([[float.fromhex(v) for v in line.split()] for line in out.splitlines()]).T, res


def float_bound(K, U, Y_ref, X_ref):
    """Forward error bound, relative to each output's peak, of the recursion evaluated in float.

    Each step forms dot products of n + m terms from entries rounded to float (A, B, C, D and the inputs:
    relative u = 2^-24 each), so a state update errs by at most gamma (|A| |x[k]| + |B| |y[k]|) and an output by
    gamma (|C| |x[k]| + |D| |y[k]|), gamma = (n + m + 2) u / (1 - (n + m + 2) u) (Higham 2002, section 3.1,
    with the two roundings of the data).  A state error made at sample j reaches the output at k through
    C A^(k-j-1): the output error is at most sum_j ||C A^j||_inf times the largest state-update error, plus the
    output's own.  That sum is the recursion's growth (550-sample memory for the sampled single-DOF controller).
    """
    n, m, p = K.nstates, K.ninputs, K.noutputs
    A, B = np.abs(np.asarray(K.A).reshape(n, n)), np.abs(np.asarray(K.B).reshape(n, m))
    C, D = np.abs(np.asarray(K.C).reshape(p, n)), np.abs(np.asarray(K.D).reshape(p, m))
    u = np.finfo(np.float32).eps / 2
    gamma = (n + m + 2) * u / (1 - (n + m + 2) * u)
    Ua, Xa = np.abs(U), np.abs(X_ref)
    growth, P = 0.0, np.asarray(K.C).reshape(p, n)
    Ad = np.asarray(K.A).reshape(n, n)
    for _ in range(U.shape[1]):
        growth += np.max(np.sum(np.abs(P), axis=1)) if n else 0.0
        P = P @ Ad
    state_err = np.max(A @ Xa + B @ Ua) if n else 0.0
    output_err = np.max(C @ Xa + D @ Ua, axis=1)
    return float(np.max((gamma * (growth * state_err + output_err)) / np.max(np.abs(Y_ref), axis=1)))


@needs_cc
@pytest.mark.parametrize("key", KEYS)
def test_double_c_code_reproduces_the_difference_equations(tmp_path, key):
    K = discrete_controllers()[key]
    for signal, U in discrete_test_inputs(K).items():
        folder = tmp_path / signal
        folder.mkdir()
        Y, _ = _compile_and_run(folder, K, "double", U)
        Y_ref, _ = discrete_response(K, U)
        assert peak_rel_err(Y, Y_ref) < EXACT_DOUBLE, signal


@needs_cc
@pytest.mark.parametrize("key", KEYS)
def test_float_c_code_is_within_the_rounding_bound_of_float(tmp_path, key):
    K = discrete_controllers()[key]
    U = discrete_test_inputs(K)["random"]
    U32 = U.astype(np.float32).astype(float)  # what the driver's float literals hold; the reference uses U
    Y, _ = _compile_and_run(tmp_path, K, "float", U32)
    Y_ref, X_ref = discrete_response(K, U)
    bound = float_bound(K, U, Y_ref, X_ref)
    err = peak_rel_err(Y, Y_ref)
    # The bound is float's unit round-off times the recursion's growth (float_bound); it is a worst case that
    # ordinary rounding stays well inside, and a wrong matrix entry or a lost feedthrough is O(1).
    assert err < bound, (err, bound)
    assert bound < 1e-2, bound  # the bound itself is meaningful: float is good enough for these controllers


@needs_cc
def test_c_code_starts_from_a_given_state(tmp_path):
    K = discrete_controllers()["mimo"]
    x0 = np.array([1.0, -2.0, 0.5, 3.0])
    U = np.zeros((2, 60))
    Y, _ = _compile_and_run(tmp_path, K, "double", U, x0=x0)
    # the free response C A^k x0: the same sums as numpy's, EXACT_DOUBLE as above
    assert peak_rel_err(Y, discrete_response(K, U, x0=x0)[0]) < EXACT_DOUBLE


def test_header_names_signals_units_and_the_sample_rate(tmp_path):
    K = discrete_controllers()["mimo"]
    res = export_c(K, tmp_path / "mimo.c", precision="float")
    h, c = res.header.read_text(), res.source.read_text()
    assert res.header == tmp_path / "mimo.h" and '#include "mimo.h"' in c
    assert "#define MIMO_DT_S 0.0002" in h and "#define MIMO_SAMPLE_RATE_HZ 5000.0" in h
    assert "y[0]  engine_Fr [N]" in h and "u[1]  front_u [m]" in h
    assert "#define MIMO_IN_front_Fr 1" in h and "typedef float mimo_real;" in h
    assert "malloc" not in c and "#include <" not in c
    # 9 significant digits per float literal: every entry reads back as the float nearest the double
    matrices = c.split("void mimo_init")[0]
    lits = [t for t in matrices.replace(",", " ").replace("{", " ").replace("}", " ").replace(";", " ").split()
            if t.endswith("f") and t[0] in "-0123456789"]
    assert len(lits) == K.nstates ** 2 + K.nstates * 4 + 4
    values = np.concatenate([np.ravel(getattr(K, k)) for k in "ABCD"])
    assert np.array_equal(np.array([np.float32(t[:-1]) for t in lits]), values.astype(np.float32))


def test_double_literals_round_trip(tmp_path):
    K = discrete_controllers()["sdof-tustin"]
    c = export_c(K, tmp_path / "k.c").source.read_text()
    body = c.split("= {", 1)[1]
    lits = [t for t in body.replace(",", " ").replace("{", " ").replace("}", " ").replace(";", " ").split()
            if t[0] in "-0123456789" and ("." in t or "e" in t)]
    values = np.concatenate([np.ravel(getattr(K, k)) for k in "ABCD"])
    assert np.array_equal(np.array([float(t) for t in lits[:values.size]]), values)


@pytest.mark.parametrize("kw, match", [
    ({"precision": "half"}, r"'precision' = 'half' must be one of double, float"),
    ({"name": "2fast"}, r"'name' = '2fast' must be a C identifier"),
    ({"name": "static"}, r"not a C keyword"),
], ids=["precision", "name-digit", "name-keyword"])
def test_bad_arguments_are_refused(tmp_path, kw, match):
    with pytest.raises(ParameterError, match=match):
        export_c(discrete_controllers()["mimo"], tmp_path / "k.c", **kw)
    assert list(tmp_path.iterdir()) == []


def test_continuous_controller_and_float_overflow_are_refused(tmp_path):
    import control

    with pytest.raises(ParameterError, match=r"sample period dt > 0"):
        export_c(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], inputs=["F_T"], outputs=["u"]), tmp_path / "k.c")
    big = control.ss([[0.5]], [[1e39]], [[1.0]], [[0.0]], 1e-3, inputs=["F_T"], outputs=["u"])
    with pytest.raises(ParameterError, match=r"B\[0\]\[0\] = 1e\+39 overflows float"):
        export_c(big, tmp_path / "k.c", precision="float")
    with pytest.raises(ParameterError, match=r"must end in \.c"):
        export_c(big, tmp_path / "k.txt")
    assert list(tmp_path.iterdir()) == []


@needs_cc
@pytest.mark.slow
def test_the_shipped_implementation_exported_as_c_reproduces_its_step_response(tmp_path):
    # the discrete controller the shipped 2-DOF design runs as (2 kHz, one sample of delay): a 100 N m torque
    # step on the reference and a 10 N step on the force, the C code against the state space's recursion
    from activemount.io.design import run_design

    K = run_design(REPO / "designs" / "powertrain_h2_2dof.toml", robustness=False).implementation
    assert K.dt == 0.5e-3 and K.nstates <= 12
    U = np.zeros((K.ninputs, 400))
    U[list(K.input_labels).index("T"), 5:] = 100.0
    U[list(K.input_labels).index("engine_Fr"), 50:] = 10.0
    Y, _ = _compile_and_run(tmp_path, K, "double", U)
    Y_ref, _ = discrete_response(K, U)
    assert peak_rel_err(Y, Y_ref) < EXACT_DOUBLE
