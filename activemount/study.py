"""The main job: a complete study of a mounting system, written as a report.

:func:`run_study` runs, on one system file, the mounts table and their static
deflection, the eigensolutions (real and complex) with notes on what they
show, the requirement checks, the decoupling metrics, the transmitted-force
FRFs by both methods, the controller designs, the active-control comparison
and the engine orders, and writes to a folder ``report.md``, a self-contained
``report.html``, the plots (PNG) and ``results.json`` (schema:
``activemount/data/study_results.schema.json``), which keeps the spectra and
curves the plots show.

Active control is compared on one objective and one band for every line
(:func:`activemount.active.comparison.compare_active_control`): the objective is the
force outputs the applied designs minimise (every transmitted force for the
generic designs), the band ``band_hz`` if given, else the band the designs
share.  Lines: the least-squares bound within the actuator's limits (which is
the sinusoidal optimum within them) and each distinct controller (identical
ones merged, and said so).  Engine orders
(:func:`activemount.active.comparison.compare_engine_orders`): the representative
inline four (:func:`activemount.active.engine.inline_four`) over
:data:`DEFAULT_RPM`, per order passive, the bound, the converged filtered-x LMS
with its convergence in cycles, and each controller.

The folder is written atomically: into a temporary folder beside it, renamed
into place when complete, under a lock that a second study of the same folder
meets with a clear error.  An interrupted study leaves the previous result
intact (or nothing); ``results.json``, written last, lists every file with its
SHA-256 and the run's id.

Controllers: :data:`DEFAULT_DESIGNS_RULE` (shipped designs that fit the
system's signals, synthesised again on its plant); design files given with
``designs=`` are applied to the system studied in the same way, or refused
with an error naming the missing signal.  Each distinct design content is
synthesised once (:data:`DESIGN_CACHE_SIZE` kept per process).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import sys
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._version import __version__
from .errors import ActiveMountError, ParameterError, StudyOutputError
from .io.outputs import OutputFolder
from .io.shipped import display_path, is_installed_copy, resolve_system, shipped_dir, source_note
from .io.system import load_system
from .results import dumps, json_safe
from .system.assembly import STANDARD_GRAVITY
from .validation import check

__all__ = ["run_study", "StudyResult", "StudySettings", "Progress", "StudyOutputError", "designs_for",
           "design_problems", "default_design_specs", "DEFAULT_DESIGNS_RULE", "DEFAULT_STATIC_TORQUE_NM",
           "DEFAULT_BAND_HZ", "DEFAULT_RPM", "DESIGN_CACHE_SIZE", "SCHEMA_PATH", "SCHEMA_VERSION", "STRICT_NOTES_ENV"]

#: JSON schema of ``results.json``.
SCHEMA_PATH = Path(__file__).resolve().parent / "data" / "study_results.schema.json"
#: Version of the ``results.json`` layout (the schema's ``schema_version``).
SCHEMA_VERSION = 5
#: Band (Hz) of the active-control comparison when none is given and the designs do not share one.
DEFAULT_BAND_HZ = (5.0, 50.0)
#: Engine speeds of the engine-order section: lowest and highest (rpm) and the number of speeds.
DEFAULT_RPM = (600.0, 6000.0, 109)
#: Designs kept by content in this process (:func:`_synthesise`), at most this many.
DESIGN_CACHE_SIZE = 16
#: Static reaction torque (N m) of the static-deflection load cases when neither the study nor the
#: requirements give one: the load case of the shipped layout-optimisation files.
DEFAULT_STATIC_TORQUE_NM = 150.0
#: Which controllers a study designs when no design files are given (stated in every report).
DEFAULT_DESIGNS_RULE = (
    "Every shipped design file whose plant is a mounting system and whose signals (disturbance w, actuator "
    "commands u, performance outputs z, measurements y) are all signals of this system's plant is applied to this "
    "system: its weights and signals unchanged, the controller synthesised again on this system's plant.  When no "
    "shipped design fits, H-infinity, H2 and LQG designs are built from this system's active inputs "
    "(activemount.study.default_design_specs).  The rule looks at signal names only, never at the system file's "
    "name or folder.")


class Progress:
    """A one-line progress bar on stderr, shown only on a terminal (never in CI or when quiet).

    Parameters
    ----------
    steps : sequence of str
        The steps' labels (their number sets the bar).
    enabled : bool, optional
        Show the bar; default: when ``stream`` is a terminal and ``CI`` is not set.
    stream : file, optional
        Default ``sys.stderr``.
    """

    def __init__(self, steps, enabled=None, stream=None):
        self.steps = list(steps)
        self.stream = stream or sys.stderr
        if enabled is None:
            enabled = self.stream.isatty() and not os.environ.get("CI")
        self.enabled = bool(enabled)
        self.k = 0
        self.t0 = time.perf_counter()

    def step(self, label):
        self.k += 1
        if self.enabled:
            n = len(self.steps)
            done = int(30 * (self.k - 1) / n)
            self.stream.write(f"\r[{'#' * done}{'.' * (30 - done)}] {self.k}/{n} {label:<40s}")
            self.stream.flush()

    def close(self):
        if self.enabled:
            self.stream.write(f"\r[{'#' * 30}] done in {time.perf_counter() - self.t0:.1f} s{' ' * 40}\n")
            self.stream.flush()


@dataclass(frozen=True)
class StudySettings:
    """The settings of a study (validated)."""

    torque_nm: float = 100.0
    """Engine torque amplitude of the force spectra, N m."""
    band_hz: tuple = DEFAULT_BAND_HZ
    """The band of every active-control line and of the in-band figures, Hz."""
    f_max_hz: float = 200.0
    """Top of the passive FRF and decoupling grid, Hz."""
    static_torque_nm: float = DEFAULT_STATIC_TORQUE_NM
    """Static reaction torque of the static-deflection load cases, N m."""
    gravity: tuple = STANDARD_GRAVITY
    """Gravitational acceleration, m/s^2, reference frame."""
    band_source: str = "default"
    """Where :attr:`band_hz` came from: ``"given"`` (``band_hz=``, ``--band-hz``), ``"designs"`` (the band
    the applied designs share) or ``"default"`` (:data:`DEFAULT_BAND_HZ`)."""
    rpm: tuple = DEFAULT_RPM
    """Engine speeds of the engine-order section: ``(lowest, highest, points)``, rpm."""

    def __post_init__(self):
        where = "run_study"
        object.__setattr__(self, "torque_nm", float(check("torque_nm", self.torque_nm, shape=(), positive=True,
                                                          where=where)))
        band = check("band_hz", self.band_hz, shape=(2,), positive=True, increasing=True, where=where)
        object.__setattr__(self, "band_hz", (float(band[0]), float(band[1])))
        # the FRF grid must cover the band, or the in-band decoupling figure is taken over part of it
        object.__setattr__(self, "f_max_hz", float(check("f_max_hz", self.f_max_hz, shape=(), lower=band[1],
                                                         where=where)))
        object.__setattr__(self, "static_torque_nm", float(check("static_torque_nm", self.static_torque_nm,
                                                                 shape=(), where=where)))
        object.__setattr__(self, "gravity", tuple(float(v) for v in check("gravity", self.gravity, shape=(3,),
                                                                          where=where)))
        if self.band_source not in ("given", "designs", "default"):
            raise ParameterError(f"{where}: band_source = {self.band_source!r} must be 'given', 'designs' or "
                                 "'default'")

    def to_dict(self):
        """JSON data of the settings."""
        return json_safe(dict(torque_nm=self.torque_nm, band_hz=list(self.band_hz), band_source=self.band_source,
                              f_max_hz=self.f_max_hz, static_torque_nm=self.static_torque_nm,
                              gravity=list(self.gravity), rpm=list(self.rpm)))


@dataclass
class StudyResult:
    """What a study wrote and computed.

    Attributes
    ----------
    out_dir : Path
    files : dict
        Name -> path of every file written.
    results : dict
        The content of ``results.json``.
    design_results : list of DesignResult
        Every controller designed (identical ones included).
    """

    out_dir: Path
    files: dict
    results: dict
    design_results: list = field(default_factory=list)


# ------------------------------------------------------------------ designs
def design_problems(design, system):
    """Why a design cannot be applied to ``system`` (empty when it can).

    A design applies when its plant is a mounting system (``plant =
    "system"``) and every signal it names is a signal of ``system``'s plant:
    ``w`` and ``u`` inputs, ``y`` outputs or inputs of ``w`` (a measured
    reference), ``z`` outputs or ``u:<input>``.

    Parameters
    ----------
    design : Design
        A parsed design file (:func:`activemount.io.design.load_design`).
    system : MountingSystem

    Returns
    -------
    list of str
    """
    if design.plant_source != "system":
        return [f"its plant is plant = {design.plant_source!r}, not a mounting system"]
    inputs = list(system.input_names)
    if design.plant_options.get("wrench_inputs"):
        from .system.model import WRENCH_INPUTS

        inputs += list(WRENCH_INPUTS)
    outputs = set(system.output_names())
    problems = []
    # an input disturbance "d:<u>" (w) and a total plant input "s:<u>" (z) name an actuator input of u
    have_w = set(inputs) | {f"d:{u}" for u in design.signals["u"] if u in inputs}
    for key, names, have, what in (("u", design.signals["u"], set(inputs), "an input"),
                                   ("w", design.signals["w"], have_w, "an input"),
                                   # a measurement is a plant output, or a measured reference (one of w)
                                   ("y", design.signals["y"], outputs | (set(design.signals["w"]) & set(inputs)),
                                    "an output (or a measured input of w)")):
        problems += [f"signal {n!r} ({key}) is not {what} of the plant" for n in names if n not in have]
    for n in design.signals["z"]:
        ok = n[2:] in inputs if n.startswith(("u:", "s:")) else n in outputs
        if not ok:
            problems.append(f"signal {n!r} (z) is not {'an input' if n.startswith('u:') else 'an output'} of the "
                            "plant")
    return problems


def designs_for(system):
    """The shipped design files that apply to a system (:data:`DEFAULT_DESIGNS_RULE`).

    Parameters
    ----------
    system : MountingSystem, str or Path
        The system, or its file.

    Returns
    -------
    list of Path
    """
    from .io.design import load_design

    if not hasattr(system, "mounts"):
        system = load_system(resolve_system(system))
    if not system.active_inputs:
        return []
    out = []
    for p in sorted(shipped_dir("designs").glob("*.toml")):
        try:
            d = load_design(p)
        except ActiveMountError:  # a sweep or optimisation file, not a design
            continue
        if not design_problems(d, system):
            out.append(p)
    return out


def default_design_specs(system, band_hz):
    """H-infinity, H2 and LQG designs for a system with active mounts that no shipped design fits.

    Performance: every transmitted force weighted by a shelf of static gain
    ``1e-3 N^-1`` rising 40 dB (two zeros at 8 Hz, two poles at 80 Hz) to
    ``0.1 N^-1``, about ``1/100 N^-1`` in mid-band, and the actuator commands
    at ``1e3 m^-1`` (1 mm costs as much as 100 N there); torque 100 N m;
    measurements: the transmitted force along each active axis with 1 N of
    sensor noise.  ``band_hz`` does not enter the weights (the designs are
    evaluated over it by :func:`run_study`).

    Parameters
    ----------
    system : MountingSystem
        With at least one active mount.
    band_hz : (float, float)
        The study's band (Hz).

    Returns
    -------
    list of (str, str, dict)
        ``(name, objective, keyword arguments of generalized_plant)`` per design.
    """
    from .active.limits import force_outputs
    from .io.design import weight_from_spec

    active = system.active_inputs
    forces = force_outputs(system)
    # element names are "<mount>_<axis>" and mount names may themselves contain underscores
    meas = ["{}_F{}".format(*system.element_names[e].rsplit("_", 1)) for _, e in active]
    Wf = weight_from_spec({"gain": 1e-3, "zeros_hz": [8.0, 8.0], "poles_hz": [80.0, 80.0]})
    weights = {"T": 100.0, **{f: Wf for f in forces}, **{f"u:{u}": 1e3 for u, _ in active}}
    common = dict(w=["T"], u=[u for u, _ in active], z=forces + [f"u:{u}" for u, _ in active], y=meas,
                  weights=weights, noise={y: 1.0 for y in meas})
    return [("default H-infinity", "hinf", common), ("default H2", "h2", common), ("default LQG", "lqg", common)]


@dataclass
class _DesignPlan:
    """The controllers a study designs and how it chose them."""

    source: str
    """``"files"`` (given), ``"shipped"`` (the default rule), ``"generic"`` or ``"none"``."""
    designs: list
    """:class:`~activemount.io.design.Design` objects (files) to synthesise on the studied system."""
    notes: list
    """One sentence per design: where it came from and what was done with it."""


def _plan_designs(system, system_path, design_files):
    """The designs to run on ``system`` (given files, or the default rule), each checked to fit it."""
    from .io.design import load_design

    if design_files is not None:
        designs = [load_design(d) for d in design_files]
        for d in designs:
            problems = design_problems(d, system)
            if problems:
                raise ParameterError(f"{d.path}: this design cannot be applied to the system {system.name} "
                                     f"({system_path}): {problems[0]}; plant inputs: {', '.join(system.input_names)}")
        source = "files"
    elif not system.active_inputs:
        return _DesignPlan("none", [], [])
    else:
        designs = [load_design(p) for p in designs_for(system)]
        source = "shipped" if designs else "generic"
    notes = []
    for d in designs:
        # the same words whichever file the system came from: the design's own system file plays no part
        names = f"system file {d.system_path.name}" if d.system_path else "no system file"
        notes.append(f"{d.name} ({d.path.name}, written for {names}): its weights and signals applied to "
                     f"{system.name}, the controller synthesised on {system.name}'s plant")
    if source == "generic":
        notes = [f"no shipped design fits the signals of {system.name}: generic H-infinity, H2 and LQG designs "
                 "from its active inputs"]
    return _DesignPlan(source, designs, notes)


def _objective_and_band(system, plan, band_hz):
    """The comparison's objective (force outputs), band and where each came from (said in the report)."""
    from .active.limits import force_outputs

    forces = force_outputs(system)
    notes = []
    if plan.source in ("files", "shipped"):
        sets = [[z for z in d.signals["z"] if z in forces] for d in plan.designs]
        objective = [f for f in forces if any(f in zs for zs in sets)]
        if not objective:
            objective, how = forces, "every transmitted force (the designs minimise none)"
        elif all(set(zs) == set(objective) for zs in sets):
            how = "the force outputs the designs minimise"
        else:
            how = "the force outputs any of the designs minimises"
            notes.append("the designs minimise different forces (" + "; ".join(
                f"{d.name}: {', '.join(zs)}" for d, zs in zip(plan.designs, sets)) + "): every line is judged on "
                "all of them")
        bands = {tuple(d.band_hz) for d in plan.designs if d.band_hz}
    else:
        objective = forces
        how = ("every transmitted force (the generic designs' objective)" if plan.source == "generic" else
               "every transmitted force")
        bands = set()
    if band_hz is not None:
        band, source = band_hz, "given"
    elif len(bands) == 1:
        band, source = next(iter(bands)), "designs"
    else:
        band, source = DEFAULT_BAND_HZ, "default"
        if len(bands) > 1:
            notes.append("the designs' bands differ (" + ", ".join(f"{lo:g}-{hi:g} Hz" for lo, hi in sorted(bands))
                         + f"): the comparison uses the default band {band[0]:g}-{band[1]:g} Hz")
    return objective, how, band, source, notes


def _objective_terms(plan, objective):
    """Weights and caps of the comparison's objective from the designs' ``[objective]`` tables.

    Taken when every design gives the same table (like the band); otherwise, and for generic designs, the plain
    sum.  Returns ``(objective for compare_active_control, caps_db, words, notes)``.
    """
    plain = "the plain sum (every weight 1, no cap)"
    if plan.source not in ("files", "shipped") or not plan.designs:
        return objective, {}, plain, []
    tables = [dict(weights=d.comparison_objective["weights"], caps_db=d.comparison_objective["caps_db"])
              for d in plan.designs]
    given = [d.comparison_objective.get("given", False) for d in plan.designs]
    first = tables[0]
    if any(t != first for t in tables[1:]):
        return objective, {}, plain + ": the designs' [objective] tables differ", [
            "the designs' [objective] tables differ (" + "; ".join(
                f"{d.name}: weights {t['weights'] or 'none'}, caps {t['caps_db'] or 'none'}"
                for d, t in zip(plan.designs, tables)) + "): every line is judged on the plain sum"]
    weights = {f: first["weights"].get(f, 1.0) for f in objective}
    caps = {f: first["caps_db"][f] for f in objective if f in first["caps_db"]}
    weighted = any(v != 1.0 for v in weights.values())
    source = "every design's [objective] table" if all(given) else "no design gives an [objective] table" \
        if not any(given) else "the designs' [objective] tables"
    if not weighted and not caps:
        return objective, {}, f"{plain}: {source}", []
    words = []
    if weighted:
        words.append("weights " + ", ".join(f"{k} {v:g}" for k, v in weights.items()))
    if caps:
        words.append("the bound capped at " + ", ".join(f"{k} {v:+g} dB" for k, v in caps.items()) +
                     " relative to passive at every frequency")
    return (weights if weighted else objective), caps, "; ".join(words) + f": {source}", []


_DESIGN_CACHE = {}


def _content_key(gp, norm, method, options, band):
    """Digest of what a synthesis depends on: the generalized plant's matrices, scalings and signal names, the
    norm, route, solver options and band (never the design's name or file)."""
    h = hashlib.sha256()
    for M in (gp.P.A, gp.P.B, gp.P.C, gp.P.D, gp.state_scale, gp.u_scale, gp.y_scale):
        a = np.ascontiguousarray(np.asarray(M, dtype=float))
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    labels = (list(gp.P.input_labels), list(gp.P.output_labels), gp.nmeas, gp.ncon)
    h.update(repr((labels, norm, method, sorted((k, repr(v)) for k, v in options.items()),
                   None if band is None else tuple(float(b) for b in band))).encode())
    return h.hexdigest()


def _synthesise(plan, system, band, device):
    """Every planned controller synthesised on ``system``'s plant, each distinct design content once.

    Returns ``(results, same_content)``: one :class:`DesignResult` per planned
    design (named as its design, ``system`` attached as the device it is judged
    on) and, per design, the index of the first design with the same content
    (its own index when it is the first).  A design whose content (generalized
    plant, norm, route, options, band) was synthesised before, in this
    study or an earlier one of this process, is not synthesised again.
    """
    from . import synthesis as syn
    from .synthesis import lqg

    jobs = []
    if plan.source == "generic":
        plant = system.plant()
        fn = {"hinf": syn.hinf, "h2": syn.h2, "lqg": lqg}
        for name, norm, kw in default_design_specs(system, band):
            gp = syn.generalized_plant(plant, **kw)
            jobs.append((name, _content_key(gp, norm, "auto", {}, band),
                         lambda gp=gp, f=fn[norm], name=name: f(gp, name=name, band_hz=tuple(band))))
    else:
        for d in plan.designs:
            plant = system.plant(**d.plant_options)
            gp = d.generalized_plant(plant)
            jobs.append((d.name, _content_key(gp, d.norm, d.method, d.options, d.band_hz),
                         lambda d=d, plant=plant: d.run(plant=plant, device=device)))
    out, first = [], {}
    same = []
    for name, key, run in jobs:
        res = _DESIGN_CACHE.get(key)
        if res is None:
            res = run()
            _DESIGN_CACHE[key] = res
            while len(_DESIGN_CACHE) > DESIGN_CACHE_SIZE:
                _DESIGN_CACHE.pop(next(iter(_DESIGN_CACHE)))
        same.append(first.setdefault(key, len(out)))
        out.append(dataclasses.replace(res, name=name, device=device))
    return out, same


def _identical_controllers(designs, f_hz, rtol=1e-6):
    """Groups of designs whose controllers have the same frequency response: ``[(kept, [same, ...], diff)]``."""
    w = 2 * np.pi * np.asarray(f_hz)
    resp = [np.asarray(d.controller(1j * w)).reshape(d.controller.noutputs, d.controller.ninputs, -1)
            for d in designs]
    groups, taken = [], set()
    for i, d in enumerate(designs):
        if i in taken:
            continue
        same, diff = [], 0.0
        for j in range(i + 1, len(designs)):
            if j in taken or resp[j].shape != resp[i].shape or designs[j].generalized_plant.u != d.generalized_plant.u \
                    or list(designs[j].controller.input_labels) != list(d.controller.input_labels):
                continue
            rel = float(np.max(np.abs(resp[j] - resp[i])) / max(np.max(np.abs(resp[i])), 1e-300))
            if rel <= rtol:
                same.append(j)
                diff = max(diff, rel)
                taken.add(j)
        groups.append((i, same, diff))
    return groups


# ------------------------------------------------------------------ the study, step by step
STEPS = ["load system", "mounts and static deflection", "real modes", "complex modes", "requirements and notes",
         "decoupling", "FRFs (two methods)", "controller designs", "active control", "engine orders", "plots",
         "report"]


@dataclass
class _Plan:
    """Everything a study needs, validated before any work."""

    path: Path
    system: object
    settings: StudySettings
    requirements: object
    designs: _DesignPlan
    folder: OutputFolder
    objective: list
    objective_how: str
    notes: list
    description: str = ""
    given: object = None
    """What the user gave for the system (``None``: the default), for naming the file in the report."""


def _plan(system, out_dir, *, torque_nm, band_hz, f_max_hz, static_torque_nm, requirements, designs):
    from .io.files import read_toml
    from .io.requirements import load_requirements, requirements_from_dict

    path = resolve_system(system)
    sysobj = load_system(path)  # fails here, before any work, on a bad file
    data = read_toml(path, what="system file")
    req = load_requirements(requirements) if requirements is not None else requirements_from_dict(data, str(path))
    if req is not None:  # validated: from here on named as the report names files (no local absolute paths)
        req = dataclasses.replace(req, source=display_path(path, system) if requirements is None else
                                  display_path(requirements, requirements))
    if static_torque_nm is None:
        static_torque_nm = req.static.torque_nm if req is not None and req.static is not None else \
            DEFAULT_STATIC_TORQUE_NM
    gravity = req.static.gravity if req is not None and req.static is not None else STANDARD_GRAVITY
    if band_hz is not None:
        band_hz = check("band_hz", band_hz, shape=(2,), positive=True, increasing=True, where="run_study")
    plan = _plan_designs(sysobj, path, [Path(d) for d in designs] if designs is not None else None)
    objective, how, band, band_source, notes = _objective_and_band(sysobj, plan, band_hz)
    settings = StudySettings(torque_nm=torque_nm, band_hz=band, f_max_hz=f_max_hz,
                             static_torque_nm=static_torque_nm, gravity=gravity, band_source=band_source)
    folder = OutputFolder(out_dir)
    folder.check()
    return _Plan(path=Path(path), system=sysobj, settings=settings, requirements=req, designs=plan, folder=folder,
                 objective=objective, objective_how=how, notes=notes, description=data.get("description", ""),
                 given=system)


def _system_info(plan):
    s = plan.system
    plant_states = None
    try:
        plant_states = int(s.plant().nstates)
    except ActiveMountError:
        pass
    shipped = plan.path.resolve().parent == shipped_dir("systems").resolve()
    return dict(name=s.name, file=display_path(plan.path, plan.given), shipped=shipped,
                installed_copy=is_installed_copy(plan.path), file_note=source_note(plan.path, plan.given),
                description=plan.description,
                n_mounts=len(s.mounts), mounts=s.mount_names, dof=s.dof_names,
                active_inputs=[u for u, _ in s.active_inputs], plant_states=plant_states,
                mass_kg=float(s.powertrain.mass))


def _passive_spectra(system, f, T0):
    """Transmitted forces (N) at torque ``T0`` by direct inversion and, when realizable, by the state space."""
    from .active.limits import force_outputs

    forces = force_outputs(system)
    H_direct = np.asarray(system.frf(f, outputs=forces, inputs=["T"], method="direct").frdata)[:, 0, :] * T0
    H_ss, agree = None, None
    try:
        H_ss = np.asarray(system.frf(f, outputs=forces, inputs=["T"], method="statespace").frdata)[:, 0, :] * T0
    except ActiveMountError:  # no realization (tabulated elements, a base FRF): direct only
        pass
    if H_ss is not None:
        peak = np.max(np.abs(H_direct), axis=1, keepdims=True)
        ok = peak[:, 0] > 1e-12 * peak.max()
        agree = float(np.max(np.abs(H_ss - H_direct)[ok] / peak[ok]))
    return forces, H_direct, H_ss, agree


def _rss_per_mount(system, H):
    return {m: np.sqrt(np.sum(np.abs(H[3 * i:3 * i + 3]) ** 2, axis=0)) for i, m in enumerate(system.mount_names)}


def _frf_section(system, f, forces, H_direct, H_ss, agree):
    ipk = np.argmax(np.abs(H_direct), axis=1)
    from .results import complex_to_dict

    return json_safe(dict(
        outputs=forces, max_rel_difference_statespace_vs_direct=agree,
        peak_force_n={o: float(np.abs(H_direct[k, ipk[k]])) for k, o in enumerate(forces)},
        peak_frequency_hz={o: float(f[ipk[k]]) for k, o in enumerate(forces)},
        spectra=dict(f_hz=f, direct_n=complex_to_dict(H_direct),
                     statespace_n=None if H_ss is None else complex_to_dict(H_ss),
                     per_mount_rss_direct_n=_rss_per_mount(system, H_direct),
                     per_mount_rss_statespace_n=None if H_ss is None else _rss_per_mount(system, H_ss))))


def _decoupling_section(cplx, dec, band):
    f = dec.f_hz
    r = cplx.roll_mode
    inband = (f >= band[0]) & (f <= band[1])
    return json_safe(dict(
        tra_direction=cplx.tra_direction, roll_mode=r + 1, roll_frequency_hz=cplx.natural_frequency_hz[r],
        roll_tra_kinetic_energy_percent=cplx.tra_ked[r], tra_alignment_deg=cplx.tra_alignment_deg,
        response_tra_share_percent_min_in_band=float(np.min(dec.tra_share[inband])), response=dec.to_dict()))


def _controller_entries(designs, groups, same_content):
    """The synthesis facts of each distinct controller (the judging figures are in the active-control lines)."""
    out = []
    for i, same, diff in groups:
        d = designs[i]
        entry = d.to_dict(evaluation=False)
        entry.update(design_band_hz=None if d.band_hz is None else list(d.band_hz),
                     same_as=[designs[j].name for j in same], same_max_rel_difference=diff if same else None,
                     same_content=[designs[j].name for j in same if same_content[j] == same_content[i]])
        out.append(json_safe(entry))
    return out


#: Environment variable: when set (to anything but "" or "0"), a notes step that fails raises instead of
#: being reported as skipped (for tests and debugging).
STRICT_NOTES_ENV = "ACTIVEMOUNT_STRICT_NOTES"


def _note_step(topic, fn, *args):
    """The notes of one commentary step, or one note saying in words that the step failed and why.

    A note explains what the tables show; it is never a result, so a note that cannot be computed must not
    abort the study.  Only the package's own errors (:class:`~activemount.errors.ActiveMountError`: a solver
    that fails, real modes that do not exist) are caught, and not at all when :data:`STRICT_NOTES_ENV` is set:
    any other exception is a bug and surfaces.
    """
    from .assessment import Note

    try:
        return list(fn(*args))
    except ActiveMountError as exc:
        if os.environ.get(STRICT_NOTES_ENV, "") not in ("", "0"):
            raise
        return [Note(topic=topic, text=f"The {topic} notes were skipped: {fn.__name__} could not compute them "
                     f"({type(exc).__name__}: {exc}).  The tables and the requirement checks do not depend on them.",
                     values=dict(skipped=True, step=fn.__name__, reason=f"{type(exc).__name__}: {exc}"))]


def _compute(plan, prog):
    """Every analysis of the study: ``(results dict, objects for the plots)``."""
    from .active.comparison import compare_active_control, compare_engine_orders
    from .active.engine import inline_four
    from .assessment import (
        check_requirements,
        frequency_shift_notes,
        mount_table,
        negative_energy_notes,
        static_deflection,
    )

    s, st = plan.system, plan.settings
    band, T0 = st.band_hz, st.torque_nm
    res = dict(schema_version=SCHEMA_VERSION, activemount_version=__version__, run_id=uuid.uuid4().hex,
               settings=st.to_dict())
    prog.step("load system")
    res["system"] = _system_info(plan)

    prog.step("mounts and static deflection")
    res["mounts"] = mount_table(s, f_hz=band).to_dict()
    static = static_deflection(s, st.static_torque_nm, st.gravity)
    res["static_deflection"] = static.to_dict()

    prog.step("real modes")
    real = s.modes("real")
    prog.step("complex modes")
    cplx = s.modes("complex")
    res["modes"] = dict(real=real.to_dict(), complex=cplx.to_dict())

    prog.step("requirements and notes")
    notes = _note_step("frequency shift", frequency_shift_notes, s, real, cplx) + \
        _note_step("negative kinetic energy", negative_energy_notes, s, [real, cplx])
    res["notes"] = [n.to_dict() for n in notes]
    req = plan.requirements
    res["requirements"] = None if req is None else check_requirements(s, req.constraints, real, cplx, static,
                                                                      source=req.source).to_dict()

    prog.step("decoupling")
    f = np.geomspace(min(1.0, band[0]), st.f_max_hz, 500)  # from 1 Hz, or lower for a band that starts lower
    dec = s.decoupling(f)
    res["decoupling"] = _decoupling_section(cplx, dec, band)

    prog.step("FRFs (two methods)")
    forces, H_direct, H_ss, agree = _passive_spectra(s, f, T0)
    res["frf"] = _frf_section(s, f, forces, H_direct, H_ss, agree)

    prog.step("controller designs")
    device = None
    if s.active_inputs:
        from .active.device import SystemDevice

        device = SystemDevice(s, static_torque_nm=st.static_torque_nm)  # one device: limits and bounds shared
    designs, same_content = _synthesise(plan.designs, s, band, device) if plan.designs.source != "none" else \
        ([], [])
    groups = _identical_controllers(designs, np.geomspace(0.5, 500.0, 300)) if designs else []
    kept = [designs[i] for i, _, _ in groups]
    labels = [designs[i].name for i, _, _ in groups]
    merged = [[designs[j].name for j in same] for _, same, _ in groups]
    res["designs"] = dict(rule=DEFAULT_DESIGNS_RULE, source=plan.designs.source, notes=plan.designs.notes)
    res["controllers"] = _controller_entries(designs, groups, same_content)

    prog.step("active control")
    active = None
    if s.active_inputs:
        terms, caps, terms_how, terms_notes = _objective_terms(plan.designs, plan.objective)
        active = compare_active_control(s, kept, objective=terms, band_hz=band, torque_nm=T0,
                                        static_torque_nm=st.static_torque_nm, labels=labels, same_as=merged,
                                        device=device, caps_db=caps)
        res["active_control"] = dict(active.to_dict(), objective_how=plan.objective_how,
                                     band_source=st.band_source,
                                     notes=plan.notes + active.notes + terms_notes + _architecture_notes(active, kept),
                                     objective_terms=terms_how)
    else:
        res["active_control"] = None

    res["robustness"] = _robustness_section(plan, kept, labels) if active is not None else None
    res["load_check"] = _load_check_section(plan, kept, labels) if active is not None else None

    prog.step("engine orders")
    lo, hi, n = st.rpm
    orders = compare_engine_orders(s, inline_four(), np.linspace(lo, hi, int(n)), kept, objective=plan.objective,
                                   labels=labels, static_torque_nm=st.static_torque_nm)
    res["engine_orders"] = orders.to_dict()
    objects = dict(real=real, cplx=cplx, dec=dec, f=f, H_direct=H_direct, H_ss=H_ss, designs=designs,
                   active=active, orders=orders)
    return res, objects


#: Monte Carlo samples per design of the study's robustness table: the study runs in CI, so few (about
#: 0.07 s each); the intervals in the table say how little that pins down (``activemount design`` with the
#: design file's [uncertainty] table, or ``robust_performance(samples=...)``, for more).
STUDY_ROBUSTNESS_SAMPLES = 8
#: Seed of the study's robustness samples.
STUDY_ROBUSTNESS_SEED = 0


def _robustness_section(plan, kept, labels):
    """Per distinct controller: worst and percentile reduction and amplification over its uncertainty set, the
    fraction unstable and the disk-margin check (``docs/theory.md#robust-performance``)."""
    from .active.robustness import DEFAULT_UNCERTAINTY, robust_performance

    sets = {d.name: d.uncertainty["set"] for d in plan.designs.designs if d.uncertainty is not None}
    rows = []
    for d, label in zip(kept, labels):
        uset = sets.get(label, DEFAULT_UNCERTAINTY)
        rp = robust_performance(d, uset, samples=STUDY_ROBUSTNESS_SAMPLES, seed=STUDY_ROBUSTNESS_SEED,
                                system=plan.system)
        rows.append(dict(rp.table(), uncertainty=uset.to_dict(), set_source="design file" if label in sets else
                         "default", worst_sample=rp.worst_parameters(), notes=rp.notes))
    return json_safe(dict(samples=STUDY_ROBUSTNESS_SAMPLES, seed=STUDY_ROBUSTNESS_SEED, designs=rows))


#: A single-sensor feedback line this far below the bound at the stroke limit (dB) gets the architecture note.
ARCHITECTURE_GAP_DB = 3.0


def _architecture_notes(active, kept):
    """Where a feedback loop on one sensor, held to its margin, stays far below the bound: the number, and the
    architecture that reaches more (feedforward from a measured reference, or engine-order feedforward)."""
    lines = {ln.name: ln for ln in active.lines}
    bound = next((ln for ln in active.lines if ln.kind == "bound"), None)
    if bound is None:
        return []
    refs = {d.name: [s for s in d.controller.input_labels if s in d.generalized_plant.w_physical] for d in kept}
    with_ref = [lines[n] for n, r in refs.items() if r and n in lines]
    best = max(with_ref, key=lambda ln: ln.reduction_db, default=None)
    notes = []
    for d in kept:
        ln = lines.get(d.name)
        if ln is None or refs[d.name] or bound.reduction_db - ln.reduction_db < ARCHITECTURE_GAP_DB:
            continue
        held = [v.text() for v in d.margin_verdicts if v.met]
        how = f", held to its margin ({held[0]})" if held else ""
        alt = (f"; feedforward from the measured torque with feedback ({best.name}) reaches {best.reduction_db:.2f} dB"
               if best is not None else "")
        notes.append(f"{d.name}: feedback from {', '.join(d.controller.input_labels)} alone{how} reaches "
                     f"{ln.reduction_db:.2f} dB of the {bound.reduction_db:.2f} dB bound: a single-sensor loop's "
                     f"margin caps what it can reduce{alt}, and engine-order feedforward (activemount control) "
                     "reaches the bound at the engine orders")
    return notes


def _load_check_section(plan, kept, labels):
    """Per distinct controller: the time-domain check in the car with the study's static torque (static weight,
    200 N m torque step, 0.5 g road bump, engine order 2 together; ``docs/theory.md#load-check``)."""
    from .active.transients import LoadScenario, load_check

    scenario = LoadScenario(static_torque_nm=plan.settings.static_torque_nm)
    rows = []
    for d, label in zip(kept, labels):
        r = load_check(d, scenario=scenario)
        acts = list(r.peak_stroke_m)
        rows.append(dict(name=label, within_limits=bool(r.within_limits), peak_stroke_m=dict(r.peak_stroke_m),
                         peak_commanded_stroke_m=dict(r.peak_commanded_stroke_m),
                         stroke_limit_m={a: r.stroke_limit_m(a) for a in acts},
                         saturated_time_s=dict(r.saturated_time_s), violations=list(r.violations),
                         verdict=r.verdict))
    return json_safe(dict(scenario=scenario.describe(), designs=rows))


def _figures(plan, o):
    from .plotting.study import plot_active_comparison, plot_engine_order_comparison, plot_passive_forces, plot_paths

    s, T0 = plan.system, plan.settings.torque_nm
    figs = {"ked": o["cplx"].plot("heatmap"), "decoupling": o["dec"].plot(),
            "forces_passive": plot_passive_forces(s, o["f"], o["H_direct"], o["H_ss"], T0),
            "engine_orders": plot_engine_order_comparison(o["orders"])}
    if o["active"] is not None:
        figs["active_control"] = plot_active_comparison(o["active"])
        figs["paths"] = plot_paths(o["active"].to_dict(), o["orders"].to_dict())
    return figs


def _sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def run_study(system=None, out_dir="activemount-study", *, torque_nm=100.0, band_hz=None, designs=None,
              requirements=None, static_torque_nm=None, quiet=False, progress=None, f_max_hz=200.0):
    """Run the whole study of one mounting system and write its report.

    Parameters
    ----------
    system : str or Path, optional
        System file, or the name of a shipped system; default the shipped
        1-active/3-passive powertrain.
    out_dir : str or Path
        Folder for the report, plots and ``results.json``: a new folder, or one
        that holds a previous study (replaced when the new one is complete).
    torque_nm : float
        Engine torque amplitude (N m) of the force spectra.
    band_hz : (float, float), optional
        The band (Hz) of every active-control line and of the in-band
        figures; default the band the applied designs share, else
        :data:`DEFAULT_BAND_HZ`.  The report says which.
    designs : list of path, optional
        Design files: each is applied to ``system`` (its weights and signals,
        the controller synthesised on ``system``'s plant).  Default:
        :data:`DEFAULT_DESIGNS_RULE`.
    requirements : path, optional
        Requirements file (:mod:`activemount.io.requirements`); default the
        ``[[requirements]]`` of the system file, if any.
    static_torque_nm : float, optional
        Static reaction torque (N m) of the static-deflection load cases;
        default the requirements' ``[static]`` torque, else
        :data:`DEFAULT_STATIC_TORQUE_NM`.
    quiet : bool
        No progress bar.
    progress : Progress, optional
    f_max_hz : float
        Top of the passive FRF and decoupling grid (Hz, 500 points log-spaced
        from 1 Hz, or from the band's start if lower); at least ``band_hz[1]``.

    Returns
    -------
    StudyResult

    Raises
    ------
    SystemFileError
        A bad system, requirements or design file, before any computation.
    ParameterError
        Bad settings, a design that does not fit the system, an ``out_dir``
        that is not a study folder: before any computation.
    StudyOutputError
        The folder cannot be written (the path and the reason), or another
        study is writing it.
    """
    plan = _plan(system, out_dir, torque_nm=torque_nm, band_hz=band_hz, f_max_hz=f_max_hz,
                 static_torque_nm=static_torque_nm, requirements=requirements, designs=designs)
    prog = progress or Progress(STEPS, enabled=False if quiet else None)
    try:
        with plan.folder as folder:
            res, objects = _compute(plan, prog)
            prog.step("plots")
            from .plotting import save_figure

            files = {}
            for name, fig in _figures(plan, objects).items():
                files[f"{name}.png"] = folder.write(f"{name}.png", lambda p, fig=fig: save_figure(fig, p))
            prog.step("report")
            from .report import write_reports

            files["report.md"] = folder.out / "report.md"
            files["report.html"] = folder.out / "report.html"
            files["results.json"] = folder.out / "results.json"
            res["files"] = sorted(files)
            folder.write("report.md", lambda p: write_reports(res, folder.tmp))
            # results.json last: it lists every other file with its hash, so a complete one vouches for the folder
            res["file_sha256"] = {n: _sha256(folder.path(n)) for n in sorted(files) if n != "results.json"}
            text = dumps(res, indent=1)
            folder.write("results.json", lambda p: p.write_text(text))
            folder.commit()
    finally:
        prog.close()
    return StudyResult(out_dir=folder.out, files=files, results=json.loads(text), design_results=objects["designs"])
