"""Benchmark: designs per second for eigensolutions + KED of the 4-mount system, and Dask speed-up.

In one run, on the same perturbed layouts of ``systems/transverse_4mount.toml``
(hydraulic element at its static rates, i.e. a Voigt system):

(a) the batched engine, ``activemount.sweep.modes_batch`` (complex modes: 12x12 first-order form, KED,
    TRA share and angle);
(b) a loop over the package's single-design path: build the ``MountingSystem``, ``modes()``;
(c) a loop over ``control.damp`` of a ``control.ss`` built from each design's first-order matrices
    (eigenvalues only, no KED: a lower bound of what a python-control loop costs);
(d) the floor: ``numpy.linalg.eig`` (eigenvectors are needed for KED) on the stacked first-order
    matrices alone, assembled beforehand.

Targets: (a) >= 20x (b), (a) faster than (c), (a) within 1.5x of (d), also at 1e5 designs and beyond
(issue 17: ``modes_batch`` works in blocks of ``MODES_BLOCK`` designs, so its memory is bounded by its
output; the peak memory numpy allocates is printed per design next to the output's size).  Then the Dask speed-up of a
Monte Carlo sweep with 2 local worker processes against 1 (target >= 1.7x); ``--dask-designs N``
sets its size (default 10^6; the issue's size).

BLAS is limited to one thread for every variant (threadpoolctl): on this 2-core machine OpenBLAS's
threads make stacked tiny-matrix calls several times slower, and the Dask workers are single-threaded
so that two workers use the two cores.

Run: python benchmarks/bench_sweep.py [--dask-designs 1000000] [--no-dask]
"""

from __future__ import annotations

import argparse
import time
import tracemalloc
from pathlib import Path

import control
import numpy as np
from _timing import interleaved, verdict

import activemount as am
from activemount.sweep import Tolerances, assemble_batch, designs_from_system, modes_batch, monte_carlo
from activemount.sweep.batch import MODES_BLOCK, first_order_matrices, single_threaded_blas
from activemount.system import Mount, MountingSystem

SYSTEM = Path(__file__).resolve().parents[1] / "systems" / "transverse_4mount.toml"


def layouts(n, seed=0):
    s = am.load_system(SYSTEM)
    d = designs_from_system(s, 1)
    rng = np.random.default_rng(seed)
    pos = d.positions + rng.uniform(-0.02, 0.02, (n, 4, 3))
    ori = d.orientations_deg + rng.uniform(-5, 5, (n, 4, 3))
    k = d.stiffness * rng.uniform(0.85, 1.15, (n, 4, 3))
    c = d.damping * rng.uniform(0.85, 1.15, (n, 4, 3))
    return s, pos, ori, k, c


def peak_bytes(fn):
    """Peak of the memory numpy allocates during ``fn()`` (tracemalloc sees numpy's buffers) and its result."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    out = fn()
    peak = tracemalloc.get_traced_memory()[1] - base
    tracemalloc.stop()
    return peak, out


def output_bytes(modes):
    return sum(v.nbytes for v in vars(modes).values() if isinstance(v, np.ndarray))


def one_size(n, rounds):
    """(a) and (d) interleaved on ``n`` designs: medians, and the peak memory of (a)."""
    s, pos, ori, k, c = layouts(n)
    pt = s.powertrain

    def run_a():
        return modes_batch(pt.mass, pt.inertia, pos, ori, k, c, cg=pt.cg, crank_axis=pt.crank_axis)

    with single_threaded_blas():
        M, K, C = assemble_batch(mass=pt.mass, inertia=pt.inertia, positions=pos, orientations_deg=ori,
                                 stiffness=k, damping=c)
        stacked = [first_order_matrices(M, K, C)]
        del M, K, C
        t = interleaved({"a": run_a, "d": lambda: np.linalg.eig(stacked[0])}, rounds=rounds)
        stacked.clear()  # free the floor's input before measuring (a)'s peak memory
        peak, out = peak_bytes(run_a)
    return t["a"], t["d"], peak, output_bytes(out)


def floor_ratios(sizes, rounds):
    """(a) against (d) at each size, interleaved medians, and the peak memory per design."""
    print(f"(a) modes_batch against (d) stacked eig, medians of {rounds} interleaved rounds "
          f"(block {MODES_BLOCK} designs)")
    worst = 0.0
    for n in sizes:
        t_a, t_d, peak, out = one_size(n, rounds)
        r = t_a / t_d
        if n >= 100_000:
            worst = max(worst, r)
        print(f"  N = {n:8d}: (a) {1e6 * t_a / n:6.2f} us/design, (d) {1e6 * t_d / n:6.2f} us/design, "
              f"ratio {r:5.2f}; peak memory {peak / n:7.0f} B/design (output {out / n:.0f} B/design)")
    if worst:
        print(f"ratio (a)/(d) at 1e5 designs and above: {worst:.2f} (target <= 1.5): {verdict(worst, 1.5)}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--designs", type=int, default=20_000, help="designs for the designs/s table of (a) and (d)")
    ap.add_argument("--sizes", default="10000,100000,300000", help="sizes of the (a)/(d) floor comparison")
    ap.add_argument("--loop-designs", type=int, default=200, help="designs for the loops (b) and (c)")
    ap.add_argument("--dask-designs", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=7, help="interleaved rounds of (a) and (d)")
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()

    N, L = args.designs, args.loop_designs
    s, pos, ori, k, c = layouts(N)
    pt = s.powertrain
    with single_threaded_blas():
        M, K, C = assemble_batch(mass=pt.mass, inertia=pt.inertia, positions=pos, orientations_deg=ori,
                                 stiffness=k, damping=c)
        A = first_order_matrices(M, K, C)
        # (a) and (d) interleaved, medians: on a shared machine the load changes between runs.
        t = interleaved({"a": lambda: modes_batch(pt.mass, pt.inertia, pos, ori, k, c, cg=pt.cg,
                                                  crank_axis=pt.crank_axis),
                         "d": lambda: np.linalg.eig(A)}, rounds=args.repeat)
        t_a, t_d = t["a"], t["d"]

        def loop_b():
            for n in range(L):
                MountingSystem(pt, [Mount.voigt(m.name, pos[n, i], k[n, i], c[n, i], ori[n, i])
                                    for i, m in enumerate(s.mounts)]).modes()

        B = np.zeros((12, 1))
        B[6 + 3:, 0] = np.linalg.solve(M, np.r_[0, 0, 0, pt.crank_axis])[3:]
        Cm, D = np.eye(12)[:6], np.zeros((6, 1))

        def loop_c():
            for n in range(L):
                control.damp(control.ss(A[n], B, Cm, D), doprint=False)

        t = interleaved({"b": loop_b, "c": loop_c}, rounds=3)
        t_b, t_c = t["b"] / L, t["c"] / L
    ra, rb, rc, rd = 1 / (t_a / N), 1 / t_b, 1 / t_c, 1 / (t_d / N)
    print(f"system: {s.name} (4 mounts, 12x12 first-order form); {N} designs batched, {L} in the loops")
    print(f"(a) batched engine modes_batch      {ra:12.0f} designs/s  ({1e6 * t_a / N:8.2f} us/design)")
    print(f"(b) loop: MountingSystem + modes()  {rb:12.0f} designs/s  ({1e6 * t_b:8.2f} us/design)")
    print(f"(c) loop: control.damp(control.ss)  {rc:12.0f} designs/s  ({1e6 * t_c:8.2f} us/design)")
    print(f"(d) floor: numpy.linalg.eig stacked {rd:12.0f} designs/s  ({1e6 * t_d / N:8.2f} us/design)")
    print(f"ratio (a)/(b) {ra / rb:10.1f}  (target >= 20): {verdict(ra / rb, 20, below=False)}")
    print(f"ratio (a)/(c) {ra / rc:10.2f}  (target > 1): {verdict(ra / rc, 1, below=False)}")
    print(f"ratio (d)/(a) {rd / ra:10.2f}  (time of (a) over the floor; target <= 1.5): {verdict(rd / ra, 1.5)}")
    floor_ratios([int(float(x)) for x in args.sizes.split(",")], args.repeat)

    if args.no_dask:
        return
    n = args.dask_designs
    tol = Tolerances(stiffness=0.15, position_m=0.003, orientation_deg=1.0)
    kw = dict(kind="complex", seed=0, chunk_size=25_000, backend="dask", keep_samples=False, processes=True)
    times = {}
    results = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        results[workers] = monte_carlo(s, n, tol, n_workers=workers, **kw)
        times[workers] = time.perf_counter() - t0
        print(f"dask monte_carlo, {n} designs, {workers} worker(s): {times[workers]:8.2f} s "
              f"({n / times[workers]:9.0f} designs/s, incl. cluster start)")
    same = np.array_equal(results[1].mean, results[2].mean) and np.array_equal(results[1].std, results[2].std)
    print(f"dask speed-up 2 workers / 1 worker: {times[1] / times[2]:6.2f}  (target >= 1.7); identical results: {same}")


if __name__ == "__main__":
    main()
