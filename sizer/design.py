"""The design variables: one registry for their names, units, default bounds and effect.

A layout's design variables follow from its rotor: every shaft segment has an outer
radius and a wall thickness, every bearing a support stiffness and a damper
coefficient, and a segment may name its length as a variable. The two-part NSA
layouts keep the seven names of the thesis model::

    shaft_a_outer_radius_m, shaft_a_wall_m, shaft_b_outer_radius_m, shaft_b_wall_m,
    bearing_rear_stiffness_N_per_m, bearing_front_stiffness_N_per_m, bearing_span_m

and gain ``bearing_<name>_damping_Ns_per_m`` (frozen unless a constraint set gives it
bounds). Each :class:`DesignVariable` knows how to read its value from a
:class:`~sizer.model.fe.rotor.RotorModel` and how to set it, so the FE model, the reduced
model, the NLP, the checks and the reports all go through :func:`apply_design`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import Any

from .units import display

KINDS = ("outer_radius", "wall", "length", "stiffness", "damping")
#: SI unit of each kind
KIND_UNITS = {"outer_radius": "m", "wall": "m", "length": "m", "stiffness": "N/m", "damping": "N s/m"}

#: What a design-variable name may look like (constraint files are checked against it
#: before the layout is known, then against the layout's own variables).
NAME_PATTERN = re.compile(r"^(?:[a-z][a-z0-9_]*_(?:outer_radius|wall|length)_m|bearing_[a-z][a-z0-9_]*_stiffness_N_per_m|"
                          r"bearing_[a-z][a-z0-9_]*_damping_Ns_per_m|bearing_span_m)$")


@dataclass(frozen=True)
class DefaultBounds:
    """Default bounds: absolute SI values, or multiples of the layout value if ``relative``."""

    lower: float
    upper: float
    relative: bool
    why: str


@dataclass(frozen=True)
class DesignVariable:
    """One design variable.

    name : as in constraint files and JSON (``shaft_a_outer_radius_m``)
    kind : "outer_radius" | "wall" | "length" | "stiffness" | "damping"
    target : the segment or bearing it sizes
    unit : SI unit; ``display_unit`` and ``display_factor`` for reports
    default_frozen : kept at the layout value unless a constraint set gives bounds
    scale : order of magnitude used to scale the NLP variable when the layout value is 0
    """

    name: str
    kind: str
    target: str
    description: str
    bounds: DefaultBounds
    default_frozen: bool = False
    scale: float = 1.0

    @property
    def unit(self) -> str:
        return KIND_UNITS[self.kind]

    @property
    def display_unit(self) -> str:
        return display(1.0, self.unit)[1]

    @property
    def display_factor(self) -> float:
        return display(1.0, self.unit)[0]

    def get(self, rotor) -> Any:
        """The variable's value in ``rotor`` (a RotorModel) [SI]."""
        if self.kind in ("stiffness", "damping"):
            b = rotor.bearing(self.target)
            return b.stiffness_N_per_m if self.kind == "stiffness" else b.damping_Ns_per_m
        s = rotor.segment(self.target)
        if self.kind == "outer_radius":
            return s.outer_radius_m
        if self.kind == "wall":
            return s.outer_radius_m - s.inner_radius_m
        return s.length_m


# The seven variables of the thesis model, with the bounds and reasons of the first release.
NSA_BOUNDS = {
    "shaft_a_outer_radius_m": (DefaultBounds(
        0.030, 0.080, False, "the LP shaft runs inside the HP spool: 60-160 mm diameter covers narrow-body LP "
        "shafts"), "part A (between the bearings) outer radius"),
    "shaft_a_wall_m": (DefaultBounds(
        0.004, 0.030, False, "4 mm minimum gauge for a forged, bored shaft; the bore may close (inner radius >= "
        "0)"), "part A wall thickness"),
    "shaft_b_outer_radius_m": (DefaultBounds(
        0.100, 0.250, False, "fan shaft and cone: from the bearing bore (about 200 mm diameter) to half the hub "
        "diameter"), "part B (overhang, fan shaft) outer radius"),
    "shaft_b_wall_m": (DefaultBounds(0.006, 0.040, False, "6 mm minimum gauge for a titanium fan shaft"),
                       "part B wall thickness"),
    "bearing_rear_stiffness_N_per_m": (DefaultBounds(
        2e7, 1e9, False, "from a soft squeeze-film support (2e7) to a stiff rolling-element housing (1e9)"),
        "rear bearing support stiffness"),
    "bearing_front_stiffness_N_per_m": (DefaultBounds(
        2e7, 1e9, False, "residual post-fuse support: from a soft catcher (2e7) to an intact housing (1e9)"),
        "front bearing support stiffness after the fuse"),
    "bearing_span_m": (DefaultBounds(
        0.8, 1.2, True, "the core length fixes the span to within about +-20 % of the layout's"),
        "rear-to-front bearing span"),
}

GENERIC_BOUNDS = {
    "outer_radius": DefaultBounds(0.6, 1.5, True, "-40 % to +50 % of the layout's radius: the spool and bore "
                                  "envelopes around it"),
    "wall": DefaultBounds(0.4, 3.0, True, "0.4 to 3 times the layout's wall; the minimum gauge is a constraint "
                          "([strength] min_wall_m)"),
    "length": DefaultBounds(0.8, 1.2, True, "the core and turbine lengths fix each span to within about +-20 %"),
    "stiffness": DefaultBounds(2e7, 1e9, False, "from a soft squeeze-film support (2e7) to a stiff "
                               "rolling-element housing (1e9)"),
    "damping": DefaultBounds(0.0, 5e5, False, "squeeze-film dampers of this size give 1e4 to 5e5 N s/m "
                             "(Vance, Rotordynamics of Turbomachinery, ch. 6); frozen unless bounded"),
}


def _variable(name, kind, target, description, length_name=None) -> DesignVariable:
    if name in NSA_BOUNDS:
        bounds, description = NSA_BOUNDS[name]
    else:
        bounds = GENERIC_BOUNDS[kind]
    scale = {"damping": 1e5}.get(kind, 1.0)
    return DesignVariable(name, kind, target, description, bounds, default_frozen=kind == "damping", scale=scale)


def variables_for(rotor, length_variables: dict | None = None) -> tuple:
    """The design variables of a rotor, in a fixed order.

    Parameters
    ----------
    rotor : RotorModel
    length_variables : segment name -> variable name for the segments whose length is a
        design variable (``{"shaft_a": "bearing_span_m"}`` for the NSA layouts)

    Order: per segment outer radius and wall, then the bearing stiffnesses (layout
    order), then the lengths, then the dampers. For the NSA layouts this is the order
    of the thesis model: a radius, a wall, b radius, b wall, rear, front, span.
    """
    length_variables = length_variables or {}
    out = []
    for s in rotor.segments:
        out.append(_variable(f"{s.name}_outer_radius_m", "outer_radius", s.name, f"{s.name} outer radius"))
        out.append(_variable(f"{s.name}_wall_m", "wall", s.name, f"{s.name} wall thickness"))
    for b in rotor.bearings:
        out.append(_variable(f"bearing_{b.name}_stiffness_N_per_m", "stiffness", b.name,
                             f"{b.name} bearing support stiffness"))
    for seg, name in length_variables.items():
        out.append(_variable(name, "length", seg, f"{seg} length"))
    for b in rotor.bearings:
        out.append(_variable(f"bearing_{b.name}_damping_Ns_per_m", "damping", b.name,
                             f"{b.name} bearing damper coefficient"))
    return tuple(out)


def design_of(rotor, variables) -> dict:
    """{name: value} of every variable in ``rotor`` [SI]."""
    return {v.name: v.get(rotor) for v in variables}


def apply_design(rotor, variables, values: dict):
    """``rotor`` with the variables in ``values`` set (floats or CasADi symbols).

    A wall is applied after its segment's outer radius: inner = outer - wall.
    """
    by_target: dict = {}
    for v in variables:
        if v.name in values:
            by_target.setdefault(v.target, {})[v.kind] = values[v.name]
    segments = []
    for s in rotor.segments:
        change = by_target.get(s.name)
        if not change:
            segments.append(s)
            continue
        outer = change.get("outer_radius", s.outer_radius_m)
        wall = change.get("wall", s.outer_radius_m - s.inner_radius_m)
        segments.append(replace(s, outer_radius_m=outer, inner_radius_m=outer - wall,
                                length_m=change.get("length", s.length_m)))
    bearings = []
    for b in rotor.bearings:
        change = by_target.get(b.name)
        if not change:
            bearings.append(b)
            continue
        bearings.append(replace(b, stiffness_N_per_m=change.get("stiffness", b.stiffness_N_per_m),
                                damping_Ns_per_m=change.get("damping", b.damping_Ns_per_m)))
    return replace(rotor, segments=tuple(segments), bearings=tuple(bearings))


def derived_geometry(rotor) -> dict:
    """Inner radii of every segment (reported beside the design) [m]."""
    return {f"{s.name}_inner_radius_m": s.inner_radius_m for s in rotor.segments}
