"""Readable text tables for the terminal (kN, kN m, rad/s and rpm)."""

from __future__ import annotations

from ..units import rpm


def _row(label, value, unit, width=44):
    return f"  {label:<{width}} {value:>14} {unit}"


def _num(x, fmt="{:,.2f}"):
    return "n/a" if x is None else fmt.format(x)


def analysis_report(result) -> str:
    """The ``sizer analyze`` table."""
    r = result
    lines = [f"{r.architecture}: fan blade-off analysis ({r.convention} convention)", ""]
    lines.append("Operating point")
    lines.append(_row("FBO speed (redline)", _num(r.operating_speed_rad_s), f"rad/s  ({rpm(r.operating_speed_rad_s):,.0f} rpm)"))
    lines.append(_row("fan mass after the loss", _num(r.fan_mass_kg, "{:,.3f}"), "kg"))
    lines.append(_row("fan Jp / Jt", f"{r.fan_polar_inertia_kg_m2:.4f} / {r.fan_transverse_inertia_kg_m2:.4f}", "kg m^2"))
    lines.append(_row("eccentricity", _num(r.eccentricity_m * 1e3, "{:.3f}"), "mm"))
    lines.append(_row("LP-shaft mass", _num(r.shaft_mass_kg, "{:.2f}"), "kg"))
    lines.append("")
    lines.append("Stiffness (eq. 78)")
    lines.append(_row("k1", _num(r.k1_N_per_m / 1e6, "{:.3f}"), "MN/m"))
    lines.append(_row("k2", _num(r.k2_N_per_rad / 1e6, "{:.3f}"), "MN/rad"))
    lines.append(_row("k3", _num(r.k3_Nm_per_rad / 1e6, "{:.3f}"), "MN m/rad"))
    lines.append("")
    lines.append("Critical speeds (eq. 116; backward: lambda = -omega)")
    for i, wc in enumerate(r.critical_speeds_rad_s):
        label = "forward critical speed" + (f" {i + 1}" if len(r.critical_speeds_rad_s) > 1 else "")
        lines.append(_row(label, _num(wc), f"rad/s  ({rpm(wc):,.0f} rpm, {wc / r.operating_speed_rad_s:.3f} x operating)"))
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
