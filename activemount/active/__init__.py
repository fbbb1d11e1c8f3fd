"""Active control: actuator limits, the sinusoidal optimum and its bound, engine orders, feedforward, comparison.

Layer: analyses (above :mod:`activemount.mounts` and :mod:`activemount.system`,
below :mod:`activemount.io` and the application).  Modules, bottom up:

* :mod:`~activemount.active.limits`: the limits of every actuator (stroke,
  peak force, cavitation) and the check of any harmonic response against them;
* :mod:`~activemount.active.sinusoidal`: the forces a sinusoidal actuator input
  leaves, and the one result shape of every sinusoidal input;
* :mod:`~activemount.active.optimum`: the constrained least-squares optimum and
  the stroke-limited bound every controller is judged against;
* :mod:`~activemount.active.sdof`: the single-DOF active mount;
* :mod:`~activemount.active.device`: a system's device limits for the
  closed-loop evaluation of :mod:`activemount.synthesis`;
* :mod:`~activemount.active.sensors`: load cells and a reference with its mean
  removed (whether they pass DC), and what static and slow signals make the actuator do;
* :mod:`~activemount.active.engine`: engines, their order torques and speed profiles;
* :mod:`~activemount.active.feedforward`: engine-order feedforward (FxLMS in the
  time domain, its harmonic steady state, sweeps over speed);
* :mod:`~activemount.active.transients`: the combined time-domain check of a
  feedback loop in the car (static weight, torque step, road bump, engine
  order), the command clipped at the actuator's limits, with anti-windup;
* :mod:`~activemount.active.comparison`: feedback designs, feedforward and the
  bound side by side, as the study reports them;
* :mod:`~activemount.active.robustness`: a feedback design over a stated
  uncertainty set (actuator gain, phase and delay, rubber rates, fluid
  resistance), sampled and, through the disk margin, guaranteed.

Names are loaded on first use (PEP 562), so ``import activemount.active`` is light.

Examples
--------
>>> import activemount as am
>>> system = am.load_system(am.io.shipped_file("systems", "powertrain_1active_3passive.toml"))
>>> lim = am.active.actuator_limits(system)[0]
>>> lim.input, lim.stroke_limit_m
('engine_u', 0.001)
"""

from .._lazy import lazy_exports
from ..deprecation import moved_names

__getattr__, __dir__, _lazy_all = lazy_exports(__name__, {
    ".limits": ["P_VAPOUR_PA", "ActuatorLimits", "ActuatorCheck", "actuator_limits", "check_actuators",
                "force_outputs"],
    ".sinusoidal": ["SinusoidalInputResult", "sinusoidal_response"],
    ".optimum": ["least_squares_bound", "optimal_sinusoidal_input", "project_onto_discs"],
    ".sdof": ["ActiveSDOF"],
    ".device": ["SystemDevice"],
    ".sensors": ["LoadCell", "TorqueReference", "static_figures"],
    ".engine": ["OrderTorque", "Engine", "SpeedProfile", "order_frequency_hz", "demodulate", "order_track",
                "slider_crank_order_torques", "inline_four", "with_orders"],
    ".feedforward": [],
    ".transients": ["LoadScenario", "CommandLimit", "LoadResponse", "command_limits", "anti_windup_gain",
                    "discrete_controller", "simulate_loads", "load_check"],
    ".comparison": ["ComparisonLine", "ActiveControlComparison", "EngineOrderComparison", "compare_active_control",
                    "compare_engine_orders"],
    ".robustness": ["UncertaintySet", "DEFAULT_UNCERTAINTY", "RobustPerformance", "robust_performance",
                    "perturbed_system", "disk_check", "clopper_pearson", "quantile_interval"],
}, deprecated=moved_names(__name__))

__all__ = list(_lazy_all)
