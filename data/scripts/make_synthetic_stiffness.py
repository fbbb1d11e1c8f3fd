"""Generate ``mount_D_like_stiffness.csv``: synthetic vendor data K(f, X) of a Mount D-like mount.

Truth: the linear model of Singh et al. (1992) (docs/theory.md#linear-mount)
with Mount D's published values ([Review] section 3: the hydraulic-mount review,
docs/references.md; decoupler fixed, ``activemount.mounts.MOUNT_D``) made
amplitude dependent the way He and Singh (2005) describe measured mounts
([Review] section 2, Fig. 2; docs/theory.md#quasi-linear):

* track resistance growing with amplitude, ``R_i(X) = R_i0 (1 + 3 X/mm)``
  (the published ``R_i0 = 3.45e7 N s/m^5`` gives a track damping ratio of 0.05,
  sharper than measured mounts; at 1 mm the ratio is 0.23);
* upper-chamber compliance growing with amplitude, ``C_1(X) = C_10 (1 + 0.3 X/mm)``
  (``C_10 = 2.5e-11 m^5/N``);
* ``k_r, b_r, A_r, C_2, I_i`` as published, independent of amplitude.

Measured at X = 0.1, 0.5, 1.0 mm and 60 frequencies from 1 to 50 Hz, with 1 %
multiplicative noise (``|K|`` times ``exp(0.01 n_1)``, loss angle plus
``0.01 n_2`` rad, ``n_1, n_2`` standard normal; see
``StiffnessData.from_model``) from ``numpy.random.default_rng(SEED)``.

Run from the repository root: ``python data/scripts/make_synthetic_stiffness.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from activemount import StiffnessData, write_stiffness_data
from activemount.mounts import MOUNT_D, QuasiLinearMount

#: Excitation amplitudes (mm).
AMPLITUDES_MM = np.array([0.1, 0.5, 1.0])
#: Frequencies (Hz), the same at every amplitude.
FREQUENCIES_HZ = np.linspace(1.0, 50.0, 60)
#: Relative noise (1 % on |K|, 0.01 rad on the loss angle).
NOISE = 0.01
#: Seed of the noise generator.
SEED = 2005
#: Amplitude laws of the truth (X in mm).
R_I_GROWTH_PER_MM = 3.0
C_1_GROWTH_PER_MM = 0.3
OUTPUT = Path(__file__).resolve().parents[1] / "mount_D_like_stiffness.csv"


def truth_mount(amplitudes_mm=AMPLITUDES_MM):
    """The true quasi-linear mount (with ``A_r``) at the given amplitudes."""
    X = np.asarray(amplitudes_mm, float)
    mounts = [MOUNT_D.replace(R_i=MOUNT_D.R_i * (1 + R_I_GROWTH_PER_MM * a),
                              C_1=MOUNT_D.C_1 * (1 + C_1_GROWTH_PER_MM * a)) for a in X]
    mech = [m.mechanical_parameters() for m in mounts]
    return QuasiLinearMount(X, {k: np.array([p[k] for p in mech]) for k in mech[0]}, A_r=MOUNT_D.A_r)


def synthetic_data(seed=SEED, noise=NOISE):
    """The synthetic measurement as :class:`activemount.StiffnessData`."""
    truth = truth_mount()
    return StiffnessData.from_model(truth.dynamic_stiffness, FREQUENCIES_HZ, AMPLITUDES_MM, noise=noise, seed=seed)


def main(path=OUTPUT):
    comment = (f"Synthetic K(f, X) of a Mount D-like hydraulic mount (decoupler fixed), made by "
               f"data/scripts/make_synthetic_stiffness.py\n"
               f"truth: MOUNT_D with R_i(X) = R_i0 (1 + {R_I_GROWTH_PER_MM:g} X/mm), "
               f"C_1(X) = C_10 (1 + {C_1_GROWTH_PER_MM:g} X/mm); noise {NOISE:g} relative, seed {SEED}")
    write_stiffness_data(path, synthetic_data(), comment=comment)
    return path


if __name__ == "__main__":
    print(f"wrote {main()}")
