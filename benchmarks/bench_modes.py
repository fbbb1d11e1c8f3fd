"""Benchmark: eigensolutions of the shipped 4-mount system against the bare eigenvalue problem.

``modes()`` (complex modes: plant eigenvalues, real-mode assignment, KED,
TRA share and angle) against its floor ``numpy.linalg.eig(plant.A)`` on the
same (built) plant, interleaved.  Target (issue 17): within 10x of the floor.
A system keeps its plant, element blocks and real-mode solution (it is
frozen), so a repeated ``modes()`` pays the complex solve and the metrics;
the *cold* case times a fresh system's first call (plant assembly included)
against plant assembly plus ``eig``.  ``modes("real")`` is printed too.

The FRF timings that this file used to print are in ``bench_frf.py``.

Run: python benchmarks/bench_modes.py [rounds]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from _timing import interleaved, verdict

import activemount as am

SYSTEM = Path(__file__).resolve().parents[1] / "systems" / "transverse_4mount.toml"
TARGET = 10.0


def main(rounds=15):
    system = am.load_system(SYSTEM)
    system.modes()
    A = np.asarray(system.plant().A)
    t = interleaved({
        "modes() complex": lambda: system.modes(),
        "floor: eig(plant.A)": lambda: np.linalg.eig(A),
        "modes('real')": lambda: system.modes("real"),
    }, rounds=rounds, number=20)
    # One call per fresh system (loaded untimed), so nothing it keeps is reused.
    t.update(interleaved({
        "cold modes()": lambda s: s.modes(),
        "cold plant() + eig": lambda s: np.linalg.eig(np.asarray(s.plant().A)),
    }, rounds=4 * rounds, setup=lambda _k: am.load_system(SYSTEM)))
    print(f"system: {system.name}, plant states {A.shape[0]}; medians of {rounds} interleaved rounds")
    for k, v in t.items():
        print(f"  {k:22s} {v * 1e3:9.3f} ms")
    r = t["modes() complex"] / t["floor: eig(plant.A)"]
    print(f"modes() / eig(plant.A): {r:.1f} (target <= {TARGET:g}): {verdict(r, TARGET)}")
    print(f"cold modes() / (plant() + eig): {t['cold modes()'] / t['cold plant() + eig']:.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 15)
