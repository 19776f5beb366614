"""The sizing objectives, each declared once as the registered quantity whose largest value it is.

``peak_mount_load`` is the largest engine-mount load, ``peak_bearing_load`` the largest bearing force
and ``shaft_mass`` the shaft's mass (:data:`OBJECTIVE_QUANTITIES`). From that one declaration come the
value on either model, with numpy (:func:`objective_value`: over the FE rotor's mounts or bearings, or
over the reduced model's front and rear in each load case of the set's ``[load_cases]``) and the
reduced model's signed terms of its epigraph (:func:`objective_terms`).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..constraints import OBJECTIVES, ConstraintSet
from ..quantities import REDUCED_SUBJECTS
from ..quantities import active as active_quantities
from .row import ReducedContext, _cases

#: the registered quantity (its key grammar) each objective minimises the largest value of
OBJECTIVE_QUANTITIES = {"peak_mount_load": "mount_{mount}_N", "peak_bearing_load": "bearing_{bearing}_N",
                        "shaft_mass": "shaft_mass_kg"}
#: the objectives that are a peak over subjects and load cases (an epigraph in the NLP)
PEAK_OBJECTIVES = tuple(name for name, target in OBJECTIVES.items() if target[1] is not None)


def objective_quantity(objective: str):
    """The registered quantity of ``objective``."""
    key = OBJECTIVE_QUANTITIES[objective]
    return next(q for q in active_quantities() if q.key == key)


def _reduced_terms(objective: str, load_cases: dict) -> list[Callable]:
    target = OBJECTIVES[objective][1]
    if target is None:
        return []
    q = objective_quantity(objective)
    return [lambda o, d, e, s=subject, case=case: q.reduced(o, d, case, s)
            for case in _cases(load_cases[target]) for subject in REDUCED_SUBJECTS]


def objective_terms(constraints: ConstraintSet) -> list[Callable]:
    """The reduced model's signed terms of a peak objective, (outputs, design, extra) -> value, one
    per load case and subject; [] for the shaft mass."""
    return _reduced_terms(constraints.objective, constraints.load_cases)


def _values(objective: str, ctx, load_cases) -> list:
    """The values whose largest magnitude is the objective, on either model's context."""
    q = objective_quantity(objective)
    if isinstance(ctx, ReducedContext):
        terms = _reduced_terms(objective, load_cases)
        return [t(*ctx) for t in terms] if terms else [q.reduced(ctx.outputs, ctx.design, None, "")]
    if q.design is not None:
        return [q.design(ctx, "")]
    outputs = ctx.redline_outputs
    return [q.peak_value(outputs, subject) for subject in outputs[q.subject + "s"]]


def objective_value(objective: str | ConstraintSet, ctx) -> float:
    """The objective in SI with numpy at one design, on either model's context: an FE context
    (:class:`~.fe_context.FEContext`) or the reduced model's (:class:`~.row.ReducedContext`, whose load
    cases come from the set's ``[load_cases]``: give the set as ``objective``, or its name for the FE)."""
    name, cases = (objective, None) if isinstance(objective, str) else (objective.objective, objective.load_cases)
    return float(max(abs(float(np.asarray(v))) for v in _values(name, ctx, cases)))


__all__ = ["OBJECTIVE_QUANTITIES", "PEAK_OBJECTIVES", "objective_quantity", "objective_terms", "objective_value"]
