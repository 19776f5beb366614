"""What the text reports share: the flags block, the number formats, the solve counts and the
diagnosis's limit moves."""

from __future__ import annotations

from ..units import display
from .labels import unit as quantity_unit

FLAGS_TITLE = "Flags: values that come from a resonance"


def flag_lines(flags, indent="") -> list:
    """A report's flags block (empty without flags): the title, then one line per flag,
    ``flags`` a list of Flag or of (label, Flag)."""
    if not flags:
        return []
    lines = ["", indent + FLAGS_TITLE]
    for item in flags:
        label, flag = item if isinstance(item, tuple) else (None, item)
        lines.append(f"{indent}  {label + ': ' if label else ''}{flag.message}")
    return lines


def _shown(value, unit):
    if value is None:
        return "-", ""
    v, u = display(value, unit)
    return v, u


def _fmt(value, unit, signed=False):
    v, u = _shown(value, unit)
    if v == "-":
        return "-"
    mag = abs(v) if v else 0.0
    if mag != 0 and (mag >= 1e5 or mag < 1e-2):
        s = f"{v:+.4g}" if signed else f"{v:.4g}"
    else:
        s = f"{v:+,.3f}" if signed else f"{v:,.3f}"
    return s


def _design_value(name, value):
    if value is None:
        return "-"
    return f"{value * quantity_unit(name)[1]:,.2f}"


#: what each objective is on the FE rotor
FE_OBJECTIVES = {
    "peak_mount_load": "largest |static| + |rotating| load of the front or rear engine mount, casing free body",
    "peak_bearing_load": "largest bearing force amplitude |k + i w c| |x|",
    "shaft_mass": "mass of every LP-shaft segment",
}
#: the mount-load objective when the sizing ran on the coupled engine
COUPLED_MOUNT_OBJECTIVE = ("largest |static| + peak spring force of an engine mount on the coupled engine (static "
                           "part from the free body)")


def _counted(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


#: the solves that are not starts, as the report names them (sizer.sizing.attempts)
OTHER_SOLVES = (("retracked_solves", "re-tracked solve", "re-tracked solves"),
                ("windmill_grid_moves", "windmill grid move", "windmill grid moves"),
                ("relaxed_presolves", "solve with the windmill limits relaxed first",
                 "solves with the windmill limits relaxed first"),
                ("strict_bound_solves", "re-solve with strict bounds", "re-solves with strict bounds"),
                ("polish_solves", "solve polishing on the layout's mesh", "solves polishing on the layout's mesh"),
                ("transient_resolves", "re-solve with updated transient factors",
                 "re-solves with updated transient factors"))


def solve_counts_text(solver: dict) -> str:
    """The solves of a sizing, each kind once: the kept branch's starts (run, converged,
    verified), the other solves it took, and the branches."""
    s = solver
    where = ""
    if s.get("search_mesh"):
        where = " on the search mesh (" + " + ".join(f"{n} {k}" for k, n in s["search_mesh"].items()) + ")"
    text = (f"{_counted(s['starts'], 'start')} run{where}, {s['converged_starts']} converged, {s['verified_starts']} "
            "verified")
    others = [_counted(s[key], one, many) for key, one, many in OTHER_SOLVES if s.get(key)]
    if others:
        text += "; " + ", ".join(others)
    branches = s.get("branches", 1)
    solves = _counted(s.get("solves_all_branches", s.get("solves", 0)), "NLP solve")
    if branches <= 1:
        return f"{text}; {solves} in all"
    kept = f" ({s['branch']})" if s.get("branch") else ""
    return f"{text} in the kept branch{kept}; {branches} branches, {solves} in all"


def limit_move_text(move: dict, width: int = 0) -> str:
    """One limit an infeasible sizing needs moved: its key, its value -> the value it needs, the
    unit, the change, [the constraint row]."""
    unit = move["unit"]
    cur, req = _fmt(move["limit"], unit), _fmt(move["required_limit"], unit)
    if cur == req and move["limit"] != move["required_limit"]:
        # a move smaller than the printed digits: enough digits to see it
        cur, req = (f"{_shown(v, unit)[0]:.6g}" for v in (move["limit"], move["required_limit"]))
    pct = "" if move["change_percent"] is None else f" ({move['change_percent']:+.2f} %)"
    # every limit of a constraint file is >= 0: one that would have to go below zero cannot be met
    # by any value, only by dropping the limit (and even that may not be enough)
    beyond = ", below zero: no value of this limit is enough" if move["required_limit"] < 0 <= move["limit"] else ""
    return (f"{move['limit_key']:<{width}} {cur} -> {req} {_shown(1.0, unit)[1]}{pct}{beyond}   "
            f"[{move['constraint']}]")


def diagnosis_notes(diagnosis: dict) -> list:
    """What qualifies an infeasibility diagnosis: the surrogate factors it judged the transient rows
    with, the limits in conflict (binding at the least-violation design), how it was found."""
    d, out = diagnosis, []
    if d.get("transient_factors"):
        out.append("(transient rows judged by their surrogate, peak = factor x the largest steady response at "
                   "redline and the crossed criticals, at factors "
                   + ", ".join(f"{k} {v:.3g}" for k, v in d["transient_factors"].items())
                   + "; not confirmed by a simulation)")
    if d.get("binding_at_closest_design"):
        out.append("in conflict with the limits binding at that design: " + ", ".join(d["binding_at_closest_design"]))
    if d.get("method"):
        out.append(f"({d['method']})")
    return out
