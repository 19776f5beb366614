"""The schema of a constraint-set file and the meaning of each key.

The tables of keys (objectives, load cases, limits fixed and named after a bearing, strength,
design bounds) and the :data:`SCHEMA` that :func:`sizer.constraints.constraints_from_dict`
validates against. The ``[design.<variable>]`` patterns come from the design-variable
declarations (:data:`sizer.design.KINDS`), the same grammar as the layouts'.
"""

from __future__ import annotations

import dataclasses
import re

from .._schema import Field, PatternTable, Table
from ..design import KINDS, MATCH_ORDER, THESIS_VARIABLES
from ..quantities import REGISTRY
from ..quantities import active as active_quantities

#: objective -> (unit, which structure loads it is the peak of, description)
OBJECTIVES = {
    "peak_mount_load": ("N", "mounts", "largest |front or rear engine-mount load| (eqs. 134-135)"),
    "peak_bearing_load": ("N", "bearings", "largest |front or rear bearing load| (eqs. 128-129)"),
    "shaft_mass": ("kg", None, "mass of LP-shaft parts A and B"),
}
LOAD_CASE_CHOICES = ("static", "dynamic", "both")

#: [load_cases] defaults as the thesis argues (section 6): the static force is the
#: transient overshoot the bearings absorb, the dynamic force the steady load the
#: mounts carry. Deflection and strength use the sustained (dynamic) load.
LOAD_CASE_DEFAULTS = {"bearings": "static", "mounts": "dynamic", "bearing_deflection": "dynamic",
                      "shaft_strength": "dynamic"}

#: [limits] keys spelled out -> (unit, meaning): the registry's quantities the reduced model has
#: (:mod:`sizer.quantities` declares every limited quantity; the tables below come from it)
LIMITS = REGISTRY.fixed_keys("limits")

#: [limits.windmill] fixed keys (the bearing and mount keys follow LIMIT_PATTERNS)
WINDMILL_LIMITS = REGISTRY.fixed_keys("limits.windmill")

STRENGTH = {
    "shaft_a_allowable_stress_Pa": ("Pa", "allowable von Mises stress of part A at the front bearing"),
    "shaft_b_allowable_stress_Pa": ("Pa", "allowable von Mises stress of part B at the front bearing"),
}

#: the quantity class (sizer._schema.QUANTITY_RANGES) of a limit, by its SI unit
LIMIT_QUANTITY = {"N": "force_limit", "m": "clearance", "kg": "mass", "rad": "angle", "Pa": "stress", "-": "ratio"}


def _limit_field(unit, description="", required=True):
    """A limit: > 0 and within the physical range of its quantity class."""
    return Field(unit=unit, description=description, positive=True, required=required,
                 quantity=LIMIT_QUANTITY[unit])


_ID = r"[a-z][a-z0-9_]*?"
#: FE limit keys named after the layout's bearings and mounts -> (regex, unit, meaning, example)
LIMIT_PATTERNS = tuple(REGISTRY.patterns("limits"))
#: FE strength keys: per segment allowable (pattern) and the thin-wall checks
STRENGTH_PATTERN = (re.compile(rf"^({_ID})_allowable_stress_Pa$"), "<segment>_allowable_stress_Pa")
FE_STRENGTH = {
    "over_torque_factor": ("-", "design torque / LP-shaft torque at redline (rub and transient torque)"),
    "buckling_knockdown": ("-", "knock-down on the classical torsional-buckling stress of each thin tube"),
    "min_wall_m": ("m", "minimum wall thickness of every segment (manufacturing gauge)"),
    "max_diameter_to_wall": ("-", "maximum outer diameter / wall thickness of every segment"),
}


def limit_info(key: str, table: str = "limits") -> tuple[str, str]:
    """(SI unit, meaning) of a [limits] key, fixed or named after a bearing or mount (the active
    registry's quantities)."""
    q, subject = active_quantities().find(key, table)
    if q is None:
        raise KeyError(key)
    return q.unit, q.describe(subject, reduced=table == "limits" and q.in_reduced(subject))


def strength_info(key: str) -> tuple[str, str]:
    if key in STRENGTH:
        return STRENGTH[key]
    if key in FE_STRENGTH:
        return FE_STRENGTH[key]
    m = STRENGTH_PATTERN[0].match(key)
    if m:
        return "Pa", f"allowable von Mises stress of segment {m.group(1)} (bending + design torque)"
    raise KeyError(key)

#: the seven variables of the thesis model (:data:`sizer.design.NSA_BOUNDS`), in its order
DESIGN_VARIABLES = THESIS_VARIABLES


def _design_entry(kind) -> Table:
    """[design.<variable>] of one kind: its bounds (> 0, or >= 0 where 0 means none) and frozen."""
    lower = Field(nonnegative=kind.zero_allowed, positive=not kind.zero_allowed, required=False,
                  description="lower bound, SI")
    return Table({"lower": lower, "upper": Field(positive=True, required=False, description="upper bound, SI"),
                  "frozen": Field(kind="bool", required=False, description="keep the layout file's value")})


#: [design.<variable>] keys, one pattern per kind of variable, in the grammar's matching order
_DESIGN_PATTERNS = tuple((KINDS[k].pattern, _design_entry(KINDS[k]),
                          KINDS[k].grammar + (" (a segment's length_variable, e.g. bearing_span_m)"
                                              if k == "length" else "")) for k in MATCH_ORDER)

_BASE_SCHEMA = {
    "name": Field(kind="str", required=False, description="constraint-set name (default: file name)"),
    "description": Field(kind="str", required=False),
    "objective": Table({"minimize": Field(kind="str", choices=tuple(OBJECTIVES))}),
    "load_cases": Table({k: Field(kind="str", choices=LOAD_CASE_CHOICES, required=False, default=v)
                         for k, v in LOAD_CASE_DEFAULTS.items()}, required=False),
    "limits": None,                 # limit_tables(): from the quantity registry
    "critical_speed": Table({
        "max_fraction_of_redline": Field(unit="-", positive=True, required=False, quantity="ratio",
                                         description="forward critical speed / FBO speed, upper limit"),
        "windmill_band_rad_s": Field(kind="float_pair", unit="rad/s", positive=True, required=False,
                                     quantity="speed", description="windmilling speed band [lo, hi]"),
        "windmill_separation": Field(unit="-", nonnegative=True, maximum=1.0, exclusive_maximum=True,
                                     required=False, description="separation from the band edge, fraction"),
        "windmill_side": Field(kind="str", choices=("below", "above", "either"), required=False,
                               description="which side of the band the critical speed must lie"),
        "exclusion_bands_fraction_of_redline": Field(kind="float_pairs", unit="-", positive=True, required=False,
                                                     quantity="ratio",
                                                     description="bands [lo, hi] x redline in which no forward "
                                                                 "critical speed may lie (FE)"),
        "intact_margin": Field(unit="-", nonnegative=True, maximum=1.0, exclusive_maximum=True, required=False,
                               description="FE, intact front support: no critical within this fraction of the "
                                           "idle-to-redline range"),
        "min_damping_ratio": Field(unit="-", positive=True, maximum=1.0, exclusive_maximum=True, required=False,
                                   quantity="ratio",
                                   description="FE: damping ratio of every forward critical crossed between "
                                               "redline and the windmill band, at least"),
        "api684_margin": Field(kind="bool", required=False,
                               description="FE: the windmill separation at least API 684's margin for each "
                                           "crossed critical's amplification factor"),
    }, required=False),
    "transient": Table({
        "windmill_speed_rad_s": Field(unit="rad/s", positive=True, required=False, quantity="speed",
                                      description="speed the run-down ends at (default: the layout's)"),
        "rundown_time_constant_s": Field(unit="s", positive=True, required=False, quantity="time",
                                         description="exponential run-down time constant tau"),
        "speed_table": Field(kind="str", required=False,
                             description="CSV file (time_s, speed_rad_s) of the run-down, relative to this file"),
        "release_time_s": Field(unit="s", nonnegative=True, maximum=600.0, required=False,
                                description="time over which the unbalance builds up (0: a step)"),
        "duration_s": Field(unit="s", positive=True, maximum=600.0, required=False, quantity="time",
                            description="simulated time from the release"),
        "limits": None,             # limit_tables(): from the quantity registry
    }, required=False),
    "strength": PatternTable(
        {**{k: _limit_field(u, d, required=False) for k, (u, d) in STRENGTH.items()},
         "over_torque_factor": Field(unit="-", minimum=1.0, maximum=10.0, required=False,
                                     description=FE_STRENGTH["over_torque_factor"][1]),
         "buckling_knockdown": Field(unit="-", positive=True, maximum=1.0, required=False, quantity="ratio",
                                     description=FE_STRENGTH["buckling_knockdown"][1]),
         "min_wall_m": _limit_field("m", FE_STRENGTH["min_wall_m"][1], required=False),
         "max_diameter_to_wall": Field(unit="-", minimum=2.0, maximum=1000.0, required=False,
                                       description=FE_STRENGTH["max_diameter_to_wall"][1])},
        ((STRENGTH_PATTERN[0], _limit_field("Pa", "allowable von Mises stress"), STRENGTH_PATTERN[1]),),
        required=False),
    "design": PatternTable({}, _DESIGN_PATTERNS, required=False),
}


def _limit_table(registry, table, description=""):
    return PatternTable({k: _limit_field(u, d, required=False) for k, (u, d) in registry.fixed_keys(table).items()},
                        tuple((rx, _limit_field(u, m), ex) for rx, u, m, ex in registry.patterns(table)),
                        required=False, description=description)


def limit_tables(registry) -> tuple[PatternTable, PatternTable]:
    """The [limits] table (with its [limits.windmill]) and [transient.limits], from the quantities
    of ``registry``."""
    limits = _limit_table(registry, "limits")
    windmill = _limit_table(registry, "limits.windmill", "the largest damped response over the windmill band (FE)")
    limits = dataclasses.replace(limits, fields={**limits.fields, "windmill": windmill})
    return limits, _limit_table(registry, "transient.limits", "peak loads of the simulated event (FE sizing)")


def schema(registry=None) -> dict:
    """The constraint-file schema with the limit tables of ``registry`` (the active one by default)."""
    registry = registry or active_quantities()
    if registry is REGISTRY and "SCHEMA" in globals():
        return SCHEMA
    limits, transient_limits = limit_tables(registry)
    out = dict(_BASE_SCHEMA, limits=limits)
    out["transient"] = dataclasses.replace(_BASE_SCHEMA["transient"], fields={**_BASE_SCHEMA["transient"].fields,
                                                                              "limits": transient_limits})
    return out


SCHEMA = schema(REGISTRY)
