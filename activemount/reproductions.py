"""Reproductions of published tables: the step-response ``C_1e`` of Table 1(a).

The review "Motion and vibration control using passive and active hydraulic
mounts: improved nonlinear and quasi-linear models, latest design trends and
some insights" (``docs/references.md``) estimates, for the take-apart
hydraulic mount D, an effective top-chamber compliance ``C_1e`` by fitting
the quasi-linear model (He and Singh 2005) to measured responses to four
non-ideal steps of the mean displacement, once to the first overshoot and
once to the decaying transient (its Table 1(a)).  The overshoot values differ
between unloading (step-up: dynamic softening, vacuum) and loading
(step-down: dynamic stiffening), while the decay values stay near the
nominal ``C_10``; Tiwari et al. (2003) measured the linearized ``C_1`` the
paper compares them with.

:func:`table1_comparison` repeats the experiment on a model: it simulates
the four steps (:func:`activemount.mounts.simulate`) and estimates both
``C_1e`` of each response (:func:`activemount.mounts.estimate_effective_c1`).

The paper states mean displacements negative under load; :data:`TABLE1_STEPS`
keeps that sign in ``review_from_mm``, ``review_to_mm`` and converts
(``x = -x_paper``, see :mod:`activemount.mounts.nonlinear`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .deprecation import RenamedKeyDict, renamed_fields, renamed_keywords, warn_renamed
from .mounts.excitation import step_excitation
from .mounts.nonlinear import MOUNT_D_NONLINEAR
from .mounts.transient import MountTimeResponse, estimate_effective_c1, simulate
from .results import Result, json_safe

__all__ = [
    "TABLE1_RISE_TIME_S",
    "Table1Case",
    "TABLE1_STEPS",
    "Table1Row",
    "Table1Comparison",
    "table1_comparison",
]

#: Transition time (s) of the non-ideal steps.  ASSUMPTION: the paper gives
#: none; 10 ms is shorter than the 52 ms track period (so the first overshoot
#: exists) and typical of a servo-hydraulic elastomer tester.
TABLE1_RISE_TIME_S = 0.01


# seed_from_mm, seed_to_mm: deprecated names of the fields, still accepted with a warning
@renamed_fields(seed_from_mm="review_from_mm", seed_to_mm="review_to_mm")
@dataclass(frozen=True)
class Table1Case:
    """One non-ideal step of Table 1(a), in the paper's sign, with the paper's ``C_1e``."""

    label: str
    """The paper's wording, e.g. ``"step-up -3.7 -> 0 mm"``."""
    review_from_mm: float
    """Initial mean displacement in the paper's sign (mm)."""
    review_to_mm: float
    """Final mean displacement in the paper's sign (mm)."""
    C1e_overshoot: float
    """The paper's ``C_1e`` from the first overshoot (m^5/N)."""
    C1e_decay: float
    """The paper's ``C_1e`` from the decaying transient (m^5/N)."""

    @property
    def loading(self):
        """True for the paper's step-down (compression, upper chamber pressurised)."""
        return self.review_to_mm < self.review_from_mm

    def excitation(self, rise_time_s=TABLE1_RISE_TIME_S, t_start_s=0.01):
        """The step in the package's sign (``x = -x_paper``)."""
        return step_excitation(-self.review_from_mm, -self.review_to_mm, rise_time_s, t_start_s)


#: Table 1(a): effective top-chamber compliance from the first overshoot / the decaying transient (m^5/N).
TABLE1_STEPS = (
    Table1Case("step-up -3.7 -> 0 mm", -3.7, 0.0, 7.63e-11, 2.99e-11),
    Table1Case("step-up -3.7 -> -1.32 mm", -3.7, -1.32, 5.28e-11, 2.45e-11),
    Table1Case("step-down 0 -> -3.7 mm", 0.0, -3.7, 1.09e-11, 2.39e-11),
    Table1Case("step-down -1.32 -> -3.7 mm", -1.32, -3.7, 1.26e-11, 2.17e-11),
)


@dataclass
class Table1Row:
    """One step case: the paper's ``C_1e`` pair and the one estimated from the model."""

    case: Table1Case
    """The step case."""
    overshoot: float
    """Estimated ``C_1e`` from the first overshoot (m^5/N)."""
    decay: float
    """Estimated ``C_1e`` from the decaying transient (m^5/N)."""
    response: MountTimeResponse = field(repr=False)
    """The simulated step response."""


@dataclass
class Table1Comparison(Result):
    """Table 1(a) next to the values estimated from a model's simulated step responses.

    Result protocol: :meth:`summary` (the table as text), :meth:`to_dict`, :meth:`plot`.
    """

    rows: list
    """One :class:`Table1Row` per step case."""
    rise_time_s: float
    """Transition time used (s)."""

    def text(self):
        """Deprecated name of :meth:`summary`."""
        warn_renamed("text()", "summary()", "Table1Comparison", "method")
        return self.summary()

    def summary(self):
        """The table as text: the paper's ``C_1e`` and the model's, from overshoot and decay (m^5/N)."""
        lines = [f"{'step (paper sign)':28s} {'overshoot: paper':>16s} {'model':>10s} {'decay: paper':>12s} "
                 f"{'model':>10s}"]
        for r in self.rows:
            c = r.case
            lines.append(f"{c.label:28s} {c.C1e_overshoot:16.3g} {r.overshoot:10.3g} {c.C1e_decay:12.3g} "
                         f"{r.decay:10.3g}")
        return "\n".join(lines)

    def as_dicts(self):
        """Rows as plain dicts (for JSON or pandas); ``review_*`` are the paper's values."""
        # seed_overshoot, seed_decay: deprecated keys, still readable with a warning
        return [RenamedKeyDict(dict(case=r.case.label, review_overshoot=r.case.C1e_overshoot,
                                    model_overshoot=r.overshoot, review_decay=r.case.C1e_decay, model_decay=r.decay),
                               {"seed_overshoot": "review_overshoot", "seed_decay": "review_decay"},
                               "Table1Comparison.as_dicts")
                for r in self.rows]

    def to_dict(self):
        """JSON data: ``rise_time_s`` and one row per step case (the paper's and the model's ``C_1e``, m^5/N).

        Returns
        -------
        dict
        """
        return json_safe(dict(rise_time_s=self.rise_time_s, unit="m^5/N",
                              rows=[dict(r) for r in self.as_dicts()]))

    def plot(self, ax=None, **kwargs):
        """Bar chart of the paper against the model; see :func:`activemount.plotting.transients.plot_c1e_table`."""
        from .plotting.transients import plot_c1e_table

        return plot_c1e_table(self, ax=ax, **kwargs)


@renamed_keywords(t_end="t_end_s")
def table1_comparison(model=MOUNT_D_NONLINEAR, rise_time_s=TABLE1_RISE_TIME_S, t_end_s=0.6, rtol=1e-6, dt=5e-4):
    """Simulate the four step cases of Table 1(a) and estimate both ``C_1e`` of each.

    Parameters
    ----------
    model : HydraulicMount, LTVHydraulicMount or NonlinearHydraulicMount
        The mount simulated; default the nonlinear mount D.
    rise_time_s : float
        Transition time of each step (s).
    t_end_s : float
        Length of each simulated record (s).
    rtol : float
        Relative tolerance of the nonlinear integration.
    dt : float
        Output sampling interval (s).

    Returns
    -------
    Table1Comparison
    """
    rows = []
    for case in TABLE1_STEPS:
        r = simulate(model, case.excitation(rise_time_s), t_end_s, dt=dt, rtol=rtol)
        rows.append(Table1Row(case, estimate_effective_c1(r, "overshoot"), estimate_effective_c1(r, "decay"), r))
    return Table1Comparison(rows, rise_time_s)
