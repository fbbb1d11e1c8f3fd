"""Benchmark: the shipped active-control designs against the least-squares bound, measured in the same run.

For every shipped design on the active powertrain (``designs/powertrain_*.toml``) it runs the design and
judges its closed loop by the definitions of ``docs/theory.md#judging`` (torque 100 N m, the four main
transmitted forces, the design's band 15-50 Hz):

* in-band reduction, and the per-frequency least-squares bound at the design's own peak stroke (over
  0.5-500 Hz) with the gap (target: at most 1.5 dB for designs with a reference; a single-sensor
  feedback design held to its modulus margin is not held to it);
* the modulus, disk and classical margins at the actuator (target: modulus margin >= 0.5, also with
  0.75 ms of delay, a Pade approximation of 2 kHz sampling with one sample of computation delay), and
  the stroke from static sensed loads, a 150 N m static torque and slow (< 5 Hz) forces against their limits;
* the bound at the actuator's stroke limit (1 mm) and the gap (target for the best design: at most 1.5 dB);
* the worst amplification over 0.5-500 Hz (target: at most +3 dB);
* the peak stroke over 0.5-500 Hz against the limit (target: within it), and the cavitation margin.

The bounds come from :func:`activemount.least_squares_bound` on the system (the judging
definition: the radial projection of ``u*`` onto the stroke disc), computed in this run.  A pure
feedback design from the active mount's own force sensor, with the two-degree-of-freedom design's
weights, is shown as a reference (not shipped): the waterbed it runs into is what the reference removes.

Every target prints PASS or FAIL as measured; nothing is hidden when it fails.

Run: python benchmarks/bench_active_control.py
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import control

from activemount import synthesis as syn
from activemount.io.design import load_design
from activemount.synthesis.margins import input_loop, loop_margins

ROOT = Path(__file__).resolve().parents[1]
SYSTEM = (ROOT / "systems" / "powertrain_1active_3passive.toml").resolve()
GAP_OWN_DB = 1.5
GAP_LIMIT_DB = 1.5
AMPLIFICATION_DB = 3.0
MODULUS_MARGIN = 0.5
DELAY_S = 0.75e-3


def _designs():
    out = []
    for p in sorted((ROOT / "designs").glob("powertrain_*.toml")):
        d = load_design(p)
        if d.system_path is not None and d.system_path.resolve() == SYSTEM:
            out.append(d)
    return out


def _pure_feedback(d2):
    """The 2-DOF design's problem without its measured reference (the reference design)."""
    refs = [s for s in d2.signals["y"] if s in d2.signals["w"]]
    y = [s for s in d2.signals["y"] if s not in refs]
    gp = syn.generalized_plant(d2.plant(), w=d2.signals["w"], u=d2.signals["u"], z=d2.signals["z"], y=y,
                               weights=d2.weights, noise={k: v for k, v in d2.noise.items() if k in y})
    res = syn.h2(gp, method="riccati", name=f"pure feedback from {', '.join(y)} (reference, not shipped)",
                 band_hz=d2.band_hz)
    res.device = d2.device()
    return res


def _verdict(ok):
    return "PASS" if ok else "FAIL"


def main():
    rows, fails = [], []
    designs = _designs()
    runs = []
    for d in designs:
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = d.run()
        runs.append((d.path.name, res, time.perf_counter() - t0, True))
    two_dof = [d for d in designs if any(s in d.signals["w"] for s in d.signals["y"])]
    if two_dof:
        t0 = time.perf_counter()
        runs.append(("(reference)", _pure_feedback(two_dof[0]), time.perf_counter() - t0, False))

    print(f"system {SYSTEM.name}, torque 100 N m, objective: the four main transmitted forces\n")
    for fname, res, dt, shipped in runs:
        t0 = time.perf_counter()
        ev = res.evaluate()
        dte = time.perf_counter() - t0
        band = ev.bands_hz[0]
        bd = ev.bounds[band]
        red = ev.band_reduction_db[band]
        u = next(iter(ev.peak_stroke_m))
        stroke, limit = ev.peak_stroke_m[u], ev.stroke_limit_m[u]
        kind = "2-DOF" if res.generalized_plant.y_reference else "feedback"
        rows.append((res.name, red, bd, ev, shipped))
        print(f"{res.name}  [{fname}; {kind}, {res.norm} by {res.method}; sensors "
              f"{list(res.controller.input_labels)}; design {dt:.1f} s, evaluation {dte:.1f} s]")
        print(f"  in-band reduction {band[0]:g}-{band[1]:g} Hz       {red:6.2f} dB")
        single = shipped and kind == "feedback" and res.requirements
        ok = bd["gap_own_db"] <= GAP_OWN_DB or bool(single)
        target = "(not a target: single sensor held to its margin)" if single else f"(target <= {GAP_OWN_DB} dB)"
        print(f"  bound at its own peak stroke {stroke * 1e3:.3g} mm  {bd['own_stroke_db']:6.2f} dB   gap "
              f"{bd['gap_own_db']:5.2f} dB  {target}  {_verdict(ok)}")
        checks = [ok]
        m = res.margins
        num, den = control.pade(DELAY_S, 3)
        md = loop_margins(input_loop(res.generalized_plant, res.controller) * control.ss(control.tf(num, den)))
        ok_m = m.get("modulus_margin", 0) >= MODULUS_MARGIN and md["modulus_margin"] >= MODULUS_MARGIN
        nan = float("nan")
        print(f"  modulus margin {m.get('modulus_margin', nan):.3f} at {m.get('modulus_margin_hz', nan):.3g} Hz, "
              f"with {DELAY_S * 1e3:g} ms delay {md['modulus_margin']:.3f} (target >= {MODULUS_MARGIN})  "
              f"{_verdict(ok_m)}; disk {m.get('disk_margin', nan):.3f}, gain "
              f"{m.get('gain_margin_db', nan):.3g} dB, phase {m.get('phase_margin_deg', nan):.3g} deg")
        for line in res.static_figures.get("lines", []):
            print(f"  {line}")
        print(f"  bound at the {limit * 1e3:.3g} mm stroke limit     {bd['limit_db']:6.2f} dB   gap "
              f"{bd['gap_limit_db']:5.2f} dB")
        ok = ev.worst_amplification_db <= AMPLIFICATION_DB
        checks.append(ok)
        lo, hi = ev.amplification_band_hz
        print(f"  worst amplification {lo:g}-{hi:g} Hz       {ev.worst_amplification_db:+6.2f} dB at "
              f"{ev.worst_amplification_hz:.4g} Hz  (target <= +{AMPLIFICATION_DB} dB)  {_verdict(ok)}")
        ok = stroke <= limit
        checks.append(ok)
        print(f"  peak stroke {lo:g}-{hi:g} Hz               {stroke * 1e3:6.3f} mm at {ev.peak_stroke_hz[u]:.4g} Hz "
              f"(limit {limit * 1e3:.3g} mm)  {_verdict(ok)}")
        margin = ev.cavitation_margin_pa.get(u)
        if margin is not None:
            print(f"  cavitation margin                  {margin / 1e3:6.1f} kPa")
        print("  violations: " + ("; ".join(ev.violations) or "none"))
        if shipped:
            fails += [f"{res.name}: {t}" for t, c in zip(("gap at own stroke", "amplification", "stroke"), checks)
                      if not c]
            if not ok_m:
                fails.append(f"{res.name}: modulus margin")
        print()

    shipped_rows = [r for r in rows if r[4]]
    best = max(shipped_rows, key=lambda r: r[1])
    ok = best[2]["gap_limit_db"] <= GAP_LIMIT_DB
    print(f"best shipped design: {best[0]}: {best[1]:.2f} dB against the bound at the stroke limit "
          f"{best[2]['limit_db']:.2f} dB, gap {best[2]['gap_limit_db']:.2f} dB (target <= {GAP_LIMIT_DB} dB)  "
          f"{_verdict(ok)}")
    if not ok:
        fails.append(f"{best[0]}: gap at the stroke limit")
    print("\nall targets PASS" if not fails else "\nFAILED: " + "; ".join(fails))


if __name__ == "__main__":
    main()
