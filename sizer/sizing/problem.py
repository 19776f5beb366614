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

import time
from dataclasses import dataclass, fields

import casadi as ca
import numpy as np

from .. import _interrupt
from ..analysis import with_design
from ..architecture import Architecture
from ..constraints import DESIGN_VARIABLES, ConstraintSet
from ..design import REDUCED_FIELDS
from ..model import MountGeometry, RotorParameters, evaluate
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


@dataclass
class RawSolution:
    """What one IPOPT call returned (scaled variables, raw multipliers)."""

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    objective_scaled: float
    return_status: str
    success: bool
    iterations: int
    wall_time_s: float


def run_solver(solver, x0, lbx, ubx, lbg, ubg, p, lam_x0=None, lam_g0=None) -> RawSolution:
    """One call of a CasADi IPOPT solver from ``x0`` (clipped to the bounds), warm from the multipliers
    when both are given: its answer, status, iterations and wall time, for either model's NLP."""
    args = dict(x0=np.clip(x0, lbx, ubx), lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=p)
    if lam_x0 is not None and lam_g0 is not None:
        args.update(lam_x0=lam_x0, lam_g0=lam_g0)
    start = time.perf_counter()
    sol = solver(**args)
    _interrupt.check()          # CasADi swallows a Ctrl-C inside IPOPT
    elapsed = time.perf_counter() - start
    stats = solver.stats()
    return RawSolution(
        x=np.array(sol["x"]).ravel(), lam_x=np.array(sol["lam_x"]).ravel(), lam_g=np.array(sol["lam_g"]).ravel(),
        objective_scaled=float(sol["f"]), return_status=str(stats.get("return_status", "unknown")),
        success=bool(stats.get("success", False)) and stats.get("return_status") == "Solve_Succeeded",
        iterations=int(stats.get("iter_count", -1)), wall_time_s=elapsed)


class SizingNLP:
    """The NLP for one constraint structure (see :func:`structure_key`).

    Parameters
    ----------
    constraints : the set whose limits fix the row scales
    windmill_side : "below" | "above" | None, the windmill branch this NLP enforces
    reference : layout whose design sets the variable scales and the objective scale
    """

    def __init__(self, constraints: ConstraintSet, windmill_side: str | None, reference: Architecture):
        self.key = structure_key(constraints, windmill_side)
        self.windmill_side = windmill_side
        self.rows: list[Row] = build_rows(constraints, "reduced", windmill_side=windmill_side)
        baseline = reference.design()
        self.var_scale = np.array([abs(float(baseline[v])) for v in DESIGN_VARIABLES])
        base_out = evaluate(reference.parameters)
        base_extra = extra_values(reference, constraints)
        self.objective_scale = max(objective_value(constraints, base_out, baseline, base_extra), 1e-12)
        self.row_scale = np.array([self._scale(r, constraints, baseline) for r in self.rows])
        self.peak = bool(objective_terms(constraints))

        nx = len(DESIGN_VARIABLES) + (1 if self.peak else 0)
        x = ca.SX.sym("x", nx)
        p = ca.SX.sym("p", len(PARAMETER_NAMES))
        design = {v: x[i] * self.var_scale[i] for i, v in enumerate(DESIGN_VARIABLES)}
        params, extra = self._unpack(p, design)
        out = evaluate(params, "corrected")
        ctx = ReducedContext(out, design, extra)
        row_g = [r.value(ctx) / s for r, s in zip(self.rows, self.row_scale)]
        epigraph_g = []
        if self.peak:
            t = x[nx - 1]
            for term in objective_terms(constraints):
                load = term(out, design, extra) / self.objective_scale
                epigraph_g += [t - load, t + load]
            f = t
        else:
            f = out["shaft_mass_kg"] / self.objective_scale
        self._x, self._p, self._row_g = x, p, row_g
        self.n_epigraph = len(epigraph_g)
        self._nlp = {"x": x, "p": p, "f": f, "g": ca.vertcat(*row_g, *epigraph_g)}
        self._solvers: dict = {}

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

    def solver(self, warm: bool = False, strict: bool = False):
        """The IPOPT solver, created on first use (cold and warm-start variants; ``strict``:
        bounds not relaxed, see :data:`STRICT_BOUNDS_OPTIONS`)."""
        key = (warm, strict)
        if key not in self._solvers:
            opts = dict(IPOPT_OPTIONS, **(WARM_START_OPTIONS if warm else {}),
                        **(STRICT_BOUNDS_OPTIONS if strict else {}))
            name = "sizing" + ("_warm" if warm else "") + ("_strict" if strict else "")
            self._solvers[key] = ca.nlpsol(name, "ipopt", self._nlp, opts)
        return self._solvers[key]

    # ------------------------------------------------------------------ solving
    def numeric_bounds(self, architecture: Architecture, constraints: ConstraintSet):
        """(lbx, ubx, lbg, ubg, p, bounds) for one solve; limits enter here, not in the NLP."""
        bounds = resolve_bounds(architecture.variables("reduced"), architecture.design(), constraints)
        lbx = [bounds[v].lower / s for v, s in zip(DESIGN_VARIABLES, self.var_scale)]
        ubx = [bounds[v].upper / s for v, s in zip(DESIGN_VARIABLES, self.var_scale)]
        if self.peak:
            lbx.append(0.0)
            ubx.append(np.inf)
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
        return (np.array(lbx), np.array(ubx), np.array(lbg), np.array(ubg),
                parameter_vector(architecture, constraints), bounds)

    def start_point(self, design: dict, architecture: Architecture, constraints: ConstraintSet) -> np.ndarray:
        """Scaled x0 for a design (the epigraph starts at the design's peak load)."""
        x0 = [float(design[v]) / s for v, s in zip(DESIGN_VARIABLES, self.var_scale)]
        if self.peak:
            params = with_design(architecture.parameters, design)
            out = evaluate(params)
            peak = objective_value(constraints, out, design, extra_values(architecture, constraints))
            x0.append(1.0001 * peak / self.objective_scale)
        return np.array(x0)

    def solve(self, x0, lbx, ubx, lbg, ubg, p, lam_x0=None, lam_g0=None, strict: bool = False) -> RawSolution:
        """One IPOPT call; warm-started when multipliers are given; ``strict``: bounds not relaxed."""
        warm = lam_x0 is not None and lam_g0 is not None
        return run_solver(self.solver(warm, strict), x0, lbx, ubx, lbg, ubg, p, lam_x0, lam_g0)

    def design_of(self, x) -> dict:
        """Unscaled design (the seven variables plus the two inner radii) from scaled x."""
        d = {v: float(x[i]) * s for i, (v, s) in enumerate(zip(DESIGN_VARIABLES, self.var_scale))}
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
        """min sum_i w_i (s_i^+ + s_i^-)  s.t.  lbg <= g_i - s_i^+ + s_i^- <= ubg, bounds hard.

        The slacks are the violations of the normalised rows (value / scale); the
        weights w_i = scale_i / |limit_i| make the objective the sum of violations
        relative to each limit. Geometry rows stay hard.
        """
        if "elastic" not in self._solvers:
            phys = [i for i, r in enumerate(self.rows) if r.physical]
            n = len(phys)
            nx = len(DESIGN_VARIABLES)
            x = self._x[:nx]
            up = ca.SX.sym("slack_up", n)
            down = ca.SX.sym("slack_down", n)
            w = ca.SX.sym("w", n)
            g = []
            j = 0
            for i, expr in enumerate(self._row_g):
                if self.rows[i].physical:
                    g.append(expr - up[j] + down[j])
                    j += 1
                else:
                    g.append(expr)
            g_fn = ca.vertcat(*g)  # the rows depend on x only through the design variables
            nlp = {"x": ca.vertcat(x, up, down), "p": ca.vertcat(self._p, w),
                   "f": ca.dot(w, up + down), "g": g_fn}
            self._solvers["elastic"] = (ca.nlpsol("elastic", "ipopt", nlp, IPOPT_OPTIONS), phys)
        return self._solvers["elastic"]
