"""Readable text tables of the studies: a trade study's cases and a what-if sweep's points."""

from __future__ import annotations

from .text_common import _fmt, _shown


def trade_report(study, path) -> str:
    """Short terminal summary of a trade study: one line per case."""
    model = getattr(study, "model", "reduced")
    n = len(study.cases)
    lines = [f"Trade study: {n} case{'' if n == 1 else 's'} ({', '.join(a.name for a in study.architectures)} x "
             f"{', '.join(c.name for c in study.constraint_sets)}), {model.upper()} model", ""]
    w = max([12] + [len(c.architecture) for c in study.cases])      # a long layout name keeps the columns
    lines.append(f"  {'constraint set':<18} {'layout':<{w}} {'status':<11} {'objective':<22} {'layout':>10} "
                 f"{'optimum':>10} {'change':>8}  {'verified':<9} active constraints")
    for c in study.cases:
        unit = _shown(1.0, c.objective_unit)[1]
        base = _fmt(c.baseline_objective, c.objective_unit)
        optv = _fmt(c.objective_value, c.objective_unit) if c.optimal else "-"
        change = (f"{100 * (c.objective_value - c.baseline_objective) / c.baseline_objective:+.1f}%" if c.optimal
                  else "-")
        active = ", ".join(x.name for x in c.active_constraints if x.physical) if c.optimal else c.status
        v = c.verification
        verified = ("yes" if v and v["passed"] else ("NO" if v else "-")) if model == "fe" else "n/a"
        lines.append(f"  {c.constraint_set:<18} {c.architecture:<{w}} {c.status:<11} "
                     f"{c.objective_name + ' [' + unit + ']':<22} {base:>10} {optv:>10} {change:>8}  {verified:<9} "
                     f"{active}")
    if getattr(study, "reduced", None):
        lines.append("")
        lines.append("The reduced (thesis) model on the same cases (steady loads), its optimum re-checked on the "
                     "FE rotor:")
        for (arch, cons), r in study.reduced.items():
            check = study.rechecks.get((arch, cons))
            unit = _shown(1.0, r.objective_unit)[1]
            if r.optimal and check:
                claimed = _fmt(r.objective_value, r.objective_unit)
                on_fe = _fmt(check["objective_on_fe"], r.objective_unit)
                lines.append(f"  {cons:<18} {arch:<{w}} reduced optimum {claimed} {unit}, on the FE rotor {on_fe} "
                             f"{unit}; limits: {check['summary']}")
            else:
                lines.append(f"  {cons:<18} {arch:<{w}} reduced model: {r.status}")
    lines.append("")
    lines.append(f"Workbook: {path}")
    lines.append(study_outcome(study.cases))
    return "\n".join(lines)


def study_outcome(cases) -> str:
    """The closing line of a trade study: how many cases ran and how each ended. An infeasible
    or failed case is a result of the study (which exits 0): it is counted and named here."""
    n = len(cases)
    parts = []
    for status in ("optimal", "infeasible", "failed"):
        these = [c for c in cases if c.status == status]
        names = ", ".join(f"{c.architecture} under {c.constraint_set}" for c in these)
        parts.append(f"{len(these)} {status}" + (f" ({names})" if names and status != "optimal" else ""))
    why = ("; the Summary sheet gives the limits to move of each infeasible case and the reasons of each failed one"
           if any(c.status != "optimal" for c in cases) else "")
    return f"{n} case{'' if n == 1 else 's'} ran: " + ", ".join(parts) + why


def whatif_report(study, path) -> str:
    """Terminal table of a what-if sweep: varied values, status, objective, active constraints."""
    first = study.points[0].result
    unit = _shown(1.0, first.objective_unit)[1]
    keys = [a.key for a in study.axes]
    lines = [f"What-if: {study.architecture.name} under '{study.constraints.name}', {len(study.points)} points "
             f"in {study.wall_time_s:.2f} s ({study.workers} worker{'s' if study.workers > 1 else ''}), "
             f"{getattr(study, 'model', 'reduced').upper()} model"
             + (", on the coupled engine (casing, mounts, pylon)" if study.architecture.coupled else ""), ""]
    lines.append("  " + " ".join(f"{k:>28}" for k in keys)
                 + f" {'status':>11} {first.objective_name + ' [' + unit + ']':>24}"
                 "  active constraints")
    for p in study.points:
        r = p.result
        vals = " ".join(f"{p.values[k]:>28.6g}" for k in keys)
        obj = _fmt(r.objective_value, r.objective_unit) if r.optimal else "-"
        active = ", ".join(x.name for x in r.active_constraints if x.physical) if r.optimal else ""
        lines.append(f"  {vals} {r.status:>11} {obj:>24}  {active}")
    if path:
        lines.append("")
        lines.append(f"Workbook: {path}")
    return "\n".join(lines)
