"""The two-part NSA form of a layout file: a preset that expands into the canonical rotor.

The thesis's overhung rotor in its own words: ``[rotor]`` gives the bearing span and the
overhang, ``[shaft.a]`` the part between the bearings, ``[shaft.b]`` the overhang to the fan,
``[bearings]`` the rear and front supports, ``[mounts]`` the lever arms L1..L7 of fig. 25 and
``[mesh]`` the element counts. :func:`expand` writes it as the canonical lists
(:mod:`sizer.inputs.rotor`): segments ``shaft_a`` (length variable ``bearing_span_m``) and
``shaft_b``, bearings ``rear`` at ``shaft_a.start`` and ``front`` at ``shaft_a.end``, the fan at
``shaft_b.end``, and the mounts tied to the bearings. Only this form has the reduced (closed
form) model: :func:`reduced_parameters`.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Mapping

from .._schema import Field
from .._schema import length_field as _length
from ..design import NSA_LENGTH_VARIABLES
from ..errors import InputError
from ..model import MountGeometry, RotorParameters
from .rotor import DEFAULT_POISSON_RATIO, ELEMENT_FIELD, SPEED_SCHEMA
from .structure import ANISOTROPIC_KEYS, coefficient_fields, has_anisotropic_keys, rotor_bearing_coefficients

_POS = dict(positive=True)


ROTOR_SCHEMA = {
    "bearing_span_m": _length("rear to front bearing, Lbf = alpha L"),
    "overhang_m": _length("front bearing to fan centre of mass, Lff = beta L"),
    **SPEED_SCHEMA,
}
#: FE mesh of the two-part form: elements in part A and part B (see docs/fe_model.md for
#: the convergence that justifies them).
DEFAULT_ELEMENTS = {"a": 16, "b": 8}


#: the two supports of the two-part form and their stations in the canonical lists
BEARINGS = (("rear", "shaft_a.start"), ("front", "shaft_a.end"))


def _shaft_part_schema(radii_required=True):
    return {
        "inner_radius_m": Field(unit="m", nonnegative=True, required=radii_required, quantity="bore",
                                description="bore radius; 0 for a solid shaft"),
        "outer_radius_m": Field(unit="m", required=radii_required, description="outer radius", quantity="radius",
                                **_POS),
        "youngs_modulus_Pa": Field(unit="Pa", description="Young's modulus E", quantity="modulus", **_POS),
        "density_kg_per_m3": Field(unit="kg/m^3", description="density rho", quantity="density", **_POS),
        "poisson_ratio": Field(unit="-", required=False, default=DEFAULT_POISSON_RATIO, minimum=0.0, maximum=0.5,
                               exclusive_maximum=True, description="Poisson's ratio nu (FE shear stiffness)"),
    }


def _bearings_schema(required=True):
    """The ``[bearings]`` table: each support's stiffness isotropic (``<name>_stiffness_N_per_m``,
    ``<name>_damping_Ns_per_m``) or per direction (``<name>_kxx``, ``<name>_kyy`` and optional
    ``<name>_kxy``, ``<name>_kyx``; ``<name>_cxx``, ...: the list form's keys with the bearing's name
    in front). No stiffness key is required by the schema whatever ``required`` says (it stays for the
    callers): :func:`check_bearings` asks for one form per support after the scaled fan has filled in
    its own (:func:`fill_scaled`)."""
    damping = dict(unit="N s/m", required=False, default=0.0, nonnegative=True, quantity="damping")
    stiffness = dict(unit="N/m", quantity="stiffness", **_POS)
    per_direction = {k: v for k, v in coefficient_fields("stiffness", what="support").items()
                     if k not in ("stiffness_N_per_m", "damping_Ns_per_m")}
    return {
        "rear_stiffness_N_per_m": Field(required=False, description="k_RB (or rear_kxx and rear_kyy)", **stiffness),
        "front_stiffness_N_per_m": Field(required=False, description="k_FB, post-fuse (or front_kxx and front_kyy)",
                                         **stiffness),
        "rear_damping_Ns_per_m": Field(description="rear squeeze-film damper c (FE model)", **damping),
        "front_damping_Ns_per_m": Field(description="front squeeze-film damper c (FE model)", **damping),
        **{f"{name}_{k}": replace(v, description=f"{name} {v.description}") for name, _ in BEARINGS
           for k, v in per_direction.items()},
        "front_intact_stiffness_N_per_m": Field(required=False, description="front support stiffness before the "
                                                "fuse breaks", **stiffness),
        "front_fuse_load_N": Field(unit="N", required=False, positive=True, quantity="force_limit",
                                   description="front-bearing load at which the fuse breaks"),
    }


MESH_SCHEMA = {
    "element": ELEMENT_FIELD,
    "shaft_a_elements": Field(kind="int", required=False, default=DEFAULT_ELEMENTS["a"], minimum=1, maximum=400,
                              description="FE elements in part A"),
    "shaft_b_elements": Field(kind="int", required=False, default=DEFAULT_ELEMENTS["b"], minimum=1, maximum=400,
                              description="FE elements in part B"),
}

MOUNTS_SCHEMA = {
    "L1_m": _length("fan plane forward of the moment point T (fig. 25)"),
    "L2_m": _length("front bearing forward of T"),
    "L3_m": _length("front mount forward of T"),
    "L4_m": Field(unit="m", quantity="offset", description="engine centre of gravity aft of T"),
    "L5_m": _length("rear bearing aft of T"),
    "L6_m": _length("rear mount aft of T"),
    "L7_m": Field(unit="m", quantity="offset", description="thrust-line offset from T"),
    "thrust_angle_rad": Field(unit="rad", minimum=-1.5, maximum=1.5, description="thrust-link angle theta"),
    "net_thrust_N": Field(unit="N", nonnegative=True, quantity="force", description="net thrust F_N"),
    "engine_mass_kg": Field(unit="kg", description="engine mass", quantity="mass", **_POS),
    "gravity_m_per_s2": Field(unit="m/s^2", description="g", quantity="gravity", **_POS),
}

#: what the FE rotor calls the three stations of the two-part form
STATION_NAMES = ("rear bearing", "front bearing", "fan")
#: the parts and what they are in the canonical lists: (part, segment, its length key in [rotor])
PARTS = (("a", "shaft_a", "bearing_span_m"), ("b", "shaft_b", "overhang_m"))
_SEGMENT_KEYS = ("inner_radius_m", "outer_radius_m", "youngs_modulus_Pa", "density_kg_per_m3", "poisson_ratio")
_BEARING_KEYS = ("stiffness_N_per_m", "damping_Ns_per_m", "intact_stiffness_N_per_m", "fuse_load_N")


def fill_scaled(source, tree: dict, scaled) -> None:
    """Part B's radii (eq. 108) and the bearing stiffnesses (eq. 110) of the scaled fan's reference
    engine where the file leaves them out (in place)."""
    shaft_b = dict(tree["shaft"]["b"])
    bearings = dict(tree.get("bearings", {}))
    if ("inner_radius_m" in shaft_b) != ("outer_radius_m" in shaft_b):
        raise InputError(source, "shaft.b", allowed="give both radii or neither (neither: scaled, eq. 108)",
                         has_value=False)
    shaft_b.setdefault("inner_radius_m", scaled.shaft_b_inner_radius_m)
    shaft_b.setdefault("outer_radius_m", scaled.shaft_b_outer_radius_m)
    given = [_has_stiffness(bearings, name) for name, _ in BEARINGS]
    if given[0] != given[1]:
        raise InputError(source, "bearings", allowed="give both stiffnesses or neither (neither: scaled, "
                         "eq. 110)", has_value=False)
    if not any(given):
        bearings["rear_stiffness_N_per_m"] = scaled.bearing_stiffness_N_per_m
        bearings["front_stiffness_N_per_m"] = scaled.bearing_stiffness_N_per_m
    tree["shaft"]["b"], tree["bearings"] = shaft_b, bearings


def _has_stiffness(bearings: Mapping, name: str) -> bool:
    return f"{name}_stiffness_N_per_m" in bearings or f"{name}_kxx" in bearings or f"{name}_kyy" in bearings


def _spring(bearings: Mapping, name: str) -> dict:
    """A support's spring keys without its name (``rear_kxx`` -> ``kxx``): the list form's keys."""
    keys = ("stiffness_N_per_m", "damping_Ns_per_m") + ANISOTROPIC_KEYS
    return {k: bearings[f"{name}_{k}"] for k in keys if f"{name}_{k}" in bearings}


def check_bearings(source, tree: Mapping) -> dict:
    """name -> :class:`~sizer.model.fe.real.Coefficients` of the supports given per direction in a
    validated two-part tree (the isotropic ones are not listed). One line (InputError) naming the
    file's key for a support given both ways, with half a pair, or not at all."""
    out = {}
    for name, _ in BEARINGS:
        spring = _spring(tree["bearings"], name)
        if has_anisotropic_keys(spring):
            out[name] = rotor_bearing_coefficients(source, f"bearings.{name}_", spring)
        elif "stiffness_N_per_m" not in spring:
            raise InputError(source, f"bearings.{name}_stiffness_N_per_m", allowed=f"missing; required: "
                             f"{name}_stiffness_N_per_m (isotropic) or {name}_kxx and {name}_kyy (per direction)",
                             has_value=False)
    return out


def mean_stiffness(bearings: Mapping, name: str) -> float:
    """A support's isotropic stiffness or the mean of its direct ones [N/m] (what the complex form
    and the reduced model see, as for the list form)."""
    if f"{name}_stiffness_N_per_m" in bearings:
        return bearings[f"{name}_stiffness_N_per_m"]
    return 0.5 * (bearings[f"{name}_kxx"] + bearings[f"{name}_kyy"])


def expand(tree: Mapping) -> tuple[dict, dict]:
    """The canonical rotor ``{"rotor": ..., "mounts": ...}`` of a validated two-part tree, and the
    file key of each canonical key that has one (``rotor.segment[0].outer_radius_m`` ->
    ``shaft.a.outer_radius_m``).

    The mounts of fig. 25 are tied to the bearings: the thrust point T, the front mount
    and the centre of gravity keep their distances to the front bearing (L2, L2 - L3,
    L2 + L4), the rear mount its distance to the rear bearing (L6 - L5). A longer span
    therefore moves the rear mount aft with the rear bearing.
    """
    rotor, shaft, bearings, mesh = tree["rotor"], tree["shaft"], tree["bearings"], tree.get("mesh", {})
    keys = {}
    segments = []
    for i, (part, name, length_key) in enumerate(PARTS):
        values = shaft[part]
        entry = {"name": name, "length_m": rotor[length_key],
                 **{k: values.get(k, DEFAULT_POISSON_RATIO) if k == "poisson_ratio" else values[k]
                    for k in _SEGMENT_KEYS},
                 "elements": mesh.get(f"shaft_{part}_elements", DEFAULT_ELEMENTS[part]), "carries_torque": True}
        if name in NSA_LENGTH_VARIABLES:
            entry["length_variable"] = NSA_LENGTH_VARIABLES[name]
        segments.append(entry)
        keys[f"rotor.segment[{i}].length_m"] = f"rotor.{length_key}"
        keys.update({f"rotor.segment[{i}].{k}": f"shaft.{part}.{k}" for k in _SEGMENT_KEYS})
    supports = []
    for j, (name, at) in enumerate(BEARINGS):
        entry = {"name": name, "at": at, **_spring(bearings, name)}
        entry.setdefault("damping_Ns_per_m", 0.0)
        for k in ("intact_stiffness_N_per_m", "fuse_load_N"):
            if f"{name}_{k}" in bearings:
                entry[k] = bearings[f"{name}_{k}"]
        supports.append(entry)
        own = _BEARING_KEYS if name == "front" else _BEARING_KEYS[:2]     # only the front support has a fuse
        keys.update({f"rotor.bearing[{j}].{k}": f"bearings.{name}_{k}" for k in own + ANISOTROPIC_KEYS})
    speeds = {k: rotor[k] for k in SPEED_SCHEMA if k in rotor}
    keys.update({f"rotor.{k}": f"rotor.{k}" for k in SPEED_SCHEMA})
    canonical_rotor = {**speeds, "fan_at": "shaft_b.end", "element": mesh.get("element", "timoshenko"),
                       "segment": segments, "disk": [], "bearing": supports}
    m = tree["mounts"]
    mounts = {"front": {"at": "shaft_a.end", "offset_m": -(m["L2_m"] - m["L3_m"])},
              "rear": {"at": "shaft_a.start", "offset_m": -(m["L6_m"] - m["L5_m"])},
              "centre_of_gravity": {"at": "shaft_a.end", "offset_m": -(m["L2_m"] + m["L4_m"])},
              "thrust_point": {"at": "shaft_a.end", "offset_m": -m["L2_m"]},
              "thrust_offset_m": m["L7_m"], "thrust_angle_rad": m["thrust_angle_rad"],
              "net_thrust_N": m["net_thrust_N"], "engine_mass_kg": m["engine_mass_kg"],
              "gravity_m_per_s2": m["gravity_m_per_s2"]}
    keys.update({f"mounts.{k}": f"mounts.{k}" for k in ("thrust_angle_rad", "net_thrust_N", "engine_mass_kg",
                                                         "gravity_m_per_s2")})
    keys["mounts.thrust_offset_m"] = "mounts.L7_m"
    return {"rotor": canonical_rotor, "mounts": mounts}, keys


def reduced_parameters(tree: Mapping, fan_props) -> RotorParameters:
    """The flat SI parameters of the reduced (thesis) model of a validated two-part tree."""
    rotor, shaft_a, shaft_b, bearings = tree["rotor"], tree["shaft"]["a"], tree["shaft"]["b"], tree["bearings"]
    return RotorParameters(
        span_m=rotor["bearing_span_m"],
        overhang_m=rotor["overhang_m"],
        shaft_a_inner_radius_m=shaft_a["inner_radius_m"],
        shaft_a_outer_radius_m=shaft_a["outer_radius_m"],
        shaft_a_youngs_modulus_Pa=shaft_a["youngs_modulus_Pa"],
        shaft_a_density_kg_per_m3=shaft_a["density_kg_per_m3"],
        shaft_b_inner_radius_m=shaft_b["inner_radius_m"],
        shaft_b_outer_radius_m=shaft_b["outer_radius_m"],
        shaft_b_youngs_modulus_Pa=shaft_b["youngs_modulus_Pa"],
        shaft_b_density_kg_per_m3=shaft_b["density_kg_per_m3"],
        bearing_rear_stiffness_N_per_m=mean_stiffness(bearings, "rear"),
        bearing_front_stiffness_N_per_m=mean_stiffness(bearings, "front"),
        fan_mass_kg=fan_props.mass_kg,
        fan_polar_inertia_kg_m2=fan_props.polar_inertia_kg_m2,
        fan_transverse_inertia_kg_m2=fan_props.transverse_inertia_kg_m2,
        eccentricity_m=fan_props.eccentricity_m,
        thesis_eccentricity_m=fan_props.thesis_eccentricity_m,
        operating_speed_rad_s=rotor["operating_speed_rad_s"],
        lp_shaft_torque_Nm=rotor["lp_shaft_torque_Nm"],
        mounts=MountGeometry(**tree["mounts"]),
    )
