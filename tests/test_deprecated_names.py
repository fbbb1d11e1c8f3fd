"""Former names keep working, warn with the new name, and give the same objects as the new names.

Moved public names and modules (issue 22)
-----------------------------------------
Taken from the git history: every name of an ``__all__`` or a lazy-export
table at c726c26^ (before the io layer) or in a later commit that is no longer
public at its place at HEAD.  The tables are the inventory; ``MOVED_NAMES`` and
``MOVED_MODULES`` in :mod:`activemount.deprecation` must say the same
(``test_the_inventory_is_the_one_the_package_uses``).

Modules removed by the io layer (c726c26), now shims (``module -> successors``):

========================================================  ==============================================================
old module                                                successors
========================================================  ==============================================================
activemount.files                                         activemount.io.files, activemount.io.elements
activemount.shipped                                       activemount.io.shipped
activemount.stiffness_data                                activemount.io.stiffness, activemount.mounts.stiffness_data
activemount.mounts.registry                               activemount.io.elements
activemount.system.loader                                 activemount.io.system
activemount.sweep.spec                                    activemount.io.specs
activemount.synthesis.design                              activemount.io.design
========================================================  ==============================================================

Names moved by the io layer (c726c26); names and objects unchanged:

========================================================  ==============================================================
old                                                       new
========================================================  ==============================================================
activemount.files.load_element                            activemount.io.load_element
activemount.files.read_toml                               activemount.io.read_toml
activemount.shipped.DEFAULT_SYSTEM                        activemount.io.DEFAULT_SYSTEM
activemount.shipped.resolve_system                        activemount.io.resolve_system
activemount.shipped.shipped_dir                           activemount.io.shipped_dir
activemount.shipped.shipped_file                          activemount.io.shipped_file
activemount.stiffness_data.COLUMNS                        activemount.io.stiffness.COLUMNS
activemount.stiffness_data.MIN_POINTS_PER_AMPLITUDE       activemount.mounts.stiffness_data.MIN_POINTS_PER_AMPLITUDE
activemount.stiffness_data.StiffnessData                  activemount.mounts.StiffnessData
activemount.stiffness_data.read_stiffness_data            activemount.io.read_stiffness_data
activemount.stiffness_data.write_stiffness_data           activemount.io.write_stiffness_data
activemount.mounts.registry.MODELS                        activemount.io.MODELS
activemount.mounts.registry.element_from_spec             activemount.io.element_from_spec
activemount.mounts.registry.register_model                activemount.io.register_model
activemount.mounts.registry.take_keys                     activemount.io.elements.take_keys
activemount.system.loader.load_system                     activemount.io.load_system
activemount.system.loader.system_from_dict                activemount.io.system_from_dict
activemount.sweep.spec.OptimizationSpec                   activemount.io.OptimizationSpec
activemount.sweep.spec.SweepSpec                          activemount.io.SweepSpec
activemount.sweep.spec.load_optimization_spec             activemount.io.load_optimization_spec
activemount.sweep.spec.load_sweep_spec                    activemount.io.load_sweep_spec
activemount.synthesis.design.Design                       activemount.io.Design
activemount.synthesis.design.OBJECTIVES                   activemount.io.design.NORMS
activemount.synthesis.design.PLANT_SOURCES                activemount.io.design.PLANT_SOURCES
activemount.synthesis.design.load_design                  activemount.io.load_design
activemount.synthesis.design.register_plant_source        activemount.io.register_plant_source
activemount.synthesis.design.run_design                   activemount.io.run_design
activemount.synthesis.design.weight_from_spec             activemount.io.weight_from_spec
activemount.mounts.MODELS                                 activemount.io.MODELS
activemount.mounts.element_from_spec                      activemount.io.element_from_spec
activemount.mounts.register_model                         activemount.io.register_model
activemount.mounts.read_profile                           activemount.io.read_profile
activemount.mounts.realistic_profile                      activemount.io.realistic_profile
activemount.mounts.excitation.REALISTIC_PROFILE_PATH      activemount.io.profile.REALISTIC_PROFILE_PATH
activemount.mounts.excitation.read_profile                activemount.io.read_profile
activemount.mounts.excitation.realistic_profile           activemount.io.realistic_profile
activemount.system.load_system                            activemount.io.load_system
activemount.system.system_from_dict                       activemount.io.system_from_dict
activemount.sweep.OptimizationSpec                        activemount.io.OptimizationSpec
activemount.sweep.SweepSpec                               activemount.io.SweepSpec
activemount.sweep.load_optimization_spec                  activemount.io.load_optimization_spec
activemount.sweep.load_sweep_spec                         activemount.io.load_sweep_spec
activemount.synthesis.load_design                         activemount.io.load_design
activemount.synthesis.register_plant_source               activemount.io.register_plant_source
activemount.synthesis.run_design                          activemount.io.run_design
activemount.synthesis.weight_from_spec                    activemount.io.weight_from_spec
========================================================  ==============================================================

Names moved later (6b8ddb9, the Table 1(a) reproduction out of mounts):

========================================================  ==============================================================
old                                                       new
========================================================  ==============================================================
activemount.mounts.TABLE1_RISE_TIME_S                     activemount.reproductions.TABLE1_RISE_TIME_S
activemount.mounts.TABLE1_STEPS                           activemount.reproductions.TABLE1_STEPS
activemount.mounts.table1_comparison                      activemount.reproductions.table1_comparison
activemount.mounts.excitation.TABLE1_RISE_TIME_S          activemount.reproductions.TABLE1_RISE_TIME_S
activemount.mounts.excitation.TABLE1_STEPS                activemount.reproductions.TABLE1_STEPS
activemount.mounts.excitation.Table1Case                  activemount.reproductions.Table1Case
activemount.mounts.transient.Table1Comparison             activemount.reproductions.Table1Comparison
activemount.mounts.transient.Table1Row                    activemount.reproductions.Table1Row
activemount.mounts.transient.table1_comparison            activemount.reproductions.table1_comparison
========================================================  ==============================================================

Modules moved into :mod:`activemount.active` and :mod:`activemount.io.outputs` (issue 23), now shims:

========================================================  ==============================================================
old module                                                successors
========================================================  ==============================================================
activemount.active_input                                  activemount.active.limits, activemount.active.sinusoidal,
                                                          activemount.active.optimum
activemount.feedforward                                   activemount.active.feedforward
activemount.sdof                                          activemount.active.sdof
activemount.engine                                        activemount.active.engine
activemount.comparison                                    activemount.active.comparison
activemount.synthesis.device                              activemount.active.device
activemount.cli.outputs                                   activemount.io.outputs
========================================================  ==============================================================

Names moved with them (issue 23); names and objects unchanged:

========================================================  ==============================================================
old                                                       new
========================================================  ==============================================================
activemount.active_input.P_VAPOUR_PA                      activemount.active.P_VAPOUR_PA
activemount.active_input.ActuatorLimits                   activemount.active.ActuatorLimits
activemount.active_input.ActuatorCheck                    activemount.active.ActuatorCheck
activemount.active_input.SinusoidalInputResult            activemount.active.SinusoidalInputResult
activemount.active_input.actuator_limits                  activemount.active.actuator_limits
activemount.active_input.check_actuators                  activemount.active.check_actuators
activemount.active_input.least_squares_bound              activemount.active.least_squares_bound
activemount.active_input.optimal_sinusoidal_input         activemount.active.optimal_sinusoidal_input
activemount.active_input.sinusoidal_response              activemount.active.sinusoidal_response
activemount.active_input.project_onto_discs               activemount.active.project_onto_discs
activemount.active_input.force_outputs                    activemount.active.force_outputs
activemount.feedforward.simulate_fxlms                    activemount.active.feedforward.simulate_fxlms
activemount.feedforward.harmonic_fxlms                    activemount.active.feedforward.harmonic_fxlms
activemount.feedforward.order_sweep                       activemount.active.feedforward.order_sweep
activemount.feedforward.order_amplitudes                  activemount.active.feedforward.order_amplitudes
activemount.feedforward.convergence_cycles                activemount.active.feedforward.convergence_cycles
activemount.feedforward.harmonic_convergence_cycles       activemount.active.feedforward.harmonic_convergence_cycles
activemount.feedforward.sample_rate_rule                  activemount.active.feedforward.sample_rate_rule
activemount.feedforward.FxLMSInfo                         activemount.active.feedforward.FxLMSInfo
activemount.feedforward.HarmonicFxLMSResult               activemount.active.feedforward.HarmonicFxLMSResult
activemount.feedforward.OrderSweepResult                  activemount.active.feedforward.OrderSweepResult
activemount.feedforward.EngineOrderResult                 activemount.active.feedforward.EngineOrderResult
activemount.feedforward.run_engine_orders                 activemount.active.feedforward.run_engine_orders
activemount.feedforward.FxLMSDivergenceError              activemount.active.feedforward.FxLMSDivergenceError
activemount.feedforward.FxLMSDivergenceWarning            activemount.active.feedforward.FxLMSDivergenceWarning
activemount.feedforward.DEFAULT_STEP_SIZE                 activemount.active.feedforward.DEFAULT_STEP_SIZE
activemount.feedforward.SAMPLES_PER_CYCLE                 activemount.active.feedforward.SAMPLES_PER_CYCLE
activemount.sdof.ActiveSDOF                               activemount.active.ActiveSDOF
activemount.sdof.STANDARD_GRAVITY                         activemount.active.sdof.STANDARD_GRAVITY
activemount.engine.OrderTorque                            activemount.active.OrderTorque
activemount.engine.Engine                                 activemount.active.Engine
activemount.engine.SpeedProfile                           activemount.active.SpeedProfile
activemount.engine.order_frequency_hz                     activemount.active.order_frequency_hz
activemount.engine.demodulate                             activemount.active.demodulate
activemount.engine.order_track                            activemount.active.order_track
activemount.engine.slider_crank_order_torques             activemount.active.slider_crank_order_torques
activemount.engine.inline_four                            activemount.active.inline_four
activemount.engine.with_orders                            activemount.active.with_orders
activemount.comparison.ComparisonLine                     activemount.active.ComparisonLine
activemount.comparison.ActiveControlComparison            activemount.active.ActiveControlComparison
activemount.comparison.EngineOrderComparison              activemount.active.EngineOrderComparison
activemount.comparison.compare_active_control             activemount.active.compare_active_control
activemount.comparison.compare_engine_orders              activemount.active.compare_engine_orders
activemount.comparison.AMPLIFICATION_BAND_HZ              activemount.active.comparison.AMPLIFICATION_BAND_HZ
activemount.comparison.BAND_POINTS                        activemount.active.comparison.BAND_POINTS
activemount.comparison.PLOT_POINTS                        activemount.active.comparison.PLOT_POINTS
activemount.comparison.TABLE_RPM                          activemount.active.comparison.TABLE_RPM
activemount.synthesis.device.SystemDevice                 activemount.active.SystemDevice
activemount.cli.outputs.check_outputs                     activemount.io.outputs.check_outputs
activemount.cli.outputs.check_output_file                 activemount.io.outputs.check_output_file
activemount.cli.outputs.check_figure_file                 activemount.io.outputs.check_figure_file
activemount.cli.outputs.check_output_dir                  activemount.io.outputs.check_output_dir
activemount.cli.outputs.figure_formats                    activemount.io.outputs.figure_formats
activemount.cli.outputs.FILE_OPTIONS                      activemount.io.outputs.FILE_OPTIONS
activemount.cli.outputs.FIGURE_OPTIONS                    activemount.io.outputs.FIGURE_OPTIONS
activemount.cli.outputs.INPUT_OPTIONS                     activemount.io.outputs.INPUT_OPTIONS
activemount.synthesis.SystemDevice                        activemount.active.SystemDevice
========================================================  ==============================================================

``activemount.synthesis.design.OBJECTIVES`` moved, and was renamed later (below).

Names renamed in place (issue 23, one name per quantity); ``RENAMED_NAMES`` in
:mod:`activemount.deprecation` must say the same:

========================================================  ==============================================================
old                                                       renamed
========================================================  ==============================================================
activemount.mounts.load_sensing.LoadSensingError          activemount.mounts.load_sensing.LoadSensingAccuracy
activemount.synthesis.preconditions.OBJECTIVES            activemount.synthesis.preconditions.NORMS
activemount.io.design.OBJECTIVES                          activemount.io.design.NORMS
activemount.sweep.optimize.Objective                      activemount.sweep.optimize.Goal
activemount.sweep.Objective                               activemount.sweep.Goal
========================================================  ==============================================================

Changed call forms: ``estimate_quasilinear(path)`` (a file path for ``data``;
now a :class:`~activemount.mounts.StiffnessData`) and
``StiffnessData.write_csv(path)`` (now ``activemount.io.write_stiffness_data``)
work again with a warning.  Names that left an ``__all__`` but stay importable
where they were (``activemount.io.exports.signal_unit``, the ``activemount.io.fmu``
submodules' helpers) need no shim; ``mounts.ACTIVE_PRESETS``,
``mounts.hydraulic.PRESETS`` and ``sdof.SinusoidalOptimum`` had their warnings
already (tests/test_presets.py, tests/test_sdof.py).
"""

from __future__ import annotations

import dataclasses
import importlib
import re
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

from activemount._lazy import lazy_exports
from activemount.deprecation import MOVED_MODULES, MOVED_NAMES, RENAMED_NAMES, moved_module
from activemount.errors import (
    ActiveMountDeprecationWarning,
    ActiveMountWarning,
    DataFileError,
    ParameterError,
    SystemFileError,
)
from activemount.io import element_from_spec
from activemount.mounts import (
    ACTIVE_MOUNT_D,
    MOUNT_D,
    PIEZO_MOUNT,
    HydraulicActiveMount,
    PiezoActiveMount,
)

F = np.geomspace(0.5, 500.0, 60)


def _same_mount(a, b):
    """Equal fields, and the same cross-point stiffnesses and state-space block."""
    assert type(a) is type(b) and a == b
    np.testing.assert_array_equal(a.K_TP(F), b.K_TP(F))
    np.testing.assert_array_equal(a.K_TA(F), b.K_TA(F))
    sa, sb = a.statespace(), b.statespace()
    for m in "ABCD":
        np.testing.assert_array_equal(getattr(sa, m), getattr(sb, m))


# ------------------------------------------------------------ active mounts
HYDRAULIC_RENAMES = {"c_r": "b_r", "A_T": "A_r"}
PIEZO_RENAMES = {"c_s": "b_s", "c_L": "b_L", "c_r": "b_r"}
CASES = [(ACTIVE_MOUNT_D, HYDRAULIC_RENAMES), (PIEZO_MOUNT, PIEZO_RENAMES)]
IDS = ["hydraulic", "piezo"]


@pytest.mark.parametrize("mount, renames", CASES, ids=IDS)
def test_old_constructor_keywords_warn_and_build_the_same_mount(mount, renames):
    new = {f.name: getattr(mount, f.name) for f in dataclasses.fields(mount)}
    old = {next((o for o, n in renames.items() if n == k), k): v for k, v in new.items()}
    assert set(old) - set(new) == set(renames)
    with pytest.warns(DeprecationWarning) as rec:
        built = type(mount)(**old)
    messages = " ".join(str(w.message) for w in rec)
    for o, n in renames.items():
        assert f"'{o}' is deprecated; use '{n}'" in messages
    _same_mount(built, type(mount)(**new))
    _same_mount(built, mount)


@pytest.mark.parametrize("mount, renames", CASES, ids=IDS)
def test_old_names_in_replace_and_as_attributes(mount, renames):
    for old, new in renames.items():
        value = 1.5 * getattr(mount, new)
        with pytest.warns(DeprecationWarning, match=f"'{old}' is deprecated; use '{new}'"):
            via_old = mount.replace(**{old: value})
        _same_mount(via_old, mount.replace(**{new: value}))
        assert getattr(via_old, new) == value
        with pytest.warns(DeprecationWarning, match=f"attribute '{old}' is deprecated; use '{new}'"):
            assert getattr(via_old, old) == value


@pytest.mark.parametrize("mount, renames", CASES, ids=IDS)
def test_old_and_new_name_together_is_an_error(mount, renames):
    old, new = next(iter(renames.items()))
    with pytest.raises(ParameterError, match=f"'{old}' \\(deprecated\\) and '{new}'"):
        mount.replace(**{old: 1.0, new: 1.0})


def test_old_keys_in_file_tables_warn_and_build_the_same_mount():
    hyd = {"model": "active-hydraulic", "k_r": MOUNT_D.k_r, "c_r": MOUNT_D.b_r, "A_T": MOUNT_D.A_r,
           "A_A": ACTIVE_MOUNT_D.A_A, "C_1": MOUNT_D.C_1, "C_2": MOUNT_D.C_2, "I_i": MOUNT_D.I_i, "R_i": MOUNT_D.R_i}
    with pytest.warns(DeprecationWarning) as rec:
        _same_mount(element_from_spec(hyd, where="w"), ACTIVE_MOUNT_D.with_actuator(None))
    assert sorted(str(w.message) for w in rec) == ["w: key 'A_T' is deprecated; use 'A_r'",
                                                   "w: key 'c_r' is deprecated; use 'b_r'"]
    with pytest.warns(DeprecationWarning, match=r"key 'c_L' is deprecated; use 'b_L'"):
        e = element_from_spec({"model": "active-piezo", "preset": "piezo_mount", "c_L": 75.0}, where="w")
    _same_mount(e, PIEZO_MOUNT.replace(b_L=75.0))
    with pytest.raises(SystemFileError, match=r"w: keys 'c_r' \(deprecated\) and 'b_r'"):
        element_from_spec({"model": "active-hydraulic", "preset": "active_mount_D", "c_r": 1.0, "b_r": 1.0},
                          where="w")


def test_one_name_for_the_rubber_in_passive_and_active_hydraulic_mounts():
    # the same quantity has the same name: the active mount's passive part is Mount D, field by field
    shared = {"k_r", "b_r", "A_r", "C_1", "C_2", "I_i", "R_i"}
    assert shared <= {f.name for f in dataclasses.fields(HydraulicActiveMount)}
    assert {f.name for f in dataclasses.fields(PiezoActiveMount)} >= {"k_r", "b_r"}
    assert ACTIVE_MOUNT_D.passive == MOUNT_D
    assert all(getattr(ACTIVE_MOUNT_D, n) == getattr(MOUNT_D, n) for n in shared)


# ------------------------------------------------------------- DesignResult
def test_design_result_names_the_generalized_plant_and_its_physical_state_space():
    from _synthesis_problems import dgkf_scalar

    from activemount.synthesis import GeneralizedPlant, hinf, hinf_norm, lower_lft
    from activemount.synthesis.plant import _ss

    P, gamma_opt, _ = dgkf_scalar(1.0)
    r = hinf(P, nmeas=1, ncon=1, method="riccati")
    assert isinstance(r.generalized_plant, GeneralizedPlant)
    with pytest.warns(DeprecationWarning, match="attribute 'plant' is deprecated; use 'generalized_plant'"):
        assert r.plant is r.generalized_plant
    # the plain state space and the physical controller close the same loop the design reports
    Pp = r.physical_generalized_plant
    assert Pp is r.generalized_plant.physical
    cl = _ss(*lower_lft(Pp, r.controller, r.nmeas, r.ncon), r.generalized_plant.w, r.generalized_plant.z)
    assert hinf_norm(cl) == pytest.approx(r.achieved_norm, rel=1e-6)
    # no controller beats the closed-form optimum; the norm is measured to 1e-10 (ab13dd): 1e-6 leaves 1e4
    assert gamma_opt * (1 - 1e-6) <= r.achieved_norm


# ------------------------------------------------------------ torque_nm, ax
@pytest.fixture(scope="module")
def active_system():
    import activemount as am

    from helpers import REPO

    return am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml")


def test_torque_keyword_is_deprecated_for_torque_nm(active_system):
    from activemount.active import optimal_sinusoidal_input, sinusoidal_response

    f = np.linspace(5.0, 50.0, 10)
    new = optimal_sinusoidal_input(active_system, f, torque_nm=80.0)
    with pytest.warns(DeprecationWarning, match="optimal_sinusoidal_input: keyword 'torque' is deprecated; "
                                                "use 'torque_nm'"):
        old = optimal_sinusoidal_input(active_system, f, torque=80.0)
    np.testing.assert_array_equal(old.command, new.command)
    assert new.torque_nm == 80.0 and new.to_dict()["torque_nm"] == 80.0
    with pytest.warns(DeprecationWarning, match="attribute 'torque' is deprecated; use 'torque_nm'"):
        assert old.torque == 80.0
    # linear in the torque: the forces at 80 N m are 80 times those at 1 N m
    unit = sinusoidal_response(active_system, f, 0.0, 0.0)
    with pytest.warns(DeprecationWarning, match="sinusoidal_response: keyword 'torque'"):
        r = sinusoidal_response(active_system, f, 0.0, 0.0, torque=80.0)
    np.testing.assert_allclose(r.forces_passive, 80.0 * unit.forces_passive, rtol=1e-12)
    with pytest.raises(ParameterError, match="'torque' \\(deprecated\\) and 'torque_nm'"):
        optimal_sinusoidal_input(active_system, f, torque=1.0, torque_nm=1.0)


def test_axes_keyword_is_deprecated_for_ax(active_system):
    from activemount.active import optimal_sinusoidal_input
    from activemount.active.sdof import ActiveSDOF
    from activemount.plotting import new_figure, plot_cross_point, plot_stiffness

    fig, axs = new_figure(2, 1)
    with pytest.warns(DeprecationWarning, match="plot_stiffness: keyword 'axes' is deprecated; use 'ax'"):
        assert plot_stiffness([MOUNT_D], F, axes=axs) is fig
    assert len(axs[0].lines) == 1
    assert plot_cross_point([ACTIVE_MOUNT_D], F, ax=axs) is fig and len(axs[0].lines) == 3
    res = optimal_sinusoidal_input(active_system, np.linspace(5.0, 50.0, 10))
    fig3, axs3 = new_figure(3, 1)
    with pytest.warns(DeprecationWarning, match="SinusoidalInputResult.plot: keyword 'axes'"):
        assert res.plot(axes=axs3) is fig3
    sdof = ActiveSDOF(m=35.0, mount=ACTIVE_MOUNT_D)
    fig3b, axs3b = new_figure(3, 1)
    with pytest.warns(DeprecationWarning, match="ActiveSDOF.plot_transmitted_force: keyword 'axes'"):
        assert sdof.plot_transmitted_force(np.linspace(5.0, 50.0, 10), axes=axs3b) is fig3b
    import matplotlib.pyplot as plt

    for f in (fig, fig3, fig3b):
        plt.close(f)


# ------------------------------------------------ Table 1(a) of the review: "seed" names (issue 12)
def test_table1_case_seed_fields_are_deprecated_for_review_fields():
    from activemount.reproductions import TABLE1_STEPS, Table1Case

    up = TABLE1_STEPS[0]
    assert (up.review_from_mm, up.review_to_mm) == (-3.7, 0.0)
    with pytest.warns(DeprecationWarning, match="Table1Case: attribute 'seed_from_mm' is deprecated; "
                                                "use 'review_from_mm'"):
        assert up.seed_from_mm == -3.7
    with pytest.warns(DeprecationWarning, match="keyword 'seed_to_mm' is deprecated; use 'review_to_mm'"):
        old = Table1Case(up.label, review_from_mm=-3.7, seed_to_mm=0.0, C1e_overshoot=up.C1e_overshoot,
                         C1e_decay=up.C1e_decay)
    assert old == up and not old.loading
    with pytest.raises(ParameterError, match="'seed_to_mm' \\(deprecated\\) and 'review_to_mm'"):
        Table1Case(up.label, review_from_mm=-3.7, review_to_mm=0.0, seed_to_mm=0.0, C1e_overshoot=1e-11,
                   C1e_decay=1e-11)


def test_table1_dict_keys_and_plot_keyword_seed_are_deprecated():
    import matplotlib.pyplot as plt

    from activemount.mounts import simulate, step_excitation
    from activemount.plotting.transients import plot_transients
    from activemount.reproductions import TABLE1_STEPS, Table1Comparison, Table1Row

    r = simulate(MOUNT_D, step_excitation(0.0, 3.7, 0.01), 0.1, dt=1e-3)
    row = Table1Row(TABLE1_STEPS[2], 1.1e-11, 2.4e-11, r)
    (d,) = Table1Comparison([row], 0.01).as_dicts()
    assert d["review_overshoot"] == 1.09e-11 and d["review_decay"] == 2.39e-11 and "seed_decay" not in d
    with pytest.warns(DeprecationWarning, match="Table1Comparison.as_dicts: key 'seed_overshoot' is deprecated"):
        assert d["seed_overshoot"] == d["review_overshoot"]
    with pytest.raises(KeyError):
        d["no_such_key"]
    new = plot_transients([r], review_sign=True)
    with pytest.warns(DeprecationWarning, match="plot_transients: keyword 'seed_sign' is deprecated; "
                                                "use 'review_sign'"):
        old = plot_transients([r], seed_sign=True)
    plain = plot_transients([r])
    x_new, x_old, x_plain = (f.axes[0].lines[0].get_ydata() for f in (new, old, plain))
    np.testing.assert_array_equal(x_old, x_new)
    np.testing.assert_array_equal(x_new, -x_plain)  # the review's sign is the negative of the package's
    assert np.max(x_plain) == pytest.approx(3.7)
    for f in (new, old, plain):
        plt.close(f)


# ------------------------------------------------- moved names and modules (issue 22)
def _inventory():
    """(names, modules, renamed) of the tables in this module's docstring: {old: new}, {old module: (successors,)}
    and {old: renamed}."""
    names, modules, renamed, kind, last = {}, {}, {}, None, None
    for line in __doc__.splitlines():
        words = line.split()
        if line[:1] == " " and kind == "modules" and last:  # a successor list continued on the next line
            modules[last] += tuple(n.strip() for n in " ".join(words).split(",") if n.strip())
            continue
        if words[:1] == ["old"] or not words or line.startswith("="):
            kind = {"old module": "modules", "old new": "names", "old renamed": "renamed"}.get(" ".join(words[:2]),
                                                                                              kind)
            continue
        if len(words) >= 2 and words[0].startswith("activemount.") and kind:
            old, new = words[0], " ".join(words[1:])
            if kind == "modules":
                modules[old] = tuple(n.strip() for n in new.split(",") if n.strip())
                last = old
            else:
                {"names": names, "renamed": renamed}[kind][old] = new
    return names, modules, renamed


NAMES_MOVED, MODULES_MOVED, NAMES_RENAMED = _inventory()
#: Base names renamed in place (issue 23): a moved name may have been renamed at its new home afterwards.
BASE_RENAMED = {o.rsplit(".", 1)[1]: n.rsplit(".", 1)[1] for o, n in NAMES_RENAMED.items()}


def _resolve(dotted):
    """The object a current dotted name stands for, imported the ordinary way."""
    home, attr = dotted.rsplit(".", 1)
    return getattr(importlib.import_module(home), attr)


def _from_import(module, name):
    """``from module import name`` compiled as this file, so a warning's filename is checked."""
    ns = {}
    exec(compile(f"from {module} import {name} as got", __file__, "exec"), ns)
    return ns["got"]


def test_the_inventory_is_the_one_the_package_uses():
    assert len(NAMES_MOVED) == 112 and len(MODULES_MOVED) == 14  # the docstring tables parsed in full
    assert NAMES_MOVED == MOVED_NAMES
    assert MODULES_MOVED == MOVED_MODULES
    assert len(NAMES_RENAMED) == 5 and NAMES_RENAMED == RENAMED_NAMES
    # the 18 names and 7 modules the io layer removed without a shim, as issue 22 counts them
    io_layer = [o for o, n in NAMES_MOVED.items() if o.rsplit(".", 1)[0] not in MODULES_MOVED
                and not n.startswith(("activemount.reproductions.", "activemount.active."))]
    assert len(io_layer) == 18, io_layer


@pytest.mark.parametrize("old, new", sorted(NAMES_MOVED.items()), ids=sorted(NAMES_MOVED))
def test_moved_name_works_from_its_old_place_and_warns_with_the_new_one(old, new):
    module, name = old.rsplit(".", 1)
    assert new.rsplit(".", 1)[1] == BASE_RENAMED.get(name, name)  # moved, not renamed (but renamed later)
    expected = _resolve(new)
    message = f"{module}: name '{name}' is deprecated; use '{new}'"
    with pytest.warns(ActiveMountDeprecationWarning) as rec:
        got = _from_import(module, name)
    assert got is expected
    assert [str(w.message) for w in rec] == [message]  # one warning for one import, not two
    assert rec[0].filename == __file__  # it points at the importing line
    with pytest.warns(ActiveMountDeprecationWarning, match=re.escape(message)):
        assert getattr(importlib.import_module(module), name) is expected


@pytest.mark.parametrize("old, new", sorted(NAMES_MOVED.items()), ids=sorted(NAMES_MOVED))
def test_moved_name_is_neither_exported_nor_listed_at_its_old_place(old, new):
    module, name = old.rsplit(".", 1)
    mod = importlib.import_module(module)
    assert name not in mod.__all__ and name not in dir(mod)
    home = importlib.import_module(new.rsplit(".", 1)[0])
    assert new.rsplit(".", 1)[1] in home.__all__  # the new place is public


@pytest.mark.parametrize("new", sorted(set(NAMES_MOVED.values())))
def test_new_names_do_not_warn(new):
    home, name = new.rsplit(".", 1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _from_import(home, name) is _resolve(new)


@pytest.mark.parametrize("old", sorted(MODULES_MOVED), ids=sorted(MODULES_MOVED))
def test_moved_module_imports_quietly_and_resolves_its_names(old):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        shim = importlib.import_module(old)
    assert shim.__all__ == []
    names = {o.rsplit(".", 1)[1]: n for o, n in NAMES_MOVED.items() if o.rsplit(".", 1)[0] == old}
    assert names and not set(names) & set(dir(shim))
    for name, new in names.items():
        with pytest.warns(ActiveMountDeprecationWarning, match=re.escape(f"{old}: name '{name}' is deprecated; "
                                                                         f"use '{new}'")):
            assert getattr(shim, name) is _resolve(new)
        # the successors named for the module hold the name (at the module or its package)
        assert any(new.startswith(s.rsplit(".", 1)[0]) for s in MODULES_MOVED[old])
    with pytest.raises(AttributeError, match=f"module '{old}' has no attribute 'no_such_name'"):
        shim.no_such_name  # noqa: B018


@pytest.mark.parametrize("old", sorted(MODULES_MOVED), ids=sorted(MODULES_MOVED))
def test_moved_module_is_a_deprecated_attribute_of_its_package(old, monkeypatch):
    parent_name, child = old.rsplit(".", 1)
    parent = importlib.import_module(parent_name)
    shim = importlib.import_module(old)
    # importing the shim set the attribute; without it the package's __getattr__ answers
    monkeypatch.delitem(parent.__dict__, child, raising=False)
    successors = "' or '".join(MODULES_MOVED[old])
    with pytest.warns(ActiveMountDeprecationWarning,
                      match=re.escape(f"{parent_name}: module '{child}' is deprecated; use '{successors}'")):
        assert getattr(parent, child) is shim
    assert child not in dir(parent) and child not in parent.__all__


def test_the_deprecation_warning_is_a_package_warning_and_a_deprecation_warning():
    # pyproject's filterwarnings turns the package's warnings into errors: no test uses an old name unnoticed
    assert issubclass(ActiveMountDeprecationWarning, DeprecationWarning)
    assert issubclass(ActiveMountDeprecationWarning, ActiveMountWarning)


def test_lazy_exports_refuse_a_name_both_exported_and_deprecated():
    with pytest.raises(ValueError, match=r"pkg: names \['x'\] are both exported and deprecated"):
        lazy_exports("pkg", {".m": ["x"]}, deprecated={"x": "activemount.io.read_toml"})
    with pytest.raises(ValueError, match="activemount.io: not a moved module"):
        moved_module("activemount.io")


# --------------------------------------------------------- changed call forms
@pytest.fixture(scope="module")
def measured():
    from activemount.io import read_stiffness_data

    from helpers import REPO

    path = REPO / "data" / "mount_D_like_stiffness.csv"
    return path, read_stiffness_data(path)


def test_estimate_quasilinear_of_a_path_warns_and_fits_the_file(measured):
    from activemount.mounts import estimate_quasilinear

    path, data = measured
    with pytest.warns(ActiveMountDeprecationWarning, match=re.escape(
            "estimate_quasilinear: a file path as 'data' is deprecated; use "
            "'activemount.io.read_stiffness_data(path)'")) as rec:
        old = estimate_quasilinear(str(path))
    assert rec[0].filename == __file__
    new = estimate_quasilinear(data)
    # the same data and the same deterministic solve: the same numbers, bit for bit
    f = np.geomspace(1.0, 50.0, 20)
    for X in new.amplitudes_mm:
        np.testing.assert_array_equal(old.dynamic_stiffness(f, X), new.dynamic_stiffness(f, X))
    with pytest.warns(ActiveMountDeprecationWarning):
        assert estimate_quasilinear(path).fit.to_dict() == new.fit.to_dict()  # a Path as well as a str


def test_estimate_quasilinear_of_a_bad_path_or_type_says_what(tmp_path):
    from activemount.mounts import estimate_quasilinear

    missing = tmp_path / "nope.csv"
    with pytest.warns(ActiveMountDeprecationWarning), pytest.raises(DataFileError, match=re.escape(str(missing))):
        estimate_quasilinear(missing)
    with pytest.raises(ParameterError, match="parameter 'data' must be StiffnessData, got dict"):
        estimate_quasilinear({})


def test_stiffness_data_write_csv_warns_and_writes_what_the_io_writer_writes(measured, tmp_path):
    from activemount.io import write_stiffness_data

    _, data = measured
    with pytest.warns(ActiveMountDeprecationWarning, match=re.escape(
            "StiffnessData: method 'write_csv' is deprecated; use 'activemount.io.write_stiffness_data")) as rec:
        written = data.write_csv(tmp_path / "old.csv", comment="one\ntwo")
    assert rec[0].filename == __file__
    assert written == tmp_path / "old.csv"
    write_stiffness_data(tmp_path / "new.csv", data, comment="one\ntwo")
    assert (tmp_path / "old.csv").read_bytes() == (tmp_path / "new.csv").read_bytes()


# ------------------------------------------------- subpackages and modules as attributes
@pytest.mark.slow
def test_every_subpackage_and_public_module_is_an_attribute_of_its_package():
    # in a fresh interpreter, before anything else is imported: the package's lazy table (its dir()) lists the
    # child, and the attribute is the module; `import activemount; activemount.cli` was an AttributeError
    from helpers import REPO

    pkg = REPO / "activemount"
    subpackages = sorted(".".join(p.parent.relative_to(REPO).parts) for p in pkg.rglob("__init__.py"))
    top = sorted(f"activemount.{p.stem}" for p in pkg.glob("*.py") if not p.stem.startswith("_"))
    shims = set(MODULES_MOVED)
    targets = [t for t in subpackages + top if t != "activemount" and t not in shims]
    assert {"activemount.cli", "activemount.io", "activemount.io.fmu", "activemount.sweep"} <= set(targets)
    code = textwrap.dedent(f"""
        import importlib, sys
        targets = {targets!r}
        bad = []
        for t in sorted(targets, key=lambda t: t.count(".")):
            parent, child = t.rsplit(".", 1)
            p = importlib.import_module(parent)
            if t not in sys.modules and child not in dir(p):
                bad.append(t + " not listed")
        for t in targets:
            parent, child = t.rsplit(".", 1)
            try:
                ok = getattr(importlib.import_module(parent), child) is importlib.import_module(t)
            except AttributeError as exc:
                ok = exc
            if ok is not True:
                bad.append(f"{{t}}: {{ok}}")
        print("; ".join(bad))
    """)
    out = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", code], capture_output=True,
                         text=True, timeout=120, cwd=REPO)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == ""


# ------------------------------------------------ a limit is named *_limit_* (issue 23)
LIMIT_RENAMES = {"stroke_m": "stroke_limit_m", "peak_force_n": "force_limit_n",
                 "min_pressure_pa": "min_pressure_limit_pa"}


@pytest.mark.parametrize("old, new", sorted(LIMIT_RENAMES.items()), ids=sorted(LIMIT_RENAMES))
def test_actuator_limit_fields_keep_their_old_names(active_system, old, new):
    from activemount.active import ActuatorLimits, actuator_limits

    lim = actuator_limits(active_system)[0]
    with pytest.warns(DeprecationWarning, match=f"ActuatorLimits: attribute '{old}' is deprecated; use '{new}'"):
        assert getattr(lim, old) == getattr(lim, new)
    fields = {f.name: getattr(lim, f.name) for f in dataclasses.fields(lim)}
    fields[old] = fields.pop(new)
    with pytest.warns(DeprecationWarning, match=f"ActuatorLimits: keyword '{old}' is deprecated"):
        assert ActuatorLimits(**fields) == lim
    fields[new] = fields[old]
    with pytest.raises(ParameterError, match=f"'{old}' \\(deprecated\\) and '{new}'"):
        ActuatorLimits(**fields)


@pytest.mark.parametrize("old, new, value", [("stroke_m", "stroke_limit_m", 2e-3),
                                             ("peak_force_n", "force_limit_n", 150.0),
                                             ("min_pressure_pa", "min_pressure_limit_pa", 5e3)],
                         ids=["stroke", "force", "pressure"])
def test_old_keys_of_a_limits_dict_warn_and_give_the_same_limits(active_system, old, new, value):
    from activemount.active import actuator_limits

    with pytest.warns(DeprecationWarning, match=f"limits: key '{old}' is deprecated; use '{new}'"):
        common = actuator_limits(active_system, {old: value})
    with pytest.warns(DeprecationWarning, match=f"limits\\['engine_u'\\]: key '{old}' is deprecated"):
        per_input = actuator_limits(active_system, {"engine_u": {old: value}})
    assert common == per_input == actuator_limits(active_system, {new: value})
    assert getattr(common[0], new) == value


def test_old_limit_key_of_a_control_file_warns_naming_the_file(tmp_path):
    from activemount.io.control import load_control_spec

    from helpers import REPO

    text = (REPO / "designs" / "engine_orders.toml").read_text().replace(
        'system = "../systems/', f'system = "{(REPO / "systems").as_posix()}/')
    new = tmp_path / "new.toml"
    new.write_text(text + "\n[limits]\nstroke_limit_m = 0.5e-3\n")
    old = tmp_path / "old.toml"
    old.write_text(text + "\n[limits]\nstroke_m = 0.5e-3\n")
    with pytest.warns(DeprecationWarning, match=f"{re.escape(str(old))}.*key 'stroke_m' is deprecated; "
                                                "use 'stroke_limit_m'"):
        spec = load_control_spec(old)
    # exact: the value is the one written in the file, under its current key
    assert spec.limits == load_control_spec(new).limits == {"stroke_limit_m": 0.5e-3}


def test_device_bound_keeps_the_stroke_keyword(active_system):
    from activemount.active import SystemDevice

    device = SystemDevice(active_system)
    f = np.linspace(10.0, 40.0, 4)
    with pytest.warns(DeprecationWarning, match="keyword 'stroke_m' is deprecated; use 'stroke_limit_m'"):
        old = device.bound(f, ["engine_Fr"], 100.0, stroke_m=0.5e-3)
    assert old is device.bound(f, ["engine_Fr"], 100.0, stroke_limit_m=0.5e-3)  # the same cached bound


def test_time_windows_end_in_s_and_the_piston_stroke_is_named():
    from activemount.active.engine import demodulate, slider_crank_order_torques

    t = np.linspace(0.0, 1.0, 2001)
    phi = 2 * np.pi * 10.0 * t  # 600 rpm
    y = np.cos(2 * phi + 0.3)
    new = demodulate(t, y, phi, 2.0, t_start_s=0.2, t_end_s=0.9)
    with pytest.warns(DeprecationWarning, match="keyword 't_start' is deprecated; use 't_start_s'"):
        assert demodulate(t, y, phi, 2.0, t_start=0.2, t_end_s=0.9) == new
    with pytest.warns(DeprecationWarning, match="keyword 't_end' is deprecated; use 't_end_s'"):
        assert demodulate(t, y, phi, 2.0, t_start_s=0.2, t_end=0.9) == new
    rpm = [1500.0, 3000.0]
    with pytest.warns(DeprecationWarning, match="keyword 'stroke_m' is deprecated; use 'piston_stroke_m'"):
        old = slider_crank_order_torques(rpm, (2.0,), stroke_m=0.09, n_samples=720)
    same = slider_crank_order_torques(rpm, (2.0,), piston_stroke_m=0.09, n_samples=720)
    np.testing.assert_array_equal(old["amplitude_nm"], same["amplitude_nm"])


# ------------------------------------------------- names renamed in place (issue 23, one name per quantity)
@pytest.mark.parametrize("old, new", sorted(NAMES_RENAMED.items()), ids=sorted(NAMES_RENAMED))
def test_renamed_name_works_at_its_place_and_warns_with_the_new_one(old, new):
    module, name = old.rsplit(".", 1)
    expected = _resolve(new)
    message = f"{module}: name '{name}' is deprecated; use '{new}'"
    with pytest.warns(ActiveMountDeprecationWarning) as rec:
        got = _from_import(module, name)
    assert got is expected
    assert [str(w.message) for w in rec] == [message]
    assert rec[0].filename == __file__
    with pytest.warns(ActiveMountDeprecationWarning, match=re.escape(message)):
        assert getattr(importlib.import_module(module), name) is expected
    mod = importlib.import_module(module)
    assert name not in mod.__all__ and name not in dir(mod)
    assert new.rsplit(".", 1)[1] in importlib.import_module(new.rsplit(".", 1)[0]).__all__
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _from_import(*new.rsplit(".", 1)) is expected


def test_the_new_names_of_the_renamed_say_what_they_are():
    from activemount.io.design import NORMS
    from activemount.mounts import LoadSensedMount, LoadSensingAccuracy
    from activemount.results import Result
    from activemount.synthesis.preconditions import NORMS as PRECONDITION_NORMS

    assert NORMS == PRECONDITION_NORMS == ("hinf", "h2", "lqg")
    acc = LoadSensedMount(MOUNT_D).sensing_error(F)
    assert type(acc) is LoadSensingAccuracy and isinstance(acc, Result) and not isinstance(acc, Exception)


def _warns_renamed(old, new, what="keyword"):
    return pytest.warns(ActiveMountDeprecationWarning, match=f"{what} '{re.escape(old)}' is deprecated; "
                                                             f"use '{re.escape(new)}'")


# -- Actuator.peak_force_n -> force_limit_n (a limit, like stroke_limit_m)
def test_actuator_peak_force_n_is_deprecated_for_force_limit_n():
    from activemount.mounts import Actuator

    new = Actuator(stroke_limit_m=1e-3, force_limit_n=200.0)
    with _warns_renamed("peak_force_n", "force_limit_n"):
        old = Actuator(stroke_limit_m=1e-3, peak_force_n=200.0)
    assert old == new and old.force_limit_n == 200.0
    with _warns_renamed("peak_force_n", "force_limit_n", "attribute"):
        assert new.peak_force_n == 200.0
    with pytest.raises(ParameterError, match=r"'peak_force_n' \(deprecated\) and 'force_limit_n'"):
        Actuator(peak_force_n=1.0, force_limit_n=1.0)
    # the element's property too (it reads its actuator's)
    assert ACTIVE_MOUNT_D.force_limit_n == ACTIVE_MOUNT_D.actuator.force_limit_n == 200.0
    with pytest.warns(ActiveMountDeprecationWarning, match="ActiveElement: attribute 'peak_force_n'"):
        assert PIEZO_MOUNT.peak_force_n == PIEZO_MOUNT.force_limit_n


def test_actuator_file_key_peak_force_n_warns_naming_the_file():
    table = {"model": "active-piezo", "preset": "piezo_mount",
             "actuator": {"stroke_limit_m": PIEZO_MOUNT.stroke_limit_m, "peak_force_n": PIEZO_MOUNT.force_limit_n}}
    with pytest.warns(ActiveMountDeprecationWarning,
                      match=re.escape("f.toml: mounts[0].actuator: key 'peak_force_n' is deprecated; "
                                      "use 'force_limit_n'")):
        e = element_from_spec(table, where="f.toml: mounts[0]")
    assert e == PIEZO_MOUNT
    table["actuator"]["force_limit_n"] = 1.0
    with pytest.raises(SystemFileError, match=r"keys 'peak_force_n' \(deprecated\) and 'force_limit_n'"):
        element_from_spec(table, where="w")


# -- t_end -> t_end_s
def _same_response(a, b):
    np.testing.assert_array_equal(a.time, b.time)
    np.testing.assert_array_equal(a.outputs, b.outputs)


@pytest.mark.parametrize("call", ["simulate", "compare_models"])
def test_t_end_keyword_is_deprecated_for_t_end_s(call):
    from activemount.mounts import compare_models, simulate, step_excitation

    step = step_excitation(0.0, 1.0, 0.01)
    fn = {"simulate": lambda **kw: simulate(MOUNT_D, step, dt=1e-3, **kw),
          "compare_models": lambda **kw: compare_models([MOUNT_D], step, dt=1e-3, **kw).responses[0]}[call]
    new = fn(t_end_s=0.05)
    with _warns_renamed("t_end", "t_end_s"):
        old = fn(t_end=0.05)
    _same_response(old, new)
    assert new.time[-1] == 0.05
    with pytest.raises(ParameterError, match=r"'t_end' \(deprecated\) and 't_end_s'"):
        fn(t_end=0.05, t_end_s=0.05)


def test_table1_comparison_and_check_time_take_t_end_s(monkeypatch):
    import activemount.reproductions as rep
    from activemount.io import realistic_profile
    from activemount.mounts import step_excitation

    step = step_excitation(0.0, 1.0, 0.01)
    seen = []
    monkeypatch.setattr(rep, "simulate", lambda model, exc, t_end_s, **kw: seen.append(t_end_s))
    monkeypatch.setattr(rep, "estimate_effective_c1", lambda r, how: 1e-11)
    monkeypatch.setattr(rep, "Table1Row", lambda *a: a)
    rep.table1_comparison(t_end_s=0.25)
    with _warns_renamed("t_end", "t_end_s"):
        rep.table1_comparison(t_end=0.25)
    assert seen == [0.25] * 8
    profile = realistic_profile()
    assert profile.check_time(t_end_s=1.0) == 1.0
    with _warns_renamed("t_end", "t_end_s"):
        assert profile.check_time(t_end=1.0) == step.check_time(1.0) == 1.0


def test_cli_option_t_end_is_a_hidden_deprecated_alias_of_t_end_s(capsys):
    from helpers import run_cli

    argv = ["simulate", "--model", "linear", "--step", "0", "3.7"]
    rc_new, out_new, err_new = run_cli(capsys, *argv, "--t-end-s", "0.05")
    rc_old, out_old, err_old = run_cli(capsys, *argv, "--t-end", "0.05")
    assert rc_new == rc_old == 0 and err_new == ""
    assert err_old == ("activemount: warning: activemount simulate: option '--t-end' is deprecated; "
                       "use '--t-end-s'\n")
    assert out_old.splitlines()[1:] == out_new.splitlines()[1:]  # the first line holds the wall time
    assert ", 0.05 s (" in out_old.splitlines()[0]
    rc, _, err = run_cli(capsys, *argv, "--t-end", "0.05", "--t-end-s", "0.05")
    assert rc == 2 and "options '--t-end' (deprecated) and '--t-end-s'" in err
    rc, out, _ = run_cli(capsys, "simulate", "--help")
    assert "--t-end-s" in out and "--t-end " not in out and "--t-end\n" not in out


# -- "objective" of a feedback design -> norm
@pytest.fixture(scope="module")
def design_result():
    from _synthesis_problems import dgkf_scalar

    from activemount.synthesis import hinf

    P, _, _ = dgkf_scalar(1.0)
    return hinf(P, nmeas=1, ncon=1, method="riccati")


def test_design_result_objective_is_deprecated_for_norm(design_result):
    from activemount.synthesis.result import DesignResult, make_result

    r = design_result
    assert r.norm == "hinf" and r.to_dict(evaluation=False)["norm"] == "hinf"
    with _warns_renamed("objective", "norm", "attribute"):
        assert r.objective == "hinf"
    with pytest.warns(ActiveMountDeprecationWarning, match="DesignResult.to_dict: key 'objective'"):
        assert r.to_dict(evaluation=False)["objective"] == "hinf"
    fields = {f.name: getattr(r, f.name) for f in dataclasses.fields(r)}
    with _warns_renamed("objective", "norm"):
        old = DesignResult(**{("objective" if k == "norm" else k): v for k, v in fields.items()})
    assert old.norm == "hinf"
    Ks = r.generalized_plant.scale_controller(r.controller)
    kw = dict(method="riccati", claimed=None, solve_time_s=0.0, info={})
    with pytest.warns(ActiveMountDeprecationWarning, match="make_result: keyword 'objective'"):
        again = make_result(r.generalized_plant, Ks, objective="hinf", **kw)
    assert again.norm == "hinf" and again.achieved_norm == make_result(r.generalized_plant, Ks, norm="hinf",
                                                                       **kw).achieved_norm
    with pytest.raises(ParameterError, match=r"'objective' \(deprecated\) and 'norm'"):
        make_result(r.generalized_plant, Ks, objective="hinf", norm="hinf", **kw)


@pytest.mark.parametrize("fn", ["check_preconditions", "prepare"])
def test_precondition_keyword_objective_is_deprecated_for_norm(fn, design_result):
    from activemount.synthesis.preconditions import check_preconditions
    from activemount.synthesis.synthesize import prepare

    gp = design_result.generalized_plant
    call = {"check_preconditions": lambda **kw: check_preconditions(gp, **kw),
            "prepare": lambda **kw: prepare(gp, None, None, **kw)[0].P.D.tolist()}[fn]
    new = call(norm="h2")
    with pytest.warns(ActiveMountDeprecationWarning, match=f"{fn}: keyword 'objective' is deprecated; use 'norm'"):
        assert call(objective="h2") == new
    with pytest.raises(ParameterError, match=r"'objective' \(deprecated\) and 'norm'"):
        call(objective="h2", norm="h2")


def _design_file(tmp_path, key):
    from helpers import REPO

    text = (REPO / "designs" / "sdof_hinf.toml").read_text()
    assert 'norm = "hinf"' in text
    p = tmp_path / f"{key}.toml"
    p.write_text(text.replace('norm = "hinf"', key))
    return p


def test_design_file_key_objective_is_deprecated_for_norm(tmp_path):
    from activemount.io import load_design

    new = load_design(_design_file(tmp_path, 'norm = "h2"'))
    old_path = _design_file(tmp_path, 'objective = "h2"')
    with pytest.warns(ActiveMountDeprecationWarning,
                      match=re.escape(f"{old_path}: key 'objective' is deprecated; use 'norm'")) as rec:
        old = load_design(old_path)
    assert rec[0].filename == __file__
    assert old.norm == new.norm == "h2"
    with _warns_renamed("objective", "norm", "attribute"):
        assert old.objective == "h2"
    with pytest.raises(SystemFileError, match=r"keys 'objective' \(deprecated\) and 'norm'"):
        load_design(_design_file(tmp_path, 'objective = "h2"\nnorm = "h2"'))


def test_shipped_files_use_the_new_keys():
    from helpers import REPO

    for p in sorted((REPO / "designs").glob("*.toml")) + sorted((REPO / "systems").glob("*.toml")):
        text = p.read_text()
        assert not re.search(r"^\s*(objective\s*=|\[\[objectives\]\]|peak_force_n\s*=)", text, re.M), p


# -- "objective" of the layout optimiser -> goal
@pytest.fixture(scope="module")
def layout():
    from activemount.io import load_system
    from activemount.sweep import Goal, Quantity, Variable

    from helpers import REPO

    return (load_system(REPO / "systems" / "pendulum_3mount.toml"),
            [Variable("torque_rod", "stiffness.q", 50e3, 500e3)], Goal(Quantity("decoupling", "roll"), "max"))


def test_optimize_layout_objectives_are_deprecated_for_goals(layout):
    from activemount.sweep import optimize_layout

    system, variables, goal = layout
    kw = dict(starts=1, verify=False, maxiter=20)
    new = optimize_layout(system, variables, goals=goal, **kw)
    with _warns_renamed("objectives", "goals"):
        old = optimize_layout(system, variables, objectives=goal, **kw)
    np.testing.assert_array_equal(old.x, new.x)
    assert new.goals == [goal] and new.goal_values == old.goal_values
    with _warns_renamed("objectives", "goals", "attribute"):
        assert new.objectives == new.goals
    with _warns_renamed("objective_values", "goal_values", "attribute"):
        assert new.objective_values == new.goal_values
    d = new.to_dict()
    assert "goals" in d and "objectives" not in d and "goal" in d["runs"][0] and "objective" not in d["runs"][0]
    with pytest.warns(ActiveMountDeprecationWarning, match="LayoutResult.to_dict: key 'objectives'"):
        assert d["objectives"] == d["goals"]
    with pytest.warns(ActiveMountDeprecationWarning, match="LayoutResult.to_dict: key 'objective'"):
        assert d["runs"][0]["objective"] == d["runs"][0]["goal"]
    with pytest.raises(ParameterError, match=r"'objectives' \(deprecated\) and 'goals'"):
        optimize_layout(system, variables, objectives=goal, goals=goal, **kw)


def test_pareto_front_objectives_are_deprecated_for_goals(layout):
    from activemount.sweep import ParetoFront

    goal = layout[2]
    new = ParetoFront(goals=[goal, goal], values=np.ones((1, 2)), x=np.ones((1, 1)), feasible=np.ones(1, bool))
    with _warns_renamed("objectives", "goals"):
        old = ParetoFront(objectives=[goal, goal], values=np.ones((1, 2)), x=np.ones((1, 1)),
                          feasible=np.ones(1, bool))
    assert old.goals == new.goals
    with _warns_renamed("objectives", "goals", "attribute"):
        assert new.objectives == new.goals
    with pytest.warns(ActiveMountDeprecationWarning, match="ParetoFront.to_dict: key 'objectives'"):
        assert new.to_dict()["objectives"] == new.to_dict()["goals"] == [goal.label] * 2


def _optimisation_file(tmp_path, table):
    from helpers import REPO

    text = (REPO / "designs" / "layout_optimisation.toml").read_text()
    assert text.count("[[goals]]") == 1
    text = text.replace('system = "../systems/', f'system = "{(REPO / "systems").as_posix()}/')
    p = tmp_path / f"{table.strip('[]').replace('[', '')}.toml"
    p.write_text(text.replace("[[goals]]", table))
    return p


def test_optimisation_file_key_objectives_is_deprecated_for_goals(tmp_path):
    from activemount.io import load_optimization_spec

    new = load_optimization_spec(_optimisation_file(tmp_path, "[[goals]]"))
    old_path = _optimisation_file(tmp_path, "[[objectives]]")
    with pytest.warns(ActiveMountDeprecationWarning,
                      match=re.escape(f"{old_path}: key 'objectives' is deprecated; use 'goals'")):
        old = load_optimization_spec(old_path)
    assert old.goals == new.goals and len(new.goals) == 1
    with _warns_renamed("objectives", "goals", "attribute"):
        assert new.objectives == new.goals
    both = _optimisation_file(tmp_path, "[[goals]]\nquantity = \"decoupling\"\nmode = \"roll\"\n[[objectives]]")
    with pytest.raises(SystemFileError, match=r"keys 'objectives' \(deprecated\) and 'goals'"):
        load_optimization_spec(both)
