"""Element tables in system files (activemount.io.elements), the tabulated rate-table file included."""

from __future__ import annotations

import numpy as np
import pytest

import activemount as am
from activemount.errors import SystemFileError
from activemount.io import element_from_spec
from activemount.mounts import MOUNT_D, TabulatedElement, VoigtElement
from activemount.mounts.rational import DEFAULT_TOLERANCE

from helpers import GOOD, resolvent_condition, symmetric_system

TABLE = "frequency_hz,stiffness_n_per_m,damping_n_s_per_m\n0,3e5,600\n100,3.3e5,550\n500,3.6e5,500\n"


def _tabulated_system(tmp_path, table=TABLE):
    (tmp_path / "rates.csv").write_text(table)
    text = GOOD.replace('[mounts.axes.r]\nmodel = "hydraulic"\npreset = "mount_D"',
                        '[mounts.axes.r]\nmodel = "tabulated"\nfile = "rates.csv"')
    assert "tabulated" in text
    p = tmp_path / "tab.toml"
    p.write_text(text)
    return p


def test_tabulated_file_element_reads_the_table(tmp_path):
    s = am.load_system(_tabulated_system(tmp_path))
    el = s.mounts[1].elements[2]
    assert isinstance(el, TabulatedElement)
    # at table points the rates are the file's; K = k + j omega c
    f = np.array([0.0, 100.0, 500.0])
    # table values read back and k + j w c formed: a few roundings
    np.testing.assert_allclose(el.dynamic_stiffness(f), [3e5, 3.3e5 + 2j * np.pi * 100 * 550,
                                                         3.6e5 + 2j * np.pi * 500 * 500], rtol=1e-12)


def test_tabulated_system_by_direct_inversion_equals_its_voigt_twin(tmp_path):
    # A flat table is a Voigt element: the direct FRF of the file system equals the state space of the twin.
    flat = "frequency_hz,stiffness_n_per_m,damping_n_s_per_m\n0,3e5,600\n500,3e5,600\n"
    s = am.load_system(_tabulated_system(tmp_path, flat))
    twin_mounts = [m if m.name != "b" else am.Mount(name=m.name, position=m.position,
                                                    orientation_deg=m.orientation_deg,
                                                    elements=(m.elements[0], m.elements[1], VoigtElement(3e5, 600.0)))
                   for m in s.mounts]
    twin = am.MountingSystem(powertrain=s.powertrain, mounts=twin_mounts)
    f = np.geomspace(1, 200, 50)
    a = np.asarray(s.frf(f, outputs=["z", "b_Fr"], method="direct").frdata)
    b = np.asarray(twin.frf(f, outputs=["z", "b_Fr"], method="statespace").frdata)
    # the state space's round-off is up to eps cond(jwI - A) (~1e6: 2e-10) relative to the peak: that is the floor
    # for entries zero by symmetry (1e-12 of the peak); 1e-8 (50 x) elsewhere
    A = twin.plant().A
    cond = np.max(resolvent_condition(A, 2 * np.pi * f))
    np.testing.assert_allclose(a, b, rtol=1e-8, atol=np.finfo(float).eps * cond * np.abs(b).max())


@pytest.mark.parametrize("table, match", [
    ("frequency_hz,stiffness_n_per_m\n0,3e5\n100,3e5\n", r"rates\.csv: line 1, column 'damping_n_s_per_m': missing"),
    ("frequency_hz,stiffness_n_per_m,damping_n_s_per_m\n0,3e5,600\n", r"rates\.csv: 1 data row\(s\).*at least 2"),
    ("frequency_hz,stiffness_n_per_m,damping_n_s_per_m\n0,3e5,600\n100,abc,600\n",
     r"rates\.csv: line 3, column 'stiffness_n_per_m': 'abc' is not a decimal number"),
    ("frequency_hz,stiffness_n_per_m,damping_n_s_per_m\n100,3e5,600\n0,3e5,600\n", r"frequency_hz.*increasing"),
], ids=["missing-column", "one-row", "text", "decreasing"])
def test_bad_rate_tables_name_the_system_file_key_and_table(tmp_path, table, match):
    p = _tabulated_system(tmp_path, table)
    with pytest.raises(SystemFileError, match=match) as info:
        am.load_system(p)
    msg = str(info.value)
    assert msg.startswith(str(p)) and "mounts[1] (b).axes.r" in msg and "\n" not in msg


def test_missing_rate_table(tmp_path):
    p = _tabulated_system(tmp_path)
    (tmp_path / "rates.csv").unlink()
    with pytest.raises(SystemFileError, match=r"key 'file': .*rates\.csv: no such file"):
        am.load_system(p)


def test_hydraulic_preset_with_override():
    el = element_from_spec({"model": "hydraulic", "preset": "mount_D", "R_i": 6e7})
    assert el == MOUNT_D.replace(R_i=6e7)


@pytest.mark.parametrize("spec, match", [
    ({"k": 1.0}, r"missing key 'model'"),
    ({"model": "rubber"}, r"'rubber' is not a known model; known models: .*voigt"),
    ({"model": ["voigt"]}, r"is not a known model"),
    ({"model": "voigt", "k": 1.0, "zeta": 0.1}, r"unknown key 'zeta'"),
    ({"model": "voigt", "k": "stiff"}, r"'k' = 'stiff' .*number"),
    ({"model": "tabulated", "file": 3}, r"key 'file' must be a file name"),
], ids=["no-model", "unknown-model", "model-not-text", "unknown-key", "text-value", "file-not-text"])
def test_bad_element_tables(spec, match):
    with pytest.raises(SystemFileError, match=match):
        element_from_spec(spec, where="here")


def test_symmetric_system_helper_is_voigt():
    assert all(isinstance(e, VoigtElement) for m in symmetric_system().mounts for e in m.elements)


# ------------------------------------------------------------------ measured (rational fit) elements
def _fractional_rubber(f_hz, k0=1.5e5, tau=1.0e-3, alpha=0.35):
    """A non-rational fractional-derivative rubber, ``k0 (1 + (s tau)^alpha)``."""
    return k0 * (1 + (2j * np.pi * np.asarray(f_hz) * tau) ** alpha)


def _measured_system(tmp_path, amplitudes=(1.0,), key='data = "meas.csv"'):
    from activemount.mounts import StiffnessData

    f = np.geomspace(1, 200, 40)
    data = StiffnessData.from_model(lambda ff, a: _fractional_rubber(ff) * (1 + 0.1 * a), f, amplitudes)
    am.write_stiffness_data(tmp_path / "meas.csv", data)
    text = GOOD.replace('[mounts.axes.r]\nmodel = "hydraulic"\npreset = "mount_D"',
                        f'[mounts.axes.r]\nmodel = "measured"\n{key}')
    p = tmp_path / "meas.toml"
    p.write_text(text)
    return p


def test_measured_element_enters_the_plant_and_the_modes(tmp_path):
    from activemount.mounts import RationalElement

    s = am.load_system(_measured_system(tmp_path))
    el = s.mounts[1].elements[2]
    assert isinstance(el, RationalElement)
    f = np.geomspace(1, 200, 120)
    # the fit stops at an RMS relative error of DEFAULT_TOLERANCE (0.2 %): pointwise within 5 x that
    np.testing.assert_allclose(el.dynamic_stiffness(f), 1.1 * _fractional_rubber(f), rtol=5 * DEFAULT_TOLERANCE)
    P = s.plant()
    assert P.nstates == 12 + el.order
    # the plant (state space) and direct inversion with the element's K(f) agree
    a = np.asarray(s.frf(f, outputs=["z", "b_Fr"], method="statespace").frdata)
    b = np.asarray(s.frf(f, outputs=["z", "b_Fr"], method="direct").frdata)
    np.testing.assert_allclose(a, b, rtol=1e-7, atol=1e-12 * np.abs(b).max())
    modes = s.modes()
    assert modes.n_modes == 6 and np.all(modes.eigenvalues.real <= 1e-9)  # a passive system is stable
    assert np.all(np.linalg.eigvals(P.A).real <= 1e-9)


def test_measured_element_picks_one_amplitude_and_is_cached(tmp_path):
    p = _measured_system(tmp_path, amplitudes=(0.5, 2.0), key='data = "meas.csv"\namplitude_mm = 2.0')
    el = am.load_system(p).mounts[1].elements[2]
    # the rational fit's RMS relative error DEFAULT_TOLERANCE (0.2 %), pointwise within 5 x that
    np.testing.assert_allclose(el.dynamic_stiffness(10.0), 1.2 * _fractional_rubber(10.0), rtol=5 * DEFAULT_TOLERANCE)
    assert am.load_system(p).mounts[1].elements[2] is el  # same file version: fitted once


@pytest.mark.parametrize("amplitudes, key, match", [
    ((0.5, 2.0), 'data = "meas.csv"', r"holds amplitudes 0\.5, 2 mm; choose one with the key 'amplitude_mm'"),
    ((1.0,), 'data = "meas.csv"\namplitude_mm = 3.0', r"no points at amplitude 3 mm"),
    ((1.0,), 'data = "none.csv"', r"key 'data' = .*none\.csv': no such file"),
    ((1.0,), 'data = "meas.csv"\norder = 0', r"'order' = 0"),
    ((1.0,), 'data = "meas.csv"\npassive = "yes"', r"key 'passive' must be true or false"),
    ((1.0,), 'data = "meas.csv"\nf_min_hz = 150.0', r"too few for a rational fit"),
    ((1.0,), 'data = "meas.csv"\nalpha = 1', r"unknown key 'alpha'"),
], ids=["several-amplitudes", "missing-amplitude", "no-file", "order", "passive", "too-few", "unknown-key"])
def test_bad_measured_tables_name_the_file_and_key(tmp_path, amplitudes, key, match):
    p = _measured_system(tmp_path, amplitudes, key)
    with pytest.raises(SystemFileError, match=match) as info:
        am.load_system(p)
    assert str(info.value).startswith(str(p)) and "\n" not in str(info.value)
