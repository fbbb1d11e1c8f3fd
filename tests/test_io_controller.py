"""Export of a discrete controller: its co-simulation FMU (in fmpy) and .mat file reproduce its difference equations.

References: the direct recursion ``x[k+1] = A x[k] + B y[k]``, ``u[k] = C x[k] + D y[k]`` in numpy
(:func:`helpers.discrete_response`) and python-control's ``forced_response`` of the discrete system.
"""

from __future__ import annotations

import shutil

import control
import fmpy
import numpy as np
import pytest
import scipy.io
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.validation import validate_fmu

from activemount.errors import ParameterError
from activemount.io import export_fmu, export_mat, exportable

from helpers import discrete_controllers, discrete_response, discrete_test_inputs, peak_rel_err

KEYS = ["sdof-zoh", "sdof-tustin", "mimo", "static"]

#: Two evaluations in double of the same sums (the FMU's loops and numpy's matrix products, whose order of
#: summation differs): each dot product of n + m <= 6 terms errs by ~6 eps = 1.3e-15 relative to its terms;
#: the recursion carries an error for its memory, 1 / (1 - 0.9982) = 550 samples for the slowest pole of
#: the sampled single-DOF controller, so ~7e-13 of the peak at worst.  Measured: below 1e-14.
EXACT = 1e-12


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """Each controller's FMU, exported once: ``key -> (FmuExport, controller)``."""
    folder = tmp_path_factory.mktemp("controller_fmus")
    return {key: (export_fmu(K, folder / f"{key.replace('-', '_')}.fmu"), K)
            for key, K in discrete_controllers().items()}


class Slave:
    """fmpy's co-simulation API, instantiated from an FMU and freed on exit."""

    def __init__(self, path):
        self.path = path

    def __enter__(self):
        self.md = read_model_description(str(self.path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = fmpy.extract(str(self.path))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="controller")
        self.fmu.instantiate()
        return self

    def __exit__(self, *exc):
        try:
            self.fmu.freeInstance()
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)


def _master(path, K, U, x0=None):
    """The master's convention at each communication point t_k: set y[k], read u[k], doStep(t_k, dt)."""
    with Slave(path) as s:
        fmu, vr = s.fmu, s.vr
        dt = float(K.dt)
        fmu.setupExperiment(startTime=0.0)
        if x0 is not None:
            states = [v.name for v in s.md.modelVariables if v.variability == "discrete" and v.causality == "local"]
            fmu.setReal([vr[n] for n in states], list(x0))
        fmu.enterInitializationMode()
        ivr = [vr[n] for n in K.input_labels]
        ovr = [vr[n] for n in K.output_labels]
        fmu.setReal(ivr, list(U[:, 0]))
        fmu.exitInitializationMode()
        Y = np.empty((K.noutputs, U.shape[1]))
        for k in range(U.shape[1]):
            fmu.setReal(ivr, list(U[:, k]))
            Y[:, k] = fmu.getReal(ovr)
            fmu.doStep(currentCommunicationPoint=k * dt, communicationStepSize=dt)
        fmu.terminate()
    return Y


@pytest.mark.parametrize("key", KEYS)
def test_fmu_is_valid_cosimulation_only_at_the_sample_period_with_units(fmus, key):
    res, K = fmus[key]
    assert validate_fmu(str(res.path)) == []
    md = read_model_description(str(res.path))
    assert md.modelExchange is None and md.coSimulation is not None
    assert not md.coSimulation.canHandleVariableCommunicationStepSize and not md.coSimulation.canInterpolateInputs
    assert float(md.defaultExperiment.stepSize) == float(K.dt) and res.interfaces == ["CoSimulation"]
    by = {v.name: v for v in md.modelVariables}
    for n in K.input_labels:
        assert by[n].causality == "input"
    for n in K.output_labels:
        assert by[n].causality == "output" and by[n].variability == "discrete"
    states = [v for v in md.modelVariables if v.causality == "local"]
    assert len(states) == K.nstates and all(v.variability == "discrete" and v.initial == "exact" for v in states)
    units = {"F_T": "N", "u": "m", "engine_Fr": "N", "engine_u": "m"}
    for n in [*K.input_labels, *K.output_labels]:
        assert by[n].unit == units.get(n, by[n].unit) and by[n].unit is not None, n
    assert "sample period" in md.description and "sample period" in res.summary()


@pytest.mark.parametrize("signal", ["step", "random"])
@pytest.mark.parametrize("key", KEYS)
def test_fmu_reproduces_the_difference_equations(fmus, key, signal):
    res, K = fmus[key]
    U = discrete_test_inputs(K)[signal]
    Y_ref, _ = discrete_response(K, U)
    Y = _master(res.path, K, U)
    assert peak_rel_err(Y, Y_ref) < EXACT
    # python-control's own simulation of the discrete system, an independent reference
    fr = control.forced_response(K, np.arange(U.shape[1]) * float(K.dt), U)
    assert peak_rel_err(Y, np.atleast_2d(fr.outputs)) < EXACT


@pytest.mark.parametrize("key", ["sdof-tustin", "mimo"])
def test_fmpy_simulate_fmu_records_after_the_step_before_the_next_input(fmus, key):
    # fmpy.simulate_fmu sets y[k], steps, then records: the value at t_k+1 is C x[k+1] + D y[k] (the feedthrough
    # of the input still set), the documented reading between steps.
    res, K = fmus[key]
    U = discrete_test_inputs(K)["random"][:, :200]
    dt = float(K.dt)
    t = np.arange(U.shape[1]) * dt
    table = np.array(list(zip(t, *U)), dtype=[("time", float)] + [(n, float) for n in K.input_labels])
    out = fmpy.simulate_fmu(str(res.path), fmi_type="CoSimulation", input=table, output_interval=dt,
                            stop_time=t[-1], output=list(K.output_labels))
    Y = np.array([out[n] for n in K.output_labels])
    _, X = discrete_response(K, U)
    C, D = np.asarray(K.C).reshape(K.noutputs, -1), np.asarray(K.D)
    expect = C @ X + D @ np.hstack([U[:, :1], U[:, :-1]])
    assert Y.shape == expect.shape and peak_rel_err(Y, expect) < EXACT


def test_fmu_starts_from_a_state_set_before_initialization(fmus):
    res, K = fmus["mimo"]
    x0 = np.array([1.0, -2.0, 0.5, 3.0])
    U = np.zeros((2, 60))
    Y_ref, _ = discrete_response(K, U, x0=x0)
    # the free response C A^k x0 decays from |C x0| ~ 1e-3 (C scaled 1e-3): relative to its peak as above
    assert peak_rel_err(_master(res.path, K, U, x0=x0), Y_ref) < EXACT


def test_fmu_refuses_another_step_size_and_model_exchange(fmus):
    res, K = fmus["sdof-zoh"]
    with Slave(res.path) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        s.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=float(K.dt))
        with pytest.raises(FMICallException):
            s.fmu.doStep(currentCommunicationPoint=float(K.dt), communicationStepSize=2 * float(K.dt))
    md = read_model_description(str(res.path))
    unzipped = fmpy.extract(str(res.path))
    try:
        me = FMU2Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                       instanceName="me")
        with pytest.raises(Exception, match="instantiate"):
            me.instantiate()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)


def test_export_refuses_a_step_other_than_the_sample_period_and_an_unspecified_one(tmp_path):
    K = discrete_controllers()["sdof-zoh"]
    with pytest.raises(ParameterError, match=r"step_size_s.*differs from the discrete controller's sample period"):
        export_fmu(K, tmp_path / "k.fmu", step_size_s=2e-4, compile=False)
    K_true = control.ss(K.A, K.B, K.C, K.D, True, inputs=["F_T"], outputs=["u"])
    with pytest.raises(ParameterError, match=r"sample period dt > 0 .* dt = True"):
        exportable(K_true)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("key", KEYS)
def test_mat_round_trip_gives_the_same_discrete_system(tmp_path, key):
    K = discrete_controllers()[key]
    m = scipy.io.loadmat(export_mat(K, tmp_path / "k.mat"))
    assert float(m["Ts"][0, 0]) == float(K.dt)  # MATLAB's ss(A, B, C, D, Ts)
    for name in "ABCD":
        assert np.array_equal(m[name].reshape(np.shape(getattr(K, name))), np.asarray(getattr(K, name), float))
    assert [str(c[0]) for c in m["InputName"].ravel()] == list(K.input_labels)
    assert [str(c[0]) for c in m["OutputName"].ravel()] == list(K.output_labels)
    desc = str(m["description"][0])
    assert "x[k+1] = A x[k] + B y[k]" in desc and "Ts =" in desc
    back = control.ss(m["A"].reshape(np.shape(K.A)), m["B"].reshape(np.shape(K.B)), m["C"].reshape(np.shape(K.C)),
                      m["D"], float(m["Ts"][0, 0]))
    U = discrete_test_inputs(K)["random"]
    # the same matrices bit for bit (above); the recursions differ only by numpy's order of summation for the
    # loaded (column-major) arrays: EXACT as for the FMU
    assert back.dt == K.dt and peak_rel_err(discrete_response(back, U)[0], discrete_response(K, U)[0]) < EXACT


def test_mat_of_a_continuous_model_says_ts_zero(tmp_path):
    m = scipy.io.loadmat(export_mat("mount_D", tmp_path / "m.mat"))
    assert float(m["Ts"][0, 0]) == 0.0
