"""C sources and variables of the FMU of the nonlinear hydraulic mount.

The right-hand side and the outputs of
:meth:`activemount.mounts.NonlinearHydraulicMount._kernels` are ported to C in
``csrc/am_nonlinear.c`` (staged top compliance with vacuum softening and gas
release, mean-load bottom compliance, laminar plus turbulent track, decoupler
plate with a penalty cage).  Every physical constant of the laws is a tunable
FMI parameter; the states are scaled by the reference units of
:meth:`~activemount.mounts.NonlinearHydraulicMount.state_units`, fixed at
export.  The model starts at its static equilibrium at the initial input ``x``,
as :func:`activemount.mounts.simulate` does.

A constant compliance law is exported as the staged law with its stages
switched off (vacuum coefficient and gas content 0, ``C_1s = C_10``; bottom
stiffening ratio 1), which evaluates to the same constant.
"""

from __future__ import annotations

from .description import Variable, c_array, config_header

# Internal to the FMU writer (activemount.io.fmu.export_fmu is the public entry point).
__all__ = []

#: C files of a nonlinear-mount FMU (the generated am_config.h besides).
NONLINEAR_SOURCES = ("am_fmi2.c", "am_nonlinear.c")

#: Co-simulation integrator defaults: relative tolerance, absolute tolerance on the
#: scaled states (1e-3 rtol, the convention of activemount.mounts.simulate), maximum step (0: none).
INTEGRATOR_DEFAULTS = {"integrator_rtol": 1e-6, "integrator_atol": 1e-9, "integrator_max_step": 0.0}

_RULES = {"any": 0, "positive": 1, "nonnegative": 2, "at_least_one": 3}
_MIN = {"positive": 0.0, "nonnegative": 0.0, "at_least_one": 1.0}


def nonlinear_parameters(mount):
    """Real parameters ``(name, value, unit, rule, description)`` of a mount, in the order of the C code."""
    from ...mounts.nonlinear import P_ATM, ConstantCompliance, Decoupler

    top, bottom, dec = mount.top, mount.bottom, mount.decoupler
    if isinstance(top, ConstantCompliance):
        top_vals = {"C_10": top.C, "vacuum_coefficient": 0.0, "polynomial_unit_pa": 1e3, "gas_content": 0.0,
                    "C_1s": top.C,
                        "p_lo": 5e4, "p_hi": 2e5, "p_atm": P_ATM}
    else:
        top_vals = {k: getattr(top, k) for k in ("C_10", "vacuum_coefficient", "polynomial_unit_pa", "gas_content",
                                                 "C_1s", "p_lo", "p_hi", "p_atm")}
    if isinstance(bottom, ConstantCompliance):
        bottom_vals = {"C_20": bottom.C, "stiffening_ratio": 1.0, "x_full": 3.7e-3}
    else:
        bottom_vals = {"C_20": bottom.C_20, "stiffening_ratio": bottom.stiffening_ratio, "x_full": bottom.x_full}
    rows = [
        ("k_r", mount.k_r, "N/m", "positive", "rubber stiffness"),
        ("b_r", mount.b_r, "N.s/m", "nonnegative", "rubber viscous damping"),
        ("A_r", mount.A_r, "m2", "positive", "effective piston area"),
        ("I_i", mount.I_i, "kg/m4", "positive", "inertia-track inertance"),
        ("C_10", top_vals["C_10"], "m5/N", "positive", "upper-chamber compliance in the linear band"),
        ("vacuum_coefficient", top_vals["vacuum_coefficient"], "m5/N", "nonnegative",
         "coefficient of the vacuum polynomial C_1 = C_10 - a (p_1/U)^n below atmospheric pressure"),
        ("polynomial_unit_pa", top_vals["polynomial_unit_pa"], "Pa", "positive",
         "pressure unit U of the vacuum polynomial"),
        ("gas_content", top_vals["gas_content"], "J", "nonnegative",
         "released-gas constant c_g = P V_g (cavitation; 0 switches it off)"),
        ("C_1s", top_vals["C_1s"], "m5/N", "positive", "upper-chamber compliance at full dynamic stiffening"),
        ("p_lo", top_vals["p_lo"], "Pa", "nonnegative", "gauge pressure where stiffening starts"),
        ("p_hi", top_vals["p_hi"], "Pa", "any", "gauge pressure where stiffening is complete (> p_lo)"),
        ("p_atm", top_vals["p_atm"], "Pa", "positive", "atmospheric pressure"),
        ("C_20", bottom_vals["C_20"], "m5/N", "positive", "lower-chamber compliance without mean load"),
        ("stiffening_ratio", bottom_vals["stiffening_ratio"], None, "at_least_one",
         "ratio C_20 / C_2 at the full mean compression x_full"),
        ("x_full", bottom_vals["x_full"], "m", "positive", "mean compression at which the ratio is reached"),
        ("R_lam", mount.track.R_lam, "N.s/m5", "nonnegative", "laminar track resistance"),
        ("R_turb", mount.track.R_turb, "kg/m7", "nonnegative", "turbulent track coefficient (dp = R_turb |q| q)"),
    ]
    if dec is not None:
        gap = dec.gap if dec.gap is not None else Decoupler().gap
        rows += [
            ("m_d", dec.m_d, "kg", "positive", "decoupler plate mass"),
            ("b_d", dec.b_d, "N.s/m", "nonnegative", "decoupler plate viscous damping"),
            ("A_d", dec.area, "m2", "positive", "decoupler plate area"),
            ("gap", gap, "m", "positive", "total free travel of the plate in its cage (used when decoupler_caged)"),
            ("contact_frequency_hz", dec.contact_frequency_hz, "Hz", "positive",
             "plate natural frequency on the cage's penalty spring"),
            ("contact_damping_ratio", dec.contact_damping_ratio, None, "nonnegative",
             "damping ratio of the plate on the penalty spring"),
        ]
    rows += [
        ("mean_time_constant_s", mount.mean_time_constant_s, "s", "positive",
         "time constant of the filter defining the mean displacement x_m"),
        ("integrator_rtol", INTEGRATOR_DEFAULTS["integrator_rtol"], None, "positive",
         "co-simulation: relative tolerance of the Dormand-Prince 5(4) integrator (a master's tolerance replaces it)"),
        ("integrator_atol", INTEGRATOR_DEFAULTS["integrator_atol"], None, "positive",
         "co-simulation: absolute tolerance on the scaled states (1e-3 times a master's tolerance replaces it)"),
        ("integrator_max_step", INTEGRATOR_DEFAULTS["integrator_max_step"], "s", "nonnegative",
         "co-simulation: largest integrator step (0: the communication step)"),
    ]
    return [(n, float(v), u, r, d) for n, v, u, r, d in rows]


def _outputs(mount):
    from ...mounts.nonlinear import NONLINEAR_OUTPUTS

    return [s for s in NONLINEAR_OUTPUTS if mount.decoupler is not None or s not in ("q_d", "x_d")]


def nonlinear_variables(spec):
    """FMI variables of the nonlinear mount: inputs, outputs, states, derivatives, parameters."""
    from ..exports import signal_description, signal_unit

    mount = spec.mount
    vs = [Variable(s, "input", start=0.0, unit=signal_unit(s, True), description=signal_description(s, True))
          for s in ("x", "x_dot")]
    for s in _outputs(mount):
        vs.append(Variable(s, "output", unit=signal_unit(s, True), description=signal_description(s, True)))
    states = [f"{s}_scaled" for s in mount.state_names]
    first_state = len(vs) + 1
    units = mount.state_units()
    for s, u in zip(states, units):
        vs.append(Variable(s, "state_calculated", nominal=1.0,
                           description=f"state {s[:-7]} in units of {float(u):.6g} (SI), the package's scaling"))
    for j, s in enumerate(states):
        vs.append(Variable(f"der({s})", "derivative", unit="1/s", derivative_of=first_state + j,
                           description=f"time derivative of {s}"))
    # Every constant is tunable: the right-hand side reads it at each call and the state scaling does not
    # depend on it, so a change between communication steps is as good as a change of the physical part.
    for name, value, unit, rule, text in nonlinear_parameters(mount):
        vs.append(Variable(name, "tunable", start=value, unit=unit, description=text, min=_MIN.get(rule)))
    vs.append(Variable("vacuum_exponent", "fixed", start=int(getattr(mount.top, "vacuum_exponent", 17)),
                       type="Integer", description="odd exponent n of the vacuum polynomial"))
    if mount.decoupler is not None:
        vs.append(Variable("decoupler_caged", "fixed", start=mount.decoupler.gap is not None, type="Boolean",
                           description="the plate moves in a cage of free travel 'gap' (false: no cage)"))
    return vs


def nonlinear_sources(spec, variables, guid, step_size_s):
    """``{file name: text}`` of the generated ``am_config.h``."""
    from ...mounts.nonlinear import Decoupler

    mount = spec.mount
    params = nonlinear_parameters(mount)
    units = [float(u) for u in mount.state_units()]
    dec = mount.decoupler is not None
    names = ["P1", "V2", "Q"] + (["XD", "VD"] if dec else []) + ["XM"]
    extra = [f"#define AM_DECOUPLER {int(dec)}", f"#define AM_DAMPING_RAMP {Decoupler._DAMPING_RAMP!r}"]
    extra += [f"#define AM_UNIT_{n} {u!r}" for n, u in zip(names, units)]
    extra += [f"#define AM_IP_{name} {i}" for i, (name, *_) in enumerate(params)]
    extra += ["#define AM_II_vacuum_exponent 0"]
    if dec:
        extra += ["#define AM_IB_decoupler_caged 0"]
    extra += [f"#define AM_P_NAMES {c_array([p[0] for p in params], str)}",
              f"#define AM_P_RULES {c_array([_RULES[p[3]] for p in params], int)}"]
    n_y = len(_outputs(mount))
    return {"am_config.h": config_header(guid=guid, variables=variables, n_u=2, n_y=n_y, n_x=len(units),
                                         extra="\n".join(extra) + "\n")}
