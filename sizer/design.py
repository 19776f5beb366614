"""The design variables, each kind declared once: its name grammar, units, default bounds and effect.

A layout's design variables follow from its rotor (:mod:`sizer.inputs.rotor`): every shaft
segment has an outer radius and a wall thickness, every bearing a support stiffness and a
damper coefficient, and a segment may name its length as a variable. One grammar names them
in layouts, constraint files (``[design.<variable>]``), ``--set``, JSON and reports::

    <segment>_outer_radius_m          <segment>_wall_m
    bearing_<bearing>_stiffness_N_per_m   bearing_<bearing>_damping_Ns_per_m
    <name>_m                          a segment's length, named by its ``length_variable``
    mount_<mount>_stiffness_N_per_m   an engine mount's, on the coupled engine (``[structure]``)
    housing_<bearing>_stiffness_N_per_m   a bearing housing's in series, on the coupled engine

The two-part NSA layouts keep the seven names of the thesis model (:data:`NSA_BOUNDS`)::

    shaft_a_outer_radius_m, shaft_a_wall_m, shaft_b_outer_radius_m, shaft_b_wall_m,
    bearing_rear_stiffness_N_per_m, bearing_front_stiffness_N_per_m, bearing_span_m

and gain ``bearing_<name>_damping_Ns_per_m`` (frozen unless a constraint set gives it
bounds). Everything else derives from :data:`KINDS` and :data:`NSA_BOUNDS`: the constraint
schema's name patterns and bound checks, the units, the layout values
(:meth:`DesignVariable.get`), :func:`apply_design` on the FE rotor and
:func:`with_reduced_design` on the reduced model's parameters.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import Any

_ID = r"[a-z][a-z0-9_]*"


@dataclass(frozen=True)
class DefaultBounds:
    """Default bounds: absolute SI values, or multiples of the layout value if ``relative``."""

    lower: float
    upper: float
    relative: bool
    why: str


@dataclass(frozen=True)
class VariableKind:
    """One kind of design variable.

    element : "segment", "bearing", "mount" or "housing" (the coupled engine's), the list of the rotor
        the variable sizes an entry of
    grammar : how a name is written (shown in errors and the README)
    pattern : the names of this kind (group ``target``: the segment or bearing, if in the name)
    unit, display_unit : SI and as reports show it (:data:`sizer.units.DISPLAY`)
    quantity : class of :data:`sizer._schema.QUANTITY_RANGES` that a bound is range-checked against
    field : the field of the rotor entry it sets; a wall sets the bore, inner = outer - wall
    reduced_field : the reduced (thesis) model's parameter it sets ("{target}" filled in), or
        None when the reduced model has none (a damper)
    bounds : default bounds with their reason
    default_frozen : kept at the layout value unless a constraint set gives bounds
    zero_allowed : a bound of 0 is meaningful (no damper)
    scale : order of magnitude of the NLP variable when the layout value is 0
    """

    name: str
    element: str
    grammar: str
    pattern: re.Pattern
    unit: str
    display_unit: str
    quantity: str
    field: str
    reduced_field: str | None
    bounds: DefaultBounds
    describe: str
    default_frozen: bool = False
    zero_allowed: bool = False
    scale: float = 1.0

    def variable_name(self, target: str) -> str:
        """The name of this kind of variable of segment or bearing ``target`` (not for lengths,
        which the layout names)."""
        return self.grammar.replace("<segment>", target).replace("<bearing>", target).replace("<mount>", target)


#: Every kind of design variable, in the order of :func:`variables_for` (names are matched in
#: :data:`MATCH_ORDER`: the length grammar takes what the others leave).
KINDS = {k.name: k for k in (
    VariableKind("outer_radius", "segment", "<segment>_outer_radius_m",
                 re.compile(rf"^(?P<target>{_ID})_outer_radius_m$"), "m", "mm", "radius", "outer_radius_m",
                 "{target}_outer_radius_m",
                 DefaultBounds(0.6, 1.5, True, "-40 % to +50 % of the layout's radius: the spool and bore envelopes "
                               "around it"), "{target} outer radius"),
    VariableKind("wall", "segment", "<segment>_wall_m", re.compile(rf"^(?P<target>{_ID})_wall_m$"), "m", "mm",
                 "clearance", "inner_radius_m", "{target}_inner_radius_m",
                 DefaultBounds(0.4, 3.0, True, "0.4 to 3 times the layout's wall; the minimum gauge is a constraint "
                               "([strength] min_wall_m)"), "{target} wall thickness"),
    VariableKind("stiffness", "bearing", "bearing_<bearing>_stiffness_N_per_m",
                 re.compile(rf"^bearing_(?P<target>{_ID})_stiffness_N_per_m$"), "N/m", "MN/m", "stiffness",
                 "stiffness_N_per_m", "bearing_{target}_stiffness_N_per_m",
                 DefaultBounds(2e7, 1e9, False, "from a soft squeeze-film support (2e7) to a stiff rolling-element "
                               "housing (1e9)"), "{target} bearing support stiffness"),
    VariableKind("length", "segment", "<name>_m",
                 re.compile(rf"^(?!{_ID}_(?:outer_radius|inner_radius|wall)_m$){_ID}_m$"), "m", "mm", "length",
                 "length_m", "span_m",   # the reduced model's one length: part A, the bearing span
                 DefaultBounds(0.8, 1.2, True, "the core and turbine lengths fix each span to within about +-20 %"),
                 "{target} length"),
    VariableKind("damping", "bearing", "bearing_<bearing>_damping_Ns_per_m",
                 re.compile(rf"^bearing_(?P<target>{_ID})_damping_Ns_per_m$"), "N s/m", "kN s/m", "damping",
                 "damping_Ns_per_m", None,
                 DefaultBounds(0.0, 5e5, False, "squeeze-film dampers of this size give 1e4 to 5e5 N s/m (Vance, "
                               "Rotordynamics of Turbomachinery, ch. 6); frozen unless bounded"),
                 "{target} bearing damper coefficient", default_frozen=True, zero_allowed=True, scale=1e5),
    VariableKind("mount_stiffness", "mount", "mount_<mount>_stiffness_N_per_m",
                 re.compile(rf"^mount_(?P<target>{_ID})_stiffness_N_per_m$"), "N/m", "MN/m", "mount_stiffness",
                 "stiffness_N_per_m", None,
                 DefaultBounds(0.5, 2.0, True, "half to twice the layout's mount: the engine-on-pylon modes move by "
                               "1/sqrt(2) to sqrt(2) in frequency, within the 4-20 Hz of wing-mounted turbofans"),
                 "{target} engine-mount stiffness (x = y)"),
    VariableKind("mount_stiffness_x", "mount", "mount_<mount>_stiffness_x_N_per_m",
                 re.compile(rf"^mount_(?P<target>{_ID})_stiffness_x_N_per_m$"), "N/m", "MN/m", "mount_stiffness",
                 "stiffness_N_per_m", None,
                 DefaultBounds(0.5, 2.0, True, "half to twice the layout's lateral (x) mount stiffness: the lateral "
                               "engine-on-pylon modes move by 1/sqrt(2) to sqrt(2) in frequency, within the 4-20 Hz "
                               "of wing-mounted turbofans"),
                 "{target} engine-mount lateral stiffness kxx"),
    VariableKind("mount_stiffness_y", "mount", "mount_<mount>_stiffness_y_N_per_m",
                 re.compile(rf"^mount_(?P<target>{_ID})_stiffness_y_N_per_m$"), "N/m", "MN/m", "mount_stiffness",
                 "stiffness_y_N_per_m", None,
                 DefaultBounds(0.5, 2.0, True, "half to twice the layout's vertical (y) mount stiffness: the "
                               "vertical links carry weight and thrust and are drawn separately from the lateral "
                               "ones, so each direction is sized on its own within the same frequency range"),
                 "{target} engine-mount vertical stiffness kyy"),
    VariableKind("housing_stiffness", "housing", "housing_<bearing>_stiffness_N_per_m",
                 re.compile(rf"^housing_(?P<target>{_ID})_stiffness_N_per_m$"), "N/m", "MN/m", "mount_stiffness",
                 "stiffness_N_per_m", None,
                 DefaultBounds(0.5, 2.0, True, "half to twice the layout's housing: a squirrel cage or casing ring "
                               "redrawn within its envelope"),
                 "{target} bearing housing stiffness (x = y; given per direction: kxx, kyy keeps its ratio)"),
)}
#: the variable kinds of the engine around the rotor (the coupled engine's mounts and housings)
ENGINE_KINDS = ("mount_stiffness", "mount_stiffness_x", "mount_stiffness_y", "housing_stiffness")
#: the order names are matched in: the bearing kinds (whose names end in ..._per_m) first, the
#: catch-all length grammar last
MATCH_ORDER = ("damping", "stiffness", "mount_stiffness", "mount_stiffness_x", "mount_stiffness_y", "housing_stiffness",
               "outer_radius", "wall", "length")


def kind_of(name: str) -> VariableKind | None:
    """The kind a design-variable name belongs to by the grammar, or None."""
    for key in MATCH_ORDER:
        if KINDS[key].pattern.match(name):
            return KINDS[key]
    return None


def _any_name_pattern() -> re.Pattern:
    body = "|".join(KINDS[k].pattern.pattern[1:-1] for k in MATCH_ORDER).replace("?P<target>", "")
    return re.compile(f"^(?:{body})$")


#: What a design-variable name may look like (constraint files are checked against it before
#: the layout is known, then against the layout's own variables).
NAME_PATTERN = _any_name_pattern()


def unit_of(name: str) -> str:
    """SI unit of a design variable (or of a segment's derived ``<segment>_inner_radius_m``)."""
    kind = kind_of(name)
    return kind.unit if kind is not None else "m"


def design_quantity(name: str) -> str:
    """The quantity class of a design variable's bounds (``length`` for a name of no kind)."""
    kind = kind_of(name)
    return kind.quantity if kind is not None else "length"


@dataclass(frozen=True)
class DesignVariable:
    """One design variable.

    name : as in constraint files and JSON (``shaft_a_outer_radius_m``)
    kind : a key of :data:`KINDS`: "outer_radius" | "wall" | "length" | "stiffness" | "damping"
    target : the segment or bearing it sizes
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
    def declaration(self) -> VariableKind:
        return KINDS[self.kind]

    @property
    def unit(self) -> str:
        return KINDS[self.kind].unit

    @property
    def quantity(self) -> str:
        return KINDS[self.kind].quantity

    def get(self, rotor) -> Any:
        """The variable's value in ``rotor`` (a RotorModel) [SI]."""
        kind = KINDS[self.kind]
        if kind.element == "mount":
            return getattr(rotor.casing.mount(self.target), kind.field)
        if kind.element == "housing":
            return rotor.casing.housing(self.target).stiffness_N_per_m
        entry = rotor.bearing(self.target) if kind.element == "bearing" else rotor.segment(self.target)
        if self.kind == "wall":
            return entry.outer_radius_m - entry.inner_radius_m
        return getattr(entry, kind.field)


#: The seven variables of the thesis model: their default bounds (they take the place of the
#: kind's, for any layout with these names) and descriptions. The order is the reduced model's.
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
#: the thesis model's variables, in its order
THESIS_VARIABLES = tuple(NSA_BOUNDS)
#: the segment whose length ``bearing_span_m`` is in the two-part form
NSA_LENGTH_VARIABLES = {"shaft_a": "bearing_span_m"}


def _variable(name, kind, target) -> DesignVariable:
    declared = KINDS[kind]
    if name in NSA_BOUNDS:
        bounds, description = NSA_BOUNDS[name]
    else:
        bounds, description = declared.bounds, declared.describe.format(target=target)
    return DesignVariable(name, kind, target, description, bounds, default_frozen=declared.default_frozen,
                          scale=declared.scale)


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
        out += [_variable(KINDS[k].variable_name(s.name), k, s.name) for k in ("outer_radius", "wall")]
    out += [_variable(KINDS["stiffness"].variable_name(b.name), "stiffness", b.name) for b in rotor.bearings]
    out += [_variable(name, "length", seg) for seg, name in length_variables.items()]
    out += [_variable(KINDS["damping"].variable_name(b.name), "damping", b.name) for b in rotor.bearings]
    if getattr(rotor, "casing", None) is not None:     # on the coupled engine: the mounts are sized too
        for m in rotor.casing.mounts:       # one stiffness, or (given per direction) one per direction
            kinds = (("mount_stiffness",) if m.stiffness_y_N_per_m is None
                     else ("mount_stiffness_x", "mount_stiffness_y"))
            out += [_variable(KINDS[k].variable_name(m.name), k, m.name) for k in kinds]
        out += [_variable(KINDS["housing_stiffness"].variable_name(h.bearing), "housing_stiffness", h.bearing)
                for h in rotor.casing.housings]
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
            by_target.setdefault((KINDS[v.kind].element, v.target), {})[v.kind] = values[v.name]
    segments = []
    for s in rotor.segments:
        change = by_target.get(("segment", s.name))
        if not change:
            segments.append(s)
            continue
        outer = change.get("outer_radius", s.outer_radius_m)
        wall = change.get("wall", s.outer_radius_m - s.inner_radius_m)
        segments.append(replace(s, outer_radius_m=outer, inner_radius_m=outer - wall,
                                length_m=change.get("length", s.length_m)))
    bearings = []
    for b in rotor.bearings:
        change = by_target.get(("bearing", b.name))
        if not change:
            bearings.append(b)
            continue
        bearings.append(replace(b, **{KINDS[k].field: value for k, value in change.items()}))
    changed = {"segments": tuple(segments), "bearings": tuple(bearings)}
    if getattr(rotor, "casing", None) is not None:
        mounts = []
        for m in rotor.casing.mounts:
            change = by_target.get(("mount", m.name), {})
            fields = {KINDS[k].field: v for k, v in change.items()}
            mounts.append(replace(m, **fields) if fields else m)
        mounts = tuple(mounts)
        housings = []
        for h in rotor.casing.housings:
            k = by_target.get(("housing", h.bearing), {}).get("housing_stiffness")
            if k is None:
                housings.append(h)
            elif h.stiffness_y_N_per_m is None:
                housings.append(replace(h, stiffness_N_per_m=k))
            else:       # given per direction: the variable is kxx, kyy keeps its ratio to it
                housings.append(replace(h, stiffness_N_per_m=k, stiffness_y_N_per_m=h.stiffness_y_N_per_m * k
                                        / h.stiffness_N_per_m))
        housings = tuple(housings)
        changed["casing"] = replace(rotor.casing, mounts=mounts, housings=housings)
    return replace(rotor, **changed)


def derived_geometry(rotor) -> dict:
    """Inner radii of every segment (reported beside the design) [m]."""
    return {f"{s.name}_inner_radius_m": s.inner_radius_m for s in rotor.segments}


def _thesis_targets() -> dict:
    """name -> (kind, target) of the thesis variables, by the grammar."""
    out = {}
    for name in THESIS_VARIABLES:
        kind = kind_of(name)
        target = next((seg for seg, var in NSA_LENGTH_VARIABLES.items() if var == name), None)
        out[name] = (kind, target if target is not None else kind.pattern.match(name).group("target"))
    return out


#: the reduced model's RotorParameters field each thesis variable sets (a wall: the bore)
REDUCED_FIELDS = {name: kind.reduced_field.format(target=target) for name, (kind, target) in _thesis_targets().items()}


def with_reduced_design(params, design: dict):
    """The reduced model's parameters (:class:`~sizer.model.RotorParameters`) with the thesis
    variables of ``design`` substituted [SI]: inner radius = outer radius - wall."""
    changes = {}
    for name, (kind, target) in _thesis_targets().items():
        if kind.name == "wall":
            changes[REDUCED_FIELDS[name]] = design[KINDS["outer_radius"].variable_name(target)] - design[name]
        else:
            changes[REDUCED_FIELDS[name]] = design[name]
    return replace(params, **changes)

