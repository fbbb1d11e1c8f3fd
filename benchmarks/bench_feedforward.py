"""Filtered-x LMS on the shipped active powertrain: the gap to the stroke-limited bound and the speed.

Targets (issue 13):

* engine order 2 at 900 and 1500 rpm, the time-domain FxLMS within 0.5 dB of the
  stroke-limited least-squares bound at the order frequency (within 1 dB with a
  60-degree secondary-path phase error), the stroke within its limit;
* a 10 s run-up (600-6000 rpm, order 2, the representative inline four's torque)
  at least 20 times faster than real time.

Everything is measured in this run.  The bound is
:func:`activemount.active.optimum.least_squares_bound` with the actuator's stroke
(1 mm) as the only limit, at the order frequency, for the same torque; the
FxLMS figure is the error cost demodulated over the last quarter of a 4 s run
(whole revolutions).  A case with a 0.1 mm stroke, where the limit binds, shows
the projection (exact model: the bound; with a phase error: a biased point on
the stroke circle, as the harmonic fixed point predicts).

Speed: the wall time of ``simulate_fxlms`` with the plant already built (the
interconnection of the 6-DOF plant by python-control, cached on the system, is
timed separately), best and worst of the repeats; the baseline, interleaved with
it, is the same algorithm sample by sample (one weight update per sample, the
state-space recursion in a Python loop, same discrete plant), whose result is
also compared.

Run: ``python benchmarks/bench_feedforward.py [repeats]``
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

import activemount as am
from activemount.active import least_squares_bound
from activemount.active.engine import SpeedProfile, inline_four
from activemount.active.feedforward import (
    _discrete,
    convergence_cycles,
    harmonic_fxlms,
    order_amplitudes,
    simulate_fxlms,
)

FOUR = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]
TARGET_GAP_DB, TARGET_GAP_60_DB, TARGET_SPEED = 0.5, 1.0, 20.0


def td_cost(resp):
    a = order_amplitudes(resp, FOUR + ["engine_x_A"])
    return sum(abs(a[n]) ** 2 for n in FOUR), abs(a["engine_x_A"])


def naive_fxlms(system, profile, engine, fs, step=0.1):
    """The same filtered-x LMS, one weight update per sample, the plant recursion in a Python loop (baseline)."""
    rows = FOUR + ["engine_x_A"]
    Ad, Bd, Cd, Dd, G2 = _discrete(system, rows, ["T", "engine_u"], fs)
    N = math.floor(profile.duration_s * fs + 1e-9) + 1
    t = np.arange(N) / fs
    phi = profile.crank_angle(t)
    rpm = profile.rpm_at(t)
    f = 2 * rpm / 60
    T = engine.amplitude_nm(2.0, rpm) * np.cos(2 * phi)
    fg = np.linspace(f.min(), f.max(), 1024)
    z = np.exp(2j * np.pi * fg / fs)
    G = np.array([Cd[:4] @ np.linalg.solve(zi * np.eye(Ad.shape[0]) - Ad, Bd[:, 1]) + Dd[:4, 1] for zi in z])
    lam = np.sum(np.abs(G) ** 2, axis=1)
    x = -G2[:, 0] * T[0]
    W = 0j
    cost = 0.0
    for k in range(N):
        zk = np.exp(2j * phi[k])
        u = (W * zk).real
        y = Cd @ x + Dd[:, 0] * T[k] + Dd[:, 1] * u
        x = Ad @ x + Bd[:, 0] * T[k] + Bd[:, 1] * u
        i = min(int((f[k] - fg[0]) / (fg[-1] - fg[0] + 1e-300) * 1023), 1023)
        W -= 2 * step * f[k] / (fs * lam[i]) * np.vdot(G[i], y[:4]) * np.conj(zk)
        W *= min(1.0, 1e-3 / max(abs(W), 1e-300))
        cost += float(y[:4] @ y[:4])
    return cost / N


def main(repeat=3):
    system = am.load_system(am.io.shipped_file("systems", "powertrain_1active_3passive.toml"))
    t0 = time.perf_counter()
    system.plant()
    t_plant = time.perf_counter() - t0
    print(f"plant interconnection (python-control, once per system, cached): {t_plant:.2f} s\n")

    print("order 2, torque 100 N m, error = sum of |F|^2 over " + ", ".join(FOUR))
    print(f"{'rpm':>5} {'f Hz':>5} {'phase err':>9} {'stroke lim':>10} {'passive dB':>10} {'bound dB':>9} "
          f"{'FxLMS dB':>9} {'gap dB':>7} {'target':>6} {'stroke mm':>9} {'cycles':>6}  ok")
    ok_all = True
    for rpm in (900.0, 1500.0):
        for theta in (0.0, 60.0):
            for cap in (1e-3, 1e-4):
                lim = {"stroke_limit_m": cap}
                h = harmonic_fxlms(system, rpm, outputs=FOUR, limits=lim, secondary_path_error_deg=theta)
                b = least_squares_bound(system, h.f_hz, outputs=FOUR, torque_nm=100.0,
                                        limits={"stroke_limit_m": cap, "cavitation": False, "force_limit_n": None})
                r = simulate_fxlms(system, rpm, outputs=FOUR, t_end_s=4.0, limits=lim,
                                   secondary_path_error_deg=theta)
                cost, stroke = td_cost(r)
                gap = 10 * math.log10(cost / b.cost_active[0])
                target = TARGET_GAP_DB if theta == 0 else TARGET_GAP_60_DB
                device = cap == 1e-3  # the device's own stroke: the target
                ok = (gap <= target and stroke <= cap * 1.005) if device else stroke <= cap * 1.005
                ok_all &= ok
                print(f"{rpm:5.0f} {h.f_hz[0]:5.1f} {theta:7.0f} d {cap * 1e3:8.2f}mm "
                      f"{10 * math.log10(h.cost_passive[0]):10.2f} {10 * math.log10(b.cost_active[0]):9.2f} "
                      f"{10 * math.log10(cost):9.2f} {gap:7.3f} {target if device else float('nan'):6.1f} "
                      f"{stroke * 1e3:9.4f} {convergence_cycles(r):6.1f}  {'yes' if ok else 'NO'}"
                      + ("" if device else f"   (0.1 mm, not a target: {b.active_limit[0, 0] or 'no'} limit binds)"))
    print("  gap = FxLMS minus bound (time domain, demodulated over the last second); cycles: order cycles "
          "until the error stays within 0.5 dB of its final value\n")

    engine = inline_four()
    prof = SpeedProfile.run_up(600.0, 6000.0, 10.0)
    walls, base_walls, res = [], [], None
    for i in range(repeat):  # interleaved with the baseline
        t0 = time.perf_counter()
        res = simulate_fxlms(system, prof, outputs=FOUR, torque_nm=engine)
        walls.append(time.perf_counter() - t0)
        if i < max(1, repeat // 2):
            t0 = time.perf_counter()
            base_cost = naive_fxlms(system, prof, engine, res.fxlms.sample_rate_hz)
            base_walls.append(time.perf_counter() - t0)
    ratio = prof.duration_s / min(walls)
    rows = [list(res.output_labels).index(n) for n in FOUR]
    block_cost = float(np.mean(np.sum(res.outputs[rows] ** 2, axis=0)))
    ix = list(res.output_labels).index("engine_x_A")
    stroke = float(np.max(np.abs(res.outputs[ix])))
    print(f"10 s run-up 600-6000 rpm (order 2, inline four, {res.fxlms.sample_rate_hz:g} Hz, "
          f"{res.time.size} samples, block {res.fxlms.block_length}):")
    print(f"  simulate_fxlms: best {min(walls):.3f} s, worst {max(walls):.3f} s -> {ratio:.0f} x faster than real "
          f"time (target >= {TARGET_SPEED:g} x: {'yes' if ratio >= TARGET_SPEED else 'NO'})")
    print(f"  baseline, per-sample loop: best {min(base_walls):.2f} s -> {prof.duration_s / min(base_walls):.1f} x "
          f"real time; block version {min(base_walls) / min(walls):.0f} x faster")
    print(f"  mean error power: block {block_cost:.4g} N^2, per-sample {base_cost:.4g} N^2 "
          f"({10 * math.log10(block_cost / base_cost):+.3f} dB)")
    print(f"  largest stroke {stroke * 1e3:.3f} mm (limit 1 mm); diverged: {res.fxlms.diverged}")
    cold = prof.duration_s / (min(walls) + t_plant)
    print(f"  plant interconnection excluded: with it, the first run would be {cold:.1f} x real time")
    ok_all &= ratio >= TARGET_SPEED
    print("\nall targets met" if ok_all else "\nTARGET MISSED")
    return 0 if ok_all else 1


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 3))
