"""Frequency responses of a mounting system, by two independent methods.

* ``method="statespace"``: the interconnected plant evaluated at ``j omega``
  (in modal form, :func:`statespace_response`).
* ``method="direct"``: direct inversion ``Q = [K(omega) + j omega C(omega) -
  omega^2 M]^-1 F`` with each element's ``k(omega), c(omega)`` at every
  frequency, batched over frequencies.

Both return :class:`control.FrequencyResponseData` with the plant's signal
names, so they can be compared entry by entry.
"""

from __future__ import annotations

import functools

import numpy as np
import scipy.linalg
import threadpoolctl

from ..errors import ParameterError
from ..mounts.elements import VoigtElement, as_f_hz
from ..validation import check_choice, check_size
from .assembly import element_outer_products, reaction_wrench
from .geometry import force_output_names, mount_transform
from .support import require_supported

__all__ = ["compute_frf", "direct_response", "statespace_response", "transmissibility", "frd_to_dict",
           "active_input_stiffness", "MODAL_COND_LIMIT", "MAX_FRF_POINTS", "MAX_FRF_BYTES", "FRF_CHUNK_POINTS"]


def active_input_stiffness(element, f_hz):
    """Force per unit actuator command at zero deflection, ``F_T / u`` (N/m), from the element block.

    Parameters
    ----------
    element : ActiveElement
        An element whose state-space block has the command input ``u`` (m).
    f_hz : array_like
        Frequencies, Hz.

    Returns
    -------
    ndarray, complex
        ``F_T / u`` at each frequency, N/m, the shape of ``f_hz``.
    """
    blk = element.statespace()
    iu = blk.input_labels.index("u")
    w = 2 * np.pi * np.asarray(f_hz, float)
    return np.asarray(blk(1j * w))[0, iu]


def _select(names, wanted, kind):
    if wanted is None:
        return list(range(len(names))), list(names)
    if isinstance(wanted, str):
        wanted = [wanted]
    idx = []
    for w in wanted:
        if w not in names:
            raise ParameterError(f"unknown {kind} {w!r}; available: {', '.join(names)}")
        idx.append(names.index(w))
    return idx, list(wanted)


def element_stiffness_matrix(elements, f_hz):
    """``K_e(j 2 pi f)`` of every element, shape (n_freq, n_elements); Voigt elements in one go."""
    f = np.asarray(f_hz, dtype=float)
    Ke = np.empty((f.size, len(elements)), dtype=complex)
    voigt = [j for j, e in enumerate(elements) if type(e) is VoigtElement]
    if voigt:
        k = np.array([elements[j].k for j in voigt])
        c = np.array([elements[j].c for j in voigt])
        Ke.real[:, voigt] = k
        Ke.imag[:, voigt] = np.outer(2 * np.pi * f, c)
    for j, e in enumerate(elements):
        if type(e) is not VoigtElement:
            Ke[:, j] = e.dynamic_stiffness(f)
    return Ke


def _output_recipe(system):
    """Rows of the linear map from Q to the motion and deflection outputs, and where forces go.

    Cached on the system: the outputs are ``lin @ Q`` (CG and base motions,
    deflections, mount-point motions) or element forces, reordered by ``order``.
    """
    cache = system.__dict__.setdefault("_frf_recipe", {})
    if "recipe" in cache:
        return cache["recipe"]
    n = system.ndof
    Gt = system.connectivity.T
    cg = system.powertrain.cg
    T = np.zeros((len(system.mounts), 3, n))
    T[:, :, :6] = mount_transform([m.position - cg for m in system.mounts])
    T = T.reshape(-1, n)  # mount-point rows, mount by mount, x, y, z
    # Each non-force output is one row of a linear map from Q; element forces come from the deflections.
    row_of = dict(dof=lambda s: np.eye(n)[s.index], deflection=lambda s: Gt[s.index], point=lambda s: T[s.index])
    signals = system.output_signals()
    linear = [s for s in signals if s.kind not in ("force", "monitor")]
    monitors = [s for s in signals if s.kind == "monitor"]
    lin = np.array([row_of[s.kind](s) for s in linear])
    nlin, ne = lin.shape[0], Gt.shape[0]
    # Rows: the linear outputs, then G^T again (deflections that make the forces).  Outputs index
    # the linear rows; forces come after them in the returned stack, then the monitored signals.
    lin_d = np.vstack([lin, Gt])
    position = {s.name: i for i, s in enumerate(linear)}
    position.update({s.name: nlin + ne + k for k, s in enumerate(monitors)})
    order = np.array([nlin + s.index if s.kind == "force" else position[s.name] for s in signals])
    outer = element_outer_products(Gt).reshape(Gt.shape[0], n * n)  # g_e g_e^T, flattened
    Kb, Cb = system._base_matrices()
    rows = [outer, system.mass_matrix().reshape(1, -1)]
    if Kb.any() or Cb.any():
        rows += [Kb.reshape(1, -1), Cb.reshape(1, -1)]
    cache["recipe"] = (lin_d, order, np.vstack(rows))
    return cache["recipe"]


@functools.lru_cache(maxsize=1)
def _blas_controller():
    return threadpoolctl.ThreadpoolController()


def direct_response(system, f_hz, inputs=None):
    """Direct-inversion responses of every output to the chosen inputs.

    Solves ``[sum_e g_e K_e(omega) g_e^T + j omega C_b + K_b - omega^2 M] Q = F``
    at every frequency in one batched solve, with each element's own
    frequency-dependent ``K_e(omega)`` (no state-space realization needed).
    BLAS runs single-threaded here: the matrices are too small for BLAS
    threads to pay for their synchronisation (docs/theory.md#numerics).

    Parameters
    ----------
    system : MountingSystem
        The system (rigid or compliant base).
    f_hz : array_like
        Frequencies, Hz, shape ``(n_freq,)``.
    inputs : list of str, optional
        Plant inputs: ``"T"`` (torque about the crank axis, N m) and the
        actuator commands ``"<mount>_u"`` (m); default all.

    Returns
    -------
    resp : ndarray, complex, shape (n_outputs, n_inputs, n_freq)
        Responses per unit input, ordered as :meth:`MountingSystem.output_names`
        (motions in m or rad, element forces in N, ...).
    input_names : list of str
        The inputs, in the order of the second axis.
    """
    with _blas_controller().limit(limits=1, user_api="blas"):
        return _direct_response(system, f_hz, inputs)


def _direct_response(system, f_hz, inputs=None):
    """Direct-inversion responses of every output to the chosen inputs.

    Solves ``[sum_e g_e K_e(omega) g_e^T + j omega C_b + K_b - omega^2 M] Q = F``
    at every frequency in one batched solve.

    Returns
    -------
    resp : ndarray, complex, shape (n_outputs, n_inputs, n_freq)
        Ordered as :meth:`MountingSystem.output_names`.
    input_names : list of str
    """
    f = as_f_hz(f_hz)
    w = 2 * np.pi * f
    nf = f.size
    G = system.connectivity  # (n, ne)
    n, ne = G.shape
    lin_d, order, mats = _output_recipe(system)
    # D(omega) = sum_j coef_j(omega) mats_j: the elements' K_e, then -omega^2 (M), 1 (K_b), j omega (C_b).
    coef = np.empty((nf, mats.shape[0]), dtype=complex)
    coef[:, :ne] = element_stiffness_matrix(system.elements, f)
    coef[:, ne] = -(w**2)
    if mats.shape[0] > ne + 1:
        coef[:, ne + 1] = 1.0
        coef[:, ne + 2] = 1j * w
    # One real product on the interleaved (re, im) layout builds every D(omega) in place:
    # complex gemm on these thin matrices is far slower than one real product on the interleaved layout.
    D = np.empty((nf, n, n), dtype=complex)
    np.matmul(coef.view(float), _interleave(mats), out=D.reshape(nf, n * n).view(float))
    for j, base in system.frf_bases:
        D[:, j:j + 3, j:j + 3] += base.at(f)

    iidx, inames = _select(system.input_names, inputs, "input")
    active = dict(system.active_inputs)
    nu = len(iidx)
    rhs = np.zeros((nf, n, nu), dtype=complex)
    Ku = None  # element force per unit command at zero deflection
    for j, name in enumerate(inames):
        if name == "T":
            rhs[:, :, j] = system.torque_vector()
        else:
            if Ku is None:
                Ku = np.zeros((ne, nu, nf), dtype=complex)
            e = active[name]
            Ku[e, j] = active_input_stiffness(system.elements[e], f)
            rhs[:, :, j] = -G[:, e][None, :] * Ku[e, j][:, None]
    Q = np.linalg.solve(D, rhs)  # (nf, n, nu)
    # Motions and deflections: one real product over all frequencies (batched tiny matmuls are slow).
    Qm = np.ascontiguousarray(Q.transpose(1, 2, 0)).view(float).reshape(n, -1)  # (n, nu * nf * 2)
    Y = (lin_d @ Qm).view(complex).reshape(-1, nu, nf)  # (nlin + ne, nu, nf)
    nlin = Y.shape[0] - ne
    monitors = _monitor_responses(system, f, Y[nlin:], inames)
    np.multiply(Y[nlin:], coef[:, :ne].T[:, None, :], out=Y[nlin:])  # deflections -> element forces
    if Ku is not None:
        Y[nlin:] += Ku
    if monitors is not None:
        Y = np.concatenate([Y, monitors])
    return np.take(Y, order, axis=0), inames


def _monitor_responses(system, f, deflection, inames):
    """Monitored signals of the elements from their deflections and commands (each element's own FRF).

    ``deflection`` is (n_elements, n_inputs, n_freq); returns (n_monitored, n_inputs, n_freq) or ``None``.
    """
    mon = system.monitors
    if not mon:
        return None
    command_of = {e: name for name, e in system.active_inputs}
    rows = []
    for e, _signals in mon:
        per_x, per_u = system.elements[e].monitor_frf(f)  # (n_signal, n_freq)
        resp = per_x[:, None, :] * deflection[e][None, :, :]
        if command_of.get(e) in inames:
            resp[:, inames.index(command_of[e]), :] += per_u
        rows.append(resp)
    return np.concatenate(rows)


@functools.lru_cache(maxsize=32)
def _interleave_cached(key, shape):
    mats = np.frombuffer(key, dtype=float).reshape(shape)
    m, k = mats.shape
    B = np.zeros((2 * m, 2 * k))
    B[0::2, 0::2] = mats  # real part of coef times mats -> real part
    B[1::2, 1::2] = mats  # imaginary part -> imaginary part
    return B


def _interleave(mats):
    """``kron(mats, I_2)``: maps interleaved complex coefficients to interleaved complex results."""
    return _interleave_cached(mats.tobytes(), mats.shape)


#: Most frequencies of one FRF call (a longer grid is refused: split the band into several calls).
MAX_FRF_POINTS = 200_000
#: Frequencies evaluated at once; a longer grid is computed block by block, so the work arrays stay small.
FRF_CHUNK_POINTS = 20_000
#: Largest FRF result of one call, bytes (outputs x inputs x frequencies complex values of 16 bytes).
MAX_FRF_BYTES = 512 * 2**20


def _check_frf_size(system, n_f, outputs, inputs):
    for arg, value in (("outputs", outputs), ("inputs", inputs)):
        ok = value is None or isinstance(value, str) or (
            isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value))
        if not ok:
            raise ParameterError(f"frf: parameter '{arg}' = {value!r:.60} violates the rule: a signal name or a "
                                 "non-empty list of signal names")
    n_out = len(system.output_names()) if outputs is None else len([outputs] if isinstance(outputs, str) else outputs)
    n_in = len(system.input_names) if inputs is None else len([inputs] if isinstance(inputs, str) else inputs)
    hint = "split the band into several calls, or ask for fewer outputs"
    check_size("frf", n_f, MAX_FRF_POINTS, unit="frequencies", limit_name="activemount.system.frf.MAX_FRF_POINTS",
               hint=hint)
    check_size(f"frf of {n_out} outputs x {n_in} inputs x {n_f} frequencies", 16.0 * n_out * n_in * n_f,
               MAX_FRF_BYTES, unit="bytes", limit_name="activemount.system.frf.MAX_FRF_BYTES", hint=hint)


def _chunked_frf(system, f, outputs, inputs, method):
    """``compute_frf`` block by block (:data:`FRF_CHUNK_POINTS` frequencies at a time), joined."""
    import control

    parts = [compute_frf(system, f[i:i + FRF_CHUNK_POINTS], outputs, inputs, method)
             for i in range(0, f.size, FRF_CHUNK_POINTS)]
    resp = np.concatenate([np.asarray(p.frdata) for p in parts], axis=2)
    return control.frd(resp, 2 * np.pi * f, inputs=list(parts[0].input_labels),
                       outputs=list(parts[0].output_labels), name=f"{system.control_name}_{method}")
#: Largest condition number of the (unit-column) eigenvector matrix for which the modal FRF is used.
MODAL_COND_LIMIT = 1e8


def _modal_form(system):
    """Eigendecomposition of the plant, kept on the (frozen) system: ``(lam, C V, V^-1 B, D, cond V)``.

    ``None`` entries for ``lam`` mean the eigenvector matrix is too ill-conditioned
    (above :data:`MODAL_COND_LIMIT`, e.g. a defective ``A``) for the modal sum.
    """
    cache = system.__dict__.setdefault("_frf_modal", {})
    if "modal" not in cache:
        P = system.plant()
        A, B, C, D = (np.asarray(X, float) for X in (P.A, P.B, P.C, P.D))
        if A.shape[0] == 0:
            cache["modal"] = (np.zeros(0, complex), np.zeros((C.shape[0], 0)), np.zeros((0, B.shape[1])), D, 1.0)
        else:
            # Diagonal similarity first (powers of 2, exact): the piezo mount's stiff stack left the
            # eigenvectors of the raw plant with cond V = 1.6e3, of the balanced one 5.
            Ab, (sc, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
            lam, V = np.linalg.eig(Ab)
            cond = float(np.linalg.cond(V))
            if not np.isfinite(cond) or cond > MODAL_COND_LIMIT:
                cache["modal"] = (None, None, None, D, cond)
            else:
                cache["modal"] = (lam, (C * sc[None, :]) @ V, np.linalg.solve(V, B / sc[:, None]), D, cond)
    return cache["modal"]


def statespace_response(system, w, outputs, inputs):
    """``C (j w I - A)^-1 B + D`` of the system's plant for the chosen output and input indices.

    Evaluated in modal form, ``H(s) = sum_k (C v_k)(w_k^T B) / (s - lambda_k) + D``
    with the eigendecomposition ``A = V diag(lambda) V^-1`` computed once per
    system (after a diagonal balancing of ``A``): one product per input over
    all frequencies instead of a solve per frequency.  Its rounding error
    grows with the condition number of ``V``.  Against the direct evaluation
    (python-control's, a solve per frequency) the shipped systems agree to
    about 1e-12 of each output/input pair's peak (tested to 1e-10); on a
    system with a piezo stack mount to 3e-9, which is the direct
    evaluation's own uncertainty there: it changes by 3e-9 when the same
    plant is merely rescaled, while the modal form agrees with the direct
    solve of the balanced plant to 3e-10 (tested to 1e-8).  When
    ``cond V`` exceeds :data:`MODAL_COND_LIMIT` (nearly defective ``A``), or
    a frequency falls on an eigenvalue, those responses are evaluated
    directly by python-control instead.

    Parameters
    ----------
    system : MountingSystem
        Its plant is evaluated (and its modal form kept on it).
    w : array_like
        Angular frequencies, rad/s.
    outputs, inputs : sequence of int
        Indices of the plant's outputs and inputs.

    Returns
    -------
    ndarray, complex, shape (n_outputs, n_inputs, n_freq)
    """
    w = np.asarray(w, float)
    outputs, inputs = list(outputs), list(inputs)
    lam, CV, VB, D, _cond = _modal_form(system)
    if lam is None:
        return _direct_statespace(system, w, outputs, inputs)
    s = 1j * w
    den = s[None, :] - lam[:, None]  # (n_states, n_freq)
    scale = max(float(np.max(np.abs(lam), initial=0.0)), 1.0)
    near = np.any(np.abs(den) <= 1e-12 * scale, axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        R = 1.0 / den
    CVo, VBi = CV[outputs], VB[:, inputs]
    H = np.empty((len(outputs), len(inputs), w.size), complex)
    for j in range(len(inputs)):
        H[:, j, :] = CVo @ (R * VBi[:, j][:, None])
    H += D[np.ix_(outputs, inputs)][:, :, None]
    if np.any(near):
        H[:, :, near] = _direct_statespace(system, w[near], outputs, inputs)
    return H


def _direct_statespace(system, w, outputs, inputs):
    """python-control's own evaluation of the plant (the reference of the modal form)."""
    P = system.plant()
    H = np.asarray(P(1j * w))
    if H.ndim == 2:
        H = H[:, :, None]
    return H[np.ix_(outputs, inputs, range(w.size))]


def compute_frf(system, f_hz, outputs=None, inputs=None, method="statespace"):
    """Frequency response of a mounting system.

    Parameters
    ----------
    system : MountingSystem
    f_hz : array_like
        Frequencies in Hz (>= 0).
    outputs, inputs : list of str, optional
        Signal names (default: all plant outputs; all inputs, i.e. ``T`` and
        the actuator commands).
    method : {"statespace", "direct"}

    Returns
    -------
    control.FrequencyResponseData
        Named inputs and outputs; ``omega`` in rad/s.

    Examples
    --------
    >>> import activemount as am
    >>> system = am.load_system(am.io.shipped_file("systems", "transverse_4mount.toml"))
    >>> frd = system.frf(np.linspace(1, 50, 50), outputs=["front_Fr"])
    >>> frd.frdata.shape            # (output, input, frequency)
    (1, 1, 50)
    """
    import control

    check_choice("method", method, ("statespace", "direct"))
    f = as_f_hz(f_hz)
    require_supported(system, "frf")  # a free body's response grows without bound towards 0 Hz
    _check_frf_size(system, f.size, outputs, inputs)
    if f.size > FRF_CHUNK_POINTS:
        return _chunked_frf(system, f, outputs, inputs, method)
    w = 2 * np.pi * f
    out_names = system.output_names()
    oidx, onames = _select(out_names, outputs, "output")
    if method == "statespace":
        P = system.plant()
        iidx, inames = _select(list(P.input_labels), inputs, "input")
        pidx = [P.output_labels.index(nm) for nm in onames]
        resp = statespace_response(system, w, pidx, iidx)
    else:
        full, inames = direct_response(system, f, inputs)
        resp = full if outputs is None else full[oidx]
    return control.frd(resp, w, inputs=inames, outputs=onames, name=f"{system.control_name}_{method}")


WRENCH_OUTPUTS = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")


def transmissibility(system, f_hz, method="direct"):
    """Total reaction wrench on the base per unit torque.

    The forces of all elements, summed into a force (``F_x, F_y, F_z``, N per
    N m of torque) and a moment about the CG (``M_x, M_y, M_z``, N m per N m,
    dimensionless), in the reference frame.  At 0 Hz the mounts react the whole
    torque: the moment along the crank axis is 1 and the force 0.

    Parameters
    ----------
    system : MountingSystem
        The system.
    f_hz : array_like
        Frequencies, Hz, shape ``(n_freq,)``.
    method : {"direct", "statespace"}
        How the element forces are computed (:func:`compute_frf`).

    Returns
    -------
    control.FrequencyResponseData
        Input ``T``; outputs ``F_x ... M_z``.
    """
    import control

    f = as_f_hz(f_hz)
    frd = compute_frf(system, f, outputs=force_output_names(system.mount_names), inputs=["T"], method=method)
    F = np.asarray(frd.frdata)[:, 0, :]  # (ne, nf)
    W = reaction_wrench(system.connectivity.T, F)
    return control.frd(W[:, None, :], 2 * np.pi * f, inputs=["T"], outputs=list(WRENCH_OUTPUTS),
                       name=f"{system.control_name}_transmissibility")


def frd_to_dict(frd):
    """JSON-ready dict of a FRD: ``f_hz``, then magnitude and phase (deg) per output/input pair.

    Parameters
    ----------
    frd : control.FrequencyResponseData
        Response with named inputs and outputs, ``omega`` in rad/s.

    Returns
    -------
    dict
        ``f_hz`` (list, Hz) and ``responses``: one dict per output/input pair
        with ``output``, ``input``, ``magnitude`` (the response's unit) and
        ``phase_deg`` lists.
    """
    H = np.asarray(frd.frdata)
    out = dict(f_hz=(np.asarray(frd.omega) / (2 * np.pi)).tolist(), responses=[])
    for i, on in enumerate(frd.output_labels):
        for j, inn in enumerate(frd.input_labels):
            out["responses"].append(dict(output=on, input=inn, magnitude=np.abs(H[i, j]).tolist(),
                                         phase_deg=np.degrees(np.angle(H[i, j])).tolist()))
    return out
