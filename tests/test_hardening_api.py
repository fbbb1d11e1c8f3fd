"""Issue 15, class 10: the Python API raises the package's own exceptions, naming the argument and the rule.

Wrong types, empty arrays, wrong shapes and absurd magnitudes: every case is an ``ActiveMountError`` (a
``ValueError`` too), never a ``TypeError``/``AttributeError``/``ZeroDivisionError`` from deep inside, and
its message names the argument.
"""

from __future__ import annotations

import numpy as np
import pytest

import activemount as am
from activemount.errors import ActiveMountError, ShapeError
from activemount.mounts import MOUNT_D, TabulatedElement, VoigtElement
from activemount.mounts.excitation import ProfileExcitation, sinusoid, step_excitation
from activemount.mounts.presets import get_preset
from activemount.mounts.transient import simulate
from activemount.sweep import Tolerances, Variable, monte_carlo, optimize_layout, sweep_layouts
from activemount.synthesis import generalized_plant, hinf, lqg

from helpers import REPO

PASSIVE = am.load_system(REPO / "systems" / "transverse_4mount.toml")
ACTIVE = am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml")
ACTIVE_MOUNT = get_preset("active_mount_D")

#: (id, call, words the message must hold)
CASES = [
    ("load_system-dict", lambda: am.load_system({}), "parameter 'path'"),
    ("load_system-none", lambda: am.load_system(None), "parameter 'path'"),
    ("system_from_dict-list", lambda: am.system_from_dict([]), "must be a table"),
    ("frf-empty-direct", lambda: PASSIVE.frf([], method="direct"), "'f_hz' = [] violates the rule: at least one"),
    ("frf-empty-statespace", lambda: PASSIVE.frf([], method="statespace"), "'f_hz' = []"),
    ("frf-2d", lambda: PASSIVE.frf([[1.0, 2.0]], method="direct"), "must be a scalar or one-dimensional"),
    ("frf-none", lambda: PASSIVE.frf(None), "'f_hz'"),
    ("frf-text", lambda: PASSIVE.frf("abc"), "'f_hz' = 'abc' violates the rule: must be a number, not text"),
    ("frf-outputs-int", lambda: PASSIVE.frf([1.0], outputs=3), "parameter 'outputs' = 3"),
    ("frf-outputs-empty", lambda: PASSIVE.frf([1.0], outputs=[]), "parameter 'outputs' = []"),
    ("frf-unknown-input", lambda: PASSIVE.frf([1.0], inputs=["zz"]), "unknown input 'zz'"),
    ("frf-method", lambda: PASSIVE.frf([1.0], method=3), "'method'"),
    ("frf-1e300-hz", lambda: PASSIVE.frf([1e300]), "'f_hz' = 1e+300 Hz"),
    ("decoupling-empty", lambda: PASSIVE.decoupling([]), "'f_hz' = []"),
    ("transmissibility-empty", lambda: PASSIVE.transmissibility([]), "'f_hz' = []"),
    ("sinusoidal-empty", lambda: am.optimal_sinusoidal_input(ACTIVE, f_hz=[]), "'f_hz' = []"),
    ("sinusoidal-1e300", lambda: am.optimal_sinusoidal_input(ACTIVE, f_hz=[1e300]), "'f_hz' = 1e+300 Hz"),
    ("sinusoidal-system-text", lambda: am.optimal_sinusoidal_input("x", f_hz=[10.0]), "'system' = 'x'"),
    ("sinusoidal-passive", lambda: am.optimal_sinusoidal_input(PASSIVE, f_hz=[10.0]), "no active mount"),
    ("system-powertrain-text", lambda: am.MountingSystem(powertrain="x", mounts=PASSIVE.mounts),
     "parameter 'powertrain' = 'x' violates the rule: must be a Powertrain"),
    ("system-mounts-text", lambda: am.MountingSystem(powertrain=PASSIVE.powertrain, mounts="x"),
     "parameter 'mounts' = 'x' violates the rule: must be a sequence of Mount"),
    ("system-mounts-int", lambda: am.MountingSystem(powertrain=PASSIVE.powertrain, mounts=[1]),
     "every entry must be a Mount"),
    ("system-mounts-none", lambda: am.MountingSystem(powertrain=PASSIVE.powertrain, mounts=None), "'mounts'"),
    ("system-name-int", lambda: am.MountingSystem(powertrain=PASSIVE.powertrain, mounts=PASSIVE.mounts, name=3),
     "parameter 'name' = 3 violates the rule: must be text"),
    ("replace-unknown", lambda: MOUNT_D.replace(foo=1), "'foo' violates the rule: must be one of the fields k_r"),
    ("replace-active-unknown", lambda: ACTIVE_MOUNT.replace(foo=1), "'foo' violates the rule: must be one of"),
    ("replace-text", lambda: MOUNT_D.replace(k_r="x"), "'k_r' = 'x'"),
    ("stiffness-data-empty", lambda: am.StiffnessData([], [], []), "'frequency_hz' = [] violates the rule"),
    ("stiffness-data-text", lambda: am.StiffnessData("a", "b", "c"), "'frequency_hz'"),
    ("dynamic-stiffness-1e300", lambda: MOUNT_D.dynamic_stiffness(1e300), "'f_hz' = 1e+300 Hz"),
    ("dynamic-stiffness-empty", lambda: MOUNT_D.dynamic_stiffness([]), "'f_hz' = []"),
    ("dynamic-stiffness-none", lambda: MOUNT_D.dynamic_stiffness(None), "'f_hz'"),
    ("active-K_TP-1e300", lambda: ACTIVE_MOUNT.K_TP(1e300), "1e+300 Hz"),
    ("modes-1e300-hz", lambda: PASSIVE.modes(f_hz=1e300), "1e+300 Hz"),
    ("modes-kind", lambda: PASSIVE.modes(None), "'kind'"),
    ("static-torque-1e300", lambda: PASSIVE.static_deflection(1e300), "'|torque_nm|' = 1e+300 N m"),
    ("voigt-text", lambda: VoigtElement(k="x"), "'k' = 'x'"),
    ("voigt-1e300", lambda: VoigtElement(k=1e300), "'k' = 1e+300 N/m"),
    ("tabulated-empty", lambda: TabulatedElement([], [], []), "at least 2 frequencies"),
    ("tabulated-2d", lambda: TabulatedElement([[1, 2]], [[1, 2]], [[1, 2]]), "'frequency_hz'"),
    ("simulate-model-text", lambda: simulate("x", step_excitation(0, 1, 0.01), 0.6), "parameter 'model' = 'x'"),
    ("simulate-excitation-text", lambda: simulate(MOUNT_D, "x", 0.6), "parameter 'excitation' = 'x'"),
    ("simulate-t-end-text", lambda: simulate(MOUNT_D, step_excitation(0, 1, 0.01), "x"), "'t_end_s' = 'x'"),
    ("profile-empty", lambda: ProfileExcitation([], []), "at least 4 samples"),
    ("profile-two", lambda: ProfileExcitation([0, 1], [0, 1e-3]), "at least 4 samples"),
    ("sinusoid-zero-hz", lambda: sinusoid(1, 0), "'f_hz' = 0"),
    ("step-zero-rise", lambda: step_excitation(0, 1, 0), "'rise_time_s' = 0"),
    ("monte-carlo-1e12", lambda: monte_carlo(PASSIVE, 10**12, Tolerances(stiffness=0.1)), "more than the limit"),
    ("monte-carlo-zero", lambda: monte_carlo(PASSIVE, 0, Tolerances(stiffness=0.1)), "'n' = 0"),
    ("monte-carlo-text", lambda: monte_carlo(PASSIVE, "x", Tolerances(stiffness=0.1)), "'n' = 'x'"),
    ("monte-carlo-system-text", lambda: monte_carlo("x", 10, Tolerances(stiffness=0.1)), "'system' = 'x'"),
    ("monte-carlo-tolerances-text", lambda: monte_carlo(PASSIVE, 10, "x"), "'tolerances' must be a Tolerances"),
    ("sweep-layouts-no-variables", lambda: sweep_layouts(PASSIVE, [], 10), "at least one variable"),
    ("optimize-system-text", lambda: optimize_layout("x", [], [], []), "at least one variable"),
    ("variable-mount-int", lambda: Variable(3, "stiffness.r", 0, 1), "parameter 'mount' = 3"),
    ("tolerances-text", lambda: Tolerances(stiffness="x"), "'stiffness' = 'x'"),
    ("load_design-dict", lambda: am.load_design({}), "load_design: parameter 'path' = {}"),
    ("run_design-int", lambda: am.run_design(3), "parameter 'path' = 3"),
    ("read_stiffness_data-int", lambda: am.read_stiffness_data(3), "read_stiffness_data: parameter 'path' = 3"),
    ("read_profile-none", lambda: am.read_profile(None), "read_profile: parameter 'path' = None"),
    ("read_toml-int", lambda: am.read_toml(3), "parameter 'path' = 3"),
    # a text or a path is the deprecated file form (tests/test_deprecated_names.py); any other type is refused
    ("estimate-int", lambda: am.estimate_quasilinear(3), "parameter 'data' must be StiffnessData, got int"),
    ("generalized-plant-text", lambda: generalized_plant("x", w=["T"], u=["u"], z=["x"], y=["y"]), "'plant'"),
    ("generalized-plant-empty-w", lambda: generalized_plant(ACTIVE.plant(), w=[], u=["engine_u"], z=["engine_Fr"],
                                                            y=["engine_Fr"]), "'w' must name at least one signal"),
    ("generalized-plant-int-w", lambda: generalized_plant(ACTIVE.plant(), w=3, u=["engine_u"], z=["engine_Fr"],
                                                          y=["engine_Fr"]), "'w' = 3 must be a signal name"),
    ("hinf-text", lambda: hinf("x"), "must be a GeneralizedPlant or a control.StateSpace, got str"),
    ("lqg-text", lambda: lqg("x"), "must be a GeneralizedPlant or a control.StateSpace, got str"),
    ("hinf-timeout-1e300", lambda: hinf(ACTIVE.plant(), 1, 1, timeout_s=1e300), "'timeout_s' = 1e+300"),
    ("powertrain-inertia-text", lambda: am.Powertrain(mass=1.0, inertia="x"), "'inertia' = 'x'"),
    ("powertrain-inertia-empty", lambda: am.Powertrain(mass=1.0, inertia=[]), "'inertia'"),
    ("mount-position-text", lambda: am.Mount(name="a", position="x", elements=PASSIVE.mounts[0].elements),
     "'position' = 'x'"),
    ("mount-rates-short", lambda: am.Mount.voigt("a", [0, 0, 0], [1]), "'stiffness'"),
    ("base-stiffness-empty", lambda: am.Base(mass=1.0, stiffness=[]), "'stiffness'"),
    ("sdof-mass-text", lambda: am.ActiveSDOF(m="x", mount=ACTIVE_MOUNT), "'m' = 'x'"),
    ("parametric-empty", lambda: am.system.parametric_modes(PASSIVE, "front", "r.k", []), "'values' = []"),
]


@pytest.mark.parametrize("case, call, words", CASES, ids=[c[0] for c in CASES])
def test_bad_arguments_raise_the_packages_errors(case, call, words):
    with pytest.raises(ActiveMountError) as info:
        call()
    msg = str(info.value)
    assert isinstance(info.value, ValueError)
    assert words in msg, msg
    assert "\n" not in msg


def test_empty_frequency_arrays_are_shape_errors():
    with pytest.raises(ShapeError):
        MOUNT_D.dynamic_stiffness(np.zeros(0))
