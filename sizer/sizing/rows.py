"""The rows of a sizing problem for either model, and the reduced model's row helpers.

:func:`build_rows` is the one place a constraint set becomes rows: the limits on the registry's
quantities (:mod:`sizer.quantities`, through :mod:`.row`) and then each model's own rows. A reduced
row's value is written once on the model outputs of :func:`sizer.model.evaluate` (a
:class:`~.row.ReducedContext`) and so serves both the NLP (CasADi) and the verification and
baseline checks (numpy).
"""

from __future__ import annotations

import numpy as np

from ..constraints import STRENGTH, ConstraintSet, check_layout_names
from ..quantities import active as active_quantities
from .fe_rows import fe_model_rows
from .objective import objective_terms, objective_value
from .row import ReducedContext, Row, _cases, fe_quantity_rows, margin_fraction, reduced_quantity_rows


def reduced_model_rows(constraints: ConstraintSet, windmill_side: str | None) -> list[Row]:
    """The reduced model's own rows after those of the registry's quantities: strength, the critical
    speed and its windmill separation, and the bores, in a fixed order."""
    rows: list[Row] = []
    cases = constraints.load_cases
    for key in STRENGTH:
        if key in constraints.strength:
            part = key.split("_")[1]
            for case in _cases(cases["shaft_strength"]):
                rows.append(Row(f"shaft_{part}_von_mises_Pa ({case})", "squared_upper", "Pa", f"strength.{key}", "",
                                STRENGTH[key][1], None,
                                lambda c, case=case, part=part: c.outputs[f"{case}.shaft_{part}_von_mises_sq_Pa2"],
                                load_case=case, quantity="von_mises", subject=f"shaft_{part}", key=key))
    crit = constraints.critical_speed
    if "max_fraction_of_redline" in crit:
        rows.append(Row("critical_speed_fraction", "upper", "-", "critical_speed.max_fraction_of_redline", "",
                        "forward critical speed / FBO speed (supercritical at redline)", None,
                        lambda c: c.outputs["critical_speed_rad_s"] / c.extra["operating_speed_rad_s"],
                        load_case=None, quantity="critical_speed_fraction", mode=1))
    if windmill_side == "below":
        rows.append(Row("windmill_separation_below", "lower", "-", "critical_speed.windmill_separation", "",
                        "1 - omega_cr / band low edge: critical speed below the windmill band", None,
                        lambda c: 1.0 - c.outputs["critical_speed_rad_s"] / c.extra["windmill_low_rad_s"],
                        load_case=None, quantity="windmill_separation_below", mode=1))
    elif windmill_side == "above":
        rows.append(Row("windmill_separation_above", "lower", "-", "critical_speed.windmill_separation", "",
                        "omega_cr / band high edge - 1: critical speed above the windmill band", None,
                        lambda c: c.outputs["critical_speed_rad_s"] / c.extra["windmill_high_rad_s"] - 1.0,
                        load_case=None, quantity="windmill_separation_above", mode=1))
    for part in ("a", "b"):
        rows.append(Row(f"shaft_{part}_inner_radius_m", "lower", "m", "", "",
                        f"part {part.upper()} bore radius >= 0 (wall no thicker than the radius)", None,
                        lambda c, p=f"shaft_{part}": c.design[f"{p}_outer_radius_m"] - c.design[f"{p}_wall_m"],
                        physical=False, load_case=None, quantity="bore", subject=f"shaft_{part}"))
    return rows


def build_rows(constraints: ConstraintSet, model: str = "fe", *, windmill_side: str | None = None, rotor=None,
               branch=None, layout_name: str = "") -> list[Row]:
    """Every row of the set for one model, in a fixed order (the structure of its NLP): the limits on
    the registry's quantities (:func:`~.row.fe_quantity_rows`, :func:`~.row.reduced_quantity_rows`),
    then the model's own rows.

    FE: ``rotor`` (its topology: bearings, segments), ``branch`` (:class:`~.fe_rows.Branch`) and the
    layout's name, for the error naming a bearing or segment the layout does not have. Reduced:
    ``windmill_side`` ("below", "above" or None), the windmill branch."""
    if model not in ("fe", "reduced"):
        raise ValueError(f"model must be 'fe' or 'reduced', not {model!r}")
    if model == "fe":
        check_layout_names(constraints, rotor, layout_name)
        return fe_quantity_rows(constraints) + fe_model_rows(constraints, rotor, branch)
    return reduced_quantity_rows(constraints) + reduced_model_rows(constraints, windmill_side)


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


def reported_value(row: Row, outputs, design, extra) -> float:
    """The row's value in its reported unit (square root taken for squared rows)."""
    v = float(np.asarray(row.value(ReducedContext(outputs, design, extra))))
    return float(np.sqrt(v)) if row.kind == "squared_upper" else v


def fe_only_keys(constraints: ConstraintSet) -> list[str]:
    """Keys of the set that only the FE model uses (the reduced model ignores them)."""
    registry = active_quantities()
    out = [f"limits.{k}" for k in constraints.limits if not _in_reduced(registry, k)]
    out += [f"strength.{k}" for k in constraints.strength if k not in STRENGTH]
    out += [f"critical_speed.{k}" for k in constraints.critical_speed
            if k in ("exclusion_bands_fraction_of_redline", "intact_margin", "min_damping_ratio", "api684_margin")]
    out += [f"limits.windmill.{k}" for k in constraints.windmill_limits]
    out += [f"transient.{k}" for k in constraints.transient if k != "limits"]
    out += [f"transient.limits.{k}" for k in constraints.transient_limits]
    out += [f"design.{k}" for k in constraints.design if "damping" in k]
    return out


def _in_reduced(registry, key) -> bool:
    q, subject = registry.find(key)
    return q is not None and q.in_reduced(subject)


__all__ = ["ReducedContext", "Row", "bounds_of", "build_rows", "fe_only_keys", "limit_of", "margin_fraction",
           "objective_terms", "objective_value", "reported_value"]
