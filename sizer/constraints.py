"""Constraint-set files (``constraints/*.toml``): objective, limits, margins, bounds.

Schema (every key optional unless marked; see README "Constraint files"):

    name, description                       strings
    [objective]      minimize (required)    "peak_mount_load" | "peak_bearing_load" | "shaft_mass"
    [load_cases]     bearings, mounts, bearing_deflection, shaft_strength
                                            "static" | "dynamic" | "both"
    [limits]         upper limits, SI, > 0; a missing key means no limit
    [critical_speed] max_fraction_of_redline, windmill_band_rad_s = [lo, hi],
                     windmill_separation, windmill_side = "below" | "above" | "either"
    [strength]       shaft_a_allowable_stress_Pa, shaft_b_allowable_stress_Pa
    [design.<variable>]  lower, upper, frozen
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import re

from ._schema import Field, PatternTable, Table, check_value, collecting_warnings, load_toml, validate
from .design import NAME_PATTERN
from .quantities import REGISTRY
from .quantities import active as active_quantities
from .architecture import apply_overrides
from .errors import InputError, blame_override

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

#: the quantity class (sizer._schema.QUANTITIES) of a limit, by its SI unit
LIMIT_QUANTITY = {"N": "force_limit", "m": "clearance", "kg": "mass", "rad": "angle", "Pa": "stress", "-": "ratio"}


def _limit_field(unit, description="", required=True):
    """A limit: > 0 and within the physical range of its quantity class."""
    return Field(unit=unit, description=description, positive=True, required=required,
                 quantity=LIMIT_QUANTITY[unit])


def design_quantity(variable: str) -> str:
    """The quantity class of a design variable's bounds, from its name's unit suffix."""
    if variable.endswith("_stiffness_N_per_m"):
        return "stiffness"
    if variable.endswith("_damping_Ns_per_m"):
        return "damping"
    if variable.endswith("_radius_m"):
        return "radius"
    if variable.endswith("_wall_m"):
        return "clearance"
    return "length"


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

def check_against_layout(constraints: ConstraintSet, architecture) -> None:
    """The set read against the layout it is used with (InputError, exit 2): the names of
    bearings and segments (:func:`check_layout_names`) and the speeds, which lie below redline."""
    check_layout_names(constraints, architecture.rotor, architecture.name)
    redline = float(architecture.rotor.operating_speed_rad_s)
    at = f"the FBO speed rotor.operating_speed_rad_s = {redline:g} rad/s of {architecture.source}"
    windmill = constraints.transient.get("windmill_speed_rad_s")
    if windmill is not None and not windmill < redline:
        raise constraints.input_error("transient.windmill_speed_rad_s", windmill, f"below {at}: the run-down after "
                                      "the release ends at the windmill speed (above redline it would be a run-up)")
    band = constraints.critical_speed.get("windmill_band_rad_s")
    if band is not None and not band[1] < redline:
        raise constraints.input_error("critical_speed.windmill_band_rad_s", band, f"below {at}: the damaged fan "
                                      "windmills after the shutdown, below redline")


def check_layout_names(constraints: ConstraintSet, rotor, layout_name: str) -> None:
    """Every limit named after a bearing ([limits], [limits.windmill], [transient.limits]) and
    every allowable stress named after a segment names one the layout has (InputError, exit 2,
    naming the key as the file writes it)."""
    tables = (("limits", constraints.limits), ("limits.windmill", constraints.windmill_limits),
              ("transient.limits", constraints.transient_limits))
    for table, limits in tables:
        for key in limits:
            q, name = active_quantities().find(key, table)
            kind = q.subject if q is not None else None
            names = {"bearing": rotor.bearing_names, "segment": rotor.segment_names}.get(kind)
            if names is not None and name not in names:
                raise constraints.input_error(f"{table}.{key}", allowed=f"{layout_name} has no {kind} '{name}'; "
                                              f"its {kind}s are {', '.join(names)}", has_value=False)
    for key in constraints.strength:
        if key.endswith("_allowable_stress_Pa"):
            seg = key.removesuffix("_allowable_stress_Pa")
            if seg not in rotor.segment_names:
                raise constraints.input_error(f"strength.{key}", allowed=f"{layout_name} has no segment '{seg}'; "
                                              f"its segments are {', '.join(rotor.segment_names)}", has_value=False)


DESIGN_VARIABLES = ("shaft_a_outer_radius_m", "shaft_a_wall_m", "shaft_b_outer_radius_m", "shaft_b_wall_m",
                    "bearing_rear_stiffness_N_per_m", "bearing_front_stiffness_N_per_m", "bearing_span_m")

_DESIGN_ENTRY = {
    "lower": Field(positive=True, required=False, description="lower bound, SI"),
    "upper": Field(positive=True, required=False, description="upper bound, SI"),
    "frozen": Field(kind="bool", required=False, description="keep the layout file's value"),
}
_DAMPING_ENTRY = dict(_DESIGN_ENTRY, lower=Field(nonnegative=True, required=False, description="lower bound, SI"))
_DAMPING_NAME = re.compile(r"^bearing_[a-z][a-z0-9_]*_damping_Ns_per_m$")
_OTHER_DESIGN_NAME = re.compile(r"^(?!bearing_[a-z][a-z0-9_]*_damping_Ns_per_m$)")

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
    "design": PatternTable({}, ((_DAMPING_NAME, Table(_DAMPING_ENTRY), "bearing_<name>_damping_Ns_per_m"),
                                (NAME_PATTERN, Table(_DESIGN_ENTRY), "<design variable>, e.g. bearing_span_m")),
                           required=False),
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


@dataclass(frozen=True)
class ConstraintSet:
    """A validated constraint set.

    Attributes
    ----------
    name : set name (the file stem unless ``name`` is given)
    source : file path; sha256 : of its bytes
    data : the validated tree, with overrides applied and defaults filled in
    """

    name: str
    source: str
    sha256: str
    data: Mapping[str, Any]
    raw: Mapping[str, Any] | None = None      # as parsed, before defaults
    overrides: tuple = ()
    #: values allowed but unlikely to be meant (:class:`~sizer.errors.InputWarning`), found while
    #: validating; the command line prints them
    warnings: tuple = field(default=(), compare=False, repr=False)

    @property
    def explicit_load_cases(self) -> dict:
        """The [load_cases] keys the file itself gives (no defaults)."""
        raw = self.raw if self.raw is not None else self.data
        lc = raw.get("load_cases", {}) if isinstance(raw, Mapping) else {}
        return dict(lc) if isinstance(lc, Mapping) else {}

    @property
    def objective(self) -> str:
        return self.data["objective"]["minimize"]

    @property
    def objective_unit(self) -> str:
        return OBJECTIVES[self.objective][0]

    @property
    def load_cases(self) -> dict:
        return {**LOAD_CASE_DEFAULTS, **self.data.get("load_cases", {})}

    @property
    def limits(self) -> dict:
        """Upper limits at the FBO speed (the [limits.windmill] sub-table excluded)."""
        return {k: v for k, v in self.data.get("limits", {}).items() if k != "windmill"}

    @property
    def windmill_limits(self) -> dict:
        """[limits.windmill]: the largest damped response over the windmill band."""
        return dict(self.data.get("limits", {}).get("windmill", {}))

    @property
    def transient(self) -> dict:
        return dict(self.data.get("transient", {}))

    @property
    def transient_limits(self) -> dict:
        return dict(self.data.get("transient", {}).get("limits", {}))

    @property
    def critical_speed(self) -> dict:
        return dict(self.data.get("critical_speed", {}))

    @property
    def strength(self) -> dict:
        return dict(self.data.get("strength", {}))

    @property
    def design(self) -> dict:
        return {k: dict(v) for k, v in self.data.get("design", {}).items()}

    def input_error(self, key, value=None, allowed="", has_value=True) -> InputError:
        """An error in one of the set's keys, found after loading (against a layout): names the file,
        or ``--set (for FILE)`` when an override gave the key."""
        return blame_override(InputError(self.source, key, value, allowed, has_value=has_value), self.source,
                              dict(self.overrides))

    def windmill_sides(self) -> tuple:
        """The branch(es) to solve: () without a band, ("below",), ("above",) or both."""
        side = self.critical_speed.get("windmill_side")
        if side is None:
            return ()
        return ("below", "above") if side == "either" else (side,)

    def flat(self) -> list[tuple[str, Any]]:
        """Every key of the set as (dotted key, value) for reports."""
        rows = []

        def walk(node, prefix):
            for key, value in node.items():
                if isinstance(value, dict):
                    walk(value, f"{prefix}{key}.")
                else:
                    rows.append((f"{prefix}{key}", value))

        walk({k: v for k, v in self.data.items() if k not in ("name", "description")}, "")
        return rows


def constraints_from_dict(data: Mapping, source: str = "<dict>", sha256: str = "",
                          default_name: str = "constraints", overrides=()) -> ConstraintSet:
    """Validate a constraint tree (as parsed from TOML); the result's ``warnings`` hold the values
    outside their typical range."""
    with collecting_warnings() as found:
        cons = _constraints_from_dict(data, source, sha256, default_name, overrides)
    return dataclasses.replace(cons, warnings=tuple(found)) if found else cons


def _constraints_from_dict(data, source, sha256, default_name, overrides) -> ConstraintSet:
    tree = validate(source, data, schema())
    crit = tree.get("critical_speed", {})
    if "windmill_band_rad_s" in crit and "windmill_side" not in crit:
        raise InputError(source, "critical_speed.windmill_side", allowed='missing; required with '
                         'windmill_band_rad_s: one of "below", "above", "either"', has_value=False)
    for key in ("windmill_side", "windmill_separation"):
        if key in crit and "windmill_band_rad_s" not in crit:
            raise InputError(source, "critical_speed.windmill_band_rad_s", allowed=f"missing; required with "
                             f"critical_speed.{key}: a list of two numbers [low, high] [rad/s]", has_value=False)
    if "windmill_band_rad_s" in crit:
        crit.setdefault("windmill_separation", 0.0)
    for var, entry in tree.get("design", {}).items():
        for bound in ("lower", "upper"):
            if bound in entry:
                damping = var.endswith("_damping_Ns_per_m")
                spec = Field(unit=_unit_of(var), nonnegative=damping, positive=not damping,
                             quantity=design_quantity(var))
                check_value(source, f"design.{var}.{bound}", entry[bound], spec)
        if entry.get("frozen") and ("lower" in entry or "upper" in entry):
            raise InputError(source, f"design.{var}.frozen", True,
                             "a frozen variable keeps the layout value; remove lower/upper or set frozen = false")
        if "lower" in entry and "upper" in entry and not entry["lower"] < entry["upper"]:
            raise InputError(source, f"design.{var}.lower", entry["lower"],
                             f"must be less than design.{var}.upper = {entry['upper']:g}")
    return ConstraintSet(name=tree.get("name", default_name), source=str(source), sha256=sha256, data=tree,
                         raw=copy.deepcopy(dict(data)), overrides=tuple(overrides))


def _unit_of(variable: str) -> str:
    for suffix, unit in (("_N_per_m", "N/m"), ("_Ns_per_m", "N s/m"), ("_m", "m")):
        if variable.endswith(suffix):
            return unit
    return ""


def parse_override(source: str, text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` from ``--set``/``--vary``: VALUE is read as a TOML value, else as a bare string."""
    import tomllib

    if "=" not in text:
        raise InputError(source, text, allowed="expected KEY=VALUE, e.g. limits.mount_front_N=250e3",
                         has_value=False)
    key, raw = (part.strip() for part in text.split("=", 1))
    if not key:
        raise InputError(source, text, allowed="expected KEY=VALUE with a dotted key", has_value=False)
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return key, value


def load_constraints(path, overrides: Mapping[str, Any] | None = None) -> ConstraintSet:
    """Load and validate a constraint file; ``overrides`` maps dotted keys to values (``--set``).

    Raises
    ------
    InputError : names the file (or ``--set``), the key, the value and what is allowed
    """
    path = Path(path)
    data = load_toml(path)
    sha = hashlib.sha256(path.read_bytes()).hexdigest()
    source = str(path)
    if overrides:
        data = apply_overrides(data, overrides, f"--set (for {source})")
    try:
        cons = constraints_from_dict(data, source=source, sha256=sha, default_name=path.stem,
                                     overrides=tuple((overrides or {}).items()))
    except InputError as exc:
        raise blame_override(exc, path, overrides) from None
    if overrides and cons.warnings:
        cons = dataclasses.replace(cons, warnings=tuple(blame_override(w, path, overrides) for w in cons.warnings))
    return cons
