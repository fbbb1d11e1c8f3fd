"""Former names keep working, warn with the new name, and give the same objects as the new names."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from activemount.errors import ParameterError, SystemFileError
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
    assert gamma_opt * (1 - 1e-6) <= r.achieved_norm


# ------------------------------------------------------------ torque_nm, ax
@pytest.fixture(scope="module")
def active_system():
    import activemount as am

    from helpers import REPO

    return am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml")


def test_torque_keyword_is_deprecated_for_torque_nm(active_system):
    from activemount.active_input import optimal_sinusoidal_input, sinusoidal_response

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
    from activemount.active_input import optimal_sinusoidal_input
    from activemount.plotting import new_figure, plot_cross_point, plot_stiffness
    from activemount.sdof import ActiveSDOF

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
