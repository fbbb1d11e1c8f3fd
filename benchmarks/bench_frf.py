"""Benchmark: frequency responses of the shipped systems by both methods, against floors doing the same work.

State-space FRF (``frf(method="statespace")``, modal form) against
``control.frequency_response`` of the same plant (python-control's own
evaluation, one solve per frequency), 2000 frequencies, every output and
input, two ways:

* *kept*: the system already holds its eigendecomposition (a second FRF of
  the same system);
* *cold*: a fresh system whose plant is built (untimed) but whose
  eigendecomposition is not, so the ``eig`` is inside the timing.

Target (issue 17): at least 3x faster than ``control.frequency_response``
(checked on the cold case, the stricter one).

Direct-inversion FRF (``frf(method="direct")`` and its array core
``direct_response``) against a floor that does the same work in plain
numpy: every element's ``K_e(f)``, the stacked dynamic stiffness
``sum_e K_e g_e g_e^T - omega^2 M``, one batched solve, and every output
(motions, deflections, mount-point motions, element forces, and the active
elements' monitored signals from their own ``monitor_frf``).  There is no
target beyond the issue's observation (comparable work: 1.05-1.45x); the
ratios are printed.

All cases alternate in one loop (the machine is shared); medians of the rounds.

Run: python benchmarks/bench_frf.py [rounds]
"""

from __future__ import annotations

import sys

import control
import numpy as np
from _timing import interleaved, verdict

import activemount as am
from activemount.sweep.batch import single_threaded_blas
from activemount.system import direct_response, mount_transform

SYSTEMS = ("transverse_4mount.toml", "powertrain_1active_3passive.toml")
TARGET = 3.0
F_HZ = np.linspace(0.5, 200.0, 2000)


def floor_direct(system, f):
    """The direct FRF per unit torque with plain numpy: the same quantities as ``direct_response``."""
    w = 2 * np.pi * f
    G = system.connectivity
    M = system.mass_matrix()
    Ke = np.stack([np.atleast_1d(e.dynamic_stiffness(f)) for e in system.elements], axis=-1)  # (nf, ne)
    D = -(w**2)[:, None, None] * M + np.einsum("ie,fe,je->fij", G, Ke, G)
    rhs = np.broadcast_to(system.torque_vector().astype(complex), (f.size, system.ndof))[..., None]
    Q = np.linalg.solve(D, rhs)[..., 0].T  # (n, nf)
    defl = G.T @ Q
    cg = system.powertrain.cg
    T = mount_transform([m.position - cg for m in system.mounts]).reshape(-1, 6)
    monitors = [system.elements[e].monitor_frf(f)[0] * defl[e] for e, _ in system.monitors]  # x_A, p_1 per x
    return Q, Ke.T * defl, defl, T @ Q[:6], monitors


def run(fname, rounds):
    """Time every case on one shipped system and print the table and the verdict."""
    path = am.io.shipped_file("systems", fname)
    system = am.load_system(path)
    P = system.plant()
    w = 2 * np.pi * F_HZ
    system.frf(F_HZ[:2])  # the kept case holds its eigendecomposition

    def fresh(_name):
        s = am.load_system(path)
        s.plant()
        return s

    with single_threaded_blas():
        t = interleaved({
            "control.frequency_response": lambda _s: control.frequency_response(P, w),
            "frf statespace (kept)": lambda _s: system.frf(F_HZ, method="statespace"),
            "frf statespace (cold)": lambda s: s.frf(F_HZ, method="statespace"),
            "frf direct": lambda _s: system.frf(F_HZ, method="direct", inputs=["T"]),
            "direct_response core": lambda _s: direct_response(system, F_HZ, inputs=["T"]),
            "floor: same work, numpy": lambda _s: floor_direct(system, F_HZ),
        }, rounds=rounds, setup=fresh)
    ref, fl = t["control.frequency_response"], t["floor: same work, numpy"]
    print(f"\n{system.name}: plant {P.nstates} states, {P.noutputs} outputs, {P.ninputs} input(s)")
    for k, v in t.items():
        print(f"  {k:28s} {v * 1e3:9.3f} ms")
    cold, kept = ref / t["frf statespace (cold)"], ref / t["frf statespace (kept)"]
    print(f"  speed-up statespace vs control.frequency_response: cold {cold:.1f}x, kept {kept:.1f}x "
          f"(target >= {TARGET:g}x): {verdict(cold, TARGET, below=False)}")
    print(f"  direct / floor: frf() {t['frf direct'] / fl:.2f}, core {t['direct_response core'] / fl:.2f} "
          "(the floor computes the same outputs per unit torque)")


def main(rounds=9):
    print(f"{F_HZ.size} frequencies, every output and input; medians of {rounds} interleaved rounds")
    for fname in SYSTEMS:
        run(fname, rounds)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 9)
