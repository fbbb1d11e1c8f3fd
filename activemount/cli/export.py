"""``activemount export fmu|mat MODEL --out PATH``: a mount block, the plant or a closed loop for other tools."""

from __future__ import annotations

import json
import sys

from .fit import REGIMES

#: Output formats.
FORMATS = ("fmu", "mat")


def add_parser(sub):
    p = sub.add_parser(
        "export",
        help="write a model as an FMI 2.0 FMU (model exchange + co-simulation) or a MATLAB .mat file",
        description="Export a mount block, the nonlinear Mount D model, a system's 6-DOF plant or a design's "
        "closed loop.  MODEL is a preset (mount_D, mount_D_free, active_mount_D, piezo_mount, mount_D_nonlinear), "
        "a parameter, system or design file (.toml) or a measured-stiffness file (.csv, with --amplitude-mm).  "
        "The FMU carries its C sources and, unless --source-only, a binary built with the system C compiler.",
    )
    p.add_argument("format", choices=FORMATS, help="fmu: FMI 2.0 FMU; mat: A, B, C, D and names for MATLAB")
    p.add_argument("model", metavar="MODEL", help="preset name or file (see above)")
    p.add_argument("--out", required=True, metavar="PATH", help="output file (.fmu or .mat); its folder must exist")
    p.add_argument("--amplitude-mm", type=float, default=None, metavar="X",
                   help="amplitude (mm) at which a quasi-linear mount (a .csv MODEL) is taken")
    p.add_argument("--regime", choices=REGIMES, default="low",
                   help="fit regime of a quasi-linear mount from a .csv MODEL (default low)")
    p.add_argument("--name", default=None, help="model name (default: from the preset or file)")
    p.add_argument("--step-size", type=float, default=None, metavar="S",
                   help="fmu: default communication step in s (default 1e-4)")
    p.add_argument("--source-only", action="store_true",
                   help="fmu: write the C sources without compiling a binary (no compiler needed)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=run)


def run(args):
    common = {"amplitude_mm": args.amplitude_mm, "regime": args.regime, "name": args.name}
    if args.format == "fmu":
        from ..io.fmu.export import DEFAULT_STEP_SIZE_S, export_fmu

        step = DEFAULT_STEP_SIZE_S if args.step_size is None else args.step_size
        res = export_fmu(args.model, args.out, step_size_s=step, compile=not args.source_only, **common)
        if args.json:
            json.dump(res.to_dict(), sys.stdout, indent=2)
            sys.stdout.write("\n")
        else:
            sys.stdout.write(res.summary() + "\n")
        return 0
    from ..errors import ParameterError
    from ..io.matlab import export_mat

    if args.step_size is not None or args.source_only:
        raise ParameterError("--step-size and --source-only apply to 'export fmu' only")
    out = export_mat(args.model, args.out, **common)
    if args.json:
        json.dump({"path": str(out), "format": "mat"}, sys.stdout)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(f"{out}: A, B, C, D, names and units (MATLAB format 5)\n")
    return 0
