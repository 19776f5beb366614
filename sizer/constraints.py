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
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ._schema import Field, apply_overrides, check_value, collecting_warnings, validate
from ._toml import load_toml
from .design import NAME_PATTERN, design_quantity, kind_of
from .errors import InputError, blame_override
from .inputs.constraint_schema import (
    DESIGN_VARIABLES,
    FE_STRENGTH,
    LIMIT_PATTERNS,
    LIMIT_QUANTITY,
    LIMITS,
    LOAD_CASE_CHOICES,
    LOAD_CASE_DEFAULTS,
    OBJECTIVES,
    SCHEMA,
    STRENGTH,
    STRENGTH_PATTERN,
    WINDMILL_LIMITS,
    limit_info,
    limit_tables,
    schema,
    strength_info,
)
from .quantities import active as active_quantities

#: the schema's tables live in :mod:`sizer.inputs.constraint_schema`; they are read from here too
__all__ = ["DESIGN_VARIABLES", "FE_STRENGTH", "LIMITS", "LIMIT_PATTERNS", "LIMIT_QUANTITY", "LOAD_CASE_CHOICES",
           "LOAD_CASE_DEFAULTS", "NAME_PATTERN", "OBJECTIVES", "SCHEMA", "STRENGTH", "STRENGTH_PATTERN",
           "WINDMILL_LIMITS", "ConstraintSet", "check_against_layout", "check_layout_names", "constraints_from_dict",
           "design_quantity", "limit_info", "limit_tables", "load_constraints", "parse_override", "schema",
           "strength_info"]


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
