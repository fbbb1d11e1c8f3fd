"""Engine orders: speed profiles, order torques from gas pressure and inertia, demodulation."""

import json

import numpy as np
import pytest

from activemount.active.engine import (
    Engine,
    OrderTorque,
    SpeedProfile,
    demodulate,
    inline_four,
    order_frequency_hz,
    order_track,
    slider_crank_order_torques,
)
from activemount.errors import OutOfRangeError, ParameterError, ShapeError


def test_order_frequency_closed_form():
    assert order_frequency_hz(2.0, 800.0) == pytest.approx(2 * 800 / 60)
    np.testing.assert_allclose(order_frequency_hz(4.0, np.array([600.0, 6000.0])), [40.0, 400.0])


def test_crank_angle_is_the_integral_of_the_speed():
    p = SpeedProfile.run_up(600.0, 6000.0, 10.0)
    t = np.linspace(0, 10, 101)
    # phi = 2 pi / 60 (r0 t + (r1 - r0) t^2 / (2 T))
    np.testing.assert_allclose(p.crank_angle(t), 2 * np.pi / 60 * (600 * t + 5400 * t**2 / 20), rtol=1e-12)
    # several segments: against a fine trapezoidal integral of rpm_at
    q = SpeedProfile([0.0, 1.0, 1.5, 4.0], [800.0, 3000.0, 3000.0, 1000.0])
    tf = np.linspace(0, 4, 400001)
    num = np.concatenate([[0], np.cumsum(0.5 * (q.rpm_at(tf)[1:] + q.rpm_at(tf)[:-1]) * np.diff(tf))]) * 2 * np.pi / 60
    np.testing.assert_allclose(q.crank_angle(tf[::1000]), num[::1000], rtol=1e-9, atol=1e-9)
    s = SpeedProfile.steady(900.0, 3.0)
    assert s.is_steady and s.crank_angle(3.0) == pytest.approx(2 * np.pi * 45.0)


@pytest.mark.parametrize("make, match", [
    (lambda: SpeedProfile.steady(-900.0), r"'rpm' = -900 .*must be positive"),
    (lambda: SpeedProfile([0.0, 2.0, 1.0], [900.0, 1000.0, 1100.0]),
     r"cannot go back in time: t = 2 s is followed by 1 s"),
    (lambda: SpeedProfile([0.0, 1.0], [900.0, 0.0]), r"'rpm' .*must be positive"),
    (lambda: SpeedProfile([0.0], [900.0]), r"at least two times"),
    (lambda: SpeedProfile.coerce("fast"), r"'rpm' = 'fast' .*must be a number, not text"),
    (lambda: SpeedProfile.coerce({"rpm": 900}), r"'rpm' = \{'rpm': 900\} .*a speed \(rpm\), a \(t, rpm\) pair"),
    (lambda: SpeedProfile.run_up(600, 6000, 10).until(12.0), r"t_end_s = 12 s is outside the speed profile"),
], ids=["negative", "back-in-time", "zero", "one-point", "text", "dict", "beyond-end"])
def test_bad_profiles(make, match):
    with pytest.raises(ParameterError, match=match):
        make()
    with pytest.raises(ShapeError):
        SpeedProfile([0.0, 1.0, 2.0], [900.0, 1000.0])


def test_engine_torque_demodulates_to_the_table_amplitude():
    e = inline_four()
    fs = 5000.0
    t = np.arange(0, 2.0, 1 / fs)
    p = SpeedProfile.steady(1500.0, 2.0)
    T = e.torque(t, p)
    phi = p.crank_angle(t)
    for n in (2.0, 4.0):
        Y = demodulate(t, T, phi, n)
        # trapezoids in the order angle, the window cut between samples: second order in the sample spacing
        assert abs(Y) == pytest.approx(float(e.amplitude_nm(n, 1500.0)), rel=1e-4)
        assert abs(np.angle(Y)) < 1e-4                      # phase zero against the crank angle
    # a run-up: the order track follows the table at each window's speed
    ru = SpeedProfile.run_up(1000.0, 4000.0, 6.0)
    t = np.arange(0, 6.0, 1 / fs)
    T = e.torque(t, ru, orders=[2.0])
    tm, A = order_track(t, T, ru.crank_angle(t), 2.0, cycles=4)
    # 4-cycle windows span up to 6 % of the speed at 500 rpm/s: amplitude curvature and chirp leakage, < 1 %.
    np.testing.assert_allclose(np.abs(A[0]), e.amplitude_nm(2.0, ru.rpm_at(tm)), rtol=0.01, atol=0.5)


def test_demodulation_of_a_known_signal_and_bad_windows():
    t = np.linspace(0, 1, 20001)
    phi = 2 * np.pi * 25 * t  # 1500 rpm
    y = np.vstack([3.0 * np.cos(2 * phi + 0.4), 1.0 + 0.5 * np.cos(4 * phi)])
    Y = demodulate(t, y, phi, 2.0, t_start_s=0.1, t_end_s=0.93)
    assert Y[0] == pytest.approx(3.0 * np.exp(0.4j), rel=1e-6)
    assert abs(Y[1]) < 1e-6                                  # a mean and order 4 are orthogonal to order 2
    with pytest.raises(ParameterError, match="less than one cycle"):
        demodulate(t, y[0], phi, 2.0, t_start_s=0.0, t_end_s=0.015)


def test_slider_crank_orders_by_physics():
    rpm = np.array([900.0, 3000.0, 6000.0])
    d = slider_crank_order_torques(rpm, (1.0, 2.0, 3.0, 4.0))
    # energy: the gas torque's mean is the indicated work per cycle over 4 pi, imep V_d / (4 pi)
    V_d = 4 * np.pi * 0.081**2 / 4 * 0.0873
    assert d["mean_torque_nm"] == pytest.approx(4.0e5 * V_d / (4 * np.pi), rel=1e-3)
    # evenly fired four: orders 1 and 3 cancel between the cylinders
    assert np.all(d["amplitude_nm"][[0, 2]] < 1e-9 * d["amplitude_nm"][1])
    # gas part independent of speed, inertia part grows as omega^2; order 2 of the inertia torque is
    # 4 m r^2 omega^2 / 2 to first order in the rod ratio r / l
    np.testing.assert_allclose(d["gas_nm"][1], d["gas_nm"][1][0], rtol=1e-12)
    w = 2 * np.pi * rpm / 60
    np.testing.assert_allclose(d["inertia_nm"][1], 2 * 0.55 * (0.0873 / 2) ** 2 * w**2, rtol=0.02)
    # independent: finite-difference kinematics and a direct Fourier integral of one cylinder's inertia torque
    r, l_rod = 0.0873 / 2, 0.140
    th = np.linspace(0, 2 * np.pi, 200001)
    x = r * (1 - np.cos(th)) + l_rod * (1 - np.sqrt(1 - (r / l_rod) ** 2 * np.sin(th) ** 2))
    dx = np.gradient(x, th)
    Ti = -0.55 * np.gradient(dx, th) * dx                     # per (rad/s)^2
    c2 = 2 * np.trapezoid(Ti * np.exp(-2j * th), th) / (2 * np.pi)
    np.testing.assert_allclose(d["inertia_nm"][1], 4 * abs(c2) * w**2, rtol=1e-4)
    with pytest.raises(ParameterError, match="multiples of 0.5"):
        slider_crank_order_torques(900.0, (2.3,))


def test_representative_inline_four():
    e = inline_four()
    assert (e.cylinders, e.strokes, e.firing_order, e.order_numbers) == (4, 4, 2.0, (2.0, 4.0))
    a2 = e.table(2.0)
    assert a2.amplitude(900.0) > e.amplitude_nm(4.0, 900.0)  # order 2 dominant at low speed
    assert a2.rpm[0] == 500.0 and a2.rpm[-1] == 7000.0
    json.dumps(e.to_dict(), allow_nan=False)
    assert "order 2" in e.summary()


def test_engine_and_table_errors():
    tab = OrderTorque(2.0, [600.0, 6000.0], [100.0, 700.0])
    assert float(tab.amplitude(3300.0)) == pytest.approx(400.0)
    with pytest.raises(OutOfRangeError, match=r"speed 7000 rpm is outside the table \(600-6000 rpm\)"):
        tab.amplitude(7000.0)
    with pytest.raises(ParameterError, match=r"'order' = -2 .*positive"):
        OrderTorque(-2.0, [600.0, 6000.0], [1.0, 1.0])
    with pytest.raises(ParameterError, match="strictly increasing"):
        OrderTorque(2.0, [6000.0, 600.0], [1.0, 1.0])
    with pytest.raises(ParameterError, match="'strokes' = 3 .*2 or 4"):
        Engine(orders=(tab,), strokes=3)
    with pytest.raises(ParameterError, match="given twice"):
        Engine(orders=(tab, tab))
    with pytest.raises(ParameterError, match="has no torque table for order 3; its orders are 2"):
        Engine(orders=(tab,)).table(3.0)
