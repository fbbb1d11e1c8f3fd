"""``activemount stiffness``: dynamic stiffness table and plot of a mount."""

from __future__ import annotations

import sys


def add_parser(sub):
    p = sub.add_parser(
        "stiffness",
        help="dynamic stiffness |K| and loss angle of a preset or a parameter file",
        description="Dynamic stiffness table (f, |K|, loss angle) of a mount element, "
        "with its characteristic values; optionally a PNG plot.",
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument("--preset", default=None,
                     help="preset mount (mount_D, mount_D_free, ...; an unknown name lists them); default mount_D")
    src.add_argument("--params", metavar="FILE", default=None, help="TOML parameter file of one element")
    p.add_argument("--f-min-hz", type=float, default=1.0, help="lowest frequency, Hz (default 1)")
    p.add_argument("--f-max-hz", type=float, default=50.0, help="highest frequency, Hz (default 50)")
    p.add_argument("--points", type=int, default=50, help="number of frequencies (default 50)")
    p.add_argument("--log", action="store_true", help="log-spaced frequencies and log axis")
    p.add_argument("--png", metavar="FILE", help="write |K| and loss-angle plot to FILE")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def run(args):
    import numpy as np

    from ..io.elements import load_element
    from ..mounts.presets import get_preset
    from ..validation import check, check_plausible

    f_min = check("--f-min-hz", args.f_min_hz, positive=args.log, nonnegative=True)
    f_max = check_plausible("--f-max-hz", check("--f-max-hz", args.f_max_hz, positive=True, lower=f_min),
                            "frequency", what="option")
    n = check("--points", args.points, integer=True, lower=2, upper=100000)
    if args.params:
        name, element = load_element(args.params)
    else:
        name = args.preset or "mount_D"
        element = get_preset(name, kind="hydraulic", where="--preset")
    f = np.geomspace(f_min, f_max, n) if args.log else np.linspace(f_min, f_max, n)
    K = np.asarray(element.dynamic_stiffness(f))
    chars = element.characteristics() if hasattr(element, "characteristics") else {
        "static_stiffness_n_per_m": element.static_stiffness}
    if args.png:
        from ..plotting import plot_stiffness, save_figure

        fig = plot_stiffness([(f, K)], labels=[name], xscale="log" if args.log else "linear",
                             title=f"{name}: dynamic stiffness")
        save_figure(fig, args.png)
    if args.json:
        from ..results import dumps

        out = dict(name=name, characteristics=chars, f_hz=f.tolist(),
                   stiffness_n_per_mm=(np.abs(K) / 1e3).tolist(),
                   loss_angle_deg=np.degrees(np.angle(K)).tolist())
        sys.stdout.write(dumps(out, indent=2) + "\n")
        return 0
    w = sys.stdout.write
    w(f"{name}\n")
    for key, val in chars.items():
        w(f"  {key:34s} {'-' if val is None else f'{val:.6g}'}\n")
    w(f"\n{'f (Hz)':>10} {'|K| (N/mm)':>12} {'loss angle (deg)':>17}\n")
    for fi, Ki in zip(f, K):
        w(f"{fi:10.3f} {abs(Ki) / 1e3:12.2f} {np.degrees(np.angle(Ki)):17.2f}\n")
    if args.png:
        w(f"\nplot written to {args.png}\n")
    return 0
