import numpy as np
import pytest

import activemount as am
from activemount.errors import ParameterError
from activemount.system import Mount, MountingSystem, Powertrain, parametric_modes, vary_mount

from helpers import REPO


@pytest.fixture(scope="module")
def system():
    return am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml")


def test_nominal_value_reproduces_the_system(system):
    x0 = system.mounts[0].position[0]
    r = parametric_modes(system, "engine", "position.x", [x0])
    # the nominal value rebuilds the same system: the same arithmetic; 1e-12 allows a reordered sum
    np.testing.assert_allclose(r.natural_frequency_hz[0], system.modes().natural_frequency_hz, rtol=1e-12)


def test_isotropic_mount_orientation_changes_nothing():
    # A mount with equal rates on its three axes has an isotropic stiffness R diag(k) R^T = k I.
    pt = Powertrain(mass=100.0, inertia=np.diag([5.0, 4.0, 3.0]))
    mounts = [Mount.voigt("iso", [0.3, 0.2, -0.1], [2e5] * 3, [300.0] * 3),
              Mount.voigt("b", [-0.3, 0.2, -0.1], [1e5, 1e5, 2e5], [100.0] * 3),
              Mount.voigt("c", [0.0, -0.3, -0.1], [1e5, 1e5, 2e5], [100.0] * 3)]
    s = MountingSystem(powertrain=pt, mounts=mounts)
    r = parametric_modes(s, "iso", "orientation.y", np.linspace(-60, 60, 7))
    # R k I R^T = k I to ~eps k; the eigenvalues move by <= eps ||A|| cond(V) / min|lambda| = 3.5e-11 (Bauer-Fike)
    np.testing.assert_allclose(r.natural_frequency_hz, np.tile(r.natural_frequency_hz[3], (7, 1)), rtol=1e-10)


def test_stiffer_active_mount_raises_frequencies(system):
    # Rayleigh: adding stiffness never lowers an undamped natural frequency.
    r = parametric_modes(system, "engine", "r.k_r", [200e3, 320e3, 500e3], kind="real")
    assert np.all(np.diff(r.natural_frequency_hz, axis=0) >= -1e-9)


@pytest.mark.parametrize("mount, parameter, match", [
    ("nope", "position.x", "unknown mount 'nope'"),
    ("engine", "position.w", "must be 'position.x|y|z'"),
    ("engine", "r.k_x", "has no field 'k_x'"),
], ids=["mount", "component", "field"])
def test_bad_parameters(system, mount, parameter, match):
    with pytest.raises(ParameterError, match=match):
        vary_mount(system, mount, parameter, 1.0)


def test_plot(system, tmp_path):
    from activemount.plotting import save_figure

    p = tmp_path / "p.png"
    save_figure(parametric_modes(system, "engine", "orientation.x", [-10, 0, 10]).plot(), p)
    assert p.stat().st_size > 10_000
