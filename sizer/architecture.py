"""Engine-layout files (``architectures/*.toml``): schema, validation, loading.

A layout file gives the LP rotor (bearing span, overhang, FBO speed, shaft
torque), the two shaft parts, the bearings, the fan (``direct``, ``geometry``
or ``scaled``, see :mod:`sizer.model.fan`) and the mount geometry of fig. 25.
Every key carries its SI unit in its name. See README "Layout files".
"""

from __future__ import annotations

import copy
import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from ._schema import Field, Table, load_toml, validate
from .errors import InputError
from .model import MountGeometry, RotorParameters
from .model import fan as fan_model

_POS = dict(positive=True)


def _length(description):
    return Field(unit="m", description=description, **_POS)


ROTOR_SCHEMA = {
    "bearing_span_m": _length("rear to front bearing, Lbf = alpha L"),
    "overhang_m": _length("front bearing to fan centre of mass, Lff = beta L"),
    "operating_speed_rad_s": Field(unit="rad/s", description="FBO speed (redline N1), omega", **_POS),
    "lp_shaft_torque_Nm": Field(unit="N m", nonnegative=True,
                                description="LP-shaft torque at the FBO speed (shaft strength only)"),
}


def _shaft_part_schema(radii_required=True):
    return {
        "inner_radius_m": Field(unit="m", nonnegative=True, required=radii_required,
                                description="bore radius; 0 for a solid shaft"),
        "outer_radius_m": Field(unit="m", required=radii_required, description="outer radius", **_POS),
        "youngs_modulus_Pa": Field(unit="Pa", description="Young's modulus E", **_POS),
        "density_kg_per_m3": Field(unit="kg/m^3", description="density rho", **_POS),
    }


def _bearings_schema(required=True):
    return {
        "rear_stiffness_N_per_m": Field(unit="N/m", required=required, description="k_RB", **_POS),
        "front_stiffness_N_per_m": Field(unit="N/m", required=required,
                                         description="k_FB, post-fuse", **_POS),
    }


_FAN_COMMON = {
    "method": Field(kind="str", choices=("direct", "geometry", "scaled"),
                    description="how the fan mass properties are obtained"),
    "airfoil_count": Field(kind="int", description="airfoils on the intact fan", **_POS),
    "airfoils_lost": Field(kind="int", description="airfoils released at FBO", **_POS),
    "airfoil_mass_kg": Field(unit="kg", description="mass of one airfoil (90 % of a blade)", **_POS),
    "airfoil_length_m": _length("airfoil span L_af"),
    "airfoil_cm_fraction": Field(unit="-", positive=True, maximum=1.0, exclusive_maximum=True,
                                 description="airfoil centre of mass, fraction of L_af from the root"),
}

_HUB_SCHEMA = {
    "density_kg_per_m3": Field(unit="kg/m^3", description="hub material", **_POS),
    "R1_m": _length("hub outer radius (airfoil root)"),
    "R2_m": _length("outer radius of the recesses"),
    "R3_m": _length("bore radius"),
    "D1_m": _length("hub axial length"),
    "D2_m": _length("axial length of each outer recess"),
    "D3_m": Field(unit="m", nonnegative=True, description="axial spacing that places the recesses (eq. 87)"),
    "D4_m": _length("axial length of each inner recess"),
}

_REFERENCE_SCHEMA = {
    "name": Field(kind="str", required=False, description="reference engine"),
    "hub_mass_kg": Field(unit="kg", **_POS),
    "airfoil_mass_kg": Field(unit="kg", **_POS),
    "airfoil_count": Field(kind="int", **_POS),
    "airfoils_lost": Field(kind="int", **_POS),
    "diameter_m": _length("fan diameter"),
    "airfoil_length_m": _length("airfoil span"),
    "airfoil_cm_fraction": Field(unit="-", positive=True, maximum=1.0, exclusive_maximum=True),
    "polar_inertia_kg_m2": Field(unit="kg m^2", **_POS),
    "transverse_inertia_kg_m2": Field(unit="kg m^2", **_POS),
    "shaft_a_inner_radius_m": _length("part A bore"),
    "shaft_a_outer_radius_m": _length("part A outer radius"),
    "shaft_b_inner_radius_m": _length("part B bore"),
    "shaft_b_outer_radius_m": _length("part B outer radius"),
    "bearing_stiffness_N_per_m": Field(unit="N/m", description="k_RB = k_FB", **_POS),
    "operating_speed_rad_s": Field(unit="rad/s", **_POS),
}

FAN_SCHEMAS = {
    "direct": {
        **_FAN_COMMON,
        "hub_mass_kg": Field(unit="kg", description="hub incl. blade roots", **_POS),
        "polar_inertia_kg_m2": Field(unit="kg m^2", description="Jp after the loss", **_POS),
        "transverse_inertia_kg_m2": Field(unit="kg m^2", description="Jt after the loss", **_POS),
        "diameter_m": _length("fan (tip) diameter D_fan"),
    },
    "geometry": {
        **_FAN_COMMON,
        "airfoil_width_m": _length("airfoil width B (thickness 0.05 B)"),
        "hub": Table(_HUB_SCHEMA, description="hub geometry, fig. 16"),
    },
    "scaled": {
        **_FAN_COMMON,
        "diameter_m": _length("fan (tip) diameter D_fan"),
        "reference": Table(_REFERENCE_SCHEMA, description="reference engine, eqs. 104-110"),
    },
}

MOUNTS_SCHEMA = {
    "L1_m": _length("fan plane forward of the moment point T (fig. 25)"),
    "L2_m": _length("front bearing forward of T"),
    "L3_m": _length("front mount forward of T"),
    "L4_m": Field(unit="m", description="engine centre of gravity aft of T"),
    "L5_m": _length("rear bearing aft of T"),
    "L6_m": _length("rear mount aft of T"),
    "L7_m": Field(unit="m", description="thrust-line offset from T"),
    "thrust_angle_rad": Field(unit="rad", minimum=-1.5, maximum=1.5, description="thrust-link angle theta"),
    "net_thrust_N": Field(unit="N", nonnegative=True, description="net thrust F_N"),
    "engine_mass_kg": Field(unit="kg", description="engine mass", **_POS),
    "gravity_m_per_s2": Field(unit="m/s^2", description="g", **_POS),
}


def _top_schema(method: str) -> dict:
    scaled = method == "scaled"
    return {
        "name": Field(kind="str", description="layout name used in reports"),
        "description": Field(kind="str", required=False, description="free text"),
        "rotor": Table(ROTOR_SCHEMA),
        "shaft": Table({"a": Table(_shaft_part_schema()),
                        "b": Table(_shaft_part_schema(radii_required=not scaled))}),
        "bearings": Table(_bearings_schema(required=not scaled), required=not scaled),
        "fan": Table(FAN_SCHEMAS[method]),
        "mounts": Table(MOUNTS_SCHEMA),
    }


#: The seven design variables of ``sizer size`` and where the layout file holds them.
DESIGN_KEYS = {
    "shaft_a_outer_radius_m": "shaft.a.outer_radius_m",
    "shaft_a_wall_m": None,
    "shaft_b_outer_radius_m": "shaft.b.outer_radius_m",
    "shaft_b_wall_m": None,
    "bearing_rear_stiffness_N_per_m": "bearings.rear_stiffness_N_per_m",
    "bearing_front_stiffness_N_per_m": "bearings.front_stiffness_N_per_m",
    "bearing_span_m": "rotor.bearing_span_m",
}


@dataclass(frozen=True)
class Architecture:
    """A validated engine layout.

    Attributes
    ----------
    name : layout name
    source : file it came from ("<dict>" when built in memory)
    sha256 : of the file's bytes ("" when built in memory)
    data : the validated input tree (defaults filled in)
    fan : resolved fan mass properties
    parameters : the flat SI parameter set of the model
    """

    name: str
    source: str
    sha256: str
    data: Mapping[str, Any]
    fan: fan_model.FanMassProperties
    parameters: RotorParameters
    description: str = ""
    raw: Mapping[str, Any] | None = None   # the parsed file before validation (what-if re-validates it)

    @property
    def fan_method(self) -> str:
        return self.data["fan"]["method"]

    def design(self) -> dict:
        """The layout's values of the seven design variables (plus inner radii) [SI]."""
        p = self.parameters
        return {
            "shaft_a_outer_radius_m": p.shaft_a_outer_radius_m,
            "shaft_a_wall_m": p.shaft_a_outer_radius_m - p.shaft_a_inner_radius_m,
            "shaft_b_outer_radius_m": p.shaft_b_outer_radius_m,
            "shaft_b_wall_m": p.shaft_b_outer_radius_m - p.shaft_b_inner_radius_m,
            "bearing_rear_stiffness_N_per_m": p.bearing_rear_stiffness_N_per_m,
            "bearing_front_stiffness_N_per_m": p.bearing_front_stiffness_N_per_m,
            "bearing_span_m": p.span_m,
            "shaft_a_inner_radius_m": p.shaft_a_inner_radius_m,
            "shaft_b_inner_radius_m": p.shaft_b_inner_radius_m,
        }

    def inputs_table(self) -> list[tuple[str, Any, str]]:
        """Every input as (dotted key, value, unit) for reports."""
        rows: list[tuple[str, Any, str]] = []
        schema = _top_schema(self.fan_method)

        def walk(node, spec, prefix):
            for key, value in node.items():
                sub = spec.get(key) if isinstance(spec, Mapping) else None
                if isinstance(value, dict):
                    walk(value, sub.fields if isinstance(sub, Table) else {}, f"{prefix}{key}.")
                else:
                    unit = sub.unit if isinstance(sub, Field) else ""
                    rows.append((f"{prefix}{key}", value, unit))

        walk(self.data, schema, "")
        return rows


def _check(condition, source, key, value, allowed):
    if not condition:
        raise InputError(source, key, value, allowed)


def _resolve_fan(source, data):
    fan, rotor, shaft = data["fan"], data["rotor"], data["shaft"]
    _check(fan["airfoil_count"] - fan["airfoils_lost"] >= 3, source, "fan.airfoils_lost", fan["airfoils_lost"],
           f"at least 3 airfoils must remain of fan.airfoil_count = {fan['airfoil_count']} (eqs. 88-94 spread the "
           "remaining airfoils evenly round the hub)")
    common = dict(airfoil_mass_kg=fan["airfoil_mass_kg"], airfoil_count=fan["airfoil_count"],
                  airfoils_lost=fan["airfoils_lost"], airfoil_length_m=fan["airfoil_length_m"],
                  airfoil_cm_fraction=fan["airfoil_cm_fraction"])
    method = fan["method"]
    if method == "direct":
        return fan_model.direct_fan(hub_mass_kg=fan["hub_mass_kg"], polar_inertia_kg_m2=fan["polar_inertia_kg_m2"],
                                    transverse_inertia_kg_m2=fan["transverse_inertia_kg_m2"],
                                    fan_diameter_m=fan["diameter_m"], **common), None
    if method == "geometry":
        hub = fan["hub"]
        _check(hub["R3_m"] < hub["R2_m"], source, "fan.hub.R3_m", hub["R3_m"],
               f"bore radius must be less than fan.hub.R2_m = {hub['R2_m']}")
        _check(hub["R2_m"] < hub["R1_m"], source, "fan.hub.R2_m", hub["R2_m"],
               f"recess radius must be less than fan.hub.R1_m = {hub['R1_m']}")
        _check(2 * (hub["D2_m"] + hub["D4_m"]) < hub["D1_m"], source, "fan.hub.D1_m", hub["D1_m"],
               "hub length must exceed the four recesses, 2 (D2 + D4)")
        props = fan_model.geometry_fan(hub=dict(hub), airfoil_width_m=fan["airfoil_width_m"], **common)
        if not (props.hub_mass_kg > 0 and props.transverse_inertia_kg_m2 > 0):
            raise InputError(source, "fan.hub", allowed=f"the recesses remove more than the hub: hub mass "
                             f"{props.hub_mass_kg:.4g} kg; check R1..R3 and D1..D4", has_value=False)
        return props, None
    ref = fan["reference"]
    _check(ref["airfoil_count"] - ref["airfoils_lost"] >= 3, source, "fan.reference.airfoils_lost",
           ref["airfoils_lost"], f"at least 3 airfoils must remain of fan.reference.airfoil_count = "
           f"{ref['airfoil_count']}")
    for part in ("a", "b"):
        _check(ref[f"shaft_{part}_inner_radius_m"] < ref[f"shaft_{part}_outer_radius_m"], source,
               f"fan.reference.shaft_{part}_inner_radius_m", ref[f"shaft_{part}_inner_radius_m"],
               f"must be less than fan.reference.shaft_{part}_outer_radius_m")
    scaled = fan_model.scaled_fan(reference=dict(ref), fan_diameter_m=fan["diameter_m"],
                                  shaft_a_inner_radius_m=shaft["a"]["inner_radius_m"],
                                  shaft_a_outer_radius_m=shaft["a"]["outer_radius_m"],
                                  operating_speed_rad_s=rotor["operating_speed_rad_s"], **common)
    return scaled.fan, scaled


def architecture_from_dict(data: Mapping, source: str = "<dict>", sha256: str = "") -> Architecture:
    """Validate a layout tree (as parsed from TOML) and resolve the fan and parameters."""
    if not isinstance(data, Mapping):
        raise InputError(source, allowed="expected a TOML table at the top level")
    fan_raw = data.get("fan")
    method = fan_raw.get("method") if isinstance(fan_raw, Mapping) else None
    if method not in FAN_SCHEMAS:
        if not isinstance(fan_raw, Mapping):
            raise InputError(source, "fan", allowed="missing; required: a [fan] table", has_value=False)
        if "method" not in fan_raw:
            raise InputError(source, "fan.method", allowed='missing; required: one of "direct", "geometry", '
                             '"scaled"', has_value=False)
        raise InputError(source, "fan.method", method, 'one of "direct", "geometry", "scaled"')
    tree = validate(source, data, _top_schema(method))
    fan_props, scaled = _resolve_fan(source, tree)

    shaft_b = dict(tree["shaft"]["b"])
    bearings = dict(tree.get("bearings", {}))
    if scaled is not None:
        # eq. 108 and eq. 110 supply what the file leaves out
        if ("inner_radius_m" in shaft_b) != ("outer_radius_m" in shaft_b):
            raise InputError(source, "shaft.b", allowed="give both radii or neither (neither: scaled, eq. 108)",
                             has_value=False)
        shaft_b.setdefault("inner_radius_m", scaled.shaft_b_inner_radius_m)
        shaft_b.setdefault("outer_radius_m", scaled.shaft_b_outer_radius_m)
        if len(bearings) == 1:
            raise InputError(source, "bearings", allowed="give both stiffnesses or neither (neither: scaled, "
                             "eq. 110)", has_value=False)
        bearings.setdefault("rear_stiffness_N_per_m", scaled.bearing_stiffness_N_per_m)
        bearings.setdefault("front_stiffness_N_per_m", scaled.bearing_stiffness_N_per_m)
        tree["shaft"]["b"], tree["bearings"] = shaft_b, bearings
    shaft_a = tree["shaft"]["a"]
    for part, values in (("a", shaft_a), ("b", shaft_b)):
        _check(values["inner_radius_m"] < values["outer_radius_m"], source, f"shaft.{part}.inner_radius_m",
               values["inner_radius_m"], f"must be less than shaft.{part}.outer_radius_m = "
               f"{values['outer_radius_m']}")

    rotor, mounts = tree["rotor"], tree["mounts"]
    params = RotorParameters(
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
        bearing_rear_stiffness_N_per_m=bearings["rear_stiffness_N_per_m"],
        bearing_front_stiffness_N_per_m=bearings["front_stiffness_N_per_m"],
        fan_mass_kg=fan_props.mass_kg,
        fan_polar_inertia_kg_m2=fan_props.polar_inertia_kg_m2,
        fan_transverse_inertia_kg_m2=fan_props.transverse_inertia_kg_m2,
        eccentricity_m=fan_props.eccentricity_m,
        operating_speed_rad_s=rotor["operating_speed_rad_s"],
        lp_shaft_torque_Nm=rotor["lp_shaft_torque_Nm"],
        mounts=MountGeometry(**mounts),
    )
    return Architecture(name=tree["name"], source=str(source), sha256=sha256, data=tree, fan=fan_props,
                        parameters=params, description=tree.get("description", ""), raw=copy.deepcopy(dict(data)))


def load_architecture(path, overrides: Mapping[str, Any] | None = None) -> Architecture:
    """Load and validate a layout file; ``overrides`` maps dotted keys to new values.

    Raises
    ------
    InputError : for any mistake in the file or an override (names file, key, value)
    """
    path = Path(path)
    data = load_toml(path)
    sha = hashlib.sha256(path.read_bytes()).hexdigest()
    if overrides:
        data = apply_overrides(data, overrides, str(path))
    return architecture_from_dict(data, source=str(path), sha256=sha)


def apply_overrides(data: Mapping, overrides: Mapping[str, Any], source: str) -> dict:
    """Return a copy of ``data`` with dotted-key overrides applied (keys must exist in tables)."""
    tree = copy.deepcopy(dict(data))
    for dotted, value in overrides.items():
        parts = dotted.split(".")
        node = tree
        for part in parts[:-1]:
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            if not isinstance(child, dict):
                raise InputError(source, dotted, value, f"{part} is not a table")
            node = child
        node[parts[-1]] = value
    return tree
