"""All of activemount's matplotlib code, one module per topic.

Imported lazily by the ``.plot()`` methods of result objects so that the
numerical core does not import matplotlib.  Functions return the matplotlib
``Figure`` (and take existing axes where that helps composition).
"""

from ._common import new_figure, save_figure
from .active import plot_cross_point, plot_sinusoidal_optimum
from .estimation import plot_estimated_parameters, plot_estimation
from .modes import plot_decoupling, plot_frf, plot_ked
from .parametric import plot_parametric_modes
from .robustness import plot_robust_performance
from .sinusoidal import plot_actuator_check, plot_sinusoidal_input, plot_sinusoidal_optimum_system
from .stiffness import plot_stiffness
from .synthesis import plot_evaluation

__all__ = ["new_figure", "save_figure", "plot_stiffness", "plot_ked", "plot_decoupling", "plot_frf",
           "plot_parametric_modes", "plot_sinusoidal_input", "plot_actuator_check", "plot_sinusoidal_optimum_system",
           "plot_cross_point", "plot_sinusoidal_optimum", "plot_estimation", "plot_estimated_parameters",
           "plot_evaluation", "plot_robust_performance"]
