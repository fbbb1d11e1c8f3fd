"""One preset table: lookup by name and kind, clear errors, system files, the former tables."""

from __future__ import annotations

import re

import pytest

from activemount.errors import ParameterError, SystemFileError
from activemount.io import element_from_spec
from activemount.mounts import (
    ACTIVE_MOUNT_D,
    MOUNT_D,
    MOUNT_D_FREE,
    MOUNT_D_FREE_PUBLISHED,
    MOUNT_D_NONLINEAR,
    PIEZO_MOUNT,
    PIEZO_MOUNT_FORCE_LEVER,
    ActiveElement,
    HydraulicActiveMount,
    get_active_preset,
    hydraulic,
)
from activemount.mounts.presets import (
    PRESETS,
    get_preset,
    nonlinear_counterpart,
    preset_kind,
    preset_names,
)

KNOWN = {"mount_D": (MOUNT_D, "hydraulic"), "mount_D_free": (MOUNT_D_FREE, "hydraulic"),
         "active_mount_D": (ACTIVE_MOUNT_D, "active-hydraulic"), "piezo_mount": (PIEZO_MOUNT, "active-piezo"),
         "mount_D_free_nonlinear": (MOUNT_D_NONLINEAR, "hydraulic_nonlinear")}


@pytest.mark.parametrize("name", sorted(KNOWN))
def test_every_former_preset_is_in_the_one_table(name):
    element, kind = KNOWN[name]
    assert get_preset(name) is element and PRESETS[name] is element
    assert preset_kind(element) == kind == element.model
    assert get_preset(name, kind=kind) is element and get_preset(name, kind=type(element)) is element
    assert name in preset_names(kind)


def test_unknown_name_lists_every_preset_with_its_kind():
    with pytest.raises(ParameterError) as exc:
        get_preset("mount_X", where="f.toml: key 'preset'")
    msg = str(exc.value)
    assert msg.startswith("f.toml: key 'preset': preset 'mount_X' does not exist; known presets: ")
    for name in PRESETS:
        assert f"{name} ({preset_kind(PRESETS[name])})" in msg


def test_a_preset_of_another_kind_is_refused_and_named():
    with pytest.raises(ParameterError) as exc:
        get_preset("piezo_mount", kind="hydraulic")
    msg = str(exc.value)
    assert re.search(r"known presets: mount_D \(hydraulic\), mount_D_free \(hydraulic\), mount_D_free_published "
                     r"\(hydraulic\);", msg), msg
    assert "'piezo_mount' is of kind 'active-piezo', not 'hydraulic'" in msg
    with pytest.raises(ParameterError, match=r"known presets: active_mount_D \(active-hydraulic\), piezo_mount "
                                              r"\(active-piezo\), piezo_mount_force_lever \(active-piezo\); "
                                              r"'mount_D' is of kind 'hydraulic', not ActiveElement"):
        get_active_preset("mount_D")
    assert preset_names(ActiveElement) == ["active_mount_D", "piezo_mount", "piezo_mount_force_lever"]
    assert preset_names(("hydraulic", HydraulicActiveMount)) == ["active_mount_D", "mount_D", "mount_D_free",
                                                                 "mount_D_free_published"]
    with pytest.raises(ParameterError, match="does not exist"):
        get_preset(["mount_D"])  # not a name


def test_system_file_tables_find_only_presets_of_their_model():
    assert element_from_spec({"model": "hydraulic", "preset": "mount_D_free"}) is MOUNT_D_FREE
    assert element_from_spec({"model": "active-piezo", "preset": "piezo_mount"}) is PIEZO_MOUNT
    with pytest.raises(SystemFileError, match=r"w: preset 'active_mount_D' does not exist; known presets: "
                                              r"mount_D \(hydraulic\), mount_D_free \(hydraulic\), "
                                              r"mount_D_free_published \(hydraulic\);"):
        element_from_spec({"model": "hydraulic", "preset": "active_mount_D"}, where="w")


@pytest.mark.parametrize("name, linear", [("mount_D", MOUNT_D), ("mount_D_free", MOUNT_D_FREE),
                                          ("mount_D_free_published", MOUNT_D_FREE_PUBLISHED)])
def test_nonlinear_counterpart_linearised_at_rest_is_the_linear_preset(name, linear):
    # two independent descriptions of mount D: the nonlinear laws' small-signal values at x_m = 0
    # (C_1 = C_10, C_2 = C_20, laminar R_i) and the linear preset's numbers
    nl = nonlinear_counterpart(name)
    assert nl.quasi_linear(x_m=0.0, fixed_decoupler=not linear.free_decoupler) == linear
    with pytest.raises(ParameterError, match="'piezo_mount' has no nonlinear counterpart; available: mount_D, "
                                             "mount_D_free, mount_D_free_published"):
        nonlinear_counterpart("piezo_mount")


def test_former_tables_warn_and_hold_the_same_elements():
    with pytest.warns(DeprecationWarning, match=r"'PRESETS' is deprecated; use 'activemount.mounts.presets.PRESETS'"):
        old = hydraulic.PRESETS
    assert old == {"mount_D": MOUNT_D, "mount_D_free": MOUNT_D_FREE, "mount_D_free_published": MOUNT_D_FREE_PUBLISHED}
    import activemount.mounts as mounts
    from activemount.mounts import active

    for module in (mounts, active):
        with pytest.warns(DeprecationWarning, match="'ACTIVE_PRESETS' is deprecated"):
            old = module.ACTIVE_PRESETS
        assert old == {"active_mount_D": ACTIVE_MOUNT_D, "piezo_mount": PIEZO_MOUNT,
                       "piezo_mount_force_lever": PIEZO_MOUNT_FORCE_LEVER}
    assert hydraulic.get_preset("mount_D") is MOUNT_D and get_active_preset("piezo_mount") is PIEZO_MOUNT
    with pytest.raises(AttributeError):
        hydraulic.no_such_name  # noqa: B018  (the module __getattr__ passes other names on)
