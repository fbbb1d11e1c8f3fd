"""FMI 2.0 export: FMUs of the mount blocks, the nonlinear mount, the 6-DOF plant and closed loops.

* :mod:`~activemount.io.fmu.export`: :func:`export_fmu` and its :class:`FmuExport` record;
* :mod:`~activemount.io.fmu.linear`: variables and discretisation of a linear state space;
* :mod:`~activemount.io.fmu.nonlinear`: variables and parameters of the nonlinear hydraulic mount;
* :mod:`~activemount.io.fmu.description`: ``modelDescription.xml``;
* :mod:`~activemount.io.fmu.build`: compiling with fmpy's FMI headers and CMake project, the archive.

The C sources of every FMU are in ``csrc/`` (an FMI wrapper, the linear and
the nonlinear model); the generated ``am_config.h`` holds a model's numbers.
"""

from ..._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".export": ["export_fmu", "FmuExport", "DEFAULT_STEP_SIZE_S"],
    ".build": ["ToolchainError", "BuildError", "find_toolchain"],
})
