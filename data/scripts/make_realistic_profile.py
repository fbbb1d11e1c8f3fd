"""Write ``data/realistic_profile.csv``: a SYNTHETIC realistic displacement profile (10 s).

Not a measurement.  [Review] Fig. 5(a) (the hydraulic-mount review,
docs/references.md; docs/theory.md#table-1, section 7.4) shows a measured on-road-like
displacement of a fixed-decoupler mount, of which only the figure exists; this
script synthesises a profile with the same ingredients, in the package's sign
(positive compresses the upper chamber; the review plots the negative,
docs/theory.md#conventions):

* mean displacement moving between the review's load levels ([Review] section 3),
  1.32 mm (idle, ``x_m = -1.32 mm`` in the review's sign) and 3.7 mm (full load, ``F_m = -1200 N``), by
  smooth tip-in / tip-out transitions of 0.08-0.2 s;
* a powertrain bounce after each transition (damped 9 Hz, 0.35 mm);
* engine second-order vibration at idle (26.7 Hz = 800 rpm, 0.03 mm) and
  band-limited road/engine noise (1-20 Hz, 0.12 mm rms) from a fixed random
  seed (``numpy.random.default_rng(20050)``), so the file is reproducible.

Run ``python data/scripts/make_realistic_profile.py`` to rewrite the file.
"""

from pathlib import Path

import numpy as np
import scipy.signal

FS_HZ = 1000.0
DURATION_S = 10.0
SEED = 20050


def smoothstep(t, t0, T):
    u = np.clip((t - t0) / T, 0.0, 1.0)
    return 0.5 * (1 - np.cos(np.pi * u))


def profile():
    t = np.arange(0.0, DURATION_S + 0.5 / FS_HZ, 1.0 / FS_HZ)
    # (start time s, duration s, new mean mm)
    moves = [(1.0, 0.12, 3.7), (3.6, 0.08, 1.32), (4.8, 0.2, 3.7), (7.2, 0.1, 2.3), (8.4, 0.15, 3.7)]
    mean = np.full_like(t, 1.32)
    level = 1.32
    bounce = np.zeros_like(t)
    for t0, T, new in moves:
        mean += (new - level) * smoothstep(t, t0, T)
        tb = np.clip(t - (t0 + T), 0.0, None)
        bounce += np.where(t > t0 + T, -0.35 * np.sign(new - level) * np.exp(-tb / 0.12) * np.sin(2 * np.pi * 9.0 * tb),
                           0.0)
        level = new
    idle = (np.abs(mean - 1.32) < 0.05).astype(float)
    engine = 0.03 * idle * np.sin(2 * np.pi * 26.7 * t)
    rng = np.random.default_rng(SEED)
    sos = scipy.signal.butter(4, [1.0, 20.0], btype="bandpass", fs=FS_HZ, output="sos")
    noise = scipy.signal.sosfiltfilt(sos, rng.standard_normal(t.size))
    noise *= 0.12 / np.std(noise)
    # fade noise in so the profile starts at rest at its first value
    noise *= smoothstep(t, 0.0, 0.5)
    return t, mean + bounce + engine + noise


def main():
    t, x = profile()
    path = Path(__file__).resolve().parents[1] / "realistic_profile.csv"
    with open(path, "w") as fh:
        fh.write("# SYNTHETIC realistic displacement profile resembling [Review] Fig. 5(a); not a measurement.\n")
        fh.write("# Written by data/scripts/make_realistic_profile.py (fixed random seed 20050).\n")
        fh.write("# Package sign: positive displacement compresses the upper chamber "
                 "(the review's sign is the negative).\n")
        fh.write("time_s,displacement_mm\n")
        for ti, xi in zip(t, x):
            fh.write(f"{ti:.4f},{xi:.6f}\n")
    return path


if __name__ == "__main__":
    print(main())
