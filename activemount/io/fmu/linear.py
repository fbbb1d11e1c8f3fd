"""C sources and variables of the FMU of a linear state-space model.

Model exchange exports ``dx/dt = A x + B u``, ``y = C x + D u``.  Co-simulation
advances the exact solution for an input linear over the step,
``x(t + h) = Phi x + Gamma_0 u + Gamma_1 du`` (``du`` the input slope that a
master may set with ``fmi2SetRealInputDerivatives``, else 0: a held input),
with ``[Phi, Gamma_0, Gamma_1]`` the first block row of ``expm(M h)``,
``M = [[A, B, 0], [0, 0, I], [0, 0, 0]]``.  The matrices for the default step
are computed here with :func:`scipy.linalg.expm`; the FMU computes them for
any other step (and after ``A`` or ``B`` were set) with its own scaling and
squaring Pade exponential (``csrc/am_linear.c``).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .description import Variable, c_array, config_header, derivative_unit, matrix_parameters

# Internal to the FMU writer (activemount.io.fmu.export_fmu is the public entry point).
__all__ = []

#: C files of a linear FMU (the generated am_config.h besides).
LINEAR_SOURCES = ("am_fmi2.c", "am_linear.c")


def _abcd(sys):
    n, m, p = sys.nstates, sys.ninputs, sys.noutputs
    return (np.asarray(sys.A, float).reshape(n, n), np.asarray(sys.B, float).reshape(n, m),
            np.asarray(sys.C, float).reshape(p, n), np.asarray(sys.D, float).reshape(p, m))


def discretization(A, B, h):
    """``(Phi, Gamma_0, Gamma_1)`` of the exact step ``h`` (s) for an input linear in time.

    ``x(t + h) = Phi x(t) + Gamma_0 u(t) + Gamma_1 du`` for ``u(t + s) = u(t) + du s``.
    """
    n, m = B.shape
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n], M[:n, n:n + m], M[n:n + m, n + m:] = A, B, np.eye(m)
    E = scipy.linalg.expm(M * h)
    return E[:n, :n], E[:n, n:n + m], E[:n, n + m:]


#: Typical input amplitude by unit, for the states' nominal values: 1 mm, 1 mm at 16 Hz, 100 N m, 100 N.
TYPICAL_INPUT = {"m": 1e-3, "m/s": 0.1, "N.m": 100.0, "N": 100.0}


def state_nominals(A, B, input_scale=None, points=400):
    """Nominal magnitude of each state: its largest steady-state amplitude under a typical sinusoidal input.

    For every input ``j`` of typical amplitude ``s_j`` (:data:`TYPICAL_INPUT`
    by its unit, else 1) at every frequency of a grid that holds the
    eigenfrequencies of ``A``, ``|(j w I - A)^-1 B_j| s_j``; the largest over
    inputs and frequencies.  Integrators of model exchange take their absolute
    tolerances from these (FMI 2.0 ``nominal``).  A state without a finite,
    non-zero value (unstable ``A``, uncontrollable state) gets 1.
    """
    n, m = B.shape
    nominal = np.ones(n)
    if n == 0:
        return nominal
    lam = np.linalg.eigvals(A)
    if np.max(lam.real) >= 0:
        return nominal
    s = np.ones(m) if input_scale is None else np.asarray(input_scale, float)
    mags = np.abs(lam)
    w = np.unique(np.concatenate([[0.0], np.abs(lam.imag),
                                  np.geomspace(mags.min() / 10, mags.max() * 10, points)]))
    peak = np.zeros(n)
    eye = np.eye(n)
    for wk in w:
        X = np.linalg.solve(1j * wk * eye - A, B * s[None, :])
        peak = np.maximum(peak, np.max(np.abs(X), axis=1))
    ok = np.isfinite(peak) & (peak > 1e-300)
    nominal[ok] = peak[ok]
    return nominal


def linear_variables(spec):
    """FMI variables of a linear model: inputs, outputs, states, derivatives, matrix entries."""
    from ..exports import signal_description, signal_unit

    sys = spec.system
    A, B, C, D = _abcd(sys)
    el = spec.element
    ins, outs, states = list(sys.input_labels), list(sys.output_labels), list(sys.state_labels)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    nominal = state_nominals(A, B, [TYPICAL_INPUT.get(signal_unit(u, el), 1.0) for u in ins])
    vs = []
    for s in ins:
        text = signal_description(s, el)
        if s in spec.stroke_limits:
            text += f"; the actuator's stroke limit {spec.stroke_limits[s] * 1e3:g} mm is not enforced by this block"
        vs.append(Variable(s, "input", start=0.0, unit=signal_unit(s, el), description=text))
    first_state = m + p + 1
    for i, s in enumerate(outs):
        deps = [first_state + j for j in range(n) if C[i, j] != 0.0] + [1 + k for k in range(m) if D[i, k] != 0.0]
        vs.append(Variable(s, "output", unit=signal_unit(s, el), description=signal_description(s, el),
                           dependencies=sorted(deps)))
    for j, s in enumerate(states):
        vs.append(Variable(s, "state", start=0.0, unit=signal_unit(s, el), nominal=float(nominal[j]),
                           description=signal_description(s, el)))
    for j, s in enumerate(states):
        unit = signal_unit(s, el)
        vs.append(Variable(f"der({s})", "derivative", derivative_of=first_state + j,
                           unit=derivative_unit(unit, dimensionless=s.endswith("_scaled") or s.startswith(
                               "controller_")), description=f"time derivative of {s}"))
    return matrix_parameters(vs, dict(A=A, B=B, C=C, D=D))


def linear_sources(spec, variables, guid, step_size_s):
    """``{file name: text}`` of the generated ``am_config.h`` (the fixed C files are copied as they are)."""
    sys = spec.system
    A, B, C, _D = _abcd(sys)
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    extra = [f"#define AM_H_DEFAULT {step_size_s!r}"]
    if n:
        Phi, G0, G1 = discretization(A, B, step_size_s)
        extra += [f"#define AM_PHI_DEFAULT {c_array(Phi.ravel())}",
                  f"#define AM_G0_DEFAULT {c_array(G0.ravel())}",
                  f"#define AM_G1_DEFAULT {c_array(G1.ravel())}",
                  f"#define AM_AB_DEFAULT {c_array(np.concatenate([A.ravel(), B.ravel()]))}"]
    return {"am_config.h": config_header(guid=guid, variables=variables, n_u=m, n_y=p, n_x=n,
                                         extra="\n".join(extra) + "\n")}
