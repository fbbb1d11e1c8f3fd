"""The implementation an ECU runs (docs/theory.md#implementation): delay model, balanced truncation,
Tustin with delay states, the ZOH-sampled loop, and the shipped powertrain designs' implementations."""

import dataclasses
import warnings

import control
import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from activemount.errors import ParameterError, SystemFileError
from activemount.io.design import load_design
from activemount.synthesis import close_loop, grid_hinf_norm
from activemount.synthesis import implementation as im

from helpers import REPO


def _pulse_response(Kd, n):
    """Response of a SISO discrete system to a unit pulse at sample 0 (python-control's impulse scales by 1/dt)."""
    u = np.zeros(n)
    u[0] = 1.0
    return np.ravel(control.forced_response(Kd, T=np.arange(n) * Kd.dt, U=u).outputs)


FORCES = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq"]
H2 = REPO / "designs" / "powertrain_h2.toml"
H2_2DOF = REPO / "designs" / "powertrain_h2_2dof.toml"
RATES_HZ = [1000.0, 2000.0, 5000.0, 10000.0]


def _run(path, **implementation):
    d = load_design(path)
    if implementation:
        d = dataclasses.replace(d, implementation={**d.implementation, **implementation})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return d.run()


@pytest.fixture(scope="module")
def h2():
    return _run(H2)


@pytest.fixture(scope="module")
def h2_rates():
    # the best shipped design (two degrees of freedom), implemented at each rate
    return {fs: _run(H2_2DOF, sample_rate_hz=fs) for fs in RATES_HZ}


# ------------------------------------------------------------------ the pieces
@pytest.mark.parametrize("q", [0, 1, 3], ids=lambda q: f"delay{q}")
def test_delay_states_delay_the_output_by_delay_samples(q):
    # A static gain of 2: the impulse response is 2 at sample q and 0 elsewhere.
    K = control.ss([], [], [], [[2.0]], inputs=["y"], outputs=["u"])
    Kd = im.discretize_controller(K, 1000.0, q)
    assert Kd.nstates == q and Kd.dt == pytest.approx(1e-3, rel=0, abs=0)
    h = _pulse_response(Kd, 8)
    expected = np.zeros(8)
    expected[q] = 2.0
    # the shift register moves the sample exactly: only round-off of the discrete simulation
    assert np.allclose(np.ravel(h), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("q", [1, 2], ids=lambda q: f"delay{q}")
def test_dynamic_controller_delay_is_a_shift_of_its_impulse_response(q):
    K = control.ss(control.tf([50.0, 1e4], [1.0, 80.0, 4e4]), inputs=["y"], outputs=["u"])
    h0 = _pulse_response(im.discretize_controller(K, 2000.0, 0), 40)
    hq = _pulse_response(im.discretize_controller(K, 2000.0, q), 40)
    # the delayed response is the undelayed one q samples later, to round-off
    assert np.allclose(hq[q:], h0[:-q], rtol=1e-12, atol=1e-12 * np.abs(h0).max())
    assert np.all(hq[:q] == 0)


def test_tustin_is_exact_at_the_prewarp_frequency_and_matches_the_bilinear_map():
    K = control.ss(control.tf([1.0, 30.0], [1.0, 2 * 0.1 * 300.0, 300.0 ** 2]), inputs=["y"], outputs=["u"])
    fs, fp = 2000.0, 50.0
    Kd = im.discretize_controller(K, fs, 0, prewarp_hz=fp)
    wp = 2 * np.pi * fp
    z = np.exp(1j * wp / fs)
    # Exactness at the pre-warping frequency is the definition of pre-warping: round-off only
    assert abs(Kd(z) - K(1j * wp)) <= 1e-9 * abs(K(1j * wp))
    # elsewhere the bilinear map s = (wp / tan(wp h / 2)) (z - 1) / (z + 1), written out independently
    f = np.array([5.0, 120.0, 700.0])
    zz = np.exp(2j * np.pi * f / fs)
    s = wp / np.tan(wp / fs / 2) * (zz - 1) / (zz + 1)
    # two evaluations of one rational function: round-off
    assert np.allclose(Kd(zz), K(s), rtol=1e-9, atol=0)


def test_delay_inputs_is_the_pade_delay_in_series_and_keeps_the_names():
    P = control.ss([[-10.0]], [[1.0, 2.0]], [[3.0]], [[0.0, 0.5]], inputs=["T", "u"], outputs=["F"])
    tau = im.effective_delay_s(2000.0, 1)
    # (delay + half a sample) / rate: 1.5 / 2000 s
    assert tau == pytest.approx(0.75e-3, rel=1e-15)
    Pd = im.delay_inputs(P, ["u"], tau)
    assert Pd.input_labels == P.input_labels and Pd.output_labels == P.output_labels
    w = np.array([1.0, 100.0, 1000.0])
    pade = control.tf(*control.pade(tau, im.PADE_ORDER))
    H, Hp = P(1j * w), Pd(1j * w)
    # the undelayed input unchanged, the delayed one times the Pade factor: round-off
    assert np.allclose(Hp[0, 0], H[0, 0], rtol=1e-12)
    assert np.allclose(Hp[0, 1], H[0, 1] * pade(1j * w), rtol=1e-12)


def test_an_order_below_the_unstable_part_is_refused_with_the_smallest_order():
    # Two unstable poles (1 and 2 rad/s) and three stable ones: balanced truncation keeps the unstable ones.
    K = control.ss(control.tf([1.0, 1.0], np.poly([1.0, 2.0, -3.0, -40.0, -500.0])), inputs=["y"], outputs=["u"])
    assert im.smallest_order(K) == 2
    with pytest.raises(ParameterError, match=r"x\.toml: \[implementation\]: key 'order' = 1 .*smallest allowed "
                                             r"order is 2"):
        im.reduce_controller(K, order=1, where="x.toml: [implementation]")
    r = im.reduce_controller(K, order=3)
    unstable = np.sort(np.linalg.eigvals(r.controller.A).real)[-2:]
    # the unstable part is kept exactly (a similarity only): round-off
    assert np.allclose(unstable, [1.0, 2.0], rtol=1e-9)


@pytest.mark.parametrize("order", [6, 10], ids=lambda o: f"order{o}")
def test_reduced_controller_error_lies_between_the_hankel_bounds(h2, order):
    red = im.reduce_controller(h2.controller, order=order)
    err, _ = grid_hinf_norm(h2.controller - red.controller)
    # Glover (1984): sigma_{k+1} <= ||K - K_r||_inf <= 2 sum(discarded); the grid value is a lower bound of the
    # norm refined to 1e-10 relative, so the upper bound holds with that slack
    assert red.hankel_discarded[0] * (1 - 1e-6) <= err <= red.error_bound * (1 + 1e-6)


def test_reduced_closed_loop_lies_within_the_hankel_bound_of_the_full_one(h2):
    # K_r = K + D with ||D|| <= delta = 2 sum(discarded) (Glover 1984).  For u = K y (positive feedback),
    # T(K + D) - T(K) = G12 (I - K G22)^-1 D (I - A^-1 G22 D)^-1 A^-1 G21 with A = I - G22 K, so per frequency
    # sigma(dT) <= sigma(G12 (I - K G22)^-1) delta sigma(A^-1 G21) / (1 - sigma(A^-1 G22) delta).
    gp = h2.generalized_plant
    red = im.reduce_controller(h2.controller, order=10)
    delta = red.error_bound
    f = np.geomspace(0.5, 1000.0, 400)
    s = 2j * np.pi * f
    H = np.moveaxis(np.asarray(gp.physical(s)), -1, 0)
    nz, nw = len(gp.z), len(gp.w)
    G11, G12, G21, G22 = H[:, :nz, :nw], H[:, :nz, nw:], H[:, nz:, :nw], H[:, nz:, nw:]
    K = np.moveaxis(np.asarray(h2.controller(s)).reshape(1, 1, -1), -1, 0)
    Kr = np.moveaxis(np.asarray(red.controller(s)).reshape(1, 1, -1), -1, 0)
    eye = np.eye(1)[None]

    def T(Kx):
        return G11 + G12 @ Kx @ np.linalg.solve(eye - G22 @ Kx, G21)

    dT = np.linalg.norm(T(Kr) - T(K), 2, axis=(1, 2))
    Ainv = np.linalg.inv(eye - G22 @ K)
    n1 = np.linalg.norm(G12 @ np.linalg.inv(eye - K @ G22), 2, axis=(1, 2))
    n2 = np.linalg.norm(Ainv @ G21, 2, axis=(1, 2))
    m = np.linalg.norm(Ainv @ G22, 2, axis=(1, 2))
    ok = m * delta < 1
    assert ok.all(), "the small-gain condition of the bound fails somewhere"
    bound = n1 * delta * n2 / (1 - m * delta)
    # the bound is rigorous; 1e-9 relative covers the round-off of the two frequency-response routes
    assert np.all(dT <= bound * (1 + 1e-9)), f"worst ratio {np.max(dT / bound):.3g}"


# ------------------------------------------------------------------ the sampled loop
def test_sampled_loop_formed_by_hand_agrees_with_the_evaluation(h2):
    impl = h2.implementation_result
    P, Kd, h = impl.plant, h2.implementation, 1.0 / impl.sample_rate_hz
    # the discrete loop by hand: ZOH sampling by scipy (not the package's matrix exponential), the loop by
    # control.interconnect (no feedthrough in the implementation: no algebraic loop); its poles are the loop's
    Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete((P.A, P.B, P.C, P.D), h, method="zoh")
    Pd = control.ss(Ad, Bd, Cd, Dd, h, inputs=list(P.input_labels), outputs=list(P.output_labels))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the plant's outputs not in outlist are unused, by intent
        cl = control.interconnect([Pd, Kd], inplist=["T"], outlist=FORCES, dt=h)
    assert np.max(np.abs(np.linalg.eigvals(cl.A))) < 1
    # The evaluation is the sampled-data loop's response at the fundamental (the torque is a continuous sinusoid,
    # the command is held).  Independently: simulate the continuous plant under the held discrete controller with
    # the torque generated exactly by an oscillator in the state, f = fs / 64 (the hold's images at k fs -+ f are
    # then orthogonal to f over whole cycles), and demodulate the steady force between the samples.
    f0, w0 = impl.sample_rate_hz / 64, 2 * np.pi * impl.sample_rate_hz / 64
    ev = h2.evaluate(f_hz=[f0])
    n = P.nstates
    A, B, C, D = (np.asarray(m, float) for m in (P.A, P.B, P.C, P.D))
    iT, iu = list(P.input_labels).index("T"), list(P.input_labels).index("engine_u")
    iy = list(P.output_labels).index(Kd.input_labels[0])
    io = [list(P.output_labels).index(o) for o in FORCES]
    # state [x, s, c, x_s]: s' = w c, c' = -w s, T = s = sin(w t) from s(0) = 0, c(0) = 1; x_s the load cell's
    # state (the design's sensor model on the measured force); the command u held
    sensor = h2.generalized_plant.sensors[Kd.input_labels[0]]
    As, Bs, Cs, Ds = (np.atleast_2d(np.asarray(m, float)) for m in (sensor.A, sensor.B, sensor.C, sensor.D))
    ns = As.shape[0]
    N = n + 2 + ns
    Aa = np.zeros((N, N))
    Aa[:n, :n], Aa[:n, n], Aa[n, n + 1], Aa[n + 1, n] = A, B[:, iT], w0, -w0
    Aa[n + 2:, :n], Aa[n + 2:, n], Aa[n + 2:, n + 2:] = Bs @ C[[iy]], Bs[:, 0] * D[iy, iT], As
    Ba = np.concatenate([B[:, iu], [0.0, 0.0], Bs[:, 0] * D[iy, iu]])

    def step(dt):
        M = scipy.linalg.expm(np.block([[Aa, Ba[:, None]], [np.zeros((1, N + 1))]]) * dt)
        return M[:N, :N], M[:N, N]

    (Ph, Gh), sub = step(h), 256
    Ps, Gs = step(h / sub)
    Ak, Bk, Ck, Dk = (np.asarray(m, float) for m in (Kd.A, Kd.B, Kd.C, Kd.D))
    z, xk = np.concatenate([np.zeros(n), [0.0, 1.0], np.zeros(ns)]), np.zeros(Ak.shape[0])
    settle, last = 64 * 600, 64 * 4  # samples: 9.6 s at 2 kHz (the slowest loop mode), then 4 whole cycles
    F, ts = [], []
    for k in range(settle + last):
        # the sampled measurement through the load cell (no feedthrough of u to the force)
        y = (Cs @ z[n + 2:])[0] + Ds[0, 0] * (C[iy] @ z[:n] + D[iy, iT] * z[n])
        u = (Ck @ xk + Dk[:, 0] * y)[0]
        xk = Ak @ xk + Bk[:, 0] * y
        if k < settle:
            z = Ph @ z + Gh * u
            continue
        for m in range(sub):
            F.append(C[io] @ z[:n] + D[io, iT] * z[n] + D[io, iu] * u)
            ts.append((k * sub + m) * h / sub)
            z = Ps @ z + Gs * u
    F, ts = np.array(F), np.array(ts)
    Y = 2 * np.mean(F * np.exp(-1j * w0 * ts)[:, None], axis=0)  # the complex amplitude of sin: -j Y is F/T
    got = ev.closed_loop[[ev.outputs.index(o) for o in FORCES], 0, 0] / 100.0  # the evaluation is at 100 N m
    # exact steps; the errors: the left-point rule of the demodulation on the held command's direct path to
    # engine_Fr, a phase of w h / (2 x 256) = 3e-4 rad of that part, and the transient left after 9.6 s (the
    # slowest loop pole); 1e-3 of the largest force bounds both
    assert np.allclose(1j * Y, got, atol=1e-3 * np.max(np.abs(got)))


def test_sampled_modulus_margin_is_the_smallest_distance_to_minus_one(h2):
    impl = h2.implementation_result
    P, Kd, h = impl.plant, h2.implementation, 1.0 / impl.sample_rate_hz
    f = np.geomspace(0.1, impl.nyquist_hz * (1 - 1e-6), 20000)
    z = np.exp(2j * np.pi * f * h)
    Pd = im.sampled_plant(P, impl.sample_rate_hz)
    G = np.asarray(Pd(z))[list(P.output_labels).index("transmission_Fr"), list(P.input_labels).index("engine_u")]
    L = -np.ravel(Kd(z)) * G
    # a denser grid than the package's (2000 points): the minimum is resolved to about 1 %
    assert impl.margins["modulus_margin"] == pytest.approx(np.min(np.abs(1 + L)), rel=0.01)


@pytest.mark.parametrize("fs", [2000.0, 10000.0], ids=["2kHz", "10kHz"])
def test_pade_loop_and_sampled_loop_agree_in_band(h2_rates, fs):
    impl = h2_rates[fs].implementation_result
    b = impl.evaluation.bands_hz[0]
    ev, ec = impl.evaluation, impl.continuous_evaluation
    # Forces without feedthrough from the actuator: the half-sample model of the hold is accurate to its sinc
    # magnitude and the order-2 Pade phase (< 0.1 degree up to omega tau = 1), 0.05 dB in this band
    for o in ["transmission_Fr", "front_Fq", "rear_Fq"]:
        assert ev.reduction_db[o][b] == pytest.approx(ec.reduction_db[o][b], abs=0.05), o
    # the objective: the implementation's controller is reduced to 10 states (the discarded Hankel singular
    # values about 1 % of the largest), which moves the band figure by up to 0.1 dB whatever the rate; the
    # hold and Tustin add of order (f dt)^2 at 2 kHz: 0.15 dB
    tol = 0.15
    assert ev.band_reduction_db[b] == pytest.approx(ec.band_reduction_db[b], abs=tol)


# ------------------------------------------------------------------ the shipped designs
SHIPPED = ["powertrain_h2", "powertrain_hinf", "powertrain_lqg", "powertrain_h2_2dof"]


@pytest.mark.timeout(600)
@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_implementations_are_small_discrete_and_named(name):
    r = _run(REPO / "designs" / f"{name}.toml")
    K = r.implementation
    assert isinstance(K, control.StateSpace) and K.isdtime(strict=True) and K.dt == pytest.approx(1 / 2000.0)
    assert K.nstates <= 12
    assert list(K.input_labels) == list(r.controller.input_labels)
    assert list(K.output_labels) == list(r.controller.output_labels)
    assert r.implementation_result.stable
    assert r.evaluate().sample_rate_hz == 2000.0 and r.evaluate(loop="continuous").sample_rate_hz is None
    d = r.to_dict(evaluation=False)
    assert d["implementation"]["order"] == K.nstates and "implementation" in r.summary()


@pytest.mark.parametrize("fs", RATES_HZ, ids=lambda f: f"{f / 1000:g}kHz")
def test_best_shipped_design_meets_the_targets_on_the_sampled_loop(h2_rates, fs):
    impl = h2_rates[fs].implementation_result
    ev = impl.evaluation
    b = ev.bands_hz[0]
    assert impl.order <= 12 and impl.stable
    assert ev.amplification_band_hz[1] == pytest.approx(0.5 * fs)
    assert ev.band_reduction_db[b] >= 5.0, f"{fs:g} Hz: {ev.band_reduction_db[b]:.2f} dB"
    assert ev.worst_amplification_db <= 3.0, f"{fs:g} Hz: {ev.worst_amplification_db:+.2f} dB"


def test_close_loop_refuses_mixed_sample_times():
    P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], inputs=["T", "u"], outputs=["F"])
    Kd = control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 1e-3, inputs=["F"], outputs=["u"])
    with pytest.raises(ParameterError, match="sample time"):
        close_loop(P, Kd)
    # the sample time is carried over, not computed: the same float
    assert close_loop(im.sampled_plant(P, 1000.0), Kd).dt == Kd.dt


# ------------------------------------------------------------------ the design file
def _write(tmp_path, table):
    text = H2.read_text().split("[implementation]")[0]
    text = text.replace('system = "../systems/', f'system = "{REPO}/systems/')
    p = tmp_path / "impl.toml"
    p.write_text(text + "[implementation]\n" + table)
    return p


@pytest.mark.parametrize("table, match", [
    ("sample_rate_hz = 80.0\n", r"key 'sample_rate_hz' = 80.0 violates the rule: must be a number >= 2 x the top "
                                r"of band_hz \(100 Hz"),
    ("delay_samples = -1\n", r"key 'delay_samples' = -1 violates the rule: must be an integer >= 0"),
    ("delay_samples = 1.5\n", r"key 'delay_samples' = 1.5 violates the rule: must be an integer >= 0"),
    ("order = 0\n", r"key 'order' = 0 violates the rule: must be an integer >= 1"),
    ("order = 8\nreduction_tol = 1e-3\n", r"'order' and 'reduction_tol' both given"),
    ("reduction_tol = 2.0\n", r"key 'reduction_tol' = 2.0 violates the rule: must be a number with 0 < tol < 1"),
    ("rate = 2000.0\n", r"rate"),
], ids=["rate-below-nyquist", "negative-delay", "fractional-delay", "order-zero", "order-and-tol", "tol-above-1",
        "unknown-key"])
def test_bad_implementation_tables_name_the_file_key_value_and_rule(tmp_path, table, match):
    p = _write(tmp_path, table)
    with pytest.raises(SystemFileError, match=match) as exc:
        load_design(p)
    assert str(p) in str(exc.value) and "[implementation]" in str(exc.value)


def test_implementation_table_defaults(tmp_path):
    d = load_design(_write(tmp_path, ""))
    assert d.implementation == dict(sample_rate_hz=2000.0, delay_samples=1)


def test_an_order_above_the_controller_is_refused_at_run_time(tmp_path):
    p = _write(tmp_path, "order = 99\n")
    with pytest.raises(SystemFileError, match=r"impl\.toml: \[implementation\]: key 'order' = 99 violates the rule: "
                                              r"at most the controller's \d+ states"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            load_design(p).run()
