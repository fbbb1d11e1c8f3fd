"""``activemount study``: the main job, a full study of a system written as a report."""

from __future__ import annotations

import math
import sys
from pathlib import Path

#: The system studied when none is given (``activemount.io.shipped.DEFAULT_SYSTEM``).
DEFAULT_SYSTEM = "powertrain_1active_3passive"


def add_parser(sub):
    p = sub.add_parser(
        "study", help="full study of a system: modes, decoupling, FRFs, active control; writes a report",
        description="Mounts and static deflection, eigensolutions (real and complex), requirements, decoupling "
        "metrics, transmitted-force FRFs by two methods, the controller designs, active control compared on one "
        "objective and one band (the least-squares bound within the actuator's limits, which is the sinusoidal "
        "optimum, and each distinct controller: in-band reduction, worst amplification, stroke and cavitation "
        "against the limits) and engine orders (force against engine speed: passive, the bound, converged "
        "filtered-x LMS, each controller), written to DIR as report.md, report.html, PNG plots and results.json.")
    p.add_argument("system", nargs="?", default=None, metavar="SYSTEM.toml",
                   help=f"system file, or the name of a shipped system (default: {DEFAULT_SYSTEM}); a file of "
                   "yours is read only when you name its path ('activemount examples DIR' makes editable copies); "
                   "the report names the file used")
    p.add_argument("--out", default="activemount-study", metavar="DIR",
                   help="output folder, new or holding a previous study, replaced only when the new study is "
                   "complete (default activemount-study)")
    p.add_argument("--torque-nm", type=float, default=100.0, help="torque amplitude, N m (default 100)")
    p.add_argument("--band-hz", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help="band of every active-control line, Hz (default: the band the designs share, else 5 50)")
    p.add_argument("--design", nargs="+", metavar="DESIGN.toml", default=None,
                   help="design files, each applied to SYSTEM: its weights and signals, the controller synthesised "
                   "on SYSTEM's plant (an error when SYSTEM lacks a signal it names); default: the shipped designs "
                   "that fit SYSTEM's signals, else generic ones (the report states the rule)")
    p.add_argument("--requirements", metavar="FILE", default=None,
                   help="requirements file ([[requirements]], [static]; see activemount.io.requirements) checked "
                   "with pass/fail marks; default the [[requirements]] of the system file")
    p.add_argument("--static-torque-nm", type=float, default=None, metavar="NM",
                   help="static reaction torque of the static-deflection load cases, N m (default: the "
                   "requirements' [static] torque, else 150)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run, output_dirs=("out",))


def run(args):
    from ..study import run_study
    from ..validation import check, check_plausible

    check_plausible("--torque-nm", check("--torque-nm", args.torque_nm, positive=True), "torque", what="option")
    if args.band_hz is not None:
        check_plausible("--band-hz", check("--band-hz", args.band_hz, shape=(2,), positive=True, increasing=True),
                        "frequency", what="option")

    try:
        res = run_study(args.system, args.out, torque_nm=args.torque_nm, band_hz=args.band_hz, designs=args.design,
                        requirements=args.requirements, static_torque_nm=args.static_torque_nm, quiet=args.quiet)
    except KeyboardInterrupt:
        sys.stderr.write(f"activemount: interrupted; {args.out} is as it was before this study\n")
        return 130
    from ..io.shipped import display_path

    r = res.results
    w = sys.stdout.write
    w(f"{r['system']['name']}: study written to {display_path(res.out_dir, args.out)}/\n")
    w(f"  system file {r['system']['file']}" + (f" ({r['system']['file_note']})" if r["system"]["file_note"] else "")
      + "\n")
    c = r["modes"]["complex"]["modes"]
    w("  natural frequencies (Hz): " + ", ".join(f"{m['natural_frequency_hz']:.2f}" for m in c) + "\n")
    d = r["decoupling"]
    w(f"  roll mode {d['roll_mode']} at {d['roll_frequency_hz']:.2f} Hz, {d['roll_tra_kinetic_energy_percent']:.1f}% "
      f"about the TRA ({d['tra_alignment_deg']:.1f} deg off)\n")
    w(f"  largest static mount deflection {r['static_deflection']['largest_deflection_mm']:.2f} mm (weight + "
      f"{r['static_deflection']['torque_nm']:g} N m)\n")
    if r["requirements"] is not None:
        checks = r["requirements"]["checks"]
        bad = [c["requirement"] for c in checks if c["pass_static"] is False or c["pass_complex"] is False]
        w(f"  requirements: {len(checks) - len(bad)} of {len(checks)} met" + (f"; not met: {'; '.join(bad)}" if bad
                                                                                else "") + "\n")
    for ctl in r["controllers"]:
        # results.json holds null for a non-finite norm (e.g. an unstable closed loop)
        norm = "-" if ctl["achieved_norm"] is None else f"{ctl['achieved_norm']:.4g}"
        same = "".join(f" (= {n})" for n in ctl["same_as"])
        w(f"  {ctl['name']}{same}: {ctl['norm']} ({ctl['method']}), achieved norm {norm}, "
          f"{'stable' if ctl['stable'] else 'UNSTABLE'}\n")
        w(f"    margins: {_margin_verdict(ctl)}\n")
    a = r["active_control"]
    if a is not None:
        lo, hi = a["band_hz"]
        w(f"  active control on {', '.join(a['objective'])}, {lo:g}-{hi:g} Hz:\n")
        for ln in a["lines"][1:]:
            amp = "" if ln["worst_amplification_db"] is None else \
                f", worst amplification {ln['worst_amplification_db']:+.2f} dB at {ln['worst_amplification_hz']:.4g} Hz"
            stroke = ", ".join(f"{1e3 * v:.3g} mm" for v in ln["peak_stroke_m"].values())
            w(f"    {ln['name']}: {ln['reduction_db']:.2f} dB in band{amp}, peak stroke {stroke}; "
              + ("; ".join(ln["violations"]) or "within the actuator limits") + "\n")
    e = r["engine_orders"]
    speeds = e["table_rpm"]
    for o in e["orders"]:
        rpm = e["rpm"]
        idx = [min(range(len(rpm)), key=lambda i, v=v: abs(rpm[i] - v)) for v in speeds]
        p = o["lines"]["passive"]["cost_n2"]
        parts = []
        for name, ln in o["lines"].items():
            if name != "passive":
                parts.append(f"{name} " + "/".join(f"{10 * math.log10(p[i] / max(ln['cost_n2'][i], 1e-300)):+.1f}"
                                                   for i in idx) + " dB")
        w(f"  engine order {o['order']:g} at {'/'.join(f'{v:.0f}' for v in speeds)} rpm, reduction against passive "
          "(+ = less force): " + ("; ".join(parts) or "passive only") + "\n")
    for name in sorted(res.files):
        w(f"  {display_path(res.files[name], Path(args.out) / name)}\n")
    return 0


def _margin_verdict(ctl):
    """One line: the modulus margin and each required margin's verdict of a controller entry."""
    m = ctl.get("margins") or {}
    head = (f"modulus margin {m['modulus_margin']:.3g}" if isinstance(m.get("modulus_margin"), (int, float))
            else "modulus margin not computed")
    verdicts = ctl.get("margin_verdicts") or []
    if verdicts:  # each verdict names its margin and value
        return "; ".join(v["text"] for v in verdicts)
    return head + "; no margin required"
