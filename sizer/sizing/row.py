"""One constraint row of a sizing NLP, for both models, and the rows of the registry's quantities.

A :class:`Row` is a physical limit (or a geometry bound) with what the NLP, the checks and the
reports need: its ``value`` over a model context (the FE context of :mod:`.fe_rows`, or the reduced
model's :class:`ReducedContext`), the FE model's smooth ``residuals``, and structured fields that say
what it constrains (the quantity, its subject, the speed point, the mode), so that nothing reads them
back out of the row's name.

:func:`quantity_rows` turns every limit of a constraint set on a registered quantity
(:mod:`sizer.quantities`) into rows: one declaration of a quantity gives its row in [limits],
[limits.windmill] and [transient.limits] of the FE model, and of the reduced model where it has the
quantity.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

from ..constraints import ConstraintSet
from ..quantities import active as active_quantities


@dataclass(frozen=True)
class Row:
    """One constraint of a sizing NLP.

    kind : FE: "upper" (value <= limit) or "lower" (value >= limit); the reduced model also
        "abs_upper" (-U <= v <= U) and "squared_upper" (v^2 <= U^2, the NLP on v^2)
    limit_key : the dotted constraint-file key of the limit ("" for geometry rows)
    param : FE: the entry of the NLP parameter vector that holds the limit
    value : ctx -> the reported value (FE: numpy only, may take a sqrt; reduced: the NLP's
        expression, squared for squared_upper)
    residuals : FE: ctx -> expressions that must be <= 0 (normalised, smooth)
    load_case : "static", "dynamic", "windmill", "transient" or None
    points : FE windmill and transient rows: ctx -> the value at each speed point (numpy)
    needs_damped_mode : reads ctx.damped_mode (the FE NLP adds the damped eigenpair)
    quantity : the registered quantity's key grammar, or the row family ("damping_ratio", ...)
    subject : the bearing, mount or segment the row is about ("" for none)
    key : the limit's key within its table (``bearing_front_N``), "" for geometry rows
    mode : the forward mode (1-based) a critical-speed row is about, else None
    """

    name: str
    kind: str
    unit: str
    limit_key: str
    param: str
    description: str
    residuals: Callable | None
    value: Callable
    physical: bool = True
    load_case: str | None = "dynamic"
    points: Callable | None = None
    needs_damped_mode: bool = False
    quantity: str = ""
    subject: str = ""
    key: str = ""
    mode: int | None = None


class ReducedContext(NamedTuple):
    """What the reduced model's rows read: its outputs (:func:`sizer.model.evaluate`), the design and
    the solve-time inputs that are not model outputs."""

    outputs: Any
    design: Any
    extra: Any


def _cases(setting: str) -> tuple:
    return ("static", "dynamic") if setting == "both" else (setting,)


def reduced_quantity_rows(constraints: ConstraintSet) -> list[Row]:
    """The reduced model's rows of the set's [limits] on quantities it has (an FE-only key, such as a
    named bearing of another layout, is listed in the result's notes instead)."""
    rows = []
    registry = active_quantities()
    for key in constraints.limits:
        q, subject = registry.find(key)
        if q is None or not q.in_reduced(subject):
            continue
        common = dict(unit=q.unit, limit_key=f"limits.{key}", param="", description=q.describe(subject, True),
                      residuals=None, quantity=q.key, subject=subject, key=key)
        if q.reduced_case is not None:
            for case in _cases(constraints.load_cases[q.reduced_case]):
                rows.append(Row(f"{key} ({case})", "abs_upper", load_case=case, **common,
                                value=lambda c, q=q, s=subject, case=case: q.reduced(c.outputs, c.design, case, s)))
        else:
            rows.append(Row(key, "upper" if q.kind == "total" else "abs_upper", load_case=None, **common,
                            value=lambda c, q=q, s=subject: q.reduced(c.outputs, c.design, None, s)))
    return rows


# ------------------------------------------------------------------------------ FE rows of the quantities
def transient_points(c):
    """The steady responses a transient peak is scaled from: redline and each crossed critical."""
    return [c.redline_outputs] + c.crossing_outputs


def _fe_limit_row(q, subject, key) -> Row:
    """A [limits] row: the quantity at the FBO speed (or of the design)."""
    if q.design is not None:
        return Row(key, "upper", q.unit, f"limits.{key}", key, q.describe(subject, q.in_reduced(subject)),
                   lambda c: [q.design(c, subject) / c.params[key] - 1.0],
                   lambda c: float(q.design(c, subject)), load_case=None, quantity=q.key, subject=subject, key=key)
    # a quantity the reduced model has in load cases is named by the one the FE model holds
    name = f"{key} (dynamic)" if q.reduced_case is not None else key
    return Row(name, "upper", q.unit, f"limits.{key}", key,
               q.row_doc or q.describe(subject, q.in_reduced(subject)),
               lambda c: q.residuals(c.redline_outputs, subject, c.params[key]),
               lambda c: float(q.peak_value(c.redline_outputs, subject)), quantity=q.key, subject=subject, key=key)


def _fe_windmill_row(q, subject, key) -> Row:
    """[limits.windmill]: the largest response over the windmill band, on the NLP's grid of speeds (the
    verification checks a fine grid and moves a grid point where it must)."""
    param = f"windmill.{key}"

    def points(c):
        return [float(q.peak_value(o, subject)) for o in c.windmill_outputs]

    return Row(f"{key} (windmill)", "upper", q.unit, f"limits.windmill.{key}", param,
               f"largest {key} over the windmill band (damped steady response)",
               lambda c: [r for o in c.windmill_outputs for r in q.residuals(o, subject, c.params[param])],
               lambda c: max(points(c)), load_case="windmill", points=points, quantity=q.key, subject=subject, key=key)


def _fe_transient_row(q, subject, key) -> Row:
    """[transient.limits]: the peak of the simulated event, by a surrogate the NLP can carry:

        peak(key) ~= beta_key * max_i S_i(key)

    over the damped steady responses S_i at redline and at each forward critical crossed in the
    run-down (with a structural loss factor so that it is finite undamped). beta = simulated peak / max S_i at
    the last design (``transient_beta.<key>``); the driver re-simulates at each answer, updates
    beta and re-solves until it settles, and the answer's own simulation is the check."""
    param, beta = f"transient.{key}", f"transient_beta.{key}"

    def points(c):
        return [float(q.peak_value(o, subject)) for o in transient_points(c)]

    def residuals(c):
        return [r for o in transient_points(c) for r in q.scaled_residuals(o, subject, c.params[param], c.params[beta])]

    return Row(f"{key} (transient)", "upper", q.unit, f"transient.limits.{key}", param,
               f"peak {key} in the simulated blade-off event (surrogate: beta x the largest steady "
               "response at redline and the crossed criticals; checked by the simulation)", residuals,
               lambda c: float(c.params[beta]) * max(points(c)), load_case="transient", points=points,
               quantity=q.key, subject=subject, key=key)


_FE_ROW = {"limits": _fe_limit_row, "limits.windmill": _fe_windmill_row, "transient.limits": _fe_transient_row}


def fe_quantity_rows(constraints: ConstraintSet) -> list[Row]:
    """The FE rows of every limit on a registered quantity: [limits], then [limits.windmill], then
    [transient.limits], each in the file's order."""
    registry = active_quantities()
    rows = []
    for table, limits in (("limits", constraints.limits), ("limits.windmill", constraints.windmill_limits),
                          ("transient.limits", constraints.transient_limits)):
        for key in limits:
            q, subject = registry.find(key, table)
            if q is None:
                raise KeyError(f"{table}.{key}: no registered quantity (the constraint file was validated "
                               "against another registry)")
            rows.append(_FE_ROW[table](q, subject, key))
    return rows


def margin_fraction(row: Row, value, limit):
    """Distance to the limit as a fraction of it (> 0 satisfied); the denominator |limit|, or 1 for
    a zero limit (a separation of 0, a bore of 0)."""
    denom = abs(limit) if limit != 0 else 1.0
    if row.kind == "abs_upper":
        return (limit - abs(value)) / denom
    if row.kind in ("upper", "squared_upper"):
        return (limit - value) / denom
    return (value - limit) / denom


