import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from activemount.errors import NotRealizableError, OutOfRangeError, ParameterError, ShapeError
from activemount.mounts import TabulatedElement, VoigtElement

from helpers import RTOL_EXACT, assert_rel_close, ss_dynamic_stiffness


def test_voigt_closed_form_and_statespace():
    e = VoigtElement(k=2e5, c=1500.0)
    f = np.geomspace(0.1, 1000, 200)
    K = e.dynamic_stiffness(f)
    assert_rel_close(K, 2e5 + 1j * 2 * np.pi * f * 1500.0, RTOL_EXACT, "closed form")
    assert_rel_close(ss_dynamic_stiffness(e.statespace(), f), K, RTOL_EXACT, "state space")
    k, c = e.rates(f)
    assert np.all(k == 2e5) and np.all(c == 1500.0)
    assert e.statespace().input_labels == ["x", "x_dot"] and e.statespace().output_labels == ["F_T"]


def test_scalar_in_scalar_out():
    e = VoigtElement(k=1.0, c=1.0)
    assert np.ndim(e.dynamic_stiffness(1.0)) == 0
    assert e.dynamic_stiffness([1.0]).shape == (1,)


@pytest.mark.parametrize("field, value, match", [
    ("k", -1.0, "'k' = -1 .*non-negative"),
    ("c", float("nan"), "'c' = nan .*finite"),
    ("k", [1.0, 2.0], "'k' .*scalar"),
])
def test_voigt_bad_parameters(field, value, match):
    kw = dict(k=1.0, c=1.0)
    kw[field] = value
    with pytest.raises(ParameterError, match="VoigtElement: parameter " + match):
        VoigtElement(**kw)


@pytest.fixture
def table():
    f = np.array([0.0, 10.0, 50.0, 100.0])
    k = np.array([1e5, 1.2e5, 1.5e5, 1.6e5])
    c = np.array([800.0, 600.0, 400.0, 300.0])
    return TabulatedElement(frequency_hz=f, stiffness=k, damping=c)


def test_tabulated_hits_table_points_and_interpolates_monotonically(table):
    k, c = table.rates(table.frequency_hz)
    # At the table's own points the interpolant returns them: a few ulp.
    np.testing.assert_allclose(k, table.stiffness, rtol=1e-14)
    np.testing.assert_allclose(c, table.damping, rtol=1e-14)
    f = np.linspace(0, 100, 1001)
    k, c = table.rates(f)
    assert np.all(np.diff(k) >= 0) and np.all(np.diff(c) <= 0)  # PCHIP keeps monotone data monotone
    K = table.dynamic_stiffness(f)
    assert_rel_close(K.imag[1:], 2 * np.pi * f[1:] * c[1:], RTOL_EXACT, "loss part")


def test_tabulated_outside_range_is_an_error(table):
    with pytest.raises(OutOfRangeError, match=r"100.5 Hz is outside the table \[0, 100\] Hz"):
        table.dynamic_stiffness([50.0, 100.5])


def test_tabulated_has_no_statespace_but_a_voigt_equivalent(table):
    with pytest.raises(NotRealizableError, match="direct"):
        table.statespace()
    v = table.voigt_at(10.0)
    assert v.k == pytest.approx(1.2e5) and v.c == pytest.approx(600.0)


@pytest.mark.parametrize("kw, exc, match", [
    (dict(frequency_hz=[0.0, 5.0, 5.0]), ParameterError, "strictly increasing"),
    (dict(stiffness=[1.0, 2.0]), ShapeError, "'stiffness' .*shape \\(3\\)"),
    (dict(damping=[1.0, -2.0, 3.0]), ParameterError, "'damping' .*non-negative"),
    (dict(frequency_hz=[-1.0, 5.0, 6.0]), ParameterError, "'frequency_hz' .*non-negative"),
])
def test_tabulated_bad_tables(kw, exc, match):
    base = dict(frequency_hz=[0.0, 5.0, 10.0], stiffness=[1.0, 2.0, 3.0], damping=[1.0, 1.0, 1.0])
    base.update(kw)
    with pytest.raises(exc, match=match):
        TabulatedElement(**base)


@settings(max_examples=50, deadline=None)
@given(k=st.floats(1e2, 1e7), c=st.floats(0, 1e5))
def test_voigt_passive(k, c):
    f = np.geomspace(0.1, 1000, 50)
    assert np.all(VoigtElement(k=k, c=c).dynamic_stiffness(f).imag >= 0)
