"""Benchmark: H-infinity synthesis routes side by side with plain ``control.hinfsyn``.

For each problem: solve time and achieved closed-loop norm of the Riccati
route (verified sb10fd bisection) and the LMI route (cvxpy/Clarabel:
elimination form, central reconstruction), next to ``control.hinfsyn`` on
the same *unscaled* generalized plant (its claimed gamma, the norm its
controller achieves, its time; run in a bounded child process because
sb10ad can hang).  The Riccati and LMI designs alternate in each round (the
machine is shared); times are medians, ratios against the Riccati route of
the same run.

Targets (issue 17): the shipped problem by LMI within 6x the Riccati route
at the same norm (achieved norms within 2e-3: the LMI backs off 1e-3 from
its optimum), the 28-state two-actuator problem by LMI in under 60 s.

Problems (built from activemount.synthesis.examples):
  msd           mass on a Voigt mount, force actuator (3 states)
  hydraulic_raw mass on Mount D, fluid states in raw SI units (A cond ~1e17)
  bar_2active   rigid bar on two active mounts, second-order weights (12 states)
  powertrain_shipped         designs/powertrain_hinf.toml (the shipped problem)
  powertrain_2active_order2  the same powertrain with a second active mount, weights of order 2

Run: python benchmarks/bench_synthesis.py [--rounds 3] [--rounds-large 1] [--no-hinfsyn]
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import control
import numpy as np
from _timing import verdict

from activemount.errors import NormMismatchWarning, SolverError
from activemount.io.design import load_design
from activemount.io.files import read_toml
from activemount.io.system import system_from_dict
from activemount.synthesis import generalized_plant, hinf, hinf_norm, lower_lft, run_bounded
from activemount.synthesis.examples import hydraulic_mass, mass_spring_damper, two_mount_bar


def _hinfsyn(A, B, C, D, nmeas, ncon):
    P = control.ss(A, B, C, D)
    t0 = time.perf_counter()
    K, _, gam, _ = control.hinfsyn(P, nmeas, ncon)
    dt = time.perf_counter() - t0
    return np.asarray(K.A), np.asarray(K.B), np.asarray(K.C), np.asarray(K.D), float(gam), dt


def problems():
    s = control.tf("s")
    yield "msd", generalized_plant(
        mass_spring_damper(), w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=["x"],
        weights={"F_d": 100.0, "F_T": 1e-2 / (s / (2 * np.pi * 100) + 1), "u:F_a": 5e-3}, noise={"x": 1e-6})
    yield "hydraulic_raw", generalized_plant(
        hydraulic_mass(raw_si_states=True), w=["F_d"], u=["F_a"], z=["F_T", "u:F_a"], y=["F_T"],
        weights={"F_d": 100.0, "F_T": 1e-2, "u:F_a": 5e-3}, noise={"F_T": 1.0})
    wc = 2 * np.pi * 60
    Wf = 2e-3 / (s**2 / wc**2 + 2 * 0.7 * s / wc + 1)
    Wu = 2e-3 * (s / (2 * np.pi * 20) + 1) ** 2 / (s / (2 * np.pi * 400) + 1) ** 2
    yield "bar_2active", generalized_plant(
        two_mount_bar(), w=["T", "F_d"], u=["front_u", "rear_u"],
        z=["front_F", "rear_F", "u:front_u", "u:rear_u"], y=["front_F", "rear_F"],
        weights={"T": 50.0, "F_d": 100.0, "front_F": Wf, "rear_F": Wf, "u:front_u": Wu, "u:rear_u": Wu},
        noise={"front_F": 1.0, "rear_F": 1.0})
    # The shipped problem: designs/powertrain_hinf.toml on the 1-active/3-passive powertrain.
    root = Path(__file__).resolve().parents[1]
    yield "powertrain_shipped", load_design(root / "designs" / "powertrain_hinf.toml").generalized_plant()
    # Scaled up: the same powertrain with a second active mount (transmission side, vertical)
    # and second-order weights on every force and command.
    spec = read_toml(root / "systems" / "powertrain_1active_3passive.toml")
    spec["mounts"][1]["axes"] = {"r": {"model": "active-hydraulic", "preset": "active_mount_D"}}
    for key in ("stiffness", "damping"):  # the active element sets axis r: Voigt rates for p and q only
        spec["mounts"][1][key] = dict(zip("pq", spec["mounts"][1][key][:2]))
    two = system_from_dict(spec, source="two-active powertrain")
    Wf2 = 3e-3 * (s / (2 * np.pi * 20) + 1) ** 2 / (s / (2 * np.pi * 60) + 1) ** 2
    Wu2 = 500.0 * (s / (2 * np.pi * 100) + 1) ** 2 / (s / (2 * np.pi * 1000) + 1) ** 2
    zf = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]
    yield "powertrain_2active_order2", generalized_plant(
        two.plant(), w=["T"], u=["engine_u", "transmission_u"], z=zf + ["u:engine_u", "u:transmission_u"],
        y=["engine_Fr", "transmission_Fr"],
        weights={"T": 100.0, **{f: Wf2 for f in zf}, "u:engine_u": Wu2, "u:transmission_u": Wu2},
        noise={"engine_Fr": 1.0, "transmission_Fr": 1.0})


def design(gp, method):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NormMismatchWarning)
        return hinf(gp, method=method, timeout_s=300.0)


def main(rounds=3, rounds_large=1, with_hinfsyn=True):
    rows = []
    for name, gp in problems():
        P = gp.physical
        A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
        out = {}
        if with_hinfsyn:
            try:
                Ak, Bk, Ck, Dk, gam, t_h = run_bounded(_hinfsyn, (A, B, C, D, gp.nmeas, gp.ncon), timeout_s=120,
                                                       routine="control.hinfsyn")
                K = control.ss(Ak, Bk, Ck, Dk)
                cl = control.ss(*lower_lft(P, K, gp.nmeas, gp.ncon))
                out["hinfsyn"] = (gam, hinf_norm(cl), t_h)
            except SolverError as exc:
                out["hinfsyn"] = (np.nan, np.nan, np.nan)
                print(f"{name}: control.hinfsyn failed: {exc}")
        # Riccati and LMI alternate (the machine is shared); medians of the rounds.
        times = {"riccati": [], "lmi": []}
        res = {}
        for _ in range(rounds_large if gp.nstates > 20 else rounds):
            for method in times:
                t0 = time.perf_counter()
                try:
                    res[method] = design(gp, method)
                    times[method].append(time.perf_counter() - t0)
                except SolverError as exc:
                    print(f"{name}: {method} failed: {exc}")
                    times[method].append(np.nan)
        for method, r in res.items():
            out[method] = (r.claimed_norm, r.achieved_norm, float(np.median(times[method])))
        for method in times:
            out.setdefault(method, (np.nan, np.nan, np.nan))
        rows.append((name, gp.nstates, out, res.get("lmi")))
    print(f"{'problem':26s} {'n':>3s} {'route':8s} {'claimed':>10s} {'achieved':>10s} {'time (s)':>9s} "
          f"{'t/t_riccati':>11s}")
    for name, n, out, lmi_res in rows:
        t_ref = out["riccati"][2]
        for route, (c, a, t) in out.items():
            c = np.nan if c is None else c
            print(f"{name:26s} {n:3d} {route:8s} {c:10.6g} {a:10.6g} {t:9.3f} {t / t_ref:11.2f}")
        same = out["lmi"][1] / out["riccati"][1] - 1
        extra = ""
        if lmi_res is not None:
            extra = (f"; LMI optimum {lmi_res.info.get('gamma_optimal', np.nan):.6g}, reconstruction "
                     f"{lmi_res.info.get('reconstruction')}")
        print(f"{'':26s}     lmi / riccati: time {out['lmi'][2] / t_ref:.2f}, achieved norm {same:+.2e}{extra}")
    by_name = {name: out for name, _, out, _ in rows}
    sh, big = by_name["powertrain_shipped"], by_name["powertrain_2active_order2"]
    r_sh = sh["lmi"][2] / sh["riccati"][2]
    d_sh = abs(sh["lmi"][1] / sh["riccati"][1] - 1)
    print(f"shipped problem: LMI {r_sh:.2f}x the Riccati route (target <= 6): {verdict(r_sh, 6.0)}; "
          f"achieved norms differ by {d_sh:.1e} (same norm: <= 2e-3, the LMI backs off 1e-3): {verdict(d_sh, 2e-3)}")
    print(f"28-state two-actuator problem: LMI {big['lmi'][2]:.1f} s (target < 60 s): {verdict(big['lmi'][2], 60.0)}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds (problems up to 20 states)")
    ap.add_argument("--rounds-large", type=int, default=1, help="rounds for the 28-state problem")
    ap.add_argument("--no-hinfsyn", action="store_true", help="skip control.hinfsyn")
    a = ap.parse_args()
    main(a.rounds, a.rounds_large, not a.no_hinfsyn)
