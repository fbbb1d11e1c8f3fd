"""Controller synthesis for active mounts: generalized plant, LQG, H2 and H-infinity.

Typical use::

    from activemount import synthesis as syn
    gp = syn.generalized_plant(plant, w=["T"], u=["front_u"], z=["front_Fr", "u:front_u"],
                               y=["front_Fr"], weights={"T": 100.0, "front_Fr": 1 / 500,
                               "u:front_u": 1e4}, noise={"front_Fr": 1.0})
    res = syn.hinf(gp, method="lmi")
    res.achieved_norm, res.claimed_norm, res.evaluate().reduction_db

Every solver call is bounded in time and preceded by the precondition checks;
every result reports the norm computed from the closed loop.  Design files are
read and run by :func:`activemount.run_design` (:mod:`activemount.io.design`).
"""

from .._lazy import lazy_exports
from ..deprecation import moved_names

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    ".evaluation": ["evaluate_design"],
    ".implementation": ["ImplementationResult", "ReducedController", "delay_inputs", "discretize_controller",
                        "effective_delay_s", "hankel_singular_values", "implement_design", "pade_delay",
                        "reduce_controller", "sampled_loop", "sampled_margins", "sampled_plant"],
    ".loop": ["close_loop", "controller_signals", "sensed_plant"],
    ".margins": ["MarginRequirements", "MarginVerdict", "input_loop", "judge_margins", "loop_margins",
                 "loop_margins_on_grid", "require_margins"],
    ".linear_quadratic": ["lqg"],
    ".plant": ["GeneralizedPlant", "as_generalized_plant", "generalized_plant", "lower_lft"],
    ".preconditions": ["check_preconditions"],
    ".result": ["ClosedLoopEvaluation", "DesignResult", "grid_hinf_norm", "h2_norm", "hinf_norm", "is_stable"],
    ".riccati": ["run_bounded"],
    ".synthesize": ["h2", "hinf"],
}, deprecated=moved_names(__name__))
