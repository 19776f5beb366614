"""The [fan] table of a layout file: its three methods' schemas and the fan they give.

``direct`` gives the mass properties, ``geometry`` derives them from the hub and airfoil
geometry (eqs. 82-96), ``scaled`` from a reference engine (eqs. 104-110, which also scale
part B's radii and the bearing stiffnesses of the two-part form). See :mod:`sizer.model.fan`.
"""

from __future__ import annotations

import math

import numpy as np

from .._schema import QUANTITY_RANGES, Field, Table
from .._schema import length_field as _length
from ..errors import InputError
from ..model import fan as fan_model
from .checks import check as _check
from .checks import check_bore as _check_bore

_POS = dict(positive=True)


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


def _check_derived_fan(source, props, method):
    """The fan's mass properties as the method derives them, within the physical ranges."""
    for name, value, quantity in (("mass", props.mass_kg, "mass"), ("Jp", props.polar_inertia_kg_m2, "inertia"),
                                  ("Jt", props.transverse_inertia_kg_m2, "inertia"),
                                  ("eccentricity", props.eccentricity_m, "clearance")):
        lo, hi, unit, what = QUANTITY_RANGES[quantity]
        values = np.atleast_1d(np.asarray(value, dtype=float))      # a batch of samples too
        bad = ~(np.isfinite(values) & (values >= lo) & (values <= hi))
        if np.any(bad):
            value = float(values[np.argmax(bad)])
            raise InputError(source, "fan", allowed=f'the "{method}" method gives a fan {name} of {value:.4g} {unit}, '
                             f"outside the range of {what} ({lo:g} to {hi:g} {unit}); check the [fan] values",
                             has_value=False)


def resolve_fan(source, data, overrides=()):
    props, scaled = _resolve_fan_method(source, data, overrides)
    _check_derived_fan(source, props, data["fan"]["method"])
    if scaled is not None:
        for key, value, quantity in (("shaft_b_inner_radius_m", scaled.shaft_b_inner_radius_m, "bore"),
                                     ("shaft_b_outer_radius_m", scaled.shaft_b_outer_radius_m, "radius"),
                                     ("bearing_stiffness_N_per_m", scaled.bearing_stiffness_N_per_m, "stiffness")):
            lo, hi, unit, what = QUANTITY_RANGES[quantity]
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

