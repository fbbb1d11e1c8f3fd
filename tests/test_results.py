"""The result protocol (activemount.results): JSON-safe data, and one shape for every result."""

from __future__ import annotations

import json

import numpy as np
import pytest

import activemount as am
from activemount.results import Result, dumps, json_safe

from helpers import REPO


def test_json_safe_never_writes_non_finite_numbers():
    data = {"f_hz": np.array([1.0, np.nan, np.inf]), "n": np.int64(3), "ok": np.bool_(True),
            "z": np.array([1 + 2j]), "nested": [{"x": -np.inf}], "m": np.array([[1.0, np.nan], [2.0, 3.0]])}
    out = json_safe(data)
    assert out == {"f_hz": [1.0, None, None], "n": 3, "ok": True, "z": {"re": [1.0], "im": [2.0]},
                   "nested": [{"x": None}], "m": [[1.0, None], [2.0, 3.0]]}
    json.loads(dumps(data))  # strict: allow_nan=False would raise on NaN


def _results():
    system = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    f = np.geomspace(1, 100, 30)
    from activemount.mounts import MOUNT_D, compare_models, step_excitation
    from activemount.system import parametric_modes

    yield "modes", system.modes()
    yield "real_modes", system.modes("real")
    yield "decoupling", system.decoupling(f)
    yield "parametric", parametric_modes(system, "front", "position.z", [-0.12, -0.08], kind="real")
    yield "transients", compare_models({"linear": MOUNT_D}, step_excitation(0.0, 1.0, 0.01), 0.05)

    # mounts: measured-data fits and the load sensor
    from activemount import read_stiffness_data
    from activemount.mounts import estimate_quasilinear
    from activemount.mounts.load_sensing import LoadSensedMount, LoadSensor
    from activemount.mounts.rational import fit_rational

    data = read_stiffness_data(REPO / "data" / "mount_D_like_stiffness.csv")
    yield "quasilinear_fit", estimate_quasilinear(data).fit
    fr, K = data.at(data.amplitudes_mm[0])
    rational = fit_rational(fr, K)
    yield "rational_fit", rational.fit
    yield "passivity", rational.passivity()
    sensed = LoadSensedMount(MOUNT_D, LoadSensor(A_r=MOUNT_D.A_r * 0.97, k_r=MOUNT_D.k_r, b_r=0.0))
    yield "load_sensing", sensed.sensing_error(f)

    # active control: sinusoidal optimum within the limits, the actuator check, engine orders, FxLMS
    from activemount.active.engine import inline_four
    from activemount.active.feedforward import harmonic_fxlms

    active = am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml")
    sin = am.optimal_sinusoidal_input(active, np.linspace(15, 50, 15), torque_nm=100.0)
    yield "sinusoidal_input", sin
    yield "actuator_check", sin.check
    yield "engine", inline_four()
    yield "harmonic_fxlms", harmonic_fxlms(active, np.linspace(900, 3000, 8), order=2.0, torque_nm=100.0)

    # a controller design and its evaluation
    design = am.run_design(REPO / "designs" / "powertrain_h2.toml")
    yield "design", design
    yield "closed_loop_evaluation", design.evaluate(f_hz=np.linspace(15, 50, 36))


RESULTS = list(_results())
#: Results that are a verdict, not a curve: they report in words and numbers, and have no figure of their own
#: (the passivity check of a rational fit is drawn by the fit's plot, the loss angle on its grid).
WITHOUT_FIGURE = {"PassivityCheck"}


@pytest.mark.parametrize("result", [r for _, r in RESULTS], ids=[n for n, _ in RESULTS])
def test_every_result_has_the_protocol(result):
    assert isinstance(result, Result)
    text = result.summary()
    assert isinstance(text, str) and text.strip() and str(result) == text
    json.dumps(result.to_dict(), allow_nan=False)
    if type(result).__name__ in WITHOUT_FIGURE:
        with pytest.raises(NotImplementedError, match="has no plot"):
            result.plot()
        return
    fig = result.plot()
    assert fig is not None
    import matplotlib.pyplot as plt

    plt.close("all")


# ----------------------------------------------------------------- short display: repr and the notebook table
def _peak_force(r):
    return max(float(np.max(np.abs(resp.signal("F_T")))) for resp in r.responses)


#: Per result: the key numbers (as text) its short display must show, computed here from the result's public
#: attributes (numbers to 4 significant digits with ``:.4g``, the display's stated format; ranges ``lo-hi``).
KEY_FACTS = {
    "modes": lambda r: [f"{r.n_modes} complex", f"{r.natural_frequency_hz.min():.4g}-"
                        f"{r.natural_frequency_hz.max():.4g} Hz"],
    "real_modes": lambda r: [f"{r.n_modes} real", f"{r.natural_frequency_hz.min():.4g}-"
                             f"{r.natural_frequency_hz.max():.4g} Hz"],
    "decoupling": lambda r: [f"{r.f_hz.min():g}-{r.f_hz.max():g} Hz"],
    "parametric": lambda r: [r.parameter, f"{r.values.min():.4g}", f"{r.values.max():.4g}",
                             f"{r.natural_frequency_hz.min():.4g}-{r.natural_frequency_hz.max():.4g} Hz"],
    "transients": lambda r: [f"{_peak_force(r):.4g} N", *r.labels],
    "quasilinear_fit": lambda r: [f"{r.f_band_hz[0]:g}-{r.f_band_hz[1]:g} Hz", f"'{r.regime}'"],
    "rational_fit": lambda r: [f"order {r.order}", f"{r.f_hz.size}",
                               f"{100 * np.sqrt(np.mean(np.abs(r.K_fit / r.K_data - 1) ** 2)):.4g} %"],
    "passivity": lambda r: ["passive" if r.passive else "NOT passive", f"{r.static_stiffness:.4g} N/m",
                            f"{r.grid_min_loss_angle_deg:.4g} deg"],
    "load_sensing": lambda r: [f"{r.f_hz.min():g}-{r.f_hz.max():g} Hz",
                               f"{100 * np.max(np.abs(r.estimate - r.true) / np.abs(r.true)):.3g} %"],
    "sinusoidal_input": lambda r: [f"{r.f_hz.size}", f"{r.f_hz.min():.4g}-{r.f_hz.max():.4g} Hz",
                                   f"{r.reduction_db_band:.4g} dB"],
    "actuator_check": lambda r: [f"{r.f_hz.min():.4g}-{r.f_hz.max():.4g} Hz", f"{1e3 * np.max(r.stroke_m):.4g} mm"],
    "engine": lambda r: [f"{r.cylinders} cylinders", f"{r.strokes}-stroke"],
    "harmonic_fxlms": lambda r: [f"{r.rpm.size} speeds", f"{r.rpm.min():g}-{r.rpm.max():g} rpm"],
    "design": lambda r: [f"norm {r.achieved_norm:.4g}", f"controller order {r.controller.nstates}", r.name],
    "closed_loop_evaluation": lambda r: [f"{v:.4g} dB" for v in r.band_reduction_db.values()],
}


def test_every_result_has_its_key_facts_listed():
    assert set(KEY_FACTS) == {n for n, _ in RESULTS}


@pytest.mark.parametrize("result", [r for _, r in RESULTS], ids=[n for n, _ in RESULTS])
def test_repr_is_one_short_line_with_the_key_facts(result):
    name = next(n for n, r in RESULTS if r is result)
    text = repr(result)
    assert "\n" not in text and len(text) <= 160, (len(text), text)  # 160: REPR_MAX_CHARS, the stated bound
    assert text.startswith(f"<{type(result).__name__}: ") and text.endswith(">"), text
    for fact in KEY_FACTS[name](result):
        assert fact in text, (fact, text)


@pytest.mark.parametrize("result", [r for _, r in RESULTS], ids=[n for n, _ in RESULTS])
def test_html_display_is_a_small_well_formed_table_with_the_key_facts(result):
    import html
    import xml.etree.ElementTree as ET

    name = next(n for n, r in RESULTS if r is result)
    page = result._repr_html_()
    assert len(page) < 2000, len(page)
    root = ET.fromstring(page)  # well-formed (raises otherwise): text escaped, every element closed
    assert root.tag == "table" and root.find("caption").text == type(result).__name__
    rows = root.findall("./tbody/tr")
    assert rows and all(len(tr) == 2 and tr[0].tag == "th" and tr[1].tag == "td" for tr in rows)
    cells = ", ".join(f"{tr[0].text} {''.join(tr[1].itertext())}" for tr in rows)  # "label value", as the repr
    for fact in KEY_FACTS[name](result):
        assert fact in cells, (fact, cells)
    assert html.unescape(page).count("<table") == 1


def test_html_display_escapes_text():
    import xml.etree.ElementTree as ET

    class Odd(Result):
        def summary(self):
            return "a <b> & 'c' \"d\"\nsecond line"

    page = Odd()._repr_html_()
    assert ET.fromstring(page).find("./tbody/tr/td").text == "a <b> & 'c' \"d\""
    assert repr(Odd()) == "<Odd: a <b> & 'c' \"d\">"


def test_every_result_class_gets_the_short_repr_even_as_a_dataclass():
    # @dataclass writes a __repr__ of every field (24 kB for a design) unless the class has its own: the mixin
    # puts its __repr__ in each subclass's namespace first.  Every Result subclass of the package is checked.
    import importlib
    import pkgutil

    for mod in pkgutil.walk_packages(am.__path__, "activemount."):
        if ".cli" not in mod.name and not mod.name.endswith("__main__"):
            importlib.import_module(mod.name)

    def subclasses(cls):
        for sub in cls.__subclasses__():
            yield sub
            yield from subclasses(sub)

    found = [c for c in subclasses(Result) if c.__module__.startswith("activemount.")]
    assert len(found) >= 20
    assert all(c.__repr__ is Result.__repr__ for c in found), [c.__name__ for c in found
                                                               if c.__repr__ is not Result.__repr__]
    long_line = "x" * 500

    class Long(Result):
        def summary(self):
            return long_line

    assert len(repr(Long())) == 160 and repr(Long()).endswith("...>")
