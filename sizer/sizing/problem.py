"""The sizing NLP: built once per layout structure and constraint structure, solved many times.

Decision variables are the seven design variables divided by the layout's
values (order one), plus, for a peak-load objective, an epigraph variable t
(peak / baseline peak). Every constraint is a row of :mod:`sizer.sizing.rows`
divided by a fixed scale (its limit when the NLP is built), so the NLP reads
``value / limit <= 1``. Limits, margins, the windmill band and every layout
parameter that is not a design variable enter at solve time (bounds and the
parameter vector ``p``), so a sweep re-solves the same NLP with warm starts.
Smooth throughout: |F| <= U is the pair -U <= F <= U, the peak is an
epigraph, the stress limit compares sigma^2 + 3 tau^2 with U^2, and the
critical speed uses the sqrt of a discriminant that cannot go negative for a
disk-like fan (:func:`sizer.model.rotor.lower_forward_critical_speed`).
"""

from __future__ import annotations

from dataclasses import fields

import casadi as ca
import numpy as np

from ..analysis import with_design
from ..architecture import Architecture
from ..constraints import DESIGN_VARIABLES, ConstraintSet
from ..design import REDUCED_FIELDS
from ..model import MountGeometry, RotorParameters, evaluate
from .nlp import BlockNLP, RawSolution, run_solver
from .objective import PEAK_OBJECTIVES
from .rows import ReducedContext, Row, build_rows, limit_of, objective_terms, objective_value
from .variables import resolve_bounds

#: RotorParameters fields that the design variables set (with_design)
_DESIGN_FIELDS = set(REDUCED_FIELDS.values())
_ROTOR_FIELDS = [f.name for f in fields(RotorParameters) if f.name not in _DESIGN_FIELDS | {"mounts"}]
_MOUNT_FIELDS = [f.name for f in fields(MountGeometry)]
_EXTRA_FIELDS = ["windmill_low_rad_s", "windmill_high_rad_s"]
PARAMETER_NAMES = _ROTOR_FIELDS + [f"mounts.{m}" for m in _MOUNT_FIELDS] + _EXTRA_FIELDS

IPOPT_OPTIONS = {
    "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "error_on_fail": False,
    "ipopt.tol": 1e-10, "ipopt.acceptable_tol": 1e-10, "ipopt.max_iter": 1000,
}
#: A re-solve for an answer the numpy re-check rejected. IPOPT relaxes the variable bounds by
#: 1e-8 and projects its answer back onto them; where a limit is far below the loads that make
#: it up (a mount load limit of 1 N against 100 kN terms), that projection alone misses it.
STRICT_BOUNDS_OPTIONS = {"ipopt.bound_relax_factor": 0.0}
WARM_START_OPTIONS = {
    "ipopt.warm_start_init_point": "yes", "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9, "ipopt.warm_start_mult_bound_push": 1e-9,
    "ipopt.mu_init": 1e-7,
}


def extra_values(architecture: Architecture, constraints: ConstraintSet) -> dict:
    """Solve-time inputs of the rows that are not model outputs [SI]."""
    band = constraints.critical_speed.get("windmill_band_rad_s", [1.0, 1.0])
    return {"operating_speed_rad_s": float(architecture.parameters.operating_speed_rad_s),
            "windmill_low_rad_s": float(band[0]), "windmill_high_rad_s": float(band[1])}


def parameter_vector(architecture: Architecture, constraints: ConstraintSet) -> np.ndarray:
    flat = architecture.parameters.as_dict()
    extra = extra_values(architecture, constraints)
    return np.array([float(flat[n]) if n in flat else extra[n] for n in PARAMETER_NAMES])


def structure_key(constraints: ConstraintSet, windmill_side: str | None) -> tuple:
    """What fixes the NLP's shape: rows present, their load cases, the objective."""
    return (constraints.objective, tuple(sorted(constraints.load_cases.items())),
            tuple(sorted(constraints.limits)), tuple(sorted(constraints.strength)),
            "max_fraction_of_redline" in constraints.critical_speed, windmill_side)


class SizingNLP(BlockNLP):
    """The NLP for one constraint structure (see :func:`structure_key`).

    Parameters
    ----------
    constraints : the set whose limits fix the row scales
    windmill_side : "below" | "above" | None, the windmill branch this NLP enforces
    reference : layout whose design sets the variable scales and the objective scale
    """

    SOLVER_NAME = "sizing"
    OPTIONS, WARM_OPTIONS, STRICT_OPTIONS = IPOPT_OPTIONS, WARM_START_OPTIONS, STRICT_BOUNDS_OPTIONS

    def __init__(self, constraints: ConstraintSet, windmill_side: str | None, reference: Architecture):
        self.key = structure_key(constraints, windmill_side)
        self.windmill_side = windmill_side
        self.rows: list[Row] = build_rows(constraints, "reduced", windmill_side=windmill_side)
        baseline = reference.design()
        self.names = list(DESIGN_VARIABLES)
        self.var_scale = np.array([abs(float(baseline[v])) for v in DESIGN_VARIABLES])
        base_out = evaluate(reference.parameters)
        base_extra = extra_values(reference, constraints)
        self.objective_scale = max(objective_value(constraints, ReducedContext(base_out, baseline, base_extra)), 1e-12)
        self.row_scale = np.array([self._scale(r, constraints, baseline) for r in self.rows])
        self.peak = constraints.objective in PEAK_OBJECTIVES

        blocks, d_hat, t_hat = self._declare_design()
        x = blocks.vector()
        p = ca.SX.sym("p", len(PARAMETER_NAMES))
        design = {v: d_hat[i] * self.var_scale[i] for i, v in enumerate(DESIGN_VARIABLES)}
        params, extra = self._unpack(p, design)
        out = evaluate(params, "corrected")
        ctx = ReducedContext(out, design, extra)
        row_g = [r.value(ctx) / s for r, s in zip(self.rows, self.row_scale)]
        epigraph_g = []
        if self.peak:
            t = t_hat
            for term in objective_terms(constraints):
                load = term(out, design, extra) / self.objective_scale
                epigraph_g += [t - load, t + load]
            f = t
        else:
            f = out["shaft_mass_kg"] / self.objective_scale
        self._x, self._p, self._row_g, self._d = x, p, row_g, d_hat
        self.n_epigraph = len(epigraph_g)
        self._nlp = {"x": x, "p": p, "f": f, "g": ca.vertcat(*row_g, *epigraph_g)}

    # ----------------------------------------------------------------- building
    @staticmethod
    def _scale(row: Row, constraints: ConstraintSet, baseline: dict) -> float:
        if not row.limit_key:
            return abs(float(baseline[f"{row.subject}_outer_radius_m"]))
        if row.unit == "-":
            return 1.0
        limit = limit_of(row, constraints)
        return limit**2 if row.kind == "squared_upper" else limit

    @staticmethod
    def _unpack(p, design):
        values = {n: p[i] for i, n in enumerate(PARAMETER_NAMES)}
        mounts = MountGeometry(**{m: values[f"mounts.{m}"] for m in _MOUNT_FIELDS})
        placeholder = {f: 1.0 for f in _DESIGN_FIELDS}
        params = RotorParameters(**{n: values[n] for n in _ROTOR_FIELDS}, **placeholder, mounts=mounts)
        extra = {n: values[n] for n in _EXTRA_FIELDS}
        extra["operating_speed_rad_s"] = values["operating_speed_rad_s"]
        return with_design(params, design), extra

    # ------------------------------------------------------------------ solving
    def numeric_bounds(self, architecture: Architecture, constraints: ConstraintSet):
        """(lbx, ubx, lbg, ubg, p, bounds) for one solve; limits enter here, not in the NLP."""
        bounds = resolve_bounds(architecture.variables("reduced"), architecture.design(), constraints)
        lbx, ubx = self.design_bounds(bounds)
        lbg, ubg = [], []
        for row, s in zip(self.rows, self.row_scale):
            limit = limit_of(row, constraints)
            if row.kind == "abs_upper":
                lo, hi = -limit / s, limit / s
            elif row.kind == "upper":
                lo, hi = -np.inf, limit / s
            elif row.kind == "squared_upper":
                lo, hi = -np.inf, limit**2 / s
            else:
                lo, hi = limit / s, np.inf
            lbg.append(lo)
            ubg.append(hi)
        lbg += [0.0] * self.n_epigraph
        ubg += [np.inf] * self.n_epigraph
        return (lbx, ubx, np.array(lbg), np.array(ubg),
                parameter_vector(architecture, constraints), bounds)

    def start_point(self, design: dict, architecture: Architecture, constraints: ConstraintSet) -> np.ndarray:
        """Scaled x0 for a design (the epigraph starts at the design's peak load)."""
        peak = None
        if self.peak:
            out = evaluate(with_design(architecture.parameters, design))
            peak = objective_value(constraints, ReducedContext(out, design, extra_values(architecture, constraints)))
        return self.design_start(design, peak)

    def design_of(self, x) -> dict:
        """Unscaled design (the seven variables plus the two inner radii) from scaled x."""
        d = super().design_of(x)
        d["shaft_a_inner_radius_m"] = d["shaft_a_outer_radius_m"] - d["shaft_a_wall_m"]
        d["shaft_b_inner_radius_m"] = d["shaft_b_outer_radius_m"] - d["shaft_b_wall_m"]
        return d

    def multiplier(self, index: int, lam_g: float, limit: float) -> float:
        """d objective / d limit [objective unit per limit unit] from IPOPT's multiplier.

        With g = v / s and bound b(U), d f*/d b = -lam (CasADi's sign: lam > 0 at an
        active upper bound, < 0 at an active lower bound); f* = objective_scale * f.
        """
        row, s = self.rows[index], self.row_scale[index]
        if row.kind == "abs_upper":
            # both bounds move with U: d(+U/s)/dU = 1/s, d(-U/s)/dU = -1/s
            return -self.objective_scale * abs(lam_g) / s
        if row.kind == "squared_upper":
            return -self.objective_scale * lam_g * 2.0 * limit / s
        return -self.objective_scale * lam_g / s

    # ------------------------------------------------------------ infeasibility
    def elastic_solver(self):
        """min sum_i w_i (s_i^+ + s_i^-)  s.t.  lbg <= g_i - s_i^+ + s_i^- <= ubg, bounds hard:
        (solver, physical row indices, slack count).

        The slacks are the violations of the normalised rows (value / scale); the
        weights w_i = scale_i / |limit_i| make the objective the sum of violations
        relative to each limit. Geometry rows stay hard; the rows depend on x only
        through the design variables.
        """
        return self._elastic(self._d, self._p, self._row_g, two_sided=True)


__all__ = ["IPOPT_OPTIONS", "PARAMETER_NAMES", "RawSolution", "STRICT_BOUNDS_OPTIONS", "SizingNLP",
           "WARM_START_OPTIONS", "extra_values", "parameter_vector", "run_solver", "structure_key"]
