"""``activemount fit``: quasi-linear mount estimated from measured K(f, X)."""

from __future__ import annotations

import sys

#: Frequency regimes of the fit (the choices of ``activemount.mounts.quasilinear.REGIMES``).
REGIMES = ("low", "high", "both")


def add_parser(sub):
    p = sub.add_parser(
        "fit",
        help="estimate a quasi-linear hydraulic mount from measured dynamic stiffness K(f, X)",
        description="Fit the quasi-linear hydraulic mount model (amplitude-dependent parameters) to a CSV "
        "with columns frequency_hz,amplitude_mm,stiffness_n_per_mm,loss_angle_deg; report fit quality, "
        "parameters against amplitude and which parameters the data identify poorly.",
    )
    p.add_argument("data", metavar="DATA.csv", help="measured K(f, X), one row a point")
    p.add_argument("--regime", choices=REGIMES, default="low",
                   help="low: decoupler fixed, up to 50 Hz; high: decoupler free, 50-300 Hz; "
                   "both: decoupler free, all data (default low)")
    p.add_argument("--A-r", dest="A_r", type=float, default=None, metavar="VALUE",
                   help="effective piston area in m^2, to report fluid parameters")
    p.add_argument("--rational", dest="rational_mm", type=float, default=None, metavar="AMPLITUDE_MM",
                   help="instead: fit the spectrum at this amplitude (mm) with a stable, passive rational "
                   "element (the model = \"measured\" of system files) and report its error and order")
    p.add_argument("--json", action="store_true", help="print JSON instead of a text report")
    p.add_argument("--png", metavar="FILE", help="write the measured-vs-fitted spectra plot to FILE")
    p.set_defaults(func=run)


def run(args):
    from ..io.stiffness import read_stiffness_data
    from ..mounts.quasilinear import estimate_quasilinear
    from ..mounts.quasilinear.fit import MAX_FIT_POINTS
    from ..validation import check

    A_r = check("--A-r", args.A_r, shape=(), positive=True, allow_none=True, upper=1.0)
    data = read_stiffness_data(args.data, max_rows=MAX_FIT_POINTS)  # stops reading at the fit's limit
    if args.rational_mm is not None:
        from ..mounts.rational import fit_rational

        X = check("--rational", args.rational_mm, shape=(), positive=True)
        f, K = data.at(X)
        fit = fit_rational(f, K, where=f"{args.data} at {X:g} mm").fit
    else:
        fit = estimate_quasilinear(data, regime=args.regime, A_r=A_r).fit
    if args.png:
        from ..plotting import save_figure

        save_figure(fit.plot(), args.png)
    if args.json:
        from ..results import dumps

        out = dict(file=str(args.data), **fit.to_dict())
        sys.stdout.write(dumps(out, indent=2) + "\n")
        return 0
    sys.stdout.write(f"{args.data}\n{fit.summary()}\n")
    if args.png:
        sys.stdout.write(f"\nplot written to {args.png}\n")
    return 0
