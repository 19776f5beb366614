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
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ._schema import Field, PatternTable, Table, apply_overrides, check_value, collecting_warnings, validate
from ._toml import load_toml
from .design import KINDS, MATCH_ORDER, NAME_PATTERN, THESIS_VARIABLES, design_quantity, kind_of  # noqa: F401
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

#: [limits] key -> (unit, meaning)
LIMITS = {
    "mount_front_N": ("N", "|front engine-mount load|, eq. 134"),
    "mount_rear_N": ("N", "|rear engine-mount load|, eq. 135"),
    "bearing_front_N": ("N", "|front bearing load|, eq. 128"),
    "bearing_rear_N": ("N", "|rear bearing load|, eq. 129"),
    "bearing_front_deflection_m": ("m", "|front bearing load| / k_FB: radial room at the front bearing"),
    "bearing_rear_deflection_m": ("m", "|rear bearing load| / k_RB: radial room at the rear bearing"),
    "shaft_mass_kg": ("kg", "LP-shaft mass"),
    "fan_orbit_m": ("m", "|r0| at the FBO speed, eq. 119: rub allowance at the fan"),
    "fan_tilt_rad": ("rad", "|phi0| at the FBO speed, eq. 120: blade-tip rub from tilt"),
}

#: [limits.windmill] fixed keys (the bearing and mount keys follow LIMIT_PATTERNS)
WINDMILL_LIMITS = {
    "fan_orbit_m": ("m", "largest fan orbit over the windmill band"),
    "fan_tilt_rad": ("rad", "largest fan tilt over the windmill band"),
}

STRENGTH = {
    "shaft_a_allowable_stress_Pa": ("Pa", "allowable von Mises stress of part A at the front bearing"),
    "shaft_b_allowable_stress_Pa": ("Pa", "allowable von Mises stress of part B at the front bearing"),
}

#: the quantity class (sizer._schema.QUANTITIES) of a limit, by its SI unit
LIMIT_QUANTITY = {"N": "force_limit", "m": "clearance", "kg": "mass", "rad": "angle", "Pa": "stress"}


def _limit_field(unit, description="", required=True):
    """A limit: > 0 and within the physical range of its quantity class."""
    return Field(unit=unit, description=description, positive=True, required=required,
                 quantity=LIMIT_QUANTITY[unit])


_ID = r"[a-z][a-z0-9_]*?"
#: FE limit keys named after the layout's bearings and mounts -> (unit, meaning)
LIMIT_PATTERNS = (
    (re.compile(rf"^bearing_({_ID})_deflection_m$"), "m",
     "bearing {0}: journal orbit |x| at the FBO speed (radial room in the bearing)", "bearing_<name>_deflection_m"),
    (re.compile(rf"^bearing_({_ID})_N$"), "N",
     "bearing {0}: force amplitude |k + i w c| |x| at the FBO speed", "bearing_<name>_N"),
    (re.compile(r"^mount_(front|rear)_N$"), "N",
     "{0} engine mount: peak load over a revolution, |static| + |rotating|", "mount_<front|rear>_N"),
)
#: FE strength keys: per segment allowable (pattern) and the thin-wall checks
STRENGTH_PATTERN = (re.compile(rf"^({_ID})_allowable_stress_Pa$"), "<segment>_allowable_stress_Pa")
FE_STRENGTH = {
    "over_torque_factor": ("-", "design torque / LP-shaft torque at redline (rub and transient torque)"),
    "buckling_knockdown": ("-", "knock-down on the classical torsional-buckling stress of each thin tube"),
    "min_wall_m": ("m", "minimum wall thickness of every segment (manufacturing gauge)"),
    "max_diameter_to_wall": ("-", "maximum outer diameter / wall thickness of every segment"),
}


def limit_info(key: str) -> tuple[str, str]:
    """(SI unit, meaning) of a [limits] key, fixed or named after a bearing or mount."""
    if key in LIMITS:
        return LIMITS[key]
    for regex, unit, meaning, _ in LIMIT_PATTERNS:
        m = regex.match(key)
        if m:
            return unit, meaning.format(m.group(1))
    raise KeyError(key)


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
            if key.startswith("bearing_"):
                name = key[len("bearing_"):].removesuffix("_deflection_m").removesuffix("_N")
                if name not in rotor.bearing_names:
                    raise constraints.input_error(f"{table}.{key}", allowed=f"{layout_name} has no bearing '{name}'; "
                                                  f"its bearings are {', '.join(rotor.bearing_names)}",
                                                  has_value=False)
    for key in constraints.strength:
        if key.endswith("_allowable_stress_Pa"):
            seg = key.removesuffix("_allowable_stress_Pa")
            if seg not in rotor.segment_names:
                raise constraints.input_error(f"strength.{key}", allowed=f"{layout_name} has no segment '{seg}'; "
                                              f"its segments are {', '.join(rotor.segment_names)}", has_value=False)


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

SCHEMA = {
    "name": Field(kind="str", required=False, description="constraint-set name (default: file name)"),
    "description": Field(kind="str", required=False),
    "objective": Table({"minimize": Field(kind="str", choices=tuple(OBJECTIVES))}),
    "load_cases": Table({k: Field(kind="str", choices=LOAD_CASE_CHOICES, required=False, default=v)
                         for k, v in LOAD_CASE_DEFAULTS.items()}, required=False),
    "limits": PatternTable({**{k: _limit_field(u, d, required=False) for k, (u, d) in LIMITS.items()},
                            "windmill": PatternTable(
                                {k: _limit_field(u, d, required=False) for k, (u, d) in WINDMILL_LIMITS.items()},
                                tuple((rx, _limit_field(u, m), ex) for rx, u, m, ex in LIMIT_PATTERNS),
                                required=False,
                                description="the largest damped response over the windmill band (FE)")},
                           tuple((rx, _limit_field(u, m), ex) for rx, u, m, ex in LIMIT_PATTERNS), required=False),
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
        "limits": PatternTable({"fan_orbit_m": _limit_field("m", "peak fan orbit in the event", required=False)},
                               tuple((rx, _limit_field(u, m), ex) for rx, u, m, ex in LIMIT_PATTERNS), required=False,
                               description="peak loads of the simulated event (FE sizing)"),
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
    tree = validate(source, data, SCHEMA)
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
                kind = kind_of(var)
                spec = Field(unit=kind.unit, nonnegative=kind.zero_allowed, positive=not kind.zero_allowed,
                             quantity=kind.quantity)
                check_value(source, f"design.{var}.{bound}", entry[bound], spec)
        if entry.get("frozen") and ("lower" in entry or "upper" in entry):
            raise InputError(source, f"design.{var}.frozen", True,
                             "a frozen variable keeps the layout value; remove lower/upper or set frozen = false")
        if "lower" in entry and "upper" in entry and not entry["lower"] < entry["upper"]:
            raise InputError(source, f"design.{var}.lower", entry["lower"],
                             f"must be less than design.{var}.upper = {entry['upper']:g}")
    return ConstraintSet(name=tree.get("name", default_name), source=str(source), sha256=sha256, data=tree,
                         raw=copy.deepcopy(dict(data)), overrides=tuple(overrides))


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
