"""``activemount design``: run a controller design file."""

from __future__ import annotations

import sys
import warnings

from ..errors import NormMismatchWarning


def add_parser(sub):
    p = sub.add_parser(
        "design",
        help="synthesize a controller from a design file (LQG, H2, H-infinity)",
        description="Run a design file (designs/*.toml): builds the generalized plant, checks the "
        "synthesis preconditions, solves (Riccati or LMI, bounded in time) and reports the "
        "closed-loop norm computed from the controller, the solver's claim, margins, the "
        "transmitted-force reduction in the design band next to the least-squares bound (at the "
        "design's own peak stroke and at the actuator's stroke limit), the worst amplification over "
        "0.5-500 Hz, and the stroke and chamber pressure against their limits per 100 N m of torque, "
        "with every violation in words.",
    )
    p.add_argument("file", help="design file (TOML)")
    p.add_argument("--png", metavar="FILE", help="write the open/closed-loop spectra to FILE")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of text (evaluation: "
                   "band reductions, bounds, amplification, stroke and pressure against the limits, violations)")
    p.add_argument("--plant-factory", action="append", default=[], metavar="NAME=module:function",
                   help="make a Python function available to design files as factory = NAME (repeatable); "
                   "design files themselves can never import code")
    p.add_argument("--robustness", choices=("auto", "on", "off"), default="auto",
                   help="robust performance over the design file's [uncertainty] set (auto: when the file has "
                   "one; on: the default set without one; off: never): worst case, percentiles, fraction "
                   "unstable and the disk-margin check")
    p.add_argument("--samples", type=int, metavar="N", help="Monte Carlo samples of the robust performance "
                   "(default: the file's [uncertainty] samples, else 200)")
    p.set_defaults(func=run)


def _load_check(res):
    """The time-domain load check in the car (static weight, torque step, road bump, engine order) of a design
    on a system's plant with an actuator device; ``None`` otherwise."""
    device = getattr(res, "device", None)
    if device is None or getattr(device, "system", None) is None:
        return None
    from ..active.transients import LoadScenario, load_check

    return load_check(res, scenario=LoadScenario(static_torque_nm=getattr(device, "static_torque_nm", 0.0) or 150.0))


def _robustness(args, res):
    """The robust performance the options ask for (``None`` when they ask for none)."""
    from ..errors import ParameterError
    from ..io.design import load_design, robustness_of

    if args.samples is not None and args.samples < 1:
        raise ParameterError(f"--samples {args.samples}: must be a whole number >= 1")
    design = load_design(args.file)
    if args.robustness == "off" or (args.robustness == "auto" and design.uncertainty is None
                                    and args.samples is None):
        return None
    return robustness_of(design, res, samples=args.samples)


def run(args):
    from ..io.design import factory_from_command_line, run_design

    for spec in args.plant_factory:
        factory_from_command_line(spec)

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", NormMismatchWarning)
        res = run_design(args.file, robustness=False)
        ev = res.evaluate()
        res.robustness = _robustness(args, res)
        loads = _load_check(res)
    notes = [str(w.message) for w in caught if issubclass(w.category, NormMismatchWarning)]
    if args.png:
        from ..plotting import save_figure

        save_figure(ev.plot(title=res.name), args.png)
    if args.json:
        from ..results import dumps

        d = res.to_dict(evaluation=False)
        d["evaluation"] = ev.to_dict()
        d["load_check"] = None if loads is None else loads.to_dict()
        d["warnings"] = notes
        sys.stdout.write(dumps(d, indent=2) + "\n")
        return 0
    w = sys.stdout.write
    w(res.summary() + "\n")
    w(ev.summary() + "\n")
    if loads is not None:
        w(loads.summary() + "\n")
    for n in notes:
        w(f"  warning: {n}\n")
    if args.png:
        w(f"plot written to {args.png}\n")
    return 0
