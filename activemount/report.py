"""Study reports: Markdown and a self-contained HTML page from a study's results.

Both are built from one list of sections (headings, paragraphs, tables,
figures) made from the study's ``results.json`` data alone, so the report
shows what the file holds; the HTML embeds its figures as base64 PNG so it
travels as one file.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

__all__ = ["write_reports", "build_sections"]


def _f(x, fmt=".3g"):
    return "-" if x is None else format(x, fmt)


def _mm(x_m):
    return "-" if x_m is None else f"{x_m * 1e3:.3g}"


def _mark(ok):
    return "-" if ok is None else ("pass" if ok else "FAIL")


def _mode_table(d):
    names = d["dof_names"]
    assigned = any("assignment_margin" in m for m in d["modes"])
    head = ["mode", "f (Hz)", "zeta", "dominant DOF", "decoupling (%)", "KE about TRA (%)"] + list(names)
    if assigned:
        head += ["MAC to real mode", "margin"]
    rows = []
    for i, m in enumerate(d["modes"]):
        rows.append([str(i + 1), f"{m['natural_frequency_hz']:.3f}", f"{m['damping_ratio']:.4f}", m["dominant_dof"],
                     f"{m['decoupling_percent']:.1f}", f"{m['tra_kinetic_energy_percent']:.1f}"]
                    + [f"{m['kinetic_energy_percent'][n]:.1f}" for n in names])
        if assigned:
            rows[-1] += [_f(m.get("assignment_mac"), ".3f"), _f(m.get("assignment_margin"), ".3f")]
    return head, rows


def _assignment_note(d):
    """What the MAC columns mean, and any near-tie, from the complex modes' data."""
    margins = [(i + 1, m["assignment_margin"]) for i, m in enumerate(d["modes"])
               if m.get("assignment_margin") is not None]
    if not margins:
        return None
    threshold = d.get("assignment_margin_threshold", 0.1)
    small = [f"mode {k} ({v:.3f})" for k, v in margins if v < threshold]
    worst = min(margins, key=lambda kv: kv[1])
    text = ("Mode assignment: each complex mode is the plant eigenvector that best matches a real mode (mass-weighted "
            "MAC, one-to-one); the margin is its MAC less the best other candidate's. ")
    if small:
        return text + (f"NEAR-TIE below {threshold:g}: {', '.join(small)}; the pairing of these modes with their real "
                       "modes (and their dominant DOF) is uncertain.")
    return text + (f"Smallest margin {worst[1]:.3f} (mode {worst[0]}), above the {threshold:g} below which a "
                   "pairing is reported as a near-tie.")


def _vec(v, fmt=".3g"):
    return "[" + ", ".join(format(x, fmt) for x in v) + "]"


def _mounts(S, res):
    t = res["mounts"]
    f1, f2 = t["f_hz"][0], t["f_hz"][-1]
    head = ["mount", "position (m)", "orientation (deg)", "axis", "model", "k static (kN/m)", "c static (N s/m)",
            f"|K| at {f1:g} Hz (kN/m)", f"|K| at {f2:g} Hz (kN/m)", f"loss angle at {f2:g} Hz (deg)"]
    rows, tracks = [], []
    for r in t["rows"]:
        first = r["axis"] == "p"
        model = r["model"] + (f" ({r['preset']})" if r["preset"] else "") + (", active" if r["active"] else "")
        rows.append([r["mount"] if first else "", _vec(r["position_m"]) if first else "",
                     _vec(r["orientation_deg"], ".4g") if first else "", r["axis"], model,
                     f"{r['k_static_n_per_m'] / 1e3:.4g}", f"{r['c_static_n_s_per_m']:.4g}",
                     f"{r['dynamic'][0]['stiffness_n_per_m'] / 1e3:.4g}",
                     f"{r['dynamic'][-1]['stiffness_n_per_m'] / 1e3:.4g}", f"{r['dynamic'][-1]['loss_angle_deg']:.1f}"])
        if r.get("track_resonance_hz") is not None:
            tracks.append(f"{r['mount']}_{r['axis']} {r['track_resonance_hz']:.1f} Hz")
    S.append(("h2", "Mounts"))
    S.append(("p", "Elastic centres in the reference frame (origin at the CG, x along the crankshaft, z up), local "
                   "axes p, q, r from the Euler \"xyz\" angles; static rates k(0) and dIm K/d omega at 0 Hz, dynamic "
                   f"stiffness |K| and loss angle at the band edges. Active inputs: "
                   f"{', '.join(res['system']['active_inputs']) or 'none'}."
              + (f" Inertia-track resonance of the mount alone, its ends held: {'; '.join(tracks)} (in the "
                 "powertrain the fluid mode couples with the rigid-body modes: see the mount-internal modes under "
                 "Eigensolutions)." if tracks else "")))
    S.append(("table", (head, rows)))


def _static(S, res):
    st = res["static_deflection"]
    w, plus, minus = st["cases"]
    g = sum(v * v for v in st["gravity"]) ** 0.5
    S.append(("h2", "Static deflection"))
    S.append(("p", f"Static element rates; the powertrain's weight ({res['system']['mass_kg'] * g:.0f} N, gravity "
                   f"{_vec(st['gravity'], '.4g')} m/s^2) alone and with a static reaction torque of "
                   f"{st['torque_nm']:g} N m about the crank axis of either sign (drive and coast: "
                   "--static-torque-nm or [static] in the requirements)."))
    S.append(("p", "Deflection: the motion of the powertrain-side end along each local axis (the weight moves it "
                   "down, so an upward r axis shows a negative deflection). Load: static rate times deflection, same "
                   "sign (negative along an upward r axis: carried in compression). The loads add up to "
                   f"{_vec([round(v, 1) + 0.0 for v in w['mount_forces_sum_n']], '.1f')} N in the reference "
                   "frame, balancing the weight. Largest "
                   f"deflection under weight + torque: {st['largest_deflection_mm']:.3g} mm."))
    head = ["mount", "weight: deflection p, q, r (mm)", "|d| (mm)", "weight: load p, q, r (N)",
            f"weight + {st['torque_nm']:g} N m: |d| (mm)", f"weight - {st['torque_nm']:g} N m: |d| (mm)"]
    rows = []
    for a, b, c in zip(w["per_mount"], plus["per_mount"], minus["per_mount"]):
        rows.append([a["mount"], _vec([1e3 * v for v in a["deflection_m"]], ".3f"),
                     f"{1e3 * a['deflection_norm_m']:.3f}", _vec(a["force_n"], ".4g"),
                     f"{1e3 * b['deflection_norm_m']:.3f}", f"{1e3 * c['deflection_norm_m']:.3f}"])
    S.append(("table", (head, rows)))
    cg = w["cg_displacement"]
    S.append(("p", f"CG under weight: {1e3 * cg['x']:.3f}, {1e3 * cg['y']:.3f}, {1e3 * cg['z']:.3f} mm; rotation "
                   f"{_rad_deg(cg['rx'])}, {_rad_deg(cg['ry'])}, {_rad_deg(cg['rz'])} deg."))


def _rad_deg(x):
    return f"{x * 180 / 3.141592653589793:.3f}"


def _requirements(S, res):
    S.append(("h2", "Requirements"))
    req = res.get("requirements")
    if req is None:
        S.append(("p", "No requirements were given: add [[requirements]] to the system file or give "
                       "--requirements FILE (frequency bands per named mode, decoupling, TRA alignment, static "
                       "deflection; format in activemount.io.requirements)."))
        return
    n = len(req["checks"])
    ok = sum(1 for c in req["checks"] if c["pass_static"] is not False and c["pass_complex"] is not False)
    S.append(("p", f"From `{req['source']}`: {ok} of {n} requirements hold for both the real modes with static rates "
                   "and the complex modes (frequency-dependent elements, damping). Named modes: x..rz is the mode "
                   "with the largest kinetic energy in that DOF, roll the one with the largest share about the TRA; "
                   f"static deflection under weight + {req['static_torque_nm']:g} N m."))
    head = ["requirement", "static rates", "", "complex modes", ""]
    rows = [[c["requirement"], _f(c["value_static"], ".4g"), _mark(c["pass_static"]), _f(c["value_complex"], ".4g"),
             _mark(c["pass_complex"])] for c in req["checks"]]
    S.append(("table", (head, rows)))


def _notes(S, res, topic):
    for n in res["notes"]:
        if n["topic"] == topic:
            S.append(("p", "Note: " + n["text"]))


def _modes(S, res, files):
    S.append(("h2", "Eigensolutions"))
    S.append(("p", "Complex modes: eigenvalues of the interconnected plant's first-order form (non-proportional "
                   "damping and the mounts' internal states included); kinetic-energy distribution (KED) as the "
                   "time-averaged kinetic energy of each mode, percent per DOF."))
    cx = res["modes"]["complex"]
    S.append(("table", _mode_table(cx)))
    note = _assignment_note(cx)
    if note:
        S.append(("p", note))
    if cx["internal_modes"]:
        S.append(("p", "Mount internal (fluid/actuator) modes: " + ", ".join(
            f"{m['natural_frequency_hz']:.2f} Hz (zeta {m['damping_ratio']:.3f})" for m in cx["internal_modes"]) + "."))
    S.append(("p", "Real (undamped) modes with static element rates:"))
    S.append(("table", _mode_table(res["modes"]["real"])))
    _notes(S, res, "frequency shift")
    _notes(S, res, "negative kinetic energy")
    if "ked.png" in files:
        S.append(("img", ("ked.png", "Kinetic-energy distribution of the complex modes")))


def _decoupling(S, res, files):
    dec = res["decoupling"]
    S.append(("h2", "Torque roll axis and decoupling"))
    a = dec["tra_direction"]
    S.append(("p", f"TRA direction [{a[0]:.4f}, {a[1]:.4f}, {a[2]:.4f}] (reference frame). Roll mode: mode "
                   f"{dec['roll_mode']} at {dec['roll_frequency_hz']:.3f} Hz with "
                   f"{dec['roll_tra_kinetic_energy_percent']:.1f}% of its kinetic energy in rotation about the TRA; "
                   f"its rotation axis lies {dec['tra_alignment_deg']:.1f} deg from the TRA. Under torque, the share "
                   f"of the response's kinetic energy about the TRA is at least "
                   f"{dec['response_tra_share_percent_min_in_band']:.1f}% in the band."))
    if "decoupling.png" in files:
        S.append(("img", ("decoupling.png", "Share of the torque response's kinetic energy about the TRA")))


def _passive(S, res, files):
    frf, st = res["frf"], res["settings"]
    S.append(("h2", "Transmitted forces (passive)"))
    agree = frf["max_rel_difference_statespace_vs_direct"]
    S.append(("p", "FRFs by direct inversion (element rates at every frequency) and by the state space of the "
                   "interconnected plant; largest difference relative to each force's peak: "
                   f"{_f(agree, '.2e')}."))
    rows = [[o, f"{frf['peak_force_n'][o]:.3g}", f"{frf['peak_frequency_hz'][o]:.2f}"] for o in frf["outputs"]]
    S.append(("table", (["force", f"peak (N at T = {st['torque_nm']:g} N m)", "at (Hz)"], rows)))
    if "forces_passive.png" in files:
        S.append(("img", ("forces_passive.png", "Transmitted force per mount, passive (dB re 1 N)")))


_BAND_SOURCE = {"given": "given with --band-hz", "designs": "the band the designs share",
                "default": "the default band: the designs give none they share"}


def _limit_words(lims):
    words = []
    for lim in lims or []:
        stroke = lim["stroke_limit_m"]
        parts = [f"stroke {1e3 * stroke:.3g} mm" if stroke is not None else "no stroke limit"]
        if lim["force_limit_n"] is not None:
            parts.append(f"peak force {lim['force_limit_n']:.4g} N")
        if lim["min_pressure_limit_pa"] is not None:
            parts.append(f"{lim['pressure_name']} above {lim['min_pressure_limit_pa'] / 1e3:.3g} kPa absolute "
                         "(cavitation)")
        words.append(f"{lim['input']}: " + ", ".join(parts))
    return "; ".join(words)


def _strokes(ln):
    return ", ".join(f"{_mm(v)} / {_mm(ln['stroke_limit_m'].get(u))}" for u, v in ln["peak_stroke_m"].items()) or "-"


def _margins(ln):
    return ", ".join(f"{v / 1e3:.3g}" for v in ln["cavitation_margin_pa"].values() if v is not None) or "-"


def _merged_words(res):
    out = []
    for c in res["controllers"]:
        if not c["same_as"]:
            continue
        content = c.get("same_content") or []
        others = [n for n in c["same_as"] if n not in content]
        if content:
            out.append(f"{', '.join(content)} {'has' if len(content) == 1 else 'have'} the same design content as "
                       f"{c['name']} (generalized plant, norm, route and options): designed once, one line and "
                       "one row for them")
        if others:
            out.append(f"{', '.join(others)} {'is' if len(others) == 1 else 'are'} the same controller as "
                       f"{c['name']} (their frequency responses agree to {c['same_max_rel_difference']:.1e} relative "
                       "over 0.5-500 Hz): one line and one row for them")
    return out


def _active(S, res, files):
    S.append(("h2", "Active control"))
    a = res.get("active_control")
    if a is None:
        S.append(("p", "The system has no active mount."))
        return
    lo, hi = a["band_hz"]
    wl, wh = a["amplification_band_hz"]
    S.append(("p", f"Every line is judged on one objective and one band (docs/theory.md#judging): the objective is "
                   f"the sum of |F|^2 over {', '.join(a['objective'])} ({a['objective_how']}), the band "
                   f"{lo:g}-{hi:g} Hz ({_BAND_SOURCE[a['band_source']]}), the torque {a['torque_nm']:g} N m. "
                   "In-band reduction: passive over active energy of the objective on a uniform grid of the band "
                   f"(positive = less force). Worst amplification: the largest ratio over {wl:g}-{wh:g} Hz (+ = more "
                   "force than passive). Peak stroke |x_A| and the smallest cavitation margin (the lowest absolute "
                   "chamber pressure less the vapour pressure; negative = cavitates): for a controller over "
                   f"{wl:g}-{wh:g} Hz, for the bound over the band, where it is defined. Actuator limits: "
                   f"{_limit_words(a['limits'])}."))
    bound = next(ln for ln in a["lines"] if ln["kind"] == "bound")
    binding = bound["details"].get("binding_limits") or []
    share = bound["details"].get("binding_share") or {}
    free = a["unconstrained"]
    S.append(("p", "The least-squares bound within the actuator's limits is the sinusoidal optimum within them: the "
                   "same computation (at each frequency the command amplitude and phase that minimise the objective, "
                   "projected onto the stroke, force and cavitation limits), so it is one line. "
                   + (f"The {' and '.join(binding)} limit binds at "
                      + ", ".join(f"{100 * share[k]:.0f}%" for k in binding) + " of the band's frequencies. "
                      if binding else "No limit binds. ")
                   + f"Without the limits (for reference only, not drawn) the optimum would give "
                   f"{free['reduction_db']:.2f} dB with {_mm(max(free['peak_stroke_m'].values()))} mm of stroke"
                   + (": " + "; ".join(free["violations"]) + "." if free["violations"] else
                      ", within the limits anyway.")))
    des = res["designs"]
    how = {"files": "the design files given", "shipped": "the default rule", "generic": "the default rule",
           "none": "none"}[des["source"]]
    S.append(("p", f"Controllers ({how}). Default rule: {des['rule']}"))
    if des["notes"]:
        S.append(("list", [f"{note}." for note in des["notes"]]))
    verdicts = [_margin_words(c) for c in res.get("controllers", [])]
    if verdicts:
        S.append(("list", verdicts))
    merged = _merged_words(res)
    if merged:
        S.append(("p", " ".join(f"{m}." for m in merged)))
    rows = []
    for ln in a["lines"]:
        if ln["kind"] == "passive":
            continue
        amp = "-" if ln["worst_amplification_db"] is None else \
            f"{ln['worst_amplification_db']:+.2f} at {ln['worst_amplification_hz']:.4g} Hz"
        d = ln["details"]
        own = "-" if d.get("bound_own_stroke_db") is None else \
            f"{d['bound_own_stroke_db']:.2f} (gap {d['gap_own_stroke_db']:.2f})"
        name = ln["name"] + ("" if ln["kind"] != "bound" else " (= sinusoidal optimum)") + \
            "".join(f" = {n}" for n in ln["same_as"])
        rows.append([name, f"{ln['reduction_db']:.2f}", amp, _strokes(ln), _margins(ln), own,
                     "; ".join(ln["violations"]) or "none"])
    S.append(("table", (["line", f"in-band reduction {lo:g}-{hi:g} Hz (dB)", f"worst amplification {wl:g}-{wh:g} Hz "
                         "(dB)", "peak stroke / limit (mm)", "cavitation margin (kPa)",
                         "bound at its own peak stroke (dB)", "violations"], rows)))
    S.append(("p", "A per-frequency optimum (the bound) never puts more force than passive where u = 0 is "
                   "feasible: it has no amplification. The bound at a controller's own peak stroke (over "
                   f"{wl:g}-{wh:g} Hz) is the best any input of that stroke could do in the band; the gap is the "
                   "bound minus the controller's reduction."))
    for n in a["notes"]:
        S.append(("p", "Note: " + n + "."))
    ctrl = res["controllers"]
    if ctrl:
        head = ["design", "norm", "method", "achieved norm", "solver claim", "order", "stable", "margin",
                "design band (Hz)", "solve (s)"]
        rows = []
        for c in ctrl:
            m = c["margins"]
            margin = next((f"{k} {v:.3g}" for k, v in m.items() if isinstance(v, (int, float))), "-")
            band = "-" if c["design_band_hz"] is None else f"{c['design_band_hz'][0]:g}-{c['design_band_hz'][1]:g}"
            rows.append([c["name"] + "".join(f" = {n}" for n in c["same_as"]), c["norm"], c["method"],
                         _f(c["achieved_norm"], ".5g"), _f(c["claimed_norm"], ".5g"), str(c["controller_order"]),
                         "yes" if c["stable"] else "NO", margin, band, f"{c['solve_time_s']:.2f}"])
        S.append(("p", "The controllers' synthesis: the achieved norm is computed from the closed loop formed again "
                       "from the plant and the controller; the solver's own claim is shown for comparison only."))
        S.append(("table", (head, rows)))
    if "active_control.png" in files:
        S.append(("img", ("active_control.png", f"Active control on one objective, {lo:g}-{hi:g} Hz shaded: force "
                                                "(root-sum-square of the objective's forces), against passive, and "
                                                "actuator stroke against its limit")))


def _paths(S, res, files):
    """Per path: every line's change of each force of the objective, and the sentences where a path gets worse."""
    a = res.get("active_control")
    if a is None:
        return
    lo, hi = a["band_hz"]
    wl, wh = a["amplification_band_hz"]
    S.append(("h2", "Per path"))
    S.append(("p", f"One number hides the paths: the summed objective can fall while force moves from one mount "
                   f"onto another. The objective of every line: {a.get('objective_terms', 'the plain sum')}. Per "
                   f"force of the objective and line: the change of its band energy over {lo:g}-{hi:g} Hz against "
                   "passive (dB, + = less force, the convention of the in-band reduction), its worst amplification "
                   f"in the band and over {wl:g}-{wh:g} Hz (dB, + = more force than passive) with the frequency. "
                   "The bound is computed over the band only. A path gets worse where its band energy rises or its "
                   "force at one in-band frequency rises more than "
                   f"{a.get('path_worse_db', 1.0):g} dB above passive."))
    paths = list(a["objective"])
    rows = []
    for ln in a["lines"]:
        if ln["kind"] == "passive":
            continue
        row = [ln["name"], f"{ln['reduction_db']:+.2f}"]
        for pth in paths:
            v = ln["per_output"][pth]
            wide = "" if v["worst_db"] is None else f"; {v['worst_db']:+.1f} at {v['worst_hz']:.3g}"
            row.append(f"{v['change_db']:+.2f} ({v['worst_in_band_db']:+.1f} at {v['worst_in_band_hz']:.3g}{wide})")
        rows.append(row)
    S.append(("table", (["line", "sum (dB)"] + [f"{pth}: change dB (worst in band dB at Hz; over the wide band)"
                                                for pth in paths], rows)))
    notes = a.get("path_notes") or []
    S.append(("p", "Where a path gets worse while the sum improves:" if notes else
                   "No path gets worse while the sum improves."))
    if notes:
        S.append(("list", [f"{n}." for n in notes]))
    e = res.get("engine_orders") or {}
    enotes = e.get("path_notes") or []
    if any(o.get("per_output") for o in e.get("orders", [])):
        rows = []
        for o in e["orders"]:
            for name, per in o["per_output"].items():
                rows.append([f"{o['order']:g}", name] + [
                    "-" if per[pth]["change_db"] is None else
                    f"{per[pth]['change_db']:+.2f} ({per[pth]['worst_in_band_db']:+.1f} at "
                    f"{per[pth]['worst_rpm']:.0f} rpm)" for pth in e["objective"]])
        S.append(("p", "Engine orders, per path: the change of each force's energy over the speeds against passive "
                       "(dB, + = less force) and in brackets its worst rise above passive with the speed."))
        S.append(("table", (["order", "line"] + list(e["objective"]), rows)))
        S.append(("p", "Engine orders: " + ("where a path gets worse while the sum improves:" if enotes else
                                            "no path gets worse while the sum improves.")))
        if enotes:
            S.append(("list", [f"{n}." for n in enotes]))
    if "paths.png" in files:
        S.append(("img", ("paths.png", f"Per path against passive: band change {lo:g}-{hi:g} Hz (+ = less force), "
                                       "worst in-band amplification with its frequency, and the engine orders' change "
                                       "over the speeds")))


def _orders(S, res, files):
    e = res["engine_orders"]
    S.append(("h2", "Engine orders"))
    rpm = e["rpm"]
    orders = ", ".join(f"{o['order']:g}" for o in e["orders"])
    S.append(("p", f"Excitation: {e['engine']['name']} ({e['engine']['description']}; docs/theory.md#engine-orders), "
                   f"orders {orders}, "
                   f"{rpm[0]:.0f}-{rpm[-1]:.0f} rpm at steady "
                   f"speeds; force: the root-sum-square of {', '.join(e['objective'])} at the order frequency. Lines: "
                   + ", ".join(e["orders"][0]["lines"]) + ". A controller is closed at each order frequency; "
                   "designed for its band, it may amplify outside it."))
    for n in e["notes"]:
        S.append(("p", "Note: " + n))
    idx = [min(range(len(rpm)), key=lambda i, v=v: abs(rpm[i] - v)) for v in e["table_rpm"]]
    for o in e["orders"]:
        names = list(o["lines"])
        head = ["rpm", "f (Hz)", "torque (N m)"] + [f"{n} (N)" if n == "passive" else f"{n} (N, dB)" for n in names]
        conv = o["convergence_cycles"] if o["convergence_cycles"] else None
        if conv:
            head.append("FxLMS convergence (cycles, s)")
        rows = []
        for i in idx:
            p = o["lines"]["passive"]["cost_n2"][i]
            row = [f"{rpm[i]:.0f}", f"{o['f_hz'][i]:.4g}", f"{o['torque_nm'][i]:.4g}"]
            for n in names:
                c = o["lines"][n]["cost_n2"][i]
                row.append(f"{c ** 0.5:.3g}" if n == "passive" else
                           f"{c ** 0.5:.3g} ({_f(None if not c else 10 * _log10(p / c), '+.1f')})")
            if conv:
                cyc = conv[i]
                row.append("never" if cyc is None else f"{cyc:.0f} ({o['convergence_s'][i]:.3g} s)")
            rows.append(row)
        S.append(("p", f"Order {o['order']:g}: force per line at a few speeds (in brackets the reduction against "
                       "passive, dB; + = less force)."))
        S.append(("table", (head, rows)))
        bad = [f"{n}: {'; '.join(v['violations'])}" for n, v in o["lines"].items() if v["violations"]]
        S.append(("p", f"Order {o['order']:g}, actuator limits over {rpm[0]:.0f}-{rpm[-1]:.0f} rpm: "
                       + ("; ".join(bad) if bad else "every line within the limits") + "."))
    if "engine_orders.png" in files:
        S.append(("img", ("engine_orders.png", "Force and actuator stroke against engine speed per order; FxLMS "
                                               "convergence in order cycles and seconds")))


def _log10(x):
    import math

    return math.log10(x)


def build_sections(res, files):
    """The report's content as ``(kind, payload)`` items, from the ``results.json`` data ``res``.

    Parameters
    ----------
    res : dict
        The study's results (the content of ``results.json``).
    files : sequence of str
        Names of the files of the study folder (figures are shown when listed).

    Returns
    -------
    list of (str, object)
        ``("h1" | "h2" | "p", text)``, ``("list", items)``, ``("table", (head, rows))`` or
        ``("img", (file, caption))``.
    """
    S = []
    sysd = res["system"]
    st = res["settings"]
    S.append(("h1", f"Mounting-system study: {sysd['name']}"))
    if sysd["description"]:
        S.append(("p", sysd["description"] + "."))
    about = ["shipped with activemount"] if sysd["shipped"] else []
    if sysd["file_note"]:
        about.append(sysd["file_note"])
    shipped = f" ({'; '.join(about)})" if about else ""
    S.append(("p", f"System file `{sysd['file']}`{shipped}; {sysd['n_mounts']} mounts ({', '.join(sysd['mounts'])}); "
                   f"powertrain {sysd['mass_kg']:g} kg; active inputs: {', '.join(sysd['active_inputs']) or 'none'}; "
                   f"plant states: {sysd['plant_states'] if sysd['plant_states'] is not None else 'not realizable'}. "
                   f"Torque amplitude {st['torque_nm']:g} N m; band {st['band_hz'][0]:g}-{st['band_hz'][1]:g} Hz "
                   f"({_BAND_SOURCE[st['band_source']]}). activemount {res['activemount_version']}, run "
                   f"{res['run_id']}."))
    _mounts(S, res)
    _static(S, res)
    _requirements(S, res)
    _modes(S, res, files)
    _decoupling(S, res, files)
    _passive(S, res, files)
    _active(S, res, files)
    _paths(S, res, files)
    _robustness(S, res)
    _load_check(S, res)
    _orders(S, res, files)
    return S


def _db_or_unstable(x, fmt="+.2f"):
    return "unstable" if x is None else f"{x:{fmt}} dB"


def _load_check(S, res):
    """The time-domain check in the car: per design, the peak stroke against the limit and the verdict."""
    r = res.get("load_check")
    if not r or not r["designs"]:
        return
    S.append(("h2", "Loads in the car"))
    S.append(("p", f"Each controller's sampled loop under {r['scenario']}, the command clipped at the actuator's "
                   "limits with anti-windup (docs/theory.md, section 13.6)."))
    head = ["design", "peak stroke / limit (mm)", "commanded before clipping (mm)", "time at a limit (s)", "verdict"]
    rows = []
    for d in r["designs"]:
        acts = list(d["peak_stroke_m"])
        strokes = ", ".join(f"{_mm(d['peak_stroke_m'][a])} / {_mm(d['stroke_limit_m'][a])}" for a in acts)
        rows.append([d["name"], strokes,
                     ", ".join(_mm(d["peak_commanded_stroke_m"][a]) for a in acts),
                     ", ".join(f"{d['saturated_time_s'][a]:.3g}" for a in acts),
                     "within the limits" if d["within_limits"] else "; ".join(d["violations"]) or d["verdict"]])
    S.append(("table", (head, rows)))


def _robustness(S, res):
    """Robust performance: per design, worst and percentile figures over its uncertainty set, and the guarantee."""
    r = res.get("robustness")
    if not r or not r["designs"]:
        return
    S.append(("h2", "Robust performance"))
    S.append(("p", f"Each controller is kept fixed while the plant varies over an uncertainty set (actuator gain, "
                   f"phase and extra delay, rubber rates with temperature, inertia-track resistance): {r['samples']} "
                   f"seeded Monte Carlo samples per design (seed {r['seed']}), each judged like the nominal loop "
                   "(band reduction against the same perturbed passive system, worst amplification). Few samples: "
                   "the 95 % intervals show how little they pin down; an unstable sample counts as the worst value. "
                   "'Guaranteed' says whether the disk margin of the nominal loop covers the whole actuator "
                   "gain/phase box (Seiler, Packard and Gahinet 2020); the mount parameters are sampled only."))
    head = ["design", "set", "nominal (dB)", "worst reduction", "5 % reduction [95 % interval]", "worst amplification",
            "95 % amplification", "unstable [95 % interval]", "guaranteed (share of the box)", "worst sample"]
    rows = []
    for d in r["designs"]:
        u = d["uncertainty"]
        fu = d["fraction_unstable_interval"]
        iv = d["p5_reduction_interval_db"]
        w = d["worst_sample"]
        g = d["guaranteed"]
        rows.append([
            d["name"], f"{d['set_source']}: gain x{u['actuator_gain'][0]:g}-{u['actuator_gain'][1]:g}, "
                       f"+-{max(abs(p) for p in u['actuator_phase_deg']):g} deg, {u['delay_samples']} sample(s), "
                       f"rubber x{u['rubber_rate'][0]:g}-{u['rubber_rate'][1]:g}",
            _f(d["nominal_reduction_db"], ".2f"), _db_or_unstable(d["worst_reduction_db"]),
            f"{_db_or_unstable(d['p5_reduction_db'])} [{_db_or_unstable(iv[0])}, {_db_or_unstable(iv[1])}]",
            _db_or_unstable(d["worst_amplification_db"]), _db_or_unstable(d["p95_amplification_db"]),
            f"{100 * d['fraction_unstable']:.3g} % [{100 * fu[0]:.3g}-{100 * fu[1]:.3g} %]",
            "-" if g is None else f"{'yes' if g else 'NO'} ({100 * d['guaranteed_fraction']:.3g} %)",
            f"gain x{w['actuator_gain']:.3g}, {w['actuator_phase_deg']:+.3g} deg, delay {w['delay_samples']}, "
            f"rubber x{w['rubber_rate']:.3g}, fluid x{w['fluid_resistance']:.3g}"])
    S.append(("table", (head, rows)))


def _md(sections):
    out = []
    for kind, p in sections:
        if kind == "h1":
            out.append(f"# {p}\n")
        elif kind == "h2":
            out.append(f"## {p}\n")
        elif kind == "p":
            out.append(f"{p}\n")
        elif kind == "list":
            out += [f"- {item}" for item in p] + [""]
        elif kind == "table":
            head, rows = p
            out.append("| " + " | ".join(head) + " |")
            out.append("|" + "|".join("---" for _ in head) + "|")
            out += ["| " + " | ".join(r) + " |" for r in rows]
            out.append("")
        elif kind == "img":
            name, alt = p
            out.append(f"![{alt}]({name})\n")
    return "\n".join(out)


_CSS = """body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.45}h1{border-bottom:2px solid #345}h2{margin-top:1.6em;color:#234}
table{border-collapse:collapse;font-size:0.85em;margin:0.6em 0;display:block;overflow-x:auto}
th,td{border:1px solid #bbb;padding:2px 6px;text-align:right}th{background:#e8eef4}
td:first-child,th:first-child{text-align:left}figure{margin:1em 0}img{max-width:100%}
figcaption{font-size:0.85em;color:#555}code{background:#f3f3f3;padding:0 3px}
td.pass{background:#e3f4e3}td.fail{background:#f9dede;font-weight:bold}td.text{text-align:left}"""


def _cell(c):
    cls = {"pass": "pass", "FAIL": "fail"}.get(c)
    if cls is None and c and not (c[0].isdigit() or c[0] in "-+[."):
        cls = "text"  # words left-aligned, numbers right-aligned
    return f"<td{f' class={chr(34)}{cls}{chr(34)}' if cls else ''}>{html.escape(c)}</td>"


def _html(sections, folder):
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>{html.escape(sections[0][1])}</title><style>{_CSS}</style></head><body>"]
    for kind, p in sections:
        if kind in ("h1", "h2"):
            out.append(f"<{kind}>{html.escape(p)}</{kind}>")
        elif kind == "p":
            text = html.escape(p)
            # `code` spans from the Markdown source
            parts = text.split("`")
            text = "".join(f"<code>{t}</code>" if i % 2 else t for i, t in enumerate(parts))
            out.append(f"<p>{text}</p>")
        elif kind == "list":
            out.append("<ul>" + "".join(f"<li>{html.escape(item)}</li>" for item in p) + "</ul>")
        elif kind == "table":
            head, rows = p
            cells = "".join(f"<th>{html.escape(h)}</th>" for h in head)
            out.append(f"<table><thead><tr>{cells}</tr></thead><tbody>")
            out += ["<tr>" + "".join(_cell(c) for c in r) + "</tr>" for r in rows]
            out.append("</tbody></table>")
        elif kind == "img":
            name, alt = p
            data = base64.b64encode((Path(folder) / name).read_bytes()).decode("ascii")
            out.append(f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'
                       f"<figcaption>{html.escape(alt)}</figcaption></figure>")
    out.append("</body></html>")
    return "\n".join(out)


def write_reports(res, folder):
    """Write ``report.md`` and the self-contained ``report.html`` into ``folder``.

    Parameters
    ----------
    res : dict
        The study's results (``results.json`` data), ``files`` included.
    folder : str or Path
        The folder that holds the plots; the reports are written beside them.
    """
    sections = build_sections(res, res["files"])
    Path(folder, "report.md").write_text(_md(sections))
    Path(folder, "report.html").write_text(_html(sections, folder))


def _margin_words(ctl):
    """One line per controller: its modulus margin at the actuator and the verdict of each required margin."""
    m = ctl.get("margins") or {}
    mm = m.get("modulus_margin")
    head = f"{ctl['name']}: modulus margin " + (f"{mm:.3g}" if isinstance(mm, (int, float)) else "not computed")
    verdicts = ctl.get("margin_verdicts") or []
    return head + "; " + ("; ".join(v["text"] for v in verdicts) if verdicts else "no margin required") + "."
