"""FMI 2.0 export, checked in a real importer (fmpy): every model class, both interfaces, step and sine inputs.

The references are the package's own simulations of the same model under the
same input:

* a linear block with its input held over each sample (how ``fmpy.simulate_fmu``
  drives both interfaces): the exact zero-order-hold response of python-control
  (``control.c2d`` + ``control.forced_response``);
* a linear block with its input linear between samples (a co-simulation master
  that sets input derivatives): ``control.forced_response`` of the continuous
  block, for hydraulic mounts :func:`activemount.mounts.simulate` itself;
* the nonlinear Mount D model: :func:`activemount.mounts.simulate` (LSODA)
  under the held input, and under the analytic excitation for the interpolating
  master (whose linear interpolation of ``x`` between samples is then the error).

Tolerances are relative to the peak of each output (force change for the
nonlinear model); each has its reason at the named constants below or at the
test (the exact discretisation's round-off, the integrator's tolerance, the
master's interpolation error).
"""

from __future__ import annotations

import bisect
import os
import shutil
import stat
import zipfile

import control
import fmpy
import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu

from activemount import __version__
from activemount.errors import ParameterError
from activemount.io import design_closed_loop, export_fmu, exportable
from activemount.io.fmu import BuildError, ToolchainError
from activemount.io.fmu.export import DEFAULT_TOLERANCE, FMU_ACCURACY
from activemount.mounts import (
    MOUNT_D,
    MOUNT_D_FREE,
    MOUNT_D_NONLINEAR,
    TabulatedElement,
    VoigtElement,
    simulate,
    sinusoid,
    step_excitation,
)
from activemount.mounts.excitation import Excitation

from helpers import REPO, ss_response_roundoff

H = 1e-4  # the exported default communication step (s)

#: The FMU's own exact discretisation (co-simulation) against python-control's on the same input: two
#: evaluations of the matrix exponential (SciPy's expm at export, or the FMU's Pade) each good to ~1e2 eps
#: (2.2e-14) relative, whose round-off accumulates over the 1200 steps of a stable recursion to ~1e-11 of
#: the peak; 1e-9 leaves a factor of 100 for the conditioning of the blocks (|A| h up to 0.15).
EXACT_DISCRETISATION = 1e-9
#: Model exchange (fmpy's CVode) at rtol 1e-12: CVode's error relative to an output's peak is up to 4e4 times
#: its rtol on these models (docs/theory.md, section 17.4), 4e-8; the bound is the accuracy the FMUs state.
ME_ACCURACY = FMU_ACCURACY["linear"]
#: Reference integration of the nonlinear model (LSODA): 1e-11 so that the reference's own error stays far
#: below FMU_ACCURACY["nonlinear"] = 1e-5 (at rtol 1e-9 LSODA is 3e-5 off in the unloading step's vacuum stage).
REF_RTOL_HELD = 1e-11
#: A master interpolating x and x_dot linearly over a step h errs by h^2 max|x''| / 8 (and likewise for x_dot).
#: Relative to the input's peak change that is (h w)^2 / 8 = 4.9e-4 for the 100 Hz sine at h = 0.1 ms, 4.9e-6
#: at 10 Hz, and h^2 (pi / 10 ms)^2 / 16 = 6.2e-5 for the 10 ms raised-cosine steps: 1e-3 is twice the worst
#: of these and is what the force may carry (the mount's force follows its input with a dynamic stiffness
#: of the same order as the static one).  A missing input, a wrong unit or a sign error is O(1).
INTERPOLATION = 1e-3
#: The reference for the interpolating master (LSODA rtol 1e-9): its error, 3e-5 at worst (vacuum stage),
#: is well below INTERPOLATION.
REF_RTOL_INTERPOLATED = 1e-9
SYSTEM = REPO / "systems" / "powertrain_1active_3passive.toml"
DESIGN = REPO / "designs" / "powertrain_hinf.toml"
STIFFNESS = REPO / "data" / "mount_D_like_stiffness.csv"

#: Model classes: the model argument and its export keywords.
LINEAR = {
    "voigt": (VoigtElement(k=2e5, c=300.0), {}),
    "hydraulic_fixed": ("mount_D", {}),
    "hydraulic_free": ("mount_D_free", {}),
    "active_hydraulic": ("active_mount_D", {}),
    "active_piezo": ("piezo_mount", {}),
    "quasilinear": (STIFFNESS, {"amplitude_mm": 1.0}),
    "plant": (SYSTEM, {}),
    "closed_loop": (DESIGN, {}),
}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """Export each model class once: ``key -> (fmu path, Exportable)``."""
    folder = tmp_path_factory.mktemp("fmus")
    cache = {}

    def get(key):
        if key not in cache:
            if key == "nonlinear":
                model, kw = "mount_D_nonlinear", {}
            elif key == "nonlinear_fixed":
                model, kw = MOUNT_D_NONLINEAR.with_fixed_decoupler(), {}
            else:
                model, kw = LINEAR[key]
            spec = exportable(model, name=key, **kw)
            cache[key] = (export_fmu(spec, folder / f"{key}.fmu"), spec)
        return cache[key]

    return get


# ------------------------------------------------------------------ input signals
def _table(t, columns):
    dtype = [("time", float)] + [(n, float) for n in columns]
    return np.array(list(zip(t, *columns.values())), dtype=dtype)


def _staircase(t, columns):
    """Each sample held until the next: fmpy treats the repeated times as input events."""
    tt = np.repeat(t, 2)[1:]
    return _table(tt, {n: np.repeat(c, 2)[:-1] for n, c in columns.items()})


def _signal(kind, size, i, t):
    """A raised-cosine step of ``size`` over 10 ms from ``10 + 5 i`` ms, or a sine of ``12 + 11 i`` Hz; and its rate.

    Written out here (not with the mount excitations) because the inputs are torques and commands as well as
    displacements: a 100 N m torque step is no displacement a mount excitation accepts.
    """
    t = np.asarray(t, float)
    if kind == "step":
        t0, rise = 0.01 + 0.005 * i, 0.01
        s = np.clip((t - t0) / rise, 0.0, 1.0)
        inside = (t > t0) & (t < t0 + rise)
        w = np.pi / rise
        return size * 0.5 * (1 - np.cos(np.pi * s)), np.where(inside, size * 0.5 * w * np.sin(w * (t - t0)), 0.0)
    w = 2 * np.pi * (12.0 + 11.0 * i)
    return size * np.sin(w * t), size * w * np.cos(w * t)


def _inputs(names, kind, t):
    """Step (raised cosine) or sine inputs of typical size for each input name; ``x_dot`` follows ``x``."""
    cols = {}
    for i, n in enumerate(names):
        if n == "x_dot":
            continue
        size = {"x": 3e-3, "T": 100.0}.get(n, 3e-4)  # m, N m, and m for actuator commands
        cols[n], rate = _signal(kind, size, i, t)
        if n == "x":
            cols["x_dot"] = rate
    return {n: cols[n] for n in names}


# An output whose peak is below 1e-12 of the largest output's is a cancellation (zero by structure) left at
# round-off, ~1e4 eps of the largest: a relative error means nothing there.
def _peak_rel_err(actual, reference, floor=1e-12):
    """Largest error over outputs, each relative to its reference's peak (outputs below ``floor`` skipped)."""
    a, r = np.atleast_2d(actual), np.atleast_2d(reference)
    peak = np.max(np.abs(r), axis=1)
    keep = peak > floor * max(peak.max(), 1e-300)  # 1e-300: guards an all-zero reference only
    return float(np.max(np.max(np.abs(a - r), axis=1)[keep] / peak[keep]))


# ------------------------------------------------------------------ masters
def _simulate(path, kind, table, outputs, t_end, **kw):
    res = fmpy.simulate_fmu(str(path), fmi_type=kind, input=table, output_interval=H, stop_time=t_end,
                            output=list(outputs), record_events=False, **kw)
    return np.array([res[o] for o in outputs])


def _cosim_interpolating(path, t, inputs, outputs, parameters=None):
    """A co-simulation master (fmpy's FMU2Slave) that gives the FMU each input's slope over the step."""
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = fmpy.extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="interpolating")
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=float(t[0]))
        fmu.enterInitializationMode()
        for name, value in (parameters or {}).items():
            fmu.setReal([vr[name]], [value])
        ivr = [vr[n] for n in inputs]
        U = np.array(list(inputs.values()))
        fmu.setReal(ivr, list(U[:, 0]))
        fmu.exitInitializationMode()
        ovr = [vr[n] for n in outputs]
        Y = np.empty((len(outputs), t.size))
        Y[:, 0] = fmu.getReal(ovr)
        for k in range(t.size - 1):
            h = float(t[k + 1] - t[k])
            fmu.setReal(ivr, list(U[:, k]))
            fmu.setRealInputDerivatives(ivr, [1] * len(ivr), list((U[:, k + 1] - U[:, k]) / h))
            fmu.doStep(currentCommunicationPoint=float(t[k]), communicationStepSize=h)
            Y[:, k + 1] = fmu.getReal(ovr)
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return Y


class HeldExcitation(Excitation):
    """Samples of ``x`` and ``x_dot`` held until the next sample: what the FMU sees from fmpy."""

    label = "held samples"

    def __init__(self, t, x, x_dot):
        self._t, self._x, self._v = list(t), list(x), list(x_dot)

    def _xv(self, t):
        i = max(bisect.bisect_right(self._t, t + 1e-9 * H) - 1, 0)
        return self._x[i], self._v[i]

    @property
    def breakpoints(self):
        return tuple(self._t[1:])


# ------------------------------------------------------------------ modelDescription.xml
@pytest.mark.slow
@pytest.mark.parametrize("key", [*LINEAR, "nonlinear"])
def test_fmpy_validation_reports_no_problems_and_the_description_names_signals_units_and_source(built, key):
    res, spec = built(key)
    assert validate_fmu(str(res.path)) == []  # schema, names, model structure, units, start values
    md = read_model_description(str(res.path))
    assert md.fmiVersion == "2.0" and md.modelExchange and md.coSimulation
    assert md.generationTool == f"activemount {__version__}" and md.version == __version__
    assert __version__ in md.description and spec.description in md.description
    by = {v.name: v for v in md.modelVariables}
    names = (["x", "x_dot", "F_T", "p_1", "p_2", "q_i", "q_d", "x_d", "x_m"] if key == "nonlinear" else
             list(spec.system.input_labels) + list(spec.system.output_labels))
    for n in names:
        assert n in by, n
    units = {v.name: v.unit for v in md.modelVariables}
    expect = {"x": "m", "x_dot": "m/s", "u": "m", "F_T": "N", "T": "N.m", "engine_u": "m", "engine_Fr": "N",
              "rx": "rad", "front_dq": "m", "p_1": "Pa", "q_i": "m3/s"}
    for n, u in expect.items():
        if n in units:
            assert units[n] == u, n
    assert {u.name for u in md.unitDefinitions} >= {units[n] for n in names if units[n]}
    params = [v for v in md.modelVariables if v.causality == "parameter"]
    if key == "nonlinear":
        tunable = {v.name for v in params if v.variability == "tunable"}
        assert {"k_r", "C_10", "gas_content", "C_20", "R_turb", "gap", "integrator_rtol"} <= tunable
    else:
        assert params and all(v.variability == "fixed" and v.name[0] in "ABCD" for v in params)
        sys = spec.system
        assert len(params) == sys.nstates ** 2 + sys.nstates * (sys.ninputs + sys.noutputs) + \
            sys.noutputs * sys.ninputs
    with zipfile.ZipFile(res.path) as zf:
        files = set(zf.namelist())
    assert {"sources/am_fmi2.c", "sources/am_config.h", "sources/am_model.h"} <= files
    assert f"binaries/{fmpy.platform}/{res.model_name}{fmpy.sharedLibraryExtension}" in files
    assert not any("fmi2Functions.h" in f for f in files)  # the FMI headers come from the build tool (fmpy)


# ------------------------------------------------------------------ linear blocks
@pytest.mark.slow
@pytest.mark.parametrize("kind", ["step", "sine"])
@pytest.mark.parametrize("key", list(LINEAR))
def test_linear_fmu_with_held_inputs_equals_the_exact_zero_order_hold_response(built, key, kind):
    # fmpy.simulate_fmu holds each input sample over the step (co-simulation without input derivatives;
    # model exchange with a staircase table whose repeated times are input events).  Co-simulation is
    # the FMU's exact discretisation: measured 1e-13 (plant, closed loop) and below, bound 1e-9.  Model
    # exchange is CVode's integration restarted at every sample (rtol 1e-12): measured 2.4e-8 (plant),
    # 1.9e-8 (closed loop), 2e-9 (hydraulic mounts), bound 1e-6.
    res, spec = built(key)
    sys = spec.system
    t_end = 0.12
    t = np.arange(round(t_end / H) + 1) * H
    cols = _inputs(sys.input_labels, kind, t)
    U = np.array(list(cols.values()))
    outs = list(sys.output_labels)
    ref = control.forced_response(control.c2d(sys, H, "zoh"), t, U, return_states=True)
    Y = np.atleast_2d(np.asarray(ref.outputs))
    me = _simulate(res.path, "ModelExchange", _staircase(t, cols), outs, t_end, relative_tolerance=1e-12)
    assert _peak_rel_err(me, Y) < ME_ACCURACY
    # Co-simulation: fmpy records the outputs after each step, before it sets the next inputs, so the
    # feedthrough D u of the output at t_k+1 still carries u_k.
    Cd, Dd = np.asarray(sys.C).reshape(len(outs), -1), np.asarray(sys.D).reshape(len(outs), -1)
    X = np.asarray(ref.states).reshape(sys.nstates, t.size)
    Y_cs = Cd @ X + Dd @ np.hstack([U[:, :1], U[:, :-1]])
    cs = _simulate(res.path, "CoSimulation", _table(t, cols), outs, t_end)
    assert _peak_rel_err(cs, Y_cs) < EXACT_DISCRETISATION


@pytest.mark.parametrize("key", list(LINEAR))
def test_linear_fmu_with_interpolated_inputs_equals_the_package_simulation(built, key):
    # A master that sets input derivatives gets the exact solution for inputs linear between samples,
    # the input python-control's forced_response (and activemount.mounts.simulate) assumes.  At the
    # default step the FMU uses the discretisation computed at export (SciPy's expm), at 2.5e-4 s its
    # own Pade exponential: measured 1e-16 to 2e-13, bound 1e-9.  The closed loop of the shipped H-infinity
    # design: 1.3e-8 at 2.5e-4 s (bound 1e-7).  The reference is not the cause (balancing the closed loop
    # changes forced_response by 2e-13); its A has condition number 2.3e7 (controller and plant states in
    # very different units) while |A| h = 0.15, and the FMU's own C exponential works on the unbalanced
    # (augmented) matrix: balancing it there would tighten this.
    res, spec = built(key)
    sys = spec.system
    bound = 1e-7 if key == "closed_loop" else EXACT_DISCRETISATION
    for kind, h in (("step", H), ("sine", 2.5e-4)):
        t = np.arange(round(0.12 / h) + 1) * h
        cols = _inputs(sys.input_labels, kind, t)
        outs = list(sys.output_labels)
        Y = np.atleast_2d(np.asarray(control.forced_response(sys, t, np.array(list(cols.values()))).outputs))
        fmu = _cosim_interpolating(res.path, t, cols, outs)
        assert _peak_rel_err(fmu, Y) < bound, (kind, h)


@pytest.mark.parametrize("key", ["hydraulic_fixed", "hydraulic_free", "quasilinear"])
def test_hydraulic_fmu_reproduces_activemount_simulate(built, key):
    # The same check against the package's own transient simulation of a hydraulic mount.
    from activemount import read_stiffness_data
    from activemount.mounts import estimate_quasilinear

    res, _ = built(key)
    element = {"hydraulic_fixed": lambda: MOUNT_D, "hydraulic_free": lambda: MOUNT_D_FREE,
               "quasilinear": lambda: estimate_quasilinear(read_stiffness_data(STIFFNESS)).at(1.0)}[key]()
    for exc in (step_excitation(0.0, 3.7, 0.01), sinusoid(1.0, 15.0)):
        ref = simulate(element, exc, 0.15, dt=H)
        t = ref.time
        fmu = _cosim_interpolating(res.path, t, {"x": exc.x(t), "x_dot": exc.x_dot(t)}, ["F_T"])
        # simulate() of a linear element is its exact discretisation for inputs linear over each step.
        assert _peak_rel_err(fmu, ref.signal("F_T")) < EXACT_DISCRETISATION, exc.label


def test_closed_loop_is_the_designs_closed_loop(built):
    # Two formations of the loop agree: the exported StateSpace (plant closed by the controller through its
    # sensors on named signals) and DesignResult.evaluate (its own scaled formation), T -> forces.
    from activemount import run_design

    result = run_design(DESIGN)
    cl = design_closed_loop(result)
    f = np.geomspace(2.0, 200.0, 120)
    outs = ["engine_Fr", "transmission_Fr", "front_Fq", "rear_Fq", "x", "rx"]
    # the exported loop is the continuous design's (its discrete implementation runs in an ECU, exported with
    # activemount export controller), so it is compared with the continuous evaluation
    ev = result.evaluate(f_hz=f, outputs=outs, inputs=["T"], torque_nm=1.0, loop="continuous")
    H_cl = np.asarray(cl(2j * np.pi * f))
    idx = [list(cl.output_labels).index(o) for o in outs]
    # Two formations of one system differ by the round-off of a solve with j w I - A, n eps kappa per frequency.
    bound = float(np.max(ss_response_roundoff(np.asarray(cl.A), 2 * np.pi * f)))
    assert _peak_rel_err(H_cl[idx, 0, :], ev.closed_loop[:, 0, :]) < bound
    assert list(cl.input_labels) == ["T"] and cl.output_labels[-1] == "engine_u"
    assert np.all(np.linalg.eigvals(np.asarray(cl.A)).real < 0)
    # and the FMU exports exactly that system
    res, spec = built("closed_loop")
    assert np.array_equal(np.asarray(spec.system.A), np.asarray(cl.A))
    # the plant's, the sensor models' (one state per first-order cell) and the controller's states
    n_sensors = sum(s.nstates for s in result.generalized_plant.sensors.values())
    assert res.n_states == result.generalized_plant.plant.nstates + n_sensors + result.controller.nstates


def test_plant_fmu_is_the_systems_plant(built):
    from activemount import load_system

    P = load_system(SYSTEM).plant()
    res, spec = built("plant")
    assert spec.system is P or np.array_equal(np.asarray(spec.system.A), np.asarray(P.A))
    assert [n for n, _ in res.inputs] == ["T", "engine_u"]
    assert [n for n, _ in res.outputs] == list(P.output_labels)


def test_model_exchange_derivatives_equal_the_state_equations(built):
    # fmi2GetDerivatives at arbitrary states and inputs against A x + B u (exact up to round-off).
    res, spec = built("closed_loop")
    sys = spec.system
    A, B = np.asarray(sys.A), np.asarray(sys.B)
    rng = np.random.default_rng(4)
    with _model_exchange(res.path) as (fmu, vr):
        for _ in range(5):
            x, u = rng.normal(size=sys.nstates), rng.normal(size=sys.ninputs) * 100
            fmu.setReal([vr[n] for n in sys.input_labels], list(u))
            fmu.setContinuousStates((fmpy.fmi2.fmi2Real * sys.nstates)(*x), sys.nstates)
            dx = (fmpy.fmi2.fmi2Real * sys.nstates)()
            fmu.getDerivatives(dx, sys.nstates)
            ref = A @ x + B @ u
            # Dot products of length n + m in another order (C loop against BLAS): each entry within
            # (n + m) eps (|A| |x| + |B| |u|) (Higham 2002, eq. 3.5); twice that for the two evaluations.
            size = np.abs(A) @ np.abs(x) + np.abs(B) @ np.abs(u)
            bound = 2 * (A.shape[1] + B.shape[1]) * np.finfo(float).eps * size
            assert np.all(np.abs(np.array(dx) - ref) <= bound)


class _model_exchange:
    """Context: an initialized model-exchange instance (fmpy's FMU2Model) and the value references."""

    def __init__(self, path, before_init=None):
        self.path, self.before_init = path, before_init

    def __enter__(self):
        md = read_model_description(str(self.path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.dir = fmpy.extract(str(self.path))
        self.fmu = FMU2Model(guid=md.guid, unzipDirectory=self.dir, modelIdentifier=md.modelExchange.modelIdentifier,
                             instanceName="me")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        if self.before_init:
            self.before_init(self.fmu, self.vr)
        self.fmu.exitInitializationMode()
        self.fmu.enterContinuousTimeMode()
        return self.fmu, self.vr

    def __exit__(self, *exc):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


@pytest.mark.slow
@pytest.mark.parametrize("key", list(LINEAR))
def test_linear_fmu_at_its_default_tolerance_meets_the_stated_accuracy(built, key):
    # An importer that integrates the FMU at its DefaultExperiment tolerance (fmpy reads it when given no
    # relative_tolerance) must reproduce the package's response to the accuracy the docs state for model
    # exchange, FMU_ACCURACY["linear"] = 1e-6 of each output's peak (docs/theory.md, section 17.4).  Measured at
    # DEFAULT_TOLERANCE = 1e-11: 3.0e-7 (plant, step), 1.3e-7 (closed loop), 4e-8 (hydraulic mounts); the
    # former default 1e-6 left the plant 1.2e-2 off.
    res, spec = built(key)
    assert float(read_model_description(str(res.path)).defaultExperiment.tolerance) == DEFAULT_TOLERANCE
    sys = spec.system
    t_end = 0.12
    t = np.arange(round(t_end / H) + 1) * H
    cols = _inputs(sys.input_labels, "step", t)
    ref = control.forced_response(control.c2d(sys, H, "zoh"), t, np.array(list(cols.values())))
    me = _simulate(res.path, "ModelExchange", _staircase(t, cols), list(sys.output_labels), t_end)
    assert _peak_rel_err(me, np.atleast_2d(np.asarray(ref.outputs))) < FMU_ACCURACY["linear"]


# ------------------------------------------------------------------ the nonlinear Mount D model
NONLINEAR_CASES = [
    ("loading step 0 -> 3.7 mm", step_excitation(0.0, 3.7, 0.01), 0.25),
    ("unloading step 3.7 -> 0 mm (vacuum, gas)", step_excitation(3.7, 0.0, 0.01), 0.25),
    ("1 mm at 10 Hz about 3.7 mm", sinusoid(1.0, 10.0, mean_mm=3.7), 0.25),
    ("0.2 mm at 100 Hz (free decoupler)", sinusoid(0.2, 100.0), 0.08),
]


@pytest.mark.slow
@pytest.mark.parametrize("case", NONLINEAR_CASES, ids=[c[0] for c in NONLINEAR_CASES])
def test_nonlinear_fmu_with_held_inputs_equals_activemount_simulate(built, case):
    # Same held input in both: fmpy's model exchange (CVode) and co-simulation (the FMU's Dormand-Prince 5(4))
    # at the FMU's DefaultExperiment tolerance, as an importer given no tolerance runs it, against simulate()
    # (LSODA, REF_RTOL_HELD).  Bound: the accuracy the FMUs state for the nonlinear model,
    # FMU_ACCURACY["nonlinear"] = 1e-5 of the peak change of force and pressure, which the default tolerance is
    # chosen to meet (docs/theory.md, section 17.4; the former default 1e-6 left the pressure 1.1e-2 off).
    _, exc, t_end = case
    res, _ = built("nonlinear")
    assert float(read_model_description(str(res.path)).defaultExperiment.tolerance) == DEFAULT_TOLERANCE
    t = np.arange(round(t_end / H) + 1) * H
    x, xd = exc.x(t), exc.x_dot(t)
    ref = simulate(MOUNT_D_NONLINEAR, HeldExcitation(t, x, xd), t_end, dt=H, rtol=REF_RTOL_HELD)
    F, p1 = ref.signal("F_T"), ref.signal("p_1")
    peak_F, peak_p = np.max(np.abs(F - F[0])), np.max(np.abs(p1 - p1[0])) + 1.0
    cols = {"x": x, "x_dot": xd}
    me = _simulate(res.path, "ModelExchange", _staircase(t, cols), ["F_T", "p_1", "x_m"], t_end)
    assert np.max(np.abs(me[0] - F)) < FMU_ACCURACY["nonlinear"] * peak_F
    assert np.max(np.abs(me[1] - p1)) < FMU_ACCURACY["nonlinear"] * peak_p
    cs = _simulate(res.path, "CoSimulation", _table(t, cols), ["F_T", "p_1"], t_end)
    assert np.max(np.abs(cs[1] - p1)) < FMU_ACCURACY["nonlinear"] * peak_p
    # the output after a step still carries the held input (see the linear test)
    F_cs = MOUNT_D_NONLINEAR.k_r * np.r_[x[0], x[:-1]] + MOUNT_D_NONLINEAR.b_r * np.r_[xd[0], xd[:-1]] + \
        MOUNT_D_NONLINEAR.A_r * p1
    assert np.max(np.abs(cs[0] - F_cs)) < FMU_ACCURACY["nonlinear"] * peak_F


@pytest.mark.parametrize("case", NONLINEAR_CASES, ids=[c[0] for c in NONLINEAR_CASES])
def test_nonlinear_fmu_with_interpolated_inputs_follows_the_analytic_excitation(built, case):
    # A master giving input slopes: the FMU sees x and x_dot linear over each 0.1 ms step, simulate()
    # the exact raised cosine or sine; the difference is that interpolation (INTERPOLATION).  The plate
    # position is stopped by the stiff cage: an input error shifts the instant of contact, and the plate,
    # moving at up to its free speed, carries that shift into its position; 5e-3 (five times INTERPOLATION)
    # allows for that.  The 1e-6 m floor on its peak keeps a plate held at rest from dividing by zero.
    _, exc, t_end = case
    res, _ = built("nonlinear")
    ref = simulate(MOUNT_D_NONLINEAR, exc, t_end, dt=H, rtol=REF_RTOL_INTERPOLATED)
    t, F = ref.time, ref.signal("F_T")
    fmu = _cosim_interpolating(res.path, t, {"x": exc.x(t), "x_dot": exc.x_dot(t)}, ["F_T", "x_d", "q_d"])
    assert np.max(np.abs(fmu[0] - F)) < INTERPOLATION * np.max(np.abs(F - F[0]))
    x_d = ref.signal("x_d")  # the plate (see above)
    assert np.max(np.abs(fmu[1] - x_d)) < 5 * INTERPOLATION * max(np.max(np.abs(x_d)), 1e-6)


def test_nonlinear_fmu_with_a_fixed_decoupler(built):
    # Four states, no decoupler outputs; the interpolating master's error (INTERPOLATION) on the loading step.
    res, _ = built("nonlinear_fixed")
    assert [n for n, _ in res.outputs] == ["F_T", "p_1", "p_2", "q_i", "x_m"] and res.n_states == 4
    mount = MOUNT_D_NONLINEAR.with_fixed_decoupler()
    exc = step_excitation(0.0, 3.7, 0.01)
    ref = simulate(mount, exc, 0.2, dt=H, rtol=REF_RTOL_INTERPOLATED)
    t, F = ref.time, ref.signal("F_T")
    fmu = _cosim_interpolating(res.path, t, {"x": exc.x(t), "x_dot": exc.x_dot(t)}, ["F_T"])
    assert np.max(np.abs(fmu[0] - F)) < INTERPOLATION * np.max(np.abs(F - F[0]))


def test_nonlinear_fmu_starts_at_the_static_equilibrium_and_its_derivatives_equal_the_package_model(built):
    res, _ = built("nonlinear")
    x0 = 3.7e-3
    mount = MOUNT_D_NONLINEAR
    units = mount.state_units()
    n = len(units)

    def preload(fmu, vr):
        fmu.setReal([vr["x"], vr["x_dot"]], [x0, 0.0])

    with _model_exchange(res.path, before_init=preload) as (fmu, vr):
        z = (fmpy.fmi2.fmi2Real * n)()
        fmu.getContinuousStates(z, n)
        z0 = mount.equilibrium_state(x0) / units
        # Both solve V_1(p) + C_2(x) p = A_r x for p: the FMU by bisection to a bracket of 1e-12 relative,
        # the package by brentq (rtol 1e-14): they agree to ~2e-12 of p; 1e-10 leaves 50x for the round-off
        # of the volume laws near the root.  atol 1e-12 (scaled states of order 1) for the states at rest (0).
        assert np.allclose(np.array(z), z0, rtol=1e-10, atol=1e-12)
        # k_r x + A_r p, both terms positive: as accurate as p.
        assert fmu.getReal([vr["F_T"]])[0] == pytest.approx(mount.static_force(x0), rel=1e-10)
        # right-hand side at states off equilibrium (plate in contact, vacuum, stiffening) and inputs
        io = mount.iosystem()
        for zs, u in (([0.5, 3.0, -1.0, 0.58, -0.3, 2.0], [2e-3, 0.2]),
                      ([-60.0, 1.0, 2.0, -0.6, 0.4, 1.0], [-1e-3, -0.5]),
                      ([250.0, 3.0, 0.1, 0.1, 0.0, 3.7], [4e-3, 0.0])):
            zs = np.array(zs)
            zs[0] = zs[0] * 1e3 / units[0]  # the first entry in kPa
            fmu.setReal([vr["x"], vr["x_dot"]], u)
            fmu.setContinuousStates((fmpy.fmi2.fmi2Real * n)(*zs), n)
            dz = (fmpy.fmi2.fmi2Real * n)()
            fmu.getDerivatives(dz, n)
            ref = np.asarray(io.dynamics(0.0, zs, np.array(u)))
            # The same equations in C and in Python: each term to a few ulp (libm's pow and exp may differ by
            # one), magnified by the cancellation in the sums (A_r x_dot - q, p_1 - p_2 - dp) by at most the
            # terms' size over the result's; 1e-10 of the largest derivative allows a ratio of 1e5.
            assert np.allclose(np.array(dz), ref, rtol=1e-10, atol=1e-10 * np.max(np.abs(ref)))
            y = fmu.getReal([vr[s] for s in ("F_T", "p_1", "p_2", "q_i", "q_d", "x_d", "x_m")])
            # Outputs are the states times their units and a three-term force sum: a few ulp (rtol 1e-12 is
            # 4.5e3 eps); atol 1e-15 only for outputs that are zero in these states.
            assert np.allclose(y, np.asarray(io.output(0.0, zs, np.array(u))), rtol=1e-12, atol=1e-15)


def test_nonlinear_parameters_are_tunable_and_checked(built, capsys):
    res, _ = built("nonlinear")
    mount = MOUNT_D_NONLINEAR
    exc = step_excitation(0.0, 3.7, 0.01)
    t = np.arange(801) * H
    # The tunable constants are the model's: a stiffer rubber and a softer top chamber as in the package.
    changed = {"k_r": 1.5 * mount.k_r, "C_10": 0.8 * mount.top.C_10}
    fmu = _cosim_interpolating(res.path, t, {"x": exc.x(t), "x_dot": exc.x_dot(t)}, ["F_T"], changed)
    ref = simulate(mount.replace(k_r=changed["k_r"], top=mount.top.replace(C_10=changed["C_10"])), exc,
                   float(t[-1]), dt=H, rtol=REF_RTOL_INTERPOLATED)
    F = ref.signal("F_T")
    # The interpolating master's error (INTERPOLATION); the changed parameters move the force by > 10 %.
    assert np.max(np.abs(fmu[0] - F)) < INTERPOLATION * np.max(np.abs(F))
    assert np.max(np.abs(fmu[0] - simulate(mount, exc, float(t[-1]), dt=H).signal("F_T"))) > 0.1 * np.max(F)
    # A value the law forbids is refused, and the FMU's message names it.
    capsys.readouterr()
    with pytest.raises(FMICallException):
        _cosim_interpolating(res.path, t[:3], {"x": 0 * t[:3], "x_dot": 0 * t[:3]}, ["F_T"], {"C_10": -1e-11})
    assert "parameter C_10 = -1e-11 must be > 0" in capsys.readouterr().out


# ------------------------------------------------------------------ the written file
def _umask():
    """The process's umask (reading it means setting it: set it back at once)."""
    old = os.umask(0o022)
    os.umask(old)
    return old


@pytest.fixture(params=[0o022, 0o002, 0o077], ids=lambda m: f"umask {m:03o}")
def umask(request):
    """Run the test under the umask of the parameter, then restore the process's."""
    old = os.umask(request.param)
    try:
        yield request.param
    finally:
        os.umask(old)


def test_fmu_gets_the_mode_of_a_newly_created_file(umask, tmp_path):
    # Written beside the output and renamed onto it, the FMU must still get the mode any program's new file
    # gets (open(..., "w"): 0o666 less the umask), not tempfile.mkstemp's owner-only 0o600.
    res = export_fmu(VoigtElement(k=1e5, c=100.0), tmp_path / "v.fmu", compile=False)
    assert stat.S_IMODE(res.path.stat().st_mode) == 0o666 & ~umask
    (tmp_path / "reference").touch()  # what the umask gives a new file here, by the system's own rule
    assert stat.S_IMODE(res.path.stat().st_mode) == stat.S_IMODE((tmp_path / "reference").stat().st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["reference", "v.fmu"]  # no temporary file left


def test_compiled_fmu_gets_the_mode_of_a_newly_created_file(built):
    res, _ = built("voigt")
    assert stat.S_IMODE(res.path.stat().st_mode) == 0o666 & ~_umask()


# ------------------------------------------------------------------ source FMU, errors
def test_source_only_fmu_builds_elsewhere_with_fmpy(tmp_path):
    res = export_fmu(VoigtElement(k=1e5, c=100.0), tmp_path / "v.fmu", compile=False)
    assert res.platform is None and validate_fmu(str(res.path)) == []
    with zipfile.ZipFile(res.path) as zf:
        assert not any(n.startswith("binaries/") and n.endswith(fmpy.sharedLibraryExtension) for n in zf.namelist())
    from fmpy.build import build_platform_binary

    unzipped = tmp_path / "unzipped"
    fmpy.extract(str(res.path), str(unzipped))
    build_platform_binary(unzipped)
    t = np.arange(101) * H
    cols = {"x": 1e-3 * np.sin(60 * t), "x_dot": 60e-3 * np.cos(60 * t)}
    out = _simulate(unzipped, "ModelExchange", _staircase(t, cols), ["F_T"], float(t[-1]))
    # A Voigt block has no state: F_T = k x + c x_dot is a two-term sum, a few ulp (rtol 1e-12 is 4.5e3 eps);
    # atol 1e-12 N (forces up to 100 N) only where the sum passes through zero.
    assert np.allclose(out[0], 1e5 * cols["x"] + 100.0 * cols["x_dot"], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("model, kw, text", [
    ("no_such_mount", {}, "mount_D_nonlinear"),
    (REPO / "README.md", {}, "unknown kind"),
    ("mount_D", {"amplitude_mm": 1.0}, "quasi-linear"),
    (STIFFNESS, {}, "amplitude"),
    (TabulatedElement([0.0, 100.0], [1e5, 2e5], [10.0, 20.0]), {}, "state-space"),
    (control.ss(-1.0, 1.0, 1.0, 0.0, dt=True), {}, r"sample period dt > 0 in seconds.*dt = True"),
    (3.14, {}, "cannot be exported"),
], ids=["unknown name", "unknown file", "amplitude without a quasi-linear mount", "quasi-linear without amplitude",
        "tabulated", "discrete time without a sample period", "not a model"])
def test_bad_models_are_refused_with_a_clear_message(tmp_path, model, kw, text):
    with pytest.raises(ParameterError, match=text):
        export_fmu(model, tmp_path / "m.fmu", **kw)
    assert list(tmp_path.iterdir()) == []


def test_unknown_model_lists_the_known_ones(tmp_path):
    with pytest.raises(ParameterError) as exc:
        export_fmu("mount_E", tmp_path / "m.fmu")
    for name in ("mount_D", "mount_D_free", "active_mount_D", "piezo_mount", "mount_D_nonlinear", ".toml", ".csv"):
        assert name in str(exc.value)


@pytest.mark.parametrize("where, text", [
    ("missing/m.fmu", "does not exist"), ("file.txt/m.fmu", "is not a folder"), ("m.zip", "must end in .fmu"),
    ("folder.fmu", "is a folder")])
def test_output_path_that_cannot_be_written_is_refused(tmp_path, where, text):
    (tmp_path / "file.txt").write_text("x")
    (tmp_path / "folder.fmu").mkdir()
    with pytest.raises(ParameterError, match=text):
        export_fmu("mount_D", tmp_path / where)


def test_read_only_output_folder_is_refused(tmp_path, monkeypatch):
    # Root writes through permission bits, so the probe write itself is made to fail.
    import tempfile

    def denied(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", denied)
    with pytest.raises(ParameterError, match="cannot be written"):
        export_fmu("mount_D", tmp_path / "m.fmu")


def test_missing_compiler_or_cmake_is_reported_with_what_was_searched(tmp_path, monkeypatch):
    from activemount.io.fmu import build

    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(ToolchainError, match=r"no C compiler found: searched \$CC \(not set\) and cc, gcc, clang"):
        export_fmu("mount_D", tmp_path / "m.fmu")
    monkeypatch.setenv("CC", "no-such-compiler")
    with pytest.raises(ToolchainError, match="no-such-compiler"):
        export_fmu("mount_D", tmp_path / "m.fmu")
    monkeypatch.setenv("CC", shutil.which("true", path="/usr/bin:/bin"))
    monkeypatch.setattr(build, "_cmake_folders", lambda: [str(tmp_path)])
    with pytest.raises(ToolchainError, match="CMake not found"):
        export_fmu("mount_D", tmp_path / "m.fmu")
    assert not list(tmp_path.glob("*.fmu"))
    # without a compiler the source FMU can still be written
    assert export_fmu("mount_D", tmp_path / "m.fmu", compile=False).platform is None


def test_a_failing_compiler_gives_a_build_error_and_no_file(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", shutil.which("false", path="/usr/bin:/bin"))
    with pytest.raises(BuildError, match="failed"):
        export_fmu("mount_D", tmp_path / "m.fmu")
    assert list(tmp_path.iterdir()) == []


def test_stroke_limit_of_an_active_mount_is_stated_on_its_command(tmp_path):
    from activemount.mounts import ACTIVE_MOUNT_D, Actuator

    mount = ACTIVE_MOUNT_D.with_actuator(Actuator(f_a_hz=150.0, zeta=0.7, stroke_limit_m=0.4e-3))
    res = export_fmu(mount, tmp_path / "a.fmu", compile=False)
    u = next(v for v in read_model_description(str(res.path)).modelVariables if v.name == "u")
    assert "stroke limit 0.4 mm is not enforced" in u.description and res.n_states == 4


def test_names_must_be_unique(tmp_path):
    sys = control.ss(-1.0, 1.0, 1.0, 0.0, inputs=["a"], outputs=["a"], states=["s"])
    with pytest.raises(ParameterError, match="repeated: a"):
        export_fmu(sys, tmp_path / "m.fmu")
