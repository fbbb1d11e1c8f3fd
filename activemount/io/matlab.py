"""``export_mat``: a linear model's A, B, C, D, sample time and signal names in a MATLAB ``.mat`` file.

In MATLAB (Control System Toolbox)::

    s = load('mount_D.mat');
    G = ss(s.A, s.B, s.C, s.D, s.Ts, 'InputName', s.InputName, 'OutputName', s.OutputName, ...
           'StateName', s.StateName, 'InputUnit', s.InputUnit, 'OutputUnit', s.OutputUnit);

``Ts`` is the sample time in seconds as MATLAB's ``ss`` takes it: 0 for a
continuous-time model, the sample period of a discrete-time controller
(``x[k+1] = A x[k] + B y[k]``, ``u[k] = C x[k] + D y[k]``).

Names and units are cell arrays of character vectors (an empty unit is a
dimensionless or unknown one); ``description`` and ``generator`` say what the
model is and which activemount wrote it.
"""

from __future__ import annotations

__all__ = ["MAT_FIELDS", "export_mat"]

#: Variables of every ``.mat`` file written by :func:`export_mat`.
MAT_FIELDS = ("A", "B", "C", "D", "Ts", "InputName", "OutputName", "StateName", "InputUnit", "OutputUnit", "StateUnit",
              "description", "generator")


def export_mat(model, path, *, amplitude_mm=None, regime="low", name=None):
    """Write a linear model to a MATLAB ``.mat`` file (format 5, readable by MATLAB and Octave).

    Parameters
    ----------
    model : str, path or object
        Any linear model :func:`activemount.io.exports.exportable` accepts,
        continuous time (``Ts = 0``) or a discrete-time controller (``Ts`` its
        sample period); the nonlinear mount has no state space: export its
        ``quasi_linear()`` model instead.
    path : str or Path
        Output file ending in ``.mat``; its folder must exist.
    amplitude_mm, regime, name
        As for :func:`~activemount.io.fmu.export_fmu`.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    import numpy as np
    import scipy.io

    from ..errors import ParameterError
    from .exports import exportable, package_version, signal_unit
    from .files import atomic_output
    from .fmu.build import check_output_path

    out = check_output_path(path, ".mat")
    spec = exportable(model, amplitude_mm=amplitude_mm, regime=regime, name=name)
    if spec.kind not in ("linear", "discrete"):
        raise ParameterError(f"export_mat: {spec.description} has no state space; a .mat file holds a linear "
                             "model (export the mount's quasi_linear() model, or the nonlinear one as an FMU)")
    sys = spec.system
    n, m, p = sys.nstates, sys.ninputs, sys.noutputs
    ts = 0.0
    description = spec.description
    if spec.kind == "discrete":
        from .exports import discrete_matrices

        ts = discrete_matrices(sys, "export_mat")[4]
        description = (f"{description}; difference equations x[k+1] = A x[k] + B y[k], u[k] = C x[k] + D y[k] "
                       f"with y the inputs (InputName) and u the outputs (OutputName), sample time Ts = {ts!r} s")

    def cell(items):
        arr = np.empty((len(items), 1), dtype=object)
        for i, s in enumerate(items):
            arr[i, 0] = str(s)
        return arr

    def units(names):
        return cell([signal_unit(s, spec.element) or "" for s in names])

    data = {
        "A": np.asarray(sys.A, float).reshape(n, n), "B": np.asarray(sys.B, float).reshape(n, m),
        "C": np.asarray(sys.C, float).reshape(p, n), "D": np.asarray(sys.D, float).reshape(p, m), "Ts": ts,
        "InputName": cell(sys.input_labels), "OutputName": cell(sys.output_labels), "StateName": cell(sys.state_labels),
        "InputUnit": units(sys.input_labels), "OutputUnit": units(sys.output_labels),
        "StateUnit": units(sys.state_labels),
        "description": description, "generator": f"activemount {package_version()}"}
    # Written beside the output and renamed onto it (no half-written file; the mode of any new file).
    with atomic_output(out) as tmp:
        scipy.io.savemat(str(tmp), data, format="5", oned_as="column")
    return out
