"""The Summary sheet's rows: one column per case, the layouts of a constraint set side by side (the sheet
itself is written by :mod:`.summary_sheet`)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

from ...units import RAD_S_TO_RPM, display
from ..labels import label as quantity_label
from ..labels import unit as quantity_unit
from ..text import OTHER_SOLVES, diagnosis_notes, limit_move_text
from .common import (
    design_display,
    design_names,
    shown,
)
from .summary_sheet import CASE_COLUMN_WIDTH, wrapped_lines, write_summary


class Row(NamedTuple):
    """A Summary row: getter(case) -> the value as shown; flag(case) -> why the value comes from a
    resonance (the cell is then amber, with that text as its comment), or None."""

    group: str
    label: str
    unit: str | None
    getter: Callable
    better: str | None = None
    fmt: str | None = None
    flag: Callable | None = None


class _Rows:
    def __init__(self):
        self.rows = []

    def add(self, group, label, unit, getter, better=None, fmt=None, flag=None):
        self.rows.append(Row(group, label, unit, getter, better, fmt, flag))


def _case_flags(case, design: str) -> list:
    """The case's flags (:mod:`sizer.analysis.flags`) of its ``design``, "optimum" or "layout"."""
    flags = getattr(case, "flags", None)
    return [f for where, f in flags() if where == design] if callable(flags) else []


def _flagged(design: str, key: str):
    """A row's flag getter: the messages of the flags behind the value ``key`` of ``design``."""
    def get(case):
        return "\n".join(f.message for f in _case_flags(case, design) if f.applies(key)) or None

    return get


def _flag_rows(rows, cases):
    g = "Flags: values that come from a resonance (amber cells)"
    rows.add(g, "at the optimum (its analysis and its blade-off transient)", "",
             lambda c: "\n".join(f.message for f in _case_flags(c, "optimum")) or "none" if c.optimal else "-")
    rows.add(g, "at the layout design", "",
             lambda c: "\n".join(f.message for f in _case_flags(c, "layout")) or "none")


def _metric(case, which, fn):
    m = case.metrics if which == "optimum" else case.baseline_metrics
    return fn(m) if m is not None else None


def _objective_rows(rows, cases, label_layout):
    rows.add("Objective", "objective [unit of the rows below]", "",
             lambda c: f"{c.objective_name} [{display(1.0, c.objective_unit)[1]}]")
    rows.add("Objective", f"objective at the {label_layout}", None,
             lambda c: shown(c.baseline_objective, c.objective_unit)[0], "lower")
    rows.add("Objective", "objective at the optimum", None,
             lambda c: shown(c.objective_value, c.objective_unit)[0] if c.optimal else None, "lower")
    rows.add("Objective", "change from the layout design", "%",
             lambda c: 100.0 * (c.objective_value - c.baseline_objective) / c.baseline_objective if c.optimal
             else None, "lower", "0.0")


def _no_optimum_rows(rows, cases):
    """Why a case has no optimum, as ``sizer size`` reports it: an infeasible case's least total
    violation, each limit to move and to what value, the limits in conflict; a failed case's
    reasons. Only when some case is not optimal."""
    if all(c.optimal for c in cases):
        return
    g = "Why there is no optimum (as sizer size reports it)"

    def diagnosis(c):
        return c.diagnosis if not c.optimal and c.diagnosis else None

    rows.add(g, "least total violation of the limits, summed (infeasible)", "%",
             lambda c: 100.0 * diagnosis(c)["total_relative_violation"] if diagnosis(c) else None, fmt="0.00")
    rows.add(g, "limits to move: limit -> the value it needs [constraint]", "",
             lambda c: "\n".join(limit_move_text(m) for m in diagnosis(c)["limits_to_move"]) if diagnosis(c)
             else "-")
    rows.add(g, "in conflict, and how it was judged", "",
             lambda c: ("\n".join(diagnosis_notes(diagnosis(c))) or "-") if diagnosis(c) else "-")
    rows.add(g, "why not optimal (failed)", "",
             lambda c: "\n".join(c.failure_reasons) if not c.optimal and c.failure_reasons else "-")


def _design_rows(rows, cases):
    names = []
    for c in cases:
        names += [n for n in design_names(c) if n not in names]
    for v in names:
        unit, f = design_display(v)
        g = "Design variables (layout -> optimum)"
        rows.add(g, f"{quantity_label(v)}: layout", unit, lambda c, v=v, f=f: c.baseline_design[v] * f
                 if v in c.baseline_design else None)
        rows.add(g, f"{quantity_label(v)}: optimum", unit, lambda c, v=v, f=f: c.design[v] * f
                 if c.design and v in c.design else None)


def _binding(case) -> str:
    """The binding limits, each with its value: 'name: value / limit unit'."""
    if not case.optimal:
        return "-"
    out = []
    for x in case.active_constraints:
        if not x.physical:
            continue
        v, u = display(x.value, x.unit)
        lim = display(x.limit, x.unit)[0]
        out.append(f"{x.name}: {v:,.4g} / {lim:,.4g} {u}".rstrip())
    return "\n".join(out) or "(bounds only)"


def _solver_rows(rows, cases):
    rows.add("Solver", "status", "", lambda c: c.status)
    rows.add("Solver", "IPOPT return status", "", lambda c: c.solver["return_status"])
    rows.add("Solver", "iterations", "", lambda c: c.solver["iterations"], fmt="0")
    rows.add("Solver", "solve wall time", "ms", lambda c: 1e3 * c.solver["solve_wall_time_s"], fmt="0.0")
    # each kind of solve once, under its own name (sizer.sizing.attempts)
    for key, label in (("starts", "starts run (kept branch)"), ("converged_starts", "starts converged"),
                       ("verified_starts", "starts verified")):
        rows.add("Solver", label, "", lambda c, k=key: c.solver.get(k), fmt="0")
    for key, _, many in OTHER_SOLVES:
        if any(c.solver.get(key) for c in cases):
            rows.add("Solver", many, "", lambda c, k=key: c.solver.get(k), fmt="0")
    rows.add("Solver", "branches", "", lambda c: c.solver.get("branches"), fmt="0")
    rows.add("Solver", "NLP solves in all branches", "", lambda c: c.solver.get("solves_all_branches"), fmt="0")
    if any(c.windmill_side is not None or c.branches for c in cases):
        rows.add("Solver", "windmill side kept", "", lambda c: c.windmill_side or "-")


def reduced_rows(cases):
    rows = _Rows()
    _objective_rows(rows, cases, "layout (thesis) design")
    _no_optimum_rows(rows, cases)
    _design_rows(rows, cases)
    for which in ("optimum", "layout"):
        g = f"Critical speeds ({'at the optimum' if which == 'optimum' else 'layout design'})"
        rows.add(g, "forward critical speed", "rad/s",
                 lambda c, w=which: _metric(c, w, lambda m: m.critical_speed_rad_s))
        rows.add(g, "forward critical speed", "rpm",
                 lambda c, w=which: _metric(c, w, lambda m: m.critical_speed_rad_s * RAD_S_TO_RPM), fmt="#,##0")
        rows.add(g, "critical speed / FBO speed", "-",
                 lambda c, w=which: _metric(c, w, lambda m: m.critical_speed_fraction), fmt="0.000")
        rows.add(g, "margin below the FBO speed, (1 - wcr/w) x 100", "%",
                 lambda c, w=which: _metric(c, w, lambda m: 100.0 * (1.0 - m.critical_speed_fraction)), "higher",
                 "0.0")
        rows.add(g, "backward critical speed", "rad/s",
                 lambda c, w=which: _metric(c, w, lambda m: m.backward_critical_speed_rad_s))
        rows.add(g, "backward critical speed", "rpm",
                 lambda c, w=which: _metric(c, w, lambda m: m.backward_critical_speed_rad_s * RAD_S_TO_RPM),
                 fmt="#,##0")
    for which in ("optimum", "layout"):
        g = f"FBO loads ({'at the optimum' if which == 'optimum' else 'layout design'}), signed"
        for case_ in ("static", "dynamic"):
            for key, label in (("bearing_front_N", "front bearing"), ("bearing_rear_N", "rear bearing"),
                               ("mount_front_N", "front mount"), ("mount_rear_N", "rear mount")):
                rows.add(g, f"{label}, {case_} unbalance", "kN",
                         lambda c, w=which, k=key, cs=case_: _metric(c, w, lambda m: getattr(m.loads[cs], k) / 1e3),
                         "abs_lower")
        rows.add(g, "fan orbit r0", "mm", lambda c, w=which: _metric(c, w, lambda m: m.displacement_m * 1e3),
                 "abs_lower")
        rows.add(g, "fan tilt phi0", "mrad", lambda c, w=which: _metric(c, w, lambda m: m.tilt_rad * 1e3),
                 "abs_lower")
        for part in ("a", "b"):
            rows.add(g, f"part {part.upper()} von Mises (dynamic)", "MPa",
                     lambda c, w=which, p=part: _metric(
                         c, w, lambda m: getattr(m.shaft_stress["dynamic"], f"shaft_{p}_von_mises_Pa") / 1e6), "lower")
        rows.add(g, "shaft mass", "kg", lambda c, w=which: _metric(c, w, lambda m: m.shaft_mass_kg), "lower")
    rows.add("Constraints", "binding limits at the optimum (value / limit)", "", _binding)
    rows.add("Constraints", "layout design meets the set", "", lambda c: "yes" if c.baseline_feasible else "no")
    _solver_rows(rows, cases)
    return rows.rows


def _union(cases, fn):
    out = []
    for c in cases:
        for m in (c.metrics, c.baseline_metrics):
            if m is not None:
                out += [k for k in fn(m) if k not in out]
    return out


def fe_rows(cases, reduced=None, rechecks=None):
    """Rows of an FE trade study; ``reduced`` maps (layout, set) to the reduced model's answer,
    ``rechecks`` to that answer's design re-checked on the FE rotor."""
    rows = _Rows()
    _objective_rows(rows, cases, "layout (thesis) design")
    _no_optimum_rows(rows, cases)
    _flag_rows(rows, cases)
    g = "Verification of the optimum (independent re-check)"
    rows.add(g, "passed", "", lambda c: ("yes" if c.verification["passed"] else "NO") if c.verification else "-")
    rows.add(g, "NLP mesh -> check mesh (elements)", "",
             lambda c: (" + ".join(str(n) for n in c.verification["mesh"].values()) + " -> "
                        + " + ".join(str(n) for n in c.verification["mesh_fine"].values())) if c.verification else "-")
    rows.add(g, "largest change of a constrained value on the finer mesh", "% of limit",
             lambda c: 100.0 * c.verification["mesh_refinement_error"] if c.verification else None, fmt="0.000")
    rows.add(g, "worst margin on the finer mesh", "%",
             lambda c: c.verification["min_margin_percent_fine_mesh"] if c.verification else None, fmt="0.000")
    rows.add(g, "tracked modes (dense solve, MAC)", "",
             lambda c: "; ".join(f"{m['mode']} {m.get('speed_dense_rad_s', float('nan')):.1f} rad/s, "
                                 f"MAC {m.get('mac_nlp_vs_dense', 0.0):.3f}" for m in c.verification["modes_checked"])
             if c.verification else "-")
    if reduced:
        g = "The reduced (thesis) model's answer to the same case"
        rows.add(g, "reduced model status", "", lambda c: reduced[(c.architecture, c.constraint_set)].status
                 if (c.architecture, c.constraint_set) in reduced else "n/a (FE-only layout)")
        rows.add(g, "reduced model optimum", None,
                 lambda c: shown(reduced[(c.architecture, c.constraint_set)].objective_value, c.objective_unit)[0]
                 if (c.architecture, c.constraint_set) in reduced
                 and reduced[(c.architecture, c.constraint_set)].optimal else None)
        if rechecks:
            rows.add(g, "its design on the FE rotor: limits missed", "",
                     lambda c: rechecks.get((c.architecture, c.constraint_set), {}).get("summary", "-"))
            rows.add(g, "its design on the FE rotor: worst margin", "%",
                     lambda c: rechecks.get((c.architecture, c.constraint_set), {}).get("worst_margin_percent"),
                     fmt="0.0")
    _design_rows(rows, cases)
    for which in ("optimum", "layout"):
        g = f"Critical speeds, FE ({'at the optimum' if which == 'optimum' else 'layout design'})"
        for j in (1, 2):
            rows.add(g, f"forward critical {j}", "rad/s",
                     lambda c, w=which, j=j: _metric(c, w, lambda m: _nth(m.forward_critical_speeds_rad_s, j)))
            rows.add(g, f"forward critical {j}", "rpm",
                     lambda c, w=which, j=j: _metric(c, w, lambda m: _rpm(_nth(m.forward_critical_speeds_rad_s, j))),
                     fmt="#,##0")
            rows.add(g, f"forward critical {j} / FBO speed", "-",
                     lambda c, w=which, j=j: _metric(c, w, lambda m: _ratio(_nth(m.forward_critical_speeds_rad_s, j),
                                                                            m.operating_speed_rad_s)), fmt="0.000")
        rows.add(g, "backward critical 1", "rad/s",
                 lambda c, w=which: _metric(c, w, lambda m: _nth(m.backward_critical_speeds_rad_s, 1)))
        rows.add(g, "backward critical 1", "rpm",
                 lambda c, w=which: _metric(c, w, lambda m: _rpm(_nth(m.backward_critical_speeds_rad_s, 1))),
                 fmt="#,##0")
    bearings = _union(cases, lambda m: list(m.bearings))
    mounts = _union(cases, lambda m: list(m.mounts))
    segments = _union(cases, lambda m: list(m.stress))
    for which in ("optimum", "layout"):
        g = f"FBO loads at redline, FE ({'at the optimum' if which == 'optimum' else 'layout design'})"
        for b in bearings:
            rows.add(g, quantity_label(f"bearing_{b}_N"), "kN",
                     lambda c, w=which, b=b: _metric(c, w, lambda m: m.bearings[b].force_N / 1e3
                                                     if b in m.bearings else None), "lower")
            rows.add(g, quantity_label(f"bearing_{b}_deflection_m"), "mm",
                     lambda c, w=which, b=b: _metric(c, w, lambda m: m.bearings[b].deflection_m * 1e3
                                                     if b in m.bearings else None), "lower")
        for mt in mounts:
            rows.add(g, f"{quantity_label(f'mount_{mt}_N')} (peak |static| + |rotating|)", "kN",
                     lambda c, w=which, mt=mt: _metric(c, w, lambda m: m.mounts[mt].peak_N / 1e3), "lower")
        rows.add(g, quantity_label("fan_orbit_m"), "mm", lambda c, w=which: _metric(c, w, lambda m: m.orbit_m * 1e3),
                 "lower")
        rows.add(g, quantity_label("fan_tilt_rad"), "mrad",
                 lambda c, w=which: _metric(c, w, lambda m: m.tilt_amplitude_rad * 1e3), "lower")
        for s in segments:
            rows.add(g, f"{s}: max von Mises (1x torque)", "MPa",
                     lambda c, w=which, s=s: _metric(c, w, lambda m: m.stress[s].max_von_mises_Pa / 1e6
                                                     if s in m.stress else None), "lower")
        rows.add(g, "shaft mass", "kg", lambda c, w=which: _metric(c, w, lambda m: m.shaft_mass_kg), "lower")
    _windmill_rows(rows, cases)
    _transient_rows(rows, cases)
    rows.add("Constraints", "binding limits at the optimum (value / limit)", "", _binding)
    rows.add("Constraints", "layout design meets the set", "", lambda c: "yes" if c.baseline_feasible else "no")
    _solver_rows(rows, cases)
    rows.add("Solver", "branch kept", "", lambda c: c.solver.get("branch", "-"))
    return rows.rows


def _windmill_value(m, key, factor):
    """A windmilling maximum in display units; "unbounded" at an undamped resonance in the band."""
    if m.windmill is None or key not in m.windmill.maxima:
        return None
    value = m.windmill.maxima[key][0]
    return value * factor if math.isfinite(value) else "unbounded (undamped critical in the band)"


def _windmill_rows(rows, cases):
    """The largest damped response over the windmill band (hours of windmilling), and where."""
    keys = []
    for c in cases:
        for m in (c.metrics, c.baseline_metrics):
            w = getattr(m, "windmill", None) if m is not None else None
            keys += [k for k in (w.maxima if w is not None else {}) if k not in keys]
    for which in ("optimum", "layout"):
        where = "at the optimum" if which == "optimum" else "layout design"
        g = f"Windmilling: largest damped response over the band ({where})"
        for key in keys:
            unit, f = quantity_unit(key)
            rows.add(g, quantity_label(key), unit, lambda c, w=which, k=key, f=f: _metric(
                c, w, lambda m: _windmill_value(m, k, f)), "lower", flag=_flagged(which, f"windmill.{key}"))
            rows.add(g, f"{quantity_label(key)}: at speed", "rad/s", lambda c, w=which, k=key: _metric(
                c, w, lambda m: m.windmill.maxima[k][1] if m.windmill is not None and k in m.windmill.maxima
                else None), fmt="0.0")


def _transient_rows(rows, cases):
    """Each optimum through its set's blade-off event (release, fuse, run-down, windmilling)."""
    keys = []
    for c in cases:
        keys += [k for k in (getattr(c, "transient", None) or {}).get("peaks", {}) if k not in keys]
    if not keys:
        return
    g = "Blade-off transient of the optimum (release at redline, fuse, run-down to windmill)"

    def tr(c):
        return getattr(c, "transient", None)

    rows.add(g, "event", "", lambda c: (f"{tr(c)['event']['duration_s']:g} s, {tr(c)['event']['profile']}"
                                        + (f" tau {tr(c)['event']['time_constant_s']:g} s"
                                           if tr(c)['event']['time_constant_s'] else "")
                                        + f"; fuse {tr(c)['fuse']['state']}") if tr(c) else "-")
    for key in keys:
        unit, f = quantity_unit(key)
        flag = _flagged("optimum", f"transient.peaks.{key}")
        rows.add(g, f"{quantity_label(key)}: peak", unit,
                 lambda c, k=key, f=f: tr(c)["peaks"][k]["value"] * f if tr(c) and k in tr(c)["peaks"] else None,
                 "lower", flag=flag)
        rows.add(g, f"{quantity_label(key)}: peak / steady at redline", "-",
                 lambda c, k=key: _ratio(tr(c)["peaks"][k]["value"], tr(c)["steady_redline"].get(k))
                 if tr(c) and k in tr(c)["peaks"] else None, fmt="0.00", flag=flag)
        rows.add(g, f"{quantity_label(key)}: time of the peak", "s",
                 lambda c, k=key: tr(c)["peaks"][k]["time_s"] if tr(c) and k in tr(c)["peaks"] else None, fmt="0.0000")
        rows.add(g, f"{quantity_label(key)}: peak while crossing a critical", unit,
                 lambda c, k=key, f=f: max((x["peaks"][k]["value"] * f for x in tr(c)["crossing_peaks"]), default=None)
                 if tr(c) else None, "lower", flag=flag)
    rows.add(g, "transient limits", "",
             lambda c: ("; ".join(f"{x['key'].split('.')[-1]} {x['margin_percent']:+.1f} %"
                                  + ("" if x["holds"] else " EXCEEDED") for x in tr(c)["limits"]) or "none in the set")
             if tr(c) else "-")
    rows.add(g, "how it was checked", "", lambda c: tr(c)["how"] if tr(c) else "-")


def _nth(values, j):
    return values[j - 1] if len(values) >= j else None


def _rpm(v):
    return None if v is None else v * RAD_S_TO_RPM


def _ratio(a, b):
    return None if a is None else a / b


__all__ = ["CASE_COLUMN_WIDTH", "Row", "fe_rows", "reduced_rows", "wrapped_lines", "write_summary"]
