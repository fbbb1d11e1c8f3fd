"""Engine-order feedforward: filtered-x LMS in the time domain, its harmonic steady state, sweeps over speed.

Modules, bottom up: :mod:`~activemount.active.feedforward.common` (the sampled
plant, actuators, error signals and stroke caps the algorithms share),
:mod:`~activemount.active.feedforward.fxlms` (the time-domain simulation),
:mod:`~activemount.active.feedforward.harmonic` (the averaged algorithm's fixed
point, computed without simulating), :mod:`~activemount.active.feedforward.orders`
(every order against speed, and the engine-order job).  ``docs/theory.md#fxlms``.
"""

from ..._lazy import lazy_exports

__getattr__, __dir__, _lazy_all = lazy_exports(__name__, {
    ".common": ["sample_rate_rule", "FxLMSDivergenceError", "FxLMSDivergenceWarning", "DEFAULT_STEP_SIZE",
                "SAMPLES_PER_CYCLE"],
    ".fxlms": ["simulate_fxlms", "order_amplitudes", "convergence_cycles", "FxLMSInfo"],
    ".harmonic": ["harmonic_fxlms", "harmonic_convergence_cycles", "HarmonicFxLMSResult"],
    ".orders": ["order_sweep", "OrderSweepResult", "EngineOrderResult", "run_engine_orders"],
})

__all__ = list(_lazy_all)
