"""``activemount control``: engine-order active control from a control file."""

from __future__ import annotations

import json
import sys


def add_parser(sub):
    p = sub.add_parser("control", help="engine-order active control: order sweep and a filtered-x LMS run",
                       description="Run an engine-order control file (TOML, see activemount.io.control): per "
                       "engine order and speed the passive forces, the least-squares bound within the actuator "
                       "limits and the converged filtered-x LMS, and a time-domain filtered-x LMS simulation of "
                       "the first order over the file's speed profile (steady speed or run-up), with its stroke "
                       "against the limit and its speed against real time.")
    p.add_argument("file", metavar="CONTROL.toml", help="control file, e.g. designs/engine_orders.toml")
    p.add_argument("--no-simulate", action="store_true", help="the harmonic order sweep only (no time simulation)")
    p.add_argument("--phase-error-deg", type=float, metavar="DEG",
                   help="secondary-path model phase error, degrees (overrides the file)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--png", metavar="FILE", help="write the force and stroke against engine speed to FILE")
    p.set_defaults(func=run)


def run(args):
    from ..io.control import load_control_spec

    spec = load_control_spec(args.file)
    if args.phase_error_deg is not None:
        from ..validation import check

        spec.fxlms["secondary_path_error_deg"] = check("--phase-error-deg", args.phase_error_deg, shape=())
    res = spec.run(simulate=False if args.no_simulate else None)
    if args.png:
        from ..plotting import save_figure

        save_figure(res.plot(), args.png)
    if args.json:
        out = res.to_dict()
        out.update(system=spec.system.name, file=str(args.file))
        json.dump(out, sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(f"{spec.system.name}: engine-order control ({args.file})\n{res.summary()}\n")
    return 0
