"""Benchmark: cost of building the interconnected plant against the number of mounts.

``MountingSystem.plant()`` assembles ``A, B, C, D`` directly from the rigid
body and one block per element.  Systems of 4, 16, 64 and 256 mounts are the
shipped ``transverse_4mount`` mounts repeated (one hydraulic element in four
mounts, so the element states grow with the mounts too) at shifted
positions.  Every sample builds a fresh system (the plant is cached on a
system), interleaved across sizes and with ``control.interconnect`` of the
same blocks (the reference, up to 64 mounts: it grows faster than linearly).

Target (issue 17): the 256-mount build within 80x the 4-mount build (linear
cost would be 64x).

Run: python benchmarks/bench_plant.py [rounds]
"""

from __future__ import annotations

import sys

from _timing import interleaved, verdict

import activemount as am
from activemount.system import Mount, MountingSystem

SIZES = (4, 16, 64, 256)
REFERENCE_UP_TO = 64
TARGET = 80.0


def replicated(system, n_mounts):
    """``n_mounts`` copies of the system's mounts, each at a slightly shifted position."""
    mounts = []
    for i in range(n_mounts):
        m = system.mounts[i % len(system.mounts)]
        mounts.append(Mount(name=f"m{i}", position=m.position * (1.0 + 0.01 * i), elements=m.elements,
                            orientation_deg=m.orientation_deg))
    return MountingSystem(system.powertrain, mounts, name=f"replicated_{n_mounts}")


def main(rounds=7):
    base = am.load_system(am.io.shipped_file("systems", "transverse_4mount.toml"))
    sizes = {f"plant {n}": n for n in SIZES}
    sizes.update({f"interconnect {n}": n for n in SIZES if n <= REFERENCE_UP_TO})
    cases = {k: (lambda s: s.plant()) if k.startswith("plant") else (lambda s: s._interconnect_plant())
             for k in sizes}
    t = interleaved(cases, rounds=rounds, setup=lambda k: replicated(base, sizes[k]))
    print(f"{'case':18s} {'states':>6s} {'median (ms)':>12s} {'/ 4 mounts':>11s} {'/ direct':>9s}")
    for k, n in sizes.items():
        states = replicated(base, n).plant().nstates
        route = k.split()[0]
        rel = t[k] / t[f"{route} 4"]
        vs = t[k] / t[f"plant {n}"]
        print(f"{k:18s} {states:6d} {t[k] * 1e3:12.3f} {rel:11.1f} {vs:9.1f}")
    ratio = t[f"plant {SIZES[-1]}"] / t["plant 4"]
    print(f"plant({SIZES[-1]} mounts) / plant(4 mounts): {ratio:.1f} (target <= {TARGET:g}, linear = "
          f"{SIZES[-1] / 4:g}): {verdict(ratio, TARGET)}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
