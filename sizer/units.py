"""Unit conversions for readable output; SI is used everywhere inside."""

import math

RAD_S_TO_RPM = 60.0 / (2.0 * math.pi)


def rpm(omega_rad_s: float) -> float:
    return omega_rad_s * RAD_S_TO_RPM


#: How each SI unit is shown to a reader: (display unit, factor applied to the SI value)
DISPLAY = {
    "N": ("kN", 1e-3),
    "N m": ("kN m", 1e-3),
    "Pa": ("MPa", 1e-6),
    "m": ("mm", 1e3),
    "rad": ("mrad", 1e3),
    "kg": ("kg", 1.0),
    "rad/s": ("rad/s", 1.0),
    "N/m": ("MN/m", 1e-6),
    "N s/m": ("kN s/m", 1e-3),
    "-": ("-", 1.0),
    "%": ("%", 1.0),
}


def display_ratio(value: float, numerator_unit: str, denominator_unit: str) -> tuple[float, str]:
    """A ratio such as d objective / d limit in display units, e.g. N/m -> kN/mm."""
    num, num_unit = display(1.0, numerator_unit)
    den, den_unit = display(1.0, denominator_unit)
    return value * num / den, f"{num_unit}/{den_unit}"


def display(value: float, unit: str) -> tuple[float, str]:
    """Value and unit as a reader wants them (kN, kN m, MPa, mm, mrad, MN/m)."""
    shown, factor = DISPLAY.get(unit, (unit, 1.0))
    return value * factor, shown
