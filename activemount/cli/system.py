"""``activemount modes`` and ``activemount frf``: eigensolutions and FRFs of a system file."""

from __future__ import annotations

import sys


def add_parser(sub):
    p = sub.add_parser("modes", help="eigensolutions and kinetic-energy distribution of a system file",
                       description="Complex eigensolutions (default) or real undamped modes (--undamped) "
                       "with kinetic-energy distribution, dominant DOF and torque-roll-axis alignment.")
    p.add_argument("file", metavar="SYSTEM.toml", help="system file (TOML)")
    p.add_argument("--undamped", action="store_true", help="real modes from K and M only")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--png", metavar="FILE", help="write the KED heat map to FILE")
    p.set_defaults(func=run_modes)

    p = sub.add_parser("frf", help="frequency responses of a system file to the engine torque",
                       description="Frequency responses (state space or direct inversion) of chosen "
                       "outputs (e.g. x, rx, <mount>_Fr, <mount>_dp, <mount>_pz) to one input (the torque T, "
                       "or an actuator command <mount>_u), per unit input: N per N m, m per N m, rad per N m, ... "
                       "The magnitude table is printed with --table, or when neither --png nor --json is given.")
    p.add_argument("file", metavar="SYSTEM.toml", help="system file (TOML)")
    p.add_argument("--output", nargs="+", required=True, metavar="NAME",
                   help="output signal names: x y z (m), rx ry rz (rad), <mount>_F<p|q|r> (N), "
                   "<mount>_d<p|q|r> (m), <mount>_p<x|y|z> (m), <mount>_x_A (m), <mount>_p_1 (Pa)")
    p.add_argument("--input", default="T", metavar="NAME",
                   help="input signal: T (torque, N m, default) or <mount>_u (actuator command, m)")
    p.add_argument("--method", choices=("statespace", "direct"), default="statespace",
                   help="state space of the plant, or direct inversion with k(f), c(f) (default statespace)")
    p.add_argument("--f-min-hz", type=float, default=0.5, metavar="HZ", help="lowest frequency, Hz (default 0.5)")
    p.add_argument("--f-max-hz", type=float, default=200.0, metavar="HZ", help="highest frequency, Hz (default 200)")
    p.add_argument("--points", type=int, default=400, metavar="N", help="log-spaced frequencies (default 400)")
    p.add_argument("--png", metavar="FILE", help="write a magnitude plot to FILE")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: f_hz, magnitude and phase (deg) per output, with units")
    p.add_argument("--table", action="store_true",
                   help="print the magnitude table (the default output when neither --png nor --json is given)")
    p.set_defaults(func=run_frf)


def run_modes(args):
    from ..io.system import load_system

    system = load_system(args.file)
    res = system.modes("real" if args.undamped else "complex")
    if args.png:
        from ..plotting import save_figure

        save_figure(res.plot(), args.png)
    if args.json:
        from ..results import dumps

        sys.stdout.write(dumps(res.to_dict(), indent=2) + "\n")
    else:
        sys.stdout.write(f"{system.name}: {res.kind} modes\n{res.summary()}\n")
    return 0


#: Units of the plant's signals by kind (a monitored signal's unit comes from its element).
_KIND_UNITS = {"force": "N", "deflection": "m", "point": "m"}
_INPUT_UNITS = {"T": "N m", "f_x": "N", "f_y": "N", "f_z": "N", "m_x": "N m", "m_y": "N m", "m_z": "N m"}


def signal_units(system):
    """Unit of every plant output and input of ``system``: ``{name: unit}``."""
    units = {}
    elements = system.elements
    for sig in system.output_signals():
        if sig.kind == "dof":
            units[sig.name] = "rad" if sig.name in ("rx", "ry", "rz") else "m"
        elif sig.kind == "monitor":
            units[sig.name] = next(u for n, u, _ in elements[sig.index].monitor_signals if n == sig.component)
        else:
            units[sig.name] = _KIND_UNITS[sig.kind]
    units.update(_INPUT_UNITS)
    units.update({u: "m" for u, _ in system.active_inputs})
    return units


def run_frf(args):
    import numpy as np

    from ..io.system import load_system
    from ..system.frf import MAX_FRF_POINTS, frd_to_dict
    from ..validation import check, check_plausible

    f_min = check("--f-min-hz", args.f_min_hz, positive=True)
    f_max = check_plausible("--f-max-hz", check("--f-max-hz", args.f_max_hz, positive=True, lower=f_min),
                            "frequency", what="option")
    n = check("--points", args.points, integer=True, lower=2, upper=MAX_FRF_POINTS)
    system = load_system(args.file)
    f = np.geomspace(f_min, f_max, n)
    frd = system.frf(f, outputs=args.output, inputs=[args.input], method=args.method)
    units = signal_units(system)
    per = units.get(args.input, "unit")
    out_units = [f"{units.get(o, '-')}/({per})" if " " in per else f"{units.get(o, '-')}/{per}"
                 for o in frd.output_labels]
    if args.png:
        from ..plotting import plot_frf, save_figure

        # One axes per unit: N/(N m) and rad/(N m) are different quantities, never one magnitude axis.
        save_figure(plot_frf(frd, title=f"{system.name}: response to {args.input} ({args.method})",
                             units=dict(zip(frd.output_labels, out_units))), args.png)
    if args.json:
        from ..results import dumps

        out = frd_to_dict(frd)
        for r, u in zip(out["responses"], out_units):
            r["unit"] = u
        out.update(system=system.name, method=args.method)
        sys.stdout.write(dumps(out) + "\n")
    if args.table or not (args.png or args.json):
        H = np.asarray(frd.frdata)[:, 0, :]
        w = sys.stdout.write
        w(f"{system.name}: |H| of each output per unit {args.input} ({per}), {args.method}\n")
        w(f"{'f (Hz)':>10} " + " ".join(f"{o:>16}" for o in frd.output_labels) + "\n")
        w(f"{'':>10} " + " ".join(f"{'(' + u + ')':>16}" for u in out_units) + "\n")
        for k in range(f.size):
            w(f"{f[k]:10.3f} " + " ".join(f"{abs(H[i, k]):16.6g}" for i in range(H.shape[0])) + "\n")
    elif args.png and not args.json:
        sys.stdout.write(f"{system.name}: magnitude plot of {', '.join(frd.output_labels)} per unit {args.input} "
                         f"written to {args.png}\n")
    return 0
