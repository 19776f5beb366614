"""The rows of a design as results and reports show them, for either model: each row's value, its
limit, margin, bounds and whether it is active, with its multiplier d objective / d limit.

A model hands its evaluated design (its context: :class:`~.row.ReducedContext` or the FE context),
each row's limit, and where it has them the multipliers (the reduced model from IPOPT's, the FE
model from a parametric sensitivity): :func:`sizer.sizing.solve.evaluate_constraints` and
:func:`sizer.sizing.fe_verify.constraint_results`.
"""

from __future__ import annotations

import numpy as np

from .result import ConstraintResult
from .row import margin_fraction
from .rows import bounds_of

#: relative distance to a limit under which a row counts as active
ACTIVE_TOLERANCE = 1e-6


def constraint_rows(rows, ctx, limits, objective_unit: str, multiplier=None, residual_active: bool = False) -> list:
    """Every row of ``rows`` at the design of ``ctx``, a ConstraintResult each.

    limits : each row's limit [SI] (0 for a geometry row); multiplier : ``(index, row, limit) ->
    d objective / d limit`` of an active row, or None (then every multiplier is 0);
    residual_active : a row is active also when its largest smooth residual is within
    10 x ACTIVE_TOLERANCE of zero (FE: the residual, not the margin, is what the NLP holds).
    A squared row (the reduced model's sigma^2 <= U^2) reports the square root of its value."""
    out = []
    for k, (row, limit) in enumerate(zip(rows, limits)):
        value = float(np.asarray(row.value(ctx)))
        if row.kind == "squared_upper":
            value = float(np.sqrt(value))
        margin = margin_fraction(row, value, limit)
        active = abs(margin) <= ACTIVE_TOLERANCE
        if residual_active:
            active = abs(max(float(r) for r in row.residuals(ctx))) <= 10 * ACTIVE_TOLERANCE or active
        mult = float(multiplier(k, row, limit)) if (multiplier is not None and active) else 0.0
        lower, upper = bounds_of(row, limit)
        out.append(ConstraintResult(
            name=row.name, value=value, lower=lower, upper=upper, unit=row.unit, active=bool(active),
            multiplier=mult, multiplier_unit=f"{objective_unit}/{row.unit}", margin_percent=100.0 * margin,
            limit=limit, limit_key=row.limit_key, load_case=row.load_case, kind=row.kind,
            description=row.description, physical=row.physical))
    return out
