"""The seven design variables of ``sizer size``, their default bounds and scaling."""

from __future__ import annotations

from dataclasses import dataclass

from ..constraints import DESIGN_VARIABLES, ConstraintSet


@dataclass(frozen=True)
class VariableSpec:
    """A design variable; bounds are absolute SI values unless ``relative`` (then x layout value)."""

    name: str
    unit: str
    description: str
    lower: float
    upper: float
    relative: bool
    why: str


SPECS = {
    "shaft_a_outer_radius_m": VariableSpec(
        "shaft_a_outer_radius_m", "m", "part A (between the bearings) outer radius", 0.030, 0.080, False,
        "the LP shaft runs inside the HP spool: 60-160 mm diameter covers narrow-body LP shafts"),
    "shaft_a_wall_m": VariableSpec(
        "shaft_a_wall_m", "m", "part A wall thickness", 0.004, 0.030, False,
        "4 mm minimum gauge for a forged, bored shaft; the bore may close (inner radius >= 0)"),
    "shaft_b_outer_radius_m": VariableSpec(
        "shaft_b_outer_radius_m", "m", "part B (overhang, fan shaft) outer radius", 0.100, 0.250, False,
        "fan shaft and cone: from the bearing bore (about 200 mm diameter) to half the hub diameter"),
    "shaft_b_wall_m": VariableSpec(
        "shaft_b_wall_m", "m", "part B wall thickness", 0.006, 0.040, False,
        "6 mm minimum gauge for a titanium fan shaft"),
    "bearing_rear_stiffness_N_per_m": VariableSpec(
        "bearing_rear_stiffness_N_per_m", "N/m", "rear bearing support stiffness", 2e7, 1e9, False,
        "from a soft squeeze-film support (2e7) to a stiff rolling-element housing (1e9)"),
    "bearing_front_stiffness_N_per_m": VariableSpec(
        "bearing_front_stiffness_N_per_m", "N/m", "front bearing support stiffness after the fuse", 2e7, 1e9,
        False, "residual post-fuse support: from a soft catcher (2e7) to an intact housing (1e9)"),
    "bearing_span_m": VariableSpec(
        "bearing_span_m", "m", "rear-to-front bearing span", 0.8, 1.2, True,
        "the core length fixes the span to within about +-20 % of the layout's"),
}

assert tuple(SPECS) == DESIGN_VARIABLES


@dataclass(frozen=True)
class Bounds:
    lower: float
    upper: float
    frozen: bool
    source: str  # "default", "constraint file", "frozen"


def resolve_bounds(baseline: dict, constraints: ConstraintSet) -> dict[str, Bounds]:
    """Bounds per variable: the constraint file's, else the documented defaults.

    Default bounds are widened to include the layout's own value so that the
    starting design is always inside them. A frozen variable is fixed at the
    layout value.
    """
    out = {}
    user = constraints.design
    for name, spec in SPECS.items():
        base = float(baseline[name])
        entry = user.get(name, {})
        if entry.get("frozen"):
            out[name] = Bounds(base, base, True, "frozen")
            continue
        lo, hi = (spec.lower * base, spec.upper * base) if spec.relative else (spec.lower, spec.upper)
        lo, hi = min(lo, base), max(hi, base)
        lo = entry.get("lower", lo)
        hi = entry.get("upper", hi)
        source = "constraint file" if ("lower" in entry or "upper" in entry) else "default"
        if not lo < hi:
            from ..errors import InputError

            key = "lower" if "lower" in entry else "upper"
            raise InputError(constraints.source, f"design.{name}.{key}", entry.get(key),
                             f"gives an empty range [{lo:g}, {hi:g}] with the default other bound")
        out[name] = Bounds(lo, hi, False, source)
    return out
