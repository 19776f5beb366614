"""Results of ``sizer size``: typed objects, the JSON contract and a pandas view."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from ..analysis.flags import analysis_flags, design_flags
from ..constraints import DESIGN_VARIABLES
from ..design import unit_of


@dataclass(frozen=True)
class ConstraintResult:
    """One constraint at a design.

    multiplier : d objective / d limit [objective unit per limit unit]; zero for an
        inactive constraint (complementarity; IPOPT's barrier residue is dropped)
    margin_percent : (limit - value)/|limit| x 100 for upper limits, (value - limit)/|limit|
        x 100 for lower ones (|value| against U for |v| <= U); > 0 satisfied
    """

    name: str
    value: float
    lower: float | None
    upper: float | None
    unit: str
    active: bool
    multiplier: float
    multiplier_unit: str
    margin_percent: float
    limit: float
    limit_key: str
    load_case: str | None
    kind: str
    description: str
    physical: bool

    @property
    def violated(self) -> bool:
        return self.margin_percent < -1e-4


#: a diagnosed limit is asked for with this relative margin beyond the exact boundary (the exact
#: value leaves a feasible set with no interior)
REQUIRED_LIMIT_MARGIN = 1e-5


def limit_move(name, limit_key, unit, kind, limit, exact) -> dict:
    """How far one limit must move for a design to meet it: to ``exact`` and a hair beyond."""
    margin = REQUIRED_LIMIT_MARGIN * max(abs(limit), abs(exact), 1e-12)
    required = exact - margin if kind == "lower" else exact + margin
    return {"constraint": name, "limit_key": limit_key, "unit": unit, "limit": limit, "required_limit": required,
            "required_limit_exact": exact, "change": required - limit,
            "change_percent": 100.0 * (required - limit) / abs(limit) if limit else None}


def limit_moves(results) -> list:
    """The move of every physical limit a design misses (its ConstraintResults) to that design's value."""
    return [limit_move(c.name, c.limit_key, c.unit, c.kind, c.limit, abs(c.value) if c.kind == "abs_upper" else c.value)
            for c in results if c.physical and c.margin_percent < -1e-4]


DESIGN_UNITS = {v: unit_of(v) for v in (*DESIGN_VARIABLES, "shaft_a_inner_radius_m", "shaft_b_inner_radius_m")}


@dataclass
class SizingResult:
    """Outcome of one sizing (one layout x one constraint set)."""

    architecture: str
    architecture_source: str
    constraint_set: str
    constraint_source: str
    status: str                      # "optimal" | "infeasible" | "failed"
    objective_name: str
    objective_unit: str
    objective_value: float | None
    baseline_objective: float
    baseline_feasible: bool
    design: dict | None
    baseline_design: dict
    bounds: dict
    constraints: list
    baseline_constraints: list
    metrics: Any                     # AnalysisResult at the optimum; None if not optimal or a what-if point
    baseline_metrics: Any
    solver: dict
    windmill_side: str | None = None
    branches: list | None = None
    diagnosis: dict | None = None
    raw: Any = field(default=None, repr=False)      # RawSolution, for warm starts
    nlp: Any = field(default=None, repr=False)
    model: str = "reduced"
    verification: dict | None = None                # FE: the independent check of the optimum
    failure_reasons: list = field(default_factory=list)
    notes: list = field(default_factory=list)       # e.g. keys the reduced model does not use
    transient: dict | None = None                   # FE: the optimum through the blade-off event

    @property
    def optimal(self) -> bool:
        return self.status == "optimal"

    @property
    def active_constraints(self) -> list:
        return [c for c in self.constraints if c.active]

    def flags(self) -> list:
        """The resonances behind this sizing's values (:mod:`sizer.analysis.flags`), each with
        ``design``: "optimum" (its analysis and its simulated event) or "layout" (the layout design)."""
        out = []
        if self.metrics is not None:
            out += [("optimum", f) for f in design_flags(self.metrics, self.transient)]
        if self.baseline_metrics is not None:
            out += [("layout", f) for f in analysis_flags(self.baseline_metrics)]
        return out

    def to_dict(self) -> dict:
        """The ``sizer size --json`` object (SI, signed)."""
        out = {
            "architecture": self.architecture,
            "constraint_set": self.constraint_set,
            "status": self.status,
            "objective": {"name": self.objective_name, "value": self.objective_value, "unit": self.objective_unit,
                          "baseline_value": self.baseline_objective},
            "baseline_feasible": self.baseline_feasible,
            "design": self.design,
            "baseline_design": self.baseline_design,
            "bounds": {k: {"lower": b.lower, "upper": b.upper, "frozen": b.frozen, "source": b.source}
                       for k, b in self.bounds.items()},
            "constraints": [asdict(c) for c in self.constraints],
            "baseline_constraints": [asdict(c) for c in self.baseline_constraints],
            "metrics": self.metrics.to_dict() if self.metrics is not None else None,
            "solver": self.solver,
            "windmill_side": self.windmill_side,
            "sources": {"architecture": self.architecture_source, "constraint_set": self.constraint_source},
        }
        if self.model != "reduced":
            out["model"] = self.model
            out["verification"] = _json_verification(self.verification)
            out["flags"] = [dict(f.to_dict(), design=where) for where, f in self.flags()]
        if self.transient is not None:
            out["transient"] = self.transient
        if self.failure_reasons:
            out["failure_reasons"] = list(self.failure_reasons)
        if self.notes:
            out["notes"] = list(self.notes)
        if self.branches is not None:
            out["branches"] = self.branches
        if self.diagnosis is not None:
            out["diagnosis"] = self.diagnosis
        return out

    def constraints_frame(self):
        """pandas DataFrame of the constraints at the optimum (SI)."""
        # pandas only on call: it takes about half a second to import, and only these views use it
        import pandas as pd

        return pd.DataFrame([asdict(c) for c in self.constraints])

    def design_frame(self):
        """pandas DataFrame: every design variable of the layout (in the layout's order, then the design
        lengths the model derives, such as the reduced model's inner radii), its unit, bounds, baseline
        and optimum."""
        # pandas only on call: it takes about half a second to import, and only these views use it
        import pandas as pd

        names = list(self.bounds) + [k for k in self.baseline_design if k not in self.bounds]
        rows = []
        for name in names:
            b = self.bounds.get(name)
            rows.append({"variable": name, "unit": unit_of(name),
                         "lower": b.lower if b else None, "upper": b.upper if b else None,
                         "frozen": b.frozen if b else None, "baseline": self.baseline_design.get(name),
                         "optimum": self.design.get(name) if self.design else None})
        return pd.DataFrame(rows)


def _json_verification(info):
    if info is None:
        return None
    return {k: v for k, v in info.items()}
