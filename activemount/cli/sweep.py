"""``activemount sweep`` and ``activemount optimize``: run sweep and optimisation files."""

from __future__ import annotations

import sys


def add_parser(sub):
    p = sub.add_parser("sweep", help="Monte Carlo robustness or layout sweep from a sweep file",
                       description="Run a sweep file (TOML, see activemount.io.specs): Monte Carlo over "
                       "mount tolerances or layout variants within bounds, in chunks, in-process or on Dask "
                       "(a local cluster, or a running scheduler with --scheduler).  Prints the "
                       "distributions and the probability of meeting each requirement.")
    p.add_argument("file", metavar="SWEEP.toml")
    p.add_argument("--samples", type=int, help="number of designs (overrides the file)")
    p.add_argument("--max-samples", type=int, default=None, metavar="N",
                   help="accept up to N designs (default 2000000: memory stays bounded, time grows with N)")
    p.add_argument("--backend", choices=("inprocess", "dask"), help="execution backend (overrides the file)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address, e.g. tcp://host:8786")
    p.add_argument("--workers", type=int, help="workers of the local Dask cluster")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--png", metavar="FILE", help="write histograms to FILE")
    p.set_defaults(func=run_sweep)

    p = sub.add_parser("optimize", help="mount-layout optimisation from an optimisation file",
                       description="Run an optimisation file (TOML, see activemount.io.specs): mount rates, "
                       "positions and angles within bounds against decoupling, frequency-band, TRA, "
                       "transmitted-force and static-deflection requirements (SLSQP multi-start and/or "
                       "differential evolution); the Pareto front for two goals.  Exit status 1 "
                       "when no feasible layout is found (the violated constraints are printed).")
    p.add_argument("file", metavar="OPTIMISATION.toml")
    p.add_argument("--method", choices=("multistart", "global", "both"), help="overrides the file")
    p.add_argument("--starts", type=int, help="local starts (overrides the file)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--png", metavar="FILE", help="write the Pareto front / requirement plot to FILE")
    p.add_argument("--system-out", metavar="FILE",
                   help="write the optimised layout as a complete system file (with the constraints as its "
                   "requirements), for activemount study and modes")
    p.set_defaults(func=run_optimize)


def run_sweep(args):
    from ..errors import ParameterError
    from ..io.specs import load_sweep_spec
    from ..sweep.distributed import check_scheduler_address, connect_scheduler
    from ..sweep.robust import MAX_SWEEP_SAMPLES
    from ..validation import check, check_size

    max_samples = MAX_SWEEP_SAMPLES
    if args.max_samples is not None:
        max_samples = check("--max-samples", args.max_samples, integer=True, lower=1)
    if args.samples is not None:
        check("--samples", args.samples, integer=True, lower=1)
        check_size(f"--samples {args.samples}", args.samples, max_samples, unit="designs", limit_name="--max-samples",
                   hint="ask for fewer, or raise the limit with --max-samples N if the time is worth it (the sweep "
                        "runs in chunks: memory stays bounded)")
    if args.workers is not None:
        check("--workers", args.workers, integer=True, lower=1, upper=256)
    if args.scheduler is not None:
        try:
            check_scheduler_address(args.scheduler)
        except ParameterError as exc:
            raise ParameterError(f"--scheduler: {exc}") from None
    spec = load_sweep_spec(args.file)
    client = None
    if args.scheduler is not None:  # reached here, so that its errors name the option, not the file
        try:
            client = connect_scheduler(args.scheduler)
        except ParameterError as exc:
            raise ParameterError(f"--scheduler: {exc}") from None
    try:
        res = spec.run(samples=args.samples, backend=args.backend, n_workers=args.workers, client=client,
                       progress=not args.no_progress, keep_samples=True if args.png else None,
                       max_samples=max_samples)
    finally:
        if client is not None:
            client.close()
    _output(res, spec, args, f"{spec.system.name}: {res.summary()}")
    return 0


def _output(res, spec, args, text):
    """The plot (``--png``), then one JSON object (``--json``) or ``text`` on stdout."""
    if args.png:
        from ..plotting import save_figure

        save_figure(res.plot(), args.png)
    if args.json:
        from ..results import dumps

        out = res.to_dict()
        out.update(system=spec.system.name, file=str(args.file))
        sys.stdout.write(dumps(out, indent=2) + "\n")
    else:
        sys.stdout.write(text + "\n")


def run_optimize(args):
    from ..io.specs import load_optimization_spec
    from ..validation import check

    if args.starts is not None:
        check("--starts", args.starts, integer=True, lower=1, upper=1000)
    spec = load_optimization_spec(args.file)
    res = spec.run(method=args.method, starts=args.starts)
    if args.system_out:
        from ..io.system import write_system

        header = [f"The optimised layout of {spec.system.name}: written by `activemount optimize {args.file}`.",
                  "A complete system file (activemount study / modes read it); the optimisation's constraints",
                  "are its [[requirements]], checked by `activemount study`.",
                  f"{res.message.split('; ')[0]}; optimised variables (initial -> optimum):"]
        header += [f"  {n}: {a:.6g} -> {b:.6g}" for n, a, b in zip(res.variable_names, res.x_initial, res.x)]
        write_system(res.system, args.system_out, header=header, requirements=res.constraints, static=spec.static,
                     description=f"optimised layout of {spec.system.name} ({args.file})")
    _output(res, spec, args, f"{spec.system.name}: layout optimisation\n{res.summary()}")
    if not res.feasible:
        sys.stderr.write(f"activemount: {res.message}\n")
        return 1
    return 0
