"""The casing as beam segments in a layout: ``[[structure.casing.segment]]``.

The alternative to the rigid casing's ``mass_kg``, ``transverse_inertia_kg_m2`` and centre of
gravity (README "The engine around the rotor"): the casing as non-rotating beam segments, aft to
fore (core casing, intermediate case, fan case), from ``start_at`` (a station, with
``start_offset_m``) or ``start_position_m``; ``element`` picks the beam theory. Each segment has a
``length_m`` or ends at a station (``end_at``, ``end_offset_m``: its length then follows the rotor's
when a sizing changes it, the segments beyond it moving along). Each segment is a
tube (``inner_radius_m``, ``outer_radius_m``) or a section (``area_m2``, ``area_moment_m4``), with
its E, density, Poisson's ratio, element count and ``added_mass_kg`` (the parts it carries,
smeared along it). The model is :class:`sizer.model.fe.casing_beam.BeamCasing`.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Mapping

from .._schema import Field, TableList
from ..errors import InputError
from ..model.fe.casing_beam import BeamCasing, CasingSegment
from ..model.fe.elements import THEORIES
from .checks import IDENT, check_bore

SEGMENT_SCHEMA = {
    "name": Field(kind="str", required=False, description="segment name (fan_case, intermediate_case, ...)"),
    "length_m": Field(unit="m", required=False, positive=True, quantity="length",
                      description="segment length (or end_at: the segment then ends at a station)"),
    "end_at": Field(kind="str", required=False, description="station where the segment ends (instead of "
                    "length_m: its length follows the rotor's, as a sizing changes it)"),
    "end_offset_m": Field(unit="m", required=False, quantity="offset", description="offset from end_at, + forward"),
    "inner_radius_m": Field(unit="m", required=False, nonnegative=True, quantity="bore",
                            description="inner radius of the tube (or area_m2 and area_moment_m4)"),
    "outer_radius_m": Field(unit="m", required=False, positive=True, quantity="radius",
                            description="outer radius of the tube"),
    "area_m2": Field(unit="m^2", required=False, positive=True, description="section area (or the radii)"),
    "area_moment_m4": Field(unit="m^4", required=False, positive=True,
                            description="second moment of area about a diameter, at least A^2 / (4 pi)"),
    "youngs_modulus_Pa": Field(unit="Pa", positive=True, quantity="modulus", description="Young's modulus E"),
    "density_kg_per_m3": Field(unit="kg/m^3", positive=True, quantity="density", description="density rho"),
    "poisson_ratio": Field(unit="-", required=False, default=0.3, minimum=0.0, maximum=0.5, exclusive_maximum=True,
                           description="Poisson's ratio nu (shear stiffness of the Timoshenko element)"),
    "elements": Field(kind="int", required=False, minimum=1, maximum=400,
                      description="FE elements (default: one per 0.1 m, at least 2)"),
    "added_mass_kg": Field(unit="kg", required=False, default=0.0, nonnegative=True, quantity="structure_mass",
                           description="non-structural mass the segment carries, smeared along it"),
}
BEAM_KEYS = {
    "segment": TableList(SEGMENT_SCHEMA, required=False, description="the casing as beam segments, aft to fore"),
    "start_at": Field(kind="str", required=False, description="station where the first segment starts"),
    "start_offset_m": Field(unit="m", required=False, quantity="offset", description="offset from start_at, + forward"),
    "start_position_m": Field(unit="m", required=False, quantity="offset",
                              description="axial position of the first segment's aft end from the rotor's aft end"),
    "element": Field(kind="str", required=False, choices=THEORIES, description="beam theory of the casing elements "
                     "(default timoshenko; no gyroscopic term: the casing does not spin)"),
}
RIGID_KEYS = ("mass_kg", "transverse_inertia_kg_m2", "cg_at", "cg_offset_m", "cg_position_m")


def resolve_beam(source, casing: Mapping, point) -> tuple:
    """(start Point | None, start z | None, segments, theory) of a validated ``[structure.casing]`` in
    the beam form (``point(key, station, offset)``: a station as a rotor point). One line
    (InputError) for a rigid-body key beside the segments or a segment without one section."""
    prefix = "structure.casing."
    for key in RIGID_KEYS:
        if key in casing:
            raise InputError(source, prefix + key, casing[key], "belongs to the rigid casing; with "
                             "[[structure.casing.segment]] the mass, centre of gravity and inertia come from the "
                             "segments (added_mass_kg for the parts they carry)")
    has_at, has_position = "start_at" in casing, "start_position_m" in casing
    if has_at and has_position:
        raise InputError(source, prefix + "start_position_m", casing["start_position_m"], f"{prefix}start_at = "
                         f"{casing['start_at']!r} is given too: give the casing's start once")
    if not (has_at or has_position):
        raise InputError(source, prefix + "start_at", allowed="missing; required with [[structure.casing.segment]]: "
                         "start_at (a station, with optional start_offset_m) or start_position_m", has_value=False)
    if "start_offset_m" in casing and not has_at:
        raise InputError(source, prefix + "start_offset_m", casing["start_offset_m"],
                         "an offset from start_at; with start_position_m give the position itself")
    start = point(prefix + "start_at", casing["start_at"], casing.get("start_offset_m", 0.0)) if has_at else None
    segments, names, ends = [], [], []
    for i, s in enumerate(casing["segment"]):
        key = f"{prefix}segment[{i}]."
        name = s.get("name", f"segment_{i}")
        if not IDENT.match(name) or name in names:
            raise InputError(source, key + "name", name, "a lower-case identifier (letters, digits, _), each "
                             "segment its own")
        names.append(name)
        tube = [k for k in ("inner_radius_m", "outer_radius_m") if k in s]
        section = [k for k in ("area_m2", "area_moment_m4") if k in s]
        if tube and section:
            raise InputError(source, key + section[0], s[section[0]], f"{key}{tube[0]} is given too: give the "
                             "tube's inner_radius_m and outer_radius_m or the section's area_m2 and area_moment_m4, "
                             "not both")
        given = tube or section
        pair = ("inner_radius_m", "outer_radius_m") if tube else ("area_m2", "area_moment_m4")
        if len(given) != 2:
            missing = [k for k in pair if k not in s][0] if given else "outer_radius_m"
            raise InputError(source, key + missing, allowed="missing; required: inner_radius_m and outer_radius_m "
                             "(a tube) or area_m2 and area_moment_m4 (a section)", has_value=False)
        if tube:
            check_bore(source, key, s)
        elif s["area_moment_m4"] < s["area_m2"] ** 2 / (4.0 * math.pi):
            raise InputError(source, key + "area_moment_m4", s["area_moment_m4"], f"at least a solid circle's "
                             f"A^2 / (4 pi) = {s['area_m2'] ** 2 / (4 * math.pi):g} m^4 for area_m2 = "
                             f"{s['area_m2']:g}")
        if ("length_m" in s) == ("end_at" in s):
            raise InputError(source, key + ("end_at" if "end_at" in s else "length_m"),
                             s.get("end_at") if "end_at" in s else None, "give the segment's length_m or its end_at "
                             "(a station, with optional end_offset_m), one of the two", has_value="end_at" in s)
        if "end_offset_m" in s and "end_at" not in s:
            raise InputError(source, key + "end_offset_m", s["end_offset_m"], "an offset from end_at; with length_m "
                             "give the length itself")
        ends.append(point(key + "end_at", s["end_at"], s.get("end_offset_m", 0.0)) if "end_at" in s else None)
        segments.append(CasingSegment(s.get("length_m", 1.0), s["youngs_modulus_Pa"], s["density_kg_per_m3"],
                                      s.get("inner_radius_m"), s.get("outer_radius_m"), s.get("area_m2"),
                                      s.get("area_moment_m4"), s.get("poisson_ratio", 0.3), s.get("elements"),
                                      s.get("added_mass_kg", 0.0), name))
    return (start, None if has_at else float(casing["start_position_m"]), tuple(segments),
            casing.get("element", "timoshenko"), tuple(ends))


def beam_casing(name: str, beam: tuple, rotor) -> BeamCasing:
    """The :class:`BeamCasing` of a resolved beam form (:func:`resolve_beam`) on ``rotor``: its start
    and every segment given by ``end_at`` follow the rotor's stations (a sized rotor's)."""
    start, start_z, segments, theory, ends = beam
    z = start_z if start is None else float(rotor.point_z(start))
    placed = []
    for segment, end in zip(segments, ends):
        length = float(segment.length_m) if end is None else float(rotor.point_z(end)) - z
        placed.append(replace(segment, length_m=length))
        z += length
    return BeamCasing(name, start_z if start is None else float(rotor.point_z(start)), tuple(placed), theory)


def rigid_only(source, casing: Mapping) -> None:
    """The rigid form: no beam keys (they need segments)."""
    for key in BEAM_KEYS:
        if key in casing:
            raise InputError(source, f"structure.casing.{key}", casing[key] if key != "segment" else None,
                             "belongs to the beam casing: give [[structure.casing.segment]] tables (and no mass_kg, "
                             "transverse_inertia_kg_m2, cg_*)", has_value=key != "segment")
    for key in ("mass_kg", "transverse_inertia_kg_m2"):
        if key not in casing:
            raise InputError(source, f"structure.casing.{key}", allowed="missing; required: the rigid casing's "
                             "mass_kg and transverse_inertia_kg_m2, or the casing as [[structure.casing.segment]] "
                             "beam segments", has_value=False)
