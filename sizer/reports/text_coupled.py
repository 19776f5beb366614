"""The text block of the coupled engine check after a sizing (:mod:`sizer.analysis.coupled_check`):
mounts, bearings and the fan orbit on rigid ground and on the casing, mounts and pylon, beside the
set's limits, at redline and the windmill band's maximum; the first forward critical and the
structural modes in the band."""

from __future__ import annotations

import math

from ..units import display


def _value(v, scale) -> str:
    return "unbounded" if v is None or not math.isfinite(v) else f"{v * scale:.2f}"


def _rows(check: dict) -> list:
    """[(label, case, unit, scale, entry key prefix, {design: entry})] in the order shown."""
    designs = [d for d in ("layout", "optimum") if check.get(d) is not None]
    ref = check["layout"]
    out = []
    groups = [(f"mount {n}", "mounts", n, "N", 1e-3, "free_body") for n in ref["mounts"]]
    groups += [(f"bearing {n}", "bearings", n, "N", 1e-3, "rigid") for n in ref["bearings"]]
    groups.append(("fan orbit", None, None, "m", 1e3, "rigid"))
    for label, group, name, unit, scale, prefix in groups:
        for case in ("redline", "windmill"):
            entries = {}
            for d in designs:
                block = check[d]["fan_orbit"] if group is None else check[d][group][name]
                if case in block:
                    entries[d] = block[case]
            if entries:
                out.append((label, case, unit, scale, prefix, entries))
    return out


def _verdict(entry) -> str:
    flag = entry.get("exceeds_limit")
    return "-" if flag is None else ("EXCEEDS" if flag else "meets")


def _modes_text(modes: list) -> str:
    if not modes:
        return "none"
    return "; ".join(f"{m['speed_rad_s']:.2f} rad/s {m['whirl']}, casing energy share {m['casing_energy_fraction']:.2f}"
                     for m in modes)


def _critical_text(d: dict) -> str:
    a, b, shift = (d["first_forward_critical_rad_s"], d["rigid_first_forward_critical_rad_s"],
                   d["first_forward_shift"])
    if a is None or not b:
        return "none found below the ceiling" if a is None else f"{a:.2f} rad/s coupled"
    return f"{a:.2f} rad/s coupled, {b:.2f} on rigid ground ({100 * shift:+.1f} %)"


def _misses_text(d: dict, who: str) -> str:
    if not d["misses"]:
        return f"  The {who} on the coupled engine meets every limit in this table."
    return f"  The {who} on the coupled engine misses: {', '.join(d['misses'])}."


def coupled_sizing_report(check: dict) -> str:
    """The block after a sizing on the coupled engine: the real-coordinate model's agreement and the
    same designs on rigid ground (redline)."""
    lines = [check["title"]]
    for who, name in (("optimum", "optimum"), ("layout", "layout design")):
        d = check.get(who)
        if d is None:
            continue
        real = d["real_model"]
        lines.append(f"  {name}: the real-coordinate model (4 DOFs a node, the casing's x, y, tilts) "
                     f"{'agrees' if real['agrees'] else 'DISAGREES'}: largest relative difference "
                     f"{real['largest_relative_difference']:.1e} over redline and {real['band_points']} speeds "
                     "of the windmill band (bearing and mount forces, fan orbit relative to the casing)")
    opt = check.get("optimum") or check["layout"]
    who = "optimum" if check.get("optimum") else "layout design"
    lines.append(f"  the {who} at redline, coupled engine against the same design on rigid ground (free-body "
                 "mounts); kN, fan orbit mm")
    lines.append(f"  {'':<16} {'coupled':>10} {'rigid':>10} {'ratio':>7}")
    for key, e in opt["rigid_ground"]["redline"].items():
        scale = 1e3 if key.endswith("_m") else 1e-3
        label = key.replace("_N", "").replace("_m", "").replace("_", " ")
        ratio = f"{e['ratio']:.3f}" if e["ratio"] is not None else "-"
        lines.append(f"  {label:<16} {_value(e['coupled'], scale):>10} {_value(e['rigid_ground'], scale):>10} "
                     f"{ratio:>7}")
    if check.get("optimum") is None:
        lines.append("  No optimum to check (the sizing's status is not optimal): the layout design only.")
    return "\n".join(lines)


def coupled_check_report(check: dict) -> str:
    """The block ``sizer size`` prints after its report for a layout with a [structure]."""
    if check.get("engine") == "coupled":
        return coupled_sizing_report(check)
    lo_hi = check.get("windmill_band_rad_s")
    band = f" and the windmill band {lo_hi[0]:g}-{lo_hi[1]:g} rad/s (its largest value)" if lo_hi else ""
    lines = [check["title"],
             f"  at redline {check['speed_rad_s']:.2f} rad/s{band}; mounts: |static| + peak spring force against "
             "the free body's |static| + |rotating|; kN, fan orbit mm",
             f"  {'':<14} {'case':<8} {'limit':>9} {'layout':>10} {'layout':>10} {'optimum':>10} {'optimum':>10} "
             f"{'ratio':>7} {'at rad/s':>9}  optimum",
             f"  {'':<14} {'':<8} {'':>9} {'rigid':>10} {'coupled':>10} {'rigid':>10} {'coupled':>10} "
             f"{'':>7} {'':>9}  coupled"]
    for label, case, unit, scale, prefix, entries in _rows(check):
        first = next(iter(entries.values()))
        limit = first.get(f"limit_{unit}")
        lay, opt = entries.get("layout"), entries.get("optimum")
        cells = []
        for e in (lay, opt):
            cells += [_value(e[f"{prefix}_{unit}"], scale), _value(e[f"coupled_{unit}"], scale)] if e else ["-", "-"]
        ratio = f"{opt['ratio']:.3f}" if opt and opt.get("ratio") is not None else "-"
        at = f"{opt['speed_rad_s']:.2f}" if opt and "speed_rad_s" in opt else ""
        lines.append(f"  {label:<14} {case:<8} {_value(limit, scale) if limit is not None else '-':>9} "
                     f"{cells[0]:>10} {cells[1]:>10} {cells[2]:>10} {cells[3]:>10} {ratio:>7} {at:>9}  "
                     f"{_verdict(opt) if opt else '-'}")
    for who in ("layout", "optimum"):
        d = check.get(who)
        if d is None:
            continue
        name = "layout design" if who == "layout" else "optimum"
        lines.append(f"  {name}: first forward rotor critical {_critical_text(d)}; structural modes in the "
                     f"windmill band: {_modes_text(d['windmill_band_structural_modes'])}")
        for m in d.get("windmill_separation") or ():
            lines.append(f"    forward rotor critical {m['speed_rad_s']:.2f} rad/s: {100 * m['separation']:.1f} % "
                         f"from the windmill band (set: at least {100 * m['limit']:.0f} %) - "
                         + ("MISSES" if m["misses_limit"] else "meets"))
    for who, name in (("optimum", "optimum"), ("layout", "layout design")):
        if check.get(who) is not None:
            lines.append(_misses_text(check[who], name))
    if check.get("optimum") is None:
        lines.append("  No optimum to check (the sizing's status is not optimal): the layout design only.")
    lines.append("  A check, not a sizing: the optimum was sized on rigid ground with the free-body mount loads.")
    return "\n".join(lines)


def rigid_and_coupled_report(entries: list) -> str:
    """The trade's block for the layouts with a [structure]: each case sized on rigid ground and on the
    coupled engine (:func:`sizer.analysis.coupled_check.rigid_and_coupled`)."""
    lines = ["Rigid ground against the coupled engine (layouts with a [structure]: each sized both ways)"]
    for e in entries:
        st = e["status"]
        obj = e["objective"]
        scale, unit = display(1.0, obj["unit"])
        lines.append(f"  {e['layout']} under '{e['constraint_set']}': rigid ground {st['rigid_ground']}, coupled "
                     f"{st['coupled']}; {obj['name']} {_value(obj['rigid_ground'], scale)} -> "
                     f"{_value(obj['coupled'], scale)} {unit}")
        lines.append(f"    {'row':<38} {'unit':<5} {'rigid':>10} {'coupled':>10} {'ratio':>7}")
        for name, r in e["rows"].items():
            s, shown_unit = display(1.0, r["unit"])
            ratio = f"{r['ratio']:.3f}" if r["ratio"] is not None else "-"
            lines.append(f"    {name:<38} {shown_unit:<5} {_value(r['rigid_ground'], s):>10} "
                         f"{_value(r['coupled'], s):>10} {ratio:>7}")
        for w in e["why"]:
            lines.append(f"    why ({w['case']}): {w['text']}")
    return "\n".join(lines)
