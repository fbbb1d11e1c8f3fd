"""Benchmark: H-infinity synthesis routes side by side with plain ``control.hinfsyn``.

For each problem: solve time and achieved closed-loop norm of the Riccati
route (verified sb10fd bisection) and the LMI route (cvxpy/Clarabel), next to
``control.hinfsyn`` on the same *unscaled* generalized plant (its claimed
gamma, the norm its controller achieves, its time; run in a bounded child
process because sb10ad can hang, docs/theory.md#numerics item 3).  Ratios are against hinfsyn's time
measured in the same run.

Problems (built from activemount.synthesis.examples):
  msd           mass on a Voigt mount, force actuator (3 states)
  hydraulic_raw mass on Mount D, fluid states in raw SI units (A cond ~1e17)
  bar_2active   rigid bar on two active mounts, second-order weights (12 states)
  powertrain_shipped         designs/powertrain_hinf.toml (the shipped problem)
  powertrain_2active_order2  the same powertrain with a second active mount, weights of order 2

Run: python benchmarks/bench_synthesis.py
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import control
import numpy as np

from activemount.errors import NormMismatchWarning, SolverError
from activemount.io.design import load_design
from activemount.io.files import read_toml
from activemount.synthesis import generalized_plant, hinf, hinf_norm, lower_lft, run_bounded
from activemount.synthesis.examples import hydraulic_mass, mass_spring_damper, two_mount_bar
from activemount.system import system_from_dict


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


def main(repeats=2):
    rows = []
    for name, gp in problems():
        P = gp.physical
        A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
        try:
            Ak, Bk, Ck, Dk, gam, t_h = run_bounded(_hinfsyn, (A, B, C, D, gp.nmeas, gp.ncon), timeout_s=120,
                                                   routine="control.hinfsyn")
            K = control.ss(Ak, Bk, Ck, Dk)
            cl = control.ss(*lower_lft(P, K, gp.nmeas, gp.ncon))
            ach_h = hinf_norm(cl)
        except SolverError as exc:
            gam, t_h, ach_h = np.nan, np.nan, np.nan
            print(f"{name}: control.hinfsyn failed: {exc}")
        out = {"hinfsyn": (gam, ach_h, t_h)}
        for method in ("riccati", "lmi"):
            times, res = [], None
            try:
                for _ in range(repeats):
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", NormMismatchWarning)
                        t0 = time.perf_counter()
                        res = hinf(gp, method=method, timeout_s=300.0)
                        times.append(time.perf_counter() - t0)
                out[method] = (res.claimed_norm, res.achieved_norm, min(times))
            except SolverError as exc:
                print(f"{name}: {method} failed: {exc}")
                out[method] = (np.nan, np.nan, np.nan)
        rows.append((name, gp.nstates, out))
    print(f"{'problem':14s} {'n':>3s} {'route':8s} {'claimed':>10s} {'achieved':>10s} {'time (s)':>9s} "
          f"{'t/t_hinfsyn':>11s}")
    for name, n, out in rows:
        t_ref = out["hinfsyn"][2]
        for route in ("hinfsyn", "riccati", "lmi"):
            c, a, t = out[route]
            c = np.nan if c is None else c
            print(f"{name:14s} {n:3d} {route:8s} {c:10.5g} {a:10.5g} {t:9.4f} {t / t_ref:11.2f}")
        best = min(out["riccati"][1], out["lmi"][1])
        print(f"{'':14s}     riccati/lmi achieved: {out['riccati'][1] / out['lmi'][1]:.5f}; "
              f"hinfsyn claim / best achieved: {out['hinfsyn'][0] / best:.4f}; "
              f"hinfsyn achieved / best achieved: {out['hinfsyn'][1] / best:.4f}")


if __name__ == "__main__":
    main()
