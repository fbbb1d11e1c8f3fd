"""Dynamic load sensing of a hydraulic mount (activemount.mounts.load_sensing).

References: the lumped fluid model's chamber pressure written out here
(``p_1 / x = A_r (1 + C_2 s Z) / (C_1 + C_2 + C_1 C_2 s Z)``), the state-space
block's own force output, and the two FRF methods of the mounting system.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import activemount as am
from activemount.errors import ParameterError
from activemount.mounts import MOUNT_D, MOUNT_D_FREE, VoigtElement
from activemount.mounts.load_sensing import LoadSensedMount, LoadSensor

from helpers import GOOD

F = np.geomspace(1.0, 200.0, 120)


def _pressure_per_x(m, f_hz):
    s = 2j * np.pi * np.asarray(f_hz)
    Z = m.I_i * s + m.R_i
    if m.free_decoupler:
        Zd = m.I_d * s + m.R_d
        Z = Z * Zd / (Z + Zd)
    return m.A_r * (1 + m.C_2 * s * Z) / (m.C_1 + m.C_2 + m.C_1 * m.C_2 * s * Z)


def _block_frf(blk, f_hz, output):
    w = 2 * np.pi * np.asarray(f_hz)
    H = np.asarray(blk(1j * w))
    i = list(blk.output_labels).index(output)
    return H[i, 0] + 1j * w * H[i, 1]


@pytest.mark.parametrize("mount", [MOUNT_D, MOUNT_D_FREE], ids=["fixed", "free"])
def test_nominal_estimate_is_the_true_force_of_the_linear_model(mount):
    m = LoadSensedMount(mount)
    blk = m.statespace(internal=True)
    # State-space block vs closed forms: eps x cond(sI - A), ~1e2 eps here.
    np.testing.assert_allclose(_block_frf(blk, F, "F_T_est"), mount.dynamic_stiffness(F), rtol=1e-10)
    np.testing.assert_allclose(_block_frf(blk, F, "p_1"), _pressure_per_x(mount, F), rtol=1e-10)
    # F_est - F in closed form: round-off of terms ~|K| over |K| at the notch (depth 0.03): ~30 eps.
    assert np.max(np.abs(m.sensing_error(F).relative_error)) < 1e-12


def test_estimate_error_of_wrong_parameters_equals_the_closed_form():
    sensor = LoadSensor(A_r=0.97 * MOUNT_D.A_r, k_r=1.05 * MOUNT_D.k_r, b_r=0.0)  # no rubber damping assumed
    m = LoadSensedMount(MOUNT_D, sensor)
    s = 2j * np.pi * F
    dF = (sensor.k_r - MOUNT_D.k_r) + (sensor.b_r - MOUNT_D.b_r) * s + (sensor.A_r - MOUNT_D.A_r) * _pressure_per_x(
        MOUNT_D, F)
    err = m.sensing_error(F)
    # A difference of two near-equal FRFs: its round-off is ~eps of |F| (the atol), far below 1e-9 of it.
    np.testing.assert_allclose(err.estimate - err.true, dF, rtol=1e-9, atol=1e-9 * np.abs(err.true).max())
    blk = m.statespace(internal=True)
    np.testing.assert_allclose(_block_frf(blk, F, "F_T_est") - _block_frf(blk, F, "F_T"), dF, rtol=1e-8,
                               atol=1e-9 * np.abs(err.true).max())
    # ignoring b_r makes the estimate worse with frequency: the rubber's b_r omega is not in the pressure
    assert abs(err.relative_error[-1]) > abs(err.relative_error[0])
    json.dumps(err.to_dict(), allow_nan=False)
    assert "largest error" in err.summary()


def test_identified_estimator_from_noisy_bench_data():
    rng = np.random.default_rng(2010)
    X = 1e-4 * np.ones(F.size)
    P = _pressure_per_x(MOUNT_D, F) * X
    Ft = MOUNT_D.dynamic_stiffness(F) * X
    noisy = lambda v: v * (1 + 0.01 * (rng.standard_normal(v.size) + 1j * rng.standard_normal(v.size)))  # noqa: E731
    sensor = LoadSensor.identify(F, X, noisy(P), noisy(Ft))
    assert sensor.A_r == pytest.approx(MOUNT_D.A_r, rel=0.01)
    assert sensor.k_r == pytest.approx(MOUNT_D.k_r, rel=0.05)
    err = LoadSensedMount(MOUNT_D, sensor).sensing_error(F)
    assert np.max(np.abs(err.relative_error)) < 0.03


def test_bad_sensors_and_mounts_are_refused():
    with pytest.raises(ParameterError, match="must be a HydraulicMount"):
        LoadSensedMount(VoigtElement(1e5))
    with pytest.raises(ParameterError, match="'A_r' = 0"):
        LoadSensor(A_r=0.0, k_r=1e5)
    with pytest.raises(ParameterError, match="too few"):
        LoadSensor.identify([10.0], [1e-4], [1.0], [1.0])
    with pytest.raises(ParameterError, match="violate the rule A_r > 0"):
        LoadSensor.identify(F, np.ones(F.size), -np.ones(F.size), np.ones(F.size))


def _sensed_system(tmp_path, table='load_sensor = true'):
    text = GOOD.replace('[mounts.axes.r]\nmodel = "hydraulic"\npreset = "mount_D"',
                        f'[mounts.axes.r]\nmodel = "hydraulic"\npreset = "mount_D"\n{table}')
    p = tmp_path / "sensed.toml"
    p.write_text(text)
    return am.load_system(p)


def test_plant_reports_the_estimate_and_both_frf_methods_agree(tmp_path):
    s = _sensed_system(tmp_path, 'load_sensor = { A_r = 3.2e-3, k_r = 3.3e5, b_r = 0.0 }')
    names = s.output_names()
    assert "b_Fr_est" in names and "b_p_1" in names
    assert "b_Fr_est" in s.plant().output_labels
    a = np.asarray(s.frf(F, outputs=["b_Fr", "b_Fr_est", "b_p_1"], method="statespace").frdata)
    b = np.asarray(s.frf(F, outputs=["b_Fr", "b_Fr_est", "b_p_1"], method="direct").frdata)
    for i in range(3):  # force, estimate (N per N m) and pressure (Pa per N m): each against its own scale
        np.testing.assert_allclose(a[i], b[i], rtol=1e-7, atol=1e-10 * np.abs(b[i]).max())
    # the estimate against the plant's own force: the element's closed-form error
    el = s.mounts[1].elements[2]
    np.testing.assert_allclose(a[1, 0] / a[0, 0] - 1, el.sensing_error(F).estimate / el.sensing_error(F).true - 1,
                               rtol=1e-6, atol=1e-9)


def test_nominal_sensor_in_the_plant_equals_the_force(tmp_path):
    s = _sensed_system(tmp_path)
    frd = np.asarray(s.frf(F, outputs=["b_Fr", "b_Fr_est"], method="statespace").frdata)
    # The nominal estimate's row reproduces the force's: round-off of its terms, ~eps x cond(sI - A).
    np.testing.assert_allclose(frd[1], frd[0], rtol=1e-9, atol=1e-12 * np.abs(frd[0]).max())


def test_bad_load_sensor_table(tmp_path):
    with pytest.raises(am.SystemFileError, match=r"load_sensor.*unknown key 'A'"):
        _sensed_system(tmp_path, 'load_sensor = { A = 1.0 }')
    with pytest.raises(am.SystemFileError, match=r"load_sensor"):
        _sensed_system(tmp_path, 'load_sensor = "yes"')


def test_a_design_file_measures_the_estimate(tmp_path):
    # The shipped powertrain with a load-sensed Mount D under the transmission; the LQG design feeds
    # back the estimate of that mount's vertical force instead of a force transducer.
    from helpers import REPO

    text = (REPO / "systems" / "powertrain_1active_3passive.toml").read_text()
    text = text.replace('name = "transmission"\nposition = [-0.30, 0.05, 0.12]\norientation_deg = [0.0, 0.0, 0.0]\n'
                        'stiffness = [120e3, 120e3, 200e3]\ndamping = [240.0, 240.0, 400.0]\n',
                        'name = "transmission"\nposition = [-0.30, 0.05, 0.12]\norientation_deg = [0.0, 0.0, 0.0]\n'
                        'stiffness = {p = 120e3, q = 120e3}\ndamping = {p = 240.0, q = 240.0}\n[mounts.axes.r]\n'
                        'model = "hydraulic"\npreset = "mount_D"\nload_sensor = { A_r = 3.2e-3 }\n')
    assert "load_sensor" in text
    (tmp_path / "sys.toml").write_text(text)
    (tmp_path / "d.toml").write_text(
        'name = "lqg on the estimate"\nnorm = "lqg"\nmethod = "riccati"\nsystem = "sys.toml"\n'
        '[signals]\nw = ["T"]\nu = ["engine_u"]\nz = ["engine_Fr", "transmission_Fr", "u:engine_u"]\n'
        'y = ["transmission_Fr_est"]\n[weights]\nT = 100.0\nengine_Fr = 3e-3\ntransmission_Fr = 3e-3\n'
        '"u:engine_u" = 500.0\n[noise]\ntransmission_Fr_est = 1.0\n')
    res = am.run_design(tmp_path / "d.toml")
    assert res.stable
