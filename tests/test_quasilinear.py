import importlib.util
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from activemount import StiffnessData, load_element, read_stiffness_data
from activemount.errors import ClampWarning, ParameterError, SystemFileError
from activemount.mounts import MOUNT_D, HydraulicMount, QuasiLinearMount, estimate_quasilinear
from activemount.mounts.quasilinear import POORLY_IDENTIFIED_RSTD, _stiffness, data_derived_start

from helpers import RTOL_EXACT, assert_rel_close, ss_dynamic_stiffness

ROOT = Path(__file__).resolve().parents[1]
DATA_FILE = ROOT / "data" / "mount_D_like_stiffness.csv"


def _load_generator():
    spec = importlib.util.spec_from_file_location("make_synthetic_stiffness",
                                                  ROOT / "data" / "scripts" / "make_synthetic_stiffness.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


GEN = _load_generator()
TRUTH = GEN.truth_mount()


def _errors_vs(model, truth, f, amps):
    """Largest relative |K| error and loss-angle error (deg) of model against truth."""
    em, ea = 0.0, 0.0
    for a in amps:
        Km, Kt = model.dynamic_stiffness(f, a), truth.dynamic_stiffness(f, a)
        em = max(em, float(np.max(np.abs(np.abs(Km) / np.abs(Kt) - 1))))
        ea = max(ea, float(np.max(np.abs(np.degrees(np.angle(Km / Kt))))))
    return em, ea


@pytest.fixture(scope="module")
def example_fit():
    return estimate_quasilinear(read_stiffness_data(DATA_FILE), "low", A_r=MOUNT_D.A_r)


# ---------------------------------------------------------------- model
@pytest.mark.parametrize("free", [False, True], ids=["fixed", "free"])
def test_mechanical_form_equals_fluid_closed_form_and_jacobian(free):
    m = MOUNT_D.replace(I_d=2.4e4 / 1.0, R_d=4e8) if free else MOUNT_D
    mech = m.mechanical_parameters()
    P = np.array(list(mech.values()))
    s = 2j * np.pi * np.geomspace(0.5, 500, 200)
    K, G = _stiffness(s, P, with_jac=True)
    assert_rel_close(K, m.dynamic_stiffness(s.imag / (2 * np.pi)), RTOL_EXACT, "mechanical vs fluid form")
    for k in range(P.size):  # logarithmic sensitivities vs central differences
        h = 1e-6
        Pp, Pm = P.copy(), P.copy()
        Pp[k] *= np.exp(h)
        Pm[k] *= np.exp(-h)
        fd = (_stiffness(s, Pp) - _stiffness(s, Pm)) / (2 * h)
        # central difference: truncation ~h^2 = 1e-12, round-off ~1e2 eps / h = 2e-8 (relative to max |K|)
        assert np.max(np.abs(fd - G[:, k])) < 1e-6 * np.max(np.abs(K)), list(mech)[k]


def test_one_amplitude_cannot_split_rubber_from_fluid():
    # the one-parameter family of the module docstring leaves K unchanged at every frequency
    p = MOUNT_D.mechanical_parameters()
    k1p = p["k_1"] + 0.3 * p["k_r"]  # any k_1' in (k_1^2/(k_1+k_2), k_r+k_1) keeps every parameter positive
    beta = (k1p / p["k_1"]) ** 2
    q = dict(k_r=p["k_r"] + p["k_1"] - k1p, b_r=p["b_r"], k_1=k1p, k_2=beta * (p["k_1"] + p["k_2"]) - k1p,
             m_i=beta * p["m_i"], b_i=beta * p["b_i"])
    f = np.geomspace(0.1, 1000, 300)
    assert min(q.values()) > 0 and abs(q["k_r"] / p["k_r"] - 1) > 0.1
    # one rational K from two algebraically related parameter sets: round-off ~1e2 eps, far below 1e-10;
    # a member outside the family changes K by O(10 %)
    assert_rel_close(HydraulicMount.from_mechanical(**q).dynamic_stiffness(f), MOUNT_D.dynamic_stiffness(f),
                     1e-10, "equivalent mounts")


def test_interpolation_linear_and_clamp():
    X = np.array([0.1, 1.0])
    p = {n: np.array([v, v]) for n, v in MOUNT_D.mechanical_parameters().items()}
    p["b_i"] = np.array([100.0, 400.0])
    m = QuasiLinearMount(X, p)
    # linear in the amplitude: the mean at the mid-amplitude
    assert m.parameters_at(0.55)["b_i"] == pytest.approx(250.0, rel=1e-12)
    assert m.parameters_at(1.0)["b_i"] == pytest.approx(400.0, rel=1e-12)
    with pytest.warns(ClampWarning, match=r"amplitude 3 mm is outside the measured range \[0.1, 1\] mm; clamped to 1"):
        K3 = m.dynamic_stiffness(10.0, 3.0)
    assert K3 == m.dynamic_stiffness(10.0, 1.0)
    with pytest.raises(ParameterError, match="'amplitude_mm' = -1 .*positive"):
        m.parameters_at(-1.0)


def test_mount_at_amplitude_is_a_hydraulic_mount_with_consistent_statespace():
    f = np.geomspace(0.5, 200, 50)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        h = TRUTH.at(0.5)
        ss = TRUTH.statespace(0.5)
    assert isinstance(h, HydraulicMount) and h.A_r == MOUNT_D.A_r
    assert ss.input_labels == ["x", "x_dot"] and ss.output_labels == ["F_T"]
    assert_rel_close(ss_dynamic_stiffness(ss, f), TRUTH.dynamic_stiffness(f, 0.5), RTOL_EXACT, "state space")
    # the truth at 0.5 mm is Mount D with R_i and C_1 scaled as the generator documents
    ref = MOUNT_D.replace(R_i=MOUNT_D.R_i * 2.5, C_1=MOUNT_D.C_1 * 1.15)
    assert_rel_close(h.dynamic_stiffness(f), ref.dynamic_stiffness(f), 1e-12, "truth")
    k, c = TRUTH.rates(f, 0.5)
    assert_rel_close(k + 2j * np.pi * f * c, ref.dynamic_stiffness(f), 1e-12, "rates")


@pytest.mark.parametrize("bad, match", [
    (dict(k_r=-1.0), r"'k_r' = \[-1.*positive"),
    (dict(m_d=1.0), r"parameter names .* must be"),
])
def test_invalid_quasilinear_mount(bad, match):
    p = {n: np.full(2, v) for n, v in MOUNT_D.mechanical_parameters().items()}
    for k, v in bad.items():
        p[k] = np.full(2, v)
    with pytest.raises(ParameterError, match=match):
        QuasiLinearMount(np.array([0.1, 1.0]), p)


# --------------------------------------------------------- data-derived start
def test_data_derived_start_lands_near_the_identifiable_truth():
    data = read_stiffness_data(DATA_FILE)
    for a in data.amplitudes_mm:
        f, K = data.at(a)
        start = data_derived_start(f, K, "low")
        t = TRUTH.at(a)
        s = HydraulicMount.from_mechanical(**start)
        # the plateaus come from Re K at the band's two end points, each with the data's 1 % noise: 2 sigma;
        # the tail correction they need is ~17 % of k_inf - k_0 at 50 Hz, so a wrong one fails
        assert s.static_stiffness == pytest.approx(t.static_stiffness, rel=0.02)
        assert s.high_frequency_stiffness == pytest.approx(t.high_frequency_stiffness, rel=0.02)
        # the Im K peak sits slightly below w_p when the track is well damped (3.5 % at 1 mm)
        assert s.track_resonance_hz == pytest.approx(t.track_resonance_hz, rel=0.05)
        zs, zt = (m.R_i / (2 * m.I_i * 2 * np.pi * m.track_resonance_hz) for m in (s, t))
        assert zs == pytest.approx(zt, rel=0.1)


# ------------------------------------------------------------ synthetic truth
def test_example_file_is_the_documented_synthetic_measurement(tmp_path):
    # the shipped CSV is what the generator script writes (fixed seed)
    out = GEN.main(tmp_path / "again.csv")
    assert out.read_text() == DATA_FILE.read_text()


@pytest.mark.timeout(60)
def test_synthetic_truth_fit_quality_and_recovery(example_fit):
    fit = example_fit.fit
    assert fit.success
    f = np.linspace(1, 50, 400)
    em, ea = _errors_vs(example_fit, TRUTH, f, TRUTH.amplitudes_mm)
    assert em < 0.02 and ea < 1.5, (em, ea)
    # noise-limited: the complex relative residual of 1 % magnitude / 0.01 rad noise has rms sqrt(2) %
    assert 0.8 * np.sqrt(2) * 0.01 < fit.residual_std < 1.2 * np.sqrt(2) * 0.01
    identified = 0
    for name, vals in example_fit.parameters.items():
        ok = ~fit.poorly_identified[name]
        err = np.abs(vals / TRUTH.parameters[name] - 1)
        assert np.all(err[ok] < 0.05), (name, err)
        identified += ok.sum()
    assert set(fit.poorly_identified_names) == {"k_2"}  # see test_k2_is_reported_poorly_identified
    assert identified == 15
    fluid = fit.fluid_parameters()
    for name in ("C_1", "I_i", "R_i"):
        true = np.array([TRUTH.fluid_parameters_at(a)[name] for a in TRUTH.amplitudes_mm])
        assert np.all(np.abs(fluid[name] / true - 1) < 0.05), name


def test_k2_is_reported_poorly_identified(example_fit):
    # k_2 = A_r^2/C_2 adds only k_1 k_2/(k_1+k_2) = 4.5 kN/m (1.4 %) to the 324.5 kN/m static
    # stiffness: with 1 % noise it cannot be resolved, and the fit says so instead of fixing it
    fit = example_fit.fit
    assert np.all(fit.relative_std["k_2"] > POORLY_IDENTIFIED_RSTD)
    assert "k_2" in fit.summary() and "poorly identified: k_2" in fit.summary()


def test_characteristics_match_truth_with_their_uncertainty(example_fit):
    fit = example_fit.fit
    for j, a in enumerate(TRUTH.amplitudes_mm):
        t = TRUTH.at(a)
        true = dict(static_stiffness_n_per_m=t.static_stiffness,
                    high_frequency_stiffness_n_per_m=t.high_frequency_stiffness,
                    track_resonance_hz=t.track_resonance_hz)
        for name, v in true.items():
            est, rstd = fit.characteristics[name][j], fit.characteristics_relative_std[name][j]
            # 4 sigma of the fit's reported std; the floor covers the linearised std's second-order bias (~noise^2)
            assert abs(est / v - 1) < max(4 * rstd, 1e-3), (name, a, est, v, rstd)
            assert rstd < 0.01


@pytest.mark.timeout(60)
def test_reported_std_matches_scatter_over_noise_seeds():
    logs = []
    for seed in range(12):
        m = estimate_quasilinear(GEN.synthetic_data(seed=100 + seed))
        logs.append(np.log([m.parameters["k_r"][0], m.parameters["m_i"][0], m.parameters["b_i"][2]]))
        pred = [m.fit.relative_std["k_r"][0], m.fit.relative_std["m_i"][0], m.fit.relative_std["b_i"][2]]
    ratio = np.std(logs, axis=0, ddof=1) / np.array(pred)
    assert np.all((ratio > 0.4) & (ratio < 2.0)), ratio


def test_independent_amplitudes_flag_the_split_but_keep_characteristics():
    m = estimate_quasilinear(read_stiffness_data(DATA_FILE), amplitude_dependent="all")
    fit = m.fit
    assert {"k_r", "k_1", "k_2", "m_i", "b_i"} <= set(fit.poorly_identified_names)
    assert not np.any(fit.poorly_identified["b_r"])
    for j, a in enumerate(TRUTH.amplitudes_mm):
        # the characteristic stays resolved (std < 1 %, next line): within that bound of the truth
        assert fit.characteristics["track_resonance_hz"][j] == pytest.approx(TRUTH.at(a).track_resonance_hz, rel=0.01)
        assert fit.characteristics_relative_std["track_resonance_hz"][j] < 0.01
    em, ea = _errors_vs(m, TRUTH, np.linspace(1, 50, 200), TRUTH.amplitudes_mm)
    assert em < 0.02 and ea < 1.5


def test_nearly_elastic_rubber_damping_is_reported_poorly_identified():
    # b_r = 20 N s/m gives Im K = 6 kN/m at 50 Hz, 1 % of |K|: the noise level
    p = dict(TRUTH.parameters)
    p["b_r"] = np.full(3, 20.0)
    truth = QuasiLinearMount(TRUTH.amplitudes_mm, p)
    data = StiffnessData.from_model(truth.dynamic_stiffness, GEN.FREQUENCIES_HZ, truth.amplitudes_mm, 0.01, seed=1)
    fit = estimate_quasilinear(data).fit
    assert "b_r" in fit.poorly_identified_names
    assert not np.any(fit.poorly_identified["m_i"])


def test_data_below_the_track_resonance_do_not_identify_the_track():
    fit = estimate_quasilinear(read_stiffness_data(DATA_FILE), f_band_hz=(0, 10)).fit
    # 10 Hz is below the 17-19 Hz track resonance: its damping and the chamber split stay unresolved
    assert {"b_i", "k_1", "k_2", "b_r"} <= set(fit.poorly_identified_names)


@pytest.mark.timeout(60)
def test_converges_without_initial_guess_on_random_mounts():
    rng = np.random.default_rng(7)
    X = np.array([0.1, 0.5, 1.0])
    f = np.linspace(1, 50, 60)
    for trial in range(20):
        k_r = 10 ** rng.uniform(5, 6)
        k_1 = k_r * rng.uniform(0.5, 3)
        k_2 = k_1 * 10 ** rng.uniform(-2.5, -1)
        f_p, zeta = rng.uniform(8, 30), rng.uniform(0.04, 0.15)
        m_i = (k_1 + k_2) / (2 * np.pi * f_p) ** 2
        b_i = 2 * zeta * np.sqrt(m_i * (k_1 + k_2))
        gR, gC = rng.uniform(0.5, 4), rng.uniform(0.1, 0.5)
        truth = QuasiLinearMount(X, dict(
            k_r=np.full(3, k_r), b_r=np.full(3, k_r / (2 * np.pi * 100) * rng.uniform(0.1, 1.5)),
            k_1=k_1 / (1 + gC * X), k_2=np.full(3, k_2), m_i=np.full(3, m_i), b_i=b_i * (1 + gR * X)))
        data = StiffnessData.from_model(truth.dynamic_stiffness, f, X, noise=0.01, seed=trial)
        m = estimate_quasilinear(data)
        em, ea = _errors_vs(m, truth, f, X)
        assert m.fit.success and em < 0.02 and ea < 1.5, (trial, em, ea, m.fit.message)
        for name in ("k_r", "k_1", "m_i", "b_i"):  # errors consistent with the reported uncertainty
            err = np.abs(np.log(m.parameters[name] / truth.parameters[name]))
            assert np.all(err < 4 * m.fit.relative_std[name] + 1e-3), (trial, name, err, m.fit.relative_std[name])


def _free_truth():
    # Mount D with a free decoupler whose resonance shows in 50-300 Hz: published plate mass 6e-3 kg
    # ([Review] section 3), plate damping 5 N s/m (ASSUMED, lighter than the published 100 N s/m so that
    # the resonance is visible), area MOUNT_D_DECOUPLER_AREA; b_d grows as the plate nears its gap.
    from activemount.mounts import MOUNT_D_DECOUPLER_AREA as A_d
    X = np.array([0.02, 0.05, 0.1])
    ms = [MOUNT_D.replace(I_d=6e-3 / A_d**2, R_d=5.0 * (1 + 20 * a) / A_d**2, C_1=MOUNT_D.C_1 * (1 + 2 * a),
                          R_i=MOUNT_D.R_i * (1 + 10 * a)) for a in X]
    mech = [m.mechanical_parameters() for m in ms]
    return QuasiLinearMount(X, {k: np.array([p[k] for p in mech]) for k in mech[0]})


@pytest.mark.parametrize("regime, f", [("high", np.geomspace(50, 300, 60)), ("both", np.geomspace(2, 300, 80))],
                         ids=["high", "both"])
def test_free_decoupler_regimes(regime, f):
    truth = _free_truth()
    data = StiffnessData.from_model(truth.dynamic_stiffness, f, truth.amplitudes_mm, noise=0.01, seed=5)
    m = estimate_quasilinear(data, regime)
    assert m.free_decoupler
    em, ea = _errors_vs(m, truth, f, truth.amplitudes_mm)
    assert em < 0.02 and ea < 1.5, (em, ea)
    for j, a in enumerate(truth.amplitudes_mm):
        true = truth.at(a).decoupler_resonance_hz
        rstd = m.fit.characteristics_relative_std["decoupler_resonance_hz"][j]
        # 4 sigma of the fit's reported std (0.5-2.2 % at 1 % noise), as for the track's characteristics
        assert m.fit.characteristics["decoupler_resonance_hz"][j] == pytest.approx(true, rel=4 * rstd)
    for name, vals in m.parameters.items():  # whatever the fit calls identified is right
        ok = ~m.fit.poorly_identified[name]
        assert np.all(np.abs(vals / truth.parameters[name] - 1)[ok] < 0.05), name


# ---------------------------------------------------------- results, errors
def test_without_area_fluid_parameters_are_not_identifiable():
    m = estimate_quasilinear(read_stiffness_data(DATA_FILE))
    assert m.fit.fluid_parameters() is None and not m.fit.fluid_identifiable
    assert "not identifiable" in m.fit.to_dict()["fluid_note"]
    with pytest.raises(ParameterError, match="'A_r' = None .*piston area"):
        m.fluid_parameters_at(0.5)
    # K(f) does not depend on the reference area the HydraulicMount is built on
    f = np.linspace(1, 50, 30)
    assert_rel_close(m.at(0.5).dynamic_stiffness(f), m.dynamic_stiffness(f, 0.5), 1e-12, "reference area")


def test_quality_table_agrees_with_the_data(example_fit):
    q = example_fit.fit.quality()
    assert [r["amplitude_mm"] for r in q] == [0.1, 0.5, 1.0] and all(r["n_points"] == 60 for r in q)
    f, K = example_fit.fit.data.at(1.0)
    Km = example_fit.dynamic_stiffness(f, 1.0)
    assert q[2]["max_rel_error_abs_K"] == pytest.approx(np.max(np.abs(np.abs(Km) / np.abs(K) - 1)))
    assert q[2]["max_loss_angle_error_deg"] < 3  # 1 % noise: 0.57 deg std


@pytest.mark.parametrize("kwargs, match", [
    (dict(regime="mid"), r"'regime' = 'mid' .*one of 'low', 'high', 'both'"),
    (dict(A_r=-1.0), r"'A_r' = -1 .*positive"),
    (dict(f_band_hz=(0, 3)), r"amplitude 0.1 mm has 3 points in the 'low' band 0-3 Hz, too few"),
    (dict(amplitude_dependent=("k_9",)), r"'amplitude_dependent' = 'k_9'"),
])
def test_bad_arguments(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        estimate_quasilinear(read_stiffness_data(DATA_FILE), **kwargs)


def test_plots(example_fit, tmp_path):
    from activemount.plotting import save_figure

    fig = example_fit.fit.plot()
    ax = fig.axes[0]
    assert len(ax.lines) == 6 and len({ln.get_color() for ln in ax.lines}) == 3  # points + line per amplitude
    save_figure(fig, tmp_path / "fit.png")
    save_figure(example_fit.fit.plot_parameters(), tmp_path / "par.png")
    assert (tmp_path / "fit.png").stat().st_size > 10_000


# ------------------------------------------------------------- system files
def test_element_from_parameter_file(tmp_path):
    shutil.copy(DATA_FILE, tmp_path / "k.csv")
    p = tmp_path / "m.toml"
    p.write_text('model = "quasilinear"\ndata = "k.csv"\nregime = "low"\namplitude_mm = 0.5\nA_r = 3.31e-3\n')
    name, el = load_element(p)
    assert isinstance(el, HydraulicMount) and name == "m"
    ref = estimate_quasilinear(read_stiffness_data(DATA_FILE), A_r=3.31e-3).at(0.5)
    f = np.linspace(1, 50, 20)
    assert_rel_close(el.dynamic_stiffness(f), ref.dynamic_stiffness(f), RTOL_EXACT, "file element")
    assert el.statespace().nstates == 2
    p.write_text('model = "quasilinear"\ndata = "missing.csv"\namplitude_mm = 0.5\n')
    with pytest.raises(SystemFileError, match=r"m.toml: key 'data' = .*missing.csv': no such file"):
        load_element(p)
    p.write_text('model = "quasilinear"\ndata = "k.csv"\namplitude = 0.5\n')
    with pytest.raises(SystemFileError, match=r"m.toml: unknown key 'amplitude'"):
        load_element(p)


# ------------------------------------------------------------ between amplitudes, and model mismatch
_SYN = HydraulicMount(k_r=250e3, b_r=300.0, A_r=2.5e-3, C_1=3.0e-11, C_2=1.5e-9, I_i=3.5e6, R_i=5e7)
_SYN_F = np.geomspace(1, 50, 60)
_SYN_AMPS = (0.2, 0.6, 1.0, 1.6)


def _synthetic(X, payne=0.0):
    """A synthetic mount (not Mount D) with known laws: C_1 and R_i linear in X, rubber softening ``payne``/mm."""
    return _SYN.replace(k_r=_SYN.k_r * (1 - payne * X), C_1=_SYN.C_1 * (1 + 0.4 * X), R_i=_SYN.R_i * (1 + 2.5 * X))


def _synthetic_data(payne=0.0):
    return StiffnessData.from_model(lambda f, X: _synthetic(X, payne).dynamic_stiffness(f), _SYN_F, _SYN_AMPS,
                                    noise=0.01, seed=7)


@pytest.mark.parametrize("X", [0.4, 0.8, 1.3])
def test_quasilinear_between_measured_amplitudes_within_2_percent_and_2_degrees(X):
    # The truth at an amplitude that was not measured, from the known laws (noise-free).
    model = estimate_quasilinear(_synthetic_data())
    K_model, K_true = model.dynamic_stiffness(_SYN_F, X), _synthetic(X).dynamic_stiffness(_SYN_F)
    assert np.max(np.abs(np.abs(K_model) / np.abs(K_true) - 1)) < 0.02
    assert np.max(np.abs(np.degrees(np.angle(K_model / K_true)))) < 2.0


def test_interpolation_is_linear_in_amplitude():
    m = QuasiLinearMount(amplitudes_mm=[0.5, 1.5], parameters=dict(
        k_r=[3e5, 2e5], b_r=[400.0, 400.0], k_1=[4e5, 4e5], k_2=[1e4, 1e4], m_i=[30.0, 30.0], b_i=[200.0, 600.0]))
    p = m.parameters_at(1.0)
    # linear interpolation at the midpoint: a few eps
    assert p["k_r"] == pytest.approx(2.5e5, rel=1e-12) and p["b_i"] == pytest.approx(400.0, rel=1e-12)


def test_no_mismatch_warning_for_a_mount_the_model_describes():
    import warnings

    from activemount.mounts.quasilinear import QuasiLinearMismatchWarning

    with warnings.catch_warnings():
        warnings.simplefilter("error", QuasiLinearMismatchWarning)
        model = estimate_quasilinear(_synthetic_data())
    assert model.fit.mismatch is None


def test_payne_effect_in_the_rubber_is_detected_and_explained():
    from activemount.mounts.quasilinear import QuasiLinearMismatchWarning

    data = _synthetic_data(payne=0.05)  # rubber 5 % softer per mm
    with pytest.warns(QuasiLinearMismatchWarning, match=r"rubber's stiffness depends on the amplitude.*Payne.*"
                                                        r"biases the fluid split \(k_2, i.e. C_2"):
        model = estimate_quasilinear(data)
    res = model.fit.low_frequency_residual
    assert np.all(np.diff(res) > 0)  # the shared rubber is too soft at small, too stiff at large amplitude
    assert "MODEL MISMATCH" in model.fit.summary()
    assert model.fit.to_dict()["model_mismatch"] == model.fit.mismatch
    # letting the rubber vary with amplitude removes the mismatch and recovers the softening
    free = estimate_quasilinear(data, amplitude_dependent=("k_r", "k_1", "b_i"))
    assert free.fit.mismatch is None


def test_quasilinear_fit_result_protocol():
    import json

    fit = estimate_quasilinear(_synthetic_data()).fit
    json.dumps(fit.to_dict(), allow_nan=False)
    assert str(fit) == fit.summary()
    with pytest.warns(DeprecationWarning, match=r"'report\(\)' is deprecated; use 'summary\(\)'"):
        assert fit.report() == fit.summary()
