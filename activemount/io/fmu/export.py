"""``export_fmu``: an FMI 2.0 FMU of a mount block, the plant, a closed loop (model exchange and co-simulation)
or a discrete-time controller (co-simulation, one communication step per sample)."""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from pathlib import Path

from ...validation import check

__all__ = ["DEFAULT_STEP_SIZE_S", "DEFAULT_TOLERANCE", "FMU_ACCURACY", "FmuExport", "export_fmu"]

#: Default communication step of the exported FMUs (s); the linear FMUs carry their exact discretisation for it.
DEFAULT_STEP_SIZE_S = 1e-4

#: Accuracy the package states for its FMUs in an importer that integrates them (model exchange): the largest
#: error relative to each output's peak against the package's own response to the same input (docs/theory.md,
#: section 17.4), for the linear blocks, plants and closed loops and for the nonlinear mount.
FMU_ACCURACY = {"linear": 1e-6, "nonlinear": 1e-5}

#: Relative tolerance of the FMUs' default experiment (``DefaultExperiment tolerance``), which an importer's
#: integrator (fmpy's CVode in model exchange) and the nonlinear FMU's own co-simulation integrator use unless
#: told otherwise.  CVode's error, relative to the output's peak, measured at most 4e4 times its tolerance on
#: the shipped models under step and sine inputs held over 0.1 ms samples (the 6-DOF plant's step; the
#: nonlinear mount 3.3e4 on the unloading step): a tolerance of 1e-6 leaves the plant 1.2 % off.  The
#: tolerance meeting :data:`FMU_ACCURACY` is at most 1e-6 / 4e4 = 2.5e-11; 1e-11 gives 3e-7 (plant) and
#: 7e-7 (nonlinear).
DEFAULT_TOLERANCE = 1e-11


@dataclass(frozen=True)
class FmuExport:
    """What :func:`export_fmu` wrote."""

    path: Path
    """The ``.fmu`` file."""
    model_name: str
    """FMI model name (also the model identifier: the binary's and the sources' name)."""
    kind: str
    """``"linear"`` (state space), ``"discrete"`` (a sampled controller) or ``"nonlinear"`` (the nonlinear
    hydraulic mount)."""
    description: str
    """The model description stored in ``modelDescription.xml``."""
    guid: str
    """The FMU's GUID (a hash of its model description)."""
    inputs: list = field(default_factory=list)
    """``(name, unit)`` of each input."""
    outputs: list = field(default_factory=list)
    """``(name, unit)`` of each output."""
    n_states: int = 0
    """Number of continuous states."""
    n_parameters: int = 0
    """Number of parameters in ``modelDescription.xml`` (tunable or fixed)."""
    platform: str | None = None
    """Folder of the compiled binary (``linux64``, ...), ``None`` for a source-only FMU."""
    step_size_s: float = DEFAULT_STEP_SIZE_S
    """Default communication step (s) of the default experiment; a discrete controller's sample period, the
    only step it accepts."""

    @property
    def interfaces(self):
        """FMI interfaces of the FMU: ``["CoSimulation"]`` for a discrete controller, else both."""
        return ["CoSimulation"] if self.kind == "discrete" else ["ModelExchange", "CoSimulation"]

    def to_dict(self):
        """JSON-ready summary."""
        return {"path": str(self.path), "model_name": self.model_name, "kind": self.kind,
                "description": self.description, "guid": self.guid,
                "inputs": [list(x) for x in self.inputs], "outputs": [list(x) for x in self.outputs],
                "n_states": self.n_states, "n_parameters": self.n_parameters, "platform": self.platform,
                "step_size_s": self.step_size_s, "fmi_version": "2.0", "interfaces": self.interfaces}

    def summary(self):
        """What was written, in a few lines."""
        def sig(xs):
            return ", ".join(f"{n} [{u}]" if u else n for n, u in xs)
        binary = f"binary for {self.platform}" if self.platform else "source only (no binary)"
        if self.kind == "discrete":
            interfaces = "co-simulation (discrete controller, one communication step = one sample)"
            step = f"sample period {self.step_size_s:.17g} s ({1.0 / self.step_size_s:.10g} Hz)"
        else:
            interfaces, step = "model exchange + co-simulation", f"default step {self.step_size_s:g} s"
        return "\n".join([
            f"{self.path}: FMI 2.0 {interfaces}, {binary}",
            f"  model      {self.model_name}: {self.description}",
            f"  inputs     {sig(self.inputs)}",
            (f"  outputs    {sig(self.outputs) if len(self.outputs) <= 12 else sig(self.outputs[:12]) + ', ...'}"
            f" ({len(self.outputs)})"),
            f"  states     {self.n_states}, parameters {self.n_parameters}, {step}",
        ])

    def __str__(self):
        return self.summary()


def _documentation(spec, variables, step_size_s):
    rows = "\n".join(f"<tr><td>{html.escape(v.name)}</td><td>{v.causality}</td><td>{v.unit or ''}</td>"
                     f"<td>{html.escape(v.description)}</td></tr>" for v in variables
                     if v.kind in ("input", "output") or (v.causality == "parameter" and v.name[:2] not in (
                         "A[", "B[", "C[", "D[")))
    if spec.kind == "discrete":
        method = ("Co-simulation only, one communication step = one sample period "
                  f"{step_size_s:.17g} s: at each communication point t_k the master sets the inputs y[k] and "
                  "reads the outputs u[k] = C x[k] + D y[k]; fmi2DoStep(t_k, dt) advances the state "
                  "x[k+1] = A x[k] + B y[k] with the inputs held over the step.  Another step size is refused.  "
                  "Until the master sets new inputs, the outputs read after a step are C x[k+1] + D y[k].")
    elif spec.kind == "linear":
        method = ("Model exchange: dx/dt = A x + B u, y = C x + D u.  Co-simulation: the exact solution for an "
                  "input held over the step, or linear over it when the master sets input derivatives "
                  f"(matrices for the default step {step_size_s:g} s computed at export, others in the FMU).")
    else:
        method = ("Model exchange: the nonlinear right-hand side.  Co-simulation: adaptive Dormand-Prince 5(4) "
                  "with error control on the scaled states (parameters integrator_rtol, integrator_atol).  The "
                  "model starts at its static equilibrium at the initial input x.")
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{html.escape(spec.name)}</title></head>"
            f"<body><h1>{html.escape(spec.name)}</h1><p>{html.escape(spec.description)}</p><p>{method}</p>"
            f"<table><tr><th>name</th><th>causality</th><th>unit</th><th>description</th></tr>\n{rows}\n</table>"
            "<p>Exported by activemount; equations in its docs/theory.md.</p></body></html>\n")


def export_fmu(model, path, *, amplitude_mm=None, regime="low", name=None, step_size_s=None,
               compile=True, timeout_s=600.0):
    """Export a model as an FMI 2.0 FMU for model exchange and co-simulation (a discrete controller: co-simulation).

    A discrete-time ``control.StateSpace`` (``dt > 0``, a sampled controller
    ``u = K y``) becomes a co-simulation FMU whose communication step is its
    sample period: at each communication point the master sets the inputs
    ``y[k]`` and reads ``u[k] = C x[k] + D y[k]``; ``fmi2DoStep`` advances
    ``x[k+1] = A x[k] + B y[k]``.  It has no model-exchange interface (a
    sampled system has no derivatives to integrate) and refuses any other
    step size.

    Parameters
    ----------
    model : str, path or object
        A linear block with a state space (Voigt, hydraulic fixed or free
        decoupler, active mount with its command ``u``, a rational fit of a
        measured mount), a :class:`~activemount.mounts.QuasiLinearMount` (with
        ``amplitude_mm``), the :class:`~activemount.mounts.NonlinearHydraulicMount`,
        a :class:`~activemount.system.MountingSystem` (its 6-DOF plant), a
        :class:`~activemount.synthesis.DesignResult` (the closed loop), a
        continuous-time ``control.StateSpace``, a discrete-time one (a
        controller, ``dt > 0``), a preset name or a file; see
        :func:`activemount.io.exports.exportable`.
    path : str or Path
        Output file, ending in ``.fmu``; its folder must exist.
    amplitude_mm : float, optional
        Amplitude (mm) of a quasi-linear mount.
    regime : {"low", "high", "both"}
        Fit regime when the model is a measured-stiffness CSV file.
    name : str, optional
        Model name (default from the preset, file or object).
    step_size_s : float, optional
        Default communication step (s), :data:`DEFAULT_STEP_SIZE_S` when not
        given; for a linear model the FMU carries its exact discretisation for
        this step (other steps are computed in the FMU).  A discrete
        controller's step is its sample period ``dt``: another value is refused.
    compile : bool
        Build the binary for this platform (needs CMake and a C compiler);
        ``False`` writes a source-only FMU.
    timeout_s : float
        Bound of each build command (s).

    Returns
    -------
    FmuExport

    Raises
    ------
    ParameterError
        Unknown model, a model that cannot be exported, a bad output path, a
        step size other than a discrete controller's sample period.
    ToolchainError
        No C compiler or no CMake (with ``compile=True``).
    BuildError
        The compiler failed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from activemount.io import export_fmu
    >>> fmu = export_fmu("mount_D", pathlib.Path(tempfile.mkdtemp()) / "mount_D.fmu", compile=False)
    >>> fmu.path.name, fmu.inputs, fmu.outputs       # signal names and SI units; compile=True builds the binary
    ('mount_D.fmu', [('x', 'm'), ('x_dot', 'm/s')], [('F_T', 'N')])
    """
    from ...errors import ParameterError
    from ..exports import exportable, package_version
    from .build import CSRC, check_output_path, write_fmu
    from .description import model_description
    from .discrete import DISCRETE_SOURCES, discrete_sources, discrete_variables
    from .linear import LINEAR_SOURCES, linear_sources, linear_variables
    from .nonlinear import NONLINEAR_SOURCES, nonlinear_sources, nonlinear_variables

    if step_size_s is not None:
        step_size_s = check("step_size_s", step_size_s, shape=(), positive=True, upper=1.0, where="export_fmu")
    timeout_s = check("timeout_s", timeout_s, shape=(), positive=True, where="export_fmu")
    out = check_output_path(path, ".fmu")
    spec = exportable(model, amplitude_mm=amplitude_mm, regime=regime, name=name)
    discrete = spec.kind == "discrete"
    tolerance, stop_time_s = DEFAULT_TOLERANCE, 1.0
    if discrete:
        dt = float(spec.system.dt)
        if step_size_s is not None and step_size_s != dt:
            raise ParameterError(f"export_fmu: parameter 'step_size_s' = {step_size_s!r} differs from the discrete "
                                 f"controller's sample period dt = {dt!r} s; its FMU steps at dt only (leave "
                                 "step_size_s out, or discretise the controller for the step you want)")
        step_size_s, tolerance = dt, None  # nothing is integrated: no tolerance
        stop_time_s = max(1.0, 10.0 * dt)
        variables, fixed, generate = discrete_variables(spec), DISCRETE_SOURCES, discrete_sources
        n_states = spec.system.nstates
    elif spec.kind == "linear":
        step_size_s = DEFAULT_STEP_SIZE_S if step_size_s is None else step_size_s
        variables, fixed, generate = linear_variables(spec), LINEAR_SOURCES, linear_sources
        n_states = spec.system.nstates
    else:
        step_size_s = DEFAULT_STEP_SIZE_S if step_size_s is None else step_size_s
        variables, fixed, generate = nonlinear_variables(spec), NONLINEAR_SOURCES, nonlinear_sources
        n_states = len(spec.mount.state_names)
    sources = list(fixed)
    version = package_version()
    description = f"{spec.description}; exported by activemount {version}"
    xml, guid = model_description(model_name=spec.name, identifier=spec.name, description=description,
                                  variables=variables, sources=sources, step_size_s=step_size_s,
                                  stop_time_s=stop_time_s, tolerance=tolerance, version=version, n_states=n_states,
                                  cosimulation_only=discrete,
                                  log_events="none (a discrete controller logs errors only)" if discrete else
                                  "recomputed discretisations (debug logging)")
    files = {"modelDescription.xml": xml, "documentation/index.html": _documentation(spec, variables, step_size_s)}
    for f in (*fixed, "am_model.h"):
        files[f"sources/{f}"] = (CSRC / f).read_text(encoding="utf-8")
    for f, text in generate(spec, variables, guid, step_size_s).items():
        files[f"sources/{f}"] = text
    plat = write_fmu(out, files, spec.name, compile=compile, timeout_s=timeout_s)
    return FmuExport(
        path=out, model_name=spec.name, kind=spec.kind, description=description, guid=guid,
        inputs=[(v.name, v.unit) for v in variables if v.kind == "input"],
        outputs=[(v.name, v.unit) for v in variables if v.kind == "output"],
        n_states=n_states, n_parameters=sum(v.causality == "parameter" for v in variables), platform=plat,
        step_size_s=step_size_s)
