"""Every file format of activemount, and nothing else.

The physics layers (:mod:`activemount.mounts`, :mod:`activemount.system`,
the analyses and the synthesis core) never read or write files; this package
turns files into their objects and back:

* :mod:`~activemount.io.files`: the one TOML reader and the one CSV reader
  (regular files only, bounded sizes, UTF-8, one error format);
* :mod:`~activemount.io.system`: system files into
  :class:`~activemount.system.MountingSystem` and back;
* :mod:`~activemount.io.requirements`: requirements of a mounting system;
* :mod:`~activemount.io.elements`: element tables and the element-model registry;
* :mod:`~activemount.io.design`: controller design files and the plant-factory registry;
* :mod:`~activemount.io.specs`: sweep and layout-optimisation specifications;
* :mod:`~activemount.io.control`: engine-order control specifications;
* :mod:`~activemount.io.stiffness`: measured ``K(f, X)`` CSV files;
* :mod:`~activemount.io.profile`: displacement-profile CSV files;
* :mod:`~activemount.io.shipped`: the systems, designs, data and notebooks that ship with the package,
  and the user's editable copy of them (:func:`~activemount.io.shipped.copy_examples`);
* :mod:`~activemount.io.fmu`: FMI 2.0 FMUs of mount blocks, the nonlinear mount, plants and closed loops;
* :mod:`~activemount.io.matlab`: A, B, C, D, the sample time and signal names in a MATLAB ``.mat`` file;
* :mod:`~activemount.io.c_source`: a discrete controller's difference equations as C99 source;
* :mod:`~activemount.io.exports`: the model argument of both exports resolved, the signals' units.
"""

from .._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".files": ["read_toml", "read_csv", "read_text", "CsvTable"],
    ".system": ["load_system", "system_from_dict", "system_to_dict", "write_system"],
    ".requirements": ["load_requirements", "Requirements"],
    ".elements": ["load_element", "element_from_spec", "register_model", "MODELS", "read_rate_table"],
    ".design": ["Design", "load_design", "run_design", "weight_from_spec", "register_plant_source",
                "register_plant_factory", "plant_factories", "uncertainty_from_spec", "robustness_of"],
    ".specs": ["load_sweep_spec", "load_optimization_spec", "SweepSpec", "OptimizationSpec"],
    ".control": ["load_control_spec", "ControlSpec"],
    ".stiffness": ["read_stiffness_data", "write_stiffness_data"],
    ".profile": ["read_profile", "realistic_profile"],
    ".shipped": ["shipped_dir", "shipped_file", "shipped_files", "resolve_system", "DEFAULT_SYSTEM", "copy_examples",
                 "display_path", "is_installed_copy"],
    ".fmu": [],
    ".fmu.export": ["export_fmu", "FmuExport"],
    ".matlab": ["export_mat"],
    ".c_source": ["export_c", "CExport"],
    ".exports": ["exportable", "design_closed_loop"],
})
