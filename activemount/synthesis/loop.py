"""Closing the loop of a named plant and a controller by signal names.

A controller designed by :mod:`activemount.synthesis` maps the measured
signals to the actuator inputs, ``u = K y`` (python-control's positive
feedback convention), with inputs named like the signals it measures (a
force sensor ``engine_Fr``, a measured reference ``T``) and outputs named like
the plant inputs it drives (``engine_u``).  :func:`close_loop` connects the
two by those names: a controller input named like a plant output is fed back,
one named like an exogenous plant input is that input itself (feedforward from
a measured reference).  Sensor noise is no part of the physical plant, so the
closed loop has none.  Every evaluation (``DesignResult.evaluate``, the study,
order plots, the tests) closes its loops here.

The result is what ``control.interconnect([plant, controller], inplist=inputs,
outlist=outputs)`` forms by the same names (a test checks it), written out as
a lower linear fractional transformation so that a loop through both
feedthroughs (an H-infinity controller with ``D_k != 0`` on a force sensor that
sees the actuator directly) is solved, where ``interconnect`` refuses it as an
algebraic loop.
"""

from __future__ import annotations

import control
import numpy as np

from ..errors import ParameterError

__all__ = ["close_loop", "controller_signals", "sensed_plant", "with_sensors", "SENSED_PREFIX"]

#: Prefix of the output that is a signal seen through its sensor model ("sensed:transmission_Fr").
SENSED_PREFIX = "sensed:"

_WHERE = "close_loop"


def controller_signals(plant, controller, where=_WHERE):
    """How a controller's signals attach to a plant, checked.

    Parameters
    ----------
    plant : control.StateSpace
        Physical plant with named inputs and outputs.
    controller : control.StateSpace
        Controller with inputs named after plant outputs (sensors) or
        exogenous plant inputs (references) and outputs named after plant inputs.

    Returns
    -------
    dict
        ``sensors`` (controller inputs that are plant outputs), ``references``
        (controller inputs that are plant inputs), ``actuators`` (controller
        outputs), each a list of names in the controller's order.

    Raises
    ------
    ParameterError
        A controller signal that names no plant signal, a reference that the
        controller also drives, or an actuator input named twice.
    """
    p_in, p_out = list(plant.input_labels), list(plant.output_labels)
    k_in, k_out = list(controller.input_labels), list(controller.output_labels)
    bad = [s for s in k_out if s not in p_in]
    if bad:
        raise ParameterError(f"{where}: controller outputs {bad} are not plant inputs (the plant has inputs "
                             f"{p_in}); name the controller's outputs after the actuator inputs it drives")
    if len(set(k_out)) != len(k_out):
        raise ParameterError(f"{where}: controller outputs {k_out} name an actuator input twice")
    sensors, references = [], []
    for s in k_in:
        if s in p_out:
            sensors.append(s)
        elif s in p_in and s not in k_out:
            references.append(s)
        elif s in k_out:
            raise ParameterError(f"{where}: controller input '{s}' is one of its own outputs (an actuator "
                                 "command); a controller measures plant outputs or exogenous inputs")
        else:
            raise ParameterError(f"{where}: controller input '{s}' names no plant output or input; the plant "
                                 f"has outputs {p_out} and inputs {p_in}")
    return dict(sensors=sensors, references=references, actuators=k_out)


def sensed_plant(plant, sensors):
    """The plant with each sensed signal appended as an output seen through its sensor's dynamics.

    A sensor model is a SISO system from the true signal to the measured one (a load cell's
    high-pass, a reference with its mean removed).  Its input is a plant output (a force) or a plant
    input (a measured reference such as the torque ``T``); its states are appended after the plant's,
    in the order of ``sensors``, and its output is named ``"sensed:<signal>"``.

    Parameters
    ----------
    plant : control.StateSpace
        Physical plant with named inputs and outputs.
    sensors : dict
        Signal name -> SISO ``control.StateSpace`` (or ``control.LTI``) of its sensor.

    Returns
    -------
    control.StateSpace
        The plant's inputs; its outputs, then ``"sensed:<signal>"`` per sensor; states the plant's, then
        the sensors'.

    Raises
    ------
    ParameterError
        A sensor that is not SISO, not continuous time, or names no plant signal.
    """
    A, B, C, D = (np.asarray(M, float) for M in (plant.A, plant.B, plant.C, plant.D))
    n, m = plant.nstates, plant.ninputs
    A, B, C = A.reshape(n, n), B.reshape(n, m), C.reshape(plant.noutputs, n)
    p_in, p_out = list(plant.input_labels), list(plant.output_labels)
    names, states = list(p_out), list(plant.state_labels)
    blocks = []
    for sig, H in sensors.items():
        if not isinstance(H, control.LTI) or H.ninputs != 1 or H.noutputs != 1 or not H.isctime():
            raise ParameterError(f"sensed_plant: the sensor of '{sig}' must be a SISO continuous-time system")
        H = control.ss(H)
        if sig in p_out:
            i = p_out.index(sig)
            cin, din = C[i], D[i]
        elif sig in p_in:
            cin, din = np.zeros(n), np.eye(m)[p_in.index(sig)]
        else:
            raise ParameterError(f"sensed_plant: sensor '{sig}' names no plant output or input; the plant has "
                                 f"outputs {p_out} and inputs {p_in}")
        blocks.append((sig, H, cin, din))
    nsx = sum(H.nstates for _, H, _, _ in blocks)
    Aa = np.zeros((n + nsx, n + nsx))
    Aa[:n, :n] = A
    Ba = np.vstack([B, np.zeros((nsx, m))])
    Ca = np.hstack([C, np.zeros((plant.noutputs, nsx))])
    Da = D.copy()
    k = n
    extra_C, extra_D = [], []
    for sig, H, cin, din in blocks:
        a, b, c, d = (np.asarray(M, float) for M in (H.A, H.B, H.C, H.D))
        q = H.nstates
        a, b, c, d = a.reshape(q, q), b.reshape(q, 1), c.reshape(1, q), float(np.asarray(d).ravel()[0])
        Aa[k:k + q, k:k + q] = a
        Aa[k:k + q, :n] = b @ cin[None, :]
        Ba[k:k + q] = b @ din[None, :]
        row = np.zeros(n + nsx)
        row[:n] = d * cin
        row[k:k + q] = c[0]
        extra_C.append(row)
        extra_D.append(d * din)
        states += [f"sensor_{sig}_x{j}" for j in range(q)]  # legal in FMI names, as every state
        names.append(SENSED_PREFIX + sig)
        k += q
    if blocks:
        Ca = np.vstack([Ca, np.array(extra_C)])
        Da = np.vstack([Da, np.array(extra_D)])
    return control.ss(Aa, Ba, Ca, Da, inputs=p_in, outputs=names, states=states if n + nsx else None,
                      name=plant.name)


def close_loop(plant, controller, inputs=None, outputs=None, *, state_scale=None, name="closed_loop",
               sensors=None):
    """Closed loop of a plant and a controller, connected by signal names.

    Parameters
    ----------
    plant : control.StateSpace
        Physical plant with named inputs (exogenous ones and the actuator
        inputs) and outputs.
    controller : control.StateSpace
        ``u = K y`` (positive feedback); inputs named after the plant outputs
        it measures or the exogenous plant inputs it takes as references,
        outputs after the plant inputs it drives.
    inputs : list of str, optional
        Inputs of the closed loop: exogenous plant inputs (default: every
        plant input the controller does not drive).  A reference the
        controller measures must be among them.
    outputs : list of str, optional
        Outputs of the closed loop: plant outputs and/or controller outputs
        (the actuator commands); default every plant output, then the commands.
    state_scale : array_like, optional
        Diagonal similarity of the plant's states before closing the loop
        (``x = diag(state_scale) x_s``; the input/output map is unchanged,
        the realization better conditioned).
    name : str
    sensors : dict, optional
        Signal name -> SISO sensor model (true signal -> measured): the controller input of that name is
        fed the signal through its sensor (:func:`sensed_plant`), as in the design's generalized plant.
        ``state_scale`` then covers the sensors' states too (after the plant's).

    Returns
    -------
    control.StateSpace
        ``inputs -> outputs`` with those names; states: the plant's (then the sensors'), then the
        controller's.

    Examples
    --------
    >>> P = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], inputs=["T", "u"], outputs=["F"])
    >>> K = control.ss([], [], [], [[-2.0]], inputs=["F"], outputs=["u"])    # u = -2 F
    >>> cl = close_loop(P, K, outputs=["F", "u"])
    >>> cl.input_labels, round(float(cl.dcgain()[0, 0]), 6)        # F / T = 1 / (1 + 2)
    (['T'], 0.333333)
    """
    if not isinstance(plant, control.StateSpace) or not isinstance(controller, control.StateSpace):
        raise ParameterError(f"{_WHERE}: plant and controller must be control.StateSpace systems, got "
                             f"{type(plant).__name__} and {type(controller).__name__}")
    if sensors:
        sensors = {k: v for k, v in sensors.items() if k in list(controller.input_labels)}
    if sensors:
        controller_signals(plant, controller)  # the names are checked against the true plant first
        free = [s for s in plant.input_labels if s not in controller.output_labels]
        inputs = list(free) if inputs is None else list(inputs)
        outputs = list(plant.output_labels) + list(controller.output_labels) if outputs is None else list(outputs)
        plant, controller = with_sensors(plant, controller, sensors)
    dt = _common_dt(plant, controller)
    sig = controller_signals(plant, controller)
    p_in = list(plant.input_labels)
    free = [s for s in p_in if s not in sig["actuators"]]
    inputs = list(free) if inputs is None else list(inputs)
    outputs = list(plant.output_labels) + sig["actuators"] if outputs is None else list(outputs)
    for s in inputs:
        if s not in free:
            raise ParameterError(f"{_WHERE}: input '{s}' is not an exogenous plant input (inputs not driven by "
                                 f"the controller: {free})")
    missing = [s for s in sig["references"] if s not in inputs]
    if missing:
        raise ParameterError(f"{_WHERE}: the controller measures the references {missing}, which are not among "
                             f"the closed loop's inputs {inputs}; add them")
    known = set(plant.output_labels) | set(sig["actuators"])
    bad = [s for s in outputs if s not in known]
    if bad:
        raise ParameterError(f"{_WHERE}: outputs {bad} are neither plant outputs nor controller outputs")
    A, B, C, D = (np.asarray(M, float) for M in (plant.A, plant.B, plant.C, plant.D))
    n = plant.nstates
    A, B, C = A.reshape(n, n), B.reshape(n, plant.ninputs), C.reshape(plant.noutputs, n)
    if state_scale is not None:
        d = np.asarray(state_scale, float)
        if d.shape != (n,) or not np.all(d > 0):
            raise ParameterError(f"{_WHERE}: state_scale must hold {n} positive numbers")
        A, B, C = A * (1 / d)[:, None] * d[None, :], B / d[:, None], C * d[None, :]
    nk = controller.nstates
    Ak = np.asarray(controller.A, float).reshape(nk, nk)
    Bk = np.asarray(controller.B, float).reshape(nk, controller.ninputs)
    Ck = np.asarray(controller.C, float).reshape(controller.noutputs, nk)
    Dk = np.asarray(controller.D, float).reshape(controller.noutputs, controller.ninputs)
    p_out = list(plant.output_labels)
    iw = [p_in.index(s) for s in inputs]
    iu = [p_in.index(s) for s in sig["actuators"]]
    # What the controller measures, m = Cm x + Dmw w + Dmu u: plant outputs, and the references themselves.
    Cm = np.zeros((controller.ninputs, n))
    Dmw = np.zeros((controller.ninputs, len(inputs)))
    Dmu = np.zeros((controller.ninputs, len(iu)))
    for r, s in enumerate(controller.input_labels):
        if s in p_out:
            i = p_out.index(s)
            Cm[r], Dmw[r], Dmu[r] = C[i], D[i, iw], D[i, iu]
        else:
            Dmw[r, inputs.index(s)] = 1.0
    # u = Ck xk + Dk m: with a feedthrough on both sides the loop is algebraic, u = E^-1 (...), E = I - Dk Dmu.
    E = np.eye(len(iu)) - Dk @ Dmu
    if np.linalg.cond(E) > 1e12:
        raise ParameterError(f"{_WHERE}: I - Dk D_yu is singular: the loop of the controller's and the plant's "
                             "feedthroughs is ill-posed")
    Ei = np.linalg.inv(E)
    Ux, Uk, Uw = Ei @ Dk @ Cm, Ei @ Ck, Ei @ Dk @ Dmw  # u = Ux x + Uk xk + Uw w
    Bw, Bu = B[:, iw], B[:, iu]
    Acl = np.block([[A + Bu @ Ux, Bu @ Uk], [Bk @ (Cm + Dmu @ Ux), Ak + Bk @ Dmu @ Uk]])
    Bcl = np.vstack([Bw + Bu @ Uw, Bk @ (Dmw + Dmu @ Uw)])
    rows_C, rows_D = [], []
    for s in outputs:
        if s in sig["actuators"]:
            j = sig["actuators"].index(s)
            rows_C.append(np.concatenate([Ux[j], Uk[j]]))
            rows_D.append(Uw[j])
        else:
            i = p_out.index(s)
            rows_C.append(np.concatenate([C[i] + D[i, iu] @ Ux, D[i, iu] @ Uk]))
            rows_D.append(D[i, iw] + D[i, iu] @ Uw)
    Ccl = np.array(rows_C).reshape(len(outputs), n + nk)
    Dcl = np.array(rows_D).reshape(len(outputs), len(inputs))
    states = [f"plant.{x}" for x in plant.state_labels] + [f"controller.{x}" for x in controller.state_labels]
    return control.ss(Acl, Bcl, Ccl, Dcl, dt, inputs=inputs, outputs=outputs, states=states if n + nk else None,
                      name=name)


def _common_dt(plant, controller):
    """The sample time both share: 0 (continuous), or a discrete ``dt``; a static controller takes the plant's.

    The lower fractional transformation is the same algebra in continuous and discrete time.
    """
    def dt_of(sys):
        return 0 if sys.isctime() else sys.dt

    dp, dk = dt_of(plant), dt_of(controller)
    if (controller.nstates == 0 and dk in (0, True)) or dp == dk:
        return dp
    if plant.nstates == 0 and dp in (0, True):
        return dk
    raise ParameterError(f"{_WHERE}: the plant (dt = {plant.dt}) and the controller (dt = {controller.dt}) do not "
                         "share a sample time; sample the plant at the controller's dt first "
                         "(activemount.synthesis.implementation.sampled_loop)")


def with_sensors(plant, controller, sensors):
    """The plant with its sensors (:func:`sensed_plant`) and the controller reading the sensed signals.

    Parameters
    ----------
    plant : control.StateSpace
        Continuous physical plant with named signals.
    controller : control.StateSpace
        ``u = K y``, continuous or discrete, inputs named after the true signals it measures.
    sensors : dict
        Signal name -> SISO continuous sensor model; signals the controller does not read are ignored.

    Returns
    -------
    plant, controller : control.StateSpace
        The sensed plant (outputs ``"sensed:<signal>"`` appended) and the same controller (same ``dt``) with
        those inputs renamed; both unchanged without sensors.
    """
    sensors = {k: v for k, v in (sensors or {}).items() if k in list(controller.input_labels)}
    if not sensors:
        return plant, controller
    relabeled = control.ss(controller.A, controller.B, controller.C, controller.D, controller.dt,
                           inputs=[SENSED_PREFIX + s if s in sensors else s for s in controller.input_labels],
                           outputs=list(controller.output_labels), name=controller.name)
    return sensed_plant(plant, sensors), relabeled
