"""Readable text tables of an analysis (reduced and FE model) for the terminal (kN, kN m, rad/s and rpm)."""

from __future__ import annotations

import numpy as np

from ..units import rpm
from .labels import label as quantity_label
from .labels import unit as quantity_unit
from .text_common import flag_lines


def _row(label, value, unit, width=44):
    return f"  {label:<{width}} {value:>14} {unit}"


def _num(x, fmt="{:,.2f}"):
    return "n/a" if x is None else fmt.format(x)


def _operating_point(r, *extra) -> list:
    """The operating-point block both models' reports open with; ``extra`` rows before the shaft mass."""
    speed = r.operating_speed_rad_s
    lines = ["Operating point", _row("FBO speed (redline)", _num(speed), f"rad/s  ({rpm(speed):,.0f} rpm)"),
             _row("fan mass after the loss", _num(r.fan_mass_kg, "{:,.3f}"), "kg"),
             _row("fan Jp / Jt", f"{r.fan_polar_inertia_kg_m2:.4f} / {r.fan_transverse_inertia_kg_m2:.4f}", "kg m^2"),
             _row("eccentricity", _num(r.eccentricity_m * 1e3, "{:.3f}"), "mm")]
    return lines + [_row(*row) for row in extra] + [_row("LP-shaft mass", _num(r.shaft_mass_kg, "{:.2f}"), "kg")]


def analysis_report(result) -> str:
    """The ``sizer analyze`` table."""
    r = result
    lines = [f"{r.architecture}: fan blade-off analysis ({r.convention} convention)", ""]
    lines += _operating_point(r)
    lines.append("")
    lines.append("Stiffness (eq. 78)")
    lines.append(_row("k1", _num(r.k1_N_per_m / 1e6, "{:.3f}"), "MN/m"))
    lines.append(_row("k2", _num(r.k2_N_per_rad / 1e6, "{:.3f}"), "MN/rad"))
    lines.append(_row("k3", _num(r.k3_Nm_per_rad / 1e6, "{:.3f}"), "MN m/rad"))
    lines.append("")
    lines.append("Critical speeds (eq. 116; backward: lambda = -omega)")
    for i, wc in enumerate(r.critical_speeds_rad_s):
        label = "forward critical speed" + (f" {i + 1}" if len(r.critical_speeds_rad_s) > 1 else "")
        lines.append(_row(label, _num(wc),
                          f"rad/s  ({rpm(wc):,.0f} rpm, {wc / r.operating_speed_rad_s:.3f} x operating)"))
    if not r.critical_speeds_rad_s:
        lines.append(_row("forward critical speed", "none", "(no real root of eq. 116)"))
    for i, wc in enumerate(r.backward_critical_speeds_rad_s):
        lines.append(_row(f"backward critical speed {i + 1}", _num(wc),
                          f"rad/s  ({rpm(wc):,.0f} rpm, {wc / r.operating_speed_rad_s:.3f} x operating)"))
    lines.append("")
    lines.append("Unbalance response at the FBO speed (eqs. 119-120)")
    lines.append(_row("fan displacement r0", _num(r.displacement_m * 1e3, "{:+.3f}"), "mm"))
    lines.append(_row("fan tilt phi0", _num(r.tilt_rad * 1e3, "{:+.3f}"), "mrad"))
    lines.append("")
    lines.append("FBO forces (eqs. 109, 122, 124, 125)")
    lines.append(_row("static unbalance force", _num(r.loads["static"].unbalance_force_N / 1e3, "{:+,.2f}"), "kN"))
    lines.append(_row("dynamic unbalance force", _num(r.loads["dynamic"].unbalance_force_N / 1e3, "{:+,.2f}"), "kN"))
    lines.append(_row("gyroscopic moment", _num(r.gyroscopic_moment_Nm / 1e3, "{:+,.2f}"), "kN m"))
    lines.append(_row("shaft-bending force", _num(r.shaft_bending_force_N / 1e3, "{:+,.2f}"), "kN"))
    lines.append("")
    lines.append(f"  {'Structure loads [kN] (signed)':<44} {'static':>14} {'dynamic':>12}")
    for key, label in (("bearing_front_N", "front bearing (eq. 128)"), ("bearing_rear_N", "rear bearing (eq. 129)"),
                       ("mount_front_N", "front mount (eq. 134)"), ("mount_rear_N", "rear mount (eq. 135)")):
        s, d = getattr(r.loads["static"], key), getattr(r.loads["dynamic"], key)
        lines.append(f"  {label:<44} {s / 1e3:>+14,.2f} {d / 1e3:>+12,.2f}")
    lines.append("")
    lines.append(f"  {'Shaft strength at the front bearing':<44} {'static':>14} {'dynamic':>12}")
    for key, label, f, unit in (("front_bearing_moment_Nm", "bending moment", 1e-3, "kN m"),
                                ("shaft_a_von_mises_Pa", "part A von Mises", 1e-6, "MPa"),
                                ("shaft_b_von_mises_Pa", "part B von Mises", 1e-6, "MPa")):
        s, d = getattr(r.shaft_stress["static"], key), getattr(r.shaft_stress["dynamic"], key)
        sign = "+" if unit == "kN m" else ""
        title = f"{label} [{unit}]"
        lines.append(f"  {title:<44} {s * f:>{sign}14,.1f} {d * f:>{sign}12,.1f}")
    return "\n".join(lines)


def fe_analysis_report(result, design=None) -> str:
    """The ``sizer analyze --model fe`` table; ``design``: (the --design file, the layout's design,
    the design analysed) when the analysis is of a sized design, listed against the layout's."""
    r = result
    mesh = r.mesh
    elems = " + ".join(f"{n} {k}" for k, n in mesh["elements"].items())
    lines = [f"{r.architecture}: fan blade-off analysis (FE rotor: {mesh['element']} elements, {elems}; "
             f"{mesh['nodes']} nodes)", ""]
    if design is not None:
        source, layout, analysed = design
        lines.append(f"Design: the design of {source} (the layout's value where the file gives none)")
        lines.append(f"  {'variable':<34} {'unit':>6} {'layout':>10} {'design':>10}")
        for key, base in layout.items():
            unit, factor = quantity_unit(key)
            value = float(analysed[key])
            mark = "" if abs(value - base) <= 1e-12 * max(1.0, abs(base)) else "  *"
            lines.append(f"  {quantity_label(key):<34} {unit:>6} {base * factor:>10,.2f} "
                         f"{value * factor:>10,.2f}{mark}")
        lines.append("  (* the design differs from the layout)")
        lines.append("")
    lines += _operating_point(r, ("unbalance force m eps omega^2", _num(r.unbalance_force_N / 1e3, "{:,.2f}"), "kN"))
    lines.append("")
    lines.append(f"Synchronous critical speeds up to {r.ceiling_rad_s:,.1f} rad/s "
                 f"({r.ceiling_rad_s / r.operating_speed_rad_s:.1f} x redline)")
    for c in r.critical_speeds:
        lines.append(_row(f"{c.whirl} {c.index}", _num(c.speed_rad_s),
                          f"rad/s  ({rpm(c.speed_rad_s):,.0f} rpm, {c.fraction_of_operating:.3f} x redline)"))
    if not r.critical_speeds:
        lines.append(_row("none below the ceiling", "", ""))
    lines.append("")
    lines.append("Unbalance response at the FBO speed (real part: the instant the unbalance points along +x)")
    lines.append(_row("fan displacement", _num(r.displacement_m * 1e3, "{:+.3f}"), "mm"))
    lines.append(_row("fan orbit |r|", _num(r.orbit_m * 1e3, "{:.3f}"), "mm"))
    lines.append(_row("fan tilt", _num(r.tilt_rad * 1e3, "{:+.3f}"), "mrad"))
    lines.append("")
    lines.append(f"  {'Bearings':<24} {'z [m]':>8} {'k [MN/m]':>10} {'c [kN s/m]':>11} {'|x| [mm]':>10} "
                 f"{'|F| [kN]':>10} {'k Re x [kN]':>12}")
    for b in r.bearings.values():
        lines.append(f"  {b.name:<24} {b.z_m:>8.3f} {b.stiffness_N_per_m / 1e6:>10.2f} "
                     f"{b.damping_Ns_per_m / 1e3:>11.2f} "
                     f"{b.deflection_m * 1e3:>10.3f} {b.force_N / 1e3:>10.2f} {b.spring_force_N / 1e3:>+12.2f}")
    lines.append("")
    lines.append(f"  {'Engine mounts [kN]':<24} {'z [m]':>8} {'static':>10} {'rotating':>11} {'peak':>10}")
    for m in r.mounts.values():
        lines.append(f"  {m.name:<24} {m.z_m:>8.3f} {m.static_N / 1e3:>+10.2f} {m.rotating_N / 1e3:>11.2f} "
                     f"{m.peak_N / 1e3:>10.2f}")
    lines.append("  (peak = |static| + |rotating|: the largest load over one revolution)")
    lines.append("")
    lines.append(f"  {'Shaft strength':<24} {'max |M|':>10} {'max |V|':>10} {'max von Mises':>14} {'at z':>8}")
    lines.append(f"  {'':<24} {'[kN m]':>10} {'[kN]':>10} {'[MPa]':>14} {'[m]':>8}")
    for s in r.stress.values():
        lines.append(f"  {s.name:<24} {s.max_bending_moment_Nm / 1e3:>10.2f} {s.max_shear_N / 1e3:>10.2f} "
                     f"{s.max_von_mises_Pa / 1e6:>14.1f} {s.at_m:>8.3f}")
    lines.append(f"  (von Mises with the LP torque of {r.rotor.lp_shaft_torque_Nm / 1e3:.1f} kN m)")
    lines += _fe_damping_lines(r)
    return "\n".join(lines)


def _fe_damping_lines(r) -> list:
    """Damped criticals, the criticals crossed in the run-down (API 684), the windmill band's
    maxima and the intact-state criticals of an FE analysis."""
    lines = []
    if r.damped_criticals:
        lines += ["", f"  {'Damped synchronous criticals':<30} {'undamped':>10} {'damped':>10} {'zeta':>8} "
                      f"{'log dec':>8}",
                  f"  {'':<30} {'[rad/s]':>10} {'[rad/s]':>10} {'[-]':>8} {'[-]':>8}"]
        for c in r.damped_criticals:
            if c.speed_rad_s is None:
                what = "overdamped" if c.status == "overdamped" else "NOT TRACKED"
                lines.append(f"  {c.whirl + ' ' + str(c.index):<30} {c.undamped_speed_rad_s:>10.2f} {what:>10}"
                             + (f"  ({c.note})" if c.status != "overdamped" and c.note else ""))
                continue
            lines.append(f"  {c.whirl + ' ' + str(c.index):<30} {c.undamped_speed_rad_s:>10.2f} {c.speed_rad_s:>10.2f} "
                         f"{c.damping_ratio:>8.4f} {c.log_decrement:>8.4f}")
    if r.crossed_criticals:
        lines += ["", "  Forward criticals in the windmill band or crossed in the run-down, API 617 4.8.2.10:",
                  f"  {'critical':<12} {'where':<16} {'peak N_c':>9} {'zeta':>7} {'AF':>8} {'side':>6} "
                  f"{'required':>9} {'actual':>8}  verdict"]
        for c in r.crossed_criticals:
            af = "undamped" if c.amplification_factor is None and not c.damping_ratio else (
                "-" if c.amplification_factor is None else f"{c.amplification_factor:.1f}")
            actual = "-" if c.actual_margin is None else f"{100 * c.actual_margin:.1f} %"
            verdict = {True: "meets", False: "MISSES", None: "-"}[c.meets_api684]
            lines.append(f"  {'forward ' + str(c.index):<12} {c.where:<16} {c.peak_speed_rad_s:>9.2f} "
                         f"{c.damping_ratio or 0.0:>7.4f} {af:>8} {c.side:>6} {100 * c.required_margin:>7.1f} % "
                         f"{actual:>8}  {verdict}")
        lines.append("  (N_c and AF: peak and half-power amplification of the damped fan orbit; margins as fractions "
                     "of the band edge on that side, negative inside the band; API caps them at 16 % below, "
                     "26 % above)")
    if r.windmill is not None:
        lo, hi = r.windmill.band_rad_s
        found = f"{r.windmill.speeds_rad_s.size} speeds"
        if r.windmill.refined:
            found += f", {r.windmill.refined} local maxima refined"
        lines += ["", f"  Windmill band {lo:g}-{hi:g} rad/s: largest damped response ({found})"]
        if r.windmill.unbounded_at_rad_s is not None:
            lines.append("  UNBOUNDED: an undamped forward critical at "
                         f"{r.windmill.unbounded_at_rad_s:.2f} rad/s lies in "
                         "the band (no damper); every windmilling load is resonant there")
        for key, (value, speed) in r.windmill.maxima.items():
            if not np.isfinite(value):
                continue
            unit, factor = quantity_unit(key)
            shown = value * factor
            lines.append(f"  {quantity_label(key):<30} {shown:>12,.2f} {unit:<5} at {speed:7.1f} rad/s")
    if r.intact_critical_speeds:
        lines += ["", "  Intact front support (before the fuse): synchronous criticals"]
        for c in r.intact_critical_speeds:
            lines.append(_row(f"{c.whirl} {c.index}", _num(c.speed_rad_s),
                              f"rad/s  ({rpm(c.speed_rad_s):,.0f} rpm, {c.fraction_of_operating:.3f} x redline)"))
    lines += flag_lines(r.flags(), indent="  ")
    return lines
