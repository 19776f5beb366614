"""The engine around the rotor in a layout file: the optional ``[structure]`` table.

Without it the rotor's bearings stand on rigid ground and the engine-mount loads come from the free
body of a rigid, massless casing (today's model, unchanged). With it (see README "The engine around
the rotor"):

* ``[structure.casing]``: the casing as one rigid body (mass, centre of gravity, pitch inertia), or
  as non-rotating beam segments ``[[structure.casing.segment]]`` (:mod:`sizer.inputs.casing_beam`);
* ``[structure.bearing.<name>]`` (optional, per rotor bearing): where the bearing sits on the casing
  (default: at its own station) and a housing stiffness in series;
* ``[structure.mount.<name>]``: engine mounts, spring-dampers per direction from a casing station to
  the pylon;
* ``[structure.pylon]`` (optional): the pylon as a spring-mass (default: the ground).

A station is a rotor station (``"<segment>.start"`` / ``"<segment>.end"``, the canonical names; the
two-part NSA form's are ``shaft_a.start`` (rear bearing), ``shaft_a.end`` (front bearing),
``shaft_b.end`` (fan)) or one of the layout's mount points ``mounts.front``, ``mounts.rear``,
``mounts.centre_of_gravity``, ``mounts.thrust_point``, with an axial ``offset_m`` (+ forward).

Every spring takes its coefficients in one of two forms, never both: isotropic
(``stiffness_N_per_m``, ``damping_Ns_per_m``) or per direction (``kxx``, ``kyy`` and optional ``kxy``,
``kyx``; ``cxx``, ``cyy`` and optional ``cxy``, ``cyx``), the force on the first point being
-[kxx kxy; kyx kyy] d - [cxx cxy; cyx cyy] d'. :func:`coefficients_of` reads either form (the rotor's
own ``[[rotor.bearing]]`` use it too). The model is :mod:`sizer.model.fe.structure`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Mapping

from .._schema import Field, PatternTable, Table
from ..errors import InputError
from ..model.fe.casing_beam import BeamCasing
from ..model.fe.real import Coefficients
from ..model.fe.rotor import Point, RotorModel
from ..model.fe.structure import BearingSupport, Mount, Pylon, RigidCasing, Structure
from .casing_beam import BEAM_KEYS, beam_casing, resolve_beam, rigid_only
from .checks import IDENT

#: the name of the casing body in the model (one rigid casing)
CASING = "casing"
#: the layout's mount points a station may name
MOUNT_POINTS = ("front", "rear", "centre_of_gravity", "thrust_point")

_DIRECT = ("kxx", "kyy")
_CROSS = ("kxy", "kyx")
_DAMP_DIRECT = ("cxx", "cyy")
_DAMP_CROSS = ("cxy", "cyx")
ANISOTROPIC_KEYS = _DIRECT + _CROSS + _DAMP_DIRECT + _DAMP_CROSS


def coefficient_fields(stiffness: str = "mount_stiffness", required: bool = True, what: str = "spring") -> dict:
    """The schema of a spring's coefficients, both forms; :func:`coefficients_of` checks that one
    form is given."""
    return {
        "stiffness_N_per_m": Field(unit="N/m", required=False, positive=True, quantity=stiffness,
                                   description=f"{what} stiffness, the same in x and y"),
        "damping_Ns_per_m": Field(unit="N s/m", required=False, nonnegative=True, quantity="damping",
                                  description=f"{what} damping, the same in x and y"),
        **{k: Field(unit="N/m", required=False, positive=True, quantity=stiffness,
                    description=f"{what} direct stiffness {k[1:]}") for k in _DIRECT},
        **{k: Field(unit="N/m", required=False, quantity="cross_stiffness",
                    description=f"{what} cross-coupled stiffness {k[1:]} (the {k[1]} force per unit {k[2]})")
           for k in _CROSS},
        **{k: Field(unit="N s/m", required=False, nonnegative=True, quantity="damping",
                    description=f"{what} direct damping {k[1:]}") for k in _DAMP_DIRECT},
        **{k: Field(unit="N s/m", required=False, quantity="cross_damping",
                    description=f"{what} cross-coupled damping {k[1:]}") for k in _DAMP_CROSS},
    }


def has_anisotropic_keys(table: Mapping) -> bool:
    return any(k in table for k in ANISOTROPIC_KEYS)


def coefficients_of(source, prefix: str, table: Mapping, required: bool = True) -> Coefficients | None:
    """The :class:`Coefficients` of a validated spring table (``prefix`` its dotted key with the
    trailing dot), or None when it gives no stiffness and ``required`` is False. One line
    (InputError) for an ambiguous or incomplete combination."""
    short = prefix.rsplit(".", 1)[-1]        # the keys' own prefix ("housing_"), named in the messages

    def group(iso, direct, cross):
        given = [k for k in direct + cross if k in table]
        both, optional = " and ".join(short + k for k in direct), ", ".join(short + k for k in cross)
        if iso in table and given:
            raise InputError(source, f"{prefix}{given[0]}", table[given[0]],
                             f"{prefix}{iso} = {table[iso]:g} is given too: give either {short}{iso} (isotropic) or "
                             f"{both} (with optional {optional}), not both")
        if given:
            for k in direct:
                if k not in table:
                    raise InputError(source, f"{prefix}{k}", allowed=f"missing; required with {prefix}{given[0]}: "
                                     f"the per-direction form needs both {both}", has_value=False)
            return [table[k] for k in direct] + [table.get(k, 0.0) for k in cross]
        if iso in table:
            return [table[iso], table[iso], 0.0, 0.0]
        return None

    k = group("stiffness_N_per_m", _DIRECT, _CROSS)
    c = group("damping_Ns_per_m", _DAMP_DIRECT, _DAMP_CROSS)
    if k is None:
        if not required and c is None:
            return None
        raise InputError(source, f"{prefix}stiffness_N_per_m", allowed=f"missing; required: {short}stiffness_N_per_m "
                         f"(isotropic) or {short}kxx and {short}kyy (per direction)", has_value=False)
    c = c or [0.0, 0.0, 0.0, 0.0]
    return Coefficients(kxx=k[0], kyy=k[1], kxy=k[2], kyx=k[3], cxx=c[0], cyy=c[1], cxy=c[2], cyx=c[3])


# ------------------------------------------------------------------------------------- the schema
_AT = Field(kind="str", description='station: "<segment>.start|end" or "mounts.front|rear|centre_of_gravity|'
                                    'thrust_point"')
_OFFSET = Field(unit="m", required=False, default=0.0, quantity="offset", description="axial offset, + forward")

CASING_SCHEMA = {
    "mass_kg": Field(unit="kg", required=False, nonnegative=True, quantity="structure_mass",
                     description="the casing's mass: the engine's less the rotor's (0: massless)"),
    "transverse_inertia_kg_m2": Field(unit="kg m^2", required=False, nonnegative=True, quantity="structure_inertia",
                                      description="pitch (= yaw) inertia about the casing's centre of gravity"),
    "cg_at": Field(kind="str", required=False, description="station of the centre of gravity (or cg_position_m)"),
    "cg_offset_m": Field(unit="m", required=False, quantity="offset", description="offset from cg_at, + forward"),
    "cg_position_m": Field(unit="m", required=False, quantity="offset",
                           description="axial position of the centre of gravity from the rotor's aft end"),
    # or the casing as beam segments: [[structure.casing.segment]], start_at / start_position_m, element
    **BEAM_KEYS,
}
BEARING_ON_CASING_SCHEMA = {
    "casing_at": Field(kind="str", required=False, description="the casing station it sits on (default: its own)"),
    "casing_offset_m": Field(unit="m", required=False, default=0.0, quantity="offset",
                             description="offset from casing_at, + forward"),
    # a housing in series with the bearing: housing_stiffness_N_per_m / housing_damping_Ns_per_m, or
    # per direction housing_kxx, housing_kyy, ... (the spring keys with a housing_ prefix)
    **{f"housing_{k}": v for k, v in coefficient_fields(what="housing").items()},
    "housing_mass_kg": Field(unit="kg", required=False, default=0.0, nonnegative=True, quantity="structure_mass",
                             description="the housing node's mass (0: a massless series spring)"),
}
MOUNT_SCHEMA = {"at": _AT, "offset_m": _OFFSET, **coefficient_fields(what="mount")}
PYLON_SCHEMA = {"mass_kg": Field(unit="kg", positive=True, quantity="structure_mass", description="pylon mass"),
                **coefficient_fields(what="pylon")}
_NAMED = re.compile(r"^[a-z][a-z0-9_]*$")
STRUCTURE_SCHEMA = {
    "casing": Table(CASING_SCHEMA, description="the casing as a rigid body or as beam segments"),
    "bearing": PatternTable(patterns=((_NAMED, Table(BEARING_ON_CASING_SCHEMA), "<bearing name>"),),
                            description="per rotor bearing: its casing station and housing"),
    "mount": PatternTable(patterns=((_NAMED, Table(MOUNT_SCHEMA), "<mount name>"),), required=True,
                          description="engine mounts from the casing to the pylon"),
    "pylon": Table(PYLON_SCHEMA, required=False, description="the pylon as a spring-mass (default: ground)"),
}


# ------------------------------------------------------------------------------------- resolved
@dataclass(frozen=True)
class StructureInput:
    """A layout's validated ``[structure]``, its stations as rotor points (so that a sized rotor,
    whose stations move, carries its structure with it): :meth:`build` gives the model's
    :class:`~sizer.model.fe.structure.Structure`."""

    casing_mass_kg: float
    casing_inertia_kg_m2: float
    casing_cg: Point | None          # a rotor point, or None with casing_cg_z_m
    casing_cg_z_m: float | None
    bearings: tuple                  # (name, Point | None, housing Coefficients | None, housing mass)
    mounts: tuple                    # (name, Point, Coefficients)
    pylon: Pylon | None = None
    #: the casing as beam segments (:func:`~.casing_beam.resolve_beam`); None: a rigid casing
    beam: tuple | None = None

    def casing(self, rotor: RotorModel) -> RigidCasing | BeamCasing:
        if self.beam is not None:
            return beam_casing(CASING, self.beam, rotor)
        z = self.casing_cg_z_m if self.casing_cg is None else float(rotor.point_z(self.casing_cg))
        return RigidCasing(CASING, self.casing_mass_kg, z, self.casing_inertia_kg_m2)

    def build(self, rotor: RotorModel, bearing_coefficients: Mapping | None = None) -> Structure:
        """The structure of ``rotor`` (``bearing_coefficients``: name -> Coefficients replacing a
        bearing's isotropic ones)."""
        given = bearing_coefficients or {}
        placed = {name: (point, housing, mass) for name, point, housing, mass in self.bearings}
        supports = []
        for b in rotor.bearings:
            point, housing, mass = placed.get(b.name, (None, None, 0.0))
            z = None if point is None else float(rotor.point_z(point))
            supports.append(BearingSupport(b.name, given.get(b.name), CASING, z, housing, mass))
        mounts = tuple(Mount(name, CASING, coeffs, float(rotor.point_z(point))) for name, point, coeffs in self.mounts)
        return Structure(bodies=(self.casing(rotor),), bearings=tuple(supports), mounts=mounts, pylon=self.pylon)


def resolve_structure(source, tree: Mapping, canonical: Mapping, rotor: RotorModel) -> StructureInput | None:
    """The ``[structure]`` of a validated layout tree (None without one), every station checked
    against the rotor (``canonical``: its canonical form, whose station names the file uses)."""
    s = tree.get("structure")
    if s is None:
        return None
    # .rotor imports this module (the cycle is broken here)
    from .rotor import stations

    at = stations(canonical)
    points = {f"mounts.{k}": getattr(rotor.mounts, k) for k in MOUNT_POINTS}
    allowed = ", ".join(f'"{k}"' for k in list(at) + list(points))

    def point(key, ref, offset):
        if ref in at:
            return Point(at[ref], float(offset))
        if ref in points:
            base = points[ref]
            return Point(base.station, float(base.offset_m) + float(offset))
        raise InputError(source, key, ref, f"a station: one of {allowed}")

    c = s["casing"]
    beam, cg = None, None
    if "segment" in c:
        beam = resolve_beam(source, c, point)
    else:
        rigid_only(source, c)
        cg = _rigid_cg(source, c, point)
    names = [b.name for b in rotor.bearings]
    bearings = []
    for name, b in s.get("bearing", {}).items():
        key = f"structure.bearing.{name}"
        if name not in names:
            raise InputError(source, key, allowed=f"no such rotor bearing; the rotor's bearings are "
                             f"{', '.join(names)}", has_value=False)
        where = point(f"{key}.casing_at", b["casing_at"], b.get("casing_offset_m", 0.0)) if "casing_at" in b else None
        if where is None and b.get("casing_offset_m", 0.0) != 0.0:
            raise InputError(source, f"{key}.casing_offset_m", b["casing_offset_m"], "an offset from casing_at: "
                             "give casing_at too")
        spring = {k[len("housing_"):]: v for k, v in b.items() if k.startswith("housing_") and k != "housing_mass_kg"}
        housing = coefficients_of(source, f"{key}.housing_", spring, required=False)
        if housing is None and b.get("housing_mass_kg", 0.0):
            raise InputError(source, f"{key}.housing_mass_kg", b["housing_mass_kg"], "belongs to a housing: give "
                             "housing_stiffness_N_per_m (or housing_kxx and housing_kyy) too")
        bearings.append((name, where, housing, float(b.get("housing_mass_kg", 0.0))))
    mounts = []
    if not s.get("mount"):
        raise InputError(source, "structure.mount", allowed="needs at least one [structure.mount.<name>] table "
                         "(the engine mounts hold the casing)", has_value=False)
    for name, m in s["mount"].items():
        key = f"structure.mount.{name}"
        _ident(source, key, name)
        mounts.append((name, point(f"{key}.at", m["at"], m.get("offset_m", 0.0)),
                       coefficients_of(source, f"{key}.", m)))
    pylon = None
    if "pylon" in s:
        pylon = Pylon(s["pylon"]["mass_kg"], coefficients_of(source, "structure.pylon.", s["pylon"]))
    out = StructureInput(float(c.get("mass_kg", 0.0)), float(c.get("transverse_inertia_kg_m2", 0.0)), cg,
                         None if cg is not None or beam is not None else float(c["cg_position_m"]), tuple(bearings),
                         tuple(mounts), pylon, beam)
    if beam is not None:
        _on_the_casing(source, out, rotor)
    return out


def _rigid_cg(source, c, point):
    """The rigid casing's centre of gravity: a rotor point (cg_at), or None with cg_position_m."""
    has_at, has_position = "cg_at" in c, "cg_position_m" in c
    if has_at and has_position:
        raise InputError(source, "structure.casing.cg_position_m", c["cg_position_m"], f"structure.casing.cg_at = "
                         f"{c['cg_at']!r} is given too: give the centre of gravity once")
    if not (has_at or has_position):
        raise InputError(source, "structure.casing.cg_at", allowed="missing; required: cg_at (a station, with "
                         "optional cg_offset_m) or cg_position_m", has_value=False)
    if "cg_offset_m" in c and "cg_at" not in c:
        raise InputError(source, "structure.casing.cg_offset_m", c["cg_offset_m"],
                         "an offset from cg_at; with cg_position_m give the position itself")
    return point("structure.casing.cg_at", c["cg_at"], c.get("cg_offset_m", 0.0)) if "cg_at" in c else None


def _on_the_casing(source, structure: StructureInput, rotor: RotorModel) -> None:
    """Every station a beam casing holds lies on it (a mount's, a bearing's casing station). A batch of
    samples (:mod:`sizer.uncertainty`) is not checked: the real-coordinate model takes one rotor."""
    if rotor.batch_shape():
        return
    start, start_z, segments, theory, ends = structure.beam
    z = start_z if start is None else float(rotor.point_z(start))
    for i, (segment, end) in enumerate(zip(segments, ends)):
        length = float(segment.length_m) if end is None else float(rotor.point_z(end)) - z
        if end is not None and not length > 0:
            raise InputError(source, f"structure.casing.segment[{i}].end_at", allowed=f"a station forward of the "
                             f"segment's start (z = {z:g} m); it is at z = {z + length:g} m", has_value=False)
        z += length
    casing = structure.casing(rotor)

    def off(key, what, z):
        return InputError(source, key, allowed=f"{what} at z = {z:g} m is off the casing, which spans z = "
                          f"{casing.start_z_m:g} to {casing.end_z_m:g} m: start [[structure.casing.segment]] further "
                          "aft or lengthen it", has_value=False)

    for name, where, _, _ in structure.bearings:
        if where is not None and not casing.contains(float(rotor.point_z(where))):
            raise off(f"structure.bearing.{name}.casing_at", "the station", float(rotor.point_z(where)))
    placed = {name for name, where, _, _ in structure.bearings if where is not None}
    for b in rotor.bearings:
        z = float(rotor.station_z()[b.station])
        if b.name not in placed and not casing.contains(z):
            raise off("structure.casing.segment", f"bearing {b.name} (on the casing at its own station; "
                      f"[structure.bearing.{b.name}] casing_at moves it)", z)
    for name, where, _ in structure.mounts:
        z = float(rotor.point_z(where))
        if not casing.contains(z):
            raise off(f"structure.mount.{name}.at", "the mount", z)


def _ident(source, key, name):
    if not IDENT.match(name):
        raise InputError(source, key, allowed="a lower-case identifier (letters, digits, _)", has_value=False)


def bearing_coefficients(source, canonical: Mapping) -> dict:
    """name -> :class:`Coefficients` of the canonical rotor's bearings given per direction
    (``kxx``, ``kyy``, ...); the isotropic ones are not listed."""
    out = {}
    for i, b in enumerate(canonical["rotor"]["bearing"]):
        if has_anisotropic_keys(b):
            out[b["name"]] = rotor_bearing_coefficients(source, f"rotor.bearing[{i}].", b)
    return out


def rotor_bearing_coefficients(source, prefix: str, bearing: Mapping) -> Coefficients:
    """The coefficients of a validated ``[[rotor.bearing]]``: its schema fills in damping_Ns_per_m =
    0 when absent, which is no second form beside cxx and cyy."""
    given = {k: v for k, v in bearing.items() if not (k == "damping_Ns_per_m" and v == 0.0)}
    return coefficients_of(source, prefix, given)


def with_mean(c: Coefficients, stiffness_N_per_m, damping_Ns_per_m) -> Coefficients:
    """``c`` scaled so that its mean direct stiffness and damping are the given ones (a sized
    design's bearing stiffness and damper applied to a bearing given per direction: the
    anisotropy and the cross-coupling keep their ratios). Unchanged when they already are."""
    k_mean, c_mean = 0.5 * (c.kxx + c.kyy), 0.5 * (c.cxx + c.cyy)
    rk = float(stiffness_N_per_m) / k_mean
    if c_mean > 0:
        rc = float(damping_Ns_per_m) / c_mean
        damping = dict(cxx=c.cxx * rc, cyy=c.cyy * rc, cxy=c.cxy * rc, cyx=c.cyx * rc)
    else:
        damping = dict(cxx=float(damping_Ns_per_m), cyy=float(damping_Ns_per_m), cxy=c.cxy, cyx=c.cyx)
    return Coefficients(kxx=c.kxx * rk, kyy=c.kyy * rk, kxy=c.kxy * rk, kyx=c.kyx * rk, **damping)


def coefficients_for(rotor: RotorModel, given: Mapping) -> dict:
    """name -> Coefficients of the bearings given per direction (``given``, the layout's), following
    ``rotor``'s bearing stiffness and damping (a sized design's; :func:`with_mean`)."""
    out = {}
    for name, c in given.items():
        b = rotor.bearing(name)
        out[name] = with_mean(c, b.stiffness_N_per_m, b.damping_Ns_per_m)
    return out
