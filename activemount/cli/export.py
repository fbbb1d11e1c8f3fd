"""``activemount export fmu|mat MODEL --out PATH``: a mount block, the plant or a closed loop for other tools;
``activemount export controller DESIGN.toml --format fmu|mat|c --out PATH``: a design's discrete controller."""

from __future__ import annotations

import dataclasses
import json
import sys

from .fit import REGIMES

#: What ``export`` writes: a model as an FMU or a .mat file, or a design's discrete controller.
FORMATS = ("fmu", "mat", "controller")
#: Formats of ``export controller``.
CONTROLLER_FORMATS = ("fmu", "mat", "c")
#: Discretisations of ``--sample-rate-hz`` (``control.c2d`` methods): bilinear (Tustin), zero-order hold.
DISCRETISATIONS = ("tustin", "zoh")
_SUFFIX = {"fmu": ".fmu", "mat": ".mat", "c": ".c"}


def add_parser(sub):
    p = sub.add_parser(
        "export",
        help="write a model as an FMI 2.0 FMU or a MATLAB .mat file, or a design's discrete controller as an FMU, "
             ".mat file or C99 source",
        description="Export a mount block, the nonlinear Mount D model, a system's 6-DOF plant or a design's "
        "closed loop: 'export fmu|mat MODEL'.  MODEL is a preset (mount_D, mount_D_free, active_mount_D, piezo_mount, "
        "mount_D_nonlinear), a parameter, system or design file (.toml) or a measured-stiffness file (.csv, with "
        "--amplitude-mm).  The FMU carries its C sources and, unless --source-only, a binary built with the system "
        "C compiler.  'export controller DESIGN.toml --format fmu|mat|c' writes the design's discrete controller "
        "(its [implementation] table) as a co-simulation FMU stepping once per sample, a .mat file (A, B, C, D, Ts) "
        "or C99 source (PATH.c and PATH.h: one init and one step function, no allocation); --sample-rate-hz "
        "instead discretises the continuous controller here, which is not the designed implementation.",
    )
    p.add_argument("format", choices=FORMATS,
                   help="fmu: FMI 2.0 FMU; mat: A, B, C, D and names for MATLAB; controller: a design's discrete "
                        "controller (with --format)")
    p.add_argument("model", metavar="MODEL", help="preset name or file (see above); a design file for 'controller'")
    p.add_argument("--out", required=True, metavar="PATH",
                   help="output file (.fmu, .mat, or .c with the header .h beside it); its folder must exist")
    p.add_argument("--amplitude-mm", type=float, default=None, metavar="X",
                   help="amplitude (mm) at which a quasi-linear mount (a .csv MODEL) is taken")
    p.add_argument("--regime", choices=REGIMES, default="low",
                   help="fit regime of a quasi-linear mount from a .csv MODEL (default low)")
    p.add_argument("--name", default=None, help="model name (default: from the preset or file); for C, the prefix "
                                                 "of the generated identifiers")
    p.add_argument("--step-size", type=float, default=None, metavar="S",
                   help="fmu: default communication step in s (default 1e-4; a discrete controller steps at its "
                        "sample period)")
    p.add_argument("--source-only", action="store_true",
                   help="fmu: write the C sources without compiling a binary (no compiler needed)")
    p.add_argument("--format", dest="controller_format", choices=CONTROLLER_FORMATS, default=None,
                   help="controller: fmu (co-simulation FMU), mat (A, B, C, D, Ts) or c (C99 source)")
    p.add_argument("--precision", choices=("double", "float"), default=None,
                   help="controller --format c: arithmetic type of the C code (default double)")
    p.add_argument("--sample-rate-hz", type=float, default=None, metavar="F",
                   help="controller: discretise the design's continuous controller at F Hz here instead of taking "
                        "its [implementation] (no delay, reduction or sampled-loop check: not the designed "
                        "implementation)")
    p.add_argument("--discretisation", choices=DISCRETISATIONS, default=None,
                   help="controller with --sample-rate-hz: tustin (bilinear, the default) or zoh")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=run)


def _write(text):
    sys.stdout.write(text + "\n")


def run(args):
    from ..errors import ParameterError

    if args.format == "controller":
        return run_controller(args)
    controller_only = {"--format": args.controller_format, "--precision": args.precision,
                       "--sample-rate-hz": args.sample_rate_hz, "--discretisation": args.discretisation}
    given = [k for k, v in controller_only.items() if v is not None]
    if given:
        raise ParameterError(f"{', '.join(given)} apply to 'export controller' only")
    common = {"amplitude_mm": args.amplitude_mm, "regime": args.regime, "name": args.name}
    if args.format == "fmu":
        from ..io.fmu.export import export_fmu

        res = export_fmu(args.model, args.out, step_size_s=args.step_size, compile=not args.source_only, **common)
        if args.json:
            json.dump(res.to_dict(), sys.stdout, indent=2)
            sys.stdout.write("\n")
        else:
            _write(res.summary())
        return 0
    from ..io.matlab import export_mat

    if args.step_size is not None or args.source_only:
        raise ParameterError("--step-size and --source-only apply to 'export fmu' only")
    out = export_mat(args.model, args.out, **common)
    if args.json:
        json.dump({"path": str(out), "format": "mat"}, sys.stdout)
        sys.stdout.write("\n")
    else:
        _write(f"{out}: A, B, C, D, names and units (MATLAB format 5)")
    return 0


def _check_controller_args(args):
    """Refuse options that do not apply, and check the output paths before the design runs."""
    from pathlib import Path

    from ..errors import ParameterError
    from ..io.fmu.build import check_output_path
    from ..io.outputs import check_output_file

    fmt = args.controller_format
    if fmt is None:
        raise ParameterError("export controller: give --format fmu, mat or c")
    wrong = [opt for opt, given, ok in (
        ("--amplitude-mm", args.amplitude_mm is not None, False),
        ("--step-size", args.step_size is not None, False),
        ("--source-only", args.source_only, fmt == "fmu"),
        ("--precision", args.precision is not None, fmt == "c"),
        ("--discretisation", args.discretisation is not None, args.sample_rate_hz is not None),
    ) if given and not ok]
    if wrong:
        raise ParameterError(f"export controller --format {fmt}: {', '.join(wrong)} do not apply (--source-only is "
                             "for fmu, --precision for c, --discretisation with --sample-rate-hz; a controller steps "
                             "at its own sample period)")
    if args.sample_rate_hz is not None and not (args.sample_rate_hz > 0 and args.sample_rate_hz < float("inf")):
        raise ParameterError(f"--sample-rate-hz {args.sample_rate_hz:g}: must be a positive, finite frequency in Hz")
    design = Path(args.model)
    out = check_output_path(args.out, _SUFFIX[fmt])
    outs = [out, out.with_suffix(".h")] if fmt == "c" else [out]
    for p in outs:
        check_output_file(p, "--out", inputs=[design] if design.is_file() else [])


def controller_to_export(result, design, sample_rate_hz=None, method=None):
    """The discrete controller ``export controller`` writes, and a one-line account of what it is.

    Parameters
    ----------
    result : DesignResult
        What :func:`activemount.io.design.run_design` returned; its
        ``implementation`` (the discrete controller of the design file's
        ``[implementation]`` table, ``None`` without one) is exported.
    design : path
        The design file, for messages.
    sample_rate_hz : float, optional
        Discretise ``result.controller`` here at this rate instead.
    method : {"tustin", "zoh"}, optional
        The discretisation with ``sample_rate_hz`` (default tustin).

    Returns
    -------
    controller : control.StateSpace
        Discrete time, inputs and outputs named as the design's controller.
    description : str

    Raises
    ------
    ParameterError
        No ``[implementation]`` table and no ``sample_rate_hz``.
    """
    import control

    from ..errors import ParameterError

    name = getattr(result, "name", None) or str(design)
    if sample_rate_hz is not None:
        method = method or "tustin"
        K = result.controller
        Kd = control.c2d(K, 1.0 / sample_rate_hz, method)
        Kd = control.ss(Kd.A, Kd.B, Kd.C, Kd.D, Kd.dt, inputs=list(K.input_labels), outputs=list(K.output_labels),
                        states=list(K.state_labels), name="controller")
        text = (f"continuous controller of design {name!r} ({design}) discretised here, {method} at "
                f"{sample_rate_hz:g} Hz: not the design's [implementation] (no computation delay, no reduction, the "
                "sampled loop not checked)")
        return Kd, text
    Kd = getattr(result, "implementation", None)
    if Kd is None:
        raise ParameterError(f"design file {design} has no [implementation] table: add one (the sample rate, delay "
                             "and order the controller runs with) to export the designed discrete controller, or "
                             "give --sample-rate-hz F to discretise the continuous controller here (not the designed "
                             "implementation)")
    return Kd, f"discrete controller of design {name!r} ({design}), its [implementation]"


def run_controller(args):
    """``export controller DESIGN.toml --format fmu|mat|c --out PATH``."""
    from ..io.design import run_design
    from ..io.exports import exportable

    _check_controller_args(args)
    result = run_design(args.model, robustness=False)  # the controller only: no Monte Carlo
    Kd, text = controller_to_export(result, args.model, args.sample_rate_hz, args.discretisation)
    fmt = args.controller_format
    if fmt == "c":
        from ..io.c_source import export_c

        res = export_c(Kd, args.out, precision=args.precision or "double", name=args.name, description=text)
        summary, data = res.summary(), res.to_dict()
    else:
        from pathlib import Path

        spec = exportable(Kd, name=args.name or Path(args.model).stem)
        spec = dataclasses.replace(spec, description=f"{text}: {', '.join(Kd.input_labels)} -> "
                                   f"{', '.join(Kd.output_labels)}, sample period {float(Kd.dt):.17g} s")
        if fmt == "fmu":
            from ..io.fmu.export import export_fmu

            res = export_fmu(spec, args.out, compile=not args.source_only)
            summary, data = res.summary(), res.to_dict()
        else:
            from ..io.matlab import export_mat

            out = export_mat(spec, args.out)
            summary = f"{out}: A, B, C, D, Ts = {float(Kd.dt):.17g} s, names and units (MATLAB format 5)"
            data = {"path": str(out), "format": "mat", "Ts": float(Kd.dt)}
    data["controller"] = text
    if args.json:
        json.dump(data, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        _write(summary + "\n  controller " + text)
    return 0
