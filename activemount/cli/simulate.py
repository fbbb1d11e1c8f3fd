"""``activemount simulate``: time response of a preset mount (linear, quasi-linear, LTV or nonlinear)."""

from __future__ import annotations

import argparse
import sys
import time

MODEL_KINDS = ("linear", "quasi-linear", "ltv", "nonlinear")



def add_parser(sub):
    p = sub.add_parser(
        "simulate",
        help="time response (F_T, p_1, p_2) of a preset mount to a step, sinusoid or profile",
        description="Simulate a preset hydraulic mount as a linear, quasi-linear, linear time-varying or "
        "nonlinear model under a displacement excitation (package sign: positive compresses the upper "
        "chamber; the review's mean displacements are the negative).",
    )
    p.add_argument("--preset", default="mount_D",
                   help="preset mount (mount_D, mount_D_free; an unknown name lists them); default mount_D")
    p.add_argument("--model", default="nonlinear", choices=MODEL_KINDS, help="model kind (default nonlinear)")
    p.add_argument("--c1e", type=float, default=None,
                   help="effective C_1 (m^5/N) of the quasi-linear model; default the small-signal C_1 at x(0)")
    ex = p.add_mutually_exclusive_group(required=True)
    ex.add_argument("--step", nargs=2, type=float, metavar=("FROM_MM", "TO_MM"), help="non-ideal step (mm)")
    ex.add_argument("--sine", nargs=2, type=float, metavar=("AMPLITUDE_MM", "F_HZ"), help="sinusoid")
    ex.add_argument("--profile", metavar="CSV", help="profile CSV (time_s,displacement_mm) or 'realistic'")
    p.add_argument("--rise-time-s", type=float, default=0.01, help="step transition time, s (default 0.01)")
    p.add_argument("--mean-mm", type=float, default=0.0, help="mean displacement of the sinusoid, mm")
    p.add_argument("--t-end-s", type=float, default=None, help="end time, s (default 0.6 s, or the profile's end)")
    # deprecated name of --t-end-s, accepted with a deprecation warning and not listed
    p.add_argument("--t-end", dest="t_end_deprecated", type=float, default=None, help=argparse.SUPPRESS)
    p.add_argument("--dt", type=float, default=None, help="output sampling interval, s")
    p.add_argument("--rtol", type=float, default=1e-5, help="relative tolerance (nonlinear model)")
    p.add_argument("--png", metavar="FILE", help="write x, F_T, p_1, p_2 plot to FILE")
    p.add_argument("--csv", metavar="FILE", help="write the time response to FILE")
    p.set_defaults(func=run)


def _model(args, x0):
    from ..mounts.ltv import LTVHydraulicMount
    from ..mounts.presets import get_preset, nonlinear_counterpart
    from ..validation import check

    linear = get_preset(args.preset, kind="hydraulic", where="--preset")
    if args.model == "linear":
        return linear
    nl = nonlinear_counterpart(args.preset, where=f"--preset (model {args.model})")
    if args.model == "nonlinear":
        return nl
    if args.model == "ltv":
        return LTVHydraulicMount.from_nonlinear(nl, x_m=x0)
    c1e = None if args.c1e is None else check("--c1e", args.c1e, positive=True)
    return nl.quasi_linear(x_m=x0, C_1e=c1e, fixed_decoupler=not linear.free_decoupler)


def _t_end_s(args):
    """``--t-end-s``, or its deprecated name ``--t-end`` (deprecated); both given is an error."""
    from ..deprecation import take_renamed

    given = {k: v for k, v in (("--t-end", args.t_end_deprecated), ("--t-end-s", args.t_end_s)) if v is not None}
    return take_renamed(given, {"--t-end": "--t-end-s"}, "activemount simulate", what="option").get("--t-end-s")


def run(args):
    import numpy as np

    from ..mounts.excitation import sinusoid, step_excitation
    from ..mounts.transient import simulate
    from ..validation import check, check_plausible

    def mm(name, value):  # displacements typed in mm, checked in m against the plausible range
        check_plausible(f"{name} (in m)", check(name, value, shape=()) * 1e-3, "displacement", what="option",
                        magnitude=True)
        return value

    if args.step:
        exc = step_excitation(mm("--step FROM_MM", args.step[0]), mm("--step TO_MM", args.step[1]),
                              check("--rise-time-s", args.rise_time_s, positive=True))
    elif args.sine:
        f_hz = check_plausible("--sine F_HZ", check("--sine F_HZ", args.sine[1], positive=True), "frequency",
                               what="option")
        exc = sinusoid(mm("--sine AMPLITUDE_MM", args.sine[0]), f_hz, mean_mm=mm("--mean-mm", args.mean_mm))
    else:
        from ..io.profile import read_profile, realistic_profile

        exc = realistic_profile() if args.profile == "realistic" else read_profile(args.profile)
    t_end = _t_end_s(args)
    if t_end is None:
        t_end = exc.t_last if hasattr(exc, "t_last") else 0.6
    t_end = check("--t-end-s", t_end, positive=True)
    if args.dt is not None:
        check("--dt", args.dt, positive=True, upper=t_end)
    model = _model(args, exc.x0)
    t0 = time.perf_counter()
    r = simulate(model, exc, t_end, dt=args.dt, rtol=check("--rtol", args.rtol, positive=True, upper=0.1))
    wall = time.perf_counter() - t0
    w = sys.stdout.write
    w(f"{args.preset}, {args.model} model, {exc.label}, {t_end:g} s ({r.time.size} samples, {wall:.3g} s wall)\n")
    for name, scale, unit in (("F_T", 1.0, "N"), ("p_1", 1e-3, "kPa"), ("p_2", 1e-3, "kPa")):
        y = r.signal(name) * scale
        w(f"  {name:4s} min {y.min():12.4g}  max {y.max():12.4g}  final {y[-1]:12.4g} {unit}\n")
    if args.csv:
        names = list(r.output_labels)
        cols = [r.time, r.signal("x") * 1e3] + [r.signal(n) for n in names]
        header = "time_s,x_mm," + ",".join(f"{n}_{_unit(n)}" for n in names)
        np.savetxt(args.csv, np.column_stack(cols), delimiter=",", header=header, comments="", fmt="%.9g")
        w(f"response written to {args.csv}\n")
    if args.png:
        from ..plotting import save_figure
        from ..plotting.transients import plot_transients

        fig = plot_transients([r], labels=[f"{args.model}"], title=f"{args.preset}: {args.model} model, {exc.label}")
        save_figure(fig, args.png)
        w(f"plot written to {args.png}\n")
    return 0


def _unit(name):
    return {"F_T": "N", "p_1": "Pa", "p_2": "Pa", "q_i": "m3_per_s", "q_d": "m3_per_s", "x_d": "m", "x_m": "m"}.get(
        name, "SI")
