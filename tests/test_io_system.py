"""System files (activemount.io.system): a good file round-trips, every broken one gives one clear line."""

import numpy as np
import pytest

import activemount as am
from activemount.errors import SystemFileError
from activemount.io import system_from_dict
from activemount.mounts import MOUNT_D

from helpers import BAD, GOOD, REPO


def test_good_file_round_trip(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(GOOD)
    s = am.load_system(p)
    assert s.name == "t" and [m.name for m in s.mounts] == ["a", "b", "c"]
    assert s.mounts[1].elements[2] == MOUNT_D


@pytest.mark.parametrize("content, match", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_system_files(tmp_path, content, match):
    p = tmp_path / "bad.toml"
    p.write_text(content)
    with pytest.raises(SystemFileError, match=match) as info:
        am.load_system(p)
    msg = str(info.value)
    assert msg.startswith(str(p)), msg
    assert "\n" not in msg


def test_missing_file():
    with pytest.raises(SystemFileError, match="no such file"):
        am.load_system("/nonexistent/system.toml")


def test_system_from_dict_unknown_element_key():
    data = {"powertrain": {"mass": 1.0, "inertia": np.eye(3).tolist()},
            "mounts": [{"name": "a", "position": [0, 0, 0], "axes": {
                "p": {"model": "voigt", "k": 1.0}, "q": {"model": "voigt", "k": 1.0},
                "r": {"model": "voigt", "k": 1.0, "zeta": 0.1}}}]}
    with pytest.raises(SystemFileError, match=r"axes\.r': unknown key 'zeta'"):
        system_from_dict(data)


# ----------------------------------------------------------------- rates of axes that an element table sets
OVERRIDDEN = GOOD.replace("stiffness = {p = 1e5, q = 1e5}", "stiffness = [1e5, 1e5, 2e5]")


@pytest.mark.parametrize("content, match", [
    (OVERRIDDEN, r"key 'mounts\[1\] \(b\)\.stiffness' gives a value for axis r, which \[mounts\.axes\.r\] "
                 r"\(model 'hydraulic'\) sets .* ignored: give stiffness = \{p = \.\.\., q = \.\.\.\}"),
    (GOOD.replace("stiffness = {p = 1e5, q = 1e5}", "stiffness = {p = 1e5, q = 1e5, r = 2e5}"),
     r"'mounts\[1\] \(b\)\.stiffness' gives a value for axis r"),
    (GOOD.replace("damping = {p = 100.0, q = 100.0}", "damping = {p = 100.0}"),
     r"'mounts\[1\] \(b\)\.damping': missing axis 'q'"),
    (GOOD.replace("stiffness = {p = 1e5, q = 1e5}", "stiffness = {p = 1e5, w = 1e5}"),
     r"'mounts\[1\] \(b\)\.stiffness\.w' is not an axis"),
], ids=["list-with-overridden-axis", "table-with-overridden-axis", "table-missing-axis", "table-unknown-axis"])
def test_rates_of_an_axis_set_by_an_element_table_are_an_error(tmp_path, content, match):
    # The hydraulic element has its own rates: a stiffness given for its axis would have no effect.
    p = tmp_path / "s.toml"
    p.write_text(content)
    with pytest.raises(SystemFileError, match=match) as info:
        am.load_system(p)
    assert str(info.value).startswith(str(p)) and "\n" not in str(info.value)


def test_rate_table_form_builds_the_same_voigt_elements(tmp_path):
    # {p = ..., q = ...} on a mount with a hydraulic r axis gives the Voigt elements the list form gives
    # on a mount without one.
    p = tmp_path / "s.toml"
    p.write_text(GOOD)
    b = am.load_system(p).mounts[1]
    assert [(e.k, e.c) for e in b.elements[:2]] == [(1e5, 100.0), (1e5, 100.0)]
    assert b.elements[2] == MOUNT_D


# ----------------------------------------------------------------- writing system files
def _systems_to_write():
    from activemount.mounts import PIEZO_MOUNT, Actuator, TabulatedElement, VoigtElement
    from activemount.mounts.presets import get_preset
    from activemount.system import Base, BaseFRF, Mount

    from helpers import SYSTEMS

    out = {p.stem: am.load_system(p) for p in SYSTEMS}
    s = out["powertrain_1active_3passive"]
    f = np.array([0.0, 10.0, 50.0, 200.0])
    tab = TabulatedElement(frequency_hz=f, stiffness=[2e5, 2.1e5, 2.4e5, 2.6e5], damping=[300.0, 280.0, 250.0, 200.0])
    msd = Base(mass=15.0, stiffness=[2e6, 2e6, 3e6], damping=[300.0, 300.0, 300.0])
    fb = np.linspace(0.0, 500.0, 11)
    kfrf = (np.array([2e6, 2e6, 3e6])[None, :] - (2 * np.pi * fb[:, None]) ** 2 * 15.0
            + 2j * np.pi * fb[:, None] * 300.0)
    m = list(s.mounts)
    # a preset with one parameter changed, a free decoupler, a piezo mount with a limited actuator, a tabulated
    # axis, compliant bases: every element and base kind a system file has a table for
    m[0] = Mount(name="engine", position=m[0].position, orientation_deg=[3.0, -2.0, 11.5],
                 elements=(VoigtElement(k=1.5e5, c=300.0), tab,
                           get_preset("active_mount_D").replace(R_i=4.0e7).with_actuator(
                               Actuator(f_a_hz=150.0, zeta=0.7, stroke_limit_m=2e-4))), base=msd)
    m[1] = Mount(name="transmission", position=m[1].position,
                 elements=(get_preset("mount_D_free"), PIEZO_MOUNT.with_actuator(Actuator(f_a_hz=400.0)),
                           VoigtElement(k=2e5, c=0.0)))
    m[2] = Mount(name="front", position=m[2].position, orientation_deg=m[2].orientation_deg, elements=m[2].elements,
                 base=BaseFRF(frequency_hz=fb, stiffness=kfrf))
    out["every_kind"] = s.replace(mounts=tuple(m), name="every_kind")
    return out


@pytest.mark.parametrize("name", ["powertrain_1active_3passive", "transverse_4mount", "pendulum_3mount",
                                  "every_kind"])
def test_written_system_reads_back_as_the_same_system(tmp_path, name):
    from activemount.io.system import write_system

    s = _systems_to_write()[name]
    p = write_system(s, tmp_path / "s.toml", header="round trip")
    r = am.load_system(p)
    assert r.name == s.name and r.mount_names == s.mount_names
    for a, b in zip(s.matrices(), r.matrices()):
        np.testing.assert_array_equal(a, b)
    f = np.geomspace(0.5, 200.0, 60)
    for e1, e2 in zip(s.elements, r.elements):
        assert type(e1) is type(e2)
        np.testing.assert_array_equal(e1.dynamic_stiffness(f), e2.dynamic_stiffness(f))
    np.testing.assert_array_equal(s.frf(f, method="direct").frdata, r.frf(f, method="direct").frdata)
    if not s.frf_bases:
        np.testing.assert_array_equal(s.modes().eigenvalues, r.modes().eigenvalues)
        # the same matrices (bitwise, above): the same arithmetic, up to a BLAS's reordering (round-off relative
        # to the peak, which also floors the entries zero by symmetry, down to 1e-20 of the peak)
        H = np.asarray(r.frf(f).frdata)
        np.testing.assert_allclose(s.frf(f).frdata, H, rtol=1e-12, atol=1e-12 * np.abs(H).max())


def test_written_preset_tables_name_the_preset_and_the_changed_parameters(tmp_path):
    from activemount.io import read_toml
    from activemount.io.system import write_system

    d = read_toml(write_system(_systems_to_write()["every_kind"], tmp_path / "s.toml"))
    engine = d["mounts"][0]
    assert engine["stiffness"] == {"p": 1.5e5} and set(engine["axes"]) == {"q", "r"}
    assert engine["axes"]["r"] == {"model": "active-hydraulic", "preset": "active_mount_D", "R_i": 4.0e7,
                                   "actuator": {"f_a_hz": 150.0, "zeta": 0.7, "stroke_limit_m": 2e-4}}
    assert d["mounts"][1]["axes"]["p"] == {"model": "hydraulic", "preset": "mount_D_free"}


def test_writing_a_coupled_base_frf_is_an_error(tmp_path):
    from activemount.io.system import write_system
    from activemount.system import BaseFRF

    s = _systems_to_write()["transverse_4mount"]
    K = np.tile(np.eye(3) * 1e6 + 1e5, (2, 1, 1)).astype(complex)
    m = list(s.mounts)
    m[0] = m[0].__class__(name=m[0].name, position=m[0].position, elements=m[0].elements,
                          base=BaseFRF(frequency_hz=[0.0, 100.0], stiffness=K))
    with pytest.raises(am.errors.ParameterError, match="coupled"):
        write_system(s.replace(mounts=tuple(m)), tmp_path / "s.toml")
    assert not (tmp_path / "s.toml").exists()


def test_requirements_in_a_system_file_are_checked_on_load(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(GOOD + '\n[[requirements]]\nquantity = "frequency"\nmode = "w"\nlower = 5.0\n')
    with pytest.raises(SystemFileError, match=r"requirements\[0\].*'mode' = 'w'"):
        am.load_system(p)


@pytest.mark.parametrize("umask", [0o022, 0o002, 0o077], ids=lambda m: f"umask {m:03o}")
def test_written_system_file_gets_the_mode_of_a_newly_created_file(tmp_path, umask):
    # Written beside the output and renamed onto it: the mode must still be a new file's, 0o666 less the umask
    # (tempfile.mkstemp's 0o600 would make a shared system file private to its writer).
    import os
    import stat

    from activemount.io.system import write_system

    s = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    old = os.umask(umask)
    try:
        p = write_system(s, tmp_path / "s.toml")
    finally:
        os.umask(old)
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~umask
    assert [q.name for q in tmp_path.iterdir()] == ["s.toml"]  # no temporary file left


def test_a_failed_system_write_leaves_no_file(tmp_path, monkeypatch):
    from activemount.errors import ParameterError
    from activemount.io.system import write_system

    s = am.load_system(REPO / "systems" / "transverse_4mount.toml")

    def fail(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("os.replace", fail)
    with pytest.raises(ParameterError, match=r"s\.toml: cannot write the system file \(No space left on device\)"):
        write_system(s, tmp_path / "s.toml")
    assert list(tmp_path.iterdir()) == []
