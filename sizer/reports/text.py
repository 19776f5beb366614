"""Readable text tables for the terminal (kN, kN m, rad/s and rpm): a sizing and a simulated
blade-off event here; an analysis in :mod:`.text_analysis`, the studies in :mod:`.text_studies`."""

from __future__ import annotations

from ..constraints import OBJECTIVES
from ..units import display_ratio
from .labels import unit as quantity_unit
from .text_analysis import analysis_report, fe_analysis_report
from .text_common import (
    COUPLED_MOUNT_OBJECTIVE,
    FE_OBJECTIVES,
    FLAGS_TITLE,
    OTHER_SOLVES,
    _design_value,
    _fmt,
    _shown,
    diagnosis_notes,
    flag_lines,
    limit_move_text,
    solve_counts_text,
)
from .text_coupled import coupled_check_report
from .text_studies import study_outcome, trade_report, whatif_report


def sizing_report(result, coupled: dict | None = None) -> str:
    """The ``sizer size`` table: status, objective, design variables, constraints; then, for a layout
    with a [structure], the coupled engine check ``coupled`` (:mod:`sizer.analysis.coupled_check`)."""
    r = result
    s = r.solver
    lines = [f"{r.architecture} sized against '{r.constraint_set}'  ({r.architecture_source}, {r.constraint_source})"]
    if r.model == "fe":
        mesh = r.verification.get("mesh") if r.verification else None
        lines.append(f"Model: FE rotor ({r.baseline_metrics.rotor.theory} elements"
                     + (", " + " + ".join(f"{n} {k}" for k, n in mesh.items()) if mesh else "") + ")")
    ipopt = s["return_status"]
    if not r.optimal and ipopt == "Solve_Succeeded":
        ipopt += " but its answer was rejected, see why below"
    lines.append(f"Status: {r.status.upper()}  (IPOPT {ipopt}, {s['iterations']} iterations, "
                 f"{1e3 * s['solve_wall_time_s']:.1f} ms for the chosen solve, {1e3 * s['wall_time_s']:.0f} ms "
                 f"in all)")
    lines.append(f"Solves: {solve_counts_text(s)}")
    if s.get("objective_spread") is not None and s["verified_starts"] > 1:
        lines.append(f"Multistart: objective spread over the verified starts {s['objective_spread']:.3g} "
                     f"{r.objective_unit} ({100 * (s['objective_spread_relative'] or 0):.2g} %)")
    if r.branches:
        for b in r.branches:
            val = "-" if b["objective_value"] is None else _fmt(b["objective_value"], r.objective_unit)
            label = b.get("branch") or f"windmill branch '{b['windmill_side']}'"
            lines.append(f"  {label}: {b['status']}, objective {val}{'  <- kept' if b['chosen'] else ''}")
    for reason in r.failure_reasons:
        lines.append(f"Why not optimal: {reason}")
    if r.model == "fe" and r.verification:
        v = r.verification
        mode_text = ", ".join(f"{m['mode']} {m.get('speed_dense_rad_s', float('nan')):.1f} rad/s "
                              f"(MAC {m.get('mac_nlp_vs_dense', 0):.3f})" for m in v["modes_checked"]) or "no modes"
        lines.append(f"Verification: {'PASSED' if v['passed'] else 'FAILED'} - every limit re-evaluated by dense "
                     f"solves (worst margin {v['min_margin_percent_nlp_mesh']:+.2g} %); on a mesh twice as fine "
                     f"worst margin {v['min_margin_percent_fine_mesh']:+.2g} %, largest change "
                     f"{100 * v['mesh_refinement_error']:.2g} % of a limit; tracked modes: {mode_text}")
    unit_shown = _shown(1.0, r.objective_unit)[1]
    before = _fmt(r.baseline_objective, r.objective_unit)
    desc = (FE_OBJECTIVES if r.model == "fe" else {k: v[2] for k, v in OBJECTIVES.items()})[r.objective_name]
    if (coupled or {}).get("engine") == "coupled" and r.objective_name == "peak_mount_load":
        desc = COUPLED_MOUNT_OBJECTIVE
    if r.optimal:
        change = 100.0 * (r.objective_value - r.baseline_objective) / r.baseline_objective
        lines.append(f"Objective: minimise {r.objective_name} ({desc})")
        lines.append(f"  layout design {before} {unit_shown}  ->  optimum {_fmt(r.objective_value, r.objective_unit)} "
                     f"{unit_shown}  ({change:+.1f} %)")
    else:
        lines.append(f"Objective: minimise {r.objective_name}; layout design {before} {unit_shown}; "
                     f"no optimum reported (status {r.status})")
    lines.append(f"Layout design {'meets' if r.baseline_feasible else 'does NOT meet'} this constraint set.")
    if r.model == "fe":
        lines += [line for line in flag_lines([("optimum" if where == "optimum" else "layout design", f)
                                              for where, f in r.flags()])[1:]]
    lines.append("")
    lines.append(f"  {'design variable':<34} {'unit':>6} {'layout':>10} {'optimum':>10} {'lower':>10} {'upper':>10}")
    names = list(r.bounds) + [k for k in r.baseline_design if k not in r.bounds]
    for name in names:
        unit = quantity_unit(name)[0]
        b = r.bounds.get(name)
        opt = r.design[name] if r.design else None
        lo = _design_value(name, b.lower) if b else ""
        hi = _design_value(name, b.upper) if b else ""
        tag = " frozen" if b and b.frozen else ""
        if b and not b.frozen and opt is not None:
            if abs(opt - b.lower) <= 1e-6 * abs(b.lower):
                tag = " at lower"
            elif abs(opt - b.upper) <= 1e-6 * abs(b.upper):
                tag = " at upper"
        lines.append(f"  {name:<34} {unit:>6} {_design_value(name, r.baseline_design[name]):>10} "
                     f"{_design_value(name, opt):>10} {lo:>10} {hi:>10}{tag}")
    lines.append("")
    header = ("at the optimum" if r.optimal
              else "at the least-violation design" if r.diagnosis else "at the layout design")
    lines.append(f"  {'constraint (' + header + ')':<40} {'value':>12} {'limit':>12} {'unit':>6} {'margin':>9} "
                 f"{'active':>6}  d objective / d limit")
    for c in r.constraints:
        val = _fmt(c.value, c.unit, signed=c.kind == "abs_upper")
        lim = ("+-" if c.kind == "abs_upper" else ("<= " if c.kind in ("upper", "squared_upper") else ">= ")) + \
            _fmt(c.limit, c.unit)
        shown_unit = _shown(1.0, c.unit)[1]
        margin = f"{c.margin_percent:+.2f}%".replace("-0.00%", "+0.00%")
        if c.active and r.optimal:
            m, mu = display_ratio(c.multiplier, r.objective_unit, c.unit)
            mult = f"{m:+.4g} {mu}"
        else:
            mult = "-"
        flag = "yes" if c.active else ("VIOL" if c.violated else "")
        lines.append(f"  {c.name:<40} {val:>12} {lim:>12} {shown_unit:>6} {margin:>9} {flag:>6}  {mult}")
    if r.diagnosis:
        lines.append("")
        d = r.diagnosis
        lines.append(f"Infeasible: no design within the bounds meets every limit. The least total violation "
                     f"({100 * d['total_relative_violation']:.2f} % summed over limits) needs these limits moved:")
        lines += ["  " + limit_move_text(mv, 40) for mv in d["limits_to_move"]]
        lines += ["  " + note for note in diagnosis_notes(d)]
    if getattr(r, "transient", None):
        lines += _sizing_transient_lines(r.transient)
    elif r.optimal and getattr(getattr(getattr(r, "nlp", None), "reference_rotor", None), "forward_backward", False):
        lines += ["", "Blade-off transient: not simulated (it takes isotropic supports, and this layout's are given "
                  "per direction; sizer transient runs the layout on rigid ground)"]
    if coupled is not None:
        lines += ["", coupled_check_report(coupled)]
    return "\n".join(lines)


def _peak_lines(peaks: dict, steady_redline: dict, crossing_peaks: list) -> list:
    """The table of transient peaks (value, when, at what speed, against the steady redline
    response), then the peaks while crossing each forward critical."""
    lines = [f"  {'peak':<30} {'value':>12} {'unit':>5} {'at t [s]':>10} {'speed [rad/s]':>14} "
             f"{'steady at redline':>18} {'ratio':>7}"]
    for key, pk in peaks.items():
        unit, f = quantity_unit(key)
        steady = steady_redline.get(key)
        ratio = f"{pk['value'] / steady:.2f}" if steady else "-"
        lines.append(f"  {key:<30} {pk['value'] * f:>12,.2f} {unit:>5} {pk['time_s']:>10.4f} "
                     f"{pk['speed_rad_s']:>14.1f} "
                     f"{steady * f if steady else float('nan'):>18,.2f} {ratio:>7}")
    for cross in crossing_peaks:
        lo, hi = cross["window_rad_s"]
        lines.append("")
        lines.append(f"  crossing the forward critical at {cross['critical_rad_s']:.1f} rad/s "
                     f"(speeds {lo:.0f}-{hi:.0f} rad/s):")
        for key, pk in cross["peaks"].items():
            unit, f = quantity_unit(key)
            lines.append(f"  {key:<30} {pk['value'] * f:>12,.2f} {unit:>5} {pk['time_s']:>10.4f} "
                         f"{pk['speed_rad_s']:>14.1f}")
    return lines


def _sizing_transient_lines(tr: dict) -> list:
    """The optimum through the constraint set's blade-off event (SizingResult.transient)."""
    ev = tr["event"]
    if ev["profile"] == "exponential":
        what = (f"run-down {ev['initial_speed_rad_s']:.1f} -> {ev['final_speed_rad_s']:.1f} rad/s, "
                f"tau = {ev['time_constant_s']:g} s")
    elif ev["profile"] == "constant":
        what = f"constant speed {ev['initial_speed_rad_s']:.1f} rad/s"
    else:
        what = f"run-down from a table, {ev['initial_speed_rad_s']:.1f} -> {ev['final_speed_rad_s']:.1f} rad/s"
    fuse = tr["fuse"]["state"] + (f" at t = {tr['fuse']['break_time_s'] * 1e3:.3f} ms"
                                  if tr["fuse"]["break_time_s"] is not None else "")
    lines = ["", f"Transient: the optimum through the set's blade-off event ({ev['duration_s']:g} s, {what}; "
             f"fuse {fuse}; {tr['wall_time_s']:.2f} s)", f"  checked: {tr['how']}"]
    if tr.get("convergence"):
        lines.append(f"  convergence: peaks move {100 * tr['convergence']['max_relative_change_of_peaks']:.3g} % "
                     "with twice the modes and half the step")
    lines += _peak_lines(tr["peaks"], tr["steady_redline"], tr["crossing_peaks"])
    if tr["limits"]:
        lines.append("")
        lines.append(f"  {'transient limit':<40} {'peak':>12} {'limit':>12} {'unit':>6} {'margin':>9}")
        for c in tr["limits"]:
            key = c["key"].split(".")[-1]
            unit, f = quantity_unit(key)
            lines.append(f"  {c['key']:<40} {c['peak'] * f:>12,.2f} {'<= ' + format(c['limit'] * f, ',.2f'):>12} "
                         f"{unit:>6} {c['margin_percent']:+8.2f}%{'' if c['holds'] else '  EXCEEDED'}")
    return lines


def transient_report(result, flags=()) -> str:
    """The ``sizer transient`` table: the event, its peaks, the crossing and the steady state;
    ``flags``: the resonances behind its peaks (:mod:`sizer.analysis.flags`)."""
    r = result
    ev = r.event
    prof = ev.profile
    if prof.kind == "constant":
        what = f"constant speed {prof.initial_rad_s:.2f} rad/s"
    elif prof.kind == "exponential":
        what = (f"run-down {prof.initial_rad_s:.1f} -> {prof.final_rad_s:.1f} rad/s, exponential, "
                f"tau = {prof.time_constant_s:g} s")
    else:
        what = f"run-down from a table, {prof.initial_rad_s:.1f} -> {prof.final_rad_s:.1f} rad/s"
    lines = [f"{r.architecture}: blade-off transient, {ev.duration_s:g} s ({what})", ""]
    release = "a step at t = 0" if ev.release_time_s <= 0 else f"over {ev.release_time_s * 1e3:g} ms"
    lines.append(f"  release                                  {release}")
    fuse = r.fuse_state + (f" at t = {r.fuse_break_time_s * 1e3:.3f} ms" if r.fuse_break_time_s is not None else "")
    lines.append(f"  front-bearing fuse                       {fuse}")
    step = f", step {r.step_s * 1e3:.2f} ms" if getattr(r, "step_s", None) else ""
    if getattr(r, "step_max_s", None) and r.step_max_s > 1.001 * r.step_s:
        step = f", steps {r.step_s * 1e3:.2f}-{r.step_max_s * 1e3:.2f} ms"
    lines.append(f"  model                                    {r.basis}; "
                 f"{getattr(r, 'integrator', 'exponential')} integrator{step}")
    if r.convergence:
        c = r.convergence
        lines.append("  convergence                              peaks move "
                     f"{100 * c['max_relative_change_of_peaks']:.3g} % "
                     f"with {c['modes']} coordinates and half the step")
    lines.append(f"  wall time                                {r.wall_time_s:.2f} s")
    lines.append("")
    lines += _peak_lines(r.peaks, r.steady_redline, r.crossing_peaks)
    if r.event.limits:
        lines.append("")
        lines.append("  transient limits:")
        for key, limit in r.event.limits.items():
            pk = r.peaks.get(key)
            if pk is None:
                continue
            unit, f = quantity_unit(key)
            ok = "ok" if pk["value"] <= limit * (1 + 1e-9) else "EXCEEDED"
            lines.append(f"  {key:<30} {pk['value'] * f:>12,.2f} <= {limit * f:,.2f} {unit}  {ok}")
    lines += flag_lines(list(flags), indent="  ")
    return "\n".join(lines)


__all__ = ["FE_OBJECTIVES", "FLAGS_TITLE", "OTHER_SOLVES", "analysis_report", "diagnosis_notes", "fe_analysis_report",
           "flag_lines", "limit_move_text", "sizing_report", "solve_counts_text", "study_outcome", "trade_report",
           "transient_report", "whatif_report"]
