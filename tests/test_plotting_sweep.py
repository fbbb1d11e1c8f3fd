"""The layout-optimisation figure: every requirement drawn in its own unit, one-sided limits one-sided."""

import numpy as np
import pytest

from activemount.sweep.optimize import Constraint, Goal, LayoutResult
from activemount.sweep.quantities import Quantity, Variable


def _result(constraints, values, initial):
    obj = Goal(Quantity("decoupling", mode="roll"), sense="max")
    return LayoutResult(
        variable_names=["front.stiffness.r"], x=np.array([1.2e5]), x_initial=np.array([1e5]), goals=[obj],
        constraints=constraints, goal_values={"decoupling[roll]": 90.0},
        constraint_values={c.quantity.key: v for c, v in zip(constraints, values)}, feasible=True, violations=[],
        system=None, runs=[], initial_values={"decoupling[roll]": 80.0, **{
            c.quantity.key: v for c, v in zip(constraints, initial)}},
        variables=[Variable("front", "stiffness.r", 2e4, 2e5)])


def _span(ax):
    """x-extent of the shaded allowed range of one row."""
    (patch,) = ax.patches
    # axvspan's patch is a Polygon (matplotlib < 3.9) or a Rectangle; its path's extent is in data units along x
    box = patch.get_path().get_extents(patch.get_patch_transform())
    return box.x0, box.x1


def test_one_sided_and_two_sided_requirements_shade_what_they_allow():
    cons = [Constraint(Quantity("static_deflection"), upper=8.0), Constraint(Quantity("decoupling", mode="z"),
                                                                              lower=85.0),
            Constraint(Quantity("frequency", mode="z"), lower=5.0, upper=7.0)]
    fig = _result(cons, values=[6.0, 90.0, 6.5], initial=[5.0, 70.0, 10.8]).plot()
    rows = {ax.get_title(loc="left"): ax for ax in fig.axes}
    defl = rows["static deflection (mm)"]
    lo, hi = _span(defl)
    # "<= 8 mm" is allowed from the left edge of the axis up to 8 mm, not some band below 8
    assert lo == pytest.approx(defl.get_xlim()[0]) and hi == pytest.approx(8.0)
    assert defl.get_xlim()[0] <= 5.0 and defl.get_xlim()[1] > 8.0
    dec = rows["decoupling of mode z (%)"]
    lo, hi = _span(dec)
    assert lo == pytest.approx(85.0) and hi == pytest.approx(dec.get_xlim()[1])
    lo, hi = _span(rows["frequency of mode z (Hz)"])
    assert (lo, hi) == (pytest.approx(5.0), pytest.approx(7.0))
    # each row is in the quantity's own unit: the optimum marker sits at the value itself
    marker = next(ln for ln in defl.lines if ln.get_marker() == "D")
    assert marker.get_xdata()[0] == 6.0
    assert "goal (max): decoupling of mode roll (%)" in rows
    variables = [ax for ax in fig.axes if ax.get_title(loc="left").startswith("variables")]
    assert len(variables) == 1
    import matplotlib.pyplot as plt

    plt.close(fig)
