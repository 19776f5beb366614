"""Engine-layout files (``architectures/*.toml``): schema, validation, loading.

A layout file gives the LP rotor (bearing span, overhang, FBO speed, shaft
torque), the two shaft parts, the bearings, the fan (``direct``, ``geometry``
or ``scaled``, see :mod:`sizer.model.fan`) and the mount geometry of fig. 25.
Every key carries its SI unit in its name. See README "Layout files".
"""

from __future__ import annotations

import copy
import hashlib
import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ._schema import QUANTITIES, Field, Table, TableList, apply_overrides, collecting_warnings, load_toml, validate
from .errors import InputError, InputWarning, blame_override
from .design import derived_geometry, design_of, variables_for
from .model import MountGeometry, RotorParameters
from .model import fan as fan_model
from .model.fe.rotor import Bearing, Disk, MountLayout, Point, RotorModel, Segment

_IDENT = re.compile(r"^[a-z][a-z0-9_]*$")


def _QUANTITY_WHAT(quantity: str) -> str:
    return QUANTITIES[quantity][3]

_POS = dict(positive=True)


def _length(description):
    return Field(unit="m", description=description, quantity="length", **_POS)


ROTOR_SCHEMA = {
    "bearing_span_m": _length("rear to front bearing, Lbf = alpha L"),
    "overhang_m": _length("front bearing to fan centre of mass, Lff = beta L"),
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

#: Poisson's ratio when a layout gives none: steels and titanium alloys are 0.29-0.33.
DEFAULT_POISSON_RATIO = 0.3
#: FE mesh of the two-part form: elements in part A and part B (see docs/fe_model.md for
#: the convergence that justifies them).
DEFAULT_ELEMENTS = {"a": 16, "b": 8}
#: Explicit segments without an element count: one element per this length, at least 2.
DEFAULT_ELEMENT_LENGTH_M = 0.1
ELEMENT_THEORIES = ("timoshenko", "rayleigh", "euler-bernoulli")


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
    damping = dict(unit="N s/m", required=False, default=0.0, nonnegative=True, quantity="damping")
    stiffness = dict(unit="N/m", quantity="stiffness", **_POS)
    return {
        "rear_stiffness_N_per_m": Field(required=required, description="k_RB", **stiffness),
        "front_stiffness_N_per_m": Field(required=required, description="k_FB, post-fuse", **stiffness),
        "rear_damping_Ns_per_m": Field(description="rear squeeze-film damper c (FE model)", **damping),
        "front_damping_Ns_per_m": Field(description="front squeeze-film damper c (FE model)", **damping),
        "front_intact_stiffness_N_per_m": Field(required=False, description="front support stiffness before the "
                                                "fuse breaks", **stiffness),
        "front_fuse_load_N": Field(unit="N", required=False, positive=True, quantity="force_limit",
                                   description="front-bearing load at which the fuse breaks"),
    }


MESH_SCHEMA = {
    "element": Field(kind="str", required=False, default="timoshenko", choices=ELEMENT_THEORIES,
                     description="beam theory of the shaft elements"),
    "shaft_a_elements": Field(kind="int", required=False, default=DEFAULT_ELEMENTS["a"], minimum=1, maximum=400,
                              description="FE elements in part A"),
    "shaft_b_elements": Field(kind="int", required=False, default=DEFAULT_ELEMENTS["b"], minimum=1, maximum=400,
                              description="FE elements in part B"),
}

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
    "stiffness_N_per_m": Field(unit="N/m", description="support stiffness (post-fuse for a fused bearing)",
                               quantity="stiffness", **_POS),
    "damping_Ns_per_m": Field(unit="N s/m", required=False, default=0.0, nonnegative=True, quantity="damping",
                              description="squeeze-film damper c"),
    "intact_stiffness_N_per_m": Field(unit="N/m", required=False, positive=True, quantity="stiffness",
                                      description="support stiffness before the fuse breaks"),
    "fuse_load_N": Field(unit="N", required=False, positive=True, quantity="force_limit",
                         description="load at which the fuse breaks"),
}
EXPLICIT_ROTOR_SCHEMA = {
    "operating_speed_rad_s": ROTOR_SCHEMA["operating_speed_rad_s"],
    "lp_shaft_torque_Nm": ROTOR_SCHEMA["lp_shaft_torque_Nm"],
    "idle_speed_rad_s": ROTOR_SCHEMA["idle_speed_rad_s"],
    "windmill_band_rad_s": ROTOR_SCHEMA["windmill_band_rad_s"],
    "windmill_speed_rad_s": ROTOR_SCHEMA["windmill_speed_rad_s"],
    "fan_at": Field(kind="str", description='station of the fan disk: "<segment>.start" or "<segment>.end"'),
    "element": MESH_SCHEMA["element"],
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


_FAN_COMMON = {
    "method": Field(kind="str", choices=("direct", "geometry", "scaled"),
                    description="how the fan mass properties are obtained"),
    "airfoil_count": Field(kind="int", description="airfoils on the intact fan", quantity="count", **_POS),
    "airfoils_lost": Field(kind="int", description="airfoils released at FBO", quantity="count", **_POS),
    "airfoil_mass_kg": Field(unit="kg", description="mass of one airfoil (90 % of a blade)", quantity="mass",
                             **_POS),
    "airfoil_length_m": _length("airfoil span L_af"),
    "airfoil_cm_fraction": Field(unit="-", positive=True, maximum=1.0, exclusive_maximum=True,
                                 description="airfoil centre of mass, fraction of L_af from the root"),
}

_HUB_SCHEMA = {
    "density_kg_per_m3": Field(unit="kg/m^3", description="hub material", quantity="density", **_POS),
    "R1_m": _length("hub outer radius (airfoil root)"),
    "R2_m": _length("outer radius of the recesses"),
    "R3_m": _length("bore radius"),
    "D1_m": _length("hub axial length"),
    "D2_m": _length("axial length of each outer recess"),
    "D3_m": Field(unit="m", nonnegative=True, quantity="offset",
                  description="axial spacing that places the recesses (eq. 87)"),
    "D4_m": _length("axial length of each inner recess"),
}

_REFERENCE_SCHEMA = {
    "name": Field(kind="str", required=False, description="reference engine"),
    "hub_mass_kg": Field(unit="kg", quantity="mass", **_POS),
    "airfoil_mass_kg": Field(unit="kg", quantity="mass", **_POS),
    "airfoil_count": Field(kind="int", quantity="count", **_POS),
    "airfoils_lost": Field(kind="int", quantity="count", **_POS),
    "diameter_m": _length("fan diameter"),
    "airfoil_length_m": _length("airfoil span"),
    "airfoil_cm_fraction": Field(unit="-", positive=True, maximum=1.0, exclusive_maximum=True),
    "polar_inertia_kg_m2": Field(unit="kg m^2", quantity="inertia", **_POS),
    "transverse_inertia_kg_m2": Field(unit="kg m^2", quantity="inertia", **_POS),
    "shaft_a_inner_radius_m": _length("part A bore"),
    "shaft_a_outer_radius_m": _length("part A outer radius"),
    "shaft_b_inner_radius_m": _length("part B bore"),
    "shaft_b_outer_radius_m": _length("part B outer radius"),
    "bearing_stiffness_N_per_m": Field(unit="N/m", description="k_RB = k_FB", quantity="stiffness", **_POS),
    "operating_speed_rad_s": Field(unit="rad/s", quantity="speed", **_POS),
}

FAN_SCHEMAS = {
    "direct": {
        **_FAN_COMMON,
        "hub_mass_kg": Field(unit="kg", description="hub incl. blade roots", quantity="mass", **_POS),
        "polar_inertia_kg_m2": Field(unit="kg m^2", description="Jp after the loss", quantity="inertia", **_POS),
        "transverse_inertia_kg_m2": Field(unit="kg m^2", description="Jt after the loss", quantity="inertia",
                                          **_POS),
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
    "L4_m": Field(unit="m", quantity="offset", description="engine centre of gravity aft of T"),
    "L5_m": _length("rear bearing aft of T"),
    "L6_m": _length("rear mount aft of T"),
    "L7_m": Field(unit="m", quantity="offset", description="thrust-line offset from T"),
    "thrust_angle_rad": Field(unit="rad", minimum=-1.5, maximum=1.5, description="thrust-link angle theta"),
    "net_thrust_N": Field(unit="N", nonnegative=True, quantity="force", description="net thrust F_N"),
    "engine_mass_kg": Field(unit="kg", description="engine mass", quantity="mass", **_POS),
    "gravity_m_per_s2": Field(unit="m/s^2", description="g", quantity="gravity", **_POS),
}


def _top_schema(method: str, form: str = "two-part") -> dict:
    """Schema of a layout file: the two-part NSA form or the explicit segment form."""
    common = {
        "name": Field(kind="str", description="layout name used in reports"),
        "description": Field(kind="str", required=False, description="free text"),
        "fan": Table(FAN_SCHEMAS[method]),
    }
    if form == "explicit":
        return {**common, "rotor": Table(EXPLICIT_ROTOR_SCHEMA), "mounts": Table(EXPLICIT_MOUNTS_SCHEMA)}
    scaled = method == "scaled"
    return {
        **common,
        "rotor": Table(ROTOR_SCHEMA),
        "shaft": Table({"a": Table(_shaft_part_schema()),
                        "b": Table(_shaft_part_schema(radii_required=not scaled))}),
        "bearings": Table(_bearings_schema(required=not scaled), required=not scaled),
        "mounts": Table(MOUNTS_SCHEMA),
        "mesh": Table(MESH_SCHEMA, required=False, description="FE mesh of the two-part shaft"),
    }


def layout_form(data: Mapping) -> str:
    """"explicit" when the rotor is given as [[rotor.segment]] tables, else "two-part"."""
    rotor = data.get("rotor") if isinstance(data, Mapping) else None
    return "explicit" if isinstance(rotor, Mapping) and "segment" in rotor else "two-part"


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
    rotor : the rotor as the FE model sees it (segments, disks, bearings, mounts)
    parameters : the flat SI parameter set of the reduced (thesis) model, or None when the
        layout is not the two-part overhung rotor the closed form describes
    form : "two-part" (the thesis's NSA form) or "explicit" ([[rotor.segment]] tables)
    overrides : (dotted key, value) pairs applied on top of the file (``--set``)
    """

    name: str
    source: str
    sha256: str
    data: Mapping[str, Any]
    fan: fan_model.FanMassProperties
    parameters: RotorParameters | None
    rotor: RotorModel = None
    description: str = ""
    raw: Mapping[str, Any] | None = None   # the parsed file before validation (what-if re-validates it)
    form: str = "two-part"
    length_variables: Mapping[str, str] = field(default_factory=dict)
    overrides: tuple = ()
    #: values allowed but unlikely to be meant (:class:`~sizer.errors.InputWarning`), found while
    #: validating; the command line prints them
    warnings: tuple = field(default=(), compare=False, repr=False)

    @property
    def fan_method(self) -> str:
        return self.data["fan"]["method"]

    @property
    def has_reduced_model(self) -> bool:
        return self.parameters is not None

    @property
    def idle_speed_rad_s(self) -> float | None:
        return self.data["rotor"].get("idle_speed_rad_s")

    @property
    def windmill_band_rad_s(self) -> tuple | None:
        band = self.data["rotor"].get("windmill_band_rad_s")
        return tuple(band) if band else None

    @property
    def windmill_speed_rad_s(self) -> float | None:
        return self.data["rotor"].get("windmill_speed_rad_s")

    def variables(self, model: str = "fe") -> tuple:
        """The design variables of this layout (``reduced``: the seven of the thesis model)."""
        allv = variables_for(self.rotor, dict(self.length_variables))
        if model == "reduced":
            return tuple(v for v in allv if v.kind != "damping")
        return allv

    def design(self, model: str = "reduced", rotor=None) -> dict:
        """The layout's values of the design variables plus every inner radius [SI]; those of
        ``rotor`` (this layout's rotor with another design applied) if given."""
        rotor = self.rotor if rotor is None else rotor
        values = {k: float(v) for k, v in design_of(rotor, self.variables(model)).items()}
        values.update({k: float(v) for k, v in derived_geometry(rotor).items()})
        return values

    def _leaves(self):
        """Every input leaf as (dotted key, value, its schema Field or None), in file order."""
        def walk(node, spec, prefix):
            for key, value in node.items():
                sub = spec.get(key) if isinstance(spec, Mapping) else None
                if isinstance(value, dict):
                    yield from walk(value, sub.fields if isinstance(sub, Table) else {}, f"{prefix}{key}.")
                elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
                    fields_ = sub.fields if isinstance(sub, TableList) else {}
                    for i, item in enumerate(value):
                        yield from walk(item, fields_, f"{prefix}{key}[{i}].")
                else:
                    yield f"{prefix}{key}", value, sub if isinstance(sub, Field) else None

        yield from walk(self.data, _top_schema(self.fan_method, self.form), "")

    def extreme_inputs(self, count: int = 3) -> list[tuple[str, float, str]]:
        """The inputs nearest an end of their quantity class's physical range, as
        (dotted key, value, "near the top|bottom of <what>'s range"), nearest first: the
        likely cause when the model gives a non-finite result."""
        scored = []
        for key, value, field_ in self._leaves():
            if field_ is None or not field_.quantity or not isinstance(value, (int, float)) \
                    or isinstance(value, bool):
                continue
            lo, hi = field_.physical_range()
            if lo <= 0 or value <= 0 or field_.kind != "float":
                continue
            width = math.log10(hi / lo)
            low, high = math.log10(value / lo) / width, math.log10(hi / value) / width
            what = _QUANTITY_WHAT(field_.quantity)
            scored.append((min(low, high), key, float(value),
                           f"near the {'bottom' if low < high else 'top'} of the range of {what}"))
        scored.sort()
        return [(k, v, why) for score, k, v, why in scored[:count] if score < 0.1]

    def inputs_table(self) -> list[tuple[str, Any, str]]:
        """Every input as (dotted key, value, unit) for reports."""
        return [(key, value, field_.unit if field_ is not None else "") for key, value, field_ in self._leaves()]


def _check(condition, source, key, value, allowed):
    if isinstance(condition, np.ndarray):       # a batch of samples (sizer.uncertainty): every one
        condition = bool(condition.all())
    if not condition:
        raise InputError(source, key, value, allowed)


def _check_bore(source, prefix, values, overrides=(), inner="inner_radius_m", outer="outer_radius_m"):
    """The bore inside the outer radius. The error names the outer radius when it is the one
    given with --set (or the one outside its class's range of a shaft), else the bore."""
    if values[inner] < values[outer]:
        return
    changed = set(dict(overrides))
    if f"{prefix}{outer}" in changed and f"{prefix}{inner}" not in changed:
        raise InputError(source, f"{prefix}{outer}", values[outer],
                         f"must be greater than {prefix}{inner} = {values[inner]:g} (the bore)")
    raise InputError(source, f"{prefix}{inner}", values[inner],
                     f"must be less than {prefix}{outer} = {values[outer]:g}")


#: the speeds a layout may give besides redline, each below it, and why
_BELOW_REDLINE = (
    ("windmill_speed_rad_s", ("the run-down after the release ends at the windmill speed (above redline it would "
                              "be a run-up)")),
    ("windmill_band_rad_s", "the damaged fan windmills after the shutdown, below redline"),
    ("idle_speed_rad_s", "ground idle is the low end of the operating range that redline tops"),
)


def _check_speeds(source, rotor, overrides=()):
    """The windmill speed and band and the idle speed below the FBO speed. The error names redline
    when it is the one given with --set."""
    redline = rotor["operating_speed_rad_s"]
    changed = set(dict(overrides))
    for key, why in _BELOW_REDLINE:
        if key not in rotor:
            continue
        value = rotor[key]
        top = value[1] if key == "windmill_band_rad_s" else value
        if np.all(np.asarray(top) < redline):
            continue
        if "rotor.operating_speed_rad_s" in changed and f"rotor.{key}" not in changed:
            shown = f"[{value[0]:g}, {value[1]:g}]" if key == "windmill_band_rad_s" else f"{float(value):g}"
            raise InputError(source, "rotor.operating_speed_rad_s", redline, f"above rotor.{key} = {shown} rad/s: "
                             f"{why}")
        raise InputError(source, f"rotor.{key}", value, f"below the FBO speed rotor.operating_speed_rad_s = "
                         f"{float(redline):g} rad/s: {why}")


def _check_derived_fan(source, props, method):
    """The fan's mass properties as the method derives them, within the physical ranges."""
    for name, value, quantity in (("mass", props.mass_kg, "mass"), ("Jp", props.polar_inertia_kg_m2, "inertia"),
                                  ("Jt", props.transverse_inertia_kg_m2, "inertia"),
                                  ("eccentricity", props.eccentricity_m, "clearance")):
        lo, hi, unit, what = QUANTITIES[quantity]
        values = np.atleast_1d(np.asarray(value, dtype=float))      # a batch of samples too
        bad = ~(np.isfinite(values) & (values >= lo) & (values <= hi))
        if np.any(bad):
            value = float(values[np.argmax(bad)])
            raise InputError(source, "fan", allowed=f'the "{method}" method gives a fan {name} of {value:.4g} {unit}, '
                             f"outside the range of {what} ({lo:g} to {hi:g} {unit}); check the [fan] values",
                             has_value=False)


def _resolve_fan(source, data, overrides=()):
    props, scaled = _resolve_fan_method(source, data, overrides)
    _check_derived_fan(source, props, data["fan"]["method"])
    if scaled is not None:
        for key, value, quantity in (("shaft_b_inner_radius_m", scaled.shaft_b_inner_radius_m, "bore"),
                                     ("shaft_b_outer_radius_m", scaled.shaft_b_outer_radius_m, "radius"),
                                     ("bearing_stiffness_N_per_m", scaled.bearing_stiffness_N_per_m, "stiffness")):
            lo, hi, unit, what = QUANTITIES[quantity]
            if not (math.isfinite(value) and lo <= value <= hi):
                raise InputError(source, "fan.reference", allowed=f"scaling the reference engine gives {key} = "
                                 f"{value:.4g} {unit}, outside the range of {what} ({lo:g} to {hi:g} {unit})",
                                 has_value=False)
    return props, scaled


def _resolve_fan_method(source, data, overrides=()):
    fan, rotor, shaft = data["fan"], data["rotor"], data.get("shaft")
    _check(fan["airfoil_count"] - fan["airfoils_lost"] >= 3, source, "fan.airfoils_lost", fan["airfoils_lost"],
           f"at least 3 airfoils must remain of fan.airfoil_count = {fan['airfoil_count']} (eqs. 88-94 spread the "
           "remaining airfoils evenly round the hub)")
    common = dict(airfoil_mass_kg=fan["airfoil_mass_kg"], airfoil_count=fan["airfoil_count"],
                  airfoils_lost=fan["airfoils_lost"], airfoil_length_m=fan["airfoil_length_m"],
                  airfoil_cm_fraction=fan["airfoil_cm_fraction"])
    method = fan["method"]
    if method in ("direct", "scaled"):
        _check(fan["airfoil_length_m"] < fan["diameter_m"] / 2, source, "fan.airfoil_length_m", fan["airfoil_length_m"],
               f"must be less than the fan's tip radius, fan.diameter_m / 2 = {fan['diameter_m'] / 2:g} (the airfoil "
               "stands on the hub)")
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
        if not (np.all(props.hub_mass_kg > 0) and np.all(props.transverse_inertia_kg_m2 > 0)):
            raise InputError(source, "fan.hub", allowed=f"the recesses remove more than the hub: hub mass "
                             f"{props.hub_mass_kg:.4g} kg; check R1..R3 and D1..D4", has_value=False)
        return props, None
    ref = fan["reference"]
    _check(ref["airfoil_count"] - ref["airfoils_lost"] >= 3, source, "fan.reference.airfoils_lost",
           ref["airfoils_lost"], f"at least 3 airfoils must remain of fan.reference.airfoil_count = "
           f"{ref['airfoil_count']}")
    for part in ("a", "b"):
        _check_bore(source, "fan.reference.", ref, overrides, f"shaft_{part}_inner_radius_m",
                    f"shaft_{part}_outer_radius_m")
    scaled = fan_model.scaled_fan(reference=dict(ref), fan_diameter_m=fan["diameter_m"],
                                  shaft_a_inner_radius_m=shaft["a"]["inner_radius_m"],
                                  shaft_a_outer_radius_m=shaft["a"]["outer_radius_m"],
                                  operating_speed_rad_s=rotor["operating_speed_rad_s"], **common)
    return scaled.fan, scaled


def _nsa_rotor(tree: Mapping, fan_props, params: RotorParameters) -> RotorModel:
    """The two-part overhung rotor as an FE rotor: rear bearing, part A, front bearing, part B, fan.

    The mounts of fig. 25 are tied to the bearings: the thrust point T, the front mount
    and the centre of gravity keep their distances to the front bearing (L2, L2 - L3,
    L2 + L4), the rear mount its distance to the rear bearing (L6 - L5). A longer span
    therefore moves the rear mount aft with the rear bearing.
    """
    shaft, bearings, mesh = tree["shaft"], tree["bearings"], tree.get("mesh", {})
    elements = {"a": mesh.get("shaft_a_elements", DEFAULT_ELEMENTS["a"]),
                "b": mesh.get("shaft_b_elements", DEFAULT_ELEMENTS["b"])}
    segments = tuple(
        Segment(f"shaft_{part}", length, shaft[part]["inner_radius_m"], shaft[part]["outer_radius_m"],
                shaft[part]["youngs_modulus_Pa"], shaft[part].get("poisson_ratio", DEFAULT_POISSON_RATIO),
                shaft[part]["density_kg_per_m3"], elements[part])
        for part, length in (("a", params.span_m), ("b", params.overhang_m)))
    rear = Bearing("rear", 0, bearings["rear_stiffness_N_per_m"], bearings.get("rear_damping_Ns_per_m", 0.0))
    front = Bearing("front", 1, bearings["front_stiffness_N_per_m"], bearings.get("front_damping_Ns_per_m", 0.0),
                    bearings.get("front_intact_stiffness_N_per_m"), bearings.get("front_fuse_load_N"))
    m = params.mounts
    mounts = MountLayout(front=Point(1, -(m.L2_m - m.L3_m)), rear=Point(0, -(m.L6_m - m.L5_m)),
                         centre_of_gravity=Point(1, -(m.L2_m + m.L4_m)), thrust_point=Point(1, -m.L2_m),
                         thrust_offset_m=m.L7_m, thrust_angle_rad=m.thrust_angle_rad, net_thrust_N=m.net_thrust_N,
                         engine_mass_kg=m.engine_mass_kg, gravity_m_per_s2=m.gravity_m_per_s2)
    fan = Disk("fan", 2, fan_props.mass_kg, fan_props.polar_inertia_kg_m2, fan_props.transverse_inertia_kg_m2)
    return RotorModel(segments=segments, disks=(fan,), bearings=(rear, front), mounts=mounts,
                      station_names=("rear bearing", "front bearing", "fan"),
                      eccentricity_m=fan_props.eccentricity_m, operating_speed_rad_s=params.operating_speed_rad_s,
                      lp_shaft_torque_Nm=params.lp_shaft_torque_Nm, theory=mesh.get("element", "timoshenko"))


def _explicit_rotor(source, tree: Mapping, fan_props, overrides=()) -> tuple[RotorModel, dict]:
    """An explicit [[rotor.segment]] layout as an FE rotor, and its length variables."""
    rotor = tree["rotor"]
    segs = rotor["segment"]
    names = [s["name"] for s in segs]
    stations = {}
    for i, name in enumerate(names):
        _check(_IDENT.match(name), source, f"rotor.segment[{i}].name", name,
               "a lower-case identifier (letters, digits, _), starting with a letter")
        _check(names.count(name) == 1, source, f"rotor.segment[{i}].name", name, "each segment needs its own name")
        stations[f"{name}.start"] = i
        stations[f"{name}.end"] = i + 1
    allowed = ", ".join(f'"{k}"' for k in stations)

    def station(key, ref):
        _check(ref in stations, source, key, ref, f"a station: one of {allowed}")
        return stations[ref]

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
            _check(_IDENT.match(var) and var.endswith("_m"), source, f"rotor.segment[{i}].length_variable", var,
                   "an identifier ending in _m, e.g. bearing_span_m")
            _check(var not in length_variables.values(), source, f"rotor.segment[{i}].length_variable", var,
                   "each length variable names one segment")
            length_variables[s["name"]] = var
    disks = [Disk("fan", station("rotor.fan_at", rotor["fan_at"]), fan_props.mass_kg,
                  fan_props.polar_inertia_kg_m2, fan_props.transverse_inertia_kg_m2)]
    for i, d in enumerate(rotor.get("disk", [])):
        key = f"rotor.disk[{i}]"
        _check(_IDENT.match(d["name"]) and d["name"] != "fan", source, f"{key}.name", d["name"],
               'a lower-case identifier other than "fan" (the fan is [fan] at rotor.fan_at)')
        _check(all(x.name != d["name"] for x in disks), source, f"{key}.name", d["name"], "each disk needs its own name")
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
        bearings.append(Bearing(b["name"], st, b["stiffness_N_per_m"], b.get("damping_Ns_per_m", 0.0),
                                b.get("intact_stiffness_N_per_m"), b.get("fuse_load_N")))
    mo = tree["mounts"]
    points = {k: Point(station(f"mounts.{k}.at", mo[k]["at"]), mo[k].get("offset_m", 0.0))
              for k in ("front", "rear", "centre_of_gravity", "thrust_point")}
    mounts = MountLayout(front=points["front"], rear=points["rear"], centre_of_gravity=points["centre_of_gravity"],
                         thrust_point=points["thrust_point"], thrust_offset_m=mo["thrust_offset_m"],
                         thrust_angle_rad=mo["thrust_angle_rad"], net_thrust_N=mo["net_thrust_N"],
                         engine_mass_kg=mo["engine_mass_kg"], gravity_m_per_s2=mo["gravity_m_per_s2"])
    station_names = tuple([f"{names[0]}.start"] + [f"{n}.end" for n in names])
    model = RotorModel(segments=tuple(segments), disks=tuple(disks), bearings=tuple(bearings), mounts=mounts,
                       station_names=station_names, eccentricity_m=fan_props.eccentricity_m,
                       operating_speed_rad_s=rotor["operating_speed_rad_s"],
                       lp_shaft_torque_Nm=rotor["lp_shaft_torque_Nm"], theory=rotor.get("element", "timoshenko"))
    z_front, z_rear = model.point_z(mounts.front), model.point_z(mounts.rear)
    _check(z_front > z_rear, source, "mounts.front", mo["front"], "the front mount must lie forward of the rear mount")
    return model, length_variables


def architecture_from_dict(data: Mapping, source: str = "<dict>", sha256: str = "", overrides=(),
                           validated: bool = False) -> Architecture:
    """Validate a layout tree (as parsed from TOML) and resolve the fan, the FE rotor and,
    for the two-part form, the parameters of the reduced (thesis) model.

    validated : ``data`` is an already validated tree (``Architecture.data``), possibly with
        numpy arrays in its numeric leaves (a batch of samples, see :mod:`sizer.uncertainty`);
        the schema is not applied again, the cross-checks between keys are (on every sample)

    The result's ``warnings`` hold the values outside their typical range and a front support
    softer intact than after its fuse (none for an already validated tree).
    """
    if validated:
        return _architecture_from_dict(data, source, sha256, overrides, validated)
    with collecting_warnings() as found:
        arch = _architecture_from_dict(data, source, sha256, overrides, validated)
    return replace(arch, warnings=tuple(found) + _support_warnings(arch))


def _support_warnings(arch: Architecture) -> tuple:
    """A fused support whose intact stiffness is below its post-fuse one: allowed, but the fuse
    is there to soften the support, so the two are more likely swapped than meant."""
    out = []
    for i, b in enumerate(arch.rotor.bearings):
        if b.intact_stiffness_N_per_m is None or not b.intact_stiffness_N_per_m < b.stiffness_N_per_m:
            continue
        prefix = f"rotor.bearing[{i}]." if arch.form == "explicit" else f"bearings.{b.name}_"
        intact, after = f"{prefix}intact_stiffness_N_per_m", f"{prefix}stiffness_N_per_m"
        out.append(InputWarning(arch.source, intact, b.intact_stiffness_N_per_m, f"softer than the post-fuse "
                                f"{after} = {b.stiffness_N_per_m:g} N/m: an intact support is the stiffer one (its "
                                "fuse drops the stiffness 2-10 times); are the two swapped? Used as given "
                                "(--no-warnings hides this)"))
    return tuple(out)


def _architecture_from_dict(data: Mapping, source, sha256, overrides, validated) -> Architecture:
    if not isinstance(data, Mapping):
        raise InputError(source, allowed="expected a TOML table at the top level")
    fan_raw = data.get("fan")
    method = fan_raw.get("method") if isinstance(fan_raw, Mapping) else None
    if not isinstance(method, str) or method not in FAN_SCHEMAS:
        if "fan" in data and not isinstance(fan_raw, Mapping):
            raise InputError(source, "fan", fan_raw, "a table: [fan]")
        if not isinstance(fan_raw, Mapping):
            raise InputError(source, "fan", allowed="missing; required: a [fan] table", has_value=False)
        if "method" not in fan_raw:
            raise InputError(source, "fan.method", allowed='missing; required: one of "direct", "geometry", '
                             '"scaled"', has_value=False)
        raise InputError(source, "fan.method", method, 'one of "direct", "geometry", "scaled"')
    form = layout_form(data)
    if form == "explicit" and method == "scaled":
        raise InputError(source, "fan.method", method, 'the "scaled" method scales part B from part A (eq. 108) '
                         'and needs the two-part [shaft.a]/[shaft.b] form; use "direct" or "geometry"')
    tree = copy.deepcopy(dict(data)) if validated else validate(source, data, _top_schema(method, form))
    _check_speeds(source, tree["rotor"], overrides)
    if form == "explicit":
        fan_props, _ = _resolve_fan(source, tree, overrides)
        rotor_model, length_variables = _explicit_rotor(source, tree, fan_props, overrides)
        return Architecture(name=tree["name"], source=str(source), sha256=sha256, data=tree, fan=fan_props,
                            parameters=None, rotor=rotor_model, description=tree.get("description", ""),
                            raw=copy.deepcopy(dict(data)), form=form, length_variables=length_variables,
                            overrides=tuple(overrides))
    fan_props, scaled = _resolve_fan(source, tree, overrides)
    shaft_b = dict(tree["shaft"]["b"])
    bearings = dict(tree.get("bearings", {}))
    if scaled is not None:
        # eq. 108 and eq. 110 supply what the file leaves out
        if ("inner_radius_m" in shaft_b) != ("outer_radius_m" in shaft_b):
            raise InputError(source, "shaft.b", allowed="give both radii or neither (neither: scaled, eq. 108)",
                             has_value=False)
        shaft_b.setdefault("inner_radius_m", scaled.shaft_b_inner_radius_m)
        shaft_b.setdefault("outer_radius_m", scaled.shaft_b_outer_radius_m)
        if ("rear_stiffness_N_per_m" in bearings) != ("front_stiffness_N_per_m" in bearings):
            raise InputError(source, "bearings", allowed="give both stiffnesses or neither (neither: scaled, "
                             "eq. 110)", has_value=False)
        bearings.setdefault("rear_stiffness_N_per_m", scaled.bearing_stiffness_N_per_m)
        bearings.setdefault("front_stiffness_N_per_m", scaled.bearing_stiffness_N_per_m)
        tree["shaft"]["b"], tree["bearings"] = shaft_b, bearings
    shaft_a = tree["shaft"]["a"]
    for part, values in (("a", shaft_a), ("b", shaft_b)):
        _check_bore(source, f"shaft.{part}.", values, overrides)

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
        thesis_eccentricity_m=fan_props.thesis_eccentricity_m,
        operating_speed_rad_s=rotor["operating_speed_rad_s"],
        lp_shaft_torque_Nm=rotor["lp_shaft_torque_Nm"],
        mounts=MountGeometry(**mounts),
    )
    rotor_model = _nsa_rotor(tree, fan_props, params)
    return Architecture(name=tree["name"], source=str(source), sha256=sha256, data=tree, fan=fan_props,
                        parameters=params, rotor=rotor_model, description=tree.get("description", ""),
                        raw=copy.deepcopy(dict(data)), form=form, length_variables={"shaft_a": "bearing_span_m"},
                        overrides=tuple(overrides))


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
        data = apply_overrides(data, overrides, f"--set (for {path})")
    try:
        arch = architecture_from_dict(data, source=str(path), sha256=sha, overrides=tuple((overrides or {}).items()))
    except InputError as exc:
        raise blame_override(exc, path, overrides) from None
    if overrides and arch.warnings:
        arch = replace(arch, warnings=tuple(blame_override(w, path, overrides) for w in arch.warnings))
    return arch
