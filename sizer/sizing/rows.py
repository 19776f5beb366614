"""The constraint rows of a sizing problem: what each limit constrains, in one place.

A row's value function is written once on the model outputs of
:func:`sizer.model.evaluate` and so serves both the NLP (CasADi) and the
verification and baseline checks (numpy).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..constraints import LIMITS, OBJECTIVES, STRENGTH, ConstraintSet


@dataclass(frozen=True)
class Row:
    """One constraint of the NLP.

    kind
        ``abs_upper``: -U <= v <= U;  ``upper``: v <= U;  ``lower``: v >= L;
        ``squared_upper``: v^2 <= U^2 with the NLP working on v^2 (never a sqrt).
    limit_key
        dotted constraint-file key the limit comes from ("" for geometry rows)
    """

    name: str
    kind: str
    unit: str
    limit_key: str
    load_case: str | None
    description: str
    value: Callable  # (outputs, design, extra) -> value (squared for squared_upper)
    physical: bool = True


def _cases(setting: str) -> tuple:
    return ("static", "dynamic") if setting == "both" else (setting,)


def _load(key):
    return lambda case: (lambda o, d, e: o[f"{case}.{key}"])


_LOAD_VALUES = {
    "mount_front_N": _load("mount_front_N"),
    "mount_rear_N": _load("mount_rear_N"),
    "bearing_front_N": _load("bearing_front_N"),
    "bearing_rear_N": _load("bearing_rear_N"),
    "bearing_front_deflection_m": lambda case: (
        lambda o, d, e: o[f"{case}.bearing_front_N"] / d["bearing_front_stiffness_N_per_m"]),
    "bearing_rear_deflection_m": lambda case: (
        lambda o, d, e: o[f"{case}.bearing_rear_N"] / d["bearing_rear_stiffness_N_per_m"]),
}
_CASE_SETTING = {"mount_front_N": "mounts", "mount_rear_N": "mounts", "bearing_front_N": "bearings",
                 "bearing_rear_N": "bearings", "bearing_front_deflection_m": "bearing_deflection",
                 "bearing_rear_deflection_m": "bearing_deflection"}
_SCALAR_VALUES = {
    "shaft_mass_kg": (lambda o, d, e: o["shaft_mass_kg"], "upper"),
    "fan_orbit_m": (lambda o, d, e: o["displacement_m"], "abs_upper"),
    "fan_tilt_rad": (lambda o, d, e: o["tilt_rad"], "abs_upper"),
}


def build_rows(constraints: ConstraintSet, windmill_side: str | None) -> list[Row]:
    """Rows for every limit present in the set, in a fixed order (structure of the NLP)."""
    rows: list[Row] = []
    cases = constraints.load_cases
    for key, value in constraints.limits.items():
        if key not in LIMITS:
            continue        # an FE-only limit (a named bearing): listed in the result's notes
        unit, meaning = LIMITS[key]
        if key in _LOAD_VALUES:
            for case in _cases(cases[_CASE_SETTING[key]]):
                rows.append(Row(f"{key} ({case})", "abs_upper", unit, f"limits.{key}", case, meaning,
                                _LOAD_VALUES[key](case)))
        else:
            fn, kind = _SCALAR_VALUES[key]
            rows.append(Row(key, kind, unit, f"limits.{key}", None, meaning, fn))
    for key in STRENGTH:
        if key in constraints.strength:
            part = key.split("_")[1]
            for case in _cases(cases["shaft_strength"]):
                rows.append(Row(f"shaft_{part}_von_mises_Pa ({case})", "squared_upper", "Pa", f"strength.{key}",
                                case, STRENGTH[key][1],
                                (lambda c, pp: (lambda o, d, e: o[f"{c}.shaft_{pp}_von_mises_sq_Pa2"]))(case, part)))
    crit = constraints.critical_speed
    if "max_fraction_of_redline" in crit:
        rows.append(Row("critical_speed_fraction", "upper", "-", "critical_speed.max_fraction_of_redline", None,
                        "forward critical speed / FBO speed (supercritical at redline)",
                        lambda o, d, e: o["critical_speed_rad_s"] / e["operating_speed_rad_s"]))
    if windmill_side == "below":
        rows.append(Row("windmill_separation_below", "lower", "-", "critical_speed.windmill_separation", None,
                        "1 - omega_cr / band low edge: critical speed below the windmill band",
                        lambda o, d, e: 1.0 - o["critical_speed_rad_s"] / e["windmill_low_rad_s"]))
    elif windmill_side == "above":
        rows.append(Row("windmill_separation_above", "lower", "-", "critical_speed.windmill_separation", None,
                        "omega_cr / band high edge - 1: critical speed above the windmill band",
                        lambda o, d, e: o["critical_speed_rad_s"] / e["windmill_high_rad_s"] - 1.0))
    for part in ("a", "b"):
        rows.append(Row(f"shaft_{part}_inner_radius_m", "lower", "m", "", None,
                        f"part {part.upper()} bore radius >= 0 (wall no thicker than the radius)",
                        (lambda pp: (lambda o, d, e: d[f"shaft_{pp}_outer_radius_m"] - d[f"shaft_{pp}_wall_m"]))(part),
                        physical=False))
    return rows


def limit_of(row: Row, constraints: ConstraintSet) -> float:
    """The row's limit in SI from the set (0 for the geometry rows)."""
    if not row.limit_key:
        return 0.0
    section, key = row.limit_key.split(".")
    return float(constraints.data[section][key])


def bounds_of(row: Row, limit: float) -> tuple[float | None, float | None]:
    """(lower, upper) on the row's reported value [SI]; None for no bound."""
    if row.kind == "abs_upper":
        return -limit, limit
    if row.kind in ("upper", "squared_upper"):
        return None, limit
    return limit, None


def objective_terms(constraints: ConstraintSet) -> list[Callable]:
    """For a peak objective, the signed loads whose largest magnitude it is; [] for shaft mass."""
    target = OBJECTIVES[constraints.objective][1]
    if target is None:
        return []
    keys = ("mount_front_N", "mount_rear_N") if target == "mounts" else ("bearing_front_N", "bearing_rear_N")
    return [_LOAD_VALUES[k](case) for case in _cases(constraints.load_cases[target]) for k in keys]


def objective_value(constraints: ConstraintSet, outputs, design, extra) -> float:
    """The objective in SI evaluated with numpy (peak |load| or shaft mass)."""
    terms = objective_terms(constraints)
    if not terms:
        return float(outputs["shaft_mass_kg"])
    return float(max(abs(float(np.asarray(t(outputs, design, extra)))) for t in terms))


def reported_value(row: Row, outputs, design, extra) -> float:
    """The row's value in its reported unit (square root taken for squared rows)."""
    v = float(np.asarray(row.value(outputs, design, extra)))
    return float(np.sqrt(v)) if row.kind == "squared_upper" else v


def margin_fraction(row: Row, value: float, limit: float) -> float:
    """Distance to the limit as a fraction of it (> 0 satisfied, < 0 violated).

    Denominator: |limit|, or 1 for a zero limit (a separation of 0, a bore of 0).
    """
    denom = abs(limit) if limit != 0 else 1.0
    if row.kind == "abs_upper":
        return (limit - abs(value)) / denom
    if row.kind in ("upper", "squared_upper"):
        return (limit - value) / denom
    return (value - limit) / denom


def fe_only_keys(constraints: ConstraintSet) -> list[str]:
    """Keys of the set that only the FE model uses (the reduced model ignores them)."""
    out = [f"limits.{k}" for k in constraints.limits if k not in LIMITS]
    out += [f"strength.{k}" for k in constraints.strength if k not in STRENGTH]
    out += [f"critical_speed.{k}" for k in constraints.critical_speed
            if k in ("exclusion_bands_fraction_of_redline", "intact_margin", "min_damping_ratio", "api684_margin")]
    out += [f"limits.windmill.{k}" for k in constraints.windmill_limits]
    out += [f"transient.{k}" for k in constraints.transient if k != "limits"]
    out += [f"transient.limits.{k}" for k in constraints.transient_limits]
    out += [f"design.{k}" for k in constraints.design if "damping" in k]
    return out
