"""Design at scale: batched eigensolutions and FRFs, layout optimisation, robustness sweeps, Dask backend.

Specification files are read by :mod:`activemount.io.specs`.  Names are loaded on first use.
"""

from .._lazy import lazy_exports
from ..deprecation import moved_names

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".batch": ["BatchDesigns", "BatchFRF", "BatchModes", "assemble_batch", "designs_from_system", "frf_batch",
               "make_designs", "modes_batch", "rotation_matrices", "static_deflection_batch"],
    ".quantities": ["LayoutModel", "Quantity", "StaticLoad", "Variable"],
    ".optimize": ["Constraint", "Goal", "LayoutResult", "ParetoFront", "check_constraint_set",
                  "optimize_layout"],
    ".robust": ["SweepResult", "Tolerances", "default_quantities", "monte_carlo", "sweep_layouts"],
    ".tracking": ["ModeReference", "ModeTracking", "assign_modes", "mass_mac"],
    ".distributed": ["TextProgress", "run_chunks"],
}, deprecated=moved_names(__name__))
