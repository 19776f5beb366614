"""The canonical rotor of a layout: shaft segments, disks and bearings as lists.

Every layout becomes this form, like ROSS's ``Rotor(shaft_elements, disk_elements,
bearing_elements)``: a ``[rotor]`` table with ``[[rotor.segment]]`` (aft to fore),
``[[rotor.disk]]`` and ``[[rotor.bearing]]`` lists whose disks and bearings sit at stations
``"<segment>.start"`` or ``"<segment>.end"``, and a ``[mounts]`` table of station-tied points.
A layout file may be written in it directly (the explicit form); the two-part NSA form is a
preset that expands into it (:mod:`sizer.inputs.nsa`). :func:`rotor_model` turns it into the
FE model's :class:`~sizer.model.fe.rotor.RotorModel`, whose elements give M, C, K and G
(:class:`~sizer.model.fe.elements.Element`).
"""

from __future__ import annotations

import math
from typing import Mapping

from .._schema import Field, Table, TableList
from .._schema import length_field as _length
from ..design import KINDS
from ..model.fe.elements import THEORIES
from ..model.fe.rotor import Bearing, Disk, MountLayout, Point, RotorModel, Segment
from .checks import IDENT as _IDENT
from .checks import check as _check
from .checks import check_bore as _check_bore
from .structure import coefficient_fields, has_anisotropic_keys, rotor_bearing_coefficients

_POS = dict(positive=True)

#: Poisson's ratio when a layout gives none: steels and titanium alloys are 0.29-0.33.
DEFAULT_POISSON_RATIO = 0.3
#: Segments without an element count: one element per this length, at least 2.
DEFAULT_ELEMENT_LENGTH_M = 0.1
ELEMENT_THEORIES = THEORIES


#: the speeds and the torque of the rotor, in both forms of a layout
SPEED_SCHEMA = {
    "operating_speed_rad_s": Field(unit="rad/s", description="FBO speed (redline N1), omega", quantity="speed",
                                   **_POS),
    "lp_shaft_torque_Nm": Field(unit="N m", nonnegative=True, quantity="torque",
                                description="LP-shaft torque at the FBO speed (shaft strength only)"),
    "idle_speed_rad_s": Field(unit="rad/s", required=False, positive=True, quantity="speed",
                              description="ground-idle N1: the low end of the normal operating range"),
    "windmill_band_rad_s": Field(kind="float_pair", unit="rad/s", positive=True, required=False, quantity="speed",
                                 description="speeds the damaged fan windmills at after the shutdown [lo, hi]"),
    "windmill_speed_rad_s": Field(unit="rad/s", required=False, positive=True, quantity="speed",
                                  description="the windmill speed the run-down ends at (transient)"),
}
ELEMENT_FIELD = Field(kind="str", required=False, default="timoshenko", choices=ELEMENT_THEORIES,
                      description="beam theory of the shaft elements")

_NAME = dict(kind="str")
SEGMENT_SCHEMA = {
    "name": Field(description="segment name (variables are named after it: <name>_outer_radius_m)", **_NAME),
    "length_m": _length("segment length"),
    "inner_radius_m": Field(unit="m", nonnegative=True, description="bore radius; 0 for a solid shaft",
                            quantity="bore"),
    "outer_radius_m": Field(unit="m", description="outer radius", quantity="radius", **_POS),
    "youngs_modulus_Pa": Field(unit="Pa", description="Young's modulus E", quantity="modulus", **_POS),
    "density_kg_per_m3": Field(unit="kg/m^3", description="density rho", quantity="density", **_POS),
    "poisson_ratio": Field(unit="-", required=False, default=DEFAULT_POISSON_RATIO, minimum=0.0, maximum=0.5,
                           exclusive_maximum=True, description="Poisson's ratio nu"),
    "elements": Field(kind="int", required=False, minimum=1, maximum=400,
                      description="FE elements (default: one per 0.1 m, at least 2)"),
    "length_variable": Field(kind="str", required=False,
                             description="name of the design variable for this segment's length (ends in _m)"),
    "carries_torque": Field(kind="bool", required=False, default=True,
                            description="the LP-shaft torque passes through this segment"),
}
DISK_SCHEMA = {
    "name": Field(description="disk name", **_NAME),
    "at": Field(kind="str", description='station: "<segment>.start" or "<segment>.end"'),
    "mass_kg": Field(unit="kg", description="disk mass", quantity="mass", **_POS),
    "polar_inertia_kg_m2": Field(unit="kg m^2", description="Jp", quantity="inertia", **_POS),
    "transverse_inertia_kg_m2": Field(unit="kg m^2", description="Jt", quantity="inertia", **_POS),
}
BEARING_SCHEMA = {
    "name": Field(description="bearing name (variables: bearing_<name>_stiffness_N_per_m)", **_NAME),
    "at": Field(kind="str", description='station: "<segment>.start" or "<segment>.end"'),
    "stiffness_N_per_m": Field(unit="N/m", required=False, quantity="stiffness", **_POS,
                               description="support stiffness (post-fuse for a fused bearing); or kxx and kyy"),
    "damping_Ns_per_m": Field(unit="N s/m", required=False, default=0.0, nonnegative=True, quantity="damping",
                              description="squeeze-film damper c; or cxx and cyy"),
    # per direction (the engine around the rotor, README): kxx, kyy, kxy, kyx, cxx, cyy, cxy, cyx
    **{k: v for k, v in coefficient_fields("stiffness", what="support").items()
       if k not in ("stiffness_N_per_m", "damping_Ns_per_m")},
    "intact_stiffness_N_per_m": Field(unit="N/m", required=False, positive=True, quantity="stiffness",
                                      description="support stiffness before the fuse breaks"),
    "fuse_load_N": Field(unit="N", required=False, positive=True, quantity="force_limit",
                         description="load at which the fuse breaks"),
}
EXPLICIT_ROTOR_SCHEMA = {
    "operating_speed_rad_s": SPEED_SCHEMA["operating_speed_rad_s"],
    "lp_shaft_torque_Nm": SPEED_SCHEMA["lp_shaft_torque_Nm"],
    "idle_speed_rad_s": SPEED_SCHEMA["idle_speed_rad_s"],
    "windmill_band_rad_s": SPEED_SCHEMA["windmill_band_rad_s"],
    "windmill_speed_rad_s": SPEED_SCHEMA["windmill_speed_rad_s"],
    "fan_at": Field(kind="str", description='station of the fan disk: "<segment>.start" or "<segment>.end"'),
    "element": ELEMENT_FIELD,
    "segment": TableList(SEGMENT_SCHEMA, description="shaft segments, aft to fore", min_items=1),
    "disk": TableList(DISK_SCHEMA, required=False, min_items=0, description="rigid disks besides the fan"),
    "bearing": TableList(BEARING_SCHEMA, description="bearing supports", min_items=2),
}
_POINT_SCHEMA = {
    "at": Field(kind="str", description='station: "<segment>.start" or "<segment>.end"'),
    "offset_m": Field(unit="m", required=False, default=0.0, quantity="offset",
                      description="axial offset from the station, + forward"),
}
EXPLICIT_MOUNTS_SCHEMA = {
    "front": Table(_POINT_SCHEMA, description="front engine mount"),
    "rear": Table(_POINT_SCHEMA, description="rear engine mount"),
    "centre_of_gravity": Table(_POINT_SCHEMA, description="engine centre of gravity"),
    "thrust_point": Table(_POINT_SCHEMA, description="thrust-link attachment (point T of fig. 25)"),
    "thrust_offset_m": Field(unit="m", quantity="offset", description="thrust-line offset from the thrust point (L7)"),
    "thrust_angle_rad": Field(unit="rad", minimum=-1.5, maximum=1.5, description="thrust-link angle theta"),
    "net_thrust_N": Field(unit="N", nonnegative=True, quantity="force", description="net thrust F_N"),
    "engine_mass_kg": Field(unit="kg", description="engine mass", quantity="mass", **_POS),
    "gravity_m_per_s2": Field(unit="m/s^2", description="g", quantity="gravity", **_POS),
}


def stations(canonical: Mapping) -> dict:
    """Station name -> index: ``"<segment>.start"`` is i, ``"<segment>.end"`` is i + 1."""
    out = {}
    for i, s in enumerate(canonical["rotor"]["segment"]):
        out[f"{s['name']}.start"] = i
        out[f"{s['name']}.end"] = i + 1
    return out


def rotor_model(source, canonical: Mapping, fan_props, overrides=(), station_names=None,
                check_mounts: bool = True) -> tuple[RotorModel, dict]:
    """The canonical rotor (``{"rotor": ..., "mounts": ...}``, validated) as an FE rotor, and its
    length variables (segment -> variable name).

    station_names : the names the rotor gives its stations (default ``"<segment>.start|end"``)
    check_mounts : the front mount must lie forward of the rear mount (a preset whose own
        schema places the mounts checks them itself)
    """
    rotor = canonical["rotor"]
    segs = rotor["segment"]
    names = [s["name"] for s in segs]
    for i, name in enumerate(names):
        _check(_IDENT.match(name), source, f"rotor.segment[{i}].name", name,
               "a lower-case identifier (letters, digits, _), starting with a letter")
        _check(names.count(name) == 1, source, f"rotor.segment[{i}].name", name, "each segment needs its own name")
    at = stations(canonical)
    allowed = ", ".join(f'"{k}"' for k in at)

    def station(key, ref):
        _check(ref in at, source, key, ref, f"a station: one of {allowed}")
        return at[ref]

    segments = []
    length_variables = {}
    for i, s in enumerate(segs):
        _check_bore(source, f"rotor.segment[{i}].", s, overrides)
        n = s.get("elements") or max(2, math.ceil(s["length_m"] / DEFAULT_ELEMENT_LENGTH_M - 1e-9))
        segments.append(Segment(s["name"], s["length_m"], s["inner_radius_m"], s["outer_radius_m"],
                                s["youngs_modulus_Pa"], s.get("poisson_ratio", DEFAULT_POISSON_RATIO),
                                s["density_kg_per_m3"], int(n), s.get("carries_torque", True)))
        if "length_variable" in s:
            var = s["length_variable"]
            _check(KINDS["length"].pattern.match(var), source, f"rotor.segment[{i}].length_variable", var,
                   "an identifier ending in _m, e.g. bearing_span_m (not a radius or wall name)")
            _check(var not in length_variables.values(), source, f"rotor.segment[{i}].length_variable", var,
                   "each length variable names one segment")
            length_variables[s["name"]] = var
    disks = [Disk("fan", station("rotor.fan_at", rotor["fan_at"]), fan_props.mass_kg,
                  fan_props.polar_inertia_kg_m2, fan_props.transverse_inertia_kg_m2)]
    for i, d in enumerate(rotor.get("disk", [])):
        key = f"rotor.disk[{i}]"
        _check(_IDENT.match(d["name"]) and d["name"] != "fan", source, f"{key}.name", d["name"],
               'a lower-case identifier other than "fan" (the fan is [fan] at rotor.fan_at)')
        _check(all(x.name != d["name"] for x in disks), source, f"{key}.name", d["name"],
               "each disk needs its own name")
        disks.append(Disk(d["name"], station(f"{key}.at", d["at"]), d["mass_kg"], d["polar_inertia_kg_m2"],
                          d["transverse_inertia_kg_m2"]))
    bearings = []
    for i, b in enumerate(rotor["bearing"]):
        key = f"rotor.bearing[{i}]"
        _check(_IDENT.match(b["name"]), source, f"{key}.name", b["name"], "a lower-case identifier")
        _check(all(x.name != b["name"] for x in bearings), source, f"{key}.name", b["name"],
               "each bearing needs its own name")
        st = station(f"{key}.at", b["at"])
        _check(all(x.station != st for x in bearings), source, f"{key}.at", b["at"],
               "another bearing sits at this station already")
        stiffness, damping = b.get("stiffness_N_per_m"), b.get("damping_Ns_per_m", 0.0)
        if stiffness is None or has_anisotropic_keys(b):
            # per direction: the real-coordinate analyses use every coefficient, the complex form (and
            # the sizing) the mean of the direct ones (README "The engine around the rotor")
            c = rotor_bearing_coefficients(source, f"{key}.", b)
            stiffness, damping = 0.5 * (c.kxx + c.kyy), 0.5 * (c.cxx + c.cyy)
        bearings.append(Bearing(b["name"], st, stiffness, damping,
                                b.get("intact_stiffness_N_per_m"), b.get("fuse_load_N")))
    mo = canonical["mounts"]
    points = {k: Point(station(f"mounts.{k}.at", mo[k]["at"]), mo[k].get("offset_m", 0.0))
              for k in ("front", "rear", "centre_of_gravity", "thrust_point")}
    mounts = MountLayout(front=points["front"], rear=points["rear"], centre_of_gravity=points["centre_of_gravity"],
                         thrust_point=points["thrust_point"], thrust_offset_m=mo["thrust_offset_m"],
                         thrust_angle_rad=mo["thrust_angle_rad"], net_thrust_N=mo["net_thrust_N"],
                         engine_mass_kg=mo["engine_mass_kg"], gravity_m_per_s2=mo["gravity_m_per_s2"])
    if station_names is None:
        station_names = tuple([f"{names[0]}.start"] + [f"{n}.end" for n in names])
    model = RotorModel(segments=tuple(segments), disks=tuple(disks), bearings=tuple(bearings), mounts=mounts,
                       station_names=tuple(station_names), eccentricity_m=fan_props.eccentricity_m,
                       operating_speed_rad_s=rotor["operating_speed_rad_s"],
                       lp_shaft_torque_Nm=rotor["lp_shaft_torque_Nm"], theory=rotor.get("element", "timoshenko"))
    if check_mounts:
        z_front, z_rear = model.point_z(mounts.front), model.point_z(mounts.rear)
        _check(z_front > z_rear, source, "mounts.front", mo["front"],
               "the front mount must lie forward of the rear mount")
    return model, length_variables


def canonical_leaves(canonical: Mapping):
    """Every leaf key of the canonical rotor (``rotor.segment[0].outer_radius_m``), in order."""
    def walk(node, prefix):
        for key, value in node.items():
            if isinstance(value, dict):
                yield from walk(value, f"{prefix}{key}.")
            elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
                for i, item in enumerate(value):
                    yield from walk(item, f"{prefix}{key}[{i}].")
            else:
                yield f"{prefix}{key}"
    yield from walk(canonical, "")
