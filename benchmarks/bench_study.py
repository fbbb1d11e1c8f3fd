"""Benchmark: where the main job's time goes, and what designing once and lighter figures save.

Three comparisons, each interleaved with its baseline in the same run (the machine is shared):

1. The whole study in one process, designs cached (a second study of the same system and designs does
   not synthesise them again: each distinct design content is synthesised once) against the same study
   with the design cache emptied before each sample (every design synthesised).
2. The passive-force figure drawn and saved with fixed margins (the study's way) against the same
   figure with matplotlib's constrained layout, which measures every tick label at each draw.
3. The phases of one fresh study (load, modes, FRFs, designs, comparison, engine orders, plots,
   report) as shares of its time, from the study's own progress steps.

Run: python benchmarks/bench_study.py [--rounds 3]
"""

from __future__ import annotations

import argparse
import itertools
import tempfile
import time
from pathlib import Path

import numpy as np
from _timing import interleaved

import activemount as am
from activemount import study as study_mod


class _Timer(study_mod.Progress):
    """The study's progress steps, timed (no output)."""

    def __init__(self):
        super().__init__(study_mod.STEPS, enabled=False)
        self.marks = [("start", time.perf_counter())]

    def step(self, label):
        super().step(label)
        self.marks.append((label, time.perf_counter()))

    def close(self):
        super().close()
        self.marks.append(("end", time.perf_counter()))

    def phases(self):
        return [(a[0], b[1] - a[1]) for a, b in zip(self.marks[:-1], self.marks[1:]) if a[0] != "start"]


def main(rounds=3):
    tmp = Path(tempfile.mkdtemp(prefix="bench-study-"))
    runs = itertools.count()

    def study():
        return am.run_study(None, tmp / f"s{next(runs)}", quiet=True)

    study()  # imports and the shipped files read once, outside the timing

    def empty_cache(name):
        if name == "every design synthesised":
            study_mod._DESIGN_CACHE.clear()

    t = interleaved({"designs cached": study, "every design synthesised": study}, rounds=rounds,
                    setup=empty_cache)
    print(f"study, designs cached:          {t['designs cached']:.2f} s")
    print(f"study, every design synthesised: {t['every design synthesised']:.2f} s")
    print(f"  ratio cached / synthesised: {t['designs cached'] / t['every design synthesised']:.2f}")

    from activemount.plotting import save_figure
    from activemount.plotting.study import plot_passive_forces

    s = am.load_system(Path(__file__).resolve().parents[1] / "systems" / "powertrain_1active_3passive.toml")
    f = np.linspace(0.5, 200.0, 400)
    from activemount.active import force_outputs

    forces = force_outputs(s)
    H_direct = np.asarray(s.frf(f, outputs=forces, inputs=["T"], method="direct").frdata)[:, 0, :]
    H_ss = np.asarray(s.frf(f, outputs=forces, inputs=["T"], method="statespace").frdata)[:, 0, :]

    def fixed():
        save_figure(plot_passive_forces(s, f, H_direct, H_ss, 100.0), tmp / "fixed.png")

    def constrained():
        fig = plot_passive_forces(s, f, H_direct, H_ss, 100.0)
        fig.set_layout_engine("constrained")
        save_figure(fig, tmp / "constrained.png")

    t = interleaved({"fixed margins": fixed, "constrained layout": constrained}, rounds=max(rounds, 5))
    print(f"passive-force figure, fixed margins:      {t['fixed margins']:.3f} s")
    print(f"passive-force figure, constrained layout: {t['constrained layout']:.3f} s")
    print(f"  ratio fixed / constrained: {t['fixed margins'] / t['constrained layout']:.2f}")

    study_mod._DESIGN_CACHE.clear()
    timer = _Timer()
    t0 = time.perf_counter()
    am.run_study(None, tmp / "phases", quiet=True, progress=timer)
    total = time.perf_counter() - t0
    print(f"one fresh study in this process: {total:.2f} s (imports excluded)")
    for label, dt in timer.phases():
        print(f"  {label:32s} {dt:6.2f} s  {100 * dt / total:5.1f} %")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=3)
    main(**vars(ap.parse_args()))
